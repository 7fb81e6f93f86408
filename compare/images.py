"""Off-screen mode-shape images (PNG) with pyvista, no display needed.

One mode is drawn as a warped, coloured surface: the disk on a structured
polar grid ``(r, theta)`` and, when the system has one, the baseplate on an
``(x, y)`` grid.  The colour is the *real* shape after the complex mode has
been rotated to maximise its real part, divided by its largest absolute value
in that panel (so every panel spans the diverging colour map ``-1 .. +1``);
nodal lines (the contour ``w = 0``) are drawn as black lines.  Panels are laid
out in one ``pyvista.Plotter``:

=====================  ====================================================
call                   layout (rows x columns)
=====================  ====================================================
``render_mode``        ``(1, 1)`` disk *or* plate; ``(1, 2)`` disk | plate
``render_pair``        ``(1, 2)`` reduced | FE; ``(2, 2)`` with the plate
                       in the second row
=====================  ====================================================

Rendering is headless: when there is no ``DISPLAY`` this module sets
``VTK_DEFAULT_OPENGL_WINDOW=vtkEGLRenderWindow`` (VTK >= 9.4 chooses its
OpenGL window at run time) so VTK goes straight to EGL with Mesa's llvmpipe
instead of first trying X.  Every plotter is created with
``off_screen=True``; nothing here changes pyvista's global theme.

Two views: ``"iso"`` (default, oblique, lit, the warp visible) for people,
and ``"top"`` (looking down ``-z``, parallel projection, unlit so pixel
colours are exact colour-map entries) for machine checks in
:mod:`compare.image_checks`.  Both cameras are fixed by the geometry alone,
so the same input gives the same picture.

Example
-------
>>> from compare.images import render_mode, render_pair
>>> render_mode(modes, 3, "out/mode03.png")                    # doctest: +SKIP
>>> render_pair(red, 3, fem, 4, "out/pair03.png", view="top")  # doctest: +SKIP
"""
from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Optional, Sequence

import numpy as np

from diskxval.io import atomic_path

# -- fixed drawing parameters (image_checks reads the geometry ones) ----------------
CMAP = "coolwarm"          #: diverging colour map, blue < 0 < red
N_COLORS = 256             #: colour-map entries (pyvista's default)
DISK_VIEW_SCALE = 1.3      #: half the panel height / disk radius b (parallel projection)
PLATE_VIEW_SCALE = 1.25    #: half the panel extent / half the plate size that must fit
WARP_FRACTION = 0.15       #: disk warp: largest |w| drawn as this fraction of b
PLATE_WARP_FRACTION = 0.10  #: plate warp: largest |w| drawn as this fraction of max(La, Lb)
DISK_NR, DISK_NT = 32, 181  #: disk grid: radial points, angular points (seam repeated)
PLATE_NX = 75              #: plate grid points along x (y in proportion)
PANEL_PX = 600             #: nominal panel size [px]
BACKGROUND = "white"


def ensure_offscreen() -> None:
    """Make VTK render without an X server when there is no display.

    Sets ``VTK_DEFAULT_OPENGL_WINDOW=vtkEGLRenderWindow`` if neither
    ``DISPLAY`` nor ``WAYLAND_DISPLAY`` is set and the variable is not already
    chosen by the user.  Harmless when a display exists.

    Returns
    -------
    None

    Example
    -------
    >>> ensure_offscreen()
    """
    if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
        os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")


ensure_offscreen()


# -- fields ---------------------------------------------------------------------------
def disk_grid(case, nr: int = DISK_NR, nt: int = DISK_NT):
    """Polar grid on the annulus ``a <= r <= b``, ``0 <= theta <= 2 pi`` (seam repeated).

    Parameters
    ----------
    case : diskxval.Case
    nr, nt : int
        Radial and angular point counts.

    Returns
    -------
    R, T : ndarray, shape (nr, nt)
        Radius [m] and angle [rad] of every grid point.

    Example
    -------
    >>> from diskxval import load_case
    >>> R, T = disk_grid(load_case("paper"), 4, 9)
    >>> R.shape
    (4, 9)
    """
    r = np.linspace(case.disk.a, case.disk.b, nr)
    t = np.linspace(0.0, 2 * np.pi, nt)
    return np.meshgrid(r, t, indexing="ij")


