"""Triangle meshes of a general baseplate with gmsh (issue 23, part 2): outline, holes, regions, foot, screws.

The plate's geometry (:mod:`diskxval.plate_geometry`) is built with gmsh's OpenCASCADE kernel: the outline
(polygon or circle) minus its holes, *fragmented* with every region, the square foot patch and each point
support, so that region boundaries and the foot's edges are mesh edges and every point support is a mesh
node.  Elements are of size ``h`` (``fem.mesh_size``), refined to ``h / REFINE`` within ``h`` of the foot
patch's edges and of each point support (distance fields), where the joint's load jumps and the screws' point
loads act.  A large mesh is generated at ``2^k h`` and split ``k`` times uniformly (:func:`split_levels`;
gmsh places the new boundary nodes on the exact circles), which costs a fraction of generating it at ``h``.  The result is classified geometrically, not by gmsh's entity numbers (which a boolean operation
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

import threading

import numpy as np

from diskxval.cache import LRU, frozen
from diskxval.plate_geometry import point_on_plate, segment_distances
from diskxval.plate_mesh import OutlineMesh  # noqa: F401  (the result type, importable from here too)

REFINE = 3.0     #: element size near the foot patch and the point supports: h / REFINE
#: a mesh expected to have more cells than this is generated coarser and split uniformly (gmsh's refine):
#: gmsh's 2D generation costs ~30 us per cell on one thread, its uniform split ~1 us (benchmarks/bench_outline.py)
DIRECT_CELLS = 20_000
CELLS_PER_AREA = 3.0   #: cells of a gmsh mesh of size h: about CELLS_PER_AREA * area / h^2 (measured 2.9-3.0 on hdd35-cast)
FEATURE_CELLS = 2.0    #: the coarse size stays at most the smallest feature (hole, region, foot) / FEATURE_CELLS
_MESHES = LRU("gmsh baseplate meshes", 8)
_LOCK = threading.Lock()   # gmsh keeps one global model per process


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
        # not interruptible: gmsh would set SIGINT to its default (Ctrl-C killing the process with no clean-up), which
        # also only works on the main thread (validate runs its steps on two lanes)
        gmsh.initialize(["-noenv"], readConfigFiles=False, interruptible=False)
        try:
            gmsh.option.setNumber("General.Terminal", 0)
            gmsh.option.setNumber("General.NumThreads", 1)      # deterministic node order
            gmsh.option.setNumber("Mesh.RandomFactor", 1e-9)
            gmsh.model.add("baseplate")
            p, t = _build(gmsh, plate, joint, h, curve_refine)
        finally:
            gmsh.finalize()
    return _classify(plate, joint, p, t, h)


def split_levels(plate, joint, h: float) -> int:
    """How many uniform splits follow the generation: the largest ``k`` with at least :data:`DIRECT_CELLS`
    cells expected at ``2^k h`` and ``2^k h`` no larger than the smallest feature / :data:`FEATURE_CELLS`.

    Parameters
    ----------
    plate : diskxval.case.Baseplate
    joint : diskxval.case.Joint
    h : float
        Target element size [m].

    Returns
    -------
    int
    """
    from diskxval.plate_geometry import plate_area
    features = [plate.outline.size(), *(c.size() for c in plate.holes), *(r.shape.size() for r in plate.regions)]
    if joint.foot > 0:
        features.append(joint.foot)
    k = 0
    while (CELLS_PER_AREA * plate_area(plate) / (2 ** (k + 1) * h) ** 2 >= DIRECT_CELLS
           and 2 ** (k + 1) * h <= min(features) / FEATURE_CELLS):
        k += 1
    return k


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
    k = split_levels(plate, joint, h)
    _size_field(gmsh, h * 2**k, joint, refine_at, _circle_curves(gmsh, plate) if curve_refine > 1 else [],
                curve_refine, _foot_curves(gmsh, joint))
    gmsh.model.mesh.generate(2)
    for _ in range(k):
        gmsh.model.mesh.refine()
    tags, xyz, _ = gmsh.model.mesh.getNodes()
    types, _, nodes = gmsh.model.mesh.getElements(2)
    tri = [n for ty, n in zip(types, nodes) if ty == 2]
    index = np.full(int(tags.max()) + 1, -1)
    index[tags.astype(int)] = np.arange(len(tags))
    t = index[np.concatenate(tri).astype(int)].reshape(-1, 3).T
    used = np.flatnonzero(np.bincount(t.ravel(), minlength=len(tags)))   # the size fields' points are unused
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


def _foot_curves(gmsh, joint) -> list:
    """Tags of the model's curves on the square foot patch's edges (none for a point foot)."""
    if joint.foot <= 0:
        return []
    a, tol = joint.foot / 2, 1e-9 * joint.foot
    out = []
    for _, tag in gmsh.model.getEntities(1):
        lo, hi = gmsh.model.getParametrizationBounds(1, tag)
        xyz = gmsh.model.getValue(1, tag, list(np.linspace(lo[0], hi[0], 5))).reshape(-1, 3)
        dx, dy = np.abs(xyz[:, 0] - joint.xi), np.abs(xyz[:, 1] - joint.zeta)
        if np.all((np.maximum(dx, dy) <= a + tol) & (np.abs(np.maximum(dx, dy) - a) <= tol)):
            out.append(tag)
    return out


def _size_field(gmsh, h, joint, points, curves=(), curve_refine=1.0, foot_curves=()):
    """``h`` everywhere; ``h / REFINE`` within ``h`` of the foot patch's edges (where its load jumps) and of each point
    support (or of a point foot), growing back over ``2 h``; ``h / curve_refine`` on the circular ``curves``.

    The patch's interior is not refined: the joint's averages are exact on any mesh, the load they spread is smooth
    inside the patch, and every DOF there enters the bearings' dense coupling block (its size grows as their
    number squared)."""
    f = gmsh.model.mesh.field

    def zone(centres, radius, curve_tags=()):
        dist = f.add("Distance")
        if curve_tags:
            f.setNumbers(dist, "CurvesList", list(curve_tags))
            f.setNumber(dist, "Sampling", 100)
        else:
            pts = [gmsh.model.occ.addPoint(x, y, 0.0) for x, y in centres]
            gmsh.model.occ.synchronize()
            f.setNumbers(dist, "PointsList", pts)
        thr = f.add("Threshold")
        f.setNumber(thr, "InField", dist)
        f.setNumber(thr, "SizeMin", h / REFINE)
        f.setNumber(thr, "SizeMax", h)
        f.setNumber(thr, "DistMin", radius)
        f.setNumber(thr, "DistMax", radius + 2 * h)
        return thr
    fields = [zone([], h, foot_curves) if foot_curves else zone([(joint.xi, joint.zeta)], h)]
    if points:
        fields.append(zone(points, h))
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
    thr = fields[0]
    if len(fields) > 1:
        thr = f.add("Min")
        f.setNumbers(thr, "FieldsList", fields)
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
        region[reg.shape.contains_points(centroid[0], centroid[1])] = k
    points = []
    for s in plate.supports:
        if s.kind == "point":
            d = np.hypot(p[0] - s.at[0], p[1] - s.at[1])
            points.append(int(np.argmin(d)))
    for arr in (p, t, region, *curves.values()):
        frozen(arr)
    return OutlineMesh(p, t, region, curves, tuple(points), mesh)
