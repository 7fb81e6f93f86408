"""Test helper (not shipped): kinetic energies of modes by quadrature of their *observed* fields.

Independent of either model's mass matrix: the disk and baseplate fields come from
``Modes.disk_w`` / ``Modes.base_w`` (the observers), the rigid spindle from
``Modes.spindle_q``, and the integrals ``rho h |w|^2 dA`` are Gauss-Legendre sums over the
exact annulus and rectangle.  A model whose ``M`` (or mass normalisation, or
energy shares) disagrees with its own shapes is caught.
"""
from __future__ import annotations

import numpy as np


def _disk_points(disk, nr: int = 40, nt: int = 64):
    """Gauss-Legendre in r (exact for polynomials of degree 79), uniform in theta (exact below n = 32)."""
    xr, wr = np.polynomial.legendre.leggauss(nr)
    r = disk.a + (disk.b - disk.a) * (xr + 1) / 2
    wr = wr * (disk.b - disk.a) / 2
    t = 2 * np.pi * np.arange(nt) / nt
    R, T = np.meshgrid(r, t, indexing="ij")
    return R.ravel(), T.ravel(), (wr[:, None] * R * (2 * np.pi / nt)).ravel()


def _plate_points(plate, n: int = 100):
    g, w = np.polynomial.legendre.leggauss(n)
    X, Y = np.meshgrid(plate.La * (g + 1) / 2, plate.Lb * (g + 1) / 2, indexing="ij")
    return X.ravel(), Y.ravel(), np.outer(w * plate.La / 2, w * plate.Lb / 2).ravel()


def kinetic_energies(modes) -> dict:
    """Twice the kinetic energy per unit omega^2 of each mode, by part.

    Returns
    -------
    dict of str to ndarray (nmodes,)
        ``disk_total`` (``rho h int |W|^2``, absolute disk motion), ``disk_elastic``
        (``W`` minus the rigid hub motion ``z + r (sin t theta_x - cos t theta_y)``),
        ``rocking`` (``I_t,total |theta|^2 + m_total |(x, y)|^2``), ``axial``
        (``m_total |z|^2``), ``hub`` (rigid hub alone, all five DOFs, plus the disk's
        in-plane translation) and ``base``; absent parts are zero.  ``total`` is the
        whole kinetic energy, to compare with ``v^H M v``.
    """
    case = modes.case
    d, p = case.disk, case.baseplate
    m = len(modes)
    out = {k: np.zeros(m) for k in ("disk_total", "disk_elastic", "rocking", "axial", "hub", "base")}
    q = modes.spindle_q() if modes.system in ("rotor", "full") else np.zeros((5, m))
    if modes.has_part("disk"):
        R, T, w = _disk_points(d)
        W = modes.disk_w(R, T)
        rigid = q[0][None, :] + R[:, None] * (np.sin(T)[:, None] * q[3][None, :] - np.cos(T)[:, None] * q[4][None, :])
        out["disk_total"] = d.rho * d.h * (w @ np.abs(W) ** 2)
        out["disk_elastic"] = d.rho * d.h * (w @ np.abs(W - rigid) ** 2)
    if modes.system in ("rotor", "full"):
        hub, q2 = case.rotor.hub(d), np.abs(q) ** 2
        m_tot, it_tot = hub["mass"] + d.mass, hub["It"] + d.diametral_inertia
        out["rocking"] = it_tot * (q2[3] + q2[4]) + m_tot * (q2[1] + q2[2])
        out["axial"] = m_tot * q2[0]
        out["hub"] = hub["mass"] * q2[:3].sum(0) + hub["It"] * (q2[3] + q2[4]) + d.mass * (q2[1] + q2[2])
    if modes.has_part("base"):
        X, Y, w = _plate_points(p)
        out["base"] = p.rho * p.h * (w @ np.abs(modes.base_w(X, Y)) ** 2)
    out["total"] = out["disk_total"] + out["hub"] + out["base"]
    return out


def energy_shares(modes) -> np.ndarray:
    """Shares (disk elastic, rocking, axial, baseplate) per mode from :func:`kinetic_energies`, rows sum to 1."""
    e = kinetic_energies(modes)
    s = np.column_stack([e["disk_elastic"], e["rocking"], e["axial"], e["base"]])
    return s / s.sum(1, keepdims=True)
