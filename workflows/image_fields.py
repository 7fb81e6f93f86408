"""Mode-shape fields for the images: a Modes' complex shapes sampled on the drawing grids, made real.

The geometry half of :mod:`workflows.images`, with no renderer: the disk's polar grid ``(r, theta)`` and
the baseplate's ``(x, y)`` grid, the complex observed displacement of one mode on them, its real shape
(one phase for all parts, or the phase that matches another model's), and where each panel sits in the
picture with which world extent.  :mod:`workflows.image_checks` reads PNGs back with the same layout
rules, so both modules share these constants and functions.

A general baseplate (``baseplate.shape = "outline"``, docs/baseplates.md "Images of a general plate") is not
sampled on a rectangle: its fields live on triangle surfaces of the plate as it is (outline less its holes).
:func:`plate_draw_mesh` is the geometry's own drawing mesh (gmsh at :func:`plate_draw_size`), on which every
model is sampled for the phase, the peaks and the read-back; the surface a model is drawn on and where a point
lies on the plate are :mod:`workflows.image_plate`'s; sizes and the panel's extent come from the plate's bounding
box (:func:`diskxval.plate_geometry.plate_box`).

Example
-------
>>> layout(("disk",), pair=False)[1]
(800, 600)
"""
from __future__ import annotations

from typing import Optional, Sequence

import numpy as np

from diskxval.plate_geometry import plate_box

