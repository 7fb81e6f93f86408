"""Read mode-shape PNGs back and check they show what they should.

The checks need no renderer: the PNG is read with ``matplotlib.image`` and
pixel colours are mapped back to ``w / max|w|`` by the nearest entry of the
colour map :data:`workflows.images.CMAP` (only pixels within ``max_dist`` of a
map entry count; background, text, nodal lines and anti-aliased edges are
rejected).  That is exact for ``view="top"`` images, which are unlit; the
panel geometry (centre and metres per pixel) follows from the layout rules
in :mod:`workflows.images` alone.

* :func:`is_blank` - an image with (almost) nothing but background;
* :func:`disk_circle_values` / :func:`nodal_diameters_from_image` - sample
  the disk panel on a circle, count sign changes ``2 n``;
* :func:`plate_values` / :func:`plate_half_waves_from_image` - sample the
  plate panel on a grid, count half-waves along the row and the column
  through the largest value.

Example
-------
>>> from diskxval.workflows.images import render_mode
>>> from diskxval.workflows.image_checks import is_blank, nodal_diameters_from_image
>>> p = render_mode(modes, 2, "m2.png", view="top")      # doctest: +SKIP
>>> is_blank(p), nodal_diameters_from_image(p)           # doctest: +SKIP
(False, 2)
"""
from __future__ import annotations

from functools import lru_cache
from typing import Optional, Sequence

import numpy as np

from .images import CMAP, N_COLORS, layout, view_center, view_scale


