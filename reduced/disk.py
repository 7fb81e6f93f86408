"""Disk energies in the assumed modes (paper eqs. 4, 5, 14, 19-20; docs/physics.md).

The disk is described by its *absolute* transverse displacement in the
space-fixed (Eulerian) frame, ``W = z + r sin(theta) theta_x - r cos(theta) theta_y + w_D``.
Every term of ``W`` is a radial function times ``cos n theta`` or ``sin n theta``:
the rigid hub motion contributes ``1`` (``n = 0``, dof ``z``) and ``r``
(``n = 1``: ``sin`` for ``theta_x``, ``-cos`` for ``theta_y``).  Then, per ``n``:

* kinetic ``T_D = 1/2 rho h int (W_t + Omega W_theta)^2 dA`` gives
  ``M``, the gyroscopic ``G = Omega G1`` (``G_ij = rho h int(phi_i d_theta phi_j - d_theta phi_i phi_j)``)
  and the softening ``-Omega^2 rho h int d_theta phi_i d_theta phi_j``;
* bending (eq. 4) acts on ``w_D`` only (the rigid terms have no curvature);
* membrane prestress (eqs. 4-7) ``1/2 int h (sigma_r W_r^2 + sigma_theta W_theta^2 / r^2) dA``
  acts on the whole ``W`` (so a rigid tilt's centrifugal softening is balanced).

The matrices returned are over ``[q_D, q_S]`` with ``q_S = (z, x, y, theta_x, theta_y)``;
the disk's in-plane translation energy ``1/2 m_disk (x_t^2 + y_t^2)`` is included.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .disk_basis import RadialSet
from .membrane import stresses
from .polynomials import gauss_legendre

N_SPINDLE = 5
Z, X, Y, TX, TY = range(N_SPINDLE)


@dataclass
class DiskDof:
    """One disk generalised coordinate: ``C_nk`` (``trig = "cos"``) or ``S_nk`` (``"sin"``)."""
    n: int
    k: int
    trig: str


@dataclass
class DiskBlocks:
    """Speed-independent disk matrices over ``[q_D, q_S]`` (size ``nd + 5``).

    ``M``, ``G1`` (gyroscopic per unit ``Omega``), ``Kb`` (bending),
    ``K2`` (membrane stiffening plus kinetic softening, per unit ``Omega^2``),
    ``K2_stress`` (membrane part of ``K2`` only).
    """
    dofs: list
    sets: list
    M: np.ndarray
    G1: np.ndarray
    Kb: np.ndarray
    K2: np.ndarray
    K2_stress: np.ndarray
    evaluations: dict = field(default_factory=dict, repr=False, compare=False)  #: disk_field per point set

    @property
    def nd(self) -> int:
        """Number of disk elastic coordinates."""
        return len(self.dofs)


def quadrature_points(disk, count: int):
    """Radial Gauss-Legendre rule, exact to ~1e-14 for the integrands of degree ~4 count + 8 / r^2."""
    return gauss_legendre(disk.a, disk.b, 2 * count + 40)


def radial_integrals(disk, rset: RadialSet, r, w, sig_r, sig_t):
    """Radial integrals for one ``n`` over the functions ``[rigid..., elastic...]``.

    Returns
    -------
    dict of ndarray
        ``m = int R_i R_j r dr``, ``kb`` (bending kernel times ``D``),
        ``ks = int (sigma_r R_i' R_j' + sigma_t n^2 R_i R_j / r^2) r dr`` (per unit ``Omega^2``).
    """
    n = rset.n
    R, R1, R2 = rset.evaluate(r)
    if n in (0, 1):  # rigid hub motion: 1 (axial) for n = 0, r (tilt) for n = 1
        rig = np.ones_like(r) if n == 0 else r
        rig1 = np.zeros_like(r) if n == 0 else np.ones_like(r)
        R = np.vstack([rig, R])
        R1 = np.vstack([rig1, R1])
        R2 = np.vstack([np.zeros_like(r), R2])
    wr = w * r
    m = (R * wr) @ R.T
    n2 = n * n
    lap = R2 + R1 / r - n2 * R / r**2                      # nabla^2 of R cos n theta
    kappa = R1 / r - n2 * R / r**2                          # w_r/r + w_tt/r^2
    twist = R1 / r - R / r**2                               # d/dr (w_theta / r) / n
    nu = disk.nu
    kb = ((lap * wr) @ lap.T - (1 - nu) * ((R2 * wr) @ kappa.T + (kappa * wr) @ R2.T)
          + 2 * (1 - nu) * n2 * (twist * wr) @ twist.T)    # eq. 4 per harmonic
    ks = (R1 * sig_r * wr) @ R1.T + n2 * (R * sig_t * w / r) @ R.T
    return dict(m=m, kb=disk.D * kb, ks=ks, rigid=n in (0, 1))


def build_disk(disk, diameters: int, radial: int) -> DiskBlocks:
    """Assemble the disk's ``M, G1, Kb, K2`` over ``[q_D, q_S]``.

    Parameters
    ----------
    disk : diskxval.case.Disk
    diameters : int
        Highest nodal-diameter count ``N`` (``n = 0..N``).
    radial : int
        Radial functions per ``n``.

    Returns
    -------
    DiskBlocks
    """
    r, w = quadrature_points(disk, radial)
    sig_r, sig_t = stresses(disk, 1.0, r)  # stresses scale with Omega^2
    rho_h, h = disk.rho * disk.h, disk.h
    dofs, sets = [], []
    for n in range(diameters + 1):
        sets.append(RadialSet(disk, n, radial))
        for trig in (("cos",) if n == 0 else ("cos", "sin")):
            dofs += [DiskDof(n, k, trig) for k in range(radial)]
    nd = len(dofs)
    size = nd + N_SPINDLE
    M, G1, Kb, K2, K2s = (np.zeros((size, size)) for _ in range(5))
    start = 0
    for rset in sets:
        n = rset.n
        I = radial_integrals(disk, rset, r, w, sig_r, sig_t)
        pi_n = 2 * np.pi if n == 0 else np.pi
        trigs = ("cos",) if n == 0 else ("cos", "sin")
        idx, coef = {}, {}
        for j, trig in enumerate(trigs):
            el = list(range(start + j * radial, start + (j + 1) * radial))
            cf = [1.0] * radial
            if I["rigid"]:  # rigid hub column: z (n=0 cos), -theta_y (n=1 cos), +theta_x (n=1 sin)
                rig = {(0, "cos"): (nd + Z, 1.0), (1, "cos"): (nd + TY, -1.0), (1, "sin"): (nd + TX, 1.0)}
                dof, c = rig[(n, trig)]
                el, cf = [dof] + el, [c] + cf
            idx[trig], coef[trig] = np.array(el), np.array(cf)
        for trig in trigs:
            ii, cc = idx[trig], coef[trig]
            outer = np.outer(cc, cc)
            sl = np.ix_(ii, ii)
            M[sl] += rho_h * pi_n * I["m"] * outer
            Kb[sl] += pi_n * I["kb"] * outer
            K2s[sl] += h * pi_n * I["ks"] * outer
            K2[sl] += (h * I["ks"] - n * n * rho_h * I["m"]) * pi_n * outer  # eqs. 4 + 14: stress - softening
        if n >= 1:  # 2 n Omega rho h pi int R_i R_j r dr between cos (i) and sin (j) of the same n
            ic, cc = idx["cos"], coef["cos"]
            is_, cs = idx["sin"], coef["sin"]
            g = 2 * n * np.pi * rho_h * I["m"] * np.outer(cc, cs)
            G1[np.ix_(ic, is_)] += g
            G1[np.ix_(is_, ic)] -= g.T
        start += len(trigs) * radial
    M[nd + X, nd + X] += disk.mass  # in-plane translation of the disk with the hub
    M[nd + Y, nd + Y] += disk.mass
    return DiskBlocks(dofs, sets, M, G1, Kb, K2, K2s)


def disk_field(blocks: DiskBlocks, r, theta, rigid: bool = True) -> np.ndarray:
    """Map ``[q_D, q_S]`` to ``W(r, theta)`` (absolute; elastic only if ``rigid`` is False).

    Returns
    -------
    ndarray, shape (npoints, nd + 5)
    """
    r = np.asarray(r, float).ravel()
    theta = np.asarray(theta, float).ravel()
    nd = blocks.nd
    out = np.zeros((r.size, nd + N_SPINDLE))
    col = 0
    for rset in blocks.sets:
        R = rset.evaluate(r)[0]
        n = rset.n
        for trig in (("cos",) if n == 0 else ("cos", "sin")):
            t = np.cos(n * theta) if trig == "cos" else np.sin(n * theta)
            out[:, col:col + rset.count] = (R * t).T
            col += rset.count
    if rigid:
        out[:, nd + Z] = 1.0
        out[:, nd + TX] = r * np.sin(theta)
        out[:, nd + TY] = -r * np.cos(theta)
    return out