def plate_grid(case, nx: int = PLATE_NX):
    """Rectangular grid on the baseplate ``[0, La] x [0, Lb]``.

    Parameters
    ----------
    case : diskxval.Case
    nx : int
        Points along x; along y in proportion to ``Lb / La`` (at least 3).

    Returns
    -------
    X, Y : ndarray, shape (nx, ny)
        Coordinates [m].

    Example
    -------
    >>> from diskxval import load_case
    >>> X, Y = plate_grid(load_case("paper"), 11)
    >>> X.shape[0]
    11
    """
    p = case.baseplate
    ny = max(3, int(round(nx * p.Lb / p.La)))
    return np.meshgrid(np.linspace(0, p.La, nx), np.linspace(0, p.Lb, ny), indexing="ij")


def _parts(modes) -> tuple:
    return tuple(p for p in ("disk", "base") if modes.has_part(p))


def mode_fields(modes, i: int, parts: Optional[Sequence[str]] = None) -> dict:
    """Complex observed displacement of mode ``i`` on the drawing grids.

    Parameters
    ----------
    modes : diskxval.Modes
    i : int
        Mode index.
    parts : sequence of str, optional
        ``"disk"`` and/or ``"base"``; default: the parts the system has.

    Returns
    -------
    dict
        ``{"disk": W (DISK_NR, DISK_NT) complex, "base": W (nx, ny) complex}``
        for the parts asked for (a part the system lacks is all zeros).

    Example
    -------
    >>> f = mode_fields(modes, 0)     # doctest: +SKIP
    >>> f["disk"].shape
    (32, 181)
    """
    parts = _parts(modes) if parts is None else tuple(parts)
    out = {}
    if "disk" in parts:
        R, T = disk_grid(modes.case)
        out["disk"] = modes.disk_w(R, T)[:, i].reshape(R.shape)
    if "base" in parts:
        X, Y = plate_grid(modes.case)
        out["base"] = modes.base_w(X, Y)[:, i].reshape(X.shape)
    return out


def real_shapes(fields: dict, reference: Optional[dict] = None) -> dict:
    """Real shapes of a complex mode, one common phase for all its parts.

    Without ``reference`` the phase ``phi = arg(sum w^2) / 2`` maximises
    ``sum (Re w e^{-i phi})^2`` and the sign makes the largest value positive.
    With ``reference`` (real fields of another model on the same grids) the
    phase maximises the correlation ``sum ref * Re(w e^{-i phi})`` instead, so
    a pair is drawn in the same orientation and sign.

    Parameters
    ----------
    fields : dict of str to ndarray (complex)
        As returned by :func:`mode_fields`.
    reference : dict of str to ndarray (real), optional
        Real shapes to align with (keys in common are used).

    Returns
    -------
    dict of str to ndarray (real)

    Example
    -------
    >>> w = {"disk": np.exp(-2j * np.linspace(0, 2 * np.pi, 9))[None, :]}
    >>> np.round(real_shapes(w)["disk"][0, :3], 3)
    array([ 1.,  0., -1.])
    """
    keys = list(fields)
    if not keys:
        return {}
    v = np.concatenate([np.asarray(fields[k], complex).ravel() for k in keys])
    common = [k for k in keys if reference is not None and k in reference]
    if common:
        ref = np.concatenate([np.asarray(reference[k], float).ravel() for k in common])
        vc = np.concatenate([np.asarray(fields[k], complex).ravel() for k in common])
        c = np.sum(ref * vc)
        if abs(c) > 1e-9 * np.linalg.norm(ref) * np.linalg.norm(vc):
            rot = np.exp(-1j * np.angle(c))
            return {k: (np.asarray(fields[k], complex) * rot).real for k in keys}
    s2 = np.sum(v * v)
    rot = np.exp(-0.5j * np.angle(s2)) if abs(s2) > 1e-9 * np.vdot(v, v).real else 1.0
    re = (v * rot).real
    sign = -1.0 if re.size and re[int(np.argmax(np.abs(re)))] < 0 else 1.0
    return {k: sign * (np.asarray(fields[k], complex) * rot).real for k in keys}


