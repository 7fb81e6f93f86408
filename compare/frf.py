"""Frequency response functions of either model as labelled arrays (issue 24, part 1).

:func:`frf` builds the model for the case (the reduced one sized for the speed) and returns an
:class:`xarray.DataArray` with dims ``output``, ``input``, ``frequency`` [Hz], complex, with the kind
(receptance m/N, mobility m/(N s), accelerance m/(N s^2)), the units, the speed, the model and the damping
as attributes.  Both models solve directly (``reduced.frf``, ``fem.frf``); neither imports the other.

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


def _stations(items, field: str) -> list:
    out = [s if isinstance(s, Station) else parse_station(s, field) for s in items]
    if not out:
        raise CaseError(f"{field}: give at least one station")
    return out


def frf(case: Case, system: str, model: str, speed_rpm: float, inputs, outputs, freqs_hz,
        damping: Damping = Damping(), kind: str = "receptance", progress: Progress = SILENT, route: str = "auto",
        built=None):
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
        ``"direct"``, ``"modal"`` (the reduced model: complex-mode superposition over every mode) or ``"auto"``
        (modal where the damping has a modal ratio, else direct). The FE solves directly.
    built : object, optional
        ``model`` already built for this case and system (:func:`diskxval.compare.models.build_model`, sized for
        ``speed_rpm``), for a caller that solves it for other things too; else it is built here.

    Returns
    -------
    xarray.DataArray
        Complex, dims ``("output", "input", "frequency")``.
    """
    import xarray as xr
    ins, outs = _stations(inputs, "inputs"), _stations(outputs, "outputs")
    f = np.asarray(freqs_hz, float).ravel()
    if f.size == 0 or not np.all(np.isfinite(f)) or f.min() < 0:
        raise CaseError(f"freqs_hz = {freqs_hz!r}: expected one or more finite frequencies >= 0 Hz")
    if kind not in KINDS:
        raise CaseError(f"kind = {kind!r}: expected one of {', '.join(KINDS)}")
    case.omega(speed_rpm)
    if route not in ("auto", "direct", "modal"):
        raise CaseError(f"route = {route!r}: expected auto, direct or modal")
    route = ("modal" if damping.zeta else "direct") if route == "auto" else route
    if model == "fem" and route == "modal":
        raise CaseError(f"damping {damping.text!r} with the FE: its modal route (needed for a modal damping ratio) is "
                        "not built yet; give Rayleigh damping (rayleigh:alpha,beta) or model = reduced")
    m = build_model(case, system, model, progress, speeds_rpm=[speed_rpm]) if built is None else built
    with progress.step(f"{model}: FRF {system} at {speed_rpm:g} rpm, {f.size} frequencies ({route})"):
        if model == "reduced":
            from diskxval.reduced.frf import receptance
            H = receptance(m, speed_rpm, ins, outs, f, damping, route=route)
        else:
            from diskxval.fem.frf import receptance
            H = receptance(m, speed_rpm, ins, outs, f, damping)
    values = as_kind(H, 2 * np.pi * f, kind)
    return xr.DataArray(values, dims=("output", "input", "frequency"),
                        coords={"output": [s.name for s in outs], "input": [s.name for s in ins], "frequency": f},
                        attrs={"kind": kind, "units": KINDS[kind][1], "model": model, "system": system,
                               "speed_rpm": float(speed_rpm), "damping": damping.text, "frame": "space-fixed",
                               "route": route})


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
    outs = _stations(outputs, "outputs")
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
