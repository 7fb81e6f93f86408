"""Half-sine base shock of either model as a labelled time history (issue 24).

:func:`shock` builds the model, forms its inertial load of a rigid support motion (``reduced.base_motion`` or
``fem.base_motion``: ``M r``), and integrates the relative motion ``M q'' + (C + G) q' + K q = -(M r) a(t)`` by
complex-mode superposition (:func:`diskxval.shock.shock_response`): the reduced model on its own dense matrices,
the FE on its projection (:func:`diskxval.fem.projection.projected_system`: rest modes to about ``fmax``, their
spin and damper corrections and the static response to ``M r``, so the quasi-static residual is the FE's own).
The roots kept are those below ``fmax_hz`` (or the ``n_modes`` lowest) plus the static share of the rest.

Example
-------
>>> from diskxval import load_case
>>> from diskxval.receptance import Damping
>>> w = shock(load_case("paper"), "base", "reduced", 0.0, ["base:0.037,0.026"], 300.0, 1e-3, 5e-3, 2e-5,
...           Damping(zeta=0.01), 5000.0)
>>> w.dims, w.attrs["units"], bool(w.attrs["peak_m"][0] < 0)      # the plate lags the support: first dip down
(('output', 'time'), 'm', True)
"""
from __future__ import annotations

import numpy as np

from diskxval.case import Case, CaseError
from diskxval.progress import SILENT, Progress
from diskxval.receptance import Damping, station_rows
from diskxval.shock import check_time_step, half_sine, shock_response
from diskxval.threads import single_threaded_blas

from .frf import check_stations
from .models import build_model

TOP_MODES = 5     #: modes named per output: the largest contributions to its peak
MAX_SAMPLES = 2_000_000   #: time samples at most (the outputs' histories; each mode's is made twice)


def check_damping(case: Case, system: str, damping: Damping) -> None:
    """Refuse a shock with nothing to damp it (no added damping on a system without dampers of its own).

    The modal superposition holds undamped too, but the time history then rings for ever and the modes' shares of
    the peak depend on where the record stops; a shock analysis states its damping (docs/shock.md).

    Example
    -------
    >>> from diskxval import load_case
    >>> check_damping(load_case("paper"), "base", Damping())
    Traceback (most recent call last):
    ...
    diskxval.errors.CaseError: damping none: system base has no dampers of its own (rotor.cz, cr, ctheta are 0 or absent), so nothing would damp its modes; give modal:zeta (e.g. modal:0.01) or rayleigh:alpha,beta
    """
    if damping.modal or damping.alpha or damping.beta:
        return
    r = case.rotor
    if system in ("rotor", "full") and any(v > 0 for v in (r.cz, r.cr, r.ctheta)):
        return
    raise CaseError(f"damping none: system {system} has no dampers of its own (rotor.cz, cr, ctheta are 0 or absent),"
                    " so nothing would damp its modes; give modal:zeta (e.g. modal:0.01) or rayleigh:alpha,beta")


def check_run(case: Case, system: str, model: str, t_end_s: float, dt_s: float) -> None:
    """Refuse, before any model is built, what :func:`shock` would refuse after: a baseplate without supports
    (nothing carries the support motion to it) and a record of more than :data:`MAX_SAMPLES` steps.  (A modal
    baseplate file without participation factors is refused by :mod:`diskxval.reduced.base_motion` when read.)

    Example
    -------
    >>> from diskxval import load_case
    >>> check_run(load_case("paper"), "full", "reduced", 0.02, 1e-5)
    >>> check_run(load_case("paper"), "full", "reduced", 1.0, 1e-7)
    Traceback (most recent call last):
    ...
    diskxval.errors.CaseError: t_end / dt = 1e+07 steps: expected at most 2000000 (a longer step or a shorter record)
    """
    p = case.baseplate
    if system in ("base", "full") and (p.edges == "FFFF" if p.shape == "rectangle" else not p.supports):
        raise CaseError(f"system {system}: the baseplate has no supports (baseplate.edges / supports), so no support "
                        "motion reaches it; give it supports")
    steps = t_end_s / dt_s
    if steps > MAX_SAMPLES:
        raise CaseError(f"t_end / dt = {steps:.3g} steps: expected at most {MAX_SAMPLES} (a longer step or a shorter "
                        "record)")


def _system_of(model: str, m, speed_rpm: float, fmax_hz: float, load: np.ndarray, B: np.ndarray):
    """``(M, C, G, K, load, B_out, classify)`` dense: the reduced model's own, or the FE's projection on its modes;
    ``classify`` names each root's family (modal damping per family)."""
    if model == "reduced":
        from diskxval.reduced.frf import classifier
        M, C, G, K = m.matrices(speed_rpm)
        return M, C, G, K, load, B, classifier(m)
    from diskxval.fem.frf import classifier
    from diskxval.fem.projection import projected_system
    p = projected_system(m, speed_rpm, fmax_hz, load[:, None])
    return p.M, p.C, p.G, p.K, p.Q.T @ load, p.rows(B), classifier(m, p.Q)


