"""Free parameters of a fit: names, bounds, and the case at a parameter vector.

A parameter is a numeric field of the drive's sections (``disk``, ``rotor``, ``baseplate``,
``joint``), named ``section.field`` as in ``--set``.  Its bounds must lie in the field's valid range
(:mod:`diskxval.case` metadata).  Default bounds: the start value divided and multiplied by
:data:`DEFAULT_FACTOR`, intersected with the valid range.

Example
-------
>>> from diskxval import load_case
>>> case = load_case("paper-fit")
>>> ps = parse_params("disk.E,rotor.kr", case)
>>> [p.key for p in ps], ps[0].start, ps[0].bounds
(['disk.E', 'rotor.kr'], 2400000000.0, (1600000000.0, 3600000000.0))
>>> parse_params("baseplate.edges", case)
Traceback (most recent call last):
...
diskxval.errors.CaseError: --params baseplate.edges: not a numeric field (a string); fit numeric fields of disk, rotor, baseplate, joint
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields

from diskxval.case import SECTIONS, Case, range_text
from diskxval.errors import CaseError

#: sections whose numeric fields may be fitted (model settings are not physical parameters)
FIT_SECTIONS = ("disk", "rotor", "baseplate", "joint")
#: default bounds: start / factor .. start * factor (then cut to the field's valid range)
DEFAULT_FACTOR = 1.5   # f ~ sqrt(stiffness): +-22 %, inside the pairing gate compare.freq_tol = 0.25


@dataclass(frozen=True)
class Param:
    """One free parameter: ``key`` (``section.field``), start value, bounds, field metadata."""
    key: str
    start: float
    bounds: tuple
    doc: str
    meta: dict

    @property
    def scale(self) -> float:
        """Scale of the solver's variable ``u = p / scale`` (the start, or the upper bound for a zero start)."""
        return abs(self.start) if self.start != 0 else max(abs(self.bounds[1]), 1e-300)


def _field(key: str):
    sec, _, name = key.partition(".")
    if sec not in SECTIONS or not name:
        raise CaseError(f"--params {key}: expected section.field with section one of {', '.join(FIT_SECTIONS)}")
    known = {f.name: f for f in fields(SECTIONS[sec])}
    if name not in known:
        raise CaseError(f"--params {key}: unknown field; allowed in [{sec}]: {', '.join(known)}")
    f = known[name]
    kind = f.metadata["kind"]
    if sec not in FIT_SECTIONS or kind is not float:
        what = {bool: "true/false", str: "a string", int: "an integer setting"}.get(kind, "a setting")
        if sec not in FIT_SECTIONS:
            what = "a model setting"
        raise CaseError(f"--params {key}: not a numeric field ({what}); fit numeric fields of "
                        f"{', '.join(FIT_SECTIONS)}")
    return f


def in_range(meta: dict, value: float) -> bool:
    """Whether ``value`` lies in a field's valid range (open ends respected)."""
    lo, hi = meta["lo"], meta["hi"]
    return not ((lo is not None and (value <= lo if meta["lo_open"] else value < lo))
                or (hi is not None and (value >= hi if meta["hi_open"] else value > hi)))


def _default_bounds(key: str, start: float, meta: dict) -> tuple:
    if start == 0 or not math.isfinite(start):
        raise CaseError(f"--params {key}: start value {start!r} gives no default bounds "
                        f"(start/{DEFAULT_FACTOR:g} .. start*{DEFAULT_FACTOR:g}); give --bounds {key}=LO:HI")
    lo, hi = sorted((start / DEFAULT_FACTOR, start * DEFAULT_FACTOR))
    if meta["hi"] is not None and hi >= meta["hi"]:
        hi = meta["hi"] * (1 - 1e-9) if meta["hi_open"] else meta["hi"]
    if meta["lo"] is not None and lo <= meta["lo"]:
        lo = meta["lo"] + 1e-9 * abs(start) if meta["lo_open"] else meta["lo"]
    return float(lo), float(hi)


def parse_bounds(text: str | None, keys) -> dict:
    """``"disk.E=2e9:3e9,joint.foot=5e-3:20e-3"`` -> ``{key: (lo, hi)}`` (keys must be fitted parameters)."""
    out = {}
    for item in [s.strip() for s in (text or "").split(",") if s.strip()]:
        key, sep, rng = item.partition("=")
        key = key.strip()
        if not sep or key not in keys:
            raise CaseError(f"--bounds {item!r}: expected KEY=LO:HI with KEY one of --params ({', '.join(keys)})")
        try:
            lo, hi = (float(v) for v in rng.split(":"))
        except ValueError:
            raise CaseError(f"--bounds {item!r}: expected KEY=LO:HI with two numbers (SI units)") from None
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise CaseError(f"--bounds {item!r}: expected finite LO < HI")
        out[key] = (lo, hi)
    return out


def parse_params(text: str, case: Case, bounds: str | None = None) -> list:
    """The ``--params`` list with start values from ``case`` and bounds (``--bounds`` or default).

    Parameters
    ----------
    text : str
        Comma-separated ``section.field`` names.
    case : Case
        Start values.
    bounds : str, optional
        ``--bounds`` text (:func:`parse_bounds`).

    Returns
    -------
    list of Param

    Raises
    ------
    CaseError
        Unknown or non-numeric field, a repeated name, bounds outside the field's valid range or not
        around the start, a bound the case refuses (e.g. a foot that does not fit on the plate).
    """
    keys = [k.strip() for k in str(text).split(",") if k.strip()]
    if not keys:
        raise CaseError(f"--params {text!r}: expected a comma-separated list of section.field names")
    if len(set(keys)) != len(keys):
        raise CaseError(f"--params {text!r}: a parameter is named twice")
    given = parse_bounds(bounds, keys)
    out = []
    for key in keys:
        f = _field(key)
        sec, name = key.split(".")
        start = float(getattr(getattr(case, sec), name))
        if math.isnan(start):
            raise CaseError(f"--params {key}: not set in case {case.name!r} (give it with --set {key}=VALUE)")
        meta = dict(f.metadata)
        lo, hi = given.get(key) or _default_bounds(key, start, meta)
        for v in (lo, hi):
            if not in_range(meta, v):
                raise CaseError(f"--bounds {key} = {v!r}: expected {range_text(meta)} (the field's valid range)")
        if not lo <= start <= hi:
            raise CaseError(f"--bounds {key} = {lo!r}:{hi!r}: expected to contain the start {key} = {start!r}")
        for v in (lo, hi):  # cross-checks of the case (foot on the plate, rotor heavier than the disk, ...)
            try:
                case.with_overrides([f"{key}={v!r}"])
            except CaseError as exc:
                raise CaseError(f"--bounds {key} = {v!r}: the case refuses it: {exc}") from None
        out.append(Param(key, start, (float(lo), float(hi)), meta["doc"], meta))
    return out


def case_at(case: Case, params, values) -> Case:
    """``case`` with each parameter set to its value (validated like ``--set``)."""
    return case.with_overrides([f"{p.key}={float(v)!r}" for p, v in zip(params, values)])
