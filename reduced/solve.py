"""State-space eigen-solution of ``M q'' + (C + G) q' + K q = 0`` (paper eq. 26).

Per decoupled DOF group (``reduced.assemble``) the mass is factored once:
``q = T u`` with ``T = S L^-T``, ``S`` the diagonal scaling ``diag(M)^-1/2`` and
``L L^T = S M S`` (so ``T^T M T = I``); the speed-independent blocks are
transformed once too, and at a speed only ``K^ = K^0 + Omega^2 K^2``,
``G^ = Omega G^1`` are formed.  Then:

* ``G = C = 0`` (standing, undamped): ``eigh(K^)``, ``lambda = i sqrt(mu)``.
* ``C = 0``, ``K^ = L_K L_K^T`` positive definite (gyroscopic, below divergence): with
  ``x = (L_K^T u, u')`` the first-order form is ``x' = A x``, ``A = [[0, L_K^T], [-L_K, -G^]]``
  real skew, so ``-iA`` is Hermitian and one ``eigh`` gives every ``omega`` real (exact to
  round-off, no spurious damping); ``u = L_K^-T x_top``.
* otherwise: ``numpy.linalg.eig`` of ``[[0, I], [-K^, -(C^ + G^)]]``.

Kept roots: ``Im(lambda) > 0``; a real root pair ``+-s`` of an undamped system
keeps ``+s`` (the divergent one); damped real roots are all kept; numerically zero
roots (rigid bodies, ``|lambda| < 1e-7 max|lambda|``) come as Jordan pairs and
keep half (an orthonormal set).  Displacement parts are scaled to ``v^H M v = 1``.
"""
from __future__ import annotations

import numpy as np
import scipy.linalg as sla

ZERO_TOL = 1e-7
SUBSET_MIN = 40   #: group size from which a band-limited solve computes only the band's roots (below: numpy's call)


def _undamped(w):
    """``lambda = -sigma + i omega`` with ``sigma = +0`` exactly (so damping ratios print as 0, not -0)."""
    lam = np.empty(len(w), complex)
    lam.real, lam.imag = -0.0, w
    return lam


