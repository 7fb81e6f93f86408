"""Fast, well-conditioned Morley and Argyris elements for scikit-fem.

scikit-fem's :class:`~skfem.ElementTriMorley` and :class:`~skfem.ElementTriArgyris`
are ``ElementGlobal`` elements: each basis function is a polynomial in the
*global* coordinates whose coefficients come from inverting a Vandermonde
matrix per element.  Two properties of the stock implementation matter here:

* the monomials are ``x**i * y**j`` in global coordinates, so on a fine mesh
  far from the origin the Vandermonde matrix is badly conditioned (degree 5
  for Argyris);
* ``gbasis`` re-evaluates every monomial for every basis function (21 times
  per quadrature point for Argyris).

The subclasses below keep the same polynomial spaces, DOF sets and DOF order
(so ``Basis``, ``get_dofs`` and the assemblers work unchanged) but use
monomials in element-local scaled coordinates ``((x - x_c)/s, (y - y_c)/s)``
and evaluate them once per quadrature set for all basis functions (one batched
matrix product per derivative).  Both constructions are timed in
``benchmarks/bench_kernels.py`` (docs/fem.md).

Facet normals: DOF ``u_n`` on facet ``f`` is the derivative along
:func:`facet_normals` ``(mesh)[:, f]``, the left normal of the facet's
vertex pair taken in ascending global index (one convention shared by both
neighbours, so the space is conforming in ``u_n``).

Example
-------
>>> from skfem import MeshTri, Basis
>>> from diskxval.fem.elements import Argyris
>>> basis = Basis(MeshTri().refined(2), Argyris())
>>> int(basis.N)
206
"""
from __future__ import annotations

import numpy as np
from skfem import ElementTriArgyris, ElementTriMorley
from skfem.element.discrete_field import DiscreteField

# local edge k of a triangle joins t[EDGES[k][0]] and t[EDGES[k][1]] (skfem's t2f order)
EDGES = ((0, 1), (1, 2), (0, 2))


def facet_normals(mesh) -> np.ndarray:
    """Unit normal of every facet, the left normal of (low index -> high index).

    Parameters
    ----------
    mesh : skfem.MeshTri
        The mesh.

    Returns
    -------
    ndarray, shape (2, nfacets)
        The direction of each facet's ``u_n`` DOF.

    Example
    -------
    >>> from skfem import MeshTri
    >>> facet_normals(MeshTri()).shape
    (2, 5)
    """
    f = np.sort(mesh.facets, axis=0)
    d = mesh.p[:, f[1]] - mesh.p[:, f[0]]
    n = np.array([d[1], -d[0]])
    return n / np.linalg.norm(n, axis=0)


def _falling(i: int, a: int) -> int:
    out = 1
    for k in range(a):
        out *= i - k
    return out


