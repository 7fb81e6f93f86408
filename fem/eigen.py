"""Sparse eigen-solvers: symmetric shift-invert and the linearised gyroscopic problem.

Both scale the DOFs by ``1/sqrt(diag K)`` first (Argyris derivative DOFs
differ by many orders of magnitude from the value DOFs) and factorise one
sparse matrix, chosen by :func:`factorize`:

* ``superlu`` (default) -- SciPy's SuperLU with the symmetric ``MMD_AT_PLUS_A``
  ordering and diagonal pivoting preference; 1.5-2.5x faster and less fill
  than the default ``COLAMD`` ordering on these plate matrices (docs/fem.md);
* ``cholmod`` -- scikit-sparse's CHOLMOD for symmetric positive definite
  matrices (opt-in with ``DISKXVAL_FEM_SOLVER=cholmod``; falls back to SuperLU
  if the matrix is not positive definite).

Example
-------
>>> import scipy.sparse as sp
>>> K = sp.diags([4.0, 9.0, 16.0]).tocsr(); M = sp.identity(3, format="csr")
>>> w2, V = solve_symmetric(K, M, 2)
>>> w2.round(6).tolist()
[4.0, 9.0]
"""
from __future__ import annotations

import os

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla

SHIFT = -(2 * np.pi * 10.0) ** 2  # rad^2/s^2: below every wanted eigenvalue, safe for floating plates


def _backend(name: str | None) -> str:
    name = name or os.environ.get("DISKXVAL_FEM_SOLVER", "auto")
    if name == "auto":  # measured: CHOLMOD (scikit-sparse 0.4.16, SuiteSparse 5.12) is no faster below
        return "superlu"  # ~50k DOFs and 1.3x at 100k, so SuperLU stays the default (docs/fem.md)
    if name not in ("cholmod", "superlu", "superlu-colamd"):
        raise ValueError(f"DISKXVAL_FEM_SOLVER = {name!r}: expected auto, cholmod, superlu, superlu-colamd")
    return name


def factorize(A, symmetric: bool = True, backend: str | None = None):
    """Factorise a sparse matrix and return ``solve(b)``.

    Parameters
    ----------
    A : scipy.sparse matrix, shape (n, n)
    symmetric : bool
        A is symmetric positive definite (allows CHOLMOD and a symmetric ordering).
    backend : str, optional
        ``"auto"`` (default: env ``DISKXVAL_FEM_SOLVER``, else ``"superlu"``), ``"cholmod"``,
        ``"superlu"``, ``"superlu-colamd"``.

    Returns
    -------
    callable
        ``solve(b)`` for vectors or (n, k) arrays.

    Example
    -------
    >>> solve = factorize(sp.diags([2.0, 4.0]).tocsc())
    >>> solve(np.ones(2)).tolist()
    [0.5, 0.25]
    """
    name = _backend(backend)
    A = sp.csc_matrix(A)
    if name == "cholmod" and symmetric:
        from sksparse.cholmod import CholmodError, cholesky
        try:
            return cholesky(A)
        except CholmodError:  # not positive definite (e.g. past a critical speed): fall back to LU
            pass
    if name == "superlu-colamd":
        return sla.splu(A, permc_spec="COLAMD").solve
    lu = sla.splu(A, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.1 if symmetric else 1.0,
                  options=dict(SymmetricMode=symmetric))
    return lu.solve


def _scaling(K) -> sp.dia_matrix:
    d = np.abs(K.diagonal())
    d = np.where(d > 0, d, 1.0)
    return sp.diags(1 / np.sqrt(d))


