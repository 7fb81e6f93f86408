"""Sparse eigen-solvers: symmetric shift-invert and the linearised gyroscopic problem.

Both scale the DOFs by ``1/sqrt(diag K)`` first (Argyris derivative DOFs
differ by many orders of magnitude from the value DOFs) and factorise one
sparse matrix, chosen by :func:`factorize`:

* ``pardiso`` (default where MKL loads, fem/pardiso.py) -- MKL PARDISO's
  LDL^T with Bunch-Kaufman pivoting on an analysis made once per sparsity
  pattern; measured on the paper case (21359 DOFs, one thread) 0.08 s per
  factorisation against SuperLU's 0.24 s, and 2.4 ms per right-hand side in
  blocks of 8 against 7.7 ms; its inertia needs no pivoting restriction;
* ``superlu`` -- SciPy's SuperLU with the symmetric ``MMD_AT_PLUS_A``
  ordering and diagonal pivoting preference; 1.5-2.5x faster and less fill
  than the default ``COLAMD`` ordering on these plate matrices (docs/fem.md);
* ``cholmod`` -- scikit-sparse's CHOLMOD for symmetric positive definite
  matrices (opt-in with ``DISKXVAL_FEM_SOLVER=cholmod``; falls back to SuperLU
  if the matrix is not positive definite).

The symmetric eigenpairs come from the block shift-invert Lanczos of
fem/lanczos.py (blocks of right-hand sides: a factor is read once per block).

Example
-------
>>> import scipy.sparse as sp
>>> K = sp.diags([4.0, 9.0, 16.0]).tocsr(); M = sp.identity(3, format="csr")
>>> w2, V = solve_symmetric(K, M, 2)
>>> w2.round(6).tolist()
[4.0, 9.0]
"""
from __future__ import annotations

import functools
import os

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla

from diskxval.cache import LRU, frozen, pattern_key
from diskxval.errors import CaseError, NumericalError
from diskxval.fem.pattern import derived, same_pattern, stored
from diskxval.fem.lanczos import SEED, block_lanczos  # SEED: also the Arnoldi start vectors' (determinism)

SHIFT = -(2 * np.pi * 10.0) ** 2  # rad^2/s^2: below every wanted eigenvalue, safe for floating plates
GAP_TOL = 1e-3                     # relative gap in which a spectrum-count shift is placed (above FE mesh splits)


BACKENDS = ("auto", "pardiso", "superlu", "superlu-colamd", "cholmod")


def _backend(name: str | None) -> str:
    name = name or os.environ.get("DISKXVAL_FEM_SOLVER", "auto")
    if name not in BACKENDS:
        # a user's setting (a CaseError: one line and exit 2 from the CLI; a ValueError to library callers)
        raise CaseError(f"DISKXVAL_FEM_SOLVER = {name!r}: expected one of {', '.join(BACKENDS)}")
    if name == "auto":  # PARDISO where MKL loads (3x faster factorisations, 4x faster block solves), else SuperLU;
        return "pardiso" if _pardiso() is not None else "superlu"  # CHOLMOD measured no faster below 50k DOFs
    if name == "pardiso" and _pardiso() is None:
        from diskxval.fem import pardiso
        raise CaseError(f"DISKXVAL_FEM_SOLVER = pardiso: MKL PARDISO is not available ({pardiso.unavailable_reason()})")
    return name


def _pardiso():
    """The fem.pardiso module if MKL PARDISO loads in this process, else None."""
    from diskxval.fem import pardiso
    return pardiso if pardiso.available() else None


def _mass_product(M, backend: str | None):
    """``M`` for the Lanczos's block products: through MKL's sparse BLAS with the PARDISO backend (2x SciPy's
    kernel, fem/spmm.py), SciPy's own with SuperLU (so the no-MKL path stays testable where MKL loads)."""
    if _backend(backend) != "pardiso":
        return M
    from diskxval.fem import spmm
    return spmm.product(M)


