"""Spinning or damped FE modes: the direct first-order solve and the rest-mode projection.

:func:`solve_gyroscopic` solves ``(lambda^2 M + lambda D + K) v = 0`` in first-order form by shift-invert
Arnoldi; :class:`RestBasis` projects on rest modes plus their static corrections once, so each speed costs
a dense solve of the basis' size; :func:`upper_half` keeps one root per mode of a real first-order solution.

Example
-------
>>> import scipy.sparse as sp
>>> K = sp.diags([4.0, 9.0, 16.0, 25.0]).tocsr(); M = sp.identity(4, format="csr"); Z = sp.csr_matrix((4, 4))
>>> lam, _ = solve_gyroscopic(M, Z, K, 2)
>>> lam.imag.round(6).tolist()
[2.0, 3.0]
"""
from __future__ import annotations

import numpy as np
import scipy.sparse.linalg as sla

from diskxval.fem.dofscale import scaling_matrix
from diskxval.mode_container import apply_matrix
from diskxval.fem.factorization import factorize
from diskxval.fem.lanczos import SEED  # also the Arnoldi start vectors' (determinism)
from diskxval.fem.symmetric import solve_symmetric


def solve_gyroscopic(M, D, K, k: int, sigma: float = 0.0, backend: str | None = None, damped: bool = True):
    """Lowest ``k`` eigenvalues ``lambda`` (Im >= 0) of ``(lambda^2 M + lambda D + K) v = 0``.

    The first-order form ``[[0, I], [-K, -D]] s = lambda [[I, 0], [0, M]] s`` is
    solved by shift-invert Arnoldi on a real shift ``sigma``; the operator
    needs one factorisation of ``Q = sigma^2 M + sigma D + K`` (symmetric when
    ``sigma = 0``).

    Parameters
    ----------
    M, D, K : scipy.sparse matrix
        Mass, damping + gyroscopic, stiffness.
    k : int
        Number of eigenvalues with Im >= 0 wanted.
    sigma : float
        Real shift [rad/s]; 0 unless K is singular.
    damped : bool
        D contains damping (real roots are then all kept, see :func:`upper_half`).

    Returns
    -------
    lam : ndarray of complex, shape (m,)
        Sorted by Im(lambda), m <= k.
    V : ndarray of complex, shape (n, m)
        Displacement parts.
    """
    n = K.shape[0]
    S = scaling_matrix(K)
    Ms, Ds, Ks = (S @ M @ S).tocsr(), (S @ D @ S).tocsr(), (S @ K @ S).tocsr()
    Q = Ks + sigma * Ds + sigma**2 * Ms
    solve = factorize(Q, symmetric=(sigma == 0.0), backend=backend)
    Dsig = Ds + sigma * Ms

    def matvec(x):
        x = np.asarray(x, float).ravel()
        x1, x2 = x[:n], x[n:]
        y1 = -solve(Ms @ x2 + Dsig @ x1)
        return np.concatenate([y1, x1 + sigma * y1])

    op = sla.LinearOperator((2 * n, 2 * n), matvec=matvec, dtype=float)
    nev = min(2 * k + 2, 2 * n - 2)
    ncv = min(2 * n, max(2 * nev + 1, nev + 40))
    try:
        mu, Y = sla.eigs(op, nev, which="LM", v0=np.random.default_rng(SEED).standard_normal(2 * n), ncv=ncv,
                         maxiter=50 * nev)
    except sla.ArpackNoConvergence as exc:  # keep what converged (the largest |mu| come first)
        mu, Y = exc.eigenvalues, exc.eigenvectors
        if len(mu) < nev // 2:
            raise
    lam, Y = upper_half(sigma + 1 / mu, Y[:n], damped=damped)
    return lam[:k], S @ Y[:, :k]