def _influence(model: str, m) -> np.ndarray:
    if model == "reduced":
        from diskxval.reduced.base_motion import influence_load
    else:
        from diskxval.fem.base_motion import influence_load
    return influence_load(m)


def shock(case: Case, system: str, model: str, speed_rpm: float, outputs, amplitude_g: float, duration_s: float,
          t_end_s: float, dt_s: float, damping: Damping = Damping(zeta=0.01), fmax_hz: float = 5000.0,
          n_modes: int | None = None, residual: bool = True, progress: Progress = SILENT, built=None):
    """Relative displacement at the outputs under a half-sine support shock in ``z``.

    Parameters
    ----------
    case : Case
    system : str
        ``"disk"``, ``"base"``, ``"rotor"`` or ``"full"``.
    model : str
        ``"reduced"`` or ``"fem"``.
    speed_rpm : float
        Spin speed [rpm] (gyroscopic, complex modes when > 0); space-fixed frame.
    outputs : sequence of str or diskxval.receptance.Station
    amplitude_g, duration_s : float
        The pulse: peak [g] and duration [s] (the standard's 1 ms 300 g, the paper's 2 ms 50 g).
    t_end_s, dt_s : float
        Record length and uniform time step [s] (``dt <= 1 / (10 fmax)``).
    damping : diskxval.receptance.Damping
        Modal ratio and/or Rayleigh terms added to the bearing dampers.
    fmax_hz : float
        Roots with ``|Im lambda| <= 2 pi fmax`` are kept (and the FE's projection is sized to it).
    n_modes : int, optional
        Keep the ``n_modes`` lowest modes instead (``fmax_hz`` still sizes the FE's projection).
    residual : bool
        Add the left-out roots' quasi-static share.
    progress : Progress
    built : object, optional
        ``model`` already built for this case and system.

    Returns
    -------
    xarray.DataArray
        Relative displacement [m] (hub tilts [rad]), dims ``("output", "time")``, with the input acceleration as the
        coordinate ``input_accel`` [m/s^2]; attrs ``peak_m``, ``peak_time_s`` (per output), ``modes_used`` and
        ``top_modes`` (per output: frequency, contribution, share of the peak).
    """
    import xarray as xr
    outs = check_stations(case, outputs, "outputs")
    case.omega(speed_rpm)
    half_sine(0.0, amplitude_g, duration_s)                   # the pulse's own checks
    if not (np.isfinite(t_end_s) and t_end_s > 0):
        raise CaseError(f"t_end = {t_end_s!r}: expected a record length > 0 [s]")
    if not (np.isfinite(fmax_hz) and fmax_hz > 0):
        raise CaseError(f"fmax = {fmax_hz!r}: expected a frequency > 0 [Hz]")
    check_time_step(dt_s, fmax_hz, duration_s)
    check_damping(case, system, damping)
    check_run(case, system, model, t_end_s, dt_s)
    t = dt_s * np.arange(int(np.floor(t_end_s / dt_s + 1e-9)) + 1)
    a = half_sine(t, amplitude_g, duration_s)
    m = build_model(case, system, model, progress, speeds_rpm=[speed_rpm]) if built is None else built
    B = station_rows(m.observer, outs, m.ndof)
    with progress.step(f"{model}: half-sine shock {system} at {speed_rpm:g} rpm, {t.size} steps"), \
            single_threaded_blas():   # dense work of a few hundred DOFs and the projection's thin products
        M, C, G, K, load, Bq, classify = _system_of(model, m, speed_rpm, fmax_hz, _influence(model, m), B)
        r = shock_response(M, C, G, K, load, Bq, t, a, damping, None if n_modes else fmax_hz, n_modes, residual,
                           classify)
    names = [s.name for s in outs]
    return xr.DataArray(r.y, dims=("output", "time"), coords={"output": names, "time": t, "input_accel": ("time", a)},
                        attrs={"units": "m", "quantity": "relative displacement (to the moving supports)",
                               "model": model, "system": system, "speed_rpm": float(speed_rpm),
                               "amplitude_g": float(amplitude_g), "duration_s": float(duration_s),
                               "damping": damping.text, "frame": "space-fixed", "fmax_hz": float(fmax_hz),
                               "residual": bool(residual), "modes_used": int(r.frequency_hz.size),
                               "peak_m": [float(v) for v in r.peak], "peak_time_s": [float(v) for v in r.peak_time],
                               "top_modes": [r.top_modes(k, TOP_MODES) for k in range(len(outs))]})