class GroupSolver:
    """Eigen-solver of one decoupled group with its mass factorisation cached.

    Parameters
    ----------
    M, C, G1, K0, K2 : ndarray
        Group blocks: mass, damping, gyroscopic per unit ``Omega``, stiffness at rest,
        stiffness per unit ``Omega^2``.
    """

    def __init__(self, M, C, G1, K0, K2):
        n = M.shape[0]
        s = 1.0 / np.sqrt(np.diag(M))
        L = np.linalg.cholesky(s[:, None] * M * s[None])
        self.T = s[:, None] * sla.solve_triangular(L.T, np.eye(n), lower=False)  # q = T u
        tr = lambda A: self.T.T @ A @ self.T
        self.n = n
        self.K0, self.K2 = tr(K0), tr(K2)
        self.K0, self.K2 = 0.5 * (self.K0 + self.K0.T), 0.5 * (self.K2 + self.K2.T)
        G = tr(G1)
        self.G1 = 0.5 * (G - G.T)
        self.C = tr(C)
        self.damped = bool(np.any(C))
        self.gyro = bool(np.any(G1))

    def solve(self, omega: float, wmax: float | None = None):
        """Roots ``lambda`` (Im >= 0) and displacement vectors ``V`` (``v^H M v = 1``) at ``omega``.

        ``wmax`` [rad/s]: in the gyroscopic Hermitian route, only the roots up to it (LAPACK's bisection and
        inverse iteration on the tridiagonal form, ``?heevx``): the reduction still costs ``O(n^3)``, the
        eigenvectors are those of the band's roots alone (benchmarks/bench_reduced.py --auto measures the
        gain).  The other routes return every root (callers cut at ``wmax``).
        """
        n = self.n
        K = self.K0 + omega**2 * self.K2
        if not self.damped and (omega == 0 or not self.gyro):
            mu, U = np.linalg.eigh(K)
            lam = np.where(mu >= 0, _undamped(np.sqrt(np.abs(mu))), np.sqrt(np.abs(mu)) + 0j)
            scale = np.abs(lam).max() if n else 1.0
            lam = np.where(np.abs(lam) < ZERO_TOL * scale, _undamped(np.zeros(n)), lam)
            return lam, (self.T @ U).astype(complex)
        G = omega * self.G1
        if not self.damped:
            try:
                Lk = np.linalg.cholesky(K)
            except np.linalg.LinAlgError:  # K not positive definite: general form below
                Lk = None
            if Lk is not None:
                H = np.zeros((2 * n, 2 * n), complex)  # H = -i A, A = [[0, Lk^T], [-Lk, -G]] real skew
                H[:n, n:] = -1j * Lk.T
                H[n:, :n] = 1j * Lk
                H[n:, n:] = 1j * G
                if wmax is not None and n >= SUBSET_MIN:
                    w, X = sla.eigh(H, driver="evx", subset_by_value=(0.0, wmax), check_finite=False)
                else:
                    w, X = np.linalg.eigh(H)
                keep = w > 0
                U = np.linalg.solve(Lk.T, X[:n, keep])  # tiny groups: scipy's wrapper costs more than the solve
                return _undamped(w[keep]), self._vectors(U)
        A = np.zeros((2 * n, 2 * n))
        A[:n, n:] = np.eye(n)
        A[n:, :n] = -K
        A[n:, n:] = -(self.C + G)
        ev, X = np.linalg.eig(A)
        return self._select(ev, X[:n])

    def frequencies(self, omega: float) -> np.ndarray:
        """``|Im lambda|`` [rad/s] of the kept roots, ascending, without eigenvectors (the sizing's checks)."""
        n = self.n
        K = self.K0 + omega**2 * self.K2
        if not self.damped and (omega == 0 or not self.gyro):
            return np.sort(np.sqrt(np.abs(np.linalg.eigvalsh(K))))
        if not self.damped:
            try:
                Lk = np.linalg.cholesky(K)
            except np.linalg.LinAlgError:
                Lk = None
            if Lk is not None:
                H = np.zeros((2 * n, 2 * n), complex)
                H[:n, n:] = -1j * Lk.T
                H[n:, :n] = 1j * Lk
                H[n:, n:] = 1j * omega * self.G1
                w = np.linalg.eigvalsh(H)
                return w[w > 0]
        lam, _ = self.solve(omega)
        return np.sort(np.abs(lam.imag))

    def _vectors(self, U):
        """``T U`` with unit mass norm (``T^T M T = I`` so ``v^H M v = u^H u``)."""
        U = U / np.linalg.norm(U, axis=0)
        return self.T @ U

    def _select(self, ev, U):
        """Keep one root per mode from a general eigen-solution (module docstring)."""
        scale = np.abs(ev).max() if ev.size else 1.0
        tol = ZERO_TOL * scale
        zero = np.abs(ev) < tol
        real = (np.abs(ev.imag) <= tol) & ~zero
        keep = ev.imag > tol
        keep |= real if self.damped else real & (ev.real > 0)
        lam = list(ev[keep])
        Uk = U[:, keep]
        if np.any(zero):  # Jordan pairs of rigid modes: one orthonormal vector each
            u, _, _ = np.linalg.svd(U[:, zero], full_matrices=False)
            rank = max(1, int(np.count_nonzero(zero)) // 2)
            Uk = np.hstack([Uk, u[:, :rank]])
            lam += [0j] * rank
        return np.asarray(lam, complex), self._vectors(Uk)


class Solver:
    """All groups of an assembly, factored once; ``solve(omega)`` per speed."""

    def frequencies(self, omega: float) -> np.ndarray:
        """Every group's :meth:`GroupSolver.frequencies` [rad/s], ascending."""
        return np.sort(np.concatenate([gs.frequencies(omega) for gs in self.solvers]))

    def __init__(self, assembly):
        a = assembly
        self.ndof = a.ndof
        self.groups = a.groups
        self.solvers = []
        for g in a.groups:
            ix = np.ix_(g, g)
            self.solvers.append(GroupSolver(a.M[ix], a.C[ix], a.G1[ix], a.K0[ix], a.K2[ix]))

    def solve(self, omega: float, wmax: float | None = None):
        """Roots and full-size displacement vectors at spin ``omega`` [rad/s] (``wmax``: see GroupSolver.solve).

        Returns
        -------
        lam : ndarray of complex, shape (m,)
        V : ndarray of complex, shape (ndof, m)
        """
        lams, blocks = [], []
        for g, gs in zip(self.groups, self.solvers):
            lam, Vg = gs.solve(omega, wmax)
            lams.append(lam)
            blocks.append((g, Vg))
        m = sum(len(l) for l in lams)
        V = np.zeros((self.ndof, m), complex)
        col = 0
        for g, Vg in blocks:
            V[g, col:col + Vg.shape[1]] = Vg
            col += Vg.shape[1]
        return np.concatenate(lams), V
