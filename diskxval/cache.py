"""Per-process caches shared by both models: an LRU keyed on exactly what its value depends on.

Sweeps build one model per point, but most sweep parameters leave the expensive, geometry-only data
alone; ``reduced`` (plate bases, 1-D families, disk blocks: ``reduced.cache``) and ``fem`` (unit
matrices per mesh, projections per layout, SuperLU orderings per pattern) keep it in :class:`LRU` caches.
A changed field is a different key: a miss.  :func:`disabled` builds everything afresh in this thread and
its :mod:`diskxval.solve_pool` tasks (what the tests compare cached results with); :func:`clear` empties every cache.

Example
-------
>>> from diskxval.cache import LRU
>>> c = LRU("demo", 2)
>>> c.get(("a", 1.0), lambda: 41) + 1, c.get(("a", 1.0), lambda: 0), (c.hits, c.misses)
(42, 41, (1, 1))
"""
from __future__ import annotations

import contextvars
import hashlib
import threading
from collections import OrderedDict
from contextlib import contextmanager

import numpy as np

_ALL: list = []
#: per context: a test or benchmark disabling caches does not disturb other threads; the tasks of
#: diskxval.solve_pool.ordered_map run in a copy of their caller's context, so inside its block too
_OFF: contextvars.ContextVar = contextvars.ContextVar("diskxval_caches_off", default=False)


class LRU:
    """Least-recently-used map of at most ``size`` values built by ``make()`` on a miss.

    Parameters
    ----------
    name : str
        For :func:`stats`.
    size : int
        Entries kept (each holds one geometry's shapes: kilobytes to a few megabytes).
    """

    def __init__(self, name: str, size: int):
        self.name, self.size = name, int(size)
        self._data: OrderedDict = OrderedDict()
        self._lock = threading.Lock()   # Dask workers may run several threads in one process
        self.hits = self.misses = 0
        _ALL.append(self)

    def get(self, key, make):
        """The value for ``key``, built by ``make()`` (outside the lock) if absent.

        Parameters
        ----------
        key : hashable
            Exactly the fields the value depends on.
        make : callable
            No arguments; returns the value.

        Returns
        -------
        object
        """
        if _OFF.get():
            return make()
        with self._lock:
            if key in self._data:
                self._data.move_to_end(key)
                self.hits += 1
                return self._data[key]
            self.misses += 1
        value = make()
        with self._lock:
            self._data[key] = value
            while len(self._data) > self.size:
                self._data.popitem(last=False)
        return value

    def __len__(self) -> int:
        return len(self._data)

    def clear(self):
        """Forget every entry and the counts."""
        with self._lock:
            self._data.clear()
            self.hits = self.misses = 0


def clear():
    """Empty every cache (both models')."""
    for c in _ALL:
        c.clear()


def stats() -> dict:
    """``{name: (hits, misses, entries)}`` of every cache."""
    return {c.name: (c.hits, c.misses, len(c._data)) for c in _ALL}


@contextmanager
def disabled():
    """Inside the block (this thread and its solve_pool tasks) every cache is bypassed: each value is built afresh,
    nothing stored."""
    token = _OFF.set(True)
    try:
        yield
    finally:
        _OFF.reset(token)


def array_key(*arrays) -> str:
    """A digest of the arrays' dtypes, shapes and bytes: the cache key of what is built from them.

    Example
    -------
    >>> array_key(np.arange(3)) == array_key(np.arange(3)) != array_key(np.arange(3.0))
    True
    """
    h = hashlib.blake2b(digest_size=16)
    for arr in arrays:
        arr = np.ascontiguousarray(arr)
        h.update(str((arr.dtype, arr.shape)).encode())
        h.update(arr.tobytes())
    return h.hexdigest()


def pattern_key(A) -> str:
    """:func:`array_key` of a compressed sparse matrix's sparsity pattern (shape and index arrays)."""
    return array_key(np.asarray(A.shape), A.indptr, A.indices)


def frozen(*arrays):
    """Mark arrays read-only (shared cached values must not be changed in place); returns them."""
    for a in arrays:
        if isinstance(a, np.ndarray):
            a.setflags(write=False)
    return arrays


def memo(store: dict, key, make, size: int = 16):
    """``store[key]``, built by ``make()`` once (read-only); ``store`` is cleared past ``size`` entries.

    For evaluations of a cached basis on point sets (the labelling grid of every point).
    """
    if _OFF.get():
        return make()
    out = store.get(key)
    if out is None:
        out = make()
        frozen(out)
        if len(store) >= size:
            store.clear()
        store[key] = out
    return out
