"""Block shift-invert Lanczos for the lowest eigenpairs of ``K v = lambda M v``.

The operator ``T = (K - sigma M)^-1 M`` is self-adjoint in the M inner product and
``theta = 1 / (lambda - sigma)``; a block Krylov space of ``T`` with full
re-orthogonalisation (see :func:`_orthonormal_extension`) and thick restarts gives the
eigenvalues nearest ``sigma`` (Grimes, Lewis & Simon, SIAM J. Matrix Anal. Appl. 15 (1994)
228 -- the block shift-invert Lanczos of production FE codes).  Why not ARPACK: its
single-vector Lanczos makes one triangular solve per step and three mass products per
solve, while a sparse factor is read from memory once per *block* of right-hand sides
(far cheaper per column than one at a time: docs/fem.md) and each basis vector needs one mass product.  ARPACK on the same
factorisation stays selectable as the fallback and cross-check (``DISKXVAL_FEM_EIGENSOLVER=arpack``,
:func:`diskxval.fem.symmetric.arpack`).

Deterministic: the start block comes from a fixed seed and every step is a fixed
sequence of BLAS calls, so a given problem gives the same bits whatever ran before.

Example
-------
>>> import numpy as np, scipy.sparse as sp
>>> K = sp.diags(np.arange(1.0, 301.0) ** 2).tocsr(); M = sp.identity(300, format="csr")
>>> from diskxval.fem.eigen import factorize
>>> solve = factorize((K + M).tocsc())
>>> lam, V = block_lanczos(K, M, solve, sigma=-1.0, k=5)
>>> lam.round(8).tolist()
[1.0, 4.0, 9.0, 16.0, 25.0]
"""
from __future__ import annotations

import threading

import numpy as np
import scipy.linalg as la
from scipy.linalg.blas import dgemm as _dgemm

from diskxval.errors import NumericalError

BLOCK = 4          #: vectors per block: fewest columns x cost per column on the paper case (measured 4, 5, 6, 8)
TOL = 1e-10        #: converged when ||T v - theta v||_M <= TOL |theta| (eigenvalues then good to ~TOL^2 / gap)
SEED = 20240917    #: fixed seed of the random start block (determinism)
DENSE_BELOW = 64   #: smaller problems are solved densely (``scipy.linalg.eigh``)
ORTH_SKIP = 1e-12  #: a block whose components on the basis are below this (relative) skips the Gram-Schmidt update
GUARD_TOL = 1e-6   #: residual of guard pairs: eigenvalues then good to ~1e-12, far inside a 1e-3 count gap


_WORK = threading.local()


def _workspace(n: int, cols: int):
    """Basis storage ``(Q, MQ)``, kept between solves of one thread: a fresh array of this size (16 MB each
    on the paper case) is mapped from the system and pays a page fault per 4 KiB on its first write.
    Every entry is written before it is read."""
    w = getattr(_WORK, "basis", None)
    if w is None or w[0].shape[0] != n or w[0].shape[1] < cols:
        w = _WORK.basis = (np.empty((n, cols), order="F"), np.empty((n, cols), order="F"))
    return w[0][:, :cols], w[1][:, :cols]


def dense_eigenpairs(K, M, sigma: float, k: int):
    """The ``k`` eigenpairs nearest ``sigma`` of the dense pencil (M-orthonormal vectors)."""
    lam, V = la.eigh(K.toarray(), M.toarray())
    order = np.argsort(np.abs(lam - sigma), kind="stable")[:k]
    return lam[order], V[:, order]


def _chol_qr(W, MW):
    """``(X, MX, R)`` with ``W = X R``, ``X^T M X = I`` (Cholesky QR); raises LinAlgError if rank deficient."""
    G = W.T @ MW
    R = la.cholesky(0.5 * (G + G.T), lower=False)
    Ri = la.solve_triangular(R, np.eye(R.shape[0]))  # b x b: applying it is one thin product, not n triangular solves
    X, MX = np.empty(W.shape, order="F"), np.empty(W.shape, order="F")  # column-major, as the basis stores them
    return np.matmul(W, Ri, out=X), np.matmul(MW, Ri, out=MX), R


