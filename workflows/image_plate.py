"""The baseplate's panel in the mode-shape images: what drawing the plate takes beyond a coloured surface.

:mod:`workflows.images` draws every panel; this module holds the plate's own part of it and opens no window
(a drawing function is handed the ``pyvista.Plotter`` and imports pyvista itself):

* the rules for the plate's nodal lines at its edges and corners (:func:`on_plate_edge`,
  :func:`in_clamped_corner`, and a general plate's :func:`flat_at_zero`);
* the thin grey marks where the spindle foot and the disk sit (:func:`rectangle_marks`,
  :func:`general_plate_marks`, the latter with every point support a green disc or ring);
* a general baseplate (``baseplate.shape = "outline"``): the triangle surface a model is drawn on
  (:func:`plate_surface`: the FE model on its own mesh, any other model -- the reduced model's modal
  baseplate -- on the geometry's drawing mesh, :func:`workflows.image_fields.plate_draw_mesh`), the real
  field drawn there (:func:`general_base`) and its warped surface (:func:`plate_triangles`), and where a
  point lies on the plate (:func:`inside_plate`, :func:`outside_plate`, :func:`boundary_distance`), which
  the read-back (:mod:`workflows.image_plate_checks`) uses too.

Its public names are importable from :mod:`workflows.images` too.

Example
-------
>>> from diskxval import load_case
>>> inside_plate(load_case("hdd35-cast"), np.array([0.05]), np.array([0.05])).tolist()
[True]
"""
from __future__ import annotations

from typing import Optional

import numpy as np

from diskxval.plate_geometry import plate_box

from .image_fields import (general_plate, plate_draw_mesh, plate_draw_size, plate_grid, plate_size,
                           plate_surface_field, real_factor)

__all__ = ["FE_REFINE_MAX", "NODAL_SLOPE", "SUPPORT_COLOR", "SUPPORT_RADIUS", "boundary_distance", "fe_plate_mesh", "flat_at_zero",
           "general_base", "general_plate_marks", "in_clamped_corner", "inside_plate", "on_plate_edge",
           "outside_plate", "plate_surface", "plate_triangles", "rectangle_marks"]

#: point supports of a general plate: a disc (rigid) or a ring (a spring) of this colour -- neither a colour-map
#: colour nor dark, so the read-back ignores it and never takes it for a nodal line -- and radius
SUPPORT_COLOR, SUPPORT_RADIUS = "limegreen", 0.012  # radius: fraction of the plate's size


# -- a general plate: the surface a model is drawn on, and its field there ---------------------------
def fe_plate_mesh(modes):
    """The FE model's own baseplate mesh ``(xy (n, 2), tri (m, 3))`` of FE modes, else None.

    Read from the FE observer's model as :mod:`diskxval.fem.export` reads it (no public accessor yet).
    """
    model = getattr(modes.observer, "_m", None)
    mesh = getattr(getattr(model, "base", None), "mesh", None)
    if modes.model != "fem" or mesh is None or not hasattr(mesh, "refined"):
        return None
    return mesh


#: the FE mesh is subdivided until its cells are at most this many drawing-mesh sizes (its field is a
#: polynomial inside each cell: a linear surface on its bare nodes would hide it), at most FE_REFINE_MAX times
FE_REFINE_MAX = 3


def plate_surface(modes) -> tuple:
    """The triangle surface a model's general plate is drawn on: ``(xy (n, 2), tri (m, 3), own)``.

    FE modes are drawn on the FE model's own mesh, each cell split in four (``skfem`` ``refined``) until the
    cells are no larger than :func:`plate_draw_size` (at most :data:`FE_REFINE_MAX` times), so the picture
    shows the FE's geometry (its polygons for circles) and its field inside the cells.  Any other model
    (the reduced model's modal baseplate, whose ``w`` is the modal file's ``grid_w`` interpolated, 0 off the
    plate) is drawn on :func:`plate_draw_mesh`.  ``own`` is True for the FE's mesh.

    Example
    -------
    >>> xy, tri, own = plate_surface(fe_modes)    # doctest: +SKIP
    """
    case = modes.case
    mesh = fe_plate_mesh(modes)
    if mesh is None:
        return (*plate_draw_mesh(case), False)
    level = max(0, min(FE_REFINE_MAX, int(np.ceil(np.log2(max(case.fem.mesh_size / plate_draw_size(case), 1.0))))))
    m = mesh.refined(level) if level else mesh
    return np.ascontiguousarray(m.p.T, float), np.ascontiguousarray(m.t.T, np.int64), True


