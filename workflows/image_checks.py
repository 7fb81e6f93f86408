"""Read mode-shape PNGs back and check they show what they should.

The checks need no renderer.  Their pixel primitives (reading a PNG, mapping colours back to
``w / max|w|`` through the colour map :data:`workflows.images.CMAP`, the panel geometry that follows
from the layout rules alone) are :mod:`workflows.image_pixels`; this module counts what the decoded
values show.  That is exact for ``view="top"`` images, which are unlit.  Every public name of
:mod:`workflows.image_pixels` is importable from here too.

* :func:`is_blank` - an image with (almost) nothing but background;
* :func:`disk_circle_values` / :func:`nodal_diameters_from_image` - sample
  the disk panel on a circle, count sign changes ``2 n``;
* :func:`plate_values` / :func:`plate_half_waves_from_image` - sample the
  plate panel on a grid, count half-waves along the row and the column
  through the largest value (the rectangle);
* :func:`plate_values_at`, :func:`off_plate_coloured`, :func:`sign_agreement` - a general plate, whose
  label (``baseplate #k``) has no half-wave count: nothing coloured off the plate, and the read-back sign
  pattern against the model's own field and against the other panel of a pair.  These are
  :mod:`workflows.image_plate_checks`, whose public names are importable from here too.

Example
-------
>>> from diskxval.workflows.images import render_mode
>>> from diskxval.workflows.image_checks import is_blank, nodal_diameters_from_image
>>> p = render_mode(modes, 2, "m2.png", view="top")      # doctest: +SKIP
>>> is_blank(p), nodal_diameters_from_image(p)           # doctest: +SKIP
(False, 2)
"""
from __future__ import annotations

from typing import Optional

import numpy as np

from diskxval.errors import CaseError

from .image_fields import general_plate, view_center
from .image_pixels import (DARK_LEVEL, sample_pixels, blank_stats, colours_to_values, dark_pixels, is_blank,
                           panel_geometry, read_png)
from .image_plate_checks import (EDGE_MARGIN_PX, MIN_SIGN_SAMPLES, OFF_PLATE_MAX, SIGN_AGREEMENT, SIGN_DEAD_BAND,
                                 general_plate_checks, off_plate_coloured, plate_sample_points, plate_values_at,
                                 sign_agreement)

__all__ = ["AUTO_RADII", "DARK_LEVEL", "EDGE_MARGIN_PX", "MIN_SIGN_SAMPLES", "OFF_PLATE_MAX", "PURE_HARMONIC",
           "SIGN_AGREEMENT", "SIGN_DEAD_BAND", "blank_stats", "colours_to_values", "count_sign_changes",
           "dark_pixels", "disk_circle_values", "harmonic_share", "is_blank", "nodal_diameters_from_image",
           "nodal_ray_coverage", "off_plate_coloured", "panel_geometry", "plate_corner_dark_pixels",
           "plate_half_waves_from_image", "plate_sample_points", "plate_values", "plate_values_at", "read_png",
           "sign_agreement", "verify_mode_image"]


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
    return t, sample_pixels(img, cy - 0.5 - rho * np.sin(t), cx - 0.5 + rho * np.cos(t), max_dist)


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


def _rectangle_only(case, what: str) -> None:
    """Refuse a general plate in a check written for the rectangle's edges and half-waves (one line)."""
    if general_plate(case):
        raise CaseError(f"baseplate.shape = {case.baseplate.shape!r}: {what} reads a rectangle's plate panel; a "
                        "general plate is read back by plate_values_at, off_plate_coloured and sign_agreement")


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
    _rectangle_only(case, "plate_values")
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
    V = sample_pixels(img, cy - 0.5 - (Y - y0) * k, cx - 0.5 + (X - x0) * k, max_dist)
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
    _rectangle_only(case, "plate_corner_dark_pixels")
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
    path : str, Path or ndarray
        PNG from :func:`workflows.images.render_mode` or ``render_pair``
        (``view="top"``), or the pixels ``render_pair(..., path=None)`` returns.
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

        A general plate's label (``baseplate #k``) has no half-wave count: ``plate_count`` records that it
        is not checked, and its panel is checked instead for what its pixels can show --
        ``off_plate_coloured`` (share of samples in its holes and outside its outline that decode to a
        colour: at most :data:`OFF_PLATE_MAX`), ``plate_sign_agreement`` (the decoded sign pattern against
        the model's own field at the same points, in the phase that best matches the picture) and, for a
        pair, ``pair_sign_agreement`` (the left panel's decoded pattern against the right one's), each at
        least :data:`SIGN_AGREEMENT` over samples above :data:`SIGN_DEAD_BAND` in both (with their counts
        ``*_samples``; fewer than :data:`MIN_SIGN_SAMPLES`: not checked, the reason in ``*_skipped``).
        The disk's nodal diameters are checked as on the rectangle.

    Example
    -------
    >>> verify_mode_image("m2.png", modes, 2)["ok"]    # doctest: +SKIP
    True
    """
    from .image_fields import drawn_parts, mode_fields, real_shapes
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
    if peaks.get("base", 0.0) > min_share * top > 0 and general_plate(modes.case):
        plate, plate_ok = general_plate_checks(path, modes, i, where, pair)
        out.update(plate)
        ok &= plate_ok
    elif peaks.get("base", 0.0) > min_share * top > 0 and lab.plate_mn is not None:
        out["mn_image"] = plate_half_waves_from_image(path, modes.case, **where)
        out["mn_label"] = tuple(lab.plate_mn)
        ok &= out["mn_image"] == out["mn_label"]
    out["ok"] = bool(ok)
    return out