def _mass(M, W) -> np.ndarray:
    """``M W`` as a column-major block (the layout the in-place Gram-Schmidt updates take)."""
    return np.asfortranarray(M @ W)


def _m_norms(W, MW) -> np.ndarray:
    """M-norms of the columns of ``W`` (given ``M W``)."""
    return np.sqrt(np.abs(np.einsum("ij,ij->j", W, MW)))


def _project_out(W, MW, Q, MQ):
    """One classical Gram-Schmidt pass in the M inner product: ``W - Q C``, ``C = Q^T M W`` (and M W), in place."""
    C = MQ.T @ W
    return _subtract(W, Q, C), _subtract(MW, MQ, C), C


def _subtract(W, Q, C):
    """``W - Q C``, in place by one GEMM (``beta = 1``) when W and Q are column-major: no temporary block and
    one pass over W fewer."""
    if Q.shape[1] and W.flags.f_contiguous and W.flags.writeable and Q.flags.f_contiguous:
        return _dgemm(-1.0, Q, C, 1.0, W, overwrite_c=1)
    return W - Q @ C


def _orthonormal_extension(W, MW, Q, MQ, removed=None):
    """``(X, MX, C, R, left)`` with ``W = Q C + X R``, ``X`` M-orthonormal and M-orthogonal to ``Q``; None when
    ``W`` is numerically in the span of ``Q`` (its directions are then round-off, not new Krylov directions).
    ``W`` and ``MW`` are scratch: they may be overwritten.

    One Gram-Schmidt pass, a second where the first removed most of a column (Daniel-Gragg-Kaufman-Stewart
    test, ``||w'|| < ||w|| / sqrt 2``: "twice is enough"), Cholesky QR, and where the columns shrank by more
    than 1e4 a pass on the normalised block before Cholesky QR again (normalising magnifies what round-off
    left of ``Q``; CholQR2, Yamamoto et al. 2015).  ``removed``: M-norms of what earlier passes took from each
    column (Pythagoras gives the original norms, against which rank is judged)."""
    norm_in = _m_norms(W, MW)
    norm0 = norm_in if removed is None else np.sqrt(norm_in ** 2 + removed ** 2)
    C = np.zeros((Q.shape[1], W.shape[1]))
    norm1 = norm_in
    if Q.shape[1]:
        C = MQ.T @ W
        if np.all(np.linalg.norm(C, axis=0) <= ORTH_SKIP * norm_in):
            # M-orthogonal to round-off already (the local pass did the work; measured 1e-14..3e-13 on the paper
            # case): the update would move W by less than ORTH_SKIP, so its two passes over the basis are saved
            return _normalised(W, MW, Q, MQ, C, norm0, norm_in, skipped=True)
        W, MW = _subtract(W, Q, C), _subtract(MW, MQ, C)  # in place: the blocks are the caller's scratch
        norm1 = _m_norms(W, MW)
        if np.any(norm1 < norm_in / np.sqrt(2.0)):
            W, MW, C2 = _project_out(W, MW, Q, MQ)
            C += C2
            norm1 = _m_norms(W, MW)
    return _normalised(W, MW, Q, MQ, C, norm0, norm1)