def general_base(modes, i: int, fields: dict, reference: Optional[dict] = None) -> tuple:
    """A general plate's drawn real ``w`` and the surface it is drawn on: ``(w, surface)``.

    The phase is the one :func:`workflows.image_fields.real_shapes` finds on the common fields (``fields``,
    with ``reference`` for the right-hand model of a pair), applied to the field on the model's own surface
    (:func:`plate_surface`).
    """
    surface = plate_surface(modes)
    w = plate_surface_field(modes, i, surface) if surface[2] else fields["base"]  # else: the drawing mesh's own
    return (np.asarray(w, complex) * real_factor(fields, reference)).real, surface


def plate_triangles(case, w: np.ndarray, surface: tuple, warp_fraction: float) -> tuple:
    """A general plate's triangle surface with scalar ``w`` (normalised) and warp already applied in z.

    ``surface`` is ``(xy, tri, own)`` of :func:`plate_surface`, so nothing is drawn outside the outline or in
    a hole; the largest ``|w|`` is drawn as ``warp_fraction`` of :func:`workflows.image_fields.plate_size`.
    Returns ``(pyvista.PolyData, peak)``, ``peak`` the largest ``|w|`` before normalising.
    """
    import pyvista as pv
    xy, tri, _ = surface
    peak = float(np.max(np.abs(w))) if w.size else 0.0
    wn = w / peak if peak > 0 else np.zeros_like(w)
    faces = np.hstack([np.full((len(tri), 1), 3), tri]).ravel()
    surf = pv.PolyData(np.column_stack([xy, warp_fraction * plate_size(case) * wn]), faces)
    surf.point_data["w"] = wn
    return surf, peak


# -- where a point lies on a general plate -------------------------------------------------------
def _inside(shape, x, y) -> np.ndarray:
    """Points strictly inside a polygon or circle of :mod:`diskxval.plate_geometry` (vectorised)."""
    from diskxval.plate_geometry import Circle
    if isinstance(shape, Circle):
        return np.hypot(x - shape.cx, y - shape.cy) < shape.r
    from matplotlib.path import Path
    q = np.column_stack([np.ravel(x), np.ravel(y)])
    return Path(np.asarray(shape.points, float)).contains_points(q).reshape(np.shape(x))


def _curve_distance(shape, x, y) -> np.ndarray:
    """Distance of points to a polygon's or circle's boundary [m] (vectorised)."""
    from diskxval.plate_geometry import Circle, segment_distances
    if isinstance(shape, Circle):
        return np.abs(np.hypot(x - shape.cx, y - shape.cy) - shape.r)
    q = np.vstack([np.ravel(x), np.ravel(y)])
    pts = shape.points
    d = np.min([segment_distances(q, pts[k - 1], pts[k]) for k in range(len(pts))], axis=0)
    return d.reshape(np.shape(x))


def boundary_distance(case, x, y) -> np.ndarray:
    """Distance [m] of points to the nearest edge of a general plate (its outline or any hole's).

    Example
    -------
    >>> from diskxval import load_case
    >>> float(boundary_distance(load_case("hdd35-cast"), np.array([0.05]), np.array([0.001]))[0])
    0.001
    """
    p = case.baseplate
    x, y = np.asarray(x, float), np.asarray(y, float)
    d = _curve_distance(p.outline, x, y)
    for h in p.holes:
        d = np.minimum(d, _curve_distance(h, x, y))
    return d


