"""Triangle meshes of a general baseplate with gmsh (issue 23, part 2): outline, holes, regions, foot, screws.

The plate's geometry (:mod:`diskxval.plate_geometry`) is built with gmsh's OpenCASCADE kernel: the outline
(polygon or circle) minus its holes, *fragmented* with every region, the square foot patch and each point
support, so that region boundaries and the foot's edges are mesh edges and every point support is a mesh
node.  Elements are of size ``h`` (``fem.mesh_size``), refined to ``h / REFINE`` within ``h`` of the foot
patch and of each point support (a distance field), so the joint's averages and the screws' point loads are
resolved.  The result is classified geometrically, not by gmsh's entity numbers (which a boolean operation
renumbers): a boundary facet belongs to outline edge ``K`` or hole ``K`` when both its nodes lie on it, a
cell to the last region containing its centroid.  Meshes are cached per geometry and size in the process.

Example
-------
>>> from diskxval import load_case
>>> case = load_case("paper", ["baseplate.shape=outline",
...     "baseplate.outline=[[0, 0], [0.074, 0], [0.074, 0.053], [0, 0.053]]",
...     'baseplate.supports=[{kind = "clamped", on = "outline"}]'])
>>> m = outline_mesh(case.baseplate, case.joint, 8e-3)
>>> round(m.area(), 6), m.p.shape[0], sorted(m.curves)[:2]
(0.003922, 2, ['edge:0', 'edge:1'])
"""
from __future__ import annotations

import math
import threading
from dataclasses import dataclass, field

import numpy as np

from diskxval.cache import LRU, frozen
from diskxval.plate_geometry import point_on_plate, segment_distances

REFINE = 3.0     #: element size near the foot patch and the point supports: h / REFINE
_MESHES = LRU("gmsh baseplate meshes", 8)
_LOCK = threading.Lock()   # gmsh keeps one global model per process


@dataclass(frozen=True)
class OutlineMesh:
    """A baseplate mesh with what the FE model needs to find on it.

    Attributes
    ----------
    p : ndarray, shape (2, npoints)
    t : ndarray, shape (3, ncells)
    region : ndarray of int, shape (ncells,)
        Index of the ``baseplate.regions`` entry each cell belongs to (-1: the plate's own properties).
    curves : dict
        ``"edge:K"`` / ``"hole:K"`` / ``"outline"`` -> indices of the boundary facets (``skfem`` facet numbering
        of ``MeshTri(p, t)``) on that curve.
    points : tuple of int
        The node of each ``baseplate.supports`` entry of kind ``point`` (in order).
    """
    p: np.ndarray
    t: np.ndarray
    region: np.ndarray
    curves: dict = field(default_factory=dict)
    points: tuple = ()

    def area(self) -> float:
        """Total area of the cells [m^2]."""
        e1 = self.p[:, self.t[1]] - self.p[:, self.t[0]]
        e2 = self.p[:, self.t[2]] - self.p[:, self.t[0]]
        return float(0.5 * np.abs(e1[0] * e2[1] - e1[1] * e2[0]).sum())


def outline_mesh(plate, joint, h: float, curve_refine: float = 1.0) -> OutlineMesh:
    """The gmsh mesh of a general baseplate at element size ``h`` [m] (cached per geometry and size).

    Parameters
    ----------
    plate : diskxval.case.Baseplate
        ``shape = "outline"``.
    joint : diskxval.case.Joint
        The foot patch (resolved by the mesh).
    h : float
        Target element size [m].
    curve_refine : float
        Element size on circular outlines and holes: ``h / curve_refine`` (a mesh's straight facets stand for
        the circle; Argyris's error on a curved edge is nearly all that polygon's, docs/fem.md), growing back to
        ``h`` over ``2 h``.

    Returns
    -------
    OutlineMesh
    """
    key = (plate.outline, plate.holes, tuple(r.shape for r in plate.regions),
           tuple(s.at for s in plate.supports if s.kind == "point"), joint.xi, joint.zeta, joint.foot, float(h),
           float(curve_refine))
    return _MESHES.get(key, lambda: _mesh(plate, joint, float(h), float(curve_refine)))


