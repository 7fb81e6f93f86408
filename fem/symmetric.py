"""The symmetric eigen-solve at rest: lowest eigenpairs of ``K v = w^2 M v`` by shift-invert.

The pencil is scaled (:mod:`diskxval.fem.dofscale`), ``K - sigma M`` factorised once
(:func:`diskxval.fem.factorization.factorize`), and the eigenpairs come from one of two Krylov solvers
on that factorisation (``DISKXVAL_FEM_EIGENSOLVER``, docs/fem.md "Solvers"):

* ``lanczos`` (default) -- the block shift-invert Lanczos of fem/lanczos.py (a factor is read once per
  block of right-hand sides);
* ``arpack`` -- SciPy's ``eigsh`` (ARPACK's implicitly restarted single-vector Lanczos) in shift-invert
  mode with the same factorisation as ``OPinv``: an independent implementation, the fallback and the
  cross-check of the block Lanczos.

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
import scipy.linalg as la
import scipy.sparse.linalg as sla

from diskxval.errors import CaseError, NumericalError
from diskxval.fem.dofscale import scale_rows, scaled_pencil, shifted
from diskxval.fem.factorization import mass_product, factorize
from diskxval.fem.lanczos import DENSE_BELOW, SEED, TOL, dense_eigenpairs, block_lanczos

SHIFT = -(2 * np.pi * 10.0) ** 2  # rad^2/s^2: below every wanted eigenvalue, safe for floating plates

EIGENSOLVERS = ("lanczos", "arpack")  #: values of DISKXVAL_FEM_EIGENSOLVER
ENV_EIGENSOLVER = "DISKXVAL_FEM_EIGENSOLVER"
ARPACK_RESTARTS = 100  #: implicit restarts (eigsh maxiter) before NumericalError; the FE solves measured need 1


def eigensolver_name(name: str | None) -> str:
    """The symmetric eigen-solver: ``name``, else the environment's, else ``"lanczos"``; a bad one is a CaseError."""
    name = name or os.environ.get(ENV_EIGENSOLVER, "lanczos")
    if name not in EIGENSOLVERS:
        # a user's setting (a CaseError: one line and exit 2 from the CLI; a ValueError to library callers)
        raise CaseError(f"{ENV_EIGENSOLVER} = {name!r}: expected one of {', '.join(EIGENSOLVERS)}")
    return name


def solve_symmetric(K, M, k: int, sigma: float = SHIFT, backend: str | None = None, return_solver: bool = False,
                    accurate: int | None = None, pencil=None, eigensolver: str | None = None):
    """Lowest ``k`` eigenpairs of ``K v = w^2 M v`` by shift-invert on one factorisation of ``K - sigma M``.

    Parameters
    ----------
    K, M : scipy.sparse matrix
        Symmetric; M positive definite, K positive semi-definite.
    k : int
        Number of eigenpairs (capped at n - 1).
    sigma : float
        Shift [rad^2/s^2] below the lowest wanted eigenvalue.
    backend : str, optional
        The factorisation, see :func:`diskxval.fem.factorization.factorize`.
    return_solver : bool
        Also return ``x -> (K - sigma M)^{-1} x`` (the factorisation, reused by
        :class:`diskxval.fem.gyroscopic.RestBasis`).
    accurate : int, optional
        Only the lowest ``accurate`` pairs converge to full accuracy; the rest are guards (see
        :func:`diskxval.fem.lanczos.block_lanczos`).  Default: all ``k``.  ARPACK converges all ``k``.
    pencil : tuple, optional
        :func:`diskxval.fem.dofscale.scaled_pencil` of ``(K, M)`` when the caller has it already.
    eigensolver : str, optional
        ``"lanczos"`` (the block Lanczos, default) or ``"arpack"`` (``scipy.sparse.linalg.eigsh``); default
        the environment's ``DISKXVAL_FEM_EIGENSOLVER``.

    Returns
    -------
    w2 : ndarray, shape (k,)
        Ascending eigenvalues omega^2.
    V : ndarray, shape (n, k)
        M-orthonormal eigenvectors.

    Raises
    ------
    CaseError
        An unknown ``eigensolver`` (or environment setting).
    NumericalError
        The Krylov solver did not converge.
    """
    method = eigensolver_name(eigensolver)
    n = K.shape[0]
    s, Ks, Ms = pencil if pencil is not None else scaled_pencil(K, M)
    k = min(k, n - 1)
    solve = factorize(shifted(Ks, Ms, sigma), symmetric=True, backend=backend)
    if method == "arpack":
        w2, Y = arpack(Ks, Ms, solve, sigma, k)
    else:
        w2, Y = block_lanczos(Ks, mass_product(Ms, backend), solve, sigma, k, accurate=accurate)
    order = np.argsort(w2, kind="stable")
    V = Y[:, order]
    V *= s[:, None]  # in place on the reordered copy: the same values as s[:, None] * Y[:, order]
    if return_solver:
        return w2[order], V, lambda x: scale_rows(s, solve(np.asarray(scale_rows(s, x), float)))
    return w2[order], V


