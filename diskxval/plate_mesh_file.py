"""A baseplate from a user's mesh file (``[baseplate] shape = "mesh"``): any flat triangle mesh meshio reads.

The file gives the plate's triangles and *named groups*; the case's ``supports`` and ``regions`` refer to the
groups by name (``on = "group:mount"``, ``at = "group:screws"``, ``{ group = "boss", h = 5e-3 }``), and a
``thickness`` cell field, if present, gives each triangle its own ``h``.  What a group is, per format:

* Gmsh ``.msh`` (2.2 or 4.1): a physical group, named by its ``$PhysicalNames`` entry (an unnamed one by its
  number, ``"7"``); triangles, lines or points by the group's dimension;
* Abaqus ``.inp``: an ``*ELSET`` (triangles or line elements) or an ``*NSET`` (nodes);
* a file meshio writes with ``cell_sets`` / ``point_sets`` (``.med``, ``.xdmf``): those sets by name;
* ``.vtu`` and any format without names: an integer cell field ``gmsh:physical``, ``nastran:ref`` (Nastran
  ``.bdf``: the property id), ``medit:ref`` or ``group`` tags its cells; each value is the group named by the
  number.

A curve support takes a group's line cells (each must be a mesh edge; an interior line is allowed: a rib) or,
for a node set, every *boundary* edge with both ends in the set.  A point support takes a group's vertices
(vertex cells or a node set), each one a support.  A region takes a group's triangles.  The file is read
once per (path, modification time, size) in the process.

Example
-------
>>> import os, tempfile
>>> import meshio, numpy as np
>>> pts = np.array([[0, 0, 0], [0.1, 0, 0], [0.1, 0.1, 0], [0, 0.1, 0]], float)
>>> cells = [("triangle", np.array([[0, 1, 2], [0, 2, 3]])), ("line", np.array([[0, 1]]))]
>>> path = os.path.join(tempfile.mkdtemp(), "plate.inp")
>>> meshio.write(path, meshio.Mesh(pts, cells, cell_sets={"edge": [np.array([], int), np.array([0])]}))
>>> mf = read_mesh_file(path)
>>> mf.t.shape, sorted(mf.groups), round(mf.area(), 6)
((3, 2), ['edge'], 0.01)
"""
from __future__ import annotations

import contextlib
import hashlib
import io
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from diskxval.cache import LRU, frozen
from diskxval.errors import CaseError

from diskxval.foot_patch import cell_areas, patch_quadrature
from diskxval.plate_mesh import OutlineMesh

KINDS = {"triangle": 2, "line": 1, "vertex": 0}   #: cell types kept, with their dimension
#: integer cell fields whose values tag groups (named by the number) in formats without named sets
TAG_FIELDS = ("gmsh:physical", "nastran:ref", "medit:ref", "group")
THICKNESS = "thickness"                          #: the cell field of per-triangle thickness [m]
FLAT_TOL = 1e-6                                  #: z may vary by this share of the plate's size (file rounding)
NODE_TOL = 1e-6                                  #: a point support's [x, y] is a node within this share of the size
_FILES = LRU("baseplate mesh files", 8)
_PLATES = LRU("baseplate mesh-file plates", 8)


@dataclass(frozen=True)
class Group:
    """One named group of a mesh file: its triangles, its line cells (node pairs) and its nodes.

    Attributes
    ----------
    cells : ndarray of int
        Triangle indices (into :attr:`MeshFile.t`).
    lines : ndarray of int, shape (2, nlines)
        Node pairs of the group's line cells.
    nodes : ndarray of int
        The group's vertex cells and node-set nodes.
    """
    cells: np.ndarray
    lines: np.ndarray
    nodes: np.ndarray

    def what(self) -> str:
        """What the group holds, in words (for messages)."""
        parts = [f"{len(a)} {w}" for a, w in ((self.cells, "triangles"), (self.lines.T, "lines"),
                                              (self.nodes, "nodes")) if len(a)]
        return ", ".join(parts) or "nothing"


