"""Off-screen mode-shape images (PNG) with pyvista, no display needed.

One mode is drawn as a warped, coloured surface: the disk on a structured
polar grid ``(r, theta)`` and, when the system has one, the baseplate on an
``(x, y)`` grid.  The colour is the *real* shape after the complex mode has
been rotated to maximise its real part, divided by its largest absolute value
in that panel (so every panel spans the diverging colour map ``-1 .. +1``), except
that a part moving less than :data:`FLAT_SHARE` of the mode's largest is round-off and
drawn flat and grey (the colour map's 0), like a part that does not move at all;
nodal lines (the contour ``w = 0``) are drawn as black lines.  Panels are laid
out in one ``pyvista.Plotter``:

=====================  ====================================================
call                   layout (rows x columns)
=====================  ====================================================
``render_mode``        ``(1, 1)`` disk *or* plate; ``(1, 2)`` disk | plate
``render_pair``        ``(1, 2)`` reduced | FE; ``(2, 2)`` with the plate
                       in the second row
=====================  ====================================================

This module draws; the fields it draws (grids, sampled shapes, real shapes,
layout and panel extents) are :mod:`workflows.image_fields`, and the off-screen
window (EGL without a display, the render probe) :mod:`workflows.image_backend`.
Their public names are importable from here too.  Rendering is headless and
changes nothing in the caller's process: every plotter is created with
``off_screen=True``, nothing here changes pyvista's global theme, and no
environment variable is set on import (see :mod:`workflows.image_backend`).

A general baseplate (``baseplate.shape = "outline"``) is drawn as the plate is, on a triangle surface of its
outline less its holes, with its foot patch, the disk's outline and its point supports marked; sizes, warp and
the panel's extent follow the plate's bounding box.  The plate's own part of the drawing (its surfaces, marks
and the rules of its nodal lines at edges and corners) is :mod:`workflows.image_plate`, whose public names are
importable from here too.  The rectangle is drawn exactly as before (byte-identical PNGs).

Two views: ``"iso"`` (default, oblique, lit, the warp visible) for people,
and ``"top"`` (looking down ``-z``, parallel projection, unlit so pixel
colours are exact colour-map entries) for machine checks in
:mod:`workflows.image_checks`.  Both cameras are fixed by the geometry alone,
so the same input gives the same picture.

Example
-------
>>> from diskxval.workflows.images import render_mode, render_pair
>>> render_mode(modes, 3, "out/mode03.png")                    # doctest: +SKIP
>>> render_pair(red, 3, fem, 4, "out/pair03.png", view="top")  # doctest: +SKIP
"""
from __future__ import annotations

import math
from pathlib import Path
from contextlib import contextmanager
from typing import Optional

import numpy as np

from .image_backend import (drawing_plotter, ensure_offscreen, offscreen_plotter, plotter_pool,  # noqa: F401
                            picture, rendering_available, save_png)
from .image_fields import (CMAP, DISK_NR, DISK_NT, DISK_VIEW_SCALE, N_COLORS, PANEL_PX,
                           PLATE_NX, PLATE_VIEW_SCALE, disk_grid, drawn_parts, general_plate,
                           layout, mode_fields, plate_grid, plate_size,
                           plate_surface_field, real_factor, real_shapes, view_center, view_scale)
from .image_plate import (NODAL_SLOPE, SUPPORT_COLOR, SUPPORT_RADIUS, boundary_distance, flat_at_zero,
                          general_base, general_plate_marks, in_clamped_corner, inside_plate, on_plate_edge,
                          plate_surface, plate_triangles, rectangle_marks)