def factorize(A, symmetric: bool = True, backend: str | None = None):
    """Factorise a sparse matrix and return ``solve(b)``.

    Parameters
    ----------
    A : scipy.sparse matrix, shape (n, n)
    symmetric : bool
        A is symmetric (allows PARDISO's LDL^T, CHOLMOD when positive definite, a symmetric ordering).
    backend : str, optional
        ``"auto"`` (default: env ``DISKXVAL_FEM_SOLVER``, else ``"pardiso"`` where MKL loads and
        ``"superlu"`` elsewhere), ``"pardiso"``, ``"superlu"``, ``"superlu-colamd"``, ``"cholmod"``.
        PARDISO serves real matrices declared symmetric (it reads the upper triangle); the rest go
        to SuperLU.

    Returns
    -------
    callable
        ``solve(b)`` for vectors or (n, k) arrays (a block is solved in one pass over the factor).

    Example
    -------
    >>> solve = factorize(sp.diags([2.0, 4.0]).tocsc())
    >>> solve(np.ones(2)).tolist()
    [0.5, 0.25]
    """
    name = _backend(backend)
    if name == "pardiso" and symmetric and _real(A):
        return functools.partial(_pardiso().SymmetricFactor(A).solve, order="F")  # blocks as PARDISO makes them
    A = sp.csc_matrix(A)
    if name == "cholmod" and symmetric:
        from sksparse.cholmod import CholmodError, cholesky
        try:
            return cholesky(A)
        except CholmodError:  # not positive definite (e.g. past a critical speed): fall back to LU
            pass
    if name == "superlu-colamd":
        return sla.splu(A, permc_spec="COLAMD").solve
    if not symmetric:
        return sla.splu(A, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=1.0).solve
    return _symmetric_lu(A, diag_pivot_thresh=0.1).solve


class _PermutedLU:
    """SuperLU of ``A[q][:, q]`` (``q`` the cached symmetric ordering) solving ``A x = b``."""

    def __init__(self, lu, q, dtype):
        self.lu, self.q, self.dtype = lu, q, dtype
        self.perm_r, self.perm_c = lu.perm_r, lu.perm_c

    @property
    def U(self):
        """The upper factor (a copy SuperLU builds on request: only the inertia count asks)."""
        return self.lu.U

    def solve(self, b):
        b = np.asarray(b)
        x = np.empty(b.shape, dtype=np.result_type(b, self.dtype))
        x[self.q] = self.lu.solve(np.ascontiguousarray(b[self.q]))
        return x


ORDERINGS_KEPT = 6  #: sparsity patterns whose symmetric ordering a process remembers
_ORDERINGS = LRU("fem orderings", ORDERINGS_KEPT)


def _ordering(A: sp.csc_matrix):
    """``(q, indices, indptr, take)`` for a canonical CSC ``A``: ``A[q][:, q]`` has these index arrays
    and the values ``A.data[take]``.  ``q`` is SuperLU's ``MMD_AT_PLUS_A`` column order (with its
    elimination-tree postorder), a function of the pattern alone: it is computed once per pattern, on a
    diagonally dominant matrix of that pattern, so the factor of a given matrix never depends on what
    the process factorised before (determinism) and every later matrix of the pattern (the next sweep
    point, speed or shift) skips the ordering, about a quarter of a factorisation."""
    return _ORDERINGS.get(pattern_key(A), lambda: _new_ordering(A))


def _new_ordering(A: sp.csc_matrix):
    P = sp.csc_matrix((np.ones(A.nnz), A.indices, A.indptr), shape=A.shape)
    P = P + P.T
    B = sp.csc_matrix(sp.diags(np.asarray(abs(P).sum(axis=0)).ravel() + 1.0) - P)  # SPD, pattern of A + A^T
    q = np.argsort(sla.splu(B, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                            options=dict(SymmetricMode=True)).perm_c)
    label = sp.csc_matrix((np.arange(1, A.nnz + 1, dtype=float), A.indices, A.indptr), shape=A.shape)
    Lq = label[q][:, q].tocsc()
    Lq.sort_indices()
    return q, Lq.indices, Lq.indptr, Lq.data.astype(np.int64) - 1


def _symmetric_lu(A, diag_pivot_thresh: float):
    """SuperLU in symmetric mode of a structurally symmetric ``A`` on the cached ordering of its pattern."""
    A = sp.csc_matrix(A, copy=True)
    A.sum_duplicates()  # canonical: sorted indices, no duplicates (the pattern key)
    q, indices, indptr, take = _ordering(A)
    Aq = sp.csc_matrix((A.data[take], indices, indptr), shape=A.shape)
    lu = sla.splu(Aq, permc_spec="NATURAL", diag_pivot_thresh=diag_pivot_thresh, options=dict(SymmetricMode=True))
    return _PermutedLU(lu, q, Aq.dtype)


def _real(A) -> bool:
    """A real matrix (PARDISO's symmetric LDL^T here takes real ones; it reads the upper triangle)."""
    return not np.iscomplexobj(A.data if sp.issparse(A) else A)


