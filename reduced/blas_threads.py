"""Run the reduced model's many *small* dense LAPACK calls on one BLAS thread.

Measured on the 2-core shared machine: 201 eigen-solutions of ``paper-fit``
(groups of 2-10 DOFs) took 5.7 s with OpenBLAS' default threads and 0.06 s with
one thread -- waking threads costs far more than a 20x20 factorisation.
:func:`single_thread` sets every loaded OpenBLAS (numpy's and scipy's copies) to
one thread for the duration of a ``with`` block and restores the previous count.
Without OpenBLAS (or without ``/proc``) it does nothing.
"""
from __future__ import annotations

import contextlib
import ctypes

_SETTERS = ("scipy_openblas_set_num_threads64_", "scipy_openblas_set_num_threads",
            "openblas_set_num_threads64_", "openblas_set_num_threads")
_LIBS = None


def _libs():
    """``(get, set)`` pairs of the OpenBLAS libraries loaded in this process."""
    global _LIBS
    if _LIBS is not None:
        return _LIBS
    found = []
    try:
        with open("/proc/self/maps") as fh:
            paths = sorted({line.split()[-1] for line in fh if "openblas" in line.lower() and "/" in line})
    except OSError:
        paths = []
    for path in paths:
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for name in _SETTERS:
            setter = getattr(lib, name, None)
            getter = getattr(lib, name.replace("set_", "get_"), None)
            if setter is not None and getter is not None:
                setter.argtypes = [ctypes.c_int]
                found.append((getter, setter))
                break
    _LIBS = found
    return found


@contextlib.contextmanager
def single_thread():
    """Context manager: OpenBLAS on one thread inside, previous counts restored after."""
    libs = _libs()
    before = [get() for get, _ in libs]
    try:
        for _, set_ in libs:
            set_(1)
        yield
    finally:
        for (_, set_), n in zip(libs, before):
            set_(n)
