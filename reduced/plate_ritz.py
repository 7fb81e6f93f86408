"""Legendre-polynomial Ritz basis of the baseplate with static foot corrections (issue 14).

1-D factors.  On ``s = x/L in [0, 1]``, ``t = 2 s - 1``, each edge's essential
conditions are built in by a factor vanishing to the edge's order
(``F``: 0, ``S``: 1 -- w = 0, ``C``: 2 -- w = w_n = 0)::

    X_k(s) = c_k (1 - t)^a (1 + t)^b P_k^(2a, 2b)(t),   k = 0, 1, ...

(``b`` for the support at ``s = 0``, ``a`` at ``s = 1``).  The Jacobi weight
``(1 - t)^2a (1 + t)^2b`` is exactly the square of the factor, so the ``X_k`` are
*orthonormal* (``int_0^1 X_i X_j ds = delta_ij``, ``c_k`` from the closed-form
Jacobi norm): no monomials, no Gram-Schmidt, the 2-D mass matrix of the products is
the identity times ``rho h La Lb``.  Together they span every polynomial that meets the
edge conditions (complete in the admissible space), so the Ritz frequencies converge
from above, exponentially for the plate's analytic modes.  Integrals use Gauss-Legendre
rules with enough points to be exact for the polynomial integrands.

2-D basis of ``plate_modes = P`` functions:

* the ``P - 3`` products ``X_i(x) Y_j(y)`` of lowest Rayleigh quotient (the same ranking
  as the beam-function basis, :mod:`reduced.baseplate`), and
* three *static correction* (attachment) shapes: the plate's static deflection under the
  generalised loads of the foot patch, i.e. the loads conjugate to the foot averages
  ``w, w_x, w_y`` the joint acts on (docs/physics.md).  They carry the local flexibility
  under the foot that a global modal basis reaches only with hundreds of functions.

The patch loads are a pressure and line forces on the patch edges, so the static shapes have
kinks (jumps of the third derivative) along those lines, which global polynomials resolve only
algebraically.  They are therefore solved in a *rich* space: products of 1-D functions that
add, to the polynomials, a C1 piecewise space of degree ``PIECE_DEGREE`` with knots at the
patch edges (:mod:`reduced.c1_space`; its part orthogonal to the polynomials is orthonormalised
from the eigen-decomposition of its residual Gram matrix, so the rich mass matrix is the
identity).  The shapes are then made M-orthogonal to the kept products and to each other
(Gram-Schmidt, twice), so ``M_B`` is ``rho h La Lb`` times the identity to round-off.
Rigid-body products (free plates) are removed from the loads first (inertia relief), so the
shapes exist for every edge combination.  ``plate_modes <= 3``: products only.

Cost (issue 11).  The rich space is the complete tensor product of the two 1-D rich families (at most
29 x 29 products, under ``RICH``), so its stiffness is a sum of Kronecker products and ``M v``, ``K v``
over kept + rich products are separable operators (:mod:`reduced.products`): the dense product
matrices are never formed.  The basis does not depend on ``E``, ``h``, ``rho``; it is built once per
geometry, edges, count and foot with ``D = rho h = 1`` and scaled (:data:`PLATES`, :mod:`reduced.cache`).

Example
-------
>>> from diskxval import load_case
>>> from diskxval.reduced.plate_ritz import build_legendre_plate
>>> case = load_case("paper")
>>> pb = build_legendre_plate(case.baseplate, 20, case.joint)
>>> pb.size, pb.M.shape
(20, (20, 20))
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import lru_cache

import numpy as np
from scipy.linalg import cho_factor, cho_solve
from scipy.special import gammaln

from diskxval.threads import single_threaded_blas

from .baseplate import product_matrices, rank_products
from .c1_space import C1Space
from .cache import LRU, frozen, memo
from .polynomials import gauss_legendre, jacobi_with_derivatives
from .products import SeparableProducts, kron_stiffness

_ORDER = {"F": 0, "S": 1, "C": 2}   #: derivatives that vanish at an edge (w; w and w_n)
RICH = 3600                          #: most products of the space the static corrections are solved in
PIECE_DEGREE = 10                    #: polynomial degree per element of that space's C1 1-D functions
N_STATIC = 3                         #: static correction shapes (foot loads on w, w_x, w_y)
FAMILIES = LRU("plate 1-D families", 128)   #: (left, right, n, knots) -> Family1D with its unit-length integrals
PLATES = LRU("legendre plates", 64)        #: geometry, edges, count, foot -> unit-D, unit-rho h basis


@lru_cache(maxsize=None)
def _factor(left: str, right: str):
    """``g(t) = (1 - t)^a (1 + t)^b`` and its first two ``t``-derivatives as polynomials."""
    P = np.polynomial.Polynomial
    g = P([1.0, -1.0]) ** _ORDER[right] * P([1.0, 1.0]) ** _ORDER[left]
    return g, g.deriv(1), g.deriv(2)


def _norms(count: int, al: float, be: float) -> np.ndarray:
    """``c_k`` with ``int_0^1 X_k^2 ds = 1``: Jacobi norm ``h_k`` of weight ``(1-t)^al (1+t)^be``, ds = dt/2."""
    k = np.arange(count, dtype=float)
    logh = ((al + be + 1) * np.log(2.0) - np.log(2 * k + al + be + 1) + gammaln(k + al + 1) + gammaln(k + be + 1)
            - gammaln(k + al + be + 1) - gammaln(k + 1))
    return np.sqrt(2.0 / np.exp(logh))


def legendre_functions(left: str, right: str, count: int, s, order: int = 0) -> np.ndarray:
    """``d^order X_k / ds^order`` (``order`` 0, 1 or 2) of the first ``count`` functions at ``s``.

    Parameters
    ----------
    left, right : str
        Supports ``"S"``, ``"C"`` or ``"F"`` at ``s = 0`` and ``s = 1``.
    count : int
    s : array_like
        Points in ``[0, 1]``.
    order : int

    Returns
    -------
    ndarray, shape (count, len(s))

    Example
    -------
    >>> import numpy as np
    >>> X = legendre_functions("C", "F", 4, np.array([0.0, 1.0]), 1)
    >>> bool(np.allclose(X[:, 0], 0.0))          # clamped at s = 0: X' = 0
    True
    """
    s = np.asarray(s, float).ravel()
    t = 2.0 * s - 1.0
    al, be = 2 * _ORDER[right], 2 * _ORDER[left]
    p, dp, d2p = jacobi_with_derivatives(count - 1, al, be, t)
    g, g1, g2 = (f(t) for f in _factor(left, right))
    if order == 0:
        out = g * p
    elif order == 1:
        out = 2.0 * (g1 * p + g * dp)
    elif order == 2:
        out = 4.0 * (g2 * p + 2 * g1 * dp + g * d2p)
    else:
        raise ValueError(f"order = {order}: expected 0, 1 or 2")
    return _norms(count, al, be)[:, None] * out


class Family1D:
    """1-D functions on ``[0, 1]``: the global Legendre ``X_0 .. X_{n-1}``, then ``Z_1 .. Z_m``.

    ``Z`` is an orthonormal basis of the part of a C1 piecewise space (:class:`reduced.c1_space.C1Space`,
    knots at the foot edges) that polynomials miss: ``Z = E^T (P - C X)``, ``P`` the piecewise
    functions, ``C`` their projections on the ``q`` polynomials the two spaces share
    (``X_0 .. X_{q-1}``, ``q = degree + 1 -`` number of end conditions), done twice.  The ``m``
    directions are the largest eigenvectors of the residual Gram matrix; the other ``q`` vanish to
    round-off (checked).  ``rich`` indexes the orthonormal set ``X_0 .. X_{q-1}, Z`` (the space the
    static shapes are solved in); ``X_q .. X_{n-1}`` serve the kept products only.
    """

    def __init__(self, left, right, n, pieces=None):
        self.left, self.right, self.n = left, right, n
        self.space, self.E, self.C = pieces, None, None
        if pieces is None:
            self.size, self.rich = n, np.arange(n)
            return
        q = pieces.degree + 1 - _ORDER[left] - _ORDER[right]
        if n < q:
            raise ValueError(f"n = {n}: the global functions must hold the C1 space's {q} polynomials")
        s, w = pieces.rule(pieces.degree + 2)   # exact for products of the piecewise functions
        X = legendre_functions(left, right, q, s)
        P = pieces(s)
        C = (P * w) @ X.T
        R = P - C @ X
        C2 = (R * w) @ X.T
        R -= C2 @ X
        C += C2
        lam, V = np.linalg.eigh((R * w) @ R.T)
        m = pieces.size - q
        if m <= 0 or lam[-m] <= 1e8 * max(abs(lam[:-m]).max(), 1e-300):
            raise ValueError(f"C1 space: no clean complement (m = {m}, eigenvalue {lam[-m]:.3g} "
                             f"vs round-off {abs(lam[:-m]).max():.3g})")
        self.E, self.C, self.q = V[:, -m:] / np.sqrt(lam[-m:]), C, q
        self.size = n + m
        self.rich = np.concatenate([np.arange(q), n + np.arange(m)])

    def __call__(self, s, order: int = 0) -> np.ndarray:
        """``d^order/ds^order`` of every function at ``s``, shape (size, len(s))."""
        X = legendre_functions(self.left, self.right, self.n, s, order)
        if self.space is None:
            return X
        Z = self.E.T @ (self.space(s, order) - self.C @ X[:self.q])
        return np.vstack([X, Z])

    def matrices(self, L: float):
        """``int F F``, ``int F' F'``, ``int F'' F''``, ``int F'' F`` over ``[0, L]`` (exact Gauss).

        The integrals over ``s in [0, 1]`` are computed once per family; over ``[0, L]`` they are
        exactly those times ``L``, ``1/L``, ``1/L^3``, ``1/L`` (``ds = dx / L``, ``d/dx = d/ds / L``).
        """
        if getattr(self, "_unit", None) is None:
            deg = self.n + 3
            if self.space is None:
                s, w = gauss_legendre(0.0, 1.0, deg + 2)
            else:
                s, w = self.space.rule(max(self.space.degree, deg) + 2)
            V = [self(s, o) for o in range(3)]
            self._unit = frozen((V[0] * w) @ V[0].T, (V[1] * w) @ V[1].T, (V[2] * w) @ V[2].T,
                                (V[2] * w) @ V[0].T)
        U0, U1, U2, U20 = self._unit
        A = [U0 * L, U1 / L, U2 / L**3, U20 / L]
        return tuple(0.5 * (a + a.T) if k < 3 else a for k, a in enumerate(A))


def family(left: str, right: str, n: int, knots=None) -> Family1D:
    """The (cached) :class:`Family1D` of ``n`` Legendre functions, enriched on ``knots`` if given.

    Keyed on exactly what it depends on: the supports, ``n``, the knots in ``s = x / L`` and the
    C1 space's degree ``PIECE_DEGREE``.

    Example
    -------
    >>> family("C", "F", 6) is family("C", "F", 6)
    True
    """
    key = (left, right, int(n), None if knots is None else (tuple(float(k) for k in knots), PIECE_DEGREE))
    return FAMILIES.get(key, lambda: Family1D(left, right, int(n), None if knots is None
                                              else C1Space(knots, PIECE_DEGREE, left, right)))


@dataclass
class LegendrePlateBasis:
    """``P - 3`` Legendre products and 3 static foot corrections, as rich-space coefficients ``T``."""
    plate: object
    fx: Family1D            #: 1-D functions in x of the rich space
    fy: Family1D
    pi: np.ndarray          #: rich products (x index, y index)
    pj: np.ndarray
    T: np.ndarray           #: (rich, size) coefficients of the plate functions in the rich products
    names: list
    M: np.ndarray = None
    K: np.ndarray = None
    evaluations: dict = field(default_factory=dict, repr=False, compare=False)  #: shared by scaled copies

    @property
    def size(self) -> int:
        """Number of plate functions (DOFs)."""
        return self.T.shape[1]

    def evaluate_on(self, x, y) -> np.ndarray:
        """:meth:`evaluate` (``w`` only) remembered per point set, read-only (the labels' grid of every point)."""
        x, y = (np.ascontiguousarray(v, float).ravel() for v in (x, y))
        return memo(self.evaluations, (x.tobytes(), y.tobytes()), lambda: self.evaluate(x, y))

    def _factors(self, x, y, dx, dy):
        p = self.plate
        # evaluated once per distinct coordinate: a tensor grid of n^2 points has n of each
        ux, ix = np.unique(np.asarray(x, float).ravel(), return_inverse=True)
        uy, iy = np.unique(np.asarray(y, float).ravel(), return_inverse=True)
        X = self.fx(ux / p.La, dx)[:, ix] / p.La**dx
        Y = self.fy(uy / p.Lb, dy)[:, iy] / p.Lb**dy
        return X, Y

    def evaluate(self, x, y, dx: int = 0, dy: int = 0) -> np.ndarray:
        """``d^(dx+dy) w / dx^dx dy^dy`` of every plate function at points, shape (npoints, size).

        Points on a tensor grid (few distinct ``x`` and ``y``): each function's coefficient matrix ``C``
        on the ``(i, j)`` products gives ``X^T C Y`` on the grid, then the points are picked.
        """
        p = self.plate
        ux, ix = np.unique(np.asarray(x, float).ravel(), return_inverse=True)
        uy, iy = np.unique(np.asarray(y, float).ravel(), return_inverse=True)
        X = self.fx(ux / p.La, dx) / p.La**dx
        Y = self.fy(uy / p.Lb, dy) / p.Lb**dy
        if ux.size * uy.size > 4 * ix.size:           # scattered points: the products themselves
            return (X[self.pi][:, ix].T * Y[self.pj][:, iy].T) @ self.T
        C = np.zeros((X.shape[0] * Y.shape[0], self.size))
        np.add.at(C, self.pi * Y.shape[0] + self.pj, self.T)   # a product listed twice adds
        C = C.reshape(X.shape[0], Y.shape[0], -1)
        G = np.tensordot(np.tensordot(X, C, axes=(0, 0)), Y, axes=(1, 0))   # (x grid, size, y grid)
        return G[ix, :, iy]

    def patch_average(self, xc: float, yc: float, side: float, npts: int = 16) -> np.ndarray:
        """Averages of ``w, w_x, w_y`` over the foot square (side 0: point values), shape (3, size), read-only."""
        return memo(self.evaluations, ("patch", xc, yc, side, npts),
                    lambda: _patch_rows(self, xc, yc, side, npts) @ self.T)


def _patch_rows(basis, xc, yc, side, npts):
    """Foot averages of ``w, w_x, w_y`` of every rich product, shape (3, rich) (separable 1-D Gauss)."""
    if side > 0:
        xs, wt = gauss_legendre(xc - 0.5 * side, xc + 0.5 * side, npts)
        ys = yc - xc + xs
        wt = wt / side
    else:
        xs, ys, wt = np.array([xc]), np.array([yc]), np.array([1.0])
    X0, Y0 = (wt @ f.T for f in basis._factors(xs, ys, 0, 0))
    X1, Y1 = (wt @ f.T for f in basis._factors(xs, ys, 1, 1))
    pi, pj = basis.pi, basis.pj
    return np.vstack([X0[pi] * Y0[pj], X1[pi] * Y0[pj], X0[pi] * Y1[pj]])


def _knots(centre: float, side: float, L: float) -> np.ndarray:
    """Knots ``0, foot edges (or the foot point), 1`` in ``s = x / L``, closer than 1e-6 merged."""
    inner = [(centre - 0.5 * side) / L, (centre + 0.5 * side) / L] if side > 0 else [centre / L]
    out = [0.0]
    for k in inner:
        if 1e-6 < k < 1 - 1e-6 and k - out[-1] > 1e-6:
            out.append(k)
    return np.array(out + [1.0])


def build_legendre_plate(plate, count: int, joint, rich: int = RICH) -> LegendrePlateBasis:
    """Kept Legendre products plus static foot corrections, with ``M_B``, ``K_B``.

    The functions do not depend on ``E``, ``h`` or ``rho`` (the ranking compares Rayleigh
    quotients, the static shapes are normalised), so they are built once per geometry, edges,
    count and foot with ``D = rho h = 1`` (:data:`PLATES`), and ``M_B = rho h M_1``,
    ``K_B = D K_1`` (paper eqs. 9, 2) for this plate.

    Parameters
    ----------
    plate : diskxval.case.Baseplate
    count : int
        Plate DOFs (``case.reduced.plate_modes``); ``count - 3`` products and 3 static shapes
        (all products when ``count <= 3``).
    joint : diskxval.case.Joint
        Foot position and size (the static loads and the knots of the rich space).
    rich : int
        Products of the space the static shapes are solved in.

    Returns
    -------
    LegendrePlateBasis
    """
    key = (plate.La, plate.Lb, plate.nu, plate.edges, int(count), joint.xi, joint.zeta, joint.foot, int(rich),
           PIECE_DEGREE)
    unit = PLATES.get(key, lambda: _unit_plate(plate, count, joint, rich))
    return replace(unit, plate=plate, M=plate.rho * plate.h * unit.M, K=plate.D * unit.K)


def _unit_plate(plate, count, joint, rich) -> LegendrePlateBasis:
    """:func:`build_legendre_plate` with ``D = rho h = 1`` (arrays read-only: shared by every scaled copy)."""
    with single_threaded_blas():   # 625-size factorisations: threads cost more than they save (2-core machine)
        return _unit_plate_work(plate, count, joint, rich)


def _unit_plate_work(plate, count, joint, rich) -> LegendrePlateBasis:
    e = plate.edges
    D, nu, rho_h = 1.0, plate.nu, 1.0
    nstat = N_STATIC if count > N_STATIC else 0
    nkeep = count - nstat
    n1 = int(np.ceil(np.sqrt(count))) * 2 + 4   # 1-D functions: the ranked set never reaches the last one
    while True:
        gx, gy = family(e[0], e[2], n1), family(e[1], e[3], n1)
        Ax, Ay = gx.matrices(plate.La), gy.matrices(plate.Lb)
        ki, kj = rank_products(Ax, Ay, D, nu, rho_h, nkeep)
        if max(ki.max(), kj.max()) < n1 - 1:
            break
        n1 += 8
    if not nstat:
        pb = LegendrePlateBasis(plate, gx, gy, ki, kj, np.eye(nkeep), [f"L{i + 1},{j + 1}" for i, j in zip(ki, kj)])
        pb.M, pb.K = product_matrices(Ax, Ay, ki, kj, D, nu, rho_h)
        frozen(pb.pi, pb.pj, pb.T, pb.M, pb.K)
        return pb
    fx, fy = (family(left, right, max(int(kmax) + 1, PIECE_DEGREE + 1 - _ORDER[left] - _ORDER[right]),
                     _knots(centre, joint.foot, L))
              for left, right, centre, L, kmax in ((e[0], e[2], joint.xi, plate.La, ki.max()),
                                                   (e[1], e[3], joint.zeta, plate.Lb, kj.max())))
    Ax, Ay = fx.matrices(plate.La), fy.matrices(plate.Lb)
    nxr, nyr = fx.rich.size, fy.rich.size
    if rich >= nxr * nyr:                            # the whole tensor product (always, at the default RICH)
        ri, rj = np.divmod(np.arange(nxr * nyr), nyr)
    else:
        sub = lambda A, idx: tuple(a[np.ix_(idx, idx)] for a in A)
        ri, rj = rank_products(sub(Ax, fx.rich), sub(Ay, fy.rich), D, nu, rho_h, rich)
    Kr = kron_stiffness(Ax, Ay, fx.rich, fy.rich, nu)
    if ri.size < nxr * nyr:
        sel = ri * nyr + rj
        Kr = Kr[np.ix_(sel, sel)]
    pi = np.concatenate([ki, fx.rich[ri]])          # kept products, then the rich space's
    pj = np.concatenate([kj, fy.rich[rj]])
    ops = SeparableProducts(Ax, Ay, pi, pj, nu)
    T = np.zeros((pi.size, count))
    T[np.arange(nkeep), np.arange(nkeep)] = 1.0
    names = [f"L{i + 1},{j + 1}" for i, j in zip(ki, kj)] + ["static w", "static w_x", "static w_y"]
    basis = LegendrePlateBasis(plate, fx, fy, pi, pj, T, names)
    rows = _patch_rows(basis, joint.xi, joint.zeta, joint.foot, 16)   # (3, kept + rich)
    T[:, nkeep:] = _static_shapes(Kr, ops.mass, rows.T, nkeep)
    memo(basis.evaluations, ("patch", joint.xi, joint.zeta, joint.foot, 16), lambda: rows @ T)  # = patch_average
    M = T.T @ ops.mass(T)
    K = T.T @ ops.stiffness(T)
    basis.M, basis.K = 0.5 * (M + M.T), 0.5 * (K + K.T)
    frozen(pi, pj, T, basis.M, basis.K)
    return basis


def _static_shapes(Kr, mass, loads, nkeep):
    """Static deflections under the foot loads, solved in the rich space, orthogonal to the kept products.

    ``loads`` and ``mass`` (``v -> M v``) are over the kept products followed by the rich ones;
    ``Kr`` is the stiffness of the rich block, where ``K u = f`` is solved.  Rigid-body products (zero
    strain energy: the affine ones of free plates) are taken out of the loads and of the solve (inertia
    relief), so the rest of ``K`` is positive definite.  The shapes are then made M-orthogonal to the
    kept products (which are orthonormal: subtract their projections) and to each other (Gram-Schmidt,
    done twice), with the mass of one kept product.
    """
    kd = np.diag(Kr)
    elastic = np.flatnonzero(kd > 1e-12 * kd.max())
    U = np.zeros((nkeep + Kr.shape[0], loads.shape[1]))
    fac = cho_factor(Kr[np.ix_(elastic, elastic)])
    U[nkeep + elastic] = cho_solve(fac, loads[nkeep + elastic])
    e0 = np.zeros(U.shape[0])
    e0[0] = 1.0
    m0 = mass(e0)[0]
    out = np.zeros_like(U)
    for k in range(U.shape[1]):
        v = U[:, k] / np.sqrt(U[:, k] @ mass(U[:, k]) / m0)
        for _ in range(2):
            v[:nkeep] -= mass(v)[:nkeep] / m0                      # kept products: unit coefficients
            v = v - out[:, :k] @ (out[:, :k].T @ mass(v)) / m0
        out[:, k] = v / np.sqrt(v @ mass(v) / m0)
    return out
