"""Read a general baseplate's panel back (``baseplate.shape = "outline"``): what its pixels can show.

A general plate's mode label (``baseplate #k``) carries no half-wave count, so its panel of a ``view="top"``
image is checked for what the decoded pixels show instead (docs/baseplates.md "Images of a general plate"):

* :func:`off_plate_coloured` - nothing is coloured off the plate (in its holes, its box outside the outline);
* ``plate_sign_agreement`` - the decoded sign pattern against the model's own field at the same points;
* ``pair_sign_agreement`` - for a pair, the left panel's decoded pattern against the right one's;

each over the samples of :func:`plate_sample_points`, decoded by :func:`plate_values_at` and compared by
:func:`sign_agreement`; :func:`general_plate_checks` is the part of
:func:`workflows.image_checks.verify_mode_image` that runs them.  Every public name is importable from
:mod:`workflows.image_checks` too.

Example
-------
>>> sign_agreement(np.array([0.5, -0.5]), np.array([0.6, -0.4]))
(1.0, 2)
"""
from __future__ import annotations

import numpy as np

from .image_fields import plate_grid, plate_surface_field, real_shapes, view_center
from .image_pixels import panel_geometry, read_png, sample_pixels
from .image_plate import inside_plate, outside_plate

__all__ = ["EDGE_MARGIN_PX", "MIN_SIGN_SAMPLES", "OFF_PLATE_MAX", "SIGN_AGREEMENT", "SIGN_DEAD_BAND",
           "general_plate_checks", "off_plate_coloured", "plate_sample_points", "plate_values_at",
           "sign_agreement"]

EDGE_MARGIN_PX = 3      #: general plate: samples keep this many pixels from its edges (anti-aliased there)
OFF_PLATE_MAX = 0.0     #: largest share of off-plate samples that may decode to a colour (nothing is drawn there)
SIGN_DEAD_BAND = 0.2    #: sign patterns compare samples with |w / peak| above this in both (noise near nodes)
SIGN_AGREEMENT = 0.9    #: smallest share of such samples whose signs agree
MIN_SIGN_SAMPLES = 100  #: fewer compared samples than this: the pattern is not checked (a reason is recorded)


def plate_sample_points(image_shape, case, nx: int = 120, off: bool = False,
                        margin_px: float = EDGE_MARGIN_PX, **where) -> tuple:
    """World points of a general plate's panel to read back: on the plate (or, ``off=True``, off it).

    A grid of ``nx`` points along the bounding box's x (:func:`workflows.image_fields.plate_grid`), kept
    where it lies on the plate (:func:`workflows.image_plate.inside_plate`) or, with ``off``, in the box
    but off the plate -- in a hole, outside the outline (:func:`workflows.image_plate.outside_plate`) --
    in both cases at least ``margin_px`` pixels from the plate's edges.

    Returns
    -------
    x, y : ndarray
        Coordinates [m] of the kept points.
    """
    where.setdefault("parts", ("base",))
    g = panel_geometry(image_shape, case, "base", **where)
    X, Y = plate_grid(case, nx)
    margin = margin_px / g["px_per_m"]
    keep = (outside_plate if off else inside_plate)(case, X, Y, margin)
    return X[keep], Y[keep]


def plate_values_at(path, case, x, y, max_dist: float = 0.03, **where) -> np.ndarray:
    """Colour-decoded ``w / max|w|`` of a plate panel (top view) at world points ``(x, y)`` [m].

    Parameters
    ----------
    path : str or Path
        PNG drawn with ``view="top"``.
    case : diskxval.Case
    x, y : array_like
        Plate coordinates [m].
    max_dist : float
        See :func:`workflows.image_pixels.colours_to_values`.
    **where
        ``panel``, ``parts``, ``pair``, ``column`` for :func:`workflows.image_pixels.panel_geometry`
        (``parts`` default ``("base",)``).

    Returns
    -------
    ndarray
        Decoded values, ``nan`` where a pixel is not a colour-map colour.

    Example
    -------
    >>> v = plate_values_at("plate.png", case, [0.03], [0.02])    # doctest: +SKIP
    """
    img = read_png(path)
    where.setdefault("parts", ("base",))
    g = panel_geometry(img.shape, case, "base", **where)
    cy, cx = g["center"]
    x0, y0 = view_center("base", case)
    k = g["px_per_m"]
    x, y = np.asarray(x, float), np.asarray(y, float)
    return sample_pixels(img, cy - 0.5 - (y - y0) * k, cx - 0.5 + (x - x0) * k, max_dist)


