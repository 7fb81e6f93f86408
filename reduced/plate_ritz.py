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
  ``w, w_x, w_y`` the joint acts on (docs/physics.md), computed in a rich product space of
  ``RICH`` products (which contains the kept ones), made orthogonal to the kept products
  and orthonormalised (mass = identity: plain Gram-Schmidt, done twice).  They carry the
  local flexibility under the foot that a global modal basis reaches only with many
  functions.  Rigid-body products (free plates) are removed from the loads first
  (inertia relief), so the shapes are defined for every edge combination.

Example
-------
>>> from diskxval import load_case
>>> from reduced.plate_ritz import build_legendre_plate
>>> case = load_case("paper")
>>> pb = build_legendre_plate(case.baseplate, 20, case.joint)
>>> pb.size, pb.M.shape
(20, (20, 20))
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.linalg import cho_factor, cho_solve
from scipy.special import gammaln

from .polynomials import gauss_legendre, jacobi_with_derivatives

_ORDER = {"F": 0, "S": 1, "C": 2}   #: derivatives that vanish at an edge (w; w and w_n)
RICH = 900                           #: products of the space the static corrections are solved in
N_STATIC = 3                         #: static correction shapes (foot loads on w, w_x, w_y)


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


@lru_cache(maxsize=32)
def _one_d(left: str, right: str, count: int, L: float):
    """1-D integrals over [0, L]: ``int X X``, ``int X' X'``, ``int X'' X''``, ``int X'' X`` (Gauss, exact)."""
    s, w = gauss_legendre(0.0, 1.0, count + 6)   # integrands are polynomials of degree <= 2 count + 6
    V = [legendre_functions(left, right, count, s, o) for o in range(3)]
    A0 = (V[0] * w) @ V[0].T * L
    A1 = (V[1] * w) @ V[1].T / L
    A2 = (V[2] * w) @ V[2].T / L**3
    A20 = (V[2] * w) @ V[0].T / L
    return A0, A1, A2, A20


def _ranked_pairs(Ax, Ay, D, nu, rho_h, count):
    """The ``count`` products of lowest single-product Rayleigh quotient, ties by (i, j)."""
    nx, ny = Ax[0].shape[0], Ay[0].shape[0]
    ii, jj = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    d = [np.diag(A) for A in (Ax + Ay)]
    kdiag = D * (d[2][:, None] * d[4][None] + d[0][:, None] * d[6][None] + 2 * nu * d[3][:, None] * d[7][None]
                 + 2 * (1 - nu) * d[1][:, None] * d[5][None])
    est = np.sqrt(np.clip(kdiag / (rho_h * d[0][:, None] * d[4][None]), 0, None))
    order = np.lexsort((jj.ravel(), ii.ravel(), np.round(est.ravel() / est.max(), 12)))[:count]
    return np.array([ii.ravel()[k] for k in order]), np.array([jj.ravel()[k] for k in order])


def _product_matrices(Ax, Ay, pi, pj, D, nu, rho_h):
    """``M_B`` (eq. 9) and ``K_B`` (eq. 2) of the products ``X_pi Y_pj`` from the 1-D integrals."""
    sx = lambda A: A[np.ix_(pi, pi)]
    sy = lambda A: A[np.ix_(pj, pj)]
    M = rho_h * sx(Ax[0]) * sy(Ay[0])
    K = D * (sx(Ax[2]) * sy(Ay[0]) + sx(Ax[0]) * sy(Ay[2])
             + nu * (sx(Ax[3]) * sy(Ay[3]).T + sx(Ax[3]).T * sy(Ay[3]))
             + 2 * (1 - nu) * sx(Ax[1]) * sy(Ay[1]))
    return 0.5 * (M + M.T), 0.5 * (K + K.T)


@dataclass
class LegendrePlateBasis:
    """``P - 3`` Legendre products and 3 static foot corrections, as rich-space coefficients ``T``."""
    plate: object
    nx: int                 #: 1-D functions in x of the rich space
    ny: int
    pi: np.ndarray          #: rich products (x index, y index)
    pj: np.ndarray
    T: np.ndarray           #: (RICH, size) coefficients of the kept functions in the rich products
    names: list
    M: np.ndarray
    K: np.ndarray

    @property
    def size(self) -> int:
        """Number of plate functions (DOFs)."""
        return self.T.shape[1]

    def _factors(self, x, y, dx, dy):
        p, e = self.plate, self.plate.edges
        X = legendre_functions(e[0], e[2], self.nx, np.asarray(x, float).ravel() / p.La, dx) / p.La**dx
        Y = legendre_functions(e[1], e[3], self.ny, np.asarray(y, float).ravel() / p.Lb, dy) / p.Lb**dy
        return X, Y

    def evaluate(self, x, y, dx: int = 0, dy: int = 0) -> np.ndarray:
        """``d^(dx+dy) w / dx^dx dy^dy`` of every plate function at points, shape (npoints, size)."""
        X, Y = self._factors(x, y, dx, dy)
        return (X[self.pi].T * Y[self.pj].T) @ self.T

    def patch_average(self, xc: float, yc: float, side: float, npts: int = 16) -> np.ndarray:
        """Averages of ``w, w_x, w_y`` over the foot square (side 0: point values), shape (3, size)."""
        return _patch_rows(self, xc, yc, side, npts) @ self.T