def upper_half(lam, Y, tol: float = 1e-8, damped: bool = True):
    """One root per mode from a real first-order eigen-solution: ``Im(lambda) > 0`` plus real roots once.

    Complex roots come in conjugate pairs (keep ``Im > 0``).  Roots within ``tol max|lambda|`` of
    zero are a conjugate pair collapsed there (a backward wave exactly at its critical speed, a
    rigid-body Jordan pair) and must be listed once: such a group keeps half of its members,
    orthonormalised (SVD of their displacement parts).  Other real roots: all of them when damped,
    only ``+s`` of an undamped divergence pair ``+-s`` (as ``reduced.solve`` does).  Sorted by ``Im``.
    """
    lam = np.asarray(lam, complex)
    scale = np.abs(lam).max() if lam.size else 1.0
    eps = tol * scale
    upper = lam.imag > eps
    near0 = (np.abs(lam) <= eps)
    real = (np.abs(lam.imag) <= eps) & ~near0 & ((lam.real > 0) | damped)
    lam_keep, Y_keep = [lam[upper]], [Y[:, upper]]
    if np.any(real):
        # each distinct real root is a mode of its own; numerically repeated ones are merged
        r = np.sort(lam[real].real)
        cols = np.flatnonzero(real)[np.argsort(lam[real].real)]
        keep = np.r_[True, np.diff(r) > eps]
        lam_keep.append(r[keep] + 0j)
        Y_keep.append(Y[:, cols[keep]])
    if np.any(near0):
        u, sv, _ = np.linalg.svd(Y[:, near0], full_matrices=False)
        rank = max(1, (int(np.count_nonzero(near0)) + 1) // 2)
        lam_keep.append(np.zeros(rank, complex))
        Y_keep.append(u[:, :rank])
    lam, Y = np.concatenate(lam_keep), np.hstack(Y_keep)
    lam = np.where(np.abs(lam.imag) <= eps, lam.real + 0j, lam)
    order = np.argsort(lam.imag, kind="stable")
    return lam[order], Y[:, order]


def conservative_roots(K: np.ndarray, G: np.ndarray, k: int):
    """The ``k`` lowest roots ``lambda = i w`` (``w > 0``) and displacement vectors of ``(lambda^2 I + lambda G + K) y
    = 0`` for a positive definite ``K`` and a skew ``G`` (a conservative gyroscopic system on an M-orthonormal basis,
    below its first critical speed), by a Hermitian eigen-solve; None when ``K`` is not positive definite (past a
    critical speed, a free structure) or a root lies at zero: the caller's general solve then.

    With ``K = L L^T`` the state ``z = (L^T y, lambda y)`` obeys ``lambda z = S z``, ``S = [[0, L^T], [-L, -G]]``,
    which is real and skew (``G^T = -G``): ``-i S`` is Hermitian, its eigenvalues are the ``w`` (in ``+-`` pairs,
    none zero) and its eigenvectors orthonormal (Meirovitch, *Computational Methods in Structural Dynamics*, 1980,
    sec. 5.8).  ``|L^T y| = |lambda y|`` (equal strain and kinetic energy), so ``y = z_2 / lambda`` keeps the
    eigenvector's accuracy.  A LAPACK Hermitian solve of the wanted roots alone takes half the time of the general
    real one of the first-order form and is backward stable for these roots.

    Example
    -------
    >>> w, y = conservative_roots(np.diag([4.0, 9.0]), np.zeros((2, 2)), 2)
    >>> w.imag.round(12).tolist()
    [2.0, 3.0]
    """
    import scipy.linalg as la
    try:
        L = np.linalg.cholesky(K)
    except np.linalg.LinAlgError:
        return None
    q = K.shape[0]
    k = min(int(k), q)
    S = np.block([[np.zeros((q, q)), L.T], [-L, -G]])
    w, Z = la.eigh(-1j * S, subset_by_index=[q, q + k - 1], driver="evx")
    # a root this close to zero (relative to |S| >= the largest root) is upper_half's collapsed pair: not ours
    if not len(w) or w[0] <= 1e-8 * np.linalg.norm(S):
        return None
    lam = 1j * w
    return lam, Z[q:] / lam


class RestBasis:
    """Rayleigh-Ritz basis for the spinning system, built once at rest.

    The lowest ``p`` rest modes plus their static corrections
    ``(K0 - sigma M)^{-1} X phi`` for X = K2 (spin stiffness), G1 (gyroscopic) and C
    (damping), M-orthonormalised.  Reduced matrices are stored, so each speed costs one
    dense eigen-solve of size 2 x (basis size).  Measured against the direct sparse
    solve (tests/test_fem_solvers.py): relative frequency errors below 1e-6 up to 10000 rpm.

    Parameters
    ----------
    M, C, K0, K2, G1 : scipy.sparse matrix
        Mass, damping, stiffness at rest, stiffness per (rad/s)^2, gyroscopic per rad/s.
    k : int
        Modes to be reported; ``2 k`` rest modes and ``k`` corrections per term are used.

    Example
    -------
    >>> import scipy.sparse as sp
    >>> K0 = sp.diags([4.0, 9.0, 16.0, 25.0]).tocsr(); M = sp.identity(4, format="csr")
    >>> Z = sp.csr_matrix((4, 4))
    >>> rb = RestBasis(M, Z, K0, Z, Z, 1)
    >>> rb.solve(0.0, 1)[0].imag.round(6).tolist()
    [2.0]
    """

    def __init__(self, M, C, K0, K2, G1, k: int, backend: str | None = None):
        n = K0.shape[0]
        p = min(2 * k, n - 2)
        self.w2, Phi, solve = solve_symmetric(K0, M, p, backend=backend, return_solver=True)
        nc = min(k, p)
        extra = [solve(X @ Phi[:, :nc]) for X in (K2, G1, C) if X.nnz and abs(X).max() > 0]  # one block solve each
        Q = np.column_stack([Phi] + extra)
        Q = Q / np.sqrt(np.abs(np.einsum("ij,ij->j", Q, M @ Q)))  # unit M-norm before the Gram step
        ev, U = np.linalg.eigh(Q.T @ (M @ Q))
        keep = ev > 1e-12 * ev.max()  # drop numerically dependent corrections
        self.Q = Q @ (U[:, keep] / np.sqrt(ev[keep]))
        self.K0r, self.K2r = (self._reduce(X) for X in (K0, K2))
        self.G1r, self.Cr = (self.Q.T @ (X @ self.Q) for X in (G1, C))

    #: the arrays a basis is made of: what :meth:`shared` keeps on file
    FIELDS = ("w2", "Q", "K0r", "K2r", "G1r", "Cr")

    @classmethod
    def shared(cls, M, C, K0, K2, G1, k: int, backend: str | None = None) -> "RestBasis":
        """``RestBasis(M, C, K0, K2, G1, k)``, or the same arrays another process of this run built
        (:func:`diskxval.run_files.fetch`: keyed on the matrices' bytes, ``k`` and the solvers chosen)."""
        from diskxval.fem.factorization import factor_backend
        from diskxval.fem.symmetric import eigensolver_name
        from diskxval.run_files import fetch
        key = [a for X in (M, C, K0, K2, G1) for a in (np.asarray(X.shape), X.indptr, X.indices, X.data)]
        key += [int(k), factor_backend(backend), eigensolver_name(None)]

        def build():
            rb = cls(M, C, K0, K2, G1, k, backend)
            return {name: getattr(rb, name) for name in cls.FIELDS}
        rb = cls.__new__(cls)
        for name, value in fetch("rest-basis", key, build).items():
            setattr(rb, name, value)
        return rb

    def _reduce(self, X):
        R = self.Q.T @ (X @ self.Q)
        return 0.5 * (R + R.T)

    @property
    def size(self) -> int:
        """Number of basis vectors."""
        return self.Q.shape[1]

    def solve(self, omega: float, k: int, damped: bool = True):
        """Lowest ``k`` eigenvalues (Im >= 0) and displacement vectors at spin ``omega`` [rad/s].

        ``damped=False`` drops the damping (the conservative problem the spectrum count checks).
        """
        import scipy.linalg as la
        q = self.size
        Kr = self.K0r + omega**2 * self.K2r
        if not (damped and np.any(self.Cr)):
            roots = conservative_roots(Kr, omega * self.G1r, k)
            if roots is not None:
                return roots[0], apply_matrix(self.Q, roots[1])
        Dr = (self.Cr if damped else 0.0) + omega * self.G1r
        A = np.block([[np.zeros((q, q)), np.eye(q)], [-Kr, -Dr]])
        lam, Y = la.eig(A)
        lam, Y = upper_half(lam, Y[:q], damped=damped and bool(np.any(self.Cr)))
        return lam[:k], apply_matrix(self.Q, Y[:, :k])
