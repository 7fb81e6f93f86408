"""Ritz matrices of plate products ``X_i(x) Y_j(y)`` as separable operators (paper eqs. 2, 9).

For products ``a = (pi_a, pj_a)`` the mass is ``M_ab = rho h A0x[pi_a, pi_b] A0y[pj_a, pj_b]``
and the Kirchhoff stiffness (eq. 2) a sum of five such terms::

    K = D [A2x (x) A0y + A0x (x) A2y + nu (A20x (x) A20y^T + A20x^T (x) A20y) + 2 (1 - nu) A1x (x) A1y]

(``(x)``: the entrywise product of the two factors' index pairs, ``A20 = int X'' X``), the same
formula as :func:`reduced.baseplate.product_matrices`.  So ``M v`` is ``(A0x V A0y^T)[pi, pj]`` with
``V`` the coefficients scattered onto the ``(i, j)`` grid: ``O(nx^2 ny)`` per vector instead of
``O(n^2)`` and no ``n x n`` matrix; over a complete tensor product the matrix is a sum of Kronecker
products (:func:`kron_stiffness`), built without index gathers.

Example
-------
>>> import numpy as np
>>> from diskxval.reduced.plate_ritz import family
>>> from diskxval.reduced.baseplate import product_matrices
>>> fx, fy = family("C", "F", 5), family("S", "S", 4)
>>> Ax, Ay = fx.matrices(0.07), fy.matrices(0.05)
>>> pi, pj = np.array([0, 1, 0, 2]), np.array([0, 0, 1, 3])
>>> op = SeparableProducts(Ax, Ay, pi, pj, 0.3)
>>> M, K = product_matrices(Ax, Ay, pi, pj, 1.0, 0.3, 1.0)
>>> bool(np.allclose(op.stiffness(np.eye(4)), K, rtol=1e-13, atol=0))
True
"""
from __future__ import annotations

import numpy as np


def _stiffness_terms(Ax, Ay, nu):
    """``(coefficient, x factor, y factor)`` of ``K / D`` (eq. 2); ``Ax, Ay = (A0, A1, A2, A20)``."""
    return ((1.0, Ax[2], Ay[0]), (1.0, Ax[0], Ay[2]), (nu, Ax[3], Ay[3].T), (nu, Ax[3].T, Ay[3]),
            (2 * (1 - nu), Ax[1], Ay[1]))


class SeparableProducts:
    """``M v`` and ``K v`` of the products ``X_pi Y_pj`` (``D = rho h = 1``) without the matrices.

    Parameters
    ----------
    Ax, Ay : tuple of ndarray
        Each direction's 1-D integrals ``(A0, A1, A2, A20)`` over its side.
    pi, pj : ndarray of int
        The products (repeats allowed: the same function listed twice).
    nu : float
        Poisson's ratio.
    """

    def __init__(self, Ax, Ay, pi, pj, nu: float):
        self.pi, self.pj = np.asarray(pi), np.asarray(pj)
        self.nx, self.ny = Ax[0].shape[0], Ay[0].shape[0]
        self._flat = self.pi * self.ny + self.pj
        self._mass = ((1.0, Ax[0], Ay[0]),)
        self._stiff = _stiffness_terms(Ax, Ay, nu)

    def _apply(self, terms, v):
        v = np.asarray(v, float)
        v2 = v.reshape(v.shape[0], -1)
        V = np.zeros((self.nx * self.ny, v2.shape[1]))
        np.add.at(V, self._flat, v2)          # coefficients on the (i, j) grid (repeats add)
        V = V.reshape(self.nx, self.ny, -1)
        out = 0.0
        for c, X, Y in terms:
            W = np.tensordot(np.tensordot(X, V, axes=(1, 0)), Y, axes=(1, 1))   # (nx, k, ny): X V Y^T
            out = out + c * W[self.pi, :, self.pj]
        return out.reshape(v.shape)

    def mass(self, v) -> np.ndarray:
        """``M v`` (``rho h = 1``) for ``v`` of shape (n,) or (n, k)."""
        return self._apply(self._mass, v)

    def stiffness(self, v) -> np.ndarray:
        """``K v`` (``D = 1``) for ``v`` of shape (n,) or (n, k)."""
        return self._apply(self._stiff, v)


def kron_stiffness(Ax, Ay, ix, iy, nu: float) -> np.ndarray:
    """``K / D`` over every product ``X_i Y_j``, ``i`` in ``ix``, ``j`` in ``iy`` (row ``a = i_pos * len(iy) + j_pos``).

    Parameters
    ----------
    Ax, Ay : tuple of ndarray
        1-D integrals ``(A0, A1, A2, A20)``.
    ix, iy : ndarray of int
        The 1-D functions of each direction.
    nu : float

    Returns
    -------
    ndarray, shape (len(ix) len(iy),) * 2
        Symmetric.
    """
    sx = [a[np.ix_(ix, ix)] for a in Ax]
    sy = [a[np.ix_(iy, iy)] for a in Ay]
    terms = _stiffness_terms(sx, sy, nu)
    nx, ny = len(ix), len(iy)
    # all five Kronecker products in one matrix product: R[(i,k),(j,l)] = sum_t c_t X_t[i,k] Y_t[j,l]
    R = np.stack([X.ravel() for _, X, _ in terms], 1) @ np.stack([c * Y.ravel() for c, _, Y in terms], 0)
    K = R.reshape(nx, nx, ny, ny).transpose(0, 2, 1, 3).reshape(nx * ny, nx * ny)
    return 0.5 * (K + K.T)