def read_png(path) -> np.ndarray:
    """RGB pixels of a PNG as floats in ``[0, 1]``, shape ``(height, width, 3)``.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    ndarray of float

    Example
    -------
    >>> read_png("mode.png").shape    # doctest: +SKIP
    (600, 800, 3)
    """
    import matplotlib.image as mpimg
    img = np.asarray(mpimg.imread(str(path)), float)
    if img.ndim == 2:
        img = np.repeat(img[:, :, None], 3, axis=2)
    if img.max() > 1.0:  # 8-bit integers read by a non-PNG path
        img = img / 255.0
    return img[:, :, :3]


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
    q = np.round(img.reshape(-1, 3) * 255).astype(np.int32)
    key = (q[:, 0] << 16) | (q[:, 1] << 8) | q[:, 2]
    vals, counts = np.unique(key, return_counts=True)
    bg_key = int(vals[np.argmax(counts)])
    bg = np.array([(bg_key >> 16) & 255, (bg_key >> 8) & 255, bg_key & 255]) / 255.0
    diff = np.abs(img.reshape(-1, 3) - bg).max(axis=1) > tol
    chroma = (img.max(axis=2) - img.min(axis=2)).ravel() > tol
    return {"background": tuple(float(c) for c in bg), "fraction": float(diff.mean()),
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


def _sample(img: np.ndarray, rows: np.ndarray, cols: np.ndarray, max_dist: float) -> np.ndarray:
    ri = np.clip(np.round(rows).astype(int), 0, img.shape[0] - 1)
    ci = np.clip(np.round(cols).astype(int), 0, img.shape[1] - 1)
    return colours_to_values(img[ri, ci], max_dist=max_dist)


def disk_circle_values(path, case, radius: float = 0.8, nsamples: int = 720, max_dist: float = 0.03,
                       **where) -> tuple:
    """Colour-decoded ``w / max|w|`` on a circle of the disk panel of a top view.

    Parameters
    ----------
    path : str or Path
        PNG drawn with ``view="top"``.
    case : diskxval.Case
    radius : float
        Circle radius as a fraction of the disk radius ``b``.
    nsamples : int
        Points on the circle.
    max_dist : float
        See :func:`colours_to_values`.
    **where
        ``panel``, ``parts``, ``pair``, ``column`` for :func:`panel_geometry`.

    Returns
    -------
    theta : ndarray
        Angles [rad] (from +x, counter-clockwise, as in the model).
    values : ndarray
        Decoded values, ``nan`` where a pixel is not a colour-map colour.

    Example
    -------
    >>> t, v = disk_circle_values("m2.png", case)    # doctest: +SKIP
    """
    img = read_png(path)
    g = panel_geometry(img.shape, case, "disk", **where)
    cy, cx = g["center"]
    rho = radius * case.disk.b * g["px_per_m"]
    t = 2 * np.pi * np.arange(nsamples) / nsamples
    # the PNG's first row is the top of the picture: world +y is up
    return t, _sample(img, cy - 0.5 - rho * np.sin(t), cx - 0.5 + rho * np.cos(t), max_dist)


def count_sign_changes(values: np.ndarray, dead_band: float = 0.2, cyclic: bool = False) -> int:
    """Sign changes of a sampled signal, ignoring ``nan`` and small values.

    Parameters
    ----------
    values : ndarray
    dead_band : float
        Values with ``|v| <= dead_band * max|v|`` are ignored (noise near nodes).
    cyclic : bool
        Also count the change from the last to the first kept value.

    Returns
    -------
    int

    Example
    -------
    >>> count_sign_changes(np.cos(2 * np.linspace(0, 2 * np.pi, 100, endpoint=False)), cyclic=True)
    4
    """
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    if v.size == 0 or np.max(np.abs(v)) == 0:
        return 0
    s = np.sign(v[np.abs(v) > dead_band * np.max(np.abs(v))])
    if s.size < 2:
        return 0
    n = int(np.count_nonzero(np.diff(s)))
    if cyclic and s[-1] != s[0]:
        n += 1
    return n


AUTO_RADII = (0.6, 0.7, 0.8, 0.9, 0.97)  #: circles tried when ``radius=None`` (fractions of b)


def nodal_diameters_from_image(path, case, radius: Optional[float] = 0.8, dead_band: float = 0.2,
                               **where) -> int:
    """Nodal diameters ``n`` read from a top-view image: sign changes on a circle / 2.

    Parameters
    ----------
    path : str or Path
        PNG drawn with ``view="top"``.
    case : diskxval.Case
    radius : float or None
        Circle radius as a fraction of ``b`` (pick one away from nodal
        circles); ``None``: of :data:`AUTO_RADII` the circle with the largest
        RMS decoded value.
    dead_band : float
        See :func:`count_sign_changes`.
    **where
        ``panel``, ``parts``, ``pair``, ``column`` for :func:`panel_geometry`.

    Returns
    -------
    int
        ``n`` (half the number of sign changes, rounded down).

    Example
    -------
    >>> nodal_diameters_from_image("m2.png", case)    # doctest: +SKIP
    2
    """
    if radius is None:
        rings = [disk_circle_values(path, case, radius=r, **where)[1] for r in AUTO_RADII]
        def rms(x):
            ok = np.isfinite(x)
            return float(np.sqrt(np.mean(x[ok] ** 2)) * ok.mean()) if ok.any() else -1.0
        v = max(rings, key=rms)
    else:
        _, v = disk_circle_values(path, case, radius=radius, **where)
    return count_sign_changes(v, dead_band, cyclic=True) // 2


def plate_values(path, case, nx: int = 120, ny: Optional[int] = None, inset: float = 0.02,
                 max_dist: float = 0.03, **where) -> tuple:
    """Colour-decoded ``w / max|w|`` of the plate panel of a top view on a grid.

    Parameters
    ----------
    path : str or Path
        PNG drawn with ``view="top"``.
    case : diskxval.Case
    nx, ny : int
        Sample grid (``ny`` default in proportion to ``Lb / La``).
    inset : float
        Keep this fraction of ``La``, ``Lb`` away from the edges.
    max_dist : float
        See :func:`colours_to_values`.
    **where
        ``panel``, ``parts``, ``pair``, ``column`` for :func:`panel_geometry`;
        ``parts`` defaults to ``("base",)``.

    Returns
    -------
    X, Y, V : ndarray, shape (nx, ny)
        Sample coordinates [m] and decoded values (``nan`` off the colour map).

    Example
    -------
    >>> X, Y, V = plate_values("plate21.png", case)    # doctest: +SKIP
    """
    img = read_png(path)
    where.setdefault("parts", ("base",))
    g = panel_geometry(img.shape, case, "base", **where)
    p = case.baseplate
    ny = ny or max(3, int(round(nx * p.Lb / p.La)))
    x = np.linspace(inset * p.La, (1 - inset) * p.La, nx)
    y = np.linspace(inset * p.Lb, (1 - inset) * p.Lb, ny)
    X, Y = np.meshgrid(x, y, indexing="ij")
    cy, cx = g["center"]
    x0, y0 = view_center("base", case)
    k = g["px_per_m"]
    V = _sample(img, cy - 0.5 - (Y - y0) * k, cx - 0.5 + (X - x0) * k, max_dist)
    return X, Y, V


def plate_half_waves_from_image(path, case, dead_band: float = 0.2, **where) -> tuple:
    """Half-wave counts ``(m, n)`` along x and y read from a top-view plate panel.

    Counts sign changes (+1) along the sample row and column through the
    largest decoded ``|w|``.

    Parameters
    ----------
    path : str or Path
        PNG drawn with ``view="top"``.
    case : diskxval.Case
    dead_band : float
        See :func:`count_sign_changes`.
    **where
        As for :func:`plate_values`.

    Returns
    -------
    tuple of int
        ``(m, n)``.

    Example
    -------
    >>> plate_half_waves_from_image("plate21.png", case)    # doctest: +SKIP
    (2, 1)
    """
    _, _, V = plate_values(path, case, **where)
    A = np.where(np.isfinite(V), np.abs(V), -1.0)
    i, j = np.unravel_index(int(np.argmax(A)), A.shape)
    return (count_sign_changes(V[:, j], dead_band) + 1, count_sign_changes(V[i, :], dead_band) + 1)


DARK_LEVEL = 0.3  #: a pixel is "dark" (a drawn nodal line) when every channel is below this (colour map >= 0.5)


def dark_pixels(img: np.ndarray, level: float = DARK_LEVEL) -> np.ndarray:
    """Boolean mask of near-black pixels (nodal lines; the grey outlines and the colour map are lighter).

    Example
    -------
    >>> dark_pixels(np.array([[[0.0, 0.0, 0.0], [0.41, 0.41, 0.41]]])).tolist()
    [[True, False]]
    """
    return np.asarray(img)[..., :3].max(axis=-1) < level


def nodal_ray_coverage(path, case, theta: float, r_range: tuple = (0.1, 0.9), nsamples: int = 200,
                       halo_px: int = 2, **where) -> float:
    """Share of a radial ray of the disk panel (top view) that lies on a drawn nodal line.

    Parameters
    ----------
    path : str or Path
        PNG drawn with ``view="top"``.
    case : diskxval.Case
    theta : float
        Ray angle [rad] (from +x, counter-clockwise).
    r_range : tuple of float
        Part of the ray checked, as fractions of ``a -> b`` (0 = hub, 1 = rim).
    nsamples : int
        Points along the ray.
    halo_px : int
        A sample counts when a dark pixel lies within this many pixels (line width, rounding).
    **where
        ``panel``, ``parts``, ``pair``, ``column`` for :func:`panel_geometry`.

    Returns
    -------
    float
        In ``[0, 1]``: about 1 along a drawn nodal diameter, about 0 elsewhere.

    Example
    -------
    >>> nodal_ray_coverage("m1.png", case, np.pi / 2)    # doctest: +SKIP
    1.0
    """
    img = read_png(path)
    dark = dark_pixels(img)
    g = panel_geometry(img.shape, case, "disk", **where)
    cy, cx = g["center"]
    a, b = case.disk.a, case.disk.b
    r = a + (b - a) * np.linspace(r_range[0], r_range[1], nsamples)
    rows = np.round(cy - 0.5 - r * g["px_per_m"] * np.sin(theta)).astype(int)
    cols = np.round(cx - 0.5 + r * g["px_per_m"] * np.cos(theta)).astype(int)
    hit = np.zeros(nsamples, bool)
    for dr in range(-halo_px, halo_px + 1):
        for dc in range(-halo_px, halo_px + 1):
            rr = np.clip(rows + dr, 0, img.shape[0] - 1)
            cc = np.clip(cols + dc, 0, img.shape[1] - 1)
            hit |= dark[rr, cc]
    return float(hit.mean())


def plate_corner_dark_pixels(path, case, size: float = 0.06, **where) -> dict:
    """Dark (nodal-line) pixels inside a square at each plate corner of a top view.

    Parameters
    ----------
    path : str or Path
        PNG drawn with ``view="top"``.
    case : diskxval.Case
    size : float
        Side of the corner squares as a fraction of ``min(La, Lb)``.
    **where
        As for :func:`plate_values` (``parts`` default ``("base",)``).

    Returns
    -------
    dict
        ``{(x0, y0): count}`` for the corners ``(0, 0), (La, 0), (La, Lb), (0, Lb)``.

    Example
    -------
    >>> plate_corner_dark_pixels("plate.png", case)    # doctest: +SKIP
    {(0.0, 0.0): 0, ...}
    """
    img = read_png(path)
    where.setdefault("parts", ("base",))
    g = panel_geometry(img.shape, case, "base", **where)
    dark = dark_pixels(img)
    p = case.baseplate
    cy, cx = g["center"]
    x0, y0 = view_center("base", case)
    k = g["px_per_m"]
    s = size * min(p.La, p.Lb)
    out = {}
    for X, Y in ((0.0, 0.0), (p.La, 0.0), (p.La, p.Lb), (0.0, p.Lb)):
        xs = sorted((X, X + s if X == 0 else X - s))
        ys = sorted((Y, Y + s if Y == 0 else Y - s))
        c0, c1 = (int(round(cx - 0.5 + (x - x0) * k)) for x in xs)
        r1, r0 = (int(round(cy - 0.5 - (y - y0) * k)) for y in ys)
        out[(X, Y)] = int(dark[max(r0, 0):r1 + 1, max(c0, 0):c1 + 1].sum())
    return out


#: share of the disk field's energy in the label's harmonic above which nodal diameters are counted
PURE_HARMONIC = 0.8


def harmonic_share(W: np.ndarray, n: int) -> float:
    """Share of a disk field's energy in harmonic ``n`` (rows = radii, columns = angles).

    The last column may repeat the first (a closed polar grid, theta = 0 = 2 pi): it is dropped.

    Example
    -------
    >>> th = np.linspace(0, 2 * np.pi, 181)
    >>> round(harmonic_share(np.outer(np.ones(4), np.cos(2 * th)), 2), 12)
    1.0
    """
    from diskxval.modes import disk_harmonics  # the labelling's own Fourier split over theta
    W = np.asarray(W, float)
    if np.allclose(W[:, 0], W[:, -1]):
        W = W[:, :-1]
    power = np.sum(np.abs(disk_harmonics(W)) ** 2, axis=0)
    total = float(power.sum())
    if total <= 0 or not 0 <= n <= len(power) // 2:
        return 0.0
    return float((power[n] + (power[-n] if n else 0.0)) / total)  # +n and -n travel; both are harmonic n


def verify_mode_image(path, modes, i: int, pair: bool = False, column: int = 0, other=None,
                      min_share: float = 0.1) -> dict:
    """Check a ``view="top"`` image of mode ``i`` against the mode's own label.

    Parameters
    ----------
    path : str or Path
        PNG from :func:`workflows.images.render_mode` or ``render_pair``
        (``view="top"``).
    modes : diskxval.Modes
        The model drawn in ``column``.
    i : int
        Its mode index.
    pair : bool
        The image is a pair.
    column : int
        0 (left) or 1 (right) for a pair.
    other : diskxval.Modes, optional
        The other model of a pair (decides the layout when it has a part
        ``modes`` lacks).
    min_share : float
        A part whose peak is below this fraction of the mode's largest is
        not checked (its colours are amplified noise).

    Returns
    -------
    dict
        ``blank``; for the disk ``n_image``, ``n_label``; for the plate
        ``mn_image``, ``mn_label``; ``ok`` (not blank and every checked
        count equals its label).

    Example
    -------
    >>> verify_mode_image("m2.png", modes, 2)["ok"]    # doctest: +SKIP
    True
    """
    from .images import drawn_parts, mode_fields, real_shapes
    parts = drawn_parts(modes, other)
    where = dict(parts=parts, pair=pair, column=column)
    shapes = real_shapes(mode_fields(modes, i, [p for p in parts if modes.has_part(p)]))
    peaks = {k: float(np.max(np.abs(v))) for k, v in shapes.items()}
    top = max(peaks.values()) if peaks else 0.0
    out = {"blank": is_blank(path)}
    ok = not out["blank"]
    lab = modes.labels[i]
    if peaks.get("disk", 0.0) > min_share * top > 0:
        out["n_image"] = nodal_diameters_from_image(path, modes.case, radius=None, **where)
        out["n_label"] = lab.n
        # nodal diameters exist only where one harmonic carries the disk field: a heave + tilt mix
        # (a rocking mode on a flexible plate) has a closed nodal curve, not n diameters
        out["harmonic_share"] = harmonic_share(shapes["disk"], lab.n)
        if out["harmonic_share"] >= PURE_HARMONIC:
            ok &= out["n_image"] == lab.n
    if peaks.get("base", 0.0) > min_share * top > 0 and lab.plate_mn is not None:
        out["mn_image"] = plate_half_waves_from_image(path, modes.case, **where)
        out["mn_label"] = tuple(lab.plate_mn)
        ok &= out["mn_image"] == out["mn_label"]
    out["ok"] = bool(ok)
    return out