def solve_symmetric(K, M, k: int, sigma: float = SHIFT, backend: str | None = None, return_solver: bool = False):
    """Lowest ``k`` eigenpairs of ``K v = w^2 M v`` by shift-invert Lanczos.

    Parameters
    ----------
    K, M : scipy.sparse matrix
        Symmetric; M positive definite, K positive semi-definite.
    k : int
        Number of eigenpairs (capped at n - 1).
    sigma : float
        Shift [rad^2/s^2] below the lowest wanted eigenvalue.
    backend : str, optional
        See :func:`factorize`.
    return_solver : bool
        Also return ``x -> (K - sigma M)^{-1} x`` (the factorisation, reused by :class:`RestBasis`).

    Returns
    -------
    w2 : ndarray, shape (k,)
        Ascending eigenvalues omega^2.
    V : ndarray, shape (n, k)
        M-orthonormal eigenvectors.
    """
    n = K.shape[0]
    S = _scaling(K)
    Ks, Ms = (S @ K @ S).tocsc(), (S @ M @ S).tocsc()
    k = min(k, n - 1)
    solve = factorize(Ks - sigma * Ms, symmetric=True, backend=backend)
    op = sla.LinearOperator((n, n), matvec=lambda x: solve(np.asarray(x, float)), dtype=float)
    v0 = np.ones(n)  # deterministic start
    w2, Y = sla.eigsh(Ks, k, Ms, sigma=sigma, OPinv=op, which="LM", v0=v0)
    order = np.argsort(w2)
    if return_solver:
        return w2[order], S @ Y[:, order], lambda x: S @ solve(np.asarray(S @ x, float))
    return w2[order], S @ Y[:, order]


def solve_gyroscopic(M, D, K, k: int, sigma: float = 0.0, backend: str | None = None):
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

    Returns
    -------
    lam : ndarray of complex, shape (m,)
        Sorted by Im(lambda), m <= k.
    V : ndarray of complex, shape (n, m)
        Displacement parts.
    """
    n = K.shape[0]
    S = _scaling(K)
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
        mu, Y = sla.eigs(op, nev, which="LM", v0=np.ones(2 * n), ncv=ncv, maxiter=50 * nev)
    except sla.ArpackNoConvergence as exc:  # keep what converged (the largest |mu| come first)
        mu, Y = exc.eigenvalues, exc.eigenvectors
        if len(mu) < nev // 2:
            raise
    lam = sigma + 1 / mu
    tol = 1e-8 * np.abs(lam).max()
    keep = lam.imag > -tol
    lam, Y = lam[keep], Y[:n, keep]
    # a real eigenvalue may come twice (as a numerically split pair): keep one
    order = np.argsort(lam.imag)
    lam, Y = lam[order], Y[:, order]
    lam = np.where(np.abs(lam.imag) <= tol, lam.real + 0j, lam)
    return lam[:k], S @ Y[:, :k]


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
        extra = [np.column_stack([solve(X @ Phi[:, j]) for j in range(nc)])
                 for X in (K2, G1, C) if X.nnz and abs(X).max() > 0]
        Q = np.column_stack([Phi] + extra)
        Q = Q / np.sqrt(np.abs(np.einsum("ij,ij->j", Q, M @ Q)))  # unit M-norm before the Gram step
        ev, U = np.linalg.eigh(Q.T @ (M @ Q))
        keep = ev > 1e-12 * ev.max()  # drop numerically dependent corrections
        self.Q = Q @ (U[:, keep] / np.sqrt(ev[keep]))
        self.K0r, self.K2r = (self._reduce(X) for X in (K0, K2))
        self.G1r, self.Cr = (self.Q.T @ (X @ self.Q) for X in (G1, C))

    def _reduce(self, X):
        R = self.Q.T @ (X @ self.Q)
        return 0.5 * (R + R.T)

    @property
    def size(self) -> int:
        """Number of basis vectors."""
        return self.Q.shape[1]

    def solve(self, omega: float, k: int):
        """Lowest ``k`` eigenvalues (Im >= 0) and displacement vectors at spin ``omega`` [rad/s]."""
        import scipy.linalg as la
        q = self.size
        Kr = self.K0r + omega**2 * self.K2r
        Dr = self.Cr + omega * self.G1r
        A = np.block([[np.zeros((q, q)), np.eye(q)], [-Kr, -Dr]])
        lam, Y = la.eig(A)
        tol = 1e-8 * np.abs(lam).max()
        keep = lam.imag > -tol
        lam, Y = lam[keep], Y[:q, keep]
        order = np.argsort(lam.imag, kind="stable")
        lam, Y = lam[order][:k], Y[:, order][:, :k]
        lam = np.where(np.abs(lam.imag) <= tol, lam.real + 0j, lam)
        return lam, self.Q @ Y
