"""Exact reference solutions both models are checked against (never used to build them).

* The Kirchhoff annulus clamped at ``r = a`` and free at ``r = b`` (not spinning):
  ``W = [A J_n(kr) + B Y_n(kr) + C I_n(kr) + D K_n(kr)] cos(n theta)``, with the
  four boundary conditions W = W' = 0 at a, M_r = V_r = 0 at b; ``k`` are the roots
  of the 4x4 determinant (Leissa, *Vibration of Plates*, NASA SP-160, §2.2), and
  ``omega = k^2 sqrt(D / rho h)``.
* The simply supported rectangle: ``omega = pi^2 ((m/La)^2 + (n/Lb)^2) sqrt(D / rho h)``
  (Leissa §4.1).
* The *spinning* clamped-free annulus on a fixed hub: centrifugal plane-stress prestress in closed
  form (paper eqs. 6-7), rotating-frame frequencies of the prestressed plate by two independent
  methods (Rayleigh-Ritz on integrated Legendre polynomials; shooting on the strong-form ODE with a
  free-edge determinant), space-frame forward/backward waves ``f_rot +- n Omega / 2 pi`` and the
  critical speeds where the backward wave stands still (``f_rot = n Omega / 2 pi``).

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
SCAN_STEP = 0.05   #: grid step in ``k b`` of the determinant's sign scan (:func:`annulus_roots`)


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

    The determinant is scanned on a grid of step :data:`SCAN_STEP` in ``k b`` (roots are about pi apart: at least
    3.38 apart for n <= 15 on the paper and hdd35 disks, so a step of 0.05 cannot straddle two) and each sign
    change is refined by Brent's method (to 1e-14; the roots agree with a 0.01 scan to 1.5e-15, at 1/7 the cost).
    """
    roots = []
    lo = 0.05
    while len(roots) < count:
        x = np.arange(lo, lo + 20.0, SCAN_STEP)
        f = _det(n, x / b, a, b, nu)
        for j in np.flatnonzero(f[:-1] * f[1:] < 0):
            roots.append(brentq(lambda t: float(_det(n, t / b, a, b, nu)), x[j], x[j + 1], xtol=1e-14, rtol=1e-15))
            if len(roots) == count:
                break
        lo = x[-1]
        if lo > 400:
            raise RuntimeError(f"annulus roots for n={n}: found only {len(roots)} below k b = 400")
    return tuple(roots)


ROOTS_PER_SCAN = 8  #: roots of one cached scan: a table asking for s = 0..7 of each n scans each n once