def symmetric_factor(A, backend: str | None = None):
    """``(negative eigenvalue count, solve)`` of a sparse symmetric/Hermitian matrix (see :func:`inertia`)."""
    if _backend(backend) == "pardiso" and _real(A):
        f = _pardiso().SymmetricFactor(A)
        try:
            return f.negatives, f.solve
        except NumericalError:  # perturbed pivots: PARDISO's inertia is no proof, count with SuperLU below
            f.close()
    try:
        lu = _symmetric_lu(A, diag_pivot_thresh=0.0)
    except RuntimeError as exc:  # "Factor is exactly singular"
        raise NumericalError(f"inertia count: factorisation failed ({exc})") from None
    if not np.array_equal(lu.perm_r, lu.perm_c):
        raise NumericalError("inertia count: SuperLU pivoted off the diagonal, the LDL^T sign count is not valid")
    d = lu.U.diagonal().real
    if np.any(d == 0) or not np.all(np.isfinite(d)):
        raise NumericalError("inertia count: zero pivot (matrix singular at this shift)")
    return int(np.count_nonzero(d < 0)), lu.solve


def inertia(A) -> int:
    """Number of negative eigenvalues of a sparse real symmetric or complex Hermitian matrix.

    Sylvester's law of inertia on a symmetric factorisation: SuperLU with a symmetric
    (``MMD_AT_PLUS_A``) column ordering, ``SymmetricMode`` and no off-diagonal pivoting
    (``diag_pivot_thresh = 0``) gives ``P A P^T = L U`` with ``L`` unit lower; when the row and
    column permutations agree (checked) symmetry makes ``U = D L^H``, so ``A`` is congruent to
    ``D = diag(U)`` and the negative pivots count the negative eigenvalues (the Sturm count of
    production Lanczos codes).

    Parameters
    ----------
    A : scipy.sparse matrix, shape (n, n)

    Returns
    -------
    int

    Raises
    ------
    NumericalError
        If SuperLU had to pivot off the diagonal or met a zero pivot (A singular at this shift).

    Example
    -------
    >>> inertia(sp.diags([3.0, -1.0, 2.0, -5.0]))
    2
    """
    return symmetric_factor(A)[0]


def count_shift(values, top: int):
    """Index ``j`` and shift between ``values[j]`` and ``values[j + 1]`` in a clear gap, ``j >= top - 1``.

    ``values`` ascending; the shift is placed in the first relative gap wider than
    :data:`GAP_TOL` at or above the mode ``top - 1`` (never inside a repeated pair).  Returns
    ``(count, shift)`` with ``count = j + 1`` modes below the shift, or ``(None, None)`` if there is
    no such gap among the computed values.
    """
    v = np.asarray(values, float)
    for j in range(max(top - 1, 0), len(v) - 1):
        if v[j + 1] - v[j] > GAP_TOL * max(abs(v[j + 1]), abs(v[j]), 1e-30):
            return j + 1, 0.5 * (v[j] + v[j + 1])
    return None, None


def _scaling(K) -> sp.dia_matrix:
    return sp.diags(_scale_factors(K))


def _scale_factors(K) -> np.ndarray:
    """``1/sqrt|diag K|`` (1 where the diagonal is 0): the DOF scaling of every solve and count."""
    if sp.isspmatrix_csr(K) and stored(K):  # the diagonal from its positions, found once per stored pattern
        rows, pos = derived(K, "diagonal", _diagonal_positions)
        d = np.zeros(K.shape[0])
        d[rows] = K.data[pos]
    else:
        d = K.diagonal()
    d = np.abs(d)
    d = np.where(d > 0, d, 1.0)
    return 1 / np.sqrt(d)


def _diagonal_positions(A):
    """``(rows, positions)`` of the stored diagonal entries of a canonical CSR matrix."""
    rows = np.repeat(np.arange(A.shape[0]), np.diff(A.indptr))
    on = np.flatnonzero(A.indices == rows)
    return rows[on], on


def scaled(A, s) -> sp.csr_matrix:
    """``diag(s) A diag(s)`` as CSR by scaling the stored entries (the same values as ``S @ A @ S``,
    ``(s_i a_ij) s_j``, without two general sparse products: 5-10x cheaper at 1M entries)."""
    A = sp.csr_matrix(A)
    r, c = _entry_factors(A, s)
    out = sp.csr_matrix(((A.data * r) * c, A.indices.copy(), A.indptr.copy()), shape=A.shape)
    out.eliminate_zeros()  # as the sparse product does: no explicit zeros reach the orderings
    return out


def _entry_factors(A, s):
    """``(s_i, s_j)`` of each stored entry ``a_ij`` of a CSR matrix (row factors by repetition, not a gather;
    the row counts and intp column indices kept per stored pattern: ``s.take`` converts int32 every call)."""
    counts, columns = derived(A, "entry index", lambda A: (np.diff(A.indptr), A.indices.astype(np.intp)))
    return np.repeat(s, counts), s.take(columns)


