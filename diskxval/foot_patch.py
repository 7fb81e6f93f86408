"""Quadrature over the square foot patch on any triangle mesh: each cell clipped to the square.

The joint's averages of ``w``, ``w_x``, ``w_y`` over the patch (docs/physics.md) are integrals; on a mesh whose
edges do not follow the patch (a user's mesh file) each triangle is clipped to the square and the pieces given a
rule of degree :data:`PATCH_DEGREE`, so the averages are exact for the elements' polynomials.

Example
-------
>>> import numpy as np
>>> p = np.array([[0.0, 1.0, 1.0, 0.0], [0.0, 0.0, 1.0, 1.0]]); t = np.array([[0, 0], [1, 2], [2, 3]])
>>> x, w, cells = patch_quadrature(p, t, 0.5, 0.5, 0.5)
>>> round(float(w.sum()), 12)              # the patch's area, 0.5^2, whatever the mesh
0.25
"""
from __future__ import annotations

import numpy as np

PATCH_DEGREE = 6   #: foot-patch quadrature: exact for Argyris's quintic w and slopes


def patch_quadrature(p, t, xi, zeta, side, degree: int = PATCH_DEGREE):
    """Quadrature over the square patch of centre ``(xi, zeta)`` and side ``side``, cell by cell of any mesh.

    Each triangle is clipped to the square (Sutherland-Hodgman), the clipped polygon fanned into triangles and
    each given the reference rule of ``degree``: integrals of polynomials of that degree on each cell are exact,
    whether or not the patch's edges are mesh edges.

    Parameters
    ----------
    p : ndarray, shape (2, npoints)
    t : ndarray, shape (3, ncells)
    xi, zeta, side : float
    degree : int

    Returns
    -------
    x : ndarray, shape (2, nq)
        Quadrature points.
    w : ndarray, shape (nq,)
        Weights [m^2] (their sum: the patch's area on the mesh).
    cells : ndarray of int, shape (nq,)
        The cell of each point.

    Example
    -------
    >>> p = np.array([[0.0, 1, 1, 0], [0, 0, 1, 1]]); t = np.array([[0, 0], [1, 2], [2, 3]])
    >>> x, w, c = patch_quadrature(p, t, 0.5, 0.5, 0.5)
    >>> round(float(w.sum()), 12), round(float(w @ x[0]) / 0.25, 12)
    (0.25, 0.5)
    """
    from skfem.quadrature import get_quadrature
    from skfem.refdom import RefTri
    X, W = get_quadrature(RefTri, degree)
    a = side / 2
    lo, hi = (xi - a, zeta - a), (xi + a, zeta + a)
    v = p[:, t]                                               # (2, 3, ncells)
    near = np.flatnonzero((v[0].max(0) > lo[0]) & (v[0].min(0) < hi[0]) & (v[1].max(0) > lo[1]) & (v[1].min(0) < hi[1]))
    xs, ws, cs = [], [], []
    for c in near:
        poly = _clip(v[:, :, c].T.tolist(), lo, hi)
        for k in range(1, len(poly) - 1):
            q0, q1, q2 = (np.asarray(poly[j]) for j in (0, k, k + 1))
            J = abs((q1[0] - q0[0]) * (q2[1] - q0[1]) - (q1[1] - q0[1]) * (q2[0] - q0[0]))
            if J <= 0:
                continue
            xs.append(q0[:, None] + np.outer(q1 - q0, X[0]) + np.outer(q2 - q0, X[1]))
            ws.append(W * J)
            cs.append(np.full(len(W), c))
    if not xs:
        return np.zeros((2, 0)), np.zeros(0), np.zeros(0, np.int64)
    return np.hstack(xs), np.concatenate(ws), np.concatenate(cs)


def _clip(poly, lo, hi) -> list:
    """A convex polygon ``[[x, y], ...]`` clipped to the box ``lo <= (x, y) <= hi`` (Sutherland-Hodgman)."""
    for axis, bound, keep_below in ((0, lo[0], False), (0, hi[0], True), (1, lo[1], False), (1, hi[1], True)):
        inside = (lambda q: q[axis] <= bound) if keep_below else (lambda q: q[axis] >= bound)
        out = []
        for i in range(len(poly)):
            cur, prev = poly[i], poly[i - 1]
            if inside(cur) != inside(prev):
                s = (bound - prev[axis]) / (cur[axis] - prev[axis])
                out.append([prev[0] + s * (cur[0] - prev[0]), prev[1] + s * (cur[1] - prev[1])])
            if inside(cur):
                out.append(cur)
        poly = out
        if not poly:
            break
    return poly


def cell_areas(p, t):
    """Area of every triangle [m^2], shape (ncells,)."""
    e1, e2 = p[:, t[1]] - p[:, t[0]], p[:, t[2]] - p[:, t[0]]
    return 0.5 * np.abs(e1[0] * e2[1] - e1[1] * e2[0])
