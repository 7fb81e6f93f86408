"""Rigid 5-DOF spindle hub (paper eqs. 15-16; docs/physics.md).

``q_S = (z, x, y, theta_x, theta_y)``.  Only the hub's own share of the rotor
(``case.rotor.hub(disk)``) is here; the disk brings its mass and inertia
through its own energy (``reduced.disk``).  Eq. 15 as read in docs/physics.md::

    T_h = 1/2 m_h (z_t^2 + x_t^2 + y_t^2) + 1/2 I_t,h (theta_x_t^2 + theta_y_t^2)
          + 1/2 I_p,h Omega (theta_x_t theta_y - theta_y_t theta_x)

so Lagrange gives ``G_h = Omega I_p,h [[0, 1], [-1, 0]]`` on ``(theta_x, theta_y)``.

The hub also carries the disk's centrifugal pull at the clamp, ``h sigma_r(a)`` per unit
length of the rim.  A tilt lowers that rim (to second order) against the pull, so the
hub's own potential is ``+1/2 h pi a^2 sigma_r(a) (theta_x^2 + theta_y^2)``
(:func:`hub_reaction`; derivation in docs/physics.md, "Hub reaction").  It cancels the
disk's ``-1/2 h pi a^2 sigma_r(a) |theta|^2`` for a rigid tilt, so a rigid rotor's tilt
has no Omega^2 stiffness and a free plate under the spinning rotor stays conservative.
"""
from __future__ import annotations

import numpy as np

from .membrane import stresses

DOF_NAMES = ("z", "x", "y", "theta_x", "theta_y")


def hub_matrices(rotor, disk):
    """Hub mass matrix and gyroscopic matrix per unit ``Omega`` (5 x 5 each).

    Parameters
    ----------
    rotor : diskxval.case.Rotor
    disk : diskxval.case.Disk

    Returns
    -------
    M, G1 : ndarray
    """
    hub = rotor.hub(disk)
    M = np.diag([hub["mass"]] * 3 + [hub["It"]] * 2)
    G1 = np.zeros((5, 5))
    G1[3, 4], G1[4, 3] = hub["Ip"], -hub["Ip"]
    return M, G1


def hub_reaction(disk) -> np.ndarray:
    """The hub's reaction stiffness per unit ``Omega^2`` (5 x 5; docs/physics.md "Hub reaction").

    ``h pi a^2 sigma_r(a)`` on ``theta_x`` and ``theta_y``: the closed-form radial stress at the
    clamp (:func:`reduced.membrane.stresses`, 1 rad/s; it scales with ``Omega^2``).

    Parameters
    ----------
    disk : diskxval.case.Disk

    Returns
    -------
    ndarray, shape (5, 5)

    Example
    -------
    >>> from diskxval import load_case
    >>> K = hub_reaction(load_case("paper").disk)
    >>> bool(K[3, 3] > 0 and K[3, 3] == K[4, 4] and not K[:3].any())
    True
    """
    sig_r_a = float(stresses(disk, 1.0, disk.a)[0])
    K = np.zeros((5, 5))
    K[3, 3] = K[4, 4] = disk.h * np.pi * disk.a**2 * sig_r_a
    return K


def rotor_totals(rotor, disk) -> dict:
    """Whole-rotor mass and transverse inertia (hub plus disk), used by the energy shares."""
    hub = rotor.hub(disk)
    return dict(mass=hub["mass"] + disk.mass, It=hub["It"] + disk.diametral_inertia)