def _normalised(W, MW, Q, MQ, C, norm0, norm1, skipped: bool = False):
    """Cholesky QR of the projected block (see :func:`_orthonormal_extension`), None if rank deficient.

    Returns ``(X, MX, C, R, left)``: ``left = Q^T M X`` where the Gram-Schmidt update was skipped
    (``C R^-1``: what the block keeps of the basis, below :data:`ORTH_SKIP`), else None (round-off only)."""
    if not np.all(np.isfinite(norm1)) or norm1.min() <= 1e-13 * max(norm0.max(), 1e-300):
        return None
    try:
        X, MX, R = _chol_qr(W, MW)
        left = la.solve_triangular(R, C.T, trans="T").T if skipped and C.size else None  # C R^-1
        if Q.shape[1] and norm1.min() < 1e-4 * norm0.max():
            X, MX, C3 = _project_out(X, MX, Q, MQ)
            C += C3 @ R
            X, MX, R2 = _chol_qr(X, MX)
            R = R2 @ R
            left = None
    except la.LinAlgError:  # not positive definite: rank deficient to round-off
        return None
    return X, MX, C, R, left


def block_lanczos(K, M, solve, sigma: float, k: int, block: int = BLOCK, tol: float = TOL,
                  max_basis: int | None = None, max_restarts: int = 20, accurate: int | None = None,
                  guard_tol: float = GUARD_TOL):
    """The ``k`` eigenvalues of ``K v = lambda M v`` nearest ``sigma`` and M-orthonormal vectors.

    Parameters
    ----------
    K, M : scipy.sparse matrix, shape (n, n)
        Symmetric; M positive definite.
    solve : callable
        ``B -> (K - sigma M)^-1 B`` for (n, b) blocks (one factorisation, made by the caller).
    sigma : float
        The shift the factorisation was made at.
    k : int
        Eigenpairs wanted, ``k < n``.
    block : int
        Block size.
    tol : float
        Relative residual of converged pairs in the spectral transformation.
    max_basis : int, optional
        Basis size at which the space is restarted (default ``max(3 k, k + 8 block)``, at most n).
    max_restarts : int
        Restarts before giving up with :class:`NumericalError`.
    accurate : int, optional
        Only the ``accurate`` pairs nearest ``sigma`` must meet ``tol`` (default all ``k``); the others are
        guards (a caller that reports fewer modes than it asks for, e.g. to place a spectrum-count shift in
        a gap above them) and must meet ``guard_tol``.
    guard_tol : float
        Relative residual of the guard pairs.

    Returns
    -------
    lam : ndarray, shape (k,)
        Eigenvalues ordered by distance from ``sigma`` (nearest first, as ARPACK's ``which="LM"``).
    V : ndarray, shape (n, k)
        M-orthonormal eigenvectors.
    """
    n = K.shape[0]
    if not 1 <= k < n:
        raise ValueError(f"k = {k}: expected 1 <= k < n = {n}")
    if n < max(k + 3 * block, DENSE_BELOW):  # no room for a Krylov space: the dense pencil is exact and cheap
        return dense_eigenpairs(K, M, sigma, k)
    cap = min(n, max_basis or max(3 * k, k + 8 * block))
    cap = max(cap, min(n, k + 2 * block))
    rng = np.random.default_rng(SEED)
    Q, MQ = _workspace(n, cap + block)  # column-major: a block of basis vectors is contiguous
    H = np.zeros((cap + block, cap + block))
    S = np.zeros_like(H)  # Q^T M Q - I as far as measured: the products skipped updates left (ORTH_SKIP)
    W = rng.standard_normal((n, block))
    start = _orthonormal_extension(W, _mass(M, W), Q[:, :0], MQ[:, :0])
    if start is None:
        raise NumericalError("block Lanczos: the random start block is rank deficient (M singular?)")
    X, MX = start[0], start[1]
    m = 0          # basis columns with their T-image projected (the Rayleigh-Ritz space)
    fresh = 0      # columns kept at the last restart (their images couple to the next block)
    restarts = 0
    while True:
        b = X.shape[1]
        Q[:, m:m + b], MQ[:, m:m + b] = X, MX
        W = np.asfortranarray(solve(MX))           # T X = (K - sigma M)^-1 M X: one block solve (column-major)
        # the three-term recurrence first: T X lies in the span of the last two blocks up to round-off (and of
        # the kept Ritz vectors right after a restart), so a cheap local pass leaves the full pass little to do
        lo = 0 if m - b < fresh else max(m - b, 0)
        Cl = MQ[:, lo:m + b].T @ W
        W = _subtract(W, Q[:, lo:m + b], Cl)
        m += b
        invariant = False
        if m >= n:  # the basis spans the whole space: the Rayleigh-Ritz values are the eigenvalues
            H[lo:m, m - b:m] = Cl
            R = np.zeros((b, b))
        else:
            ext = _orthonormal_extension(W, _mass(M, W), Q[:, :m], MQ[:, :m], removed=np.linalg.norm(Cl, axis=0))
            if ext is None:  # the Krylov space is invariant: go on from random directions, with zero coupling
                W = rng.standard_normal((n, block))
                ext = _orthonormal_extension(W, _mass(M, W), Q[:, :m], MQ[:, :m])
                if ext is None:
                    raise NumericalError("block Lanczos: cannot extend the basis (rank lost)")
                ext, invariant = (ext[0], ext[1], np.zeros((m, b)), np.zeros((block, b)), ext[4]), True
            X, MX, Cf, R, left = ext
            H[:m, m - b:m] = Cf
            H[lo:m, m - b:m] += Cl
            if left is not None:  # the next block keeps these M-products with the basis (skipped update)
                S[:m, m:m + X.shape[1]] = left
                S[m:m + X.shape[1], :m] = left.T
        Hs = np.triu(H[:m, :m]) + np.triu(H[:m, :m], 1).T
        theta, Y = np.linalg.eigh(Hs)
        order = np.argsort(-np.abs(theta), kind="stable")[:k]
        res = np.linalg.norm(R @ Y[m - b:m, order], axis=0)
        limit = np.where(np.arange(len(order)) < (k if accurate is None else accurate), tol, guard_tol)
        # an invariant space has exact Ritz pairs, not necessarily the wanted ones: its new random block goes first
        if m >= n or (not invariant and np.all(res <= limit * np.abs(theta[order]))):
            break
        if m + block > cap:  # thick restart: keep the wanted Ritz vectors and a guard, continue from X
            if restarts >= max_restarts:
                raise NumericalError(f"block Lanczos: {int(np.sum(res > limit * np.abs(theta[order])))} of {k} "
                                     f"eigenpairs not converged after {restarts} restarts")
            restarts += 1
            keep = np.argsort(-np.abs(theta), kind="stable")[:min(m - block, k + (cap - k) // 2)]
            Yk = Y[:, keep]
            Q[:, :len(keep)] = Q[:, :m] @ Yk
            MQ[:, :len(keep)] = MQ[:, :m] @ Yk
            H[:] = 0.0
            H[np.arange(len(keep)), np.arange(len(keep))] = theta[keep]
            Sk = Yk.T @ S[:m, :m] @ Yk  # the kept Ritz vectors' Gram matrix is I + Yk^T S Yk (Yk orthonormal)
            S[:] = 0.0
            S[:len(keep), :len(keep)] = Sk
            # the coupling of the kept Ritz vectors to X (R times their last-block rows) is recomputed exactly by
            # the next step's projection of T X onto them (T self-adjoint): H stays the projected operator
            m = fresh = len(keep)
    Yo = Y[:, order]
    V = Q[:, :m] @ Yo
    # skipped updates leave the basis M-orthogonal to ~1e-13, not 1e-15: one Cholesky step on the k Ritz
    # vectors restores it, from their Gram matrix I + Y^T S Y (the measured products: no pass over n)
    G = np.eye(len(order)) + Yo.T @ S[:m, :m] @ Yo
    V = la.solve_triangular(la.cholesky(0.5 * (G + G.T), lower=False), V.T, trans="T").T
    lam = sigma + 1.0 / theta[order]
    return lam, V
