"""Pixels of a mode-shape PNG: read, blank or not, colours back to values, where a panel lies.

The primitives of :mod:`workflows.image_checks`, with no renderer: a PNG is read with
``matplotlib.image`` and pixel colours are mapped back to ``w / max|w|`` by the nearest entry of the
colour map :data:`workflows.image_fields.CMAP` (only pixels within ``max_dist`` of a map entry count;
background, text, nodal lines and anti-aliased edges are rejected); a panel's centre and pixels per
metre follow from the layout rules of :mod:`workflows.image_fields` alone.

Example
-------
>>> dark_pixels(np.zeros((1, 2, 3))).tolist()
[[True, True]]
"""
from __future__ import annotations

import os
from functools import lru_cache
from typing import Optional, Sequence

import numpy as np

from diskxval.cache import LRU

from .image_fields import CMAP, N_COLORS, layout, view_scale


def read_png(path) -> np.ndarray:
    """RGB pixels of a PNG as floats in ``[0, 1]``, shape ``(height, width, 3)``.

    Parameters
    ----------
    path : str, Path or ndarray
        A PNG file, or a picture's ``uint8`` pixels ``(height, width, 3)`` kept in memory (a read-back view that is
        never published: :func:`workflows.images.render_pair` with ``path=None``), decoded as its PNG would be.

    Returns
    -------
    ndarray of float

    Example
    -------
    >>> read_png("mode.png").shape    # doctest: +SKIP
    (600, 800, 3)
    """
    from .png_writer import pending_image, written
    if isinstance(path, np.ndarray):
        if not _rgb8(path):
            raise ValueError(f"pixels {path.dtype} {path.shape}: expected uint8 (height, width, 3)")
        img, key = path, ("pixels", id(path))
    else:   # a picture still with png_writer's writer: its pixels, not its file
        img = pending_image(path)
        key = ("pending", os.path.abspath(path), id(img))
    if img is not None and _rgb8(img):
        # the entry keeps img alive, so no later image can take over its id
        return _PNGS.get(key, lambda: (img, decoded_pixels(img)))[1]
    written(path)
    return _PNGS.get(_file_key(path), lambda: _decode_png(path))


def _rgb8(img: np.ndarray) -> bool:
    return img.dtype == np.uint8 and img.ndim == 3 and img.shape[2] == 3


def _file_key(path) -> tuple:
    st = os.stat(path)
    return os.path.abspath(path), st.st_ino, st.st_mtime_ns, st.st_size


def decoded_pixels(img: np.ndarray) -> np.ndarray:
    """``uint8`` RGB pixels as :func:`read_png` decodes them from a PNG file: ``v / 255`` in float32, as float
    (matplotlib's 8-bit PNG reading), read-only."""
    pixels = np.divide(img, 255, dtype=np.float32).astype(float)
    pixels.flags.writeable = False
    return pixels


#: the last few decoded images: a still's checks read its file several times (blank, colours, nodal counts); the
#: key holds the file's inode, modification time and size, so a rewritten file is decoded afresh
_PNGS = LRU("decoded PNG images", 4)


def _decode_png(path) -> np.ndarray:
    import matplotlib.image as mpimg
    img = np.asarray(mpimg.imread(str(path)), float)
    if img.ndim == 2:
        img = np.repeat(img[:, :, None], 3, axis=2)
    if img.max() > 1.0:  # 8-bit integers read by a non-PNG path
        img = img / 255.0
    img = np.ascontiguousarray(img[:, :, :3])
    img.flags.writeable = False  # shared by the callers of read_png
    return img


def most_common(key: np.ndarray) -> int:
    """The most common value of ``key`` (the smallest of tied ones, as an argmax over a count per value would give).

    A rendered picture is mostly background: the most common value of every 16th pixel is the answer when it fills
    more than half of the whole (a majority is the unique most common value, so nothing else need be counted);
    else a sort of the few distinct values, not a count array over all 2^24 colours.

    Example
    -------
    >>> most_common(np.array([5, 3, 3, 5, 7])), most_common(np.array([2, 9, 9, 9]))
    (3, 9)
    """
    colours, counts = np.unique(key[::16], return_counts=True)
    guess = colours[np.argmax(counts)]
    if 2 * np.count_nonzero(key == guess) > key.size:
        return int(guess)
    colours, counts = np.unique(key, return_counts=True)
    return int(colours[np.argmax(counts)])


def blank_stats(path, tol: float = 0.05) -> dict:
    """Background colour and how much of the image differs from it.

    Parameters
    ----------
    path : str or Path
    tol : float
        A pixel differs from the background when some channel differs by more
        than ``tol`` (on ``0..1``).

    Returns
    -------
    dict
        ``background`` (RGB), ``fraction`` of differing pixels, ``std`` of all
        channel values, ``coloured`` fraction (pixels whose channels differ from
        each other by more than ``tol``: colour-map pixels, not black text).

    Example
    -------
    >>> blank_stats("mode.png")["fraction"]     # doctest: +SKIP
    0.41
    """
    img = read_png(path)
    # the PNG's own 8-bit values (read_png's floats are k / 255): integer arithmetic from here, a third of the
    # floating-point time; a difference of k levels is k / 255 on 0..1, never within 1e-3 of 0.05 (12.75 levels)
    q = (img.reshape(-1, 3) * 255 + 0.5).astype(np.int16)
    r, g, b = q[:, 0], q[:, 1], q[:, 2]
    key = (r.astype(np.int32) << 16) | (g.astype(np.int32) << 8) | b
    bg_key = most_common(key)
    bq = ((bg_key >> 16) & 255, (bg_key >> 8) & 255, bg_key & 255)
    lim = tol * 255
    # channel maxima by elementwise maximum: the same values as a reduction over the channel axis, without its cost
    diff = np.maximum(np.maximum(np.abs(r - bq[0]), np.abs(g - bq[1])), np.abs(b - bq[2])) > lim
    chroma = (np.maximum(np.maximum(r, g), b) - np.minimum(np.minimum(r, g), b)) > lim
    return {"background": tuple(c / 255.0 for c in bq), "fraction": float(diff.mean()),
            "std": float(img.std()), "coloured": float(chroma.mean())}