@dataclass(frozen=True, eq=False)
class MeshFile:
    """A mesh file as read: clean counter-clockwise triangles, its groups and its thickness field.

    Attributes
    ----------
    path : str
    p : ndarray, shape (2, npoints)
    t : ndarray, shape (3, ncells)
    groups : dict
        Name -> :class:`Group`.
    thickness : ndarray or None
        Per-triangle thickness [m] from the ``thickness`` cell field, or None.
    digest : str
        A hash of the file's bytes (a modal baseplate file written for one mesh is refused for another).
    """
    path: str
    p: np.ndarray
    t: np.ndarray
    groups: dict
    thickness: np.ndarray | None
    digest: str
    _memo: dict = field(default_factory=dict, repr=False)

    def area(self) -> float:
        """Total area of the triangles [m^2]."""
        return float(cell_areas(self.p, self.t).sum())

    def box(self) -> tuple:
        """``(x0, y0, x1, y1)``: the bounding box [m]."""
        return (float(self.p[0].min()), float(self.p[1].min()), float(self.p[0].max()), float(self.p[1].max()))

    def size(self) -> float:
        """The bounding box's larger side [m]."""
        x0, y0, x1, y1 = self.box()
        return max(x1 - x0, y1 - y0)

    def skfem(self):
        """The ``skfem.MeshTri`` of the triangles (its facet numbering is the curves')."""
        if "mesh" not in self._memo:
            from skfem import MeshTri
            self._memo["mesh"] = MeshTri(self.p, self.t)
        return self._memo["mesh"]

    def contains(self, x, y, tol: float = 0.0) -> np.ndarray:
        """Boolean array: the points lie in a triangle, or within ``tol`` of the mesh's boundary."""
        x, y = np.asarray(x, float), np.asarray(y, float)
        if "finder" not in self._memo:
            from matplotlib.tri import Triangulation
            self._memo["finder"] = Triangulation(self.p[0], self.p[1], self.t.T).get_trifinder()
        shape = x.shape
        x, y = x.ravel(), y.ravel()
        ok = np.isfinite(x + y)
        inside = np.zeros(x.shape, bool)
        inside[ok] = self._memo["finder"](x[ok], y[ok]) >= 0
        if tol > 0:
            mesh = self.skfem()
            ends = self.p[:, mesh.facets[:, mesh.boundary_facets()]]
            for k in np.flatnonzero(ok & ~inside):
                inside[k] = _segment_distance_min((x[k], y[k]), ends[:, 0], ends[:, 1]) <= tol
        return inside.reshape(shape)


def read_mesh_file(path) -> MeshFile:
    """Read a plate's mesh file (cached per path, modification time and size).

    Parameters
    ----------
    path : str or Path
        Any flat triangle mesh meshio reads, with optional line and vertex cells (the groups').

    Returns
    -------
    MeshFile

    Raises
    ------
    CaseError
        One line naming ``baseplate.mesh``: no such file, unreadable, cells other than triangles (lines and
        vertices aside), not flat, degenerate, folded or non-manifold triangles, a bad thickness field.
    """
    path = str(path)
    name = f"baseplate.mesh = {path!r}"
    if os.path.isdir(path):
        raise CaseError(f"{name}: is a folder; expected a mesh file (any format meshio reads)")
    try:
        st = os.stat(path)
    except OSError:
        raise CaseError(f"{name}: no such file (a relative path is from the case file's folder)") from None
    return _FILES.get((os.path.abspath(path), st.st_mtime_ns, st.st_size), lambda: _read(path, name))


