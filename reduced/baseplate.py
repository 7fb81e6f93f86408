"""Baseplate assumed modes for any per-edge support (paper eqs. 2, 3, 9, 17-18).

``w_B(x, y) = sum_p B_p(t) X_i(p)(x/La) Y_j(p)(y/Lb)`` with ``X`` the beam functions of
the supports at ``x = 0`` / ``x = La`` (``edges[0]``, ``edges[2]``) and ``Y`` those at
``y = 0`` / ``y = Lb`` (``edges[1]``, ``edges[3]``).  For ``SSSS`` these are the
paper's sines (eq. 17) and the Ritz matrices are diagonal, so the closed form is
reproduced exactly.  For other supports the products are admissible (they satisfy
the geometric and, for the 1-D factors, natural conditions) and converge as
``plate_modes`` grows.

Order (deterministic): all candidate products are ranked by their Rayleigh
quotient (estimated frequency) in the plate energy (eq. 2), ties by ``(i, j)``;
the lowest ``case.reduced.plate_modes`` are kept.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from .beam_functions import beam_functions, composite_rule
from .cache import LRU, frozen, memo

BEAM_PLATES = LRU("beam plates", 64)   #: (La, Lb, nu, edges, count) -> unit-D, unit-rho h basis


@dataclass
class PlateBasis:
    """The kept products ``X_i(x) Y_j(y)`` and their Ritz matrices."""
    plate: object
    fx: tuple
    fy: tuple
    pairs: list           #: (i, j) indices into fx, fy, in DOF order
    M: np.ndarray
    K: np.ndarray
    evaluations: dict = field(default_factory=dict, repr=False, compare=False)  #: shared by scaled copies

    @property
    def size(self) -> int:
        """Number of kept plate functions."""
        return len(self.pairs)

    def evaluate_on(self, x, y) -> np.ndarray:
        """:meth:`evaluate` (``w`` only) remembered per point set, read-only (the labels' grid of every point)."""
        x, y = (np.ascontiguousarray(v, float).ravel() for v in (x, y))
        return memo(self.evaluations, (x.tobytes(), y.tobytes()), lambda: self.evaluate(x, y))

    @property
    def names(self) -> list:
        """DOF names ``B{i},{j}`` (1-based beam-function indices along x, y)."""
        return [f"B{i + 1},{j + 1}" for i, j in self.pairs]

    def evaluate(self, x, y, dx: int = 0, dy: int = 0) -> np.ndarray:
        """``d^(dx+dy) w / dx^dx dy^dy`` of every kept function at points, shape (npoints, size)."""
        p = self.plate
        x = np.asarray(x, float).ravel() / p.La
        y = np.asarray(y, float).ravel() / p.Lb
        ii = sorted({i for i, _ in self.pairs})
        jj = sorted({j for _, j in self.pairs})
        X = {i: self.fx[i](x, dx) / p.La**dx for i in ii}
        Y = {j: self.fy[j](y, dy) / p.Lb**dy for j in jj}
        return np.column_stack([X[i] * Y[j] for i, j in self.pairs]) if self.pairs else np.zeros((x.size, 0))

    def patch_average(self, xc: float, yc: float, side: float, npts: int = 16) -> np.ndarray:
        """Average of ``w, w_x, w_y`` over the square of side ``side`` centred at ``(xc, yc)``.

        ``side = 0`` is the point value.  The products separate, so the 2-D average is
        a product of 1-D Gauss averages (exact to ~1e-15 on a patch much shorter than a half-wave).

        Returns
        -------
        ndarray, shape (3, size)
            Rows ``w, dw/dx, dw/dy`` (read-only: remembered for the plate's scaled copies).
        """
        return memo(self.evaluations, ("patch", xc, yc, side, npts), lambda: self._patch_average(xc, yc, side, npts))

    def _patch_average(self, xc, yc, side, npts):
        p = self.plate
        if side > 0:
            t, w = np.polynomial.legendre.leggauss(npts)
            xs, ys, wt = xc + 0.5 * side * t, yc + 0.5 * side * t, 0.5 * w
        else:
            xs, ys, wt = np.array([xc]), np.array([yc]), np.array([1.0])
        out = np.zeros((3, self.size))
        for col, (i, j) in enumerate(self.pairs):
            X0 = wt @ self.fx[i](xs / p.La)
            X1 = wt @ self.fx[i](xs / p.La, 1) / p.La
            Y0 = wt @ self.fy[j](ys / p.Lb)
            Y1 = wt @ self.fy[j](ys / p.Lb, 1) / p.Lb
            out[:, col] = (X0 * Y0, X1 * Y0, X0 * Y1)
        return out


def _one_d(fns, L: float, lam_max: float):
    """1-D integrals over [0, L]: ``A0 = int X X``, ``A1 = int X' X'``, ``A2 = int X'' X''``, ``A20 = int X'' X``."""
    s, w = composite_rule(lam_max)
    V = [np.vstack([f(s, o) for f in fns]) for o in range(3)]
    A0 = (V[0] * w) @ V[0].T * L
    A1 = (V[1] * w) @ V[1].T / L
    A2 = (V[2] * w) @ V[2].T / L**3
    A20 = (V[2] * w) @ V[0].T / L
    return A0, A1, A2, A20


def rank_products(Ax, Ay, D, nu, rho_h, count):
    """The ``count`` products of lowest single-product Rayleigh quotient, ties by (i, j).

    ``Ax``, ``Ay``: each direction's 1-D integrals ``(A0, A1, A2, A20)`` = ``(int XX, int X'X',
    int X''X'', int X''X)``, scaled to the side length -- what both plate bases provide.
    Returns the index arrays ``(i, j)`` of the kept products ``X_i(x) Y_j(y)``.
    """
    nx, ny = Ax[0].shape[0], Ay[0].shape[0]
    ii, jj = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    d = [np.diag(A) for A in (Ax + Ay)]
    kdiag = D * (d[2][:, None] * d[4][None] + d[0][:, None] * d[6][None] + 2 * nu * d[3][:, None] * d[7][None]
                 + 2 * (1 - nu) * d[1][:, None] * d[5][None])
    est = np.sqrt(np.clip(kdiag / (rho_h * d[0][:, None] * d[4][None]), 0, None))
    order = np.lexsort((jj.ravel(), ii.ravel(), np.round(est.ravel() / est.max(), 12)))[:count]
    return np.array([ii.ravel()[k] for k in order]), np.array([jj.ravel()[k] for k in order])


def product_matrices(Ax, Ay, pi, pj, D, nu, rho_h):
    """``M_B`` (eq. 9) and ``K_B`` (eq. 2) of the products ``X_pi Y_pj`` from the 1-D integrals."""
    sx = lambda A: A[np.ix_(pi, pi)]
    sy = lambda A: A[np.ix_(pj, pj)]
    M = rho_h * sx(Ax[0]) * sy(Ay[0])
    K = D * (sx(Ax[2]) * sy(Ay[0]) + sx(Ax[0]) * sy(Ay[2])
             + nu * (sx(Ax[3]) * sy(Ay[3]).T + sx(Ax[3]).T * sy(Ay[3]))
             + 2 * (1 - nu) * sx(Ax[1]) * sy(Ay[1]))
    return 0.5 * (M + M.T), 0.5 * (K + K.T)


def build_beam_plate(plate, count: int) -> PlateBasis:
    """Choose ``count`` beam-function products and assemble ``M_B`` (eq. 9) and ``K_B`` (eq. 2).

    The choice does not depend on ``E``, ``h``, ``rho`` (Rayleigh quotients are compared), so it
    is made once per sides, ``nu``, edges and count with ``D = rho h = 1`` (:data:`BEAM_PLATES`);
    ``M_B = rho h M_1``, ``K_B = D K_1``.

    Parameters
    ----------
    plate : diskxval.case.Baseplate
    count : int
        ``case.reduced.plate_modes``.

    Returns
    -------
    PlateBasis
    """
    key = (plate.La, plate.Lb, plate.nu, plate.edges, int(count))
    unit = BEAM_PLATES.get(key, lambda: _unit_beam_plate(plate, count))
    return replace(unit, plate=plate, M=plate.rho * plate.h * unit.M, K=plate.D * unit.K)


def _unit_beam_plate(plate, count: int) -> PlateBasis:
    """:func:`build_beam_plate` with ``D = rho h = 1`` (arrays read-only: shared by every scaled copy)."""
    e = plate.edges
    # enough 1-D functions that the kept products never reach the last index in either direction
    nfun = int(np.ceil(np.sqrt(count))) * 2 + 4
    while True:
        fx = beam_functions(e[0], e[2], nfun)
        fy = beam_functions(e[1], e[3], nfun)
        lam_max = max(fx[-1].lam, fy[-1].lam)
        Ax = _one_d(fx, plate.La, lam_max)
        Ay = _one_d(fy, plate.Lb, lam_max)
        D, nu, rho_h = 1.0, plate.nu, 1.0
        pi, pj = rank_products(Ax, Ay, D, nu, rho_h, count)
        if max(pi.max(), pj.max()) < nfun - 1:
            break
        nfun += 4
    M, K = frozen(*product_matrices(Ax, Ay, pi, pj, D, nu, rho_h))
    return PlateBasis(plate, fx, fy, [(int(i), int(j)) for i, j in zip(pi, pj)], M, K)