def is_blank(path, min_fraction: float = 0.05, tol: float = 0.05) -> bool:
    """Whether an image shows (almost) nothing but its background.

    Blank when fewer than ``min_fraction`` of the pixels differ from the most
    common colour by more than ``tol``, or when the image has no colour
    variance at all.  A rendered mode covers ~20-45 % of the image; text and
    the colour bar alone stay below ~3 %.

    Parameters
    ----------
    path : str or Path
        PNG file.
    min_fraction : float
        Smallest non-background share of a real picture.
    tol : float
        Channel difference counted as "different" (``0..1`` scale).

    Returns
    -------
    bool

    Example
    -------
    >>> is_blank("mode.png")     # doctest: +SKIP
    False
    """
    st = blank_stats(path, tol)
    return st["fraction"] < min_fraction or st["std"] < 1e-3


@lru_cache(maxsize=4)
def _lut(cmap: str, n: int):
    import matplotlib
    from scipy.spatial import cKDTree
    colours = np.asarray(matplotlib.colormaps[cmap].resampled(n)(np.arange(n)))[:, :3]
    values = -1.0 + 2.0 * (np.arange(n) + 0.5) / n
    return cKDTree(colours), values


def colours_to_values(rgb: np.ndarray, cmap: str = CMAP, n_colors: int = N_COLORS,
                      max_dist: float = 0.03) -> np.ndarray:
    """Map RGB pixels back to ``w / max|w|`` in ``[-1, 1]`` through the colour map.

    Parameters
    ----------
    rgb : ndarray, shape (..., 3)
        Colours on ``0..1``.
    cmap : str
        Matplotlib colour-map name used for the rendering.
    n_colors : int
        Number of colour-map entries used for the rendering.
    max_dist : float
        Largest RGB distance to the nearest map entry still accepted.

    Returns
    -------
    ndarray, shape (...)
        Values, ``nan`` where the pixel is not a colour-map colour.

    Example
    -------
    >>> colours_to_values(np.array([[0.706, 0.016, 0.150]]))   # coolwarm's red end
    array([0.99609375])
    """
    tree, values = _lut(cmap, int(n_colors))
    flat = np.asarray(rgb, float).reshape(-1, 3)
    dist, idx = tree.query(flat)
    out = np.where(dist <= max_dist, values[idx], np.nan)
    return out.reshape(np.shape(rgb)[:-1])


def panel_geometry(image_shape, case, part: str, panel: Optional[tuple] = None,
                   parts: Sequence[str] = ("disk",), pair: bool = False, column: int = 0) -> dict:
    """Where a part's panel lies in an image drawn by :mod:`workflows.images`.

    Parameters
    ----------
    image_shape : tuple
        ``(height, width, ...)`` of the PNG.
    case : diskxval.Case
        The case the image was drawn for (sizes).
    part : str
        ``"disk"`` or ``"base"``.
    panel : tuple of int, optional
        ``(row, col)``; default from :func:`workflows.images.layout` with
        ``parts``, ``pair`` and ``column``.
    parts : sequence of str
        Parts drawn (``modes.has_part``), in order ``disk``, ``base``.
    pair : bool
        Whether the image is a pair (``render_pair``).
    column : int
        For a pair: 0 left model, 1 right model.

    Returns
    -------
    dict
        ``center`` (row, col) [px] of the world point
        :func:`workflows.images.view_center`, ``px_per_m`` and the panel box
        ``rows``, ``cols`` (slices).

    Example
    -------
    >>> from diskxval import load_case
    >>> g = panel_geometry((600, 800), load_case("paper"), "disk")
    >>> g["center"]
    (300.0, 400.0)
    """
    shape, _, panels = layout(tuple(parts), pair)
    row, col = panel if panel is not None else panels[(part, column)]
    H, W = image_shape[0], image_shape[1]
    ph, pw = H / shape[0], W / shape[1]
    ps = view_scale(part, case, pw / ph)
    return {"center": (ph * (row + 0.5), pw * (col + 0.5)), "px_per_m": (ph / 2) / ps,
            "rows": slice(int(round(ph * row)), int(round(ph * (row + 1)))),
            "cols": slice(int(round(pw * col)), int(round(pw * (col + 1))))}


def sample_pixels(img: np.ndarray, rows: np.ndarray, cols: np.ndarray, max_dist: float) -> np.ndarray:
    ri = np.clip(np.round(rows).astype(int), 0, img.shape[0] - 1)
    ci = np.clip(np.round(cols).astype(int), 0, img.shape[1] - 1)
    return colours_to_values(img[ri, ci], max_dist=max_dist)


DARK_LEVEL = 0.3  #: a pixel is "dark" (a drawn nodal line) when every channel is below this (colour map >= 0.5)


def dark_pixels(img: np.ndarray, level: float = DARK_LEVEL) -> np.ndarray:
    """Boolean mask of near-black pixels (nodal lines; the grey outlines and the colour map are lighter).

    Example
    -------
    >>> dark_pixels(np.array([[[0.0, 0.0, 0.0], [0.41, 0.41, 0.41]]])).tolist()
    [[True, False]]
    """
    return np.asarray(img)[..., :3].max(axis=-1) < level