def _mesh(plate, joint, h, curve_refine=1.0) -> OutlineMesh:
    import gmsh
    with _LOCK:
        gmsh.initialize(["-noenv"], readConfigFiles=False)
        try:
            gmsh.option.setNumber("General.Terminal", 0)
            gmsh.option.setNumber("General.NumThreads", 1)      # deterministic node order
            gmsh.option.setNumber("Mesh.RandomFactor", 1e-9)
            gmsh.model.add("baseplate")
            p, t = _build(gmsh, plate, joint, h, curve_refine)
        finally:
            gmsh.finalize()
    return _classify(plate, joint, p, t, h)


def _curve(occ, shape):
    from diskxval.plate_geometry import Circle
    if isinstance(shape, Circle):
        return occ.addDisk(shape.cx, shape.cy, 0.0, shape.r, shape.r)
    pts = [occ.addPoint(x, y, 0.0) for x, y in shape.points]
    lines = [occ.addLine(pts[i - 1], pts[i]) for i in range(len(pts))]
    return occ.addPlaneSurface([occ.addCurveLoop(lines)])


def _build(gmsh, plate, joint, h, curve_refine=1.0):
    occ = gmsh.model.occ
    surf = _curve(occ, plate.outline)
    if plate.holes:
        cut, _ = occ.cut([(2, surf)], [(2, _curve(occ, hole)) for hole in plate.holes])
        surf = cut[0][1]
    tools = [(2, _curve(occ, r.shape)) for r in plate.regions]
    refine_at = []
    if joint.foot > 0:
        a = joint.foot / 2
        tools.append((2, occ.addRectangle(joint.xi - a, joint.zeta - a, 0.0, joint.foot, joint.foot)))
    else:
        tools.append((0, occ.addPoint(joint.xi, joint.zeta, 0.0)))
    for s in plate.supports:
        if s.kind == "point":
            tools.append((0, occ.addPoint(s.at[0], s.at[1], 0.0)))
            refine_at.append(s.at)
    occ.fragment([(2, surf)], tools)
    occ.synchronize()
    # keep only the plate: region or foot parts outside the outline, or over a hole, are removed
    for dim, tag in gmsh.model.getEntities(2):
        x, y, _ = occ.getCenterOfMass(dim, tag)
        if not point_on_plate(plate, (x, y)):
            occ.remove([(dim, tag)], recursive=True)
    occ.synchronize()
    _size_field(gmsh, h, joint, refine_at, _circle_curves(gmsh, plate) if curve_refine > 1 else [], curve_refine)
    gmsh.model.mesh.generate(2)
    tags, xyz, _ = gmsh.model.mesh.getNodes()
    types, _, nodes = gmsh.model.mesh.getElements(2)
    tri = [n for ty, n in zip(types, nodes) if ty == 2]
    index = np.full(int(tags.max()) + 1, -1)
    index[tags.astype(int)] = np.arange(len(tags))
    t = index[np.concatenate(tri).astype(int)].reshape(-1, 3).T
    used = np.unique(t)
    remap = np.full(len(tags), -1)
    remap[used] = np.arange(len(used))
    p = np.ascontiguousarray(xyz.reshape(-1, 3)[used, :2].T)
    t = np.ascontiguousarray(remap[t])
    # counter-clockwise cells (skfem expects positive orientation)
    e1, e2 = p[:, t[1]] - p[:, t[0]], p[:, t[2]] - p[:, t[0]]
    flip = e1[0] * e2[1] - e1[1] * e2[0] < 0
    t[1, flip], t[2, flip] = t[2, flip], t[1, flip].copy()
    return p, t


def _circle_curves(gmsh, plate) -> list:
    """Tags of the model's curves that lie on a circle of the plate (its outline or a hole)."""
    from diskxval.plate_geometry import Circle
    circles = [c for c in (plate.outline, *plate.holes) if isinstance(c, Circle)]
    out = []
    for _, tag in gmsh.model.getEntities(1):
        lo, hi = gmsh.model.getParametrizationBounds(1, tag)
        xyz = gmsh.model.getValue(1, tag, list(np.linspace(lo[0], hi[0], 5))).reshape(-1, 3)
        for c in circles:
            if np.all(np.abs(np.hypot(xyz[:, 0] - c.cx, xyz[:, 1] - c.cy) - c.r) <= 1e-9 * c.r + 1e-12):
                out.append(tag)
                break
    return out


