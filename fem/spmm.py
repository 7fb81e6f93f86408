"""Sparse matrix times dense block by MKL's sparse BLAS (``mkl_sparse_d_mm``), SciPy where MKL is absent.

The block Lanczos multiplies the mass matrix by one block of basis vectors per step; MKL's
inspector-executor kernel does it on one thread with row-major blocks faster than SciPy's CSR kernel
(``benchmarks/bench_kernels.py`` times both).  Both sum each row's products
in stored order up to SIMD regrouping, so the two differ by rounding (2e-16 relative); each is
deterministic: MKL runs on one thread (inside :func:`diskxval.threads.single_threaded_blas`) on 64-byte
aligned copies (:func:`diskxval.fem.mkl_runtime.aligned_empty`).

Example
-------
>>> import numpy as np, scipy.sparse as sp
>>> A = sp.random(50, 50, density=0.1, random_state=1, format="csr")
>>> X = np.arange(100.0).reshape(50, 2)
>>> bool(np.allclose(product(A) @ X, A @ X, rtol=1e-14, atol=1e-12))
True
"""
from __future__ import annotations

import ctypes

import numpy as np
import scipy.sparse as sp

from diskxval import threads
from diskxval.errors import NumericalError

from . import pardiso
from .pattern import derived

_NON_TRANSPOSE, _GENERAL, _UPPER, _NON_UNIT, _ROW_MAJOR = 10, 20, 41, 50, 101  # mkl_spblas.h enums


class _Descr(ctypes.Structure):
    _fields_ = [("type", ctypes.c_int), ("mode", ctypes.c_int), ("diag", ctypes.c_int)]


def _bind(lib):
    """Argument types of the three sparse BLAS calls used (once per process)."""
    if getattr(lib, "_diskxval_spmm", False):
        return lib
    lib.mkl_sparse_d_create_csr.restype = lib.mkl_sparse_d_mm.restype = lib.mkl_sparse_destroy.restype = ctypes.c_int
    lib.mkl_sparse_d_create_csr.argtypes = [ctypes.POINTER(ctypes.c_void_p), ctypes.c_int, ctypes.c_int, ctypes.c_int,
                                            ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
    lib.mkl_sparse_d_mm.argtypes = [ctypes.c_int, ctypes.c_double, ctypes.c_void_p, _Descr, ctypes.c_int,
                                    ctypes.c_void_p, ctypes.c_int, ctypes.c_int, ctypes.c_double, ctypes.c_void_p,
                                    ctypes.c_int]
    lib.mkl_sparse_destroy.argtypes = [ctypes.c_void_p]
    lib._diskxval_spmm = True
    return lib


class MKLProduct:
    """``A @ X`` for a fixed real CSR matrix and dense ``X`` (vector or block) through ``mkl_sparse_d_mm``.

    Parameters
    ----------
    A : scipy.sparse matrix, real
        Copied (int32 indices, 64-byte aligned values); later changes to ``A`` are not seen.

    Attributes
    ----------
    shape : tuple
    matrix : scipy.sparse.csr_matrix
        The matrix multiplied (for callers that need it as a matrix, e.g. dense fallbacks).
    """

    def __init__(self, A):
        lib = pardiso.load_library()
        if lib is None:
            raise NumericalError(f"MKL sparse BLAS unavailable: {pardiso.unavailable_reason()}")
        self._lib = _bind(lib)
        A = sp.csr_matrix(A, dtype=np.float64)
        self.matrix, self.shape = A, A.shape
        keep = A.data != 0  # stored zeros of a shared pattern (fem.pattern) cost 8 % of a product, add nothing
        self._ptr, self._idx = _pruned_pattern(A, keep)
        self._val = pardiso.aligned_empty(len(self._idx))
        np.compress(keep, A.data, out=self._val)
        self._h = ctypes.c_void_p()
        err = lib.mkl_sparse_d_create_csr(ctypes.byref(self._h), 0, A.shape[0], A.shape[1], self._ptr.ctypes.data,
                                          self._ptr.ctypes.data + 4, self._idx.ctypes.data, self._val.ctypes.data)
        if err != 0:
            self._h = None
            raise NumericalError(f"mkl_sparse_d_create_csr failed: status {err}")
        self._descr = _Descr(_GENERAL, _UPPER, _NON_UNIT)

    def __matmul__(self, X) -> np.ndarray:
        X = np.asarray(X)
        if np.iscomplexobj(X):
            return self.matrix @ X
        vec = X.ndim == 1
        m, n = self.shape
        k = 1 if vec else X.shape[1]
        if X.shape[0] != n:
            raise ValueError(f"MKLProduct: X has {X.shape[0]} rows, the matrix {n} columns")
        if k == 0 or m == 0 or n == 0:
            return self.matrix @ X
        B = pardiso.aligned_empty(n * k).reshape(n, k)
        B[...] = X.reshape(n, k)  # row-major block, 64-byte aligned (one code path: the same bits every call)
        C = pardiso.aligned_empty(m * k).reshape(m, k)
        # row-major: 1.34 ms against 1.96 ms column-major for 4 columns of the paper case's mass (measured)
        with threads.single_threaded_blas():  # one MKL thread whatever the caller's MKL (nested: a counter only)
            err = self._lib.mkl_sparse_d_mm(_NON_TRANSPOSE, 1.0, self._h, self._descr, _ROW_MAJOR, B.ctypes.data,
                                            k, k, 0.0, C.ctypes.data, k)
        if err != 0:
            raise NumericalError(f"mkl_sparse_d_mm failed: status {err}")
        return C[:, 0] if vec else C

    def toarray(self) -> np.ndarray:
        return self.matrix.toarray()

    def __del__(self):
        h = getattr(self, "_h", None)
        if h is not None:
            try:
                self._lib.mkl_sparse_destroy(h)
            except Exception:  # noqa: BLE001 -- at interpreter shutdown ctypes may be gone; nothing to report
                pass
            self._h = None


def _pruned_pattern(A, keep):
    """64-byte aligned int32 ``(indptr, indices)`` of ``A`` without the entries ``~keep``; kept for a stored
    pattern (every sweep point's mass has the layout's pattern and the same stored zeros: ``fem.pattern``)."""
    held, ptr, idx = derived(A, "mkl pruned", lambda A: (keep, *_prune(A, keep)))
    return (ptr, idx) if np.array_equal(held, keep) else _prune(A, keep)


def _prune(A, keep):
    if A.nnz:  # kept entries per row; reduceat gives an empty row the next entry's value, so those are zeroed
        counts = np.add.reduceat(keep.astype(np.int64), np.minimum(A.indptr[:-1], A.nnz - 1))
        counts[np.diff(A.indptr) == 0] = 0
    else:
        counts = np.zeros(A.shape[0], np.int64)
    return _copy(np.concatenate([[0], np.cumsum(counts)]), np.int32), _copy(A.indices[keep], np.int32)


def _copy(a, dtype) -> np.ndarray:
    out = pardiso.aligned_empty(len(a), dtype)
    out[:] = a
    return out


def product(A):
    """``A`` itself where MKL is absent, else an :class:`MKLProduct` of it: either way ``op @ X`` is ``A X``.

    Parameters
    ----------
    A : scipy.sparse matrix

    Returns
    -------
    scipy.sparse.csr_matrix or MKLProduct
    """
    if not pardiso.available() or np.iscomplexobj(A.data) or A.shape[0] == 0:
        return A
    return MKLProduct(A)
