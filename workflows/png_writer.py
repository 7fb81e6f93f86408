"""Rendered pictures encoded and written on a second thread while the next one is drawn.

zlib's compression and pillow's GIF quantising and encoding release Python's GIL, so a picture's PNG encoding
(40-60 ms for a report still in software GL's window size) or an animation's GIF can run beside the drawing of
the next picture.  Inside :func:`background_writes`,
:func:`write_png` hands the pixels to one writer thread and returns; the block ends when every file is written
(and raises the first failure).  A picture read back inside the block (:func:`workflows.image_pixels.read_png`)
is neither waited for nor decoded: until the next picture is queued, the read-back takes the pixels handed to the
writer (:func:`pending_image`), as matplotlib's PNG reader would decode them from the file; later, it waits for the
file (:func:`written`) and decodes it.

The files are the same bytes as those written in the caller's thread (one encoder call on the same pixels), each
written atomically.

Example
-------
>>> import numpy as np, tempfile, pathlib
>>> folder = pathlib.Path(tempfile.mkdtemp())
>>> with background_writes():
...     _ = write_png(folder / "a.png", np.zeros((4, 6, 3), np.uint8))
>>> (folder / "a.png").stat().st_size > 0
True
"""
from __future__ import annotations

import contextvars
import os
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from pathlib import Path

import numpy as np

#: the open block's (writer thread, {absolute path: (pending write, its PNG's pixels or None)}), per context
_WRITER: contextvars.ContextVar = contextvars.ContextVar("diskxval_png_writer", default=None)


@contextmanager
def background_writes():
    """Inside the block, :func:`write_png` encodes and writes on one writer thread; the block ends with every file
    written (its first failure raised)."""
    if _WRITER.get() is not None:  # nested: the outer block's writer
        yield
        return
    pool, pending = ThreadPoolExecutor(1, thread_name_prefix="diskxval-png"), {}
    token = _WRITER.set((pool, pending))
    try:
        yield
        for fut, _ in list(pending.values()):
            fut.result()
    finally:
        _WRITER.reset(token)
        pool.shutdown(wait=True)   # a failure inside the block: the queued files are still finished, whole


def write_png(path, img: np.ndarray, compress_level: int | None = None) -> Path:
    """Write ``img`` (``uint8``, ``(h, w, 3)``) as a PNG at ``path``, atomically: now, or on the writer thread
    inside :func:`background_writes` (a copy of ``img``).

    Parameters
    ----------
    path : str or Path
    img : ndarray of uint8
    compress_level : int, optional
        zlib level (default PIL's: the bytes of pyvista's ``screenshot(file)``).

    Returns
    -------
    Path
    """
    # a copy: a renderer's image may be a view of a buffer it fills again for the next picture
    img = np.array(img, copy=True)
    return _later(path, img, _write, img, compress_level)


def write_later(path, write, *args) -> Path:
    """``write(path, *args)`` on the writer thread inside :func:`background_writes`, else now (the arguments are
    not to be changed by the caller after this call): a GIF's quantising and encoding, a PNG's.

    Returns
    -------
    Path
        ``path``.
    """
    return _later(path, None, write, *args)


def _later(path, img, write, *args) -> Path:
    path = Path(path)
    writer = _WRITER.get()
    if writer is None:
        write(path, *args)
        return path
    pool, pending = writer
    for key in [k for k, (fut, _) in pending.items() if fut.done()]:  # finished ones: their failures raised here
        pending.pop(key)[0].result()
    key = os.path.abspath(path)
    if key in pending:  # the same file again: after the first write, in order
        pending.pop(key)[0].result()
    pending[key] = (pool.submit(write, path, *args), img)
    return path


def pending_image(path):
    """The pixels (``uint8``) of a :func:`write_png` of ``path`` not yet collected (the last one queued, or one still
    on the writer thread), else None: a read-back need not wait for the file."""
    writer = _WRITER.get()
    entry = None if writer is None else writer[1].get(os.path.abspath(path))
    return None if entry is None else entry[1]


def written(path) -> None:
    """Wait for a pending write of ``path`` (nothing to wait for outside a block); its failure is raised here."""
    writer = _WRITER.get()
    if writer is not None:
        entry = writer[1].pop(os.path.abspath(path), None)
        if entry is not None:
            entry[0].result()


def _write(path: Path, img: np.ndarray, compress_level) -> None:
    from PIL import Image
    from diskxval.io import atomic_path
    with atomic_path(path) as tmp:
        Image.fromarray(img).save(tmp, format="PNG", **({} if compress_level is None else
                                                        {"compress_level": compress_level}))