def inside_plate(case, x, y, margin: float = 0.0) -> np.ndarray:
    """Points on a general plate (inside its outline, in no hole) at least ``margin`` [m] from its edges.

    Example
    -------
    >>> from diskxval import load_case
    >>> inside_plate(load_case("hdd35-cast"), np.array([0.05, 0.080]), np.array([0.05, 0.112])).tolist()
    [True, False]
    """
    p = case.baseplate
    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = _inside(p.outline, x, y)
    for h in p.holes:
        ok &= ~_inside(h, x, y)
    return ok & (boundary_distance(case, x, y) >= margin) if margin > 0 else ok


def outside_plate(case, x, y, margin: float = 0.0) -> np.ndarray:
    """Points of the plate's bounding box that are off a general plate (outside its outline or in a hole),
    at least ``margin`` [m] from its edges: where a picture of the plate must show nothing.

    Example
    -------
    >>> from diskxval import load_case
    >>> outside_plate(load_case("hdd35-cast"), np.array([0.05, 0.080]), np.array([0.05, 0.112])).tolist()
    [False, True]
    """
    x, y = np.asarray(x, float), np.asarray(y, float)
    x0, y0, x1, y1 = plate_box(case.baseplate)
    box = (x >= x0) & (x <= x1) & (y >= y0) & (y <= y1)
    off = box & ~inside_plate(case, x, y)
    return off & (boundary_distance(case, x, y) >= margin) if margin > 0 else off


# -- the plate's nodal lines at its edges and corners -------------------------------------------
def on_plate_edge(xy: np.ndarray, case) -> np.ndarray:
    """Points on the plate's edges, where ``w = 0`` on a supported one by its support: the rectangle's four
    sides, a general plate's outline and every hole's edge (within 1e-3 of the plate's size)."""
    if general_plate(case):  # the outline and every hole's edge: w = 0 on a supported one by its support
        return boundary_distance(case, xy[:, 0], xy[:, 1]) < 1e-3 * plate_size(case)
    p = case.baseplate
    tol = 1e-3 * max(p.La, p.Lb)
    return ((np.abs(xy[:, 0]) < tol) | (np.abs(xy[:, 0] - p.La) < tol) | (np.abs(xy[:, 1]) < tol)
            | (np.abs(xy[:, 1] - p.Lb) < tol))


def in_clamped_corner(xy: np.ndarray, case, fraction: float) -> np.ndarray:
    """Points inside a small box at a corner where two clamped edges meet.

    There ``w`` vanishes to fourth order (``w ~ x^2 y^2``), so its sign is discretisation noise
    (an FE field of relative size 1e-4 there changes sign) and a contour of it is a stray mark,
    not a nodal line.  The box's half side is ``fraction`` of ``min(La, Lb)``
    (:data:`workflows.images.CORNER_FRACTION`); a general plate's corners are its convex outline vertices.
    """
    p = case.baseplate
    if general_plate(case):
        return _in_clamped_vertex(xy, case, fraction)
    e = p.edges.upper()  # supports at x = 0, y = 0, x = La, y = Lb
    s = fraction * min(p.La, p.Lb)
    bad = np.zeros(len(xy), bool)
    for (ex, x0), (ey, y0) in (((0, 0.0), (1, 0.0)), ((2, p.La), (1, 0.0)), ((2, p.La), (3, p.Lb)),
                               ((0, 0.0), (3, p.Lb))):
        if e[ex] == "C" and e[ey] == "C":
            bad |= (np.abs(xy[:, 0] - x0) < s) & (np.abs(xy[:, 1] - y0) < s)
    return bad


