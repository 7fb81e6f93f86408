"""Frequency response functions of either model as labelled arrays (issue 24, part 1).

:func:`frf` builds the model for the case (the reduced one sized for the speed) and returns an
:class:`xarray.DataArray` with dims ``output``, ``input``, ``frequency`` [Hz], complex, with the kind
(receptance m/N, mobility m/(N s), accelerance m/(N s^2)), the units, the speed, the model and the damping
as attributes.  Both models solve directly or by modes (``reduced.frf``, ``fem.frf``); neither imports the other.

Example
-------
>>> from diskxval import load_case
>>> H = frf(load_case("paper"), "base", "reduced", 0.0, ["base:0.037,0.026"], ["base:0.03,0.02"], [100.0, 200.0])
>>> H.dims, H.attrs["units"]
(('output', 'input', 'frequency'), 'm/N')
"""
from __future__ import annotations

import numpy as np

from diskxval.case import Case, CaseError
from diskxval.progress import SILENT, Progress
from diskxval.receptance import KINDS, Damping, Station, as_kind, parse_station

from .models import build_model


def check_stations(case: Case, items, field: str) -> list:
    """Parsed stations, each on the structure: a disk point between the clamp and the rim, a plate point on the
    plate (not in a hole, not off its outline)."""
    from diskxval.plate_geometry import on_plate
    out = [s if isinstance(s, Station) else parse_station(s, field) for s in items]
    if not out:
        raise CaseError(f"{field}: give at least one station")
    d = case.disk
    for s in out:
        if s.part == "disk" and not (d.a <= s.at[0] <= d.b):
            raise CaseError(f"{field} = {s.name!r}: r = {s.at[0]:g} m is off the disk; expected disk.a = {d.a:g} <= r "
                            f"<= disk.b = {d.b:g} m")
        if s.part == "base" and not bool(on_plate(case.baseplate, [s.at[0]], [s.at[1]], 1e-9 * _size(case))[0]):
            raise CaseError(f"{field} = {s.name!r}: (x, y) = ({s.at[0]:g}, {s.at[1]:g}) m is off the baseplate (outside "
                            "its outline or in a hole)")
    return out


def _size(case: Case) -> float:
    from diskxval.plate_geometry import plate_box
    x0, y0, x1, y1 = plate_box(case.baseplate)
    return max(x1 - x0, y1 - y0)


def _frequencies(case: Case, freqs_hz) -> np.ndarray:
    """Frequencies >= 0 Hz, none above the band edge both models resolve (``compare.band_hz`` + 10 %)."""
    from diskxval.band import band_edge_hz
    f = np.asarray(freqs_hz, float).ravel()
    if f.size == 0 or not np.all(np.isfinite(f)) or f.min() < 0:
        raise CaseError(f"freqs_hz = {freqs_hz!r}: expected one or more finite frequencies >= 0 Hz")
    if case.compare.band_hz > 0 and f.max() > band_edge_hz(case):
        raise CaseError(f"frequencies up to {f.max():g} Hz: expected <= {band_edge_hz(case):g} Hz, the band edge both "
                        f"models resolve (compare.band_hz = {case.compare.band_hz:g} Hz + 10 %); raise compare.band_hz "
                        "to go higher")
    return f


#: units of a response per unit support acceleration (base excitation), by kind
SUPPORT_UNITS = {"receptance": "m/(m/s^2)", "mobility": "(m/s)/(m/s^2)", "accelerance": "(m/s^2)/(m/s^2)"}


def _base_excitation(ins, outs, f, response: str) -> bool:
    """Whether the inputs are base excitation (``support:z``, all of them), checked with ``response``."""
    support = [s.part == "support" for s in ins]
    if any(support) and not all(support):
        raise CaseError("inputs: support:z (base excitation, per m/s^2) and forces (per N) cannot share one FRF "
                        "matrix; give them in two calls")
    if response not in ("relative", "absolute"):
        raise CaseError(f"response = {response!r}: expected relative or absolute")
    if response == "absolute" and not all(support):
        raise CaseError("response = 'absolute': only for base excitation (support:z); a force's response is absolute")
    if response == "absolute" and f.min() <= 0:
        raise CaseError("response = 'absolute' at 0 Hz: the supports' own displacement per unit acceleration is "
                        "infinite there; give frequencies > 0")
    return all(support)


def _absolute(H, outs, w):
    """Add the supports' own motion ``-1/w^2`` per unit acceleration to the outputs that translate in ``z`` (every
    point moves with the rigid translation ``r``: disk and plate ``w``, the hub's ``z``)."""
    moves = np.array([s.part in ("disk", "base") or s.dof == "z" for s in outs], float)
    return H - moves[:, None, None] / (w**2)[None, None, :]