def shifted(Ks, Ms, sigma: float) -> sp.csr_matrix:
    """``Ks - sigma Ms``; one operation on the value vectors when both store one pattern (:func:`scaled_pencil`
    of matrices built on a :class:`fem.pattern.UnionPattern`), with the same values as the sparse difference."""
    if same_pattern(Ks, Ms):
        A = sp.csr_matrix((Ks.data - sigma * Ms.data, Ks.indices, Ks.indptr), shape=Ks.shape)
        A.has_canonical_format = Ks.has_canonical_format
        return A
    return Ks - sigma * Ms


def solve_symmetric(K, M, k: int, sigma: float = SHIFT, backend: str | None = None, return_solver: bool = False,
                    accurate: int | None = None, pencil=None):
    """Lowest ``k`` eigenpairs of ``K v = w^2 M v`` by block shift-invert Lanczos (:func:`fem.lanczos.block_lanczos`).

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
    accurate : int, optional
        Only the lowest ``accurate`` pairs converge to full accuracy; the rest are guards (see
        :func:`fem.lanczos.block_lanczos`).  Default: all ``k``.
    pencil : tuple, optional
        :func:`scaled_pencil` of ``(K, M)`` when the caller has it already.

    Returns
    -------
    w2 : ndarray, shape (k,)
        Ascending eigenvalues omega^2.
    V : ndarray, shape (n, k)
        M-orthonormal eigenvectors.
    """
    n = K.shape[0]
    s, Ks, Ms = pencil if pencil is not None else scaled_pencil(K, M)
    k = min(k, n - 1)
    solve = factorize(shifted(Ks, Ms, sigma), symmetric=True, backend=backend)
    w2, Y = block_lanczos(Ks, _mass_product(Ms, backend), solve, sigma, k, accurate=accurate)
    order = np.argsort(w2, kind="stable")
    V = Y[:, order]
    V *= s[:, None]  # in place on the reordered copy: the same values as s[:, None] * Y[:, order]
    if return_solver:
        return w2[order], V, lambda x: _scale_rows(s, solve(np.asarray(_scale_rows(s, x), float)))
    return w2[order], V


def scaled_pencil(K, M):
    """``(s, diag(s) K diag(s), diag(s) M diag(s))`` with ``s = 1/sqrt|diag K|``: the DOF scaling every solve
    and count applies (pass it to :func:`solve_symmetric` and :func:`check_symmetric_count` to scale once).

    K and M of one stored pattern (``fem.coupling.assemble``) give scaled matrices on that same read-only
    pattern (stored zeros kept), so :func:`shifted` needs no sparse sum."""
    s = _scale_factors(K)
    K, M = sp.csr_matrix(K), sp.csr_matrix(M)
    if not same_pattern(K, M):
        return s, scaled(K, s), scaled(M, s)
    indices, indptr = K.indices, K.indptr
    if not stored(K):  # not a stored pattern: a frozen copy for both
        indices, indptr = frozen(indices.copy(), indptr.copy())
    r, c = _entry_factors(K, s)
    out = []
    for A in (K, M):
        X = sp.csr_matrix(((A.data * r) * c, indices, indptr), shape=A.shape)
        X.has_canonical_format = K.has_canonical_format
        out.append(X)
    return (s, *out)


def _scale_rows(s, x):
    """``diag(s) x`` for a vector or an (n, k) block."""
    x = np.asarray(x)
    return s * x if x.ndim == 1 else s[:, None] * x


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
        extra = [solve(X @ Phi[:, :nc]) for X in (K2, G1, C) if X.nnz and abs(X).max() > 0]  # one block solve each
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

    def solve(self, omega: float, k: int, damped: bool = True):
        """Lowest ``k`` eigenvalues (Im >= 0) and displacement vectors at spin ``omega`` [rad/s].

        ``damped=False`` drops the damping (the conservative problem the spectrum count checks).
        """
        import scipy.linalg as la
        q = self.size
        Kr = self.K0r + omega**2 * self.K2r
        Dr = (self.Cr if damped else 0.0) + omega * self.G1r
        A = np.block([[np.zeros((q, q)), np.eye(q)], [-Kr, -Dr]])
        lam, Y = la.eig(A)
        lam, Y = upper_half(lam, Y[:q], damped=damped and bool(np.any(self.Cr)))
        return lam[:k], self.Q @ Y[:, :k]


