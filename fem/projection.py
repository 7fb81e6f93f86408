"""The FE model projected on its low modes plus static corrections: a small dense system for fast forced response.

An FE FRF by direct solution costs one sparse complex factorisation per frequency.  The fast route solves once:
the Rayleigh-Ritz basis ``Q`` of the rest modes and their spin, gyroscopic and damper corrections
(:class:`diskxval.fem.gyroscopic.RestBasis`, frequencies within 1e-6 of the direct sparse solve up to 10000 rpm)
is widened by the **static responses to the loads**, ``K(Omega)^-1 F`` (modal truncation augmentation: Dickens,
Nakagawa & Wittbrodt, *Comput. Struct.* 62, 1997), and ``M``-orthonormalised.  On ``Q`` the system is
``q = Q y``, ``y'' + Q^T (C + G) Q y' + Q^T K Q y = Q^T F``; since ``K^-1 F`` lies in the span, the projected
solution is exact at ``w = 0`` (Galerkin is exact for a solution in its space), and its modes are the FE's to
the basis's accuracy below the band.  Complex-mode superposition of this small system
(:func:`diskxval.receptance.modal_response`, every root) then gives the FRF at any number of frequencies, and a
modal damping ratio per mode.

Example
-------
>>> import numpy as np
>>> from diskxval import fem, load_case
>>> model = fem.build(load_case("paper", ["fem.mesh_size=8e-3"]), "base")
>>> F = np.zeros((model.ndof, 1)); F[0, 0] = 1.0
>>> p = projected_system(model, 0.0, 3000.0, F)
>>> bool(np.allclose(p.M, np.eye(p.size)))                 # M-orthonormal basis
True
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla

from .dofscale import scale_factors, scaled


@dataclass(frozen=True)
class ProjectedSystem:
    """``M, C, G, K`` (dense, ``size x size``) of the FE system on the basis ``Q`` (``ndof x size``): ``q = Q y``."""
    M: np.ndarray
    C: np.ndarray
    G: np.ndarray
    K: np.ndarray
    Q: np.ndarray
    n_modes: int

    @property
    def size(self) -> int:
        """Basis vectors."""
        return self.Q.shape[1]

    def rows(self, B: np.ndarray) -> np.ndarray:
        """Station rows of the full model (``n x ndof``) on the basis (``n x size``)."""
        return np.asarray(B @ self.Q)


def _static(K, M, F: np.ndarray) -> np.ndarray:
    """``(K + e M)^-1 F`` with ``e`` a 1e-8 share of ``K``'s scale: the static response, defined also for a free-free
    (floating) structure, whose rigid-body modes the basis holds already; scaled per DOF like every FE solve."""
    s = scale_factors(K)
    Ks, Ms = scaled(K, s), scaled(M, s)
    e = 1e-8 * float(np.abs(Ks.diagonal()).mean()) / max(float(np.abs(Ms.diagonal()).mean()), 1e-300)
    lu = sla.splu(sp.csc_matrix(Ks + e * Ms), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.1,
                  options={"SymmetricMode": True})
    return s[:, None] * lu.solve(np.ascontiguousarray(s[:, None] * F))


def projected_system(model, speed_rpm: float, fmax_hz: float, loads: np.ndarray | None = None) -> ProjectedSystem:
    """The FE ``model`` at ``speed_rpm`` projected on its modes to about ``fmax_hz`` and the static responses to
    ``loads``.

    Parameters
    ----------
    model : diskxval.fem.model.FEModel
    speed_rpm : float
    fmax_hz : float
        The highest frequency the forced response is wanted at [Hz]; the basis holds twice the rest modes below
        it (``RestBasis`` takes ``2 k`` modes for ``k`` wanted) and their corrections.
    loads : ndarray, shape (ndof, n), optional
        Force patterns (the inputs' rows transposed, an inertial load): their static responses join the basis.

    Returns
    -------
    ProjectedSystem
    """
    k = max(model.band_count(float(fmax_hz)) + 1, 4)
    rb = model.rest_basis(k)
    M, C, G, K = model.matrices(speed_rpm)
    Q = rb.Q
    if loads is not None and np.size(loads):
        X = _static(K, M, np.asarray(loads, float).reshape(model.ndof, -1))
        X = X - Q @ (Q.T @ (M @ X))                       # the part the modes miss (Q is M-orthonormal)
        norms = np.sqrt(np.abs(np.einsum("ij,ij->j", X, M @ X)))
        big = norms > 1e-10 * max(norms.max(initial=0.0), 1e-300)
        X = X[:, big] / norms[big]
        ev, U = np.linalg.eigh(X.T @ (M @ X))
        keep = ev > 1e-12 * ev.max(initial=0.0)
        Q = np.column_stack([Q, X @ (U[:, keep] / np.sqrt(ev[keep]))]) if keep.any() else Q
    MQ = M @ Q

    def reduce(A, sym: bool):
        R = Q.T @ (A @ Q)
        return 0.5 * (R + R.T) if sym else 0.5 * (R - R.T)
    return ProjectedSystem(M=0.5 * (Q.T @ MQ + MQ.T @ Q), C=reduce(C, True), G=reduce(G, False), K=reduce(K, True),
                           Q=Q, n_modes=k)
