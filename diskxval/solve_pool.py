"""Independent solves of one study on the process's spare core: threads, for numerics that release the GIL.

An FE solve spends most of its time in PARDISO, LAPACK and BLAS calls, which release Python's GIL: two
solves at different speeds on two threads take 0.62x the time of one after the other (the paper drive's
full system, 8 speeds on the 2-core machine of docs/validate.md, Benchmark, session 14), with the same bits.
``diskxval validate --jobs 1`` runs its steps one after another in one process, and lends the second core to
the independent solves inside a step -- a Campbell diagram's grid speeds, a study's design points -- through
:func:`ordered_map`; with ``--jobs 2`` each of its two processes keeps to one thread.

Why the numbers cannot depend on the threads:

* every task runs BLAS, LAPACK and PARDISO on one thread (:func:`diskxval.threads.single_threaded_blas`), so
  each sum is made in one order whatever runs beside it;
* a task's result depends on its arguments alone: the caches it reads are keyed on exactly what their values
  depend on (:mod:`diskxval.cache`), a model's lazily built parts (the FE's rest basis and counts) are built
  under the model's lock and sized by the case alone, and the spectrum counts are exact integers;
* results come back in the order of the inputs, and a task's failure is raised there, in that order.

Each task runs in a copy of the caller's :mod:`contextvars` context: a ``shared_models`` block
(:func:`diskxval.compare.models.shared_models`) or a disabled cache (:func:`diskxval.cache.disabled`) holds inside
the tasks as it does around the call.  The default is one thread (a library caller's process is left as it was):
:func:`solve_threads` sets the count for a block.

Example
-------
>>> with solve_threads(2):
...     list(ordered_map(lambda x: x * x, [1, 2, 3]))
[1, 4, 9]
"""
from __future__ import annotations

import contextvars
import threading
from collections import deque
from concurrent.futures import Future
from contextlib import contextmanager
from typing import Callable, Iterable, Iterator

_STATE = {"threads": 1}


def threads() -> int:
    """Threads :func:`ordered_map` uses: the :func:`solve_threads` count (also inside a task: a Campbell sweep's
    two models side by side, the FE's grid speeds inside its own, briefly three threads on two cores)."""
    return _STATE["threads"]


@contextmanager
def solve_threads(n: int):
    """Inside the block, :func:`ordered_map` runs up to ``n`` tasks at a time (restored after).

    Parameters
    ----------
    n : int
        Threads, >= 1: the cores this process may use, less those of the other processes of the same run.
    """
    if int(n) < 1:
        raise ValueError(f"threads = {n!r}: expected >= 1")
    old = _STATE["threads"]
    _STATE["threads"] = int(n)
    try:
        yield
    finally:
        _STATE["threads"] = old


def _task(fn: Callable, context: contextvars.Context):
    def run(item):
        from diskxval.threads import single_threaded_blas
        with single_threaded_blas():
            return context.copy().run(fn, item)
    return run


def ordered_map(fn: Callable, items: Iterable) -> Iterator:
    """``map(fn, items)`` on up to :func:`threads` threads: results yielded in the order of ``items``.

    Parameters
    ----------
    fn : callable
        One argument; independent of the other items' calls (it may read shared, locked state).
    items : iterable

    Yields
    ------
    object
        ``fn(item)``, in the order of ``items``; the first failure, in that order, is raised when its turn comes
        (no task starts after it; the running ones finish first).  An interrupt (Ctrl-C, SIGTERM: not an
        ``Exception``) leaves at once: no task starts after it, and the running ones are left to the process's exit
        (daemon threads: a whole Campbell sweep may be running in one), whose cleanup does not wait for them.

    Example
    -------
    >>> list(ordered_map(str, range(3)))
    ['0', '1', '2']
    """
    items = list(items)
    n = min(threads(), len(items))
    if n <= 1:
        yield from map(fn, items)
        return
    run = _task(fn, contextvars.copy_context())
    futures = [Future() for _ in items]
    todo = deque(zip(futures, items))
    stop = threading.Event()

    def worker():
        while not stop.is_set():
            try:
                fut, item = todo.popleft()   # deque.popleft is atomic: each item is taken once
            except IndexError:
                return
            if fut.set_running_or_notify_cancel():
                try:
                    fut.set_result(run(item))
                except BaseException as exc:  # the caller raises it in its turn
                    fut.set_exception(exc)
    pool = [threading.Thread(target=worker, name=f"diskxval-solve-{k}", daemon=True) for k in range(n)]
    for t in pool:
        t.start()
    try:
        for fut in futures:
            yield fut.result()
    except Exception:
        stop.set()
        for t in pool:   # a failure: the running tasks finish before the caller handles it (no solve left behind)
            t.join()
        raise
    finally:
        stop.set()
