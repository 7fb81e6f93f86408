"""Mode shapes as sparse interpolation matrices: the FE model's Observer.

``locate`` finds the triangle containing each point (the nearest one for
points just outside the polygonal mesh, e.g. on the true circle r = b between
two boundary nodes, where the element polynomial is extrapolated a little).

Example
-------
>>> import numpy as np
>>> from skfem import MeshTri
>>> locate(MeshTri(), np.array([[0.2], [0.1]])).tolist()
[0]
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.spatial import cKDTree

from diskxval.cache import array_key, memo

KEEP_POINTS = 8192  #: point sets up to this size have their observation maps kept per layout: label grids, and
#: the images' disk grid (32 x 181 = 5792 points), drawn for every picture and frame of one model (85 maps, 0.9 s
#: of validate's images and animations, made once per layout instead)


def locate(mesh, x: np.ndarray, k: int = 10) -> np.ndarray:
    """Index of the element containing (or nearest to) each point.

    Parameters
    ----------
    mesh : skfem.MeshTri
    x : ndarray, shape (2, npoints)
    k : int
        Candidate elements per point (nearest centroids).

    Returns
    -------
    ndarray of int, shape (npoints,)
    """
    p, t = mesh.p, mesh.t
    if not hasattr(mesh, "_dx_tree"):
        object.__setattr__(mesh, "_dx_tree", cKDTree(p[:, t].mean(axis=1).T))
    k = min(k, t.shape[1])
    _, cand = mesh._dx_tree.query(x.T, k)
    cand = cand.reshape(x.shape[1], k)
    a, b, c = (p[:, t[i, cand]] for i in range(3))  # (2, npoints, k)
    det = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    px, py = x[0][:, None], x[1][:, None]
    l1 = ((px - a[0]) * (c[1] - a[1]) - (py - a[1]) * (c[0] - a[0])) / det
    l2 = ((b[0] - a[0]) * (py - a[1]) - (b[1] - a[1]) * (px - a[0])) / det
    worst = np.minimum(np.minimum(l1, l2), 1 - l1 - l2)  # >= 0 inside
    return cand[np.arange(x.shape[1]), np.argmax(worst, axis=1)]


def interpolation(basis, elem, x: np.ndarray, what: str = "value") -> sp.csr_matrix:
    """Sparse matrix mapping the part's DOFs to values (or x-, y-derivatives) at points.

    Parameters
    ----------
    basis : skfem.CellBasis
    elem : fem.elements.Morley or Argyris
        The element instance of ``basis``.
    x : ndarray, shape (2, npoints)
    what : str
        ``"value"``, ``"dx"`` or ``"dy"``.

    Returns
    -------
    scipy.sparse.csr_matrix, shape (npoints, basis.N)
    """
    cells = locate(basis.mesh, x)
    out = dict(zip(("value", "dx", "dy"), elem.evaluate(basis.mesh, x, cells)))[what]
    cols = basis.element_dofs[:, cells].T
    rows = np.repeat(np.arange(x.shape[1]), cols.shape[1])
    return sp.csr_matrix((out.ravel(), (rows, cols.ravel())), shape=(x.shape[1], basis.N))


class FemObserver:
    """Observer of an FE model (see diskxval.modes.Observer).

    Parameters
    ----------
    model : fem.model.FEModel
    """

    def __init__(self, model):
        self._m = model
        self.ndof = model.ndof

    def disk(self, r, theta):
        """Absolute W at (r, theta) (space-fixed theta), shape (npoints, ndof), or None."""
        m = self._m
        if m.disk is None:
            return None
        r, theta = np.broadcast_arrays(np.asarray(r, float).ravel(), np.asarray(theta, float).ravel())
        x = np.vstack([r * np.cos(theta), r * np.sin(theta)])
        return self._kept("disk", x, lambda: (interpolation(m.disk.basis, m.disk.basis.elem, x) @ m.maps["disk"]).tocsr())

    def base(self, x, y):
        """Baseplate w at (x, y), shape (npoints, ndof), or None."""
        m = self._m
        if m.base is None:
            return None
        x, y = np.broadcast_arrays(np.asarray(x, float).ravel(), np.asarray(y, float).ravel())
        xy = np.vstack([x, y])
        return self._kept("base", xy, lambda: (interpolation(m.base.basis, m.base.basis.elem, xy) @ m.maps["base"]).tocsr())

    def _kept(self, part: str, x: np.ndarray, make):
        """``make()``, kept per layout for small point sets: the labelling grid of every sweep point is the same
        geometry-only map, located and evaluated once instead of at every point."""
        if x.shape[1] > KEEP_POINTS:
            return make()
        from .coupling import projection
        proj = projection(self._m.system, self._m.disk, self._m.base)
        return memo(proj.observed, (part, array_key(x)), make, size=8)

    def spindle(self):
        """Spindle (z, x, y, theta_x, theta_y), shape (5, ndof), or None."""
        return self._m.maps.get("spindle")
