"""The DOF scaling of every solve and count: ``diag(s) A diag(s)`` with ``s = 1/sqrt|diag K|``.

Argyris derivative DOFs differ from the value DOFs by many orders of magnitude; scaling by the stiffness
diagonal makes the shifted pencil's pivots comparable.  On a stored pattern (:mod:`diskxval.fem.pattern`)
the scaling and ``K - sigma M`` are vector operations on the value arrays, with the same bits as the
sparse products they replace.

Example
-------
>>> import scipy.sparse as sp
>>> s, Ks, Ms = scaled_pencil(sp.diags([4.0, 100.0]).tocsr(), sp.identity(2, format="csr"))
>>> s.tolist(), Ks.diagonal().tolist(), Ms.diagonal().round(12).tolist()
([0.5, 0.1], [1.0, 1.0], [0.25, 0.01])
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from diskxval.cache import frozen
from diskxval.fem.pattern import derived, same_pattern, stored


def scaling_matrix(K) -> sp.dia_matrix:
    """``diag(s)`` of :func:`scale_factors` as a sparse matrix (for the general ``S @ A @ S`` route)."""
    return sp.diags(scale_factors(K))


def scale_factors(K) -> np.ndarray:
    """``1/sqrt|diag K|`` (1 where the diagonal is 0): the DOF scaling of every solve and count."""
    if sp.isspmatrix_csr(K) and stored(K):  # the diagonal from its positions, found once per stored pattern
        rows, pos = derived(K, "diagonal", diagonal_positions)
        d = np.zeros(K.shape[0])
        d[rows] = K.data[pos]
    else:
        d = K.diagonal()
    d = np.abs(d)
    d = np.where(d > 0, d, 1.0)
    return 1 / np.sqrt(d)


def diagonal_positions(A):
    """``(rows, positions)`` of the stored diagonal entries of a canonical CSR matrix."""
    rows = np.repeat(np.arange(A.shape[0]), np.diff(A.indptr))
    on = np.flatnonzero(A.indices == rows)
    return rows[on], on


def scaled(A, s) -> sp.csr_matrix:
    """``diag(s) A diag(s)`` as CSR by scaling the stored entries (the same values as ``S @ A @ S``,
    ``(s_i a_ij) s_j``, without two general sparse products)."""
    A = sp.csr_matrix(A)
    r, c = entry_factors(A, s)
    out = sp.csr_matrix(((A.data * r) * c, A.indices.copy(), A.indptr.copy()), shape=A.shape)
    out.eliminate_zeros()  # as the sparse product does: no explicit zeros reach the orderings
    return out


def entry_factors(A, s):
    """``(s_i, s_j)`` of each stored entry ``a_ij`` of a CSR matrix (row factors by repetition, not a gather;
    the row counts and intp column indices kept per stored pattern: ``s.take`` converts int32 every call)."""
    counts, columns = derived(A, "entry index", lambda A: (np.diff(A.indptr), A.indices.astype(np.intp)))
    return np.repeat(s, counts), s.take(columns)


def shifted(Ks, Ms, sigma: float) -> sp.csr_matrix:
    """``Ks - sigma Ms``; one operation on the value vectors when both store one pattern (:func:`scaled_pencil`
    of matrices built on a :class:`diskxval.fem.pattern.UnionPattern`), with the same values as the sparse
    difference."""
    if same_pattern(Ks, Ms):
        A = sp.csr_matrix((Ks.data - sigma * Ms.data, Ks.indices, Ks.indptr), shape=Ks.shape)
        A.has_canonical_format = Ks.has_canonical_format
        return A
    return Ks - sigma * Ms


def scaled_pencil(K, M):
    """``(s, diag(s) K diag(s), diag(s) M diag(s))`` with ``s = 1/sqrt|diag K|``: the DOF scaling every solve
    and count applies (pass it to :func:`diskxval.fem.symmetric.solve_symmetric` and
    :func:`diskxval.fem.spectrum.check_symmetric_count` to scale once).

    K and M of one stored pattern (``fem.coupling.assemble``) give scaled matrices on that same read-only
    pattern (stored zeros kept), so :func:`shifted` needs no sparse sum."""
    s = scale_factors(K)
    K, M = sp.csr_matrix(K), sp.csr_matrix(M)
    if not same_pattern(K, M):
        return s, scaled(K, s), scaled(M, s)
    indices, indptr = K.indices, K.indptr
    if not stored(K):  # not a stored pattern: a frozen copy for both
        indices, indptr = frozen(indices.copy(), indptr.copy())
    r, c = entry_factors(K, s)
    out = []
    for A in (K, M):
        X = sp.csr_matrix(((A.data * r) * c, indices, indptr), shape=A.shape)
        X.has_canonical_format = K.has_canonical_format
        out.append(X)
    return (s, *out)


def scale_rows(s, x):
    """``diag(s) x`` for a vector or an (n, k) block."""
    x = np.asarray(x)
    return s * x if x.ndim == 1 else s[:, None] * x