__all__ = ["BACKGROUND", "CMAP", "CORNER_FRACTION", "DISK_NR", "DISK_NT", "DISK_VIEW_SCALE", "FLAT_SHARE",
           "ISO_AZIMUTH", "ISO_ELEVATION", "ISO_MARGIN", "NODAL_SLOPE", "N_COLORS", "PANEL_PX", "PLATE_NX", "PLATE_VIEW_SCALE",
           "PLATE_WARP_FRACTION", "SUPPORT_COLOR", "SUPPORT_RADIUS", "WARP_FRACTION", "disk_grid", "drawn_parts", "ensure_offscreen", "layout",
           "flat_parts", "mode_fields", "nodal_lines", "offscreen_plotter", "plate_grid", "real_shapes", "render_mode",
           "render_modes", "render_pair", "render_pairs", "rendering_available", "view_center", "view_scale",
           "plate_surface_field", "real_factor", "boundary_distance", "inside_plate", "plate_surface"]  # re-exported

#: a part whose peak is below this share of the mode's largest is drawn flat and grey (``w = 0``, the colour
#: map's centre), as the reduced model's exactly still plate is: scaled to its own peak, round-off (the FE's
#: plate under a disk-only mode, ~1e-6 from the mesh's asymmetry) would fill the colour map like a real shape.
#: Motion this small is invisible at the mode's scale; real coupling starts near 1e-2 (paper case).
FLAT_SHARE = 1e-3
WARP_FRACTION = 0.15       #: disk warp: largest |w| drawn as this fraction of b
PLATE_WARP_FRACTION = 0.10  #: plate warp: largest |w| drawn as this fraction of max(La, Lb) (a general plate: of its box)
BACKGROUND = "white"


# -- drawing -----------------------------------------------------------------------------
def _surface(part: str, case, w: np.ndarray, surface=None):
    """Structured grid with scalar ``w`` (normalised) and warp already applied in z.

    A general plate (``surface``: ``(xy, tri, own)`` of :func:`workflows.image_plate.plate_surface`) is a
    triangle surface instead (:func:`workflows.image_plate.plate_triangles`), so nothing is drawn outside its
    outline or in its holes.
    """
    import pyvista as pv
    if surface is not None:
        return plate_triangles(case, w, surface, PLATE_WARP_FRACTION)
    if part == "disk":
        R, T = disk_grid(case)
        X, Y = R * np.cos(T), R * np.sin(T)
        size = WARP_FRACTION * case.disk.b
    else:
        X, Y = plate_grid(case)
        size = PLATE_WARP_FRACTION * max(case.baseplate.La, case.baseplate.Lb)
    peak = float(np.max(np.abs(w))) if w.size else 0.0
    wn = w / peak if peak > 0 else np.zeros_like(w)
    grid = pv.StructuredGrid(X, Y, size * wn)
    grid.point_data["w"] = wn.ravel(order="F")
    return grid, peak


ISO_ELEVATION, ISO_AZIMUTH = 35.0, -65.0  #: iso camera direction [deg]
ISO_MARGIN = 1.45  #: iso view: half panel extent / half projected extent of the warped part


def _camera(pl, part: str, case, view: str, aspect: float, points: np.ndarray) -> None:
    """Fixed camera: top view from geometry alone; iso view fitted to the warped points."""
    cx, cy = view_center(part, case)
    cam = pl.camera
    cam.parallel_projection = True
    focal = np.array([cx, cy, 0.0])
    if view == "top":
        ps = view_scale(part, case, aspect)
        direction, up = np.array([0.0, 0.0, 1.0]), (0.0, 1.0, 0.0)
    else:
        el, az = math.radians(ISO_ELEVATION), math.radians(ISO_AZIMUTH)
        direction = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
        up = (0.0, 0.0, 1.0)
        right = np.cross(-direction, up)
        right /= np.linalg.norm(right)
        upv = np.cross(right, -direction)
        rel = points - focal
        ps = ISO_MARGIN * max(np.max(np.abs(rel @ upv)), np.max(np.abs(rel @ right)) / aspect)
    d = 10 * ps
    cam.focal_point = tuple(focal)
    cam.position = tuple(focal + d * direction)
    cam.up = up
    cam.parallel_scale = float(ps)
    cam.clipping_range = (d - 3 * ps, d + 3 * ps)