def frf(case: Case, system: str, model: str, speed_rpm: float, inputs, outputs, freqs_hz,
        damping: Damping = Damping(), kind: str = "receptance", progress: Progress = SILENT, route: str = "auto",
        built=None, response: str = "relative"):
    """FRF matrix of one model: every output station against every input station.

    Parameters
    ----------
    case : Case
    system : str
        ``"disk"``, ``"base"``, ``"rotor"`` or ``"full"``.
    model : str
        ``"reduced"`` or ``"fem"``.
    speed_rpm : float
        Spin speed [rpm]; the response is in the space-fixed frame (where a head or a gap sensor sits).
    inputs, outputs : sequence of str or diskxval.receptance.Station
        ``disk:r,theta[,z]`` (m, rad), ``base:x,y[,z]`` (m), ``hub:z|x|y|tx|ty``.
    freqs_hz : sequence of float
        Frequencies [Hz], >= 0.
    damping : diskxval.receptance.Damping
        Rayleigh damping added to the model's own bearing dampers.
    kind : str
        ``"receptance"``, ``"mobility"`` or ``"accelerance"``.
    progress : Progress
    route : str
        ``"direct"``, ``"modal"`` (complex-mode superposition: the reduced model's every mode, the FE's projected
        system, :mod:`diskxval.fem.projection`) or ``"auto"`` (modal where the damping has a modal ratio, else
        direct).
    built : object, optional
        ``model`` already built for this case and system (:func:`diskxval.compare.models.build_model`, sized for
        ``speed_rpm``), for a caller that solves it for other things too; else it is built here.
    response : str
        With base excitation (inputs ``support:z``: every support moving in ``z`` with a unit acceleration):
        ``"relative"`` to the supports (the head-disk spacing's view) or ``"absolute"`` (plus the supports' own
        motion; as accelerance, the transmissibility).

    Returns
    -------
    xarray.DataArray
        Complex, dims ``("output", "input", "frequency")``.
    """
    import xarray as xr
    ins, outs = check_stations(case, inputs, "inputs"), check_stations(case, outputs, "outputs")
    f = _frequencies(case, freqs_hz)
    base = _base_excitation(ins, outs, f, response)
    if kind not in KINDS:
        raise CaseError(f"kind = {kind!r}: expected one of {', '.join(KINDS)}")
    case.omega(speed_rpm)
    if route not in ("auto", "direct", "modal"):
        raise CaseError(f"route = {route!r}: expected auto, direct or modal")
    route = ("modal" if damping.modal else "direct") if route == "auto" else route
    m = build_model(case, system, model, progress, speeds_rpm=[speed_rpm]) if built is None else built
    with progress.step(f"{model}: FRF {system} at {speed_rpm:g} rpm, {f.size} frequencies ({route})"):
        if model == "reduced":
            from diskxval.reduced.frf import receptance
            H = receptance(m, speed_rpm, ins, outs, f, damping, route=route)
        else:
            from diskxval.fem.frf import receptance
            H = receptance(m, speed_rpm, ins, outs, f, damping, route=route)
    if base and response == "absolute":
        H = _absolute(H, outs, 2 * np.pi * f)
    values = as_kind(H, 2 * np.pi * f, kind)
    return xr.DataArray(values, dims=("output", "input", "frequency"),
                        coords={"output": [s.name for s in outs], "input": [s.name for s in ins], "frequency": f},
                        attrs={"kind": kind, "units": SUPPORT_UNITS[kind] if base else KINDS[kind][1], "model": model,
                               "system": system, "speed_rpm": float(speed_rpm), "damping": damping.text,
                               "frame": "space-fixed", "route": route,
                               "input_kind": "support acceleration" if base else "force",
                               "response": response if base else "absolute"})


def unbalance(case: Case, system: str, model: str, speeds_rpm, outputs, me: float = 0.0, couple: float = 0.0,
              damping: Damping = Damping(), progress: Progress = SILENT):
    """Synchronous response to a hub unbalance over a speed range (run-out at the head, the hub's orbit).

    Parameters
    ----------
    case : Case
    system : str
        ``"rotor"`` or ``"full"`` (a spindle to carry the unbalance).
    model : str
        ``"reduced"`` or ``"fem"``.
    speeds_rpm : sequence of float
    outputs : sequence of str or diskxval.receptance.Station
    me : float
        Static unbalance [kg m] (mass times its radius).
    couple : float
        Couple unbalance [kg m^2] (the disk's principal axis tilted).
    damping : diskxval.receptance.Damping
        Rayleigh damping added to the bearing dampers.
    progress : Progress

    Returns
    -------
    xarray.DataArray
        Complex amplitudes [m] (translations) or [rad] (hub tilts), dims ``("output", "speed_rpm")``, in the
        space-fixed frame: a point reads ``Re(X e^{i W t})``.

    Example
    -------
    >>> from diskxval import load_case
    >>> X = unbalance(load_case("paper"), "rotor", "reduced", [1000.0, 2000.0], ["hub:x", "hub:y"], me=1e-6)
    >>> X.dims, bool(abs(X.values[0, 1]) > abs(X.values[0, 0]))     # grows as W^2 far below resonance
    (('output', 'speed_rpm'), True)
    """
    import xarray as xr
    outs = check_stations(case, outputs, "outputs")
    s = np.asarray(speeds_rpm, float).ravel()
    if s.size == 0:
        raise CaseError("speeds_rpm: give at least one speed")
    for v in s:
        case.omega(float(v))
    if not (me >= 0 and couple >= 0 and me + couple > 0):
        raise CaseError(f"me = {me!r}, couple = {couple!r}: expected unbalances >= 0 [kg m, kg m^2], not both 0")
    m = build_model(case, system, model, progress, speeds_rpm=list(s))
    with progress.step(f"{model}: unbalance response {system}, {s.size} speeds"):
        if model == "reduced":
            from diskxval.reduced.frf import unbalance as solve
        else:
            from diskxval.fem.frf import unbalance as solve
        X = solve(m, s, outs, me, damping, couple)
    return xr.DataArray(X, dims=("output", "speed_rpm"), coords={"output": [o.name for o in outs], "speed_rpm": s},
                        attrs={"kind": "unbalance response", "units": "m (translations), rad (hub tilts)",
                               "me_kgm": float(me), "couple_kgm2": float(couple), "model": model, "system": system,
                               "damping": damping.text, "frame": "space-fixed"})
