"""Keep freed memory for reuse: glibc's allocator settings for a process that builds and solves many models.

An FE point allocates and frees arrays of one to sixteen megabytes by the dozen (value vectors of the
system matrices, scaled and shifted copies, Lanczos blocks).  glibc serves allocations above its mmap
threshold from fresh mappings and returns freed heap above its trim threshold to the system, so each
such array pays a page fault per 4 KiB on first write: measured on the paper case (2-core AMD EPYC VM)
1083 faults and 4.8 ms for two 8.5 MB temporaries, 22 faults and 2.8 ms with :func:`keep_freed_memory`.
It raises the mmap threshold to its maximum (32 MiB on 64-bit) and the trim threshold to
:data:`TRIM_BYTES`, so freed blocks are reused.  Applied by the CLI and by each sweep worker process
(application entry points), not on import: a library user's process is left as it is.  A user's own
``MALLOC_MMAP_THRESHOLD_`` / ``MALLOC_TRIM_THRESHOLD_`` settings win; elsewhere than glibc it does nothing.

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
            libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
            ok = bool(libc.mallopt(_M_MMAP_THRESHOLD, MMAP_BYTES)) and bool(libc.mallopt(_M_TRIM_THRESHOLD, TRIM_BYTES))
        except (OSError, AttributeError):  # musl and others: no mallopt
            ok = False
    _DONE.append(ok)
    return ok
