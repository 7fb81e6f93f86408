"""Radial assumed functions ``R_{n,k}(r)`` of the disk (paper eqs. 19-20).

``w_D(r, theta) = sum_n sum_k [C_nk cos n theta + S_nk sin n theta] R_nk(r)``
with every ``R_nk`` clamped at the hub: ``R(a) = R'(a) = 0``.

* ``radial = 1`` -- the paper's comparison function (eq. 20)
  ``R_n = (r - a)^2 (c0 + c1 r + c2 r^2)``; ``c0, c1, c2`` from the two natural
  boundary conditions of the free rim for that ``n`` (zero radial moment, zero
  Kirchhoff effective shear) and the normalisation ``R_n(b) = 1``.
* ``radial = S > 1`` -- the admissible basis ``R_k = s_k u^2 P_k^(0,4)(t)``,
  ``u = (r - a)/(b - a)``, ``t = 2u - 1``, ``k = 0..S-1``: Jacobi polynomials
  orthogonal for the weight ``u^4`` of ``R^2`` (well conditioned, complete, so the
  Ritz frequencies converge from above to the exact plate solution).
"""
from __future__ import annotations

import numpy as np

from .polynomials import jacobi_with_derivatives


def paper_coefficients(disk, n: int) -> np.ndarray:
    """Coefficients ``(d0, d1, d2)`` of ``R_n = (rho - alpha)^2 (d0 + d1 rho + d2 rho^2)``, ``rho = r/b``.

    The paper's ``(c0, c1, c2)`` of eq. 20 are ``d_j / b^j`` (scaling ``r`` by
    ``b`` only conditions the 2x3 solve).

    Parameters
    ----------
    disk : diskxval.case.Disk
    n : int
        Nodal diameters.

    Returns
    -------
    ndarray, shape (3,)
        Normalised so that ``R_n(b) = 1``.
    """
    alpha, nu = disk.a / disk.b, disk.nu
    # derivatives of the three monomial-times-clamp functions at rho = 1 (rim)
    rows = []
    for j in range(3):
        p = np.polynomial.Polynomial([alpha**2, -2 * alpha, 1.0]) * np.polynomial.Polynomial.basis(j)
        rows.append([p(1.0), p.deriv(1)(1.0), p.deriv(2)(1.0), p.deriv(3)(1.0)])
    d = np.array(rows).T  # (derivative order, function)
    R, R1, R2, R3 = d
    n2 = n * n
    moment = R2 + nu * (R1 - n2 * R)                 # M_r ~ R'' + nu (R'/r - n^2 R/r^2) = 0 at r = b
    lap_r = R3 + R2 - R1 - n2 * R1 + 2 * n2 * R       # d/dr (nabla^2 w) at r = b
    shear = lap_r - (1 - nu) * n2 * (R1 - R)          # Kirchhoff V_r = Q_r + (1/r) dM_rt/dtheta = 0
    _, _, vt = np.linalg.svd(np.vstack([moment, shear]))
    c = vt[-1]
    return c / (c @ R)


class RadialSet:
    """The radial functions kept for one nodal-diameter count ``n``.

    Parameters
    ----------
    disk : diskxval.case.Disk
    n : int
        Nodal diameters.
    count : int
        ``case.reduced.radial``.
    """

    def __init__(self, disk, n: int, count: int):
        self.disk, self.n, self.count = disk, int(n), int(count)
        self.paper = paper_coefficients(disk, n) if count == 1 else None

    def evaluate(self, r) -> tuple:
        """``R, dR/dr, d2R/dr2`` at radii ``r``, each of shape (count, len(r))."""
        r = np.atleast_1d(np.asarray(r, float))
        a, b = self.disk.a, self.disk.b
        if self.paper is not None:
            rho = r / b
            poly = (np.polynomial.Polynomial([(a / b) ** 2, -2 * a / b, 1.0])
                    * np.polynomial.Polynomial(self.paper))
            return (poly(rho)[None], poly.deriv(1)(rho)[None] / b, poly.deriv(2)(rho)[None] / b**2)
        L = b - a
        u = (r - a) / L
        t = 2 * u - 1
        p, dp, d2p = jacobi_with_derivatives(self.count - 1, 0.0, 4.0, t)
        s = np.sqrt((2 * np.arange(self.count) + 5) / 2)[:, None]  # int R_k^2 dt = 1
        du, dt = 1 / L, 2 / L
        R = s * u**2 * p
        R1 = s * (2 * u * du * p + u**2 * dp * dt)
        R2 = s * (2 * du**2 * p + 4 * u * du * dp * dt + u**2 * d2p * dt**2)
        return R, R1, R2
