"""The FE model's frequency response (issue 24): by direct solution, one sparse complex LU per frequency, or by the
fast modal route on the projected system (:mod:`diskxval.fem.projection`).

``(1 + i w beta) K - w^2 M + i w (C + G + alpha M)`` is complex and, spinning, not symmetric, so each frequency
takes SciPy's SuperLU on the symmetric fill-reducing ordering, after scaling every DOF by ``|K_ii|^-1/2``: the
Argyris DOFs (``w``, slopes, curvatures) differ in scale by many orders, and unscaled a threshold pivot leaves
the ordering (measured on the paper plate, 9297 DOFs: 35 s and 32x the fill unscaled, 0.1 s scaled; backward
error ~1e-21).  The rows that place a force and read a response are the model's observer's.  The reference
route: exact up to the mesh.  The modal route solves once: the model projected on its rest modes to about twice
the highest frequency, their spin and damper corrections and the static responses to the inputs, then
complex-mode superposition of that small system (:func:`diskxval.receptance.modal_response`, every root, a modal
damping ratio per family where given).

Example
-------
>>> from diskxval import fem, load_case
>>> from diskxval.receptance import parse_station
>>> model = fem.build(load_case("paper", ["fem.mesh_size=8e-3"]), "base")
>>> at = [parse_station("base:0.037,0.026")]
>>> bool(receptance(model, 0.0, at, at, [0.0])[0, 0, 0].real > 0)
True
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla

from diskxval.band import FORCED_RESPONSE_SPAN
from diskxval.errors import CaseError
from diskxval.mode_family import classifier as family_classifier
from diskxval.receptance import Damping, direct_response, modal_response, station_rows, unbalance_response

from .base_motion import influence_load
from .dofscale import scale_factors, scaled
from .projection import projected_system


def _scaled_lu(K):
    """``A -> solve`` with ``A`` scaled by ``s = |diag K|^-1/2`` on both sides (``A^-1 = S (S A S)^-1 S``), the DOF
    scaling of every FE solve (:mod:`diskxval.fem.dofscale`)."""
    s = scale_factors(K)

    def factor(A):
        lu = sla.splu(sp.csc_matrix(scaled(A, s)), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.1,
                      options={"SymmetricMode": True})
        return lambda B: s[:, None] * lu.solve(np.ascontiguousarray(s[:, None] * B))
    return factor


def classifier(model, Q=None):
    """``X -> family keys`` of the model's modes (``X`` on the basis ``Q``, or full vectors), for modal damping per
    family (:func:`diskxval.mode_family.classifier`)."""
    return family_classifier(model.observer, model.case.disk, model.kinetic, model.disk is not None, Q)


def receptance(model, speed_rpm: float, inputs, outputs, freqs_hz, damping: Damping = Damping(),
               route: str = "direct") -> np.ndarray:
    """``H[out, in, k]`` [m/N] of an FE model at ``speed_rpm`` and the frequencies ``freqs_hz`` [Hz].

    Parameters
    ----------
    model : diskxval.fem.model.FEModel
    speed_rpm : float
    inputs, outputs : sequence of diskxval.receptance.Station
    freqs_hz : sequence of float
    damping : diskxval.receptance.Damping
    route : str
        ``"direct"`` (one sparse LU per frequency) or ``"modal"`` (the projected system's modes).

    Returns
    -------
    ndarray of complex, shape (len(outputs), len(inputs), len(freqs_hz))
    """
    if route not in ("direct", "modal"):
        raise CaseError(f"route = {route!r}: expected direct or modal")
    M, C, G, K = model.matrices(speed_rpm)
    B_in = station_rows(model.observer, inputs, model.ndof, support=lambda: -influence_load(model))
    B_out = station_rows(model.observer, outputs, model.ndof)
    w = 2 * np.pi * np.asarray(freqs_hz, float)
    if route == "modal":
        p = projected_system(model, speed_rpm, FORCED_RESPONSE_SPAN * float(np.max(freqs_hz)), B_in.T)
        return modal_response(p.M, p.C, p.G, p.K, p.rows(B_in), p.rows(B_out), w, damping,
                              classify=classifier(model, p.Q))
    return direct_response(M, C, G, K, B_in, B_out, w, damping, _scaled_lu(K))


def unbalance(model, speeds_rpm, outputs, me: float, damping: Damping = Damping(), couple: float = 0.0) -> np.ndarray:
    """Synchronous response [m] of the outputs to a hub unbalance, static ``me`` [kg m] and couple ``couple``
    [kg m^2], at each speed (complex amplitudes, :func:`diskxval.receptance.unbalance_response`), shape
    (len(outputs), len(speeds_rpm))."""
    sp = model.observer.spindle()
    if sp is None:
        raise CaseError(f"unbalance: system {model.system!r} has no spindle (systems rotor, full)")
    B_out = station_rows(model.observer, outputs, model.ndof)
    hub = sp.toarray()
    K0 = model.matrices(0.0)[3]
    return unbalance_response(model.matrices, hub, B_out, speeds_rpm, me, damping, _scaled_lu(K0), couple)
