"""1-D C1 piecewise polynomials on given knots (hierarchic p-version functions).

The static foot corrections of the Legendre plate basis (:mod:`reduced.plate_ritz`) have
kinks along the foot patch's edges (the patch loads are a pressure and line forces there), which
global polynomials resolve only algebraically.  This space has knots at those edges:

* nodal cubic Hermite functions (value and slope at each knot, those fixed by the end
  supports removed: ``C`` value and slope, ``S`` value, ``F`` none), and
* per element the bubbles ``(1 - xi^2)^2 P_k^(2,2)(xi)``, ``k = 0 .. degree - 4``, which vanish
  with their slope at the element ends and are L2-orthogonal within the element (the Jacobi
  weight is the square of the factor).

Every function is C1 (``H^2``-conforming: admissible for a Kirchhoff plate), and the space holds
every polynomial of degree <= ``degree`` meeting the end supports.

Example
-------
>>> import numpy as np
>>> sp = C1Space([0.0, 0.3, 0.5, 1.0], 8, "C", "F")
>>> sp.size                                   # 4 nodes x 2 - 2 (clamped end) + 3 x 5 bubbles
21
>>> bool(np.allclose(sp(np.array([0.0]), 1), 0.0))
True
"""
from __future__ import annotations

import numpy as np
from scipy.special import gammaln

from .polynomials import jacobi_with_derivatives

_FIXED = {"F": (), "S": (0,), "C": (0, 1)}   #: nodal dofs (0 value, 1 slope) an end support removes


class C1Space:
    """C1 hierarchic piecewise polynomials of ``degree`` on ``knots`` (increasing, 0 and 1 included)."""

    def __init__(self, knots, degree: int, left: str, right: str):
        self.knots = np.asarray(knots, float)
        self.degree = int(degree)
        if self.degree < 3:
            raise ValueError(f"degree = {degree}: must be >= 3 (cubic Hermite)")
        nn = len(self.knots)
        self.nodal = [(k, d) for k in range(nn) for d in (0, 1)
                      if not ((k == 0 and d in _FIXED[left]) or (k == nn - 1 and d in _FIXED[right]))]
        nb = self.degree - 3
        kk = np.arange(nb, dtype=float)
        logh = 9 * np.log(2.0) - np.log(2 * kk + 9) + 2 * gammaln(kk + 5) - gammaln(kk + 9) - gammaln(kk + 1)
        self._bnorm = np.exp(-0.5 * logh)          # int_{-1}^{1} b_k^2 dxi = 1
        self.size = len(self.nodal) + (nn - 1) * nb

    def rule(self, npts: int):
        """Composite Gauss-Legendre rule with ``npts`` points per element (exact for degree 2 npts - 1)."""
        t, w = np.polynomial.legendre.leggauss(npts)
        h = np.diff(self.knots)
        s = (self.knots[:-1, None] + 0.5 * h[:, None] * (t[None] + 1)).ravel()
        return s, (0.5 * h[:, None] * w[None]).ravel()

    def __call__(self, s, order: int = 0) -> np.ndarray:
        """``d^order f / ds^order`` of every function at ``s``, shape (size, len(s))."""
        s = np.asarray(s, float).ravel()
        kn = self.knots
        ne = len(kn) - 1
        e = np.clip(np.searchsorted(kn, s, side="right") - 1, 0, ne - 1)
        h = kn[e + 1] - kn[e]
        xi = 2 * (s - kn[e]) / h - 1
        c = (2 / h) ** order                      # d/ds = (2/h) d/dxi
        out = np.zeros((self.size, s.size))
        herm = _hermite(xi, order, h)            # (4, n): value/slope at the left end, then right end
        row = {nd: r for r, nd in enumerate(self.nodal)}
        for loc, (dk, d) in enumerate(((0, 0), (0, 1), (1, 0), (1, 1))):
            for r, (k, dd) in enumerate(self.nodal):
                if dd != d:
                    continue
                on = e + dk == k
                out[r, on] = c[on] * herm[loc, on]
        nb = self.degree - 3
        if nb:
            p, dp, d2p = jacobi_with_derivatives(nb - 1, 4.0, 4.0, xi)
            g, g1, g2 = (1 - xi**2) ** 2, -4 * xi * (1 - xi**2), 12 * xi**2 - 4
            b = (g * p, g1 * p + g * dp, g2 * p + 2 * g1 * dp + g * d2p)[order] * self._bnorm[:, None]
            base = len(row)
            for el in range(ne):
                on = e == el
                out[base + el * nb: base + (el + 1) * nb, on] = c[on] * b[:, on]
        return out


def _hermite(xi, order, h):
    """Cubic Hermite functions on [-1, 1] (unit value / unit s-slope at each end), ``d^order/dxi^order``."""
    half = 0.5 * h
    if order == 0:
        f = ((1 - xi) ** 2 * (2 + xi) / 4, (1 - xi) ** 2 * (1 + xi) / 4, (1 + xi) ** 2 * (2 - xi) / 4,
             -(1 + xi) ** 2 * (1 - xi) / 4)
    elif order == 1:
        f = (-3 * (1 - xi**2) / 4, (1 - xi) * (-1 - 3 * xi) / 4, 3 * (1 - xi**2) / 4, (1 + xi) * (3 * xi - 1) / 4)
    elif order == 2:
        f = (1.5 * xi, (3 * xi - 1) / 2, -1.5 * xi, (3 * xi + 1) / 2)
    else:
        raise ValueError(f"order = {order}: expected 0, 1 or 2")
    f = np.array([np.broadcast_to(v, xi.shape) for v in f], float)
    f[1] *= half
    f[3] *= half
    return f
