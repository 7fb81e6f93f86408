"""Rigid 5-DOF spindle hub (paper eqs. 15-16; docs/physics.md).

``q_S = (z, x, y, theta_x, theta_y)``.  Only the hub's own share of the rotor
(``case.rotor.hub(disk)``) is here; the disk brings its mass and inertia
through its own energy (``reduced.disk``).  Eq. 15 as read in docs/physics.md::

    T_h = 1/2 m_h (z_t^2 + x_t^2 + y_t^2) + 1/2 I_t,h (theta_x_t^2 + theta_y_t^2)
          + 1/2 I_p,h Omega (theta_x_t theta_y - theta_y_t theta_x)

so Lagrange gives ``G_h = Omega I_p,h [[0, 1], [-1, 0]]`` on ``(theta_x, theta_y)``.
"""
from __future__ import annotations

import numpy as np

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


def rotor_totals(rotor, disk) -> dict:
    """Whole-rotor mass and transverse inertia (hub plus disk), used by the energy shares."""
    hub = rotor.hub(disk)
    return dict(mass=hub["mass"] + disk.mass, It=hub["It"] + disk.diametral_inertia)