def _root(disk, n: int, s: int) -> float:
    """Root ``k b`` of mode (s, n). The scan's roots come in order and do not depend on how many are asked for
    (the same grid, chunk by chunk), so rounding the count up changes no root; it only makes the cached scan
    of ``n`` serve every ``s`` below the next multiple of :data:`ROOTS_PER_SCAN`."""
    count = ROOTS_PER_SCAN * (int(s) // ROOTS_PER_SCAN + 1)
    return annulus_roots(int(n), count, disk.a, disk.b, disk.nu)[int(s)]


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
    k = _root(disk, n, s) / disk.b
    return k**2 * math.sqrt(disk.D / (disk.rho * disk.h)) / (2 * math.pi)


def annulus_mode(disk, n: int, s: int):
    """Exact radial shape ``R(r)`` (a callable, max |R| = 1 on [a, b]) of mode (s, n)."""
    k = _root(disk, n, s) / disk.b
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


# ----------------------------------------------------------------------------
# the spinning clamped-free annulus (rotating frame, centrifugal prestress)
# ----------------------------------------------------------------------------
#: Rayleigh-Ritz degree: the lowest modes agree with the shooting solution to ~1e-10 in omega^2 at degrees
#: 16-18; beyond ~20 round-off in the mass matrix grows (tests/test_exact_spinning.py checks both)
GALERKIN_DEGREE = 18


def spin_stress(disk, omega: float):
    """Centrifugal plane stress of the annulus, ``u(a) = 0``, ``sigma_r(b) = 0`` (paper eqs. 6-7).

    Solves ``d(r sigma_r)/dr - sigma_theta + rho Omega^2 r^2 = 0`` with Hooke's law in plane stress:
    ``u = C1 r + C2 / r - (1 - nu^2) rho Omega^2 r^3 / (8 E)``.

    Parameters
    ----------
    disk : diskxval.case.Disk
    omega : float
        Spin speed [rad/s].

    Returns
    -------
    sigma_r, sigma_theta : callable
        ``r -> stress`` [Pa].

    Example
    -------
    >>> from diskxval.case import load_case
    >>> disk = load_case("paper").disk
    >>> sr, st = spin_stress(disk, 1000.0)
    >>> abs(float(sr(disk.b))) < 1e-6
    True
    """
    a, b, nu, E = disk.a, disk.b, disk.nu, disk.E
    c = (1 - nu**2) * disk.rho * omega**2 / (8 * E)
    # u(a) = C1 a + C2/a - c a^3 = 0;  sigma_r(b) ~ (1+nu) C1 - (1-nu) C2/b^2 - (3+nu) c b^2 = 0
    C1, C2 = np.linalg.solve([[a, 1 / a], [1 + nu, -(1 - nu) / b**2]], [c * a**3, (3 + nu) * c * b**2])
    s = E / (1 - nu**2)

    def sigma_r(r):
        r = np.asarray(r, float)
        return s * ((1 + nu) * C1 - (1 - nu) * C2 / r**2 - (3 + nu) * c * r**2)

    def sigma_t(r):
        r = np.asarray(r, float)
        return s * ((1 + nu) * C1 + (1 - nu) * C2 / r**2 - (1 + 3 * nu) * c * r**2)
    return sigma_r, sigma_t


@lru_cache(maxsize=16)
def _ritz_tables(a: float, b: float, P: int):
    """Gauss points, weights (with the polar r) and the basis with its first two r-derivatives."""
    from numpy.polynomial import legendre as L
    t, wq = L.leggauss(P + 40)                       # the 1/r factors are smooth on [a, b]: Gauss converges fast
    r = a + 0.5 * (b - a) * (t + 1)
    wq = wq * 0.5 * (b - a) * r                      # dr and the polar area weight r
    dt = 2 / (b - a)
    coef = [L.legint(np.eye(P + 1)[k], m=2, lbnd=-1) for k in range(P + 1)]
    f = np.array([L.legval(t, c) for c in coef])
    f1 = np.array([L.legval(t, L.legder(c)) * dt for c in coef])
    f2 = np.array([L.legval(t, L.legder(c, 2)) * dt**2 for c in coef])
    return r, wq, f, f1, f2


@lru_cache(maxsize=4096)
def _omega2_galerkin(disk, n: int, omega: float, P: int = GALERKIN_DEGREE) -> np.ndarray:
    """Rotating-frame omega^2 of harmonic n by Rayleigh-Ritz (weak form), ascending.

    Basis: Legendre polynomials integrated twice from the clamp (``W = W' = 0`` at a, the
    bending energy's ``R''`` is then a Legendre series: well conditioned).  Energy: bending with
    ``kappa_r = R''``, ``kappa_t = R'/r - n^2 R / r^2``, twist ``n (R/r)'`` plus the prestress
    ``h (sigma_r R'^2 + sigma_t n^2 R^2 / r^2)``; the free-edge conditions are natural.
    """
    import scipy.linalg as sla
    nu, h = disk.nu, disk.h
    r, wq, f, f1, f2 = _ritz_tables(disk.a, disk.b, P)
    n2 = n * n
    kr, kt, tw = f2, f1 / r - n2 * f / r**2, n * (f1 / r - f / r**2)
    sr, st = spin_stress(disk, omega)
    ip = lambda u, v, w=1.0: (u * (w * wq)) @ v.T
    K = disk.D * (ip(kr, kr) + ip(kt, kt) + nu * (ip(kr, kt) + ip(kt, kr)) + 2 * (1 - nu) * ip(tw, tw))
    K += h * (ip(f1, f1, sr(r)) + n2 * ip(f, f, st(r) / r**2))
    M = disk.rho * h * ip(f, f)
    sc = 1 / np.sqrt(np.diag(K))                     # unit stiffness diagonal: less round-off in the Cholesky of M
    K, M = sc[:, None] * K * sc[None], sc[:, None] * M * sc[None]
    w2 = np.sort(sla.eigh(K, M, eigvals_only=True))
    w2.setflags(write=False)                         # cached: shared by every caller
    return w2


def _shooting_det(disk, n: int, omega: float, w2: float) -> float:
    """Free-edge determinant of the strong-form ODE integrated from the clamp (DOP853, rtol 1e-13).

    Two solutions start at ``r = a`` with W = W' = 0 and (W'', W''') = (1, 0) or (0, 1);
    ``det [[M_r], [V_r]]`` at ``r = b`` vanishes at an eigenvalue ``omega^2``.
    """
    from scipy.integrate import solve_ivp
    a, b, nu, h, D = disk.a, disk.b, disk.nu, disk.h, disk.D
    rho = disk.rho
    sr, st = spin_stress(disk, omega)
    n2 = n * n

    def rhs(r, y):
        W, W1, W2, W3 = y.reshape(4, -1)
        Sr, St = sr(r), st(r)
        # D L_n^2 W - h (sigma_r W'' + (sigma_r' + sigma_r/r) W') + h sigma_t n^2 W / r^2 = rho h w2 W, where
        # the radial equilibrium (r sigma_r)' = sigma_t - rho Omega^2 r^2 gives sigma_r' + sigma_r / r
        memb = h * (Sr * W2 + (St - rho * omega**2 * r**2) / r * W1 - St * n2 * W / r**2)
        rest = 2 * W3 / r - (1 + 2 * n2) * W2 / r**2 + (1 + 2 * n2) * W1 / r**3 + (n2**2 - 4 * n2) * W / r**4
        W4 = (rho * h * w2 * W + memb) / D - rest
        return np.concatenate([W1, W2, W3, W4])

    y0 = np.array([[0, 0], [0, 0], [1, 0], [0, 1 / (b - a)]], float).ravel()
    sol = solve_ivp(rhs, (a, b), y0, method="DOP853", rtol=1e-13, atol=1e-20, first_step=1e-6 * (b - a))
    W, W1, W2, W3 = sol.y[:, -1].reshape(4, 2)
    moment = W2 + nu * (W1 / b - n2 * W / b**2)
    shear = W3 + W2 / b - (1 + (2 - nu) * n2) * W1 / b**2 + (3 - nu) * n2 * W / b**3
    return float(moment[0] * shear[1] - moment[1] * shear[0])


def _omega2_shooting(disk, n: int, omega: float, s: int) -> float:
    """omega^2 of mode (s, n) as the root of :func:`_shooting_det` (bracket +-0.2 % of a crude estimate)."""
    est = _omega2_galerkin(disk, int(n), float(omega), 10)[s]     # a low-degree estimate only places the bracket
    lo, hi = 0.998 * est, 1.002 * est
    g = lambda x: _shooting_det(disk, n, omega, x)
    if g(lo) * g(hi) > 0:
        raise RuntimeError(f"shooting: no sign change near omega^2 = {est:.6g} for n = {n}, s = {s}")
    return brentq(g, lo, hi, xtol=1e-14 * est, rtol=1e-14)


def spinning_annulus_frequency(disk, n: int, s: int, speed_rpm: float, frame: str = "rotating",
                               method: str = "galerkin") -> float:
    """Frequency [Hz] of mode (s, n) of the spinning clamped-free annulus (disk on a fixed hub).

    In the rotating frame the disk is prestressed by the centrifugal plane stress
    (:func:`spin_stress`); seen from the space-fixed frame each n-diameter mode is a
    forward wave ``f_rot + n Omega / 2 pi`` and a backward wave ``f_rot - n Omega / 2 pi``
    (signed: negative past the critical speed, where the backward wave is seen reflected).

    Parameters
    ----------
    disk : diskxval.case.Disk
    n, s : int
        Nodal diameters and nodal circles.
    speed_rpm : float
        Spin speed [rpm] (no range check: this is a reference, not a model).
    frame : str
        ``"rotating"``, ``"forward"`` or ``"backward"`` (space frame, signed).
    method : str
        ``"galerkin"`` (weak form, Rayleigh-Ritz, default) or ``"shooting"`` (strong form, ODE
        integrated from the clamp, free-edge determinant): two independent methods for the same
        equations, agreeing to ~1e-10.

    Returns
    -------
    float

    Example
    -------
    >>> from diskxval.case import load_case
    >>> disk = load_case("paper").disk
    >>> f0 = spinning_annulus_frequency(disk, 2, 0, 0.0)
    >>> abs(f0 / annulus_frequency(disk, 2, 0) - 1) < 1e-9
    True
    """
    omega = float(speed_rpm) * 2 * math.pi / 60
    if method == "galerkin":
        w2 = _omega2_galerkin(disk, int(n), float(omega))[int(s)]
    elif method == "shooting":
        w2 = _omega2_shooting(disk, int(n), omega, int(s))
    else:
        raise ValueError(f"method = {method!r}: expected galerkin or shooting")
    f_rot = math.sqrt(w2) / (2 * math.pi)
    shift = n * omega / (2 * math.pi)
    return {"rotating": f_rot, "forward": f_rot + shift, "backward": f_rot - shift}[frame]


def annulus_critical_speed(disk, n: int, s: int = 0, method: str = "galerkin", max_rpm: float = 1e6):
    """Critical speed [rpm] of mode (s, n): the backward wave stands still, ``f_rot = n Omega / 2 pi``.

    Found by Brent's method on ``f_rot(Omega) - n Omega / 2 pi`` (relative tolerance 1e-13).

    Parameters
    ----------
    disk : diskxval.case.Disk
    n, s : int
    method : str
        As for :func:`spinning_annulus_frequency`.
    max_rpm : float
        Search limit.

    Returns
    -------
    float or None
        ``None`` when the backward wave never reaches 0 Hz below ``max_rpm`` (n = 0 always,
        n = 1 for the clamped annulus: its rotating frequency stays above Omega).

    Example
    -------
    >>> from diskxval.case import load_case
    >>> round(annulus_critical_speed(load_case("paper").disk, 2))   # doctest: +SKIP
    """
    if n == 0:
        return None
    g = lambda rpm: spinning_annulus_frequency(disk, n, s, rpm, "backward", method)
    lo = 0.0
    hi = 60 * spinning_annulus_frequency(disk, n, s, 0.0) / n   # the unstiffened estimate: g(hi) < g(0)
    while hi <= max_rpm:
        ghi = g(hi)
        if ghi < 0:
            return brentq(g, lo, hi, xtol=1e-10, rtol=1e-13)
        lo, hi = hi, 1.5 * hi
    return None


# ----------------------------------------------------------------------------
# Levy solutions: rectangle simply supported on x = 0 and x = La (issue 14)
# ----------------------------------------------------------------------------
def _levy_rows(kind: str, eta: float, alpha: float, k: float, beta: float, nu: float) -> np.ndarray:
    """Boundary rows at ``eta`` of ``Y = [Ch, Sh, C, S]`` (the four solutions of the Levy ODE).

    ``Ch = cosh(p eta)/cosh(p beta)``, ``Sh = sinh(p eta)/cosh(p beta)`` with ``p^2 = k^2 + alpha^2``;
    ``C = cos(q eta)``, ``S = sin(q eta)/q`` with ``q^2 = k^2 - alpha^2`` (cosh/sinh for ``q^2 < 0``):
    entire in ``q^2``, so the determinant is smooth through ``k = alpha``.
    """
    p = math.sqrt(k * k + alpha * alpha)
    q2 = k * k - alpha * alpha
    e = math.cosh(p * beta)
    ch, sh = math.cosh(p * eta) / e, math.sinh(p * eta) / e
    if q2 >= 0:
        q = math.sqrt(q2)
        c, s = math.cos(q * eta), (math.sin(q * eta) / q if q > 0 else eta)
    else:
        q = math.sqrt(-q2)
        c, s = math.cosh(q * eta), math.sinh(q * eta) / q
    # derivatives 0..3: Ch' = p Sh, Sh' = p Ch, C' = -q2 S, S' = C
    d = np.array([[ch, sh, c, s],
                  [p * sh, p * ch, -q2 * s, c],
                  [p * p * ch, p * p * sh, -q2 * c, -q2 * s],
                  [p**3 * sh, p**3 * ch, q2 * q2 * s, -q2 * c]])
    if kind == "C":
        return d[[0, 1]]
    if kind == "S":
        return d[[0, 2]]
    if kind == "F":   # M_y = 0: Y'' - nu a^2 Y;  V_y = 0: Y''' - (2 - nu) a^2 Y'
        return np.vstack([d[2] - nu * alpha**2 * d[0], d[3] - (2 - nu) * alpha**2 * d[1]])
    raise ValueError(f"edge {kind!r}: expected S, C or F")


def _levy_det(k, alpha, beta, edge0, edge1, nu):
    """Frequency determinant of the y-edges ``edge0`` (y = 0, eta = -beta) and ``edge1`` (y = Lb)."""
    mat = np.vstack([_levy_rows(edge0, -beta, alpha, k, beta, nu), _levy_rows(edge1, beta, alpha, k, beta, nu)])
    return float(np.linalg.det(mat / np.abs(mat).max(axis=1, keepdims=True)))  # positive row scaling keeps the sign


def levy_plate_frequencies(plate, fmax: float, step: float = 2e-3) -> list:
    """Natural frequencies [Hz] up to ``fmax`` of a rectangle simply supported on ``x = 0, La``.

    Levy's solution (Leissa, *Vibration of Plates*, NASA SP-160, §4.2):
    ``w = sin(m pi x / La) Y(y)``, ``Y'''' - 2 alpha^2 Y'' + alpha^4 Y = k^4 Y``,
    ``alpha = m pi / La``, ``omega = k^2 sqrt(D / rho h)``; the edges ``y = 0`` and ``y = Lb``
    (``plate.edges[1]``, ``[3]``: S, C or F) give a 4x4 determinant in ``k``, scanned in steps of
    ``step`` times ``pi / Lb`` and refined by Brent's method.  Independent of both models.

    Parameters
    ----------
    plate : diskxval.case.Baseplate
        ``edges[0] == edges[2] == "S"``.
    fmax : float
        Highest frequency wanted [Hz].
    step : float
        Scan step in units of ``pi / Lb`` (roots of one ``m`` are about that far apart).

    Returns
    -------
    list of float
        Ascending frequencies [Hz] (rigid-body modes excluded).

    Example
    -------
    >>> from diskxval.case import load_case
    >>> plate = load_case("paper", ["baseplate.edges=SSSS"]).baseplate
    >>> f = levy_plate_frequencies(plate, 1100.0)
    >>> [round(x, 6) for x in f] == [round(ss_plate_frequency(plate, 1, 1), 6), round(ss_plate_frequency(plate, 2, 1), 6)]
    True
    """
    e = plate.edges
    if e[0] != "S" or e[2] != "S":
        raise ValueError(f"edges = {e!r}: Levy's solution needs x = 0 and x = La simply supported")
    c = math.sqrt(plate.D / (plate.rho * plate.h))
    kmax = math.sqrt(2 * math.pi * fmax / c)
    beta = 0.5 * plate.Lb
    out = []
    m = 1
    while m * math.pi / plate.La < kmax * 1.0001:
        alpha = m * math.pi / plate.La
        # the free-edge strip mode lies just below k = alpha; nothing lies below 0.5 alpha
        ks = np.arange(0.5 * alpha, kmax * 1.0001 + step * math.pi / plate.Lb, step * math.pi / plate.Lb)
        f = [_levy_det(k, alpha, beta, e[1], e[3], plate.nu) for k in ks]
        for j in range(len(ks) - 1):
            if f[j] == 0.0 or f[j] * f[j + 1] < 0:
                k = ks[j] if f[j] == 0.0 else brentq(_levy_det, ks[j], ks[j + 1],
                                                      args=(alpha, beta, e[1], e[3], plate.nu), xtol=1e-15, rtol=1e-15)
                fk = k * k * c / (2 * math.pi)
                if fk <= fmax:
                    out.append(fk)
        m += 1
    return sorted(out)