def check_symmetric_count(K, M, w2, top: int, pencil=None) -> int:
    """Sturm check of a symmetric solve: no eigenvalue of ``K v = w^2 M v`` below the shift is missing.

    Parameters
    ----------
    K, M : scipy.sparse matrix
    w2 : ndarray
        Computed eigenvalues omega^2, ascending.
    top : int
        The modes that will be reported: the check shift lies at or above ``w2[top - 1]``.
    pencil : tuple, optional
        :func:`scaled_pencil` of ``(K, M)``, as the solve used it.

    Returns
    -------
    int
        Number of computed modes certified complete (all eigenvalues below the shift).

    Raises
    ------
    NumericalError
        Naming the counts when the inertia of ``K - shift M`` disagrees with the solve.
    """
    count, shift = count_shift(w2, top)
    if count is None:
        return 0
    _, Ks, Ms = pencil if pencil is not None else scaled_pencil(K, M)
    neg = inertia(shifted(Ks, Ms, shift))
    if neg != count:
        raise NumericalError(f"FE spectrum incomplete: K - sigma M has {neg} eigenvalues below "
                             f"{np.sqrt(max(shift, 0)) / (2 * np.pi):.2f} Hz, the Lanczos solve found {count}")
    return count


def check_gyroscopic_count(M, G, K, lam, V, top: int, floating: bool = False, stiffness_negatives=None) -> int:
    """Spectrum count of a conservative gyroscopic solve ``(lambda^2 M + lambda G + K) v = 0``.

    ``H(w) = K - w^2 M + i w G`` is Hermitian; it is singular exactly at the real frequencies, and
    each root ``w_j`` with eigenvector ``v_j`` changes the number of negative eigenvalues of ``H``
    by ``sign(w_j^2 m_j + k_j)`` (``m = v^H M v``, ``k = v^H K v``: the derivative of the eigenvalue
    of ``H`` through zero is ``-(w^2 m + k) / w``).  So between two shifts ``w0 < wc`` in gaps of
    the spectrum ``neg H(wc) - neg H(w0) = sum_j sign(w_j^2 m_j + k_j)`` over the roots between them;
    below the first critical speed every term is +1 and this is the plain count of modes.  Complex
    (flutter) roots do not cross and are left out of the sum, as are zero roots when ``w0 > 0``.

    Parameters
    ----------
    M, G, K : scipy.sparse matrix
        Mass, gyroscopic (skew), stiffness at this speed (no damping).
    lam : ndarray of complex
        Computed roots (Im >= 0), sorted by Im.
    V : ndarray, shape (n, m)
        Their displacement vectors.
    top : int
        Modes to be reported.
    floating : bool
        The structure has rigid-body modes: the lower shift is placed above them instead of at 0.
    stiffness_negatives : callable, optional
        ``() -> int``, the inertia of ``K = H(0)`` when the caller knows it without a factorisation
        (:meth:`fem.model.FEModel.stiffness_inertia`); used only when the lower shift is 0.

    Returns
    -------
    int
        Number of computed modes certified complete.

    Raises
    ------
    NumericalError
        Naming the counts when they disagree.
    """
    w = lam.imag
    scale = max(np.abs(lam).max() if len(lam) else 1.0, 1.0)
    real = np.abs(lam.real) <= 1e-7 * np.maximum(np.abs(lam), 1e-30 * scale)
    count, wc = count_shift(w, top)
    if count is None:
        return 0
    w0 = 0.0
    if floating or np.any(w <= 1e-6 * wc):  # rigid-body modes, or a backward wave at its critical speed:
        nz = w[w > 1e-6 * wc]                 # K is singular, count from a shift above those zero roots
        w0 = 0.5 * nz[0] if len(nz) else 0.0
    s = _scale_factors(K)

    def neg(x):
        H = (K - x * x * M) if x == 0 else (K - x * x * M + 1j * x * G)
        return inertia(scaled(H, s))

    sel = (w > w0) & (w < wc) & real
    Vs = V[:, sel]
    m = np.real(np.einsum("ij,ij->j", Vs.conj(), M @ Vs))
    k = np.real(np.einsum("ij,ij->j", Vs.conj(), K @ Vs))
    expected = int(np.sum(np.sign(w[sel] ** 2 * m + k)))
    got = neg(wc) - (stiffness_negatives() if w0 == 0 and stiffness_negatives is not None else neg(w0))
    if got != expected:
        raise NumericalError(f"FE spectrum incomplete: the inertia of K - w^2 M + i w G changes by {got} between "
                             f"{w0 / (2 * np.pi):.2f} and {wc / (2 * np.pi):.2f} Hz, the {int(sel.sum())} computed "
                             f"modes there account for {expected}")
    return count
