"""Run BLAS single-threaded inside the models' many small or thin dense operations.

Measured on the 2-core shared machine: 201 eigen-solutions of ``paper-fit``
(groups of 2-10 DOFs) took 5.7 s with OpenBLAS' default threads and 0.06 s with
one thread, and ARPACK's thin BLAS-2 work on an Argyris rotor (10k DOFs) 9.5 s
against 1.8 s -- waking threads costs more than the work.  The context manager
sets every loaded OpenBLAS (numpy's and scipy's copies) to one thread and
restores the previous counts; without OpenBLAS (or ``/proc``) it does nothing.

Example
-------
>>> with single_threaded_blas():
...     pass
"""
from __future__ import annotations

import ctypes
from contextlib import contextmanager

_SETTERS = ("scipy_openblas_set_num_threads64_", "scipy_openblas_set_num_threads",
            "openblas_set_num_threads64_", "openblas_set_num_threads")
_LIBS = None


def _libs():
    """``(get, set)`` pairs of the OpenBLAS libraries loaded in this process (found once)."""
    global _LIBS
    if _LIBS is not None:
        return _LIBS
    found = []
    import scipy.linalg  # noqa: F401 -- load scipy's own OpenBLAS before the (cached) scan, or it runs threaded
    try:
        with open("/proc/self/maps") as fh:
            paths = sorted({line.split()[-1] for line in fh if "openblas" in line.lower() and "/" in line})
    except OSError:  # not Linux: leave BLAS alone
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


@contextmanager
def single_threaded_blas():
    """OpenBLAS on one thread inside the block, previous counts restored after."""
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
