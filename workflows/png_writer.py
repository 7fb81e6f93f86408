"""Rendered pictures encoded and written on a second thread while the next one is drawn.

zlib's compression and pillow's GIF quantising and encoding release Python's GIL, so a picture's PNG encoding
(40-60 ms for a report still in software GL's window size) or an animation's GIF can run beside the drawing of
the next picture.  Inside :func:`background_writes`,
:func:`write_png` hands the pixels to one writer thread and returns; the block ends when every file is written
(and raises the first failure).  A picture read back inside the block (:func:`workflows.image_pixels.read_png`)
waits for its own file first (:func:`written`), and is not decoded again: the writer leaves the pixels it wrote in
the decoded-image cache, under the written file's identity, as the decoder would have made them.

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

#: the open block's (writer thread, {absolute path: pending write}), per context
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
        for fut in list(pending.values()):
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
    return write_later(path, _write, np.array(img, copy=True), compress_level)


def write_later(path, write, *args) -> Path:
    """``write(path, *args)`` on the writer thread inside :func:`background_writes`, else now (the arguments are
    not to be changed by the caller after this call): a GIF's quantising and encoding, a PNG's.

    Returns
    -------
    Path
        ``path``.
    """
    path = Path(path)
    writer = _WRITER.get()
    if writer is None:
        write(path, *args)
        return path
    pool, pending = writer
    key = os.path.abspath(path)
    if key in pending:  # the same file again: after the first write, in order
        pending.pop(key).result()
    pending[key] = pool.submit(write, path, *args)
    return path


def written(path) -> None:
    """Wait for a pending :func:`write_png` of ``path`` (nothing to wait for outside a block); its failure is
    raised here."""
    writer = _WRITER.get()
    if writer is not None:
        fut = writer[1].pop(os.path.abspath(path), None)
        if fut is not None:
            fut.result()


def _write(path: Path, img: np.ndarray, compress_level) -> None:
    from PIL import Image
    from diskxval.io import atomic_path
    from .image_pixels import remember_png
    with atomic_path(path) as tmp:
        Image.fromarray(img).save(tmp, format="PNG", **({} if compress_level is None else
                                                        {"compress_level": compress_level}))
    remember_png(path, img)
