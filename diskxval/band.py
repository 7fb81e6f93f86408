"""The band of interest (``compare.band_hz``) and the speed range that size both models' ``"auto"`` bases.

Both models cover the band to its *edge*, ``band_hz (1 + BAND_MARGIN)``: a mode just inside the band in one
model has its partner in the other even when the two differ by a few per cent, and the pairing sees the
first mode above the band too.  The speed range is ``0 .. top``: the top of the case's ``speeds.campbell``
or the fastest speed a command asks for, whichever is larger (a Campbell diagram to 40000 rpm sizes the
reduced basis for 40000 rpm).

Example
-------
>>> from diskxval import load_case
>>> case = load_case("paper")
>>> band_edge_hz(case)
5500.0
>>> top_rpm(case), top_rpm(case, [20000.0])
(10000.0, 20000.0)
"""
from __future__ import annotations

from .errors import CaseError
from .case_schema import AUTO

#: the band edge lies this far above ``compare.band_hz`` (relative)
BAND_MARGIN = 0.1
#: a modal forced response holds the modes to this multiple of its top frequency (fem.frf: the modes above the top
#: still add their stiffness; the static corrections carry the rest)
FORCED_RESPONSE_SPAN = 2.0


def band_edge_hz(case) -> float:
    """``compare.band_hz (1 + BAND_MARGIN)`` [Hz]: the highest frequency an ``"auto"`` basis must hold."""
    if case.compare.band_hz <= 0:
        raise CaseError('compare.band_hz = 0: expected > 0 [Hz] when a size is "auto" (the band sizes the bases); '
                        "give the band, or every reduced.* size and fem.n_modes as numbers")
    return case.compare.band_hz * (1 + BAND_MARGIN)


def top_rpm(case, speeds_rpm=None) -> float:
    """The fastest speed an ``"auto"`` basis is sized for [rpm]: ``speeds.campbell``'s top or ``speeds_rpm``'s."""
    from .case import parse_speed_range
    top = float(parse_speed_range(case.speeds.campbell, "speeds.campbell", case.speeds.max_rpm)[-1])
    if speeds_rpm is not None and len(speeds_rpm):
        top = max(top, max(float(s) for s in speeds_rpm))
    return top


def is_auto(value) -> bool:
    """Whether a size field holds ``"auto"``."""
    return isinstance(value, str) and value == AUTO
