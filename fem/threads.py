"""Run BLAS single-threaded inside the FE solvers.

ARPACK's work is many small BLAS-2 operations on tall, thin blocks; on this
2-core machine shared with other jobs, threaded OpenBLAS made the same eigen
solve 5x slower (9.5 s against 1.8 s, Argyris rotor, 10k DOFs).  This context
manager sets every loaded OpenBLAS (numpy's and scipy's copies) to one thread
and restores the previous count; without OpenBLAS it does nothing.

Example
-------
>>> with single_threaded_blas():
...     pass
"""
from __future__ import annotations

import ctypes
from contextlib import contextmanager

_NAMES = (("scipy_openblas_get_num_threads64_", "scipy_openblas_set_num_threads64_"),
          ("scipy_openblas_get_num_threads", "scipy_openblas_set_num_threads"),
          ("openblas_get_num_threads", "openblas_set_num_threads"))
_LIBS = None


def _libs():
    global _LIBS
    if _LIBS is None:
        _LIBS = []
        try:
            paths = sorted({line.split()[-1] for line in open("/proc/self/maps") if "openblas" in line.lower()
                            and line.split()[-1].startswith("/")})
        except OSError:  # not Linux: leave BLAS alone
            paths = []
        for path in paths:
            try:
                lib = ctypes.CDLL(path)
            except OSError:
                continue
            for get, set_ in _NAMES:
                if hasattr(lib, get) and hasattr(lib, set_):
                    _LIBS.append((getattr(lib, get), getattr(lib, set_)))
                    break
    return _LIBS


@contextmanager
def single_threaded_blas():
    """Limit OpenBLAS to one thread for the duration of the block."""
    saved = []
    for get, set_ in _libs():
        try:
            saved.append((set_, int(get())))
            set_(1)
        except Exception:  # an unexpected ABI: do nothing rather than fail a solve
            pass
    try:
        yield
    finally:
        for set_, n in saved:
            set_(n)