def _in_clamped_vertex(xy: np.ndarray, case, fraction: float) -> np.ndarray:
    """A general plate's analogue of the clamped corner: within ``fraction`` of the bounding box's
    smaller side of a convex outline vertex whose two edges are both clamped (``on = "outline"`` or their
    ``edge:K``).  A hole's vertices are re-entrant corners of the plate, where ``w`` is not that small."""
    from diskxval.plate_geometry import Polygon, plate_box
    p = case.baseplate
    bad = np.zeros(len(xy), bool)
    if not isinstance(p.outline, Polygon):
        return bad
    clamped = {s.on for s in p.supports if s.kind == "clamped"}
    pts = np.asarray(p.outline.points, float)
    x0, y0, x1, y1 = plate_box(p)
    size = fraction * min(x1 - x0, y1 - y0)
    n = len(pts)
    for k in range(n):  # vertex k joins edge k - 1 (from vertex k - 1) and edge k (to vertex k + 1)
        both = "outline" in clamped or {f"edge:{(k - 1) % n}", f"edge:{k}"} <= clamped
        e0, e1 = pts[k] - pts[k - 1], pts[(k + 1) % n] - pts[k]
        if both and e0[0] * e1[1] - e0[1] * e1[0] > 0:  # counter-clockwise outline: a left turn is convex
            bad |= np.hypot(xy[:, 0] - pts[k, 0], xy[:, 1] - pts[k, 1]) < size
    return bad


#: a general plate: no nodal line where the normalised field's slope is below this (peak per plate size).
#: There ``w`` is flat at zero -- along a clamped edge, ``w ~ d^2``, where an FE field's sign is noise that
#: drew stray loops beside the edge (measured slope < 0.3 within 3 mm of a clamped edge, Morley 5 mm; >= 0.6 on
#: the nodal lines across the plate) -- not a line through which ``w`` changes sign
NODAL_SLOPE = 0.25


def flat_at_zero(lines, case) -> np.ndarray:
    """The points of a general plate's contour ``lines`` where the normalised field is flat at zero: slope
    (point data ``w_grad``, carried from the surface by the contour filter) times the plate's size below
    :data:`NODAL_SLOPE`."""
    slope = np.linalg.norm(np.asarray(lines.point_data["w_grad"])[:, :2], axis=1) * plate_size(case)
    return slope < NODAL_SLOPE


# -- marks: where the spindle foot and the disk sit, point supports --------------------------------
def rectangle_marks(pl, case, grid, lift: float) -> None:
    """The rectangle's marks, on its warped structured grid ``grid``: the foot patch and the disk's outline
    (clipped to the plate) as thin grey lines, ``0.75 lift`` above the surface."""
    import pyvista as pv
    from scipy.interpolate import RegularGridInterpolator
    X, Y = plate_grid(case)
    zgrid = np.asarray(grid.points[:, 2]).reshape(X.shape, order="F")
    zsurf = RegularGridInterpolator((X[:, 0], Y[0, :]), zgrid)
    j, b, h = case.joint, case.disk.b, case.joint.foot / 2
    p = case.baseplate
    t = np.linspace(0, 2 * np.pi, 181)
    outlines = [np.c_[np.clip(j.xi + b * np.cos(t), 0, p.La), np.clip(j.zeta + b * np.sin(t), 0, p.Lb)]]
    if h > 0:
        sq = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1], [-1, -1]], float) * h + [j.xi, j.zeta]
        outlines.append(np.vstack([np.linspace(sq[k], sq[k + 1], 10) for k in range(4)]))
    for xy in outlines:
        pts = np.c_[xy, zsurf(xy) + 0.75 * lift]
        pl.add_mesh(pv.lines_from_points(pts), color="dimgray", line_width=1, lighting=False)