def _on_outline(xy: np.ndarray, part: str, case) -> np.ndarray:
    if part == "disk":
        r = np.hypot(xy[:, 0], xy[:, 1])
        tol = 1e-3 * case.disk.b
        return (np.abs(r - case.disk.a) < tol) | (np.abs(r - case.disk.b) < tol)
    return on_plate_edge(xy, case)


CORNER_FRACTION = 0.08  #: plate: no nodal lines within this fraction of min(La, Lb) of a clamped-clamped corner


def _keep_cells(lines, drop):
    """The line cells of ``lines`` not all of whose points are ``drop``ped, or None if there are none."""
    conn = np.asarray(lines.lines)
    if conn.size and conn.size % 3 == 0 and np.all(conn[::3] == 2):  # a contour's segments: one row per cell
        keep = np.flatnonzero(~np.all(drop[conn.reshape(-1, 3)[:, 1:]], axis=1))
        return lines.extract_cells(keep) if len(keep) else None
    keep, k, cell = [], 0, 0
    while k < conn.size:
        npts = int(conn[k])
        if not np.all(drop[conn[k + 1:k + 1 + npts]]):
            keep.append(cell)
        k += npts + 1
        cell += 1
    return lines.extract_cells(np.array(keep, int)) if keep else None


def _periodic(grid):
    """The disk's polar grid as quads with the repeated seam column merged into the first one."""
    import pyvista as pv
    nr, nt, _ = grid.dimensions
    keep = nr * (nt - 1)  # points are ordered radius-fastest; the last angular column repeats the first
    i, j = np.meshgrid(np.arange(nr - 1), np.arange(nt - 1), indexing="ij")
    j1 = (j + 1) % (nt - 1)
    quads = np.stack([i + nr * j, i + 1 + nr * j, i + 1 + nr * j1, i + nr * j1], axis=-1).reshape(-1, 4)
    faces = np.hstack([np.full((len(quads), 1), 4), quads]).ravel()
    surf = pv.PolyData(np.asarray(grid.points)[:keep], faces)
    surf.point_data["w"] = np.asarray(grid.point_data["w"])[:keep]
    return surf


def nodal_lines(grid, part: str, case):
    """The drawn nodal lines (contour ``w = 0``) of a panel's surface, or None.

    Parameters
    ----------
    grid : pyvista.StructuredGrid or pyvista.PolyData
        The panel's surface with point data ``w`` (from the drawing code; a general plate's is triangles).
    part : str
        ``"disk"`` or ``"base"``.
    case : diskxval.Case

    Returns
    -------
    pyvista.DataSet or None
        Line cells: segments lying on a supported outline are dropped (``w = 0`` there by the
        supports), and for the plate those inside clamped corners (a general plate: its edges, outline
        and holes, its convex outline vertices between two clamped edges, and where the field is flat at
        zero, slope below :data:`NODAL_SLOPE`).  The disk grid repeats its
        seam ``theta = 0 = 2 pi``; it is merged first, so a nodal diameter lying on the seam is
        drawn like any other (a repeated seam splits it into two grid edges whose values round
        to opposite signs, and the contour would miss it).

    Example
    -------
    >>> lines = nodal_lines(grid, "disk", case)   # doctest: +SKIP
    """
    src = _periodic(grid) if part == "disk" else grid
    flat_rule = part == "base" and general_plate(case)
    if flat_rule:  # the slope of the normalised field, carried to the contour's points by the contour filter
        src = src.compute_derivative(scalars="w", gradient="w_grad")
    lines = src.contour([0.0], scalars="w")
    if lines.n_cells == 0:
        return None
    xy = np.asarray(lines.points)
    drop = _on_outline(xy, part, case)
    if part == "base":
        drop = drop | in_clamped_corner(xy, case, CORNER_FRACTION)  # read here: tests set CORNER_FRACTION
    if flat_rule:
        drop = drop | flat_at_zero(lines, case)
    return _keep_cells(lines, drop)


