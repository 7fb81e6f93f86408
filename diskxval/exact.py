"""Exact reference solutions both models are checked against (never used to build them).

* The Kirchhoff annulus clamped at ``r = a`` and free at ``r = b`` (not spinning):
  ``W = [A J_n(kr) + B Y_n(kr) + C I_n(kr) + D K_n(kr)] cos(n theta)``, with the
  four boundary conditions W = W' = 0 at a, M_r = V_r = 0 at b; ``k`` are the roots
  of the 4x4 determinant (Leissa, *Vibration of Plates*, NASA SP-160, §2.2), and
  ``omega = k^2 sqrt(D / rho h)``.
* The simply supported rectangle: ``omega = pi^2 ((m/La)^2 + (n/Lb)^2) sqrt(D / rho h)``
  (Leissa §4.1).

Example
-------
>>> from diskxval.case import load_case
>>> from diskxval.exact import annulus_frequency
>>> case = load_case("paper")
>>> round(annulus_frequency(case.disk, n=0, s=0), 1)    # doctest: +SKIP
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from scipy.optimize import brentq
from scipy.special import ivp, jvp, kvp, yvp

_DERIVS = (jvp, yvp, ivp, kvp)


def _radial_derivatives(n: int, k, r: float) -> np.ndarray:
    """Derivatives 0..3 of the four Bessel solutions at r: axis -2 = order, axis -1 = solution."""
    k = np.asarray(k, float)
    out = np.empty(k.shape + (4, 4))
    for c, f in enumerate(_DERIVS):
        for m in range(4):
            out[..., m, c] = f(n, k * r, m) * k**m
    return out


def _boundary_matrix(n: int, k, a: float, b: float, nu: float) -> np.ndarray:
    Wa = _radial_derivatives(n, k, a)
    Wb = _radial_derivatives(n, k, b)
    w, w1, w2, w3 = (Wb[..., m, :] for m in range(4))
    n2 = n * n
    moment = w2 + nu * (w1 / b - n2 * w / b**2)                       # M_r / (-D) = 0
    lap_r = w3 + w2 / b - w1 / b**2 - n2 * w1 / b**2 + 2 * n2 * w / b**3  # d/dr (laplacian)
    shear = lap_r - (1 - nu) * n2 * (w1 / b**2 - w / b**3)          # Kirchhoff V_r / (-D) = 0
    return np.stack([Wa[..., 0, :], Wa[..., 1, :], moment, shear], axis=-2)


def _det(n, k, a, b, nu):
    mat = _boundary_matrix(n, k, a, b, nu)
    return np.linalg.det(mat / np.abs(mat).max(axis=-2, keepdims=True))  # positive column scaling keeps the sign


@lru_cache(maxsize=256)
def annulus_roots(n: int, count: int, a: float, b: float, nu: float) -> tuple:
    """First ``count`` roots ``k b`` of the clamped-free annulus determinant for ``n`` diameters.

    The determinant is scanned on a grid of step 0.01 in ``k b`` (roots are about pi apart) and
    each sign change is refined by Brent's method.
    """
    roots = []
    lo = 0.05
    while len(roots) < count:
        x = np.arange(lo, lo + 20.0, 0.01)
        f = _det(n, x / b, a, b, nu)
        for j in np.flatnonzero(f[:-1] * f[1:] < 0):
            roots.append(brentq(lambda t: float(_det(n, t / b, a, b, nu)), x[j], x[j + 1], xtol=1e-14, rtol=1e-15))
            if len(roots) == count:
                break
        lo = x[-1]
        if lo > 400:
            raise RuntimeError(f"annulus roots for n={n}: found only {len(roots)} below k b = 400")
    return tuple(roots)


def annulus_frequency(disk, n: int, s: int) -> float:
    """Natural frequency [Hz] of the clamped-free annulus, ``n`` diameters, ``s`` circles.

    Parameters
    ----------
    disk : diskxval.case.Disk
        Geometry and material (``a``, ``b``, ``h``, ``rho``, ``E``, ``nu``).
    n, s : int
        Nodal diameters and nodal circles.

    Returns
    -------
    float
        Frequency in Hz (Omega = 0).
    """
    kb = annulus_roots(int(n), max(int(s) + 1, 4), disk.a, disk.b, disk.nu)[s]  # one cached scan serves s < 4
    k = kb / disk.b
    return k**2 * math.sqrt(disk.D / (disk.rho * disk.h)) / (2 * math.pi)


def annulus_mode(disk, n: int, s: int):
    """Exact radial shape ``R(r)`` (a callable, max |R| = 1 on [a, b]) of mode (s, n)."""
    kb = annulus_roots(int(n), int(s) + 1, disk.a, disk.b, disk.nu)[s]
    k = kb / disk.b
    mat = _boundary_matrix(n, k, disk.a, disk.b, disk.nu)
    scale = np.abs(mat).max(axis=0)
    _, _, vt = np.linalg.svd(mat / scale)
    coef = vt[-1] / scale

    def radial(r):
        r = np.asarray(r, float)
        return sum(c * f(n, k * r, 0) for c, f in zip(coef, _DERIVS))

    rr = np.linspace(disk.a, disk.b, 401)
    vals = radial(rr)
    norm = vals[np.argmax(np.abs(vals))]
    return lambda r: radial(r) / norm


def ss_plate_frequency(plate, m: int, n: int) -> float:
    """Natural frequency [Hz] of the simply supported rectangle, ``m`` x ``n`` half-waves.

    Parameters
    ----------
    plate : diskxval.case.Baseplate
        ``La``, ``Lb``, ``h``, ``rho``, ``E``, ``nu``.
    m, n : int
        Half-waves along x (La) and y (Lb).

    Returns
    -------
    float
        Frequency in Hz.
    """
    omega = math.pi**2 * ((m / plate.La) ** 2 + (n / plate.Lb) ** 2) * math.sqrt(plate.D / (plate.rho * plate.h))
    return omega / (2 * math.pi)


def rigid_rocking_frequency(k_theta: float, inertia: float) -> float:
    """Rigid rocking frequency [Hz] of a non-spinning rotor: sqrt(k_theta / I_t) / 2 pi."""
    return math.sqrt(k_theta / inertia) / (2 * math.pi)