def general_plate_marks(pl, case, surf, surface, lift: float) -> None:
    """A general plate's marks, on its warped surface: the foot patch and the disk's outline as thin grey
    lines (the disk's only where it lies over the plate), and every point support as a disc (rigid) or a
    ring (a spring, ``kz``) of :data:`SUPPORT_COLOR`."""
    import pyvista as pv
    j, b, h = case.joint, case.disk.b, case.joint.foot / 2
    t = np.linspace(0, 2 * np.pi, 361)
    lines = [np.c_[j.xi + b * np.cos(t), j.zeta + b * np.sin(t)]]
    if h > 0:
        sq = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1], [-1, -1]], float) * h + [j.xi, j.zeta]
        lines.append(np.vstack([np.linspace(sq[k], sq[k + 1], 10) for k in range(4)]))
    points = [s for s in case.baseplate.supports if s.kind == "point"]
    q_all = np.vstack(lines + [np.array([s.at for s in points], float).reshape(-1, 2)])
    z_all = _on_triangles(surface[0], surface[1], np.asarray(surf.points[:, 2]), q_all)  # one search for all
    start = 0
    for q in lines:
        z = z_all[start:start + len(q)]
        start += len(q)
        on = inside_plate(case, q[:, 0], q[:, 1]) & np.isfinite(z)
        # split into the runs that lie over the plate: the disk's circle may pass over a hole or the outline
        for run in np.split(np.arange(len(q)), np.flatnonzero(np.diff(on.astype(int))) + 1):
            if on[run[0]] and len(run) > 1:
                pl.add_mesh(pv.lines_from_points(np.c_[q[run], z[run] + 0.75 * lift]), color="dimgray",
                            line_width=1, lighting=False)
    r = SUPPORT_RADIUS * plate_size(case)
    t = 2 * np.pi * np.arange(24) / 24
    k = np.arange(24)
    quads = np.c_[np.full(24, 4), k, (k + 1) % 24, 24 + (k + 1) % 24, 24 + k].ravel()  # an annulus of quads
    for sup, z in zip(points, z_all[start:]):
        x, y = sup.at
        inner = 0.0 if np.isnan(sup.kz) else 0.5 * r
        ring = np.r_[np.c_[x + r * np.cos(t), y + r * np.sin(t)], np.c_[x + inner * np.cos(t), y + inner * np.sin(t)]]
        z = (0.0 if np.isnan(z) else z) + 1.5 * lift
        pl.add_mesh(pv.PolyData(np.c_[ring, np.full(48, z)], quads), color=SUPPORT_COLOR, lighting=False)


def _on_triangles(xy: np.ndarray, tri: np.ndarray, values: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Piecewise-linear ``values`` (at the nodes ``xy`` of triangles ``tri``) at points ``q``; nan off them.

    Each point is tested against the triangles of the 12 nearest centroids (barycentric coordinates >= 0
    within round-off); a point none of them holds is off the surface.
    """
    from scipy.spatial import cKDTree
    corners = xy[tri]                                   # (ncells, 3, 2)
    k = min(12, len(tri))
    _, cand = cKDTree(corners.mean(axis=1)).query(q, k)
    cand = np.asarray(cand).reshape(len(q), k)
    a, b, c = (corners[cand, m] for m in range(3))      # (npoints, k, 2)
    v0, v1, v2 = b - a, c - a, q[:, None, :] - a
    det = v0[..., 0] * v1[..., 1] - v0[..., 1] * v1[..., 0]
    with np.errstate(divide="ignore", invalid="ignore"):  # a degenerate cell gives nan: never "inside"
        l1 = (v2[..., 0] * v1[..., 1] - v2[..., 1] * v1[..., 0]) / det
        l2 = (v0[..., 0] * v2[..., 1] - v0[..., 1] * v2[..., 0]) / det
    inside = (l1 >= -1e-9) & (l2 >= -1e-9) & (l1 + l2 <= 1 + 1e-9)
    first = np.argmax(inside, axis=1)
    rows = np.arange(len(q))
    cell = cand[rows, first]
    l1, l2 = l1[rows, first], l2[rows, first]
    val = (1 - l1 - l2) * values[tri[cell, 0]] + l1 * values[tri[cell, 1]] + l2 * values[tri[cell, 2]]
    return np.where(inside.any(axis=1), val, np.nan)