def _draw_panel(pl, part: str, case, w: np.ndarray, view: str, aspect: float, text: str, surface=None):
    """Draw one part into the active subplot; return the surface actor (``surface``: a general plate's)."""
    grid, peak = _surface(part, case, w, surface)
    lit = view != "top"
    actor = pl.add_mesh(grid, scalars="w", cmap=CMAP, n_colors=N_COLORS, clim=(-1.0, 1.0), lighting=lit,
                        show_scalar_bar=False, smooth_shading=lit, interpolate_before_map=True)
    if surface is not None:
        lift = 0.004 * plate_size(case)
    else:
        lift = 0.004 * (case.disk.b if part == "disk" else max(case.baseplate.La, case.baseplate.Lb))
    # nodal lines: w = 0, lifted a little so the surface never hides them
    if peak > 0:
        lines = nodal_lines(grid, part, case)
        if lines is not None:
            lines.points = lines.points + np.array([0.0, 0.0, lift])
            pl.add_mesh(lines, color="black", line_width=3, lighting=False, show_scalar_bar=False)
    if surface is not None:
        general_plate_marks(pl, case, grid, surface, lift)
    elif part == "base":  # where the spindle foot and the disk sit: thin grey outlines on the surface
        rectangle_marks(pl, case, grid, lift)
    txt = pl.add_text(text, position=(0.012, 0.985), viewport=True, font_size=10, color="black")
    txt.prop.justification_vertical = "top"
    _camera(pl, part, case, view, aspect, np.asarray(grid.points))
    return actor


def _panel_text(modes, i: int, part: str, rel: float, extra: str = "") -> str:
    lab = modes.labels[i].text if modes.labels else f"mode {i}"
    name = "disk" if part == "disk" else "baseplate"
    number = modes.info.get("mode_numbers", {}).get(i, i)  # a re-combined mode keeps its source's number
    peak = (f"peak below {100 * FLAT_SHARE:g}% of the mode's largest: drawn grey" if rel < FLAT_SHARE
            else f"peak {100 * rel:.0f}% of the mode's largest")
    return f"{modes.model} #{number}: {modes.frequency_hz[i]:.2f} Hz{extra}   {lab}\n{name}, {peak}"


def flat_parts(shapes: dict, rel: dict) -> dict:
    """``shapes`` with every part below :data:`FLAT_SHARE` of the mode's largest set to zero (drawn grey).

    Parameters
    ----------
    shapes : dict
        ``{part: real field}`` of one mode.
    rel : dict
        ``{part: peak / the mode's largest peak}``.

    Returns
    -------
    dict

    Example
    -------
    >>> s = flat_parts({"disk": np.ones(3), "base": np.full(3, 1e-7)}, {"disk": 1.0, "base": 1e-7})
    >>> s["base"].tolist(), s["disk"].tolist()
    ([0.0, 0.0, 0.0], [1.0, 1.0, 1.0])
    """
    return {k: (np.zeros_like(v) if rel.get(k, 1.0) < FLAT_SHARE else v) for k, v in shapes.items()}


def _relative_peaks(shapes: dict) -> dict:
    peaks = {k: float(np.max(np.abs(v))) if np.size(v) else 0.0 for k, v in shapes.items()}
    top = max(peaks.values()) if peaks else 0.0
    return {k: (p / top if top > 0 else 0.0) for k, p in peaks.items()}


@contextmanager
def _plotter(shape, window, antialias: bool = True):
    # the window of this layout lent by plotter_pool (validate's images), else a new one
    with drawing_plotter(tag="antialiased" if antialias else "aliased", shape=tuple(shape),
                         window_size=list(window), border=False, lighting="light kit") as pl:
        if not antialias:
            pl.disable_anti_aliasing(all_renderers=True)
        pl.set_background(BACKGROUND, all_renderers=True)
        yield pl


def _scalar_bar(pl, shape, actor) -> None:
    """One colour bar, at the right edge of the top-right panel (all panels share -1..1)."""
    pl.subplot(0, shape[1] - 1)
    pl.add_scalar_bar(title="w / peak", n_labels=3, fmt="%.0f", vertical=True, position_x=0.93,
                      position_y=0.3, width=0.03, height=0.4, color="black", title_font_size=11,
                      label_font_size=11, mapper=actor.mapper)


