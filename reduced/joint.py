"""Bearing springs between the spindle and the baseplate foot (paper eq. 8, reconstructed).

With the plate motion averaged over the square foot patch (side ``joint.foot``;
0 = a point), the five relative motions are::

    d = (z - w, x + l w_x, y + l w_y, theta_x - w_y, theta_y + w_x)

(the plate rotates about X by ``+w_y`` and about Y by ``-w_x``; a plate rotation
moves the shaft top by ``l`` times it), and
``U_S = 1/2 d^T diag(k_z, k_r, k_r, k_theta, k_theta) d``; dampers act on ``d_t``.
"""
from __future__ import annotations

import numpy as np


def relative_motion(joint, plate_avg) -> np.ndarray:
    """Matrix ``J`` with ``d = J [q_S, q_B]``, shape (5, 5 + P).

    Parameters
    ----------
    joint : diskxval.case.Joint
    plate_avg : ndarray, shape (3, P) or None
        Foot averages of ``w, w_x, w_y`` of the plate functions; None for a rigid base.

    Returns
    -------
    ndarray
    """
    P = 0 if plate_avg is None else plate_avg.shape[1]
    J = np.zeros((5, 5 + P))
    J[:, :5] = np.eye(5)
    if P:
        w, wx, wy = plate_avg
        l = joint.l
        J[0, 5:] = -w
        J[1, 5:] = l * wx
        J[2, 5:] = l * wy
        J[3, 5:] = -wy
        J[4, 5:] = wx
    return J


def joint_matrices(rotor, joint, plate_avg):
    """Stiffness and damping of the bearings over ``[q_S, q_B]``.

    Returns
    -------
    K, C : ndarray, shape (5 + P, 5 + P)
    """
    J = relative_motion(joint, plate_avg)
    k = np.array([rotor.kz, rotor.kr, rotor.kr, rotor.k_theta, rotor.k_theta])
    c = np.array([rotor.cz, rotor.cr, rotor.cr, rotor.ctheta, rotor.ctheta])
    return J.T @ (k[:, None] * J), J.T @ (c[:, None] * J)