def _size_field(gmsh, h, joint, points, curves=(), curve_refine=1.0):
    """``h`` everywhere, ``h / REFINE`` within ``h`` of the foot and the point supports, growing back over ``2 h``;
    ``h / curve_refine`` on the circular ``curves``."""
    f = gmsh.model.mesh.field
    centres = [(joint.xi, joint.zeta)] + list(points)
    pts = [gmsh.model.occ.addPoint(x, y, 0.0) for x, y in centres]
    gmsh.model.occ.synchronize()
    dist = f.add("Distance")
    f.setNumbers(dist, "PointsList", pts)
    thr = f.add("Threshold")
    f.setNumber(thr, "InField", dist)
    f.setNumber(thr, "SizeMin", h / REFINE)
    f.setNumber(thr, "SizeMax", h)
    f.setNumber(thr, "DistMin", max(h, joint.foot / 2 * math.sqrt(2)))
    f.setNumber(thr, "DistMax", max(h, joint.foot / 2 * math.sqrt(2)) + 2 * h)
    fields = [thr]
    if curves:
        dc = f.add("Distance")
        f.setNumbers(dc, "CurvesList", list(curves))
        f.setNumber(dc, "Sampling", 400)
        tc = f.add("Threshold")
        f.setNumber(tc, "InField", dc)
        f.setNumber(tc, "SizeMin", h / curve_refine)
        f.setNumber(tc, "SizeMax", h)
        f.setNumber(tc, "DistMin", 0.0)
        f.setNumber(tc, "DistMax", 2 * h)
        fields.append(tc)
    if len(fields) > 1:
        both = f.add("Min")
        f.setNumbers(both, "FieldsList", fields)
        thr = both
    f.setAsBackgroundMesh(thr)
    gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
    gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
    gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
    gmsh.option.setNumber("Mesh.MeshSizeMax", h)



def _classify(plate, joint, p, t, h) -> OutlineMesh:
    from skfem import MeshTri
    from diskxval.plate_geometry import Polygon
    mesh = MeshTri(p, t)
    bf = mesh.boundary_facets()
    ends = p[:, mesh.facets[:, bf]]                      # (2, 2, nbf): coordinate, end, facet
    tol = 1e-6 * plate.outline.size()
    curves = {}

    def on(shape, seg=None):
        if seg is not None:
            a, b = seg
            d = [segment_distances(ends[:, k], a, b) for k in (0, 1)]
        else:
            d = [np.abs(np.hypot(ends[0, k] - shape.cx, ends[1, k] - shape.cy) - shape.r) for k in (0, 1)]
        return bf[(d[0] <= tol) & (d[1] <= tol)]
    out = plate.outline
    if isinstance(out, Polygon):
        for k in range(len(out.points)):
            curves[f"edge:{k}"] = on(out, (out.points[k], out.points[(k + 1) % len(out.points)]))
        curves["outline"] = np.unique(np.concatenate([curves[f"edge:{k}"] for k in range(len(out.points))]))
    else:
        curves["outline"] = on(out)
    for k, hole in enumerate(plate.holes):
        if isinstance(hole, Polygon):
            parts = [on(hole, (hole.points[i - 1], hole.points[i])) for i in range(len(hole.points))]
            curves[f"hole:{k}"] = np.unique(np.concatenate(parts))
        else:
            curves[f"hole:{k}"] = on(hole)
    centroid = p[:, t].mean(axis=1)
    region = np.full(t.shape[1], -1)
    for k, reg in enumerate(plate.regions):           # later regions win where they overlap
        inside = np.array([reg.shape.contains((x, y)) for x, y in centroid.T])
        region[inside] = k
    points = []
    for s in plate.supports:
        if s.kind == "point":
            d = np.hypot(p[0] - s.at[0], p[1] - s.at[1])
            points.append(int(np.argmin(d)))
    for arr in (p, t, region, *curves.values()):
        frozen(arr)
    return OutlineMesh(p, t, region, curves, tuple(points))