def arpack(K, M, solve, sigma: float, k: int, tol: float = TOL):
    """The ``k`` eigenpairs of ``K v = lambda M v`` nearest ``sigma`` by ARPACK (``eigsh``, shift-invert).

    ``OPinv`` is the caller's factorisation of ``K - sigma M`` wrapped as a ``LinearOperator`` (PARDISO or
    SuperLU, as for the block Lanczos), ``mode="normal"``: ARPACK iterates on ``(K - sigma M)^-1 M`` in the M
    inner product.  Same convergence test as the block Lanczos (relative residual ``tol`` in the spectral
    transformation), fixed start vector (determinism); small problems are solved densely as there.

    Parameters
    ----------
    K, M : scipy.sparse matrix, shape (n, n)
    solve : callable
        ``b -> (K - sigma M)^-1 b`` for vectors.
    sigma : float
    k : int
        ``1 <= k < n``.
    tol : float

    Returns
    -------
    lam : ndarray, shape (k,)
        Eigenvalues, ascending.
    V : ndarray, shape (n, k)
        M-orthonormal eigenvectors.

    Example
    -------
    >>> import numpy as np, scipy.sparse as sp
    >>> K = sp.diags(np.arange(1.0, 101.0) ** 2).tocsr(); M = sp.identity(100, format="csr")
    >>> lam, V = arpack(K, M, factorize((K + M).tocsc(), backend="superlu"), -1.0, 3)
    >>> lam.round(8).tolist()
    [1.0, 4.0, 9.0]
    """
    n = K.shape[0]
    if not 1 <= k < n:
        raise ValueError(f"k = {k}: expected 1 <= k < n = {n}")
    if n < max(k + 12, DENSE_BELOW):  # as block_lanczos: ARPACK needs ncv <= n, and the dense pencil is cheap
        lam, V = dense_eigenpairs(K, M, sigma, k)
        order = np.argsort(lam, kind="stable")
        return lam[order], V[:, order]
    op = sla.LinearOperator((n, n), matvec=lambda x: solve(np.asarray(x, float).ravel()), dtype=float)
    ncv = min(n, max(2 * k + 1, k + 20))
    try:
        lam, V = sla.eigsh(K, k, M, sigma=sigma, which="LM", OPinv=op, mode="normal", ncv=ncv, tol=tol,
                           maxiter=ARPACK_RESTARTS, v0=np.random.default_rng(SEED).standard_normal(n))
    except sla.ArpackNoConvergence as exc:
        raise NumericalError(f"ARPACK: {len(exc.eigenvalues)} of {k} eigenpairs converged "
                             f"(DISKXVAL_FEM_EIGENSOLVER=arpack)") from None
    order = np.argsort(lam, kind="stable")
    lam, V = lam[order], V[:, order]
    # ARPACK's Ritz vectors are M-orthonormal to its convergence tolerance; one Cholesky step of their k x k
    # Gram matrix makes them so to round-off, as the block Lanczos returns them
    G = V.T @ (M @ V)
    V = la.solve_triangular(la.cholesky(0.5 * (G + G.T), lower=False), V.T, trans="T").T
    return lam, V
