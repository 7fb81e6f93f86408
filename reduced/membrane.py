"""Closed-form centrifugal membrane stress of the spinning annulus (paper eqs. 6-7).

Axisymmetric plane stress, clamped at ``r = a`` (``u(a) = 0``) and traction
free at ``r = b`` (``sigma_r(b) = 0``)::

    u(r) = C1 r + C2 / r - (1 - nu^2) rho Omega^2 r^3 / (8 E)

solves eq. 6, ``d sigma_r/dr + (sigma_r - sigma_theta)/r = -rho Omega^2 r``,
with eq. 7's Hooke law.  The paper's resultants are ``Q = h sigma``.
"""
from __future__ import annotations

import numpy as np


def _constants(disk, omega: float):
    """``(C1, C2, k)`` of the displacement ``u = C1 r + C2/r - k r^3`` (eq. 6 solution)."""
    a, b, nu, E = disk.a, disk.b, disk.nu, disk.E
    k = (1 - nu**2) * disk.rho * omega**2 / (8 * E)
    # u(a) = 0  and  sigma_r(b) = 0  (the latter divided by E/(1-nu^2))
    A = np.array([[a, 1 / a], [1 + nu, -(1 - nu) / b**2]])
    rhs = np.array([k * a**3, k * (3 + nu) * b**2])
    c1, c2 = np.linalg.solve(A, rhs)
    return c1, c2, k


def radial_displacement(disk, omega: float, r) -> np.ndarray:
    """Radial in-plane displacement ``u(r)`` [m] at spin ``omega`` [rad/s]."""
    c1, c2, k = _constants(disk, omega)
    r = np.asarray(r, float)
    return c1 * r + c2 / r - k * r**3


def stresses(disk, omega: float, r):
    """Centrifugal membrane stresses ``sigma_r(r), sigma_theta(r)`` [Pa] (paper eq. 7 / h).

    Parameters
    ----------
    disk : diskxval.case.Disk
        Geometry and material.
    omega : float
        Spin speed [rad/s].
    r : array_like
        Radii in ``[a, b]`` [m].

    Returns
    -------
    sigma_r, sigma_theta : ndarray
    """
    c1, c2, k = _constants(disk, omega)
    r = np.asarray(r, float)
    nu = disk.nu
    scale = disk.E / (1 - nu**2)
    du = c1 - c2 / r**2 - 3 * k * r**2
    u_r = c1 + c2 / r**2 - k * r**2
    return scale * (du + nu * u_r), scale * (nu * du + u_r)
