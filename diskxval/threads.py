"""Run BLAS single-threaded inside the models' many small or thin dense operations.

On the small dense problems of both models (groups of 2-10 DOFs, ARPACK's thin BLAS-2 work) waking
BLAS threads costs more than the work: the measured slow-downs are in docs/reduced.md (performance) and
docs/fem.md (BLAS threads).

:func:`single_threaded_blas` sets every loaded BLAS that threadpoolctl knows
(numpy's and scipy's OpenBLAS copies, MKL once :mod:`diskxval.fem.pardiso` has
loaded it) to one thread inside the block and restores the previous counts
after it, so a library caller's process is left as it was.  Two kinds of limit:

* process-wide pools (OpenBLAS with its own threads): set when the first block
  of the process is entered and restored when the last one is left, whatever
  threads enter and leave in between -- a per-block save/restore would let one
  thread's exit restore the threads under another thread still inside, and the
  last exit restore the ``1`` an inner block saw;
* per-thread settings (MKL's ``MKL_Set_Num_Threads_Local``, OpenMP-built
  OpenBLAS): set and restored by each thread for itself.

The list of libraries is found once, lazily (a ``threadpoolctl.ThreadpoolController``
scans the loaded shared objects), and again only when :func:`refresh` is told
that a library was loaded since (the MKL runtime, which is opened with ctypes
and so invisible to an import-count cache).

Example
-------
>>> with single_threaded_blas():
...     pass
"""
from __future__ import annotations

import ctypes
import threading
from contextlib import contextmanager
from typing import Callable, NamedTuple

_LOCK = threading.RLock()
_STATE: dict = {"controller": None, "knobs": [], "depth": 0, "saved": [],  # saved: [(knob, previous count)]
                "mkl_sequential": False}
_LOCAL = threading.local()  # per thread: depth, saved per-thread limits, the libraries they cover


class _Knob(NamedTuple):
    """One library's thread count: getter, setter, and how it is restored."""
    filepath: str
    local: bool            # a per-thread setting (MKL's local count, OpenMP's ICV), else one process-wide pool
    get: Callable
    set: Callable
    returns_previous: bool  # set() returns the exact previous setting to restore (MKL's local count: 0 = none)


def _knob(lib) -> _Knob:
    """The knob of one threadpoolctl library controller.

    OpenBLAS (own threads) and MKL are set through their C functions directly, found once on the
    controller's ``dynlib``: a block is entered for every small solve, and threadpoolctl's per-call
    bookkeeping (its own cross-thread ownership of OpenBLAS, a few times the cost of the calls) is not
    needed under this module's own counting.
    Other libraries go through threadpoolctl's getter and setter.
    """
    dl, layer = lib.dynlib, getattr(lib, "threading_layer", None)
    if lib.internal_api == "mkl" and hasattr(dl, "MKL_Set_Num_Threads_Local"):
        dl.MKL_Set_Num_Threads_Local.argtypes = [ctypes.c_int]
        return _Knob(lib.filepath, True, dl.MKL_Get_Max_Threads, dl.MKL_Set_Num_Threads_Local, True)
    if lib.internal_api == "openblas" and layer != "openmp":
        for name in ("openblas_{}_num_threads", "scipy_openblas_{}_num_threads64_", "scipy_openblas_{}_num_threads",
                     "openblas_{}_num_threads64_", "openblas_{}_num_threads_64"):
            get, set_ = getattr(dl, name.format("get"), None), getattr(dl, name.format("set"), None)
            if get is not None and set_ is not None:
                set_.argtypes = [ctypes.c_int]
                return _Knob(lib.filepath, False, get, set_, False)

    def set_released(n, lib=lib):
        try:
            return lib.set_num_threads(n)
        finally:  # threadpoolctl >= 3.8: give up its OpenBLAS 'controlling thread', so any thread can set later
            clear = getattr(type(lib), "clear_controlling_thread", None)
            if clear is not None:
                clear()
    local = lib.internal_api == "mkl" or layer == "openmp"
    return _Knob(lib.filepath, local, lib.get_num_threads, set_released, False)