def _read(path: str, name: str) -> MeshFile:
    import meshio
    try:   # meshio prints its own messages and calls sys.exit() on some unreadable files
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            m = meshio.read(path)
    except (Exception, SystemExit) as exc:  # many types; the user needs one line
        text = f"{type(exc).__name__}: {exc}" if not isinstance(exc, SystemExit) else "unreadable file"
        raise CaseError(f"{name}: meshio cannot read it ({text})".splitlines()[0]) from None
    other = sorted({c.type for c in m.cells} - set(KINDS))
    if other:
        raise CaseError(f"{name}: expected linear triangles (with line and vertex cells for groups), found "
                        f"{', '.join(other)} cells")
    pts = np.asarray(m.points, float)
    blocks = [(c.type, np.asarray(c.data, np.int64)) for c in m.cells]
    if not any(kind == "triangle" and len(d) for kind, d in blocks):
        raise CaseError(f"{name}: no triangle cells")
    size = float(np.ptp(pts[:, :2], axis=0).max())
    if pts.shape[1] > 2 and np.ptp(pts[:, 2]) > FLAT_TOL * size:
        raise CaseError(f"{name}: expected a flat mesh in the x-y plane, z varies by {np.ptp(pts[:, 2]):.3g} m "
                        f"(more than {FLAT_TOL:g} of its size)")
    start = {k: 0 for k in KINDS}     # each block's first index among the cells of its kind
    offsets = []
    for kind, d in blocks:
        offsets.append(start[kind])
        start[kind] += len(d)
    t = np.vstack([d for kind, d in blocks if kind == "triangle"]).T
    lines = np.vstack([d for kind, d in blocks if kind == "line"] or [np.zeros((0, 2), np.int64)]).T
    verts = np.concatenate([d.ravel() for kind, d in blocks if kind == "vertex"] or [np.zeros(0, np.int64)])
    groups = _groups(m, blocks, offsets, lines, verts)
    thickness = _thickness(m, blocks, name)
    # orphan nodes (only in lines or points, or in none) are dropped, so the groups are renumbered with them
    used = np.unique(t)
    new = np.full(len(pts), -1, np.int64)
    new[used] = np.arange(len(used))
    from diskxval.triangle_check import check_triangles
    try:
        p, t = check_triangles(pts[:, :2].T[:, used], new[t], "")
    except CaseError as exc:
        raise CaseError(f"{name}: {str(exc).split(': ', 1)[1]}") from None
    groups = {k: Group(g.cells, new[g.lines][:, (new[g.lines] >= 0).all(axis=0)] if g.lines.size else g.lines,
                       np.unique(new[g.nodes][new[g.nodes] >= 0])) for k, g in groups.items()}
    digest = hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]
    for arr in (p, t, *(a for g in groups.values() for a in (g.cells, g.lines, g.nodes))):
        frozen(arr)
    if thickness is not None:
        frozen(thickness)
    return MeshFile(path, p, t, groups, thickness, digest)


def _groups(m, blocks, offsets, lines, verts) -> dict:
    """Name -> :class:`Group` from the file's named sets and its integer tag fields."""
    found = {}

    def add(name, kind, idx):
        g = found.setdefault(str(name), {"triangle": [], "line": [], "vertex": [], "node": []})
        g[kind].append(np.asarray(idx, np.int64).ravel())
    names = {}   # gmsh: (tag, dim) -> name
    for nm, val in (m.field_data or {}).items():
        val = np.asarray(val).ravel()
        if len(val) >= 2:
            names[(int(val[0]), int(val[1]))] = nm
    for key in TAG_FIELDS:
        for (kind, d), off, tags in zip(blocks, offsets, m.cell_data.get(key, [])):
            tags = np.asarray(tags).ravel()
            if len(tags) != len(d) or not np.issubdtype(tags.dtype, np.number):
                continue
            for tag in np.unique(tags):
                tag = int(tag)
                if tag < 0:   # meshio's "in no set" fill value
                    continue
                add(names.get((tag, KINDS[kind]), tag), kind, off + np.flatnonzero(tags == tag))
    for nm, per_block in (m.cell_sets or {}).items():
        if nm.startswith("gmsh:"):
            continue
        for (kind, d), off, idx in zip(blocks, offsets, per_block):
            if idx is not None and len(idx):
                add(nm, kind, off + np.asarray(idx, np.int64))
    for nm, idx in (m.point_sets or {}).items():
        add(nm, "node", idx)
    out = {}
    for nm, g in found.items():
        cat = lambda kind: np.unique(np.concatenate(g[kind])) if g[kind] else np.zeros(0, np.int64)
        li = cat("line")
        out[nm] = Group(cat("triangle"), lines[:, li] if li.size else np.zeros((2, 0), np.int64),
                        np.unique(np.concatenate([verts[cat("vertex")], cat("node")])))
    return out


def _thickness(m, blocks, name):
    """The ``thickness`` cell field on the triangles, checked finite and > 0 (None when absent)."""
    if THICKNESS not in m.cell_data:
        return None
    parts = [np.asarray(v, float).reshape(len(d), -1)[:, 0]
             for (kind, d), v in zip(blocks, m.cell_data[THICKNESS]) if kind == "triangle"]
    h = np.concatenate(parts)
    bad = ~(np.isfinite(h) & (h > 0))
    if bad.any():
        raise CaseError(f"{name}: cell field {THICKNESS!r} = {h[bad][0]!r} on triangle {int(np.flatnonzero(bad)[0])}; "
                        "expected a thickness > 0 [m] on every triangle")
    return h