def render_mode(modes, i: int, path, title: Optional[str] = None, view: str = "iso") -> Path:
    """Draw mode ``i`` of one model to a PNG.

    Parameters
    ----------
    modes : diskxval.Modes
    i : int
        Mode index.
    path : str or Path
        Output ``.png``; written atomically (:func:`diskxval.io.atomic_path`).
    title : str, optional
        First line of the first panel's text instead of the default
        ``"<model> #i: f Hz"``.
    view : str
        ``"iso"`` (oblique, lit) or ``"top"`` (plan view, unlit, for checks).

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    CaseError
        A baseplate the images cannot draw (``baseplate.shape = "mesh"``), for a system with the plate.

    Notes
    -----
    A general plate is drawn on the model's own surface (module docstring); its phase and sign are the
    ones :func:`real_shapes` finds on the common drawing-mesh nodes.

    Example
    -------
    >>> render_mode(modes, 0, "out/mode00.png")   # doctest: +SKIP
    PosixPath('out/mode00.png')
    """
    _check_view(view)
    parts = drawn_parts(modes)
    shape, window, panels = layout(parts, pair=False)
    fields = mode_fields(modes, i, parts)
    shapes, surfaces = real_shapes(fields), {}
    if "base" in parts and general_plate(modes.case):
        shapes["base"], surfaces["base"] = general_base(modes, i, fields)
    rel = _relative_peaks(shapes)
    shapes = flat_parts(shapes, rel)
    with _plotter(shape, window) as pl:
        aspect = (window[0] / shape[1]) / (window[1] / shape[0])
        for k, part in enumerate(parts):
            pl.subplot(*panels[(part, 0)])
            text = _panel_text(modes, i, part, rel[part])
            if title and k == 0:
                text = title + "\n" + text
            actor = _draw_panel(pl, part, modes.case, shapes[part], view, aspect, text, surfaces.get(part))
            if panels[(part, 0)] == (0, shape[1] - 1):
                bar = actor
        _scalar_bar(pl, shape, bar)
        return save_png(pl, path)


def render_pair(modes_a, i: int, modes_b, j: int, path, title: Optional[str] = None,
                view: str = "iso", antialias: bool = True) -> Path:
    """Draw mode ``i`` of ``modes_a`` (left) beside mode ``j`` of ``modes_b`` (right).

    Both are evaluated on the same grids; ``modes_b``'s phase is chosen to
    match ``modes_a`` (see :func:`real_shapes`) so equal shapes look equal.
    With a baseplate the plotter is ``(2, 2)``: disk in row 0, plate in row 1.
    A general plate's panels show each model on its own surface (the FE on its mesh, the reduced model on
    the drawing mesh), the phase matched on the drawing mesh's nodes, where both models are sampled.

    Parameters
    ----------
    modes_a, modes_b : diskxval.Modes
        Conventionally reduced (left) and FE (right).
    i, j : int
        Mode indices in ``modes_a`` and ``modes_b``.
    path : str, Path or None
        Output ``.png``, written atomically; None: no file, the picture's pixels returned (a view only read back,
        :func:`workflows.image_checks.verify_mode_image` takes them as it takes a file).
    title : str, optional
        Replaces the default first line of the left panel
        (``"<label>: f_a Hz vs f_b Hz (+d %)"``).
    view : str
        ``"iso"`` or ``"top"``.
    antialias : bool
        ``False`` for a picture only read back: no multisampling (edge colours are rejected there anyway), fast zlib.

    Returns
    -------
    Path or ndarray
        The file; with ``path=None`` the ``uint8`` pixels ``(height, width, 3)``.

    Example
    -------
    >>> render_pair(red, 2, fem, 2, "out/pair02.png")   # doctest: +SKIP
    PosixPath('out/pair02.png')
    """
    _check_view(view)
    parts = drawn_parts(modes_a, modes_b)
    shape, window, panels = layout(parts, pair=True)
    fields_a, fields_b = mode_fields(modes_a, i, parts), mode_fields(modes_b, j, parts)
    sa = real_shapes(fields_a)
    sb = real_shapes(fields_b, reference=sa)
    surfaces = ({}, {})
    if "base" in parts and general_plate(modes_a.case):
        # each model on its own surface, its phase from the common drawing-mesh nodes (sa before it is replaced)
        db, surfaces[1]["base"] = general_base(modes_b, j, fields_b, reference=sa)
        da, surfaces[0]["base"] = general_base(modes_a, i, fields_a)
        sa, sb = dict(sa, base=da), dict(sb, base=db)
    fa, fb = float(modes_a.frequency_hz[i]), float(modes_b.frequency_hz[j])
    diff = f" ({100 * (fb - fa) / fa:+.2f}%)" if fa > 0 else ""
    lab = modes_a.labels[i].text if modes_a.labels else f"mode {i}"
    head = title if title else f"{lab}: {fa:.2f} Hz vs {fb:.2f} Hz{diff}"
    with _plotter(shape, window, antialias) as pl:
        aspect = (window[0] / shape[1]) / (window[1] / shape[0])
        for col, (m, k, s) in enumerate(((modes_a, i, sa), (modes_b, j, sb))):
            rel = _relative_peaks(s)
            s = flat_parts(s, rel)
            for part in parts:
                pl.subplot(*panels[(part, col)])
                text = _panel_text(m, k, part, rel[part], diff if col == 1 else "")
                if col == 0 and part == parts[0]:
                    text = head + "\n" + text
                actor = _draw_panel(pl, part, m.case, s[part], view, aspect, text, surfaces[col].get(part))
                if panels[(part, col)] == (0, shape[1] - 1):
                    bar = actor
        _scalar_bar(pl, shape, bar)
        return picture(pl) if path is None else save_png(pl, path, read_back=not antialias)