def off_plate_coloured(path, case, **where) -> float:
    """Share of a general plate's off-plate samples (its holes, its box outside the outline) that decode to a
    colour-map colour: 0 when the plate is drawn as it is; about 1 inside a hole drawn over.

    Parameters
    ----------
    path : str or Path
        PNG drawn with ``view="top"``.
    case : diskxval.Case
    **where
        As for :func:`plate_values_at`.

    Returns
    -------
    float
        ``nan`` when the plate fills its bounding box (nothing off the plate to sample).

    Example
    -------
    >>> off_plate_coloured("plate.png", case)    # doctest: +SKIP
    0.0
    """
    x, y = plate_sample_points(read_png(path).shape, case, off=True, **where)
    if x.size == 0:
        return float("nan")
    return float(np.isfinite(plate_values_at(path, case, x, y, **where)).mean())


def sign_agreement(a, b, dead_band: float = SIGN_DEAD_BAND) -> tuple:
    """Share of samples where two sign patterns agree: ``(share, compared)``.

    Only samples finite in both and above ``dead_band`` in magnitude in both are compared (normalised
    values, ``|v| <= 1``); ``share`` is ``nan`` when none is.

    Example
    -------
    >>> sign_agreement(np.array([0.5, -0.5, 0.9, 0.1]), np.array([0.6, 0.4, 0.8, -0.9]))
    (0.6666666666666666, 3)
    """
    a, b = np.asarray(a, float), np.asarray(b, float)
    use = np.isfinite(a) & np.isfinite(b) & (np.abs(a) > dead_band) & (np.abs(b) > dead_band)
    n = int(use.sum())
    return (float(np.mean(np.sign(a[use]) == np.sign(b[use]))) if n else float("nan"), n)


def general_plate_checks(path, modes, i: int, where: dict, pair: bool) -> tuple:
    """The read-back of a general plate's panel (see :func:`workflows.image_checks.verify_mode_image`):
    ``(results, ok)``, ``results`` its keys ``plate_count``, ``off_plate_coloured``, ``plate_sign_*`` and, for a
    pair, ``pair_sign_*``; ``ok`` whether every check that ran passed."""
    case = modes.case
    out = {"plate_count": "not checked: a general plate's label ('baseplate #k') carries no half-wave count"}
    ok = True
    out["off_plate_coloured"] = off = off_plate_coloured(path, case, **where)
    if np.isfinite(off):
        ok &= off <= OFF_PLATE_MAX
    shape = read_png(path).shape
    x, y = plate_sample_points(shape, case, **where)
    v = plate_values_at(path, case, x, y, **where)
    # the model's own field at the samples, turned to the phase that best matches the picture (one number:
    # the sign, or a complex mode's drawn phase, which a pair's right panel takes from the left one)
    w = plate_surface_field(modes, i, (np.column_stack([x, y]), None, True))
    seen = np.isfinite(v)
    ref = {"base": np.where(seen, v, 0.0)}
    drawn = real_shapes({"base": w}, reference=ref)["base"]
    peak = float(np.max(np.abs(drawn))) if drawn.size else 0.0
    share, n = sign_agreement(v, drawn / peak if peak > 0 else drawn)
    out["plate_sign_agreement"], out["plate_sign_samples"] = share, n
    if n >= MIN_SIGN_SAMPLES:
        ok &= share >= SIGN_AGREEMENT
    else:
        out["plate_sign_skipped"] = f"{n} samples above the dead band, fewer than {MIN_SIGN_SAMPLES}"
    if pair:  # the two panels of the pair, read from the pixels at the same points
        vv = [plate_values_at(path, case, x, y, **dict(where, column=c)) for c in (0, 1)]
        share, n = sign_agreement(*vv)
        out["pair_sign_agreement"], out["pair_sign_samples"] = share, n
        if n >= MIN_SIGN_SAMPLES:
            ok &= share >= SIGN_AGREEMENT
        else:
            out["pair_sign_skipped"] = f"{n} samples above the dead band in both panels, fewer than {MIN_SIGN_SAMPLES}"
    return out, bool(ok)