def _patch_rows(basis, xc, yc, side, npts):
    """Foot averages of ``w, w_x, w_y`` of every rich product, shape (3, RICH) (separable 1-D Gauss)."""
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


def build_legendre_plate(plate, count: int, joint, rich: int = RICH) -> LegendrePlateBasis:
    """Kept Legendre products plus static foot corrections, with ``M_B``, ``K_B``.

    Parameters
    ----------
    plate : diskxval.case.Baseplate
    count : int
        Plate DOFs (``case.reduced.plate_modes``); ``count - 3`` products and 3 static shapes
        (all products when ``count <= 3``).
    joint : diskxval.case.Joint
        Foot position and size (the static loads).
    rich : int
        Products of the space the static shapes are solved in (must exceed ``count``).

    Returns
    -------
    LegendrePlateBasis
    """
    e = plate.edges
    D, nu, rho_h = plate.D, plate.nu, plate.rho * plate.h
    nstat = N_STATIC if count > N_STATIC else 0
    rich = max(rich, 4 * count)
    n1 = int(np.ceil(np.sqrt(rich))) * 2 + 4   # 1-D functions: the ranked set never reaches the last one
    while True:
        Ax = _one_d(e[0], e[2], n1, plate.La)
        Ay = _one_d(e[1], e[3], n1, plate.Lb)
        pi, pj = _ranked_pairs(Ax, Ay, D, nu, rho_h, rich)
        if max(pi.max(), pj.max()) < n1 - 1:
            break
        n1 += 8
    nx, ny = int(pi.max()) + 1, int(pj.max()) + 1
    Mr, Kr = _product_matrices(Ax, Ay, pi, pj, D, nu, rho_h)
    nkeep = count - nstat
    T = np.zeros((rich, count))
    T[np.arange(nkeep), np.arange(nkeep)] = 1.0
    names = [f"L{i + 1},{j + 1}" for i, j in zip(pi[:nkeep], pj[:nkeep])]
    basis = LegendrePlateBasis(plate, nx, ny, pi, pj, T, names, None, None)
    if nstat:
        loads = _patch_rows(basis, joint.xi, joint.zeta, joint.foot, 16).T   # (rich, 3)
        T[:, nkeep:] = _static_shapes(Kr, Mr, loads, nkeep)
        names += ["static w", "static w_x", "static w_y"]
    M = T.T @ Mr @ T
    K = T.T @ Kr @ T
    basis.M, basis.K = 0.5 * (M + M.T), 0.5 * (K + K.T)
    return basis


def _static_shapes(Kr, Mr, loads, nkeep):
    """Static deflections ``K u = f`` under the foot loads, orthogonal to the first ``nkeep`` products.

    Rigid-body products (zero strain energy: affine ones of free plates) are taken out of the
    loads and of the solve (inertia relief), so ``K`` restricted to the rest is positive definite.
    The shapes are then M-orthogonalised against the kept products (``M`` is diagonal: zero their
    coefficients) and orthonormalised among themselves (Gram-Schmidt twice).
    """
    kd = np.diag(Kr)
    elastic = kd > 1e-12 * kd.max()
    U = np.zeros_like(loads)
    fac = cho_factor(Kr[np.ix_(elastic, elastic)])
    U[elastic] = cho_solve(fac, loads[elastic])
    U[:nkeep] = 0.0
    m = np.diag(Mr)
    out = np.zeros_like(U)
    for k in range(U.shape[1]):
        v = U[:, k] / np.sqrt(m @ U[:, k] ** 2)
        for _ in range(2):
            v = v - out[:, :k] @ (out[:, :k].T @ (m * v))
        out[:, k] = v / np.sqrt(m @ v**2)
    return out * np.sqrt(m[0])   # same mass as a kept product: M_B = rho h La Lb I