def _knobs() -> list:
    """The BLAS libraries of this process, found on the first call."""
    with _LOCK:
        if _STATE["controller"] is None:
            import scipy.linalg  # noqa: F401 -- load scipy's own OpenBLAS before the scan, or it stays threaded
            from threadpoolctl import ThreadpoolController
            _STATE["controller"] = ThreadpoolController().select(user_api="blas")
            _STATE["knobs"] = [_knob(lib) for lib in _STATE["controller"].lib_controllers]
        return _STATE["knobs"]


def _limit(knobs) -> list:
    """Set ``knobs`` to one thread; returns ``[(knob, previous)]`` for :func:`_restore`."""
    saved = []
    for k in knobs:
        try:
            before = k.get()
            previous = k.set(1)
        except Exception:  # an unexpected ABI: leave it alone rather than fail a solve
            continue
        # MKL_Set_Num_Threads_Local returns the thread's previous local setting (0 = follow the global
        # one): restoring that, not the count it implied, leaves the thread exactly as it was
        saved.append((k, previous if k.returns_previous else before))
    return saved


def _restore(saved) -> None:
    for k, n in reversed(saved):
        try:
            if n is not None:
                k.set(n)
        except Exception:
            pass


def _enter(knobs) -> None:
    with _LOCK:
        if _STATE["depth"] == 0:
            _STATE["saved"] = _limit([k for k in knobs if not k.local])
        _STATE["depth"] += 1
    if not hasattr(_LOCAL, "depth"):
        _LOCAL.depth, _LOCAL.saved, _LOCAL.done = 0, [], set()
    # per-thread settings: any not yet limited on this thread, also in a nested block (a library another
    # thread loaded while this one was inside its block)
    todo = [k for k in knobs if k.local and k.filepath not in _LOCAL.done]
    if todo:
        _LOCAL.saved += _limit(todo)
        _LOCAL.done.update(k.filepath for k in todo)
    _LOCAL.depth += 1


def _leave() -> None:
    _LOCAL.depth -= 1
    if _LOCAL.depth == 0:
        _restore(_LOCAL.saved)
        _LOCAL.saved, _LOCAL.done = [], set()
    with _LOCK:
        _STATE["depth"] -= 1
        if _STATE["depth"] == 0:
            _restore(_STATE["saved"])
            _STATE["saved"] = []


@contextmanager
def single_threaded_blas():
    """Every loaded BLAS on one thread inside the block, the previous counts restored after.

    Blocks nest and may be entered from several threads at once (see the module docstring).
    """
    _enter(_knobs())
    try:
        yield
    finally:
        _leave()


def refresh() -> None:
    """Scan the loaded libraries again: called once by whoever loads a BLAS with ctypes (fem.pardiso).

    A library found now is limited at once where a block is open: for the whole process if its pool is
    process-wide, for the calling thread if its setting is per thread (another thread inside a block
    limits it for itself at its next, possibly nested, entry).
    """
    with _LOCK:
        if _STATE["controller"] is None:
            return  # not scanned yet: the first block scans with the library loaded
        known = {k.filepath for k in _STATE["knobs"]}
        _STATE["controller"] = None
        new = [k for k in _knobs() if k.filepath not in known]
        if _STATE["depth"]:
            _STATE["saved"] += _limit([k for k in new if not k.local])
    if getattr(_LOCAL, "depth", 0):
        todo = [k for k in new if k.local and k.filepath not in _LOCAL.done]
        _LOCAL.saved += _limit(todo)
        _LOCAL.done.update(k.filepath for k in todo)


def prefer_sequential_mkl() -> None:
    """Ask for MKL's SEQUENTIAL threading layer in this process: for the processes diskxval owns only.

    MKL's threading layer is process-wide and can be chosen only before MKL's first call, not for a
    scope, so a library function never asks for it: the CLI's ``main`` and the worker processes of a
    LocalCluster diskxval starts do (:func:`diskxval.workflows.process_setup.configure_process`).
    :mod:`diskxval.fem.pardiso` applies it when it loads MKL (lazily; a flag here, so an entry point
    need not import the FE package).  Elsewhere MKL keeps the layer it picks and runs on one thread
    inside :func:`single_threaded_blas` all the same.
    """
    _STATE["mkl_sequential"] = True


def mkl_sequential_preferred() -> bool:
    """Whether :func:`prefer_sequential_mkl` was called in this process."""
    return _STATE["mkl_sequential"]