def render_modes(modes, outdir, indices=None, view: str = "iso", prefix: str = "") -> list:
    """One PNG per mode: ``<outdir>/<prefix><model>_mode<ii>.png``.

    Parameters
    ----------
    modes : diskxval.Modes
    outdir : str or Path
        Folder (created if missing).
    indices : sequence of int, optional
        Modes to draw; default all.
    view : str
        ``"iso"`` or ``"top"``.
    prefix : str
        Prepended to every file name.

    Returns
    -------
    list of Path
        In the order of ``indices``.

    Example
    -------
    >>> render_modes(modes, "out", indices=[0, 1])   # doctest: +SKIP
    [PosixPath('out/reduced_mode00.png'), PosixPath('out/reduced_mode01.png')]
    """
    outdir = Path(outdir)
    idx = range(len(modes)) if indices is None else indices
    with plotter_pool():
        return [render_mode(modes, int(i), outdir / f"{prefix}{modes.model}_mode{int(i):02d}.png", view=view)
                for i in idx]


def render_pairs(modes_a, modes_b, pairs, outdir, view: str = "iso", prefix: str = "") -> list:
    """One PNG per ``(i, j)`` pair: ``<outdir>/<prefix>pair_<ii>_<jj>.png``.

    Parameters
    ----------
    modes_a, modes_b : diskxval.Modes
        Left (reduced) and right (FE) models.
    pairs : sequence of (int, int)
        Matched mode indices ``(i in modes_a, j in modes_b)``.
    outdir : str or Path
    view : str
        ``"iso"`` or ``"top"``.
    prefix : str
        Prepended to every file name.

    Returns
    -------
    list of Path

    Example
    -------
    >>> render_pairs(red, fem, [(0, 0), (1, 2)], "out")   # doctest: +SKIP
    [PosixPath('out/pair_00_00.png'), PosixPath('out/pair_01_02.png')]
    """
    outdir = Path(outdir)
    with plotter_pool():
        return [render_pair(modes_a, int(i), modes_b, int(j),
                            outdir / f"{prefix}pair_{int(i):02d}_{int(j):02d}.png", view=view) for i, j in pairs]


def _check_view(view: str) -> None:
    if view not in ("iso", "top"):
        raise ValueError(f"view = {view!r}: expected 'iso' or 'top'")