# -- layout ------------------------------------------------------------------------------
def layout(parts: Sequence[str], pair: bool) -> tuple:
    """Plotter shape, window size and panel of every ``(part, column)``.

    Parameters
    ----------
    parts : sequence of str
        ``"disk"`` and/or ``"base"`` in drawing order.
    pair : bool
        Two models side by side (column 0 reduced, column 1 FE).

    Returns
    -------
    shape : tuple of int
        ``(rows, columns)`` of the plotter.
    window : tuple of int
        ``(width, height)`` [px].
    panels : dict
        ``{(part, column): (row, col)}``; ``column`` is 0 (left model) or 1.

    Example
    -------
    >>> layout(("disk", "base"), pair=True)[0]
    (2, 2)
    >>> layout(("disk",), pair=False)
    ((1, 1), (800, 600), {('disk', 0): (0, 0)})
    """
    parts = tuple(parts)
    if pair:
        shape = (len(parts), 2)
        panels = {(p, c): (r, c) for r, p in enumerate(parts) for c in (0, 1)}
        window = (2 * PANEL_PX, PANEL_PX if len(parts) == 1 else 2 * PANEL_PX * 5 // 6)
    else:
        shape = (1, len(parts))
        panels = {(p, 0): (0, c) for c, p in enumerate(parts)}
        window = (len(parts) * PANEL_PX if len(parts) > 1 else 4 * PANEL_PX // 3, PANEL_PX)
    return shape, window, panels


def view_scale(part: str, case, panel_aspect: float) -> float:
    """World half-height of a panel (VTK parallel scale) [m].

    Parameters
    ----------
    part : str
        ``"disk"`` or ``"base"``.
    case : diskxval.Case
    panel_aspect : float
        Panel width / height.

    Returns
    -------
    float

    Example
    -------
    >>> from diskxval import load_case
    >>> round(view_scale("disk", load_case("paper"), 1.0) / load_case("paper").disk.b, 2)
    1.3
    """
    if part == "disk":
        return DISK_VIEW_SCALE * case.disk.b
    p = case.baseplate
    return PLATE_VIEW_SCALE * max(p.Lb / 2, p.La / 2 / panel_aspect)


def view_center(part: str, case) -> tuple:
    """World point at the centre of a panel: disk axis or plate centre [m].

    Example
    -------
    >>> from diskxval import load_case
    >>> view_center("disk", load_case("paper"))
    (0.0, 0.0)
    """
    if part == "disk":
        return (0.0, 0.0)
    return (case.baseplate.La / 2, case.baseplate.Lb / 2)


# -- drawing -----------------------------------------------------------------------------
def _surface(part: str, case, w: np.ndarray):
    """Structured grid with scalar ``w`` (normalised) and warp already applied in z."""
    import pyvista as pv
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


def _camera(pl, part: str, case, view: str, aspect: float) -> None:
    cx, cy = view_center(part, case)
    ps = view_scale(part, case, aspect)
    cam = pl.camera
    cam.parallel_projection = True
    if view == "top":
        cam.position = (cx, cy, 10 * ps)
        cam.focal_point = (cx, cy, 0.0)
        cam.up = (0.0, 1.0, 0.0)
    else:  # iso: from the -y side, 35 degrees up, rotated 25 degrees about z
        el, az = math.radians(35.0), math.radians(-65.0)
        d = 10 * ps
        cam.position = (cx + d * math.cos(el) * math.cos(az), cy + d * math.cos(el) * math.sin(az),
                        d * math.sin(el))
        cam.focal_point = (cx, cy, 0.0)
        cam.up = (0.0, 0.0, 1.0)
    cam.parallel_scale = ps
    cam.clipping_range = (0.1 * ps, 30 * ps)


def _draw_panel(pl, part: str, case, w: np.ndarray, view: str, aspect: float, text: str):
    """Draw one part into the active subplot; return the surface actor."""
    import pyvista as pv
    grid, peak = _surface(part, case, w)
    lit = view != "top"
    actor = pl.add_mesh(grid, scalars="w", cmap=CMAP, n_colors=N_COLORS, clim=(-1.0, 1.0), lighting=lit,
                show_scalar_bar=False, smooth_shading=lit, interpolate_before_map=True)
    # nodal lines: w = 0, lifted a little towards the camera so they are never hidden
    if peak > 0:
        lines = grid.contour([0.0], scalars="w")
        if lines.n_points:
            lift = 0.004 * view_scale(part, case, aspect)
            lines.points = lines.points + np.array([0.0, 0.0, lift])
            pl.add_mesh(lines, color="black", line_width=3, lighting=False, show_scalar_bar=False)
    if part == "base":  # where the spindle foot and the disk sit, thin grey outlines
        j, b = case.joint, case.disk.b
        h = j.foot / 2
        z = 0.003 * view_scale(part, case, aspect)
        sq = np.array([[j.xi - h, j.zeta - h, z], [j.xi + h, j.zeta - h, z], [j.xi + h, j.zeta + h, z],
                       [j.xi - h, j.zeta + h, z], [j.xi - h, j.zeta - h, z]])
        if h > 0:
            pl.add_mesh(pv.lines_from_points(sq), color="dimgray", line_width=1, lighting=False)
        t = np.linspace(0, 2 * np.pi, 121)
        circ = np.c_[j.xi + b * np.cos(t), j.zeta + b * np.sin(t), np.full_like(t, z)]
        pl.add_mesh(pv.lines_from_points(circ), color="dimgray", line_width=1, lighting=False)
    pl.add_text(text, position="upper_left", font_size=10, color="black")
    _camera(pl, part, case, view, aspect)
    return actor


def _panel_text(modes, i: int, part: str, rel: float, extra: str = "") -> str:
    lab = modes.labels[i].text if modes.labels else f"mode {i}"
    name = "disk" if part == "disk" else "baseplate"
    head = f"{modes.model} #{i}: {modes.frequency_hz[i]:.2f} Hz{extra}"
    return f"{head}\n{lab}\n{name}, peak {100 * rel:.0f}% of mode max"


def _relative_peaks(shapes: dict) -> dict:
    peaks = {k: float(np.max(np.abs(v))) if np.size(v) else 0.0 for k, v in shapes.items()}
    top = max(peaks.values()) if peaks else 0.0
    return {k: (p / top if top > 0 else 0.0) for k, p in peaks.items()}


def _plotter(shape, window):
    import pyvista as pv
    ensure_offscreen()
    pl = pv.Plotter(off_screen=True, shape=shape, window_size=list(window), border=False,
                    lighting="light kit")
    pl.set_background(BACKGROUND, all_renderers=True)
    return pl


def _scalar_bar(pl, shape, actor) -> None:
    """One colour bar, at the right edge of the top-right panel (all panels share -1..1)."""
    pl.subplot(0, shape[1] - 1)
    pl.add_scalar_bar(title="w/max|w|", n_labels=3, fmt="%.0f", vertical=True, position_x=0.91,
                      position_y=0.3, width=0.035, height=0.4, color="black", title_font_size=11,
                      label_font_size=11, mapper=actor.mapper)


def _save(pl, path) -> Path:
    path = Path(path)
    with atomic_path(path) as tmp:
        pl.screenshot(str(tmp), transparent_background=False)
    return path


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

    Example
    -------
    >>> render_mode(modes, 0, "out/mode00.png")   # doctest: +SKIP
    PosixPath('out/mode00.png')
    """
    _check_view(view)
    parts = _parts(modes)
    shape, window, panels = layout(parts, pair=False)
    shapes = real_shapes(mode_fields(modes, i, parts))
    rel = _relative_peaks(shapes)
    pl = _plotter(shape, window)
    try:
        aspect = (window[0] / shape[1]) / (window[1] / shape[0])
        for k, part in enumerate(parts):
            pl.subplot(*panels[(part, 0)])
            text = _panel_text(modes, i, part, rel[part])
            if title and k == 0:
                text = title + "\n" + text.split("\n", 1)[1]
            actor = _draw_panel(pl, part, modes.case, shapes[part], view, aspect, text)
            if panels[(part, 0)] == (0, shape[1] - 1):
                bar = actor
        _scalar_bar(pl, shape, bar)
        return _save(pl, path)
    finally:
        pl.close()


def render_pair(modes_a, i: int, modes_b, j: int, path, title: Optional[str] = None,
                view: str = "iso") -> Path:
    """Draw mode ``i`` of ``modes_a`` (left) beside mode ``j`` of ``modes_b`` (right).

    Both are evaluated on the same grids; ``modes_b``'s phase is chosen to
    match ``modes_a`` (see :func:`real_shapes`) so equal shapes look equal.
    With a baseplate the plotter is ``(2, 2)``: disk in row 0, plate in row 1.

    Parameters
    ----------
    modes_a, modes_b : diskxval.Modes
        Conventionally reduced (left) and FE (right).
    i, j : int
        Mode indices in ``modes_a`` and ``modes_b``.
    path : str or Path
        Output ``.png``, written atomically.
    title : str, optional
        Replaces the default first line of the left panel
        (``"<label>: f_a Hz vs f_b Hz (+d %)"``).
    view : str
        ``"iso"`` or ``"top"``.

    Returns
    -------
    Path

    Example
    -------
    >>> render_pair(red, 2, fem, 2, "out/pair02.png")   # doctest: +SKIP
    PosixPath('out/pair02.png')
    """
    _check_view(view)
    parts = tuple(p for p in ("disk", "base") if modes_a.has_part(p) or modes_b.has_part(p))
    shape, window, panels = layout(parts, pair=True)
    sa = real_shapes(mode_fields(modes_a, i, parts))
    sb = real_shapes(mode_fields(modes_b, j, parts), reference=sa)
    fa, fb = float(modes_a.frequency_hz[i]), float(modes_b.frequency_hz[j])
    diff = f" ({100 * (fb - fa) / fa:+.2f}%)" if fa > 0 else ""
    lab = modes_a.labels[i].text if modes_a.labels else f"mode {i}"
    head = title if title else f"{lab}: {fa:.2f} Hz vs {fb:.2f} Hz{diff}"
    pl = _plotter(shape, window)
    try:
        aspect = (window[0] / shape[1]) / (window[1] / shape[0])
        for col, (m, k, s) in enumerate(((modes_a, i, sa), (modes_b, j, sb))):
            rel = _relative_peaks(s)
            for part in parts:
                pl.subplot(*panels[(part, col)])
                text = _panel_text(m, k, part, rel[part], diff if col == 1 else "")
                if col == 0 and part == parts[0]:
                    text = head + "\n" + text
                actor = _draw_panel(pl, part, m.case, s[part], view, aspect, text)
                if panels[(part, col)] == (0, shape[1] - 1):
                    bar = actor
        _scalar_bar(pl, shape, bar)
        return _save(pl, path)
    finally:
        pl.close()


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
    return [render_pair(modes_a, int(i), modes_b, int(j), outdir / f"{prefix}pair_{int(i):02d}_{int(j):02d}.png",
                        view=view) for i, j in pairs]


def _check_view(view: str) -> None:
    if view not in ("iso", "top"):
        raise ValueError(f"view = {view!r}: expected 'iso' or 'top'")