def read_plate_mesh(plate, joint=None) -> "PlateMesh":
    """The FE mesh of a ``shape = "mesh"`` baseplate: the file's triangles with its supports and regions found.

    Parameters
    ----------
    plate : diskxval.case.Baseplate
        ``shape = "mesh"``; its ``supports`` and ``regions`` name groups of ``plate.mesh``.
    joint : diskxval.case.Joint, optional
        Unused (the foot patch need not be resolved by the mesh: the FE integrates over the patch's part of each
        cell); accepted so the call reads like :func:`diskxval.meshes.outline.outline_mesh`.

    Returns
    -------
    PlateMesh
        ``curves``: ``"group:NAME"`` -> facet indices of each curve support's group; ``points``: the nodes of each
        point support (a tuple per support); ``region``: per-cell index into ``plate.regions`` (-1: none; later
        regions win); ``thickness``: the file's field or None.

    Raises
    ------
    CaseError
        The file's errors, and a support or region naming a group the file lacks or one of the wrong kind.

    Example
    -------
    >>> import os, tempfile
    >>> import meshio
    >>> from diskxval import load_case
    >>> pts = np.array([[0, 0, 0], [0.08, 0, 0], [0.08, 0.06, 0], [0, 0.06, 0]], float)
    >>> path = os.path.join(tempfile.mkdtemp(), "plate.inp")
    >>> meshio.write(path, meshio.Mesh(pts, [("triangle", np.array([[0, 1, 2], [0, 2, 3]]))],
    ...                                point_sets={"wall": np.array([0, 3]), "screw": np.array([2])}))
    >>> case = load_case("paper", ["baseplate.shape=mesh", f"baseplate.mesh={path}",
    ...     'baseplate.supports=[{kind = "clamped", on = "group:wall"}, {kind = "point", at = "group:screw"}]'])
    >>> om = read_plate_mesh(case.baseplate, case.joint)
    >>> om.curves["group:wall"].size, om.points      # the edge x = 0 (both ends in the set), the screw's node
    (1, ((2,),))
    """
    mf = read_mesh_file(plate.mesh)
    key = (mf.path, mf.digest, plate.supports, tuple(r.shape for r in plate.regions))
    return _PLATES.get(key, lambda: _plate_mesh(mf, plate))


def _group(mf, field_name, value, name) -> Group:
    if name not in mf.groups:
        have = ", ".join(sorted(mf.groups)[:12]) or "none"
        raise CaseError(f"{field_name} = {value!r}: no group {name!r} in baseplate.mesh {mf.path!r} (its groups: "
                        f"{have})")
    return mf.groups[name]


def _plate_mesh(mf, plate) -> "PlateMesh":
    mesh = mf.skfem()
    facets = mesh.facets
    n = mf.p.shape[1]
    fkey = np.minimum(facets[0], facets[1]) * n + np.maximum(facets[0], facets[1])
    order = np.argsort(fkey)
    boundary = mesh.boundary_facets()
    curves, points = {}, []
    tol = NODE_TOL * mf.size()
    for i, sup in enumerate(plate.supports):
        fname = f"baseplate.supports[{i}]"
        if sup.kind == "point":
            if isinstance(sup.at, str):
                g = _group(mf, f"{fname}.at", sup.at, sup.at.partition(":")[2])
                if not g.nodes.size:
                    raise CaseError(f"{fname}.at = {sup.at!r}: the group holds {g.what()}; a point support needs "
                                    "vertex cells or a node set")
                points.append(tuple(int(k) for k in g.nodes))
            else:
                d = np.hypot(mf.p[0] - sup.at[0], mf.p[1] - sup.at[1])
                if d.min() > tol:
                    raise CaseError(f"{fname}.at = {list(sup.at)!r}: no node of baseplate.mesh there (nearest "
                                    f"{d.min():.3g} m away); on a mesh file a point support is a node: give its "
                                    "coordinates or name a vertex group, at = \"group:NAME\"")
                points.append((int(np.argmin(d)),))
            continue
        g = _group(mf, f"{fname}.on", sup.on, sup.on.partition(":")[2])
        if g.lines.size:
            lk = np.minimum(g.lines[0], g.lines[1]) * n + np.maximum(g.lines[0], g.lines[1])
            pos = np.clip(np.searchsorted(fkey[order], lk), 0, len(order) - 1)
            hit = fkey[order][pos] == lk
            if not hit.all():
                raise CaseError(f"{fname}.on = {sup.on!r}: {int((~hit).sum())} line(s) of the group are not edges of "
                                "the mesh's triangles; expected lines on triangle edges")
            found = np.unique(order[pos])
        elif g.nodes.size:
            inset = np.zeros(n, bool)
            inset[g.nodes] = True
            found = boundary[inset[facets[0, boundary]] & inset[facets[1, boundary]]]
        else:
            found = np.zeros(0, np.int64)
        if not found.size:
            raise CaseError(f"{fname}.on = {sup.on!r}: the group holds {g.what()}; a curve support needs line cells "
                            "or a node set with boundary edges")
        curves[sup.on] = frozen(found)[0]
    region = np.full(mf.t.shape[1], -1)
    for k, reg in enumerate(plate.regions):
        g = _group(mf, f"baseplate.regions[{k}].group", reg.shape, reg.shape)
        if not g.cells.size:
            raise CaseError(f"baseplate.regions[{k}].group = {reg.shape!r}: the group holds {g.what()}; a region "
                            "needs triangles")
        region[g.cells] = k
    return PlateMesh(mf.p, mf.t, frozen(region)[0], curves, tuple(points), thickness=mf.thickness, source=mf)


