"""Arrays one process of a run computed, read back by its other processes: a cache on files for one run.

``diskxval validate --jobs 2`` runs two processes, and both need the full system's FE rest basis (the Campbell
step's process for the Campbell diagram, the forced response and the pivot; the other for the animations at the
operating speed): a block Lanczos run of 130 modes, 3-4 s on the machine of docs/validate.md (Benchmark).  Inside
a :func:`run_files` block, :func:`fetch` keeps what it builds as one ``.npz`` file in the run's scratch folder, under
a digest of everything the value depends on; a process that asks for the same key later reads that file instead of
building the value again.

Why no number can depend on it: the key digests the inputs' bytes (:func:`diskxval.cache.array_key`) and the
settings that change the value, so a file holds the value the build would give, bit for bit (``np.save`` writes
the arrays' exact bytes; the builds run BLAS on one thread).  A key not on file -- the other process has not got
there yet, or no block is open -- is built here: the two processes never wait for each other.  A file is written
under a temporary name and renamed, so a reader sees a whole file or none.  The folder is the run's own
(a ``tempfile`` folder, removed on leaving the block that made it): nothing lands in the user's folders.

Example
-------
>>> import numpy as np
>>> with run_files():
...     a = fetch("demo", ["k", np.arange(3)], lambda: {"x": np.ones(2)})
...     b = fetch("demo", ["k", np.arange(3)], lambda: {"x": np.zeros(2)})   # read back: not built again
>>> b["x"].tolist()
[1.0, 1.0]
"""
from __future__ import annotations

import contextvars
import os
import tempfile
from contextlib import contextmanager, nullcontext
from pathlib import Path

import numpy as np

from diskxval.cache import array_key

_FOLDER: contextvars.ContextVar = contextvars.ContextVar("diskxval_run_files", default=None)


@contextmanager
def run_files(folder=None):
    """Inside the block :func:`fetch` keeps its values in ``folder``: another process's (given), else a new
    scratch folder, removed on leaving.

    Parameters
    ----------
    folder : str or Path, optional
        The folder of the run's first process (passed to the others); default a new one.

    Yields
    ------
    Path
        The folder (pass it to the run's other processes).
    """
    with nullcontext(folder) if folder is not None else tempfile.TemporaryDirectory(prefix="diskxval-run-") as where:
        token = _FOLDER.set(Path(where))
        try:
            yield Path(where)
        finally:
            _FOLDER.reset(token)


def fetch(kind: str, key, build) -> dict:
    """``build()``'s arrays, or the same arrays another process of this run kept under ``key``.

    Parameters
    ----------
    kind : str
        What the value is (the file's name starts with it).
    key : sequence
        Everything the value depends on: arrays (digested by their bytes) and plain values (by ``repr``).
    build : callable
        No arguments; returns ``{name: ndarray}``.

    Returns
    -------
    dict
        ``{name: ndarray}``.
    """
    folder = _FOLDER.get()
    if folder is None:
        return build()
    parts = [np.frombuffer(repr(k).encode(), np.uint8) if not isinstance(k, np.ndarray) else k for k in key]
    path = folder / f"{kind}-{array_key(*parts)}.npz"
    if path.exists():
        with np.load(path) as data:
            return {name: data[name] for name in data.files}
    value = build()
    fd, tmp = tempfile.mkstemp(dir=folder, suffix=".part")
    try:
        with os.fdopen(fd, "wb") as fh:
            np.savez(fh, **value)
        os.replace(tmp, path)   # a reader in the other process sees the whole file or none
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return value