class _LocalGlobal:
    """Mixin: monomials in element-local scaled coordinates, evaluated once."""

    maxdeg: int
    _derivs = ((0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2))

    def __init__(self):
        super().__init__()
        d = self.maxdeg
        self._mono = [(i, j) for i in range(d + 1) for j in range(d + 1 - i)]
        self._coef = None   # (nt, N, N) monomial coefficients of each basis function
        self._centre = None
        self._scale = None
        self._cache = (None, None, None)

    # -- monomials -----------------------------------------------------------
    def _monomials(self, xi, eta, s, a, b):
        """d^(a+b)/dx^a dy^b of every monomial at local points, shape (N, ...)."""
        out = np.zeros((len(self._mono),) + xi.shape)
        pw_x = [np.ones_like(xi)]
        pw_y = [np.ones_like(eta)]
        for _ in range(self.maxdeg):
            pw_x.append(pw_x[-1] * xi)
            pw_y.append(pw_y[-1] * eta)
        fac = s ** (-(a + b))
        for n, (i, j) in enumerate(self._mono):
            if i >= a and j >= b:
                out[n] = _falling(i, a) * _falling(j, b) * pw_x[i - a] * pw_y[j - b] * fac
        return out

    def _local(self, x, tind):
        c = self._centre[:, tind]
        s = self._scale[tind]
        shape = (-1,) + (1,) * (x.ndim - 2)
        return (x[0] - c[0].reshape(shape)) / s.reshape(shape), (x[1] - c[1].reshape(shape)) / s.reshape(shape), \
            s.reshape(shape)

    def _init_coef(self, mesh):
        p, t = mesh.p, mesh.t
        self._centre = p[:, t].mean(axis=1)
        self._scale = np.max([np.linalg.norm(p[:, t[i]] - p[:, t[j]], axis=0) for i, j in EDGES], axis=0)
        normals = facet_normals(mesh)[:, mesh.t2f]  # (2, 3, nt)
        rows = self._dof_rows(p, t, normals)
        A = np.stack(rows, axis=1)  # (nt, ndof_local, N)
        self._coef = np.linalg.inv(A)  # columns: basis functions in monomial coefficients

    # -- skfem interface --------------------------------------------------------
    def gbasis(self, mapping, X, i, tind=None):
        if self._coef is None:
            self._init_coef(mapping.mesh)
            self._all = np.arange(mapping.mesh.t.shape[1])
        if tind is None:
            tind = self._all  # one object, so the cache below hits
        cX, ct, U = self._cache
        if cX is not X or ct is not tind:
            U = self._all_basis(mapping.F(X, tind=tind), tind)
            self._cache = (X, tind, U)
        if i == U.shape[0] - 1:
            self._cache = (None, None, None)  # last basis function: drop the reference
        u = U[i]  # (7, nt, ...): value, x, y, xx, xy, yx, yy -- views, no copies
        return (DiscreteField(value=u[0], grad=u[1:3], hess=u[3:7].reshape((2, 2) + u.shape[1:])),)

    def _all_basis(self, x, tind):
        """Every basis function and derivative at the points x (2, nt, ...): shape (nbasis, 7, nt, ...)."""
        xi, eta, s = self._local(x, tind)
        C = np.ascontiguousarray(self._coef[tind].transpose(0, 2, 1))  # (nt, nbasis, N)
        nt = C.shape[0]
        rest = x.shape[2:]
        U = np.empty((C.shape[1], 7, nt) + rest)
        slots = {0: (0,), 1: (1,), 2: (2,), 3: (3,), 4: (4, 5), 5: (6,)}
        for k, (a, b) in enumerate(self._derivs):
            P = self._monomials(xi, eta, s, a, b).reshape(len(self._mono), nt, -1).transpose(1, 0, 2)
            R = np.matmul(C, P).transpose(1, 0, 2).reshape((C.shape[1], nt) + rest)  # batched over elements
            for slot in slots[k]:
                U[:, slot] = R
        return U

    def evaluate(self, mesh, x, cells):
        """Values and gradients of all local basis functions at global points.

        Parameters
        ----------
        mesh : skfem.MeshTri
        x : ndarray, shape (2, npoints)
        cells : ndarray of int, shape (npoints,)
            The element used for each point (extrapolated if outside it).

        Returns
        -------
        value, dx, dy : ndarray, shape (npoints, nlocal)
        """
        if self._coef is None:
            self._init_coef(mesh)
        xi, eta, s = self._local(x[:, :, None], cells)
        C = self._coef[cells]
        out = [np.einsum("tni,nt->ti", C, self._monomials(xi, eta, s, a, b)[..., 0])
               for a, b in self._derivs[:3]]
        return out[0], out[1], out[2]

    def _dof_rows(self, p, t, normals):
        raise NotImplementedError

    def _vertex(self, p, t, k, a, b):
        c = self._centre
        s = self._scale
        v = p[:, t[k]]
        return self._monomials((v[0] - c[0]) / s, (v[1] - c[1]) / s, s, a, b).T  # (nt, N)

    def _normal_derivative(self, p, t, normals, e):
        c = self._centre
        s = self._scale
        i, j = EDGES[e]
        m = 0.5 * (p[:, t[i]] + p[:, t[j]])
        xi, eta = (m[0] - c[0]) / s, (m[1] - c[1]) / s
        n = normals[:, e]
        return (self._monomials(xi, eta, s, 1, 0) * n[0] + self._monomials(xi, eta, s, 0, 1) * n[1]).T


class Morley(_LocalGlobal, ElementTriMorley):
    """Morley element (P2; DOFs ``u`` at vertices, ``u_n`` at facet midpoints).

    Example
    -------
    >>> from skfem import MeshTri, Basis
    >>> int(Basis(MeshTri(), Morley()).N)
    9
    """

    def _dof_rows(self, p, t, normals):
        rows = [self._vertex(p, t, k, 0, 0) for k in range(3)]
        rows += [self._normal_derivative(p, t, normals, e) for e in range(3)]
        return rows


class Argyris(_LocalGlobal, ElementTriArgyris):
    """Argyris element (P5; ``u, u_x, u_y, u_xx, u_xy, u_yy`` at vertices, ``u_n`` at midpoints).

    Example
    -------
    >>> from skfem import MeshTri, Basis
    >>> int(Basis(MeshTri(), Argyris()).N)
    29
    """

    def _dof_rows(self, p, t, normals):
        rows = []
        for k in range(3):
            rows += [self._vertex(p, t, k, a, b) for a, b in self._derivs]
        rows += [self._normal_derivative(p, t, normals, e) for e in range(3)]
        return rows


def make_element(name: str):
    """A fresh element instance (each mesh needs its own: it caches per-element data).

    Parameters
    ----------
    name : str
        ``"morley"`` or ``"argyris"``.

    Returns
    -------
    Morley or Argyris

    Example
    -------
    >>> type(make_element("morley")).__name__
    'Morley'
    """
    return {"morley": Morley, "argyris": Argyris}[name]()
