"""Kinetic-energy shares of each mode (docs/physics.md, "Kinetic-energy shares").

For a displacement amplitude ``v``: disk elastic ``1/2 v_D^H M_DD v_D``
(``w_D = W - rigid hub motion``), rocking ``1/2 (I_t,total |theta|^2 + m_total |(x, y)|^2)``,
axial ``1/2 m_total |z|^2``, baseplate ``1/2 v_B^H M_B v_B``.
"""
from __future__ import annotations

import numpy as np

from .spindle import rotor_totals


def kinetic_shares(assembly, case, V) -> np.ndarray:
    """Kinetic energies (common factor omega^2 dropped) per mode, shape (m, 4).

    Parameters
    ----------
    assembly : reduced.assemble.Assembly
    case : diskxval.Case
    V : ndarray, shape (ndof, m)

    Returns
    -------
    ndarray
        Columns disk, rocking, axial, baseplate (``diskxval.PARTS`` order).
    """
    out = np.zeros((V.shape[1], 4))
    sl = assembly.slices
    M = assembly.M
    for col, part in ((0, "disk"), (3, "base")):
        if part in sl:
            s = sl[part]
            Vs = V[s]
            out[:, col] = 0.5 * np.einsum("ij,ij->j", Vs.conj(), M[s, s] @ Vs).real
    if "spindle" in sl:
        tot = rotor_totals(case.rotor, case.disk)
        q = np.abs(V[sl["spindle"]]) ** 2
        out[:, 1] = 0.5 * (tot["It"] * (q[3] + q[4]) + tot["mass"] * (q[1] + q[2]))
        out[:, 2] = 0.5 * tot["mass"] * q[0]
    return out
