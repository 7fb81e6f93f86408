"""Independent work of one run on the process's other cores: threads, for numerics that release the GIL.

An FE solve spends most of its time in PARDISO, LAPACK and BLAS calls, which release Python's GIL: two
solves at different speeds on two threads take 0.62x the time of one after the other (the paper drive's
full system, 8 speeds on the 2-core machine of docs/validate.md, Benchmark, session 14), with the same bits.
``diskxval validate --jobs 1`` runs its steps on two lanes of one process (:func:`run_in_lanes`: a free lane takes
the next step whose needs have finished), and on a machine with more cores lends each lane's share to the
independent solves inside a step -- a Campbell diagram's grid speeds, a study's design points -- through
:func:`ordered_map`; with ``--jobs 2`` each of its two processes keeps to one thread on a 2-core machine.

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

#: a context variable: each lane of :func:`run_in_lanes` and each task of :func:`ordered_map` (a copy of its
#: caller's context) keeps its own count
_THREADS: contextvars.ContextVar = contextvars.ContextVar("diskxval_solve_threads", default=1)


def threads() -> int:
    """Threads :func:`ordered_map` uses: the :func:`solve_threads` count (also inside a task: a Campbell sweep's
    two models side by side, the FE's grid speeds inside its own, briefly three threads on two cores)."""
    return _THREADS.get()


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
    token = _THREADS.set(int(n))
    try:
        yield
    finally:
        _THREADS.reset(token)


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


def run_in_lanes(names, fn: Callable, needs: dict | None = None) -> dict:
    """``{name: fn(name)}`` for each of ``names``, on up to :func:`threads` lanes (threads), each name once and
    only after every name it ``needs`` (of those in ``names``) has finished.

    A free lane takes the first name, in the order of ``names``, whose needs are met: ``names`` is a priority
    list, and a name waits while its needs run on the other lane.  Built on :func:`ordered_map` (one task per
    lane): the same context, BLAS setting and interrupt behaviour.  Whatever finishes first, the result holds
    each name's value: a ``fn`` whose value depends on its name alone gives the same dict on any number of lanes.

    Parameters
    ----------
    names : sequence of str
        Each runs once; the order is the priority.
    fn : callable
        ``fn(name)``; may read what a name it needs left behind (the lanes' hand-over is under one lock).
    needs : dict, optional
        ``{name: names it needs}``; a need not in ``names`` counts as met.

    Returns
    -------
    dict
        ``{name: fn(name)}`` in the order of ``names``.

    Raises
    ------
    Exception
        The first failure in the order of ``names``: no name starts after a failure, the running ones finish.
        An interrupt leaves at once, as in :func:`ordered_map`; the lanes start no name after it.

    Example
    -------
    >>> with solve_threads(2):
    ...     run_in_lanes(["b", "a"], str.upper, needs={"b": ["a"]})
    {'b': 'B', 'a': 'A'}
    """
    names = list(names)
    needs = {n: [d for d in (needs or {}).get(n, ()) if d in names] for n in names}
    pending, done, failed, running = list(names), {}, {}, set()
    left = threading.Event()   # the caller has gone (an interrupt): the lanes take no more names
    turn = threading.Condition()

    def take():
        with turn:
            while not failed and not left.is_set() and pending:
                ready = next((n for n in pending if all(d in done for d in needs[n])), None)
                if ready is not None:
                    pending.remove(ready)
                    running.add(ready)
                    return ready
                if not running:
                    raise ValueError(f"run_in_lanes: {', '.join(pending)} need each other (a cycle)")
                turn.wait()   # the names left wait for one running on the other lane
            return None

    def lane(_):
        while (name := take()) is not None:
            try:
                value = fn(name)
            except BaseException as exc:   # an interrupt too: the other lane must not wait for this name
                with turn:
                    failed[name] = exc
                    running.discard(name)
                    turn.notify_all()
                raise
            with turn:
                done[name] = value
                running.discard(name)
                turn.notify_all()

    try:
        for _ in ordered_map(lane, range(min(threads(), len(names)))):
            pass
    except Exception:
        if not failed:   # not a name's failure (a cycle in needs); a name's is raised below, in the order of names,
            raise        # every lane finished (ordered_map waits for them)
    finally:
        with turn:       # after an interrupt the lanes finish the names they run and start no other
            left.set()
            turn.notify_all()
    for name in names:
        if name in failed:
            raise failed[name]
    return {name: done[name] for name in names}