# -- fixed drawing parameters shared with the checks ---------------------------------------
CMAP = "coolwarm"          #: diverging colour map, blue < 0 < red
N_COLORS = 256             #: colour-map entries (pyvista's default)
DISK_VIEW_SCALE = 1.45     #: half the panel height / disk radius b (parallel projection)
PLATE_VIEW_SCALE = 1.25    #: half the panel extent / half the plate size that must fit
DISK_NR, DISK_NT = 32, 181  #: disk grid: radial points, angular points (seam repeated)
PLATE_NX = 75              #: plate grid points along x (y in proportion)
PANEL_PX = 600             #: nominal panel size [px]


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
    """Rectangular grid on the baseplate ``[0, La] x [0, Lb]`` (a general plate: on its bounding box).

    A general plate's grid includes points off the plate (outside its outline, in its holes): mask them
    with :func:`workflows.image_plate.inside_plate`; its fields are drawn on
    :func:`workflows.image_plate.plate_surface` instead.

    Parameters
    ----------
    case : diskxval.Case
    nx : int
        Points along x; along y in proportion to ``Lb / La`` (the box's sides; at least 3).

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
    if general_plate(case):  # the bounding box; its points off the plate are the caller's to mask (inside_plate)
        x0, y0, x1, y1 = plate_box(p)
        ny = max(3, int(round(nx * (y1 - y0) / (x1 - x0))))
        return np.meshgrid(np.linspace(x0, x1, nx), np.linspace(y0, y1, ny), indexing="ij")
    ny = max(3, int(round(nx * p.Lb / p.La)))
    return np.meshgrid(np.linspace(0, p.La, nx), np.linspace(0, p.Lb, ny), indexing="ij")


# -- a general plate: its drawing mesh and its field there ----------------------------------------
PLATE_DRAW_CURVE = 2.0  #: drawing mesh: circles (outline, holes) at half the element size, so they look round


def general_plate(case) -> bool:
    """Whether the case's baseplate is a general plate (``shape != "rectangle"``), drawn on triangle surfaces.

    Example
    -------
    >>> from diskxval import load_case
    >>> general_plate(load_case("paper")), general_plate(load_case("hdd35-cast"))
    (False, True)
    """
    return case.baseplate.shape != "rectangle"


def require_drawable(case) -> None:
    """Refuse (``CaseError``, one line) a baseplate the images cannot draw yet: only the rectangle and an
    outline plate (``shape = "outline"``) are drawn; a mesh file's plate (``shape = "mesh"``) has no drawing
    mesh here.

    Example
    -------
    >>> from diskxval import load_case
    >>> require_drawable(load_case("hdd35-cast"))
    """
    shape = case.baseplate.shape
    if shape not in ("rectangle", "outline"):
        from diskxval.errors import CaseError
        raise CaseError(f"baseplate.shape = {shape!r}: the mode-shape images draw the rectangle or an outline plate "
                        "(shape = \"outline\"); systems disk and rotor draw no baseplate")


def plate_size(case) -> float:
    """The larger side of the plate's bounding box [m] (``max(La, Lb)`` for the rectangle): warp and line sizes.

    Example
    -------
    >>> from diskxval import load_case
    >>> plate_size(load_case("paper")), plate_size(load_case("hdd35-cast"))
    (0.074, 0.146)
    """
    x0, y0, x1, y1 = plate_box(case.baseplate)
    return max(x1 - x0, y1 - y0)


def plate_draw_size(case) -> float:
    """Element size of the drawing mesh [m]: the rectangle's grid step, ``plate_size / (PLATE_NX - 1)``.

    Example
    -------
    >>> from diskxval import load_case
    >>> round(plate_draw_size(load_case("hdd35-cast")) * 1e3, 3)
    1.973
    """
    return plate_size(case) / (PLATE_NX - 1)


def plate_draw_mesh(case) -> tuple:
    """The drawing mesh of a general plate: the outline less its holes, triangulated by gmsh.

    The geometry's own mesh (:func:`diskxval.meshes.outline.outline_mesh` at :func:`plate_draw_size`, circles
    at a :data:`PLATE_DRAW_CURVE`-th of it; cached per geometry and size), not any model's: every model's field
    is sampled on its nodes, so a pair's phase, the panels' peaks and the read-back compare like with like.

    Parameters
    ----------
    case : diskxval.Case
        ``baseplate.shape = "outline"``.

    Returns
    -------
    xy : ndarray, shape (npoints, 2)
        Node coordinates [m].
    tri : ndarray of int, shape (ncells, 3)
        Triangles (node indices).

    Example
    -------
    >>> from diskxval import load_case
    >>> xy, tri = plate_draw_mesh(load_case("hdd35-cast"))    # doctest: +SKIP
    """
    from diskxval.meshes.outline import outline_mesh
    m = outline_mesh(case.baseplate, case.joint, plate_draw_size(case), curve_refine=PLATE_DRAW_CURVE)
    return np.ascontiguousarray(m.p.T, float), np.ascontiguousarray(m.t.T, np.int64)


def plate_surface_field(modes, i: int, surface: tuple) -> np.ndarray:
    """Complex ``w`` of mode ``i`` at the nodes of ``surface`` (``(xy, tri, own)``: the drawing mesh, or
    :func:`workflows.image_plate.plate_surface`), shape (npoints,).

    The model's observer is asked directly, as ``Modes.base_w`` asks it after its geometric check, which is
    left out because these points are a mesh of the plate itself: on the FE's own (subdivided) mesh the new
    nodes on a circle's facets lie on the mesh's polygon, a little inside a hole's true circle, where
    ``base_w`` (checking the case's exact curves) would refuse them though they are the FE field's own domain;
    on the drawing mesh the check (one polygon test per point in Python) cost 0.13 s per call.
    """
    from diskxval.mode_container import apply_matrix
    xy = surface[0]
    if not modes.has_part("base"):
        return np.zeros(len(xy), complex)
    out = apply_matrix(modes.observer.base(xy[:, 0], xy[:, 1]), modes.vectors[:, [i]])
    return np.asarray(out, complex)[:, 0]


def drawn_parts(modes, other=None) -> tuple:
    """Parts drawn for one model, or for a pair (present in either model).

    Parameters
    ----------
    modes : diskxval.Modes
    other : diskxval.Modes, optional
        The second model of a pair.

    Returns
    -------
    tuple of str
        ``("disk",)``, ``("base",)`` or ``("disk", "base")``.

    Example
    -------
    >>> drawn_parts(full_modes)     # doctest: +SKIP
    ('disk', 'base')
    """
    return tuple(p for p in ("disk", "base")
                 if modes.has_part(p) or (other is not None and other.has_part(p)))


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
        for the parts asked for (a part the system lacks is all zeros).  A general plate's ``"base"`` is
        ``W`` at the nodes of :func:`plate_draw_mesh`, shape (npoints,), the same points for every model.

    Example
    -------
    >>> mode_fields(modes, 0)["disk"].shape     # doctest: +SKIP
    (32, 181)
    """
    if modes.case is None:
        raise ValueError(f"{modes.model} modes have no case: images need its geometry (make_modes sets it)")
    parts = drawn_parts(modes) if parts is None else tuple(parts)
    one = modes.select([i])  # the observer applied to this mode's vector alone, not to every mode's
    out = {}
    if "disk" in parts:
        R, T = disk_grid(modes.case)
        out["disk"] = one.disk_w(R, T)[:, 0].reshape(R.shape)
    if "base" in parts and general_plate(modes.case):
        require_drawable(modes.case)
        out["base"] = plate_surface_field(modes, i, (*plate_draw_mesh(modes.case), True))
    elif "base" in parts:
        X, Y = plate_grid(modes.case)
        out["base"] = one.base_w(X, Y)[:, 0].reshape(X.shape)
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
    >>> np.round(real_shapes(w)["disk"][0, :3], 3) + 0.0
    array([ 1.,  0., -1.])
    """
    if not fields:
        return {}
    c = real_factor(fields, reference)
    # the factor carries the sign: -(w rot) and w (-rot) are the same numbers to the bit (negation is exact)
    return {k: (np.asarray(fields[k], complex) * c).real for k in fields}


def real_factor(fields: dict, reference: Optional[dict] = None):
    """The factor ``c`` that makes a complex mode real: :func:`real_shapes` is ``Re(c w)`` of every field.

    The phase (and sign) rule of :func:`real_shapes`, for fields drawn elsewhere than they were sampled: a
    general plate's FE panel is drawn on the FE mesh with the ``c`` found on the common drawing-mesh nodes.

    Parameters
    ----------
    fields, reference : dict
        As for :func:`real_shapes`.

    Returns
    -------
    complex or float
        ``|c| = 1``.

    Example
    -------
    >>> w = np.array([1j, -2j])
    >>> np.round((real_factor({"disk": w}) * w).real, 12) + 0.0   # the largest made positive
    array([-1.,  2.])
    """
    keys = list(fields)
    if not keys:
        return 1.0
    v = np.concatenate([np.asarray(fields[k], complex).ravel() for k in keys])
    common = [k for k in keys if reference is not None and k in reference]
    if common:
        ref = np.concatenate([np.asarray(reference[k], float).ravel() for k in common])
        vc = np.concatenate([np.asarray(fields[k], complex).ravel() for k in common])
        c = np.sum(ref * vc)
        if abs(c) > 1e-9 * np.linalg.norm(ref) * np.linalg.norm(vc):
            return np.exp(-1j * np.angle(c))
    s2 = np.sum(v * v)
    rot = np.exp(-0.5j * np.angle(s2)) if abs(s2) > 1e-9 * np.vdot(v, v).real else 1.0
    re = (v * rot).real
    sign = -1.0 if re.size and re[int(np.argmax(np.abs(re)))] < 0 else 1.0
    return sign * rot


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
    1.45
    """
    if part == "disk":
        return DISK_VIEW_SCALE * case.disk.b
    p = case.baseplate
    if general_plate(case):  # the bounding box must fit
        x0, y0, x1, y1 = plate_box(p)
        return PLATE_VIEW_SCALE * max((y1 - y0) / 2, (x1 - x0) / 2 / panel_aspect)
    return PLATE_VIEW_SCALE * max(p.Lb / 2, p.La / 2 / panel_aspect)


def view_center(part: str, case) -> tuple:
    """World point at the centre of a panel: disk axis or plate centre (a general plate: its box's) [m].

    Example
    -------
    >>> from diskxval import load_case
    >>> view_center("disk", load_case("paper"))
    (0.0, 0.0)
    """
    if part == "disk":
        return (0.0, 0.0)
    if general_plate(case):
        x0, y0, x1, y1 = plate_box(case.baseplate)
        return ((x0 + x1) / 2, (y0 + y1) / 2)
    return (case.baseplate.La / 2, case.baseplate.Lb / 2)