@dataclass(frozen=True)
class PlateMesh(OutlineMesh):
    """:class:`diskxval.meshes.outline.OutlineMesh` of a mesh file, with its thickness field and the file.

    ``points`` holds a tuple of nodes per point support (a group may name several: each is a support).
    """
    thickness: np.ndarray | None = None
    source: MeshFile | None = None


def check_plate_mesh(plate, joint) -> None:
    """Cross-checks of a ``shape = "mesh"`` baseplate: the file, its groups, the thin-plate ratio, the foot patch.

    Raises
    ------
    CaseError
        One line naming the field: see :func:`read_mesh_file` and :func:`read_plate_mesh`; ``baseplate.h`` not
        below the mesh's size / 5; the foot patch (or point) not wholly on the mesh.
    """
    om = read_plate_mesh(plate, joint)
    mf = om.source
    if plate.h >= mf.size() / 5:
        raise CaseError(f"baseplate.h = {plate.h!r}: expected < the mesh's size / 5 = {mf.size() / 5:g} (thin plate)")
    if mf.thickness is not None and mf.thickness.max() >= mf.size() / 5:
        raise CaseError(f"baseplate.mesh = {mf.path!r}: cell field {THICKNESS!r} reaches {mf.thickness.max():g} m; "
                        f"expected < the mesh's size / 5 = {mf.size() / 5:g} (thin plate)")
    if joint.foot > 0:
        _, w, _ = patch_quadrature(mf.p, mf.t, joint.xi, joint.zeta, joint.foot)
        covered = float(w.sum()) / joint.foot**2
        if covered < 1 - 1e-9:
            raise CaseError(f"joint.xi, joint.zeta = {joint.xi:g}, {joint.zeta:g} (foot {joint.foot:g} m): the foot "
                            f"patch is not on baseplate.mesh ({covered:.1%} of it is; the rest outside the mesh or "
                            "over a hole)")
    elif not mf.contains([joint.xi], [joint.zeta])[0]:
        raise CaseError(f"joint.xi, joint.zeta = {joint.xi:g}, {joint.zeta:g}: the foot point is not on baseplate.mesh")


def _segment_distance_min(q, a, b) -> float:
    """Distance of the point ``q`` to the nearest of the segments ``a[:, k] b[:, k]``."""
    d = b - a
    s = np.clip(((q[0] - a[0]) * d[0] + (q[1] - a[1]) * d[1]) / np.maximum((d * d).sum(0), 1e-300), 0.0, 1.0)
    return float(np.hypot(q[0] - (a[0] + s * d[0]), q[1] - (a[1] + s * d[1])).min())


def mesh_digest(plate) -> str:
    """The hash of a ``shape = "mesh"`` plate's file, for its fingerprint (a changed file is another plate)."""
    return read_mesh_file(plate.mesh).digest
