"""Orthogonal polynomials and Gauss-Legendre quadrature for the assumed-mode bases.

The disk's radial basis for ``radial > 1`` uses Jacobi polynomials
``P_k^(alpha, beta)`` on a mapped variable ``t in [-1, 1]`` (never monomials),
so that the Gram matrices stay well conditioned as the basis grows.
"""
from __future__ import annotations

import numpy as np


def gauss_legendre(lo: float, hi: float, npts: int):
    """Gauss-Legendre nodes and weights on ``[lo, hi]``.

    Parameters
    ----------
    lo, hi : float
        Interval ends.
    npts : int
        Number of points (exact for polynomials of degree ``2 npts - 1``).

    Returns
    -------
    x, w : ndarray
        Nodes and weights.
    """
    t, w = np.polynomial.legendre.leggauss(int(npts))
    half = 0.5 * (hi - lo)
    return lo + half * (t + 1.0), half * w


def jacobi(kmax: int, alpha: float, beta: float, t: np.ndarray) -> np.ndarray:
    """Jacobi polynomials ``P_k^(alpha, beta)(t)``, ``k = 0..kmax``, by the three-term recurrence.

    Parameters
    ----------
    kmax : int
        Highest degree (``kmax < 0`` gives an empty array).
    alpha, beta : float
        Jacobi parameters (weight ``(1 - t)^alpha (1 + t)^beta``).
    t : ndarray
        Points in ``[-1, 1]``.

    Returns
    -------
    ndarray, shape (kmax + 1, len(t))
    """
    t = np.asarray(t, float)
    out = np.zeros((max(kmax + 1, 0), t.size))
    if kmax < 0:
        return out
    out[0] = 1.0
    if kmax >= 1:
        out[1] = (alpha + 1) + (alpha + beta + 2) * (t - 1) / 2
    ab = alpha + beta
    for k in range(2, kmax + 1):
        c = 2 * k + ab
        a1 = 2 * k * (k + ab) * (c - 2)
        a2 = (c - 1) * (c * (c - 2) * t + alpha**2 - beta**2)
        a3 = 2 * (k + alpha - 1) * (k + beta - 1) * c
        out[k] = (a2 * out[k - 1] - a3 * out[k - 2]) / a1
    return out


def jacobi_with_derivatives(kmax: int, alpha: float, beta: float, t: np.ndarray):
    """Values, first and second ``t``-derivatives of ``P_k^(alpha, beta)``, ``k = 0..kmax``.

    Uses ``d/dt P_k^(a,b) = (k + a + b + 1)/2 P_{k-1}^(a+1, b+1)``.

    Returns
    -------
    p, dp, d2p : ndarray, shape (kmax + 1, len(t))
    """
    t = np.asarray(t, float)
    k = np.arange(kmax + 1)[:, None]
    p = jacobi(kmax, alpha, beta, t)
    dp = np.zeros_like(p)
    d2p = np.zeros_like(p)
    if kmax >= 1:
        dp[1:] = (k[1:] + alpha + beta + 1) / 2 * jacobi(kmax - 1, alpha + 1, beta + 1, t)
    if kmax >= 2:
        d2p[2:] = ((k[2:] + alpha + beta + 1) * (k[2:] + alpha + beta + 2) / 4
                   * jacobi(kmax - 2, alpha + 2, beta + 2, t))
    return p, dp, d2p
