"""One stored sparsity pattern for the system matrices of a layout: sums of terms as value-vector operations.

A system matrix here is a sum of scaled terms whose patterns stay fixed between design points (the
projected unit matrices of the meshes, the spindle and bearing blocks); only the coefficients change.
Summing them as sparse matrices merges index arrays at every build.  :class:`UnionPattern` stores the
union of the terms' patterns once, with where each term's entries sit in it, so a build fills one value
vector per matrix (:meth:`UnionPattern.fill`).  Mass and stiffness built on one union share its pattern,
so ``K - sigma M`` and the solvers' DOF scaling are vector operations too (``fem.eigen.scaled_pencil``).

Values are the same bits as the sparse sums: each entry receives the terms in the order given, and
``0 + x = x`` exactly.

Example
-------
>>> import scipy.sparse as sp
>>> A = sp.csr_matrix(np.array([[2.0, 1.0], [1.0, 0.0]])); B = sp.identity(2, format="csr")
>>> u = UnionPattern([A, B])
>>> u.fill([(A, 3.0), (B, -1.0)]).toarray().tolist() == (3 * A - B).toarray().tolist()
True
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp


def _canonical(T) -> sp.csr_matrix:
    """CSR with sorted indices and no duplicates (``T`` itself when it is one already)."""
    if not sp.isspmatrix_csr(T):
        T = sp.csr_matrix(T)
    if not T.has_canonical_format:
        T = T.copy()
        T.sum_duplicates()
    return T


def _keys(T: sp.csr_matrix) -> np.ndarray:
    """Row-major linear index ``i n + j`` of each stored entry (ascending for a canonical CSR)."""
    rows = np.repeat(np.arange(T.shape[0], dtype=np.int64), np.diff(T.indptr))
    return rows * T.shape[1] + T.indices


class UnionPattern:
    """The union of several sparse matrices' patterns, and the position of each one's entries in it.

    Parameters
    ----------
    terms : sequence of scipy.sparse matrices, one shape
        The terms whose scaled sums will be built (their values are not used).

    Attributes
    ----------
    shape : tuple
    indptr, indices : ndarray
        The union's canonical CSR pattern (read-only, shared by the matrices :meth:`matrix` makes).
    nnz : int
    """

    def __init__(self, terms):
        terms = [_canonical(T) for T in terms]
        self.shape = terms[0].shape
        ones = [sp.csr_matrix((np.ones(T.nnz), T.indices, T.indptr), shape=self.shape) for T in terms]
        U = _canonical(sum(ones[1:], ones[0]))  # positive values: no entry of the union cancels
        self.indptr, self.indices = U.indptr, U.indices
        for a in (self.indptr, self.indices):
            a.setflags(write=False)
        self.nnz = U.nnz
        self._keys = _keys(U)
        self._kept = {}  # id(term) -> (term, positions): the term is held, so its id is not reused
        self._runs = {}  # id(kept positions) -> contiguous runs, or None when there are too many for slices

    def positions(self, T) -> np.ndarray:
        """Index into the union's values of each stored entry of ``T`` (canonical CSR).

        Raises
        ------
        ValueError
            If ``T`` has an entry outside the union.
        """
        hit = self._kept.get(id(T))
        if hit is not None and hit[0] is T:
            return hit[1]
        keys = _keys(T)
        pos = np.searchsorted(self._keys, keys)
        if len(pos) and (pos.max() >= self.nnz or not np.array_equal(self._keys[pos], keys)):
            raise ValueError("UnionPattern.positions: the matrix has entries outside the stored pattern")
        return pos

    def keep(self, T):
        """Remember ``T``'s positions (for terms used at every build: the cached unit matrices); terms of one
        pattern share one positions array, so :meth:`fill` sums their values before placing them."""
        T = _canonical(T)
        pos = next((p for U, p in self._kept.values() if same_pattern(U, T)), None)
        if pos is None:
            pos = self.positions(T)
            pos.setflags(write=False)
            self._runs[id(pos)] = _runs(pos)
        self._kept[id(T)] = (T, pos)
        return T

    def fill(self, terms) -> sp.csr_matrix:
        """``sum c T`` over ``terms = [(T, c), ...]`` as a CSR matrix of the union pattern.

        Each ``T`` must be canonical (sorted, no duplicates: what :meth:`keep` returns, or any CSR that
        scipy produced by a product or sum); entries no term touches are stored zeros.  Kept terms of one
        pattern are summed on their own pattern first and placed once (by slices where their entries are a
        few contiguous runs of the union); each entry receives its terms in the order given.
        """
        data = np.zeros(self.nnz)
        groups = {}  # id(positions) -> [positions, values], in order of first appearance
        for T, c in terms:
            if T.nnz:
                pos = self.positions(T)
                v = c * T.data if c != 1.0 else T.data
                g = groups.setdefault(id(pos), [pos, None])
                g[1] = v if g[1] is None else g[1] + v  # never in place: v may be T's own values
        for pos, v in groups.values():
            runs = self._runs.get(id(pos))
            if runs is None:
                np.add.at(data, pos, v)  # positions are distinct: data[pos] + v, 2x faster than fancy +=
            else:
                for t0, u0, n in runs:
                    data[u0:u0 + n] += v[t0:t0 + n]
        return self.matrix(data)

    def matrix(self, data) -> sp.csr_matrix:
        """A CSR matrix of the union pattern with these values.  Its index arrays are the union's own,
        read-only (shared by every matrix of the pattern: an in-place edit of the pattern raises)."""
        A = sp.csr_matrix((data, self.indices, self.indptr), shape=self.shape)
        A.has_canonical_format = True  # sorted and duplicate-free by construction
        return A


MAX_RUNS = 64  #: positions in at most this many contiguous runs are placed by slices (a part's own rows)


def _runs(pos: np.ndarray):
    """``[(term start, union start, length), ...]`` of the contiguous runs of ``pos``, or None if many."""
    cut = np.flatnonzero(np.diff(pos) != 1) + 1
    if len(cut) >= MAX_RUNS:
        return None
    starts = np.r_[0, cut]
    ends = np.r_[cut, len(pos)]
    return [(int(a), int(pos[a]), int(b - a)) for a, b in zip(starts, ends)]


DERIVED_KEPT = 2  #: stored patterns whose derived index data (:func:`derived`) a process keeps
_DERIVED: list = []  # [(indptr, indices, {name: value})], most recent first


def stored(A) -> bool:
    """Whether ``A``'s index arrays are read-only, as those of a :class:`UnionPattern`'s matrices are."""
    return not (A.indices.flags.writeable or A.indptr.flags.writeable)


def derived(A, name: str, make):
    """``make(A)``, a function of ``A``'s pattern alone, kept while ``A`` stores a :class:`UnionPattern`'s
    read-only index arrays (every build of a layout meets them again: the DOF scaling's row counts and
    diagonal positions, the MKL product's pruned pattern); computed afresh for any other matrix.

    The pattern is recognised by address (:func:`same_array`): the arrays are held here, so their memory is
    not reused while an entry lives, and read-only, so their contents cannot change.
    """
    if not stored(A):
        return make(A)
    for indptr, indices, values in _DERIVED:
        if same_array(indptr, A.indptr) and same_array(indices, A.indices):
            if name not in values:
                values[name] = make(A)
            return values[name]
    values = {name: make(A)}
    _DERIVED[:] = [(A.indptr, A.indices, values)] + _DERIVED[:DERIVED_KEPT - 1]
    return values[name]


def same_pattern(A, B) -> bool:
    """Whether two CSR matrices store exactly the same entries (shape and index arrays)."""
    return A.shape == B.shape and A.nnz == B.nnz and (
        (same_array(A.indices, B.indices) and same_array(A.indptr, B.indptr))
        or (np.array_equal(A.indptr, B.indptr) and np.array_equal(A.indices, B.indices)))


def same_array(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether two arrays are views of the same memory with one layout (scipy wraps index arrays in views,
    so a stored pattern's arrays are recognised by address, not identity); both are alive, so it is the
    same content."""
    return a is b or (a.dtype == b.dtype and a.shape == b.shape and a.strides == b.strides
                      and a.ctypes.data == b.ctypes.data)
