"""Supports of a general baseplate as constraints on the element DOFs (issue 23, part 3; docs/fem.md).

A support fixes what the boundary condition implies at the mesh's DOFs, on the *exact* curve (the case's
polygon edge or circle), not on the polygonal mesh boundary (a mesh file, ``shape = "mesh"``, has no exact
curve: there the frames come from the group's own facets, :func:`facet_frames`):

* simply supported, ``w = 0`` along the curve: at every node on it ``u = 0``; Argyris also
  ``u_t = t . grad u = 0`` and ``d2w/ds2 = t^T H t + kappa . grad u = 0`` (``kappa = dt/ds``, the curvature
  vector: 0 on a straight edge, ``-(x - c)/r^2`` on a circle of centre ``c``);
* clamped, ``w = dw/dn = 0``: simply supported plus ``u_n = 0`` (so ``grad u = 0``) and, along the curve,
  ``d(w_n)/ds = n^T H t = 0`` at the nodes; the facet normal-derivative DOF of each facet on the curve is 0;
* a rigid point support: ``u = 0`` at its node; a spring adds ``kz`` to that DOF (``ktheta`` to ``u_x``, ``u_y``).

Morley carries only ``u`` at vertices and ``u_n`` at facet midpoints, so there the conditions are the DOFs
themselves.  Argyris's six nodal DOFs ``(u, u_x, u_y, u_xx, u_xy, u_yy)`` meet the conditions as linear
rows; at a node the rows of every curve through it (a corner has two) are stacked and the node's DOFs are
replaced by a basis of their null space (an SVD), so the eigen-solution runs on ``q = R q_r`` with
``R^T K R``, ``R^T M R``.  On an axis-parallel straight edge this is exactly fixing the DOFs the rectangle
model fixes (:mod:`diskxval.fem.baseplate`).

Example
-------
>>> import numpy as np
>>> rows = clamped_rows(np.array([1.0, 0.0]), np.array([0.0, -1.0]), np.zeros(2))
>>> rows.shape, int(np.linalg.matrix_rank(rows))
((5, 6), 5)
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from diskxval.errors import CaseError

NODE_DOFS = 6   #: Argyris: u, u_x, u_y, u_xx, u_xy, u_yy


def simply_rows(t, kappa) -> np.ndarray:
    """Rows on ``(u, u_x, u_y, u_xx, u_xy, u_yy)``: ``u``, ``u_t`` and ``d2u/ds2`` along a curve of unit tangent
    ``t`` and curvature vector ``kappa`` vanish."""
    tx, ty = t
    return np.array([[1, 0, 0, 0, 0, 0],
                     [0, tx, ty, 0, 0, 0],
                     [0, kappa[0], kappa[1], tx * tx, 2 * tx * ty, ty * ty]], float)


def clamped_rows(t, n, kappa) -> np.ndarray:
    """:func:`simply_rows` plus ``u_n`` and ``n^T H t`` (the tangential derivative of ``u_n`` where grad u = 0)."""
    tx, ty = t
    nx, ny = n
    extra = np.array([[0, nx, ny, 0, 0, 0],
                      [0, 0, 0, nx * tx, nx * ty + ny * tx, ny * ty]], float)
    return np.vstack([simply_rows(t, kappa), extra])


def curve_frame(shape, xy):
    """Unit tangent, unit normal and curvature vector of a support curve at the point ``xy`` on it."""
    from diskxval.plate_geometry import Circle
    if isinstance(shape, Circle):
        d = np.array([xy[0] - shape.cx, xy[1] - shape.cy])
        n = d / np.linalg.norm(d)
        return np.array([-n[1], n[0]]), n, -n / shape.r
    a, b = shape
    t = (np.asarray(b, float) - np.asarray(a, float))
    t /= np.linalg.norm(t)
    return t, np.array([t[1], -t[0]]), np.zeros(2)


def support_curves(plate, support):
    """The exact pieces of a curve support: a list of ``Circle`` or ``((x0, y0), (x1, y1))`` segments, each with
    the mesh-curve name it is found under (``edge:K`` / ``hole:K``)."""
    from diskxval.plate_geometry import Circle
    out = []

    def pieces(shape, name):
        if isinstance(shape, Circle):
            return [(shape, name)]
        pts = shape.points
        return [((pts[k], pts[(k + 1) % len(pts)]), name if name.startswith("hole") else f"edge:{k}")
                for k in range(len(pts))]
    on = support.on
    if on == "outline":
        out += pieces(plate.outline, "outline")
    elif on.startswith("edge:"):
        k = int(on.split(":")[1])
        pts = plate.outline.points
        out.append(((pts[k], pts[(k + 1) % len(pts)]), on))
    else:
        out += pieces(plate.holes[int(on.split(":")[1])], on)
    return out


def reduction(basis, mesh, om, plate, element: str):
    """The constrained DOFs of a general baseplate as a reduction ``q = R q_r``, and its point springs.

    Parameters
    ----------
    basis : skfem.CellBasis
        Morley or Argyris basis on ``mesh``.
    mesh : skfem.MeshTri
    om : diskxval.meshes.outline.OutlineMesh
        The mesh's curves and point-support nodes.
    plate : diskxval.case.Baseplate
        ``shape = "outline"``.
    element : str

    Returns
    -------
    R : scipy.sparse.csr_matrix, shape (ndof, nred)
    springs : list of (dof, stiffness)
        Diagonal stiffness terms of the point springs (on the full DOFs).
    n_constrained : int
        Constraints imposed (0: a free-free plate, with rigid-body modes).
    """
    N = basis.N
    rows_at = {}      # node -> list of constraint rows (Argyris) or set of kinds (Morley)
    facets_zero = []
    for sup in plate.supports:
        if sup.kind == "point":
            continue
        for facets, frames in _support_frames(mesh, om, plate, sup):
            if sup.kind == "clamped":
                facets_zero.append(facets)
            for node, (t, n, kappa) in frames:
                r = clamped_rows(t, n, kappa) if sup.kind == "clamped" else simply_rows(t, kappa)
                rows_at.setdefault(int(node), []).append(r)
    springs = []
    # a mesh file's point support may name a group of several nodes: each is a support (outline: one node)
    at_nodes = [(int(node), sup) for nodes, sup in zip(om.points, [s for s in plate.supports if s.kind == "point"])
                for node in np.atleast_1d(nodes)]
    for node, sup in at_nodes:
        if np.isnan(sup.kz):
            rows_at.setdefault(int(node), []).append(np.eye(1, NODE_DOFS))
        else:
            springs.append((int(basis.nodal_dofs[0, node]), sup.kz))
        if not np.isnan(sup.ktheta):
            if element == "morley":
                raise CaseError("baseplate.supports: ktheta needs the Argyris element (Morley has no nodal slopes); "
                                "set fem.element = \"argyris\" or leave ktheta out")
            springs += [(int(basis.nodal_dofs[1, node]), sup.ktheta), (int(basis.nodal_dofs[2, node]), sup.ktheta)]
    fixed = set(int(d) for f in facets_zero for d in basis.facet_dofs[0, f])
    blocks = {}
    for node, rows in rows_at.items():
        C = np.vstack(rows)
        if element == "morley":
            fixed.add(int(basis.nodal_dofs[0, node]))   # u at the vertex: the only nodal DOF
            continue
        _, s, vt = np.linalg.svd(C)
        rank = int(np.sum(s > 1e-10 * s[0]))
        blocks[node] = vt[rank:].T                        # (6, 6 - rank): the node's allowed DOF combinations
    return _assemble_reduction(N, basis, fixed, blocks), springs, len(fixed) + sum(
        NODE_DOFS - b.shape[1] for b in blocks.values())


def _support_frames(mesh, om, plate, sup):
    """``(facets, [(node, (t, n, kappa)), ...])`` per piece of a curve support: on the exact curve of an outline,
    on the mesh's own facets of a mesh file's group (:func:`facet_frames`)."""
    if plate.shape == "mesh":
        facets = om.curves[sup.on]
        return [(facets, facet_frames(mesh.p, mesh.facets[:, facets]))]
    tol = 1e-6 * plate.outline.size()
    out = []
    for shape, name in support_curves(plate, sup):
        facets = _facets_on(mesh, om, shape, name, tol)
        out.append((facets, [(node, curve_frame(shape, mesh.p[:, node]))
                             for node in np.unique(mesh.facets[:, facets])]))
    return out


CORNER_DEG = 40.0   #: facets of a mesh-file support turning more than this at a node meet at a corner


def facet_frames(p, segs) -> list:
    """Tangent, normal and curvature vector at each node of a support given only by mesh facets (a mesh file).

    At a node joining two of the facets that turn by at most :data:`CORNER_DEG`, the curve is taken as smooth:
    the circle through the node and its two neighbours gives the tangent (normal to its radius) and the
    curvature vector (toward its centre, ``1/r``); straight (collinear) facets give their direction and zero
    curvature.  Nodes on a circle are exact on that circle, so a mesh's polygon stands for its curve as the
    exact-curve route does.  At a sharper turn (a corner), an end, or a junction of three or more facets each
    facet gives its own straight frame (the rows are stacked, as at an outline's corner).

    Parameters
    ----------
    p : ndarray, shape (2, npoints)
    segs : ndarray of int, shape (2, nfacets)
        The support's facets by their end nodes.

    Returns
    -------
    list of (node, (t, n, kappa))
        One entry per frame, in node order.

    Example
    -------
    >>> p = np.array([[np.cos(a) for a in (0, 0.1, 0.2)], [np.sin(a) for a in (0, 0.1, 0.2)]])
    >>> node, (t, n, kappa) = facet_frames(p, np.array([[0, 1], [1, 2]]))[1]
    >>> node, np.round(kappa, 12).tolist()
    (1, [-0.995004165278, -0.099833416647])
    """
    ends = {}
    for a, b in segs.T:
        ends.setdefault(int(a), []).append(int(b))
        ends.setdefault(int(b), []).append(int(a))
    cos_corner = np.cos(np.radians(CORNER_DEG))
    out = []
    for node in sorted(ends):
        x = p[:, node]
        dirs = [(x - p[:, o]) / np.linalg.norm(x - p[:, o]) for o in ends[node]]   # each facet, toward the node
        if len(dirs) == 2 and -dirs[0] @ dirs[1] >= cos_corner:
            u1, u2 = dirs[0], -dirs[1]                # along the curve: into the node, then out of it
            cross = u1[0] * u2[1] - u1[1] * u2[0]
            if abs(cross) <= 1e-9:                    # straight (to rounding)
                t = (u1 + u2) / np.linalg.norm(u1 + u2)
                out.append((node, (t, np.array([t[1], -t[0]]), np.zeros(2))))
                continue
            c = _circumcentre(p[:, ends[node][0]], x, p[:, ends[node][1]])
            d = x - c
            r = np.linalg.norm(d)
            n = d / r
            out.append((node, (np.array([-n[1], n[0]]), n, -n / r)))
            continue
        for u in dirs:
            out.append((node, (u, np.array([u[1], -u[0]]), np.zeros(2))))
    return out


def _circumcentre(a, b, c):
    """Centre of the circle through three points (not collinear)."""
    d = 2 * (a[0] * (b[1] - c[1]) + b[0] * (c[1] - a[1]) + c[0] * (a[1] - b[1]))
    sa, sb, sc = a @ a, b @ b, c @ c
    return np.array([(sa * (b[1] - c[1]) + sb * (c[1] - a[1]) + sc * (a[1] - b[1])) / d,
                     (sa * (c[0] - b[0]) + sb * (a[0] - c[0]) + sc * (b[0] - a[0])) / d])


def _facets_on(mesh, om, shape, name, tol):
    """Boundary facets of the mesh on one exact curve piece (a segment or a circle)."""
    from diskxval.plate_geometry import Circle
    cand = om.curves[name] if name in om.curves else om.curves["outline"]
    ends = mesh.p[:, mesh.facets[:, cand]]
    if isinstance(shape, Circle):
        d = [np.abs(np.hypot(ends[0, k] - shape.cx, ends[1, k] - shape.cy) - shape.r) for k in (0, 1)]
    else:
        from diskxval.plate_geometry import segment_distances
        d = [segment_distances(ends[:, k], *shape) for k in (0, 1)]
    return cand[(d[0] <= tol) & (d[1] <= tol)]


def _assemble_reduction(N, basis, fixed, blocks) -> sp.csr_matrix:
    """``R``: identity on the untouched DOFs, 0 columns for the fixed ones, the null-space blocks at nodes.

    Columns follow the DOF order: a node's block takes the place of its lowest DOF (vectorised: a plate of 1e6
    DOFs has that many columns).
    """
    width = np.ones(N, dtype=np.int64)
    width[np.fromiter(fixed, dtype=np.int64, count=len(fixed))] = 0
    nodes = list(blocks)
    for node in nodes:
        dofs = basis.nodal_dofs[:, node]
        width[dofs] = 0
        width[dofs.min()] = blocks[node].shape[1]
    start = np.cumsum(width) - width
    plain = np.flatnonzero(width == 1)
    plain = plain[~np.isin(plain, [basis.nodal_dofs[:, n].min() for n in nodes if blocks[n].shape[1] == 1])]
    rows, cols, vals = [plain], [start[plain]], [np.ones(plain.size)]
    for node in nodes:
        B = blocks[node]
        dofs = basis.nodal_dofs[:, node]
        i, j = np.nonzero(np.abs(B) > 1e-14)
        rows.append(dofs[i]), cols.append(start[dofs.min()] + j), vals.append(B[i, j])
    R = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(N, int(width.sum())))
    R.sort_indices()
    return R
