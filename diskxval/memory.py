"""Keep freed memory for reuse: glibc's allocator settings for a process that builds and solves many models.

An FE point allocates and frees arrays of one to sixteen megabytes by the dozen (value vectors of the
system matrices, scaled and shifted copies, Lanczos blocks).  glibc serves allocations above its mmap
threshold from fresh mappings and returns freed heap above its trim threshold to the system, so each
such array pays a page fault per 4 KiB on first write (the page-fault counts and times are in
docs/fem.md).  :func:`keep_freed_memory` raises the mmap threshold to its maximum (32 MiB on 64-bit)
and the trim threshold to :data:`TRIM_BYTES`, so freed blocks are reused.

The setting is process-wide and cannot be undone by a scope, so it is made only where diskxval owns the
process: the CLI's ``main`` and the Dask worker processes of a LocalCluster it starts
(:func:`diskxval.workflows.process_setup.configure_process`).  Nothing calls it on import or from a
library function (a model solve, a sweep point solved in the caller's process): a library user's
allocator is left as it is.  A user's own ``MALLOC_MMAP_THRESHOLD_`` / ``MALLOC_TRIM_THRESHOLD_``
settings win; elsewhere than glibc it does nothing.

Example
-------
>>> keep_freed_memory() in (True, False)
True
"""
from __future__ import annotations

import ctypes
import ctypes.util
import os
import sys

MMAP_BYTES = 32 * 1024 * 1024    #: glibc's largest mmap threshold on 64-bit (DEFAULT_MMAP_THRESHOLD_MAX)
TRIM_BYTES = 256 * 1024 * 1024   #: free heap kept before glibc returns it to the system
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3  # malloc.h
_DONE: list = []


def keep_freed_memory() -> bool:
    """Set glibc's mmap and trim thresholds once per process; returns whether they are set.

    Returns
    -------
    bool
        False where the C library is not glibc, or the user set either threshold in the environment.
    """
    if _DONE:
        return _DONE[0]
    ok = False
    if sys.platform.startswith("linux") and not any(
            k in os.environ for k in ("MALLOC_MMAP_THRESHOLD_", "MALLOC_TRIM_THRESHOLD_")):
        try:
            ok = _mallopt(_M_MMAP_THRESHOLD, MMAP_BYTES) and _mallopt(_M_TRIM_THRESHOLD, TRIM_BYTES)
        except (OSError, AttributeError):  # musl and others: no mallopt
            ok = False
    _DONE.append(ok)
    return ok


def _mallopt(param: int, value: int) -> bool:
    """glibc's ``mallopt(param, value)``; the one place this module calls the C library (tests count it)."""
    libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
    return bool(libc.mallopt(param, value))
