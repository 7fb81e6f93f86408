"""The reduced model's frequency response by direct solution (issue 24): its dense matrices, one LU per frequency.

The rows that place a force and read a response are the model's observer's, the ones its mode shapes are read
with; the solve is :func:`diskxval.receptance.direct_response`'s.

Example
-------
>>> from diskxval import load_case, reduced
>>> from diskxval.receptance import parse_station
>>> model = reduced.build(load_case("paper"), "base")
>>> H = receptance(model, 0.0, [parse_station("base:0.037,0.026")], [parse_station("base:0.037,0.026")], [0.0])
>>> H.shape, bool(H[0, 0, 0].real > 0)          # a point's static compliance is positive
((1, 1, 1), True)
"""
from __future__ import annotations

import numpy as np
import scipy.linalg as la

from diskxval.errors import CaseError

from diskxval.mode_family import classifier as family_classifier
from diskxval.receptance import (Damping, direct_response, modal_response, station_rows,
                                 unbalance_response)
from diskxval.threads import single_threaded_blas

from .base_motion import influence_load


def _dense_lu(A):
    lu = la.lu_factor(A, check_finite=False)
    return lambda B: la.lu_solve(lu, B, check_finite=False)


def classifier(model):
    """``X -> family keys`` of the model's modes, for modal damping per family
    (:func:`diskxval.mode_family.classifier`)."""
    from .energy import kinetic_shares
    return family_classifier(model.observer, model.case.disk, lambda V: kinetic_shares(model.assembly, model.case, V),
                             "disk" in model.assembly.slices)


def receptance(model, speed_rpm: float, inputs, outputs, freqs_hz, damping: Damping = Damping(),
               route: str = "direct", keep_hz: float | None = None, residual: bool = True) -> np.ndarray:
    """``H[out, in, k]`` [m/N] of a reduced model at ``speed_rpm`` and the frequencies ``freqs_hz`` [Hz].

    Parameters
    ----------
    model : diskxval.reduced.ReducedModel
    speed_rpm : float
    inputs, outputs : sequence of diskxval.receptance.Station
    freqs_hz : sequence of float
    damping : diskxval.receptance.Damping
        Rayleigh damping added to the model's bearing dampers (and, route ``"modal"``, a modal damping ratio).
    route : str
        ``"direct"`` (one LU per frequency) or ``"modal"`` (complex-mode superposition,
        :func:`diskxval.receptance.modal_response`: every mode, or those to ``keep_hz`` plus the ``residual``).
    keep_hz : float, optional
    residual : bool

    Returns
    -------
    ndarray of complex, shape (len(outputs), len(inputs), len(freqs_hz))
    """
    model._check_range(speed_rpm)   # the automatic sizes hold for their speed range only
    M, C, G, K = model.matrices(speed_rpm)
    B_in = station_rows(model.observer, inputs, model.ndof, support=lambda: -influence_load(model))
    B_out = station_rows(model.observer, outputs, model.ndof)
    w = 2 * np.pi * np.asarray(freqs_hz, float)
    with single_threaded_blas():
        if route == "modal":
            return modal_response(M, C, G, K, B_in, B_out, w, damping, keep_hz, residual, classifier(model))
        if route != "direct":
            raise CaseError(f"route = {route!r}: expected direct or modal")
        return direct_response(M, C, G, K, B_in, B_out, w, damping, _dense_lu)


def unbalance(model, speeds_rpm, outputs, me: float, damping: Damping = Damping(), couple: float = 0.0) -> np.ndarray:
    """Synchronous response [m] of the outputs to a hub unbalance, static ``me`` [kg m] and couple ``couple``
    [kg m^2], at each speed (complex amplitudes, :func:`diskxval.receptance.unbalance_response`), shape
    (len(outputs), len(speeds_rpm))."""
    for s in speeds_rpm:
        model._check_range(s)
    sp = model.observer.spindle()
    if sp is None:
        raise CaseError(f"unbalance: system {model.system!r} has no spindle (systems rotor, full)")
    B_out = station_rows(model.observer, outputs, model.ndof)
    hub = sp
    with single_threaded_blas():
        return unbalance_response(model.matrices, hub, B_out, speeds_rpm, me, damping, _dense_lu, couple)
