"""The spinning clamped-free annulus reference (diskxval.exact), checked against independent methods."""
import math

import numpy as np
import pytest

from diskxval.case import load_case
from diskxval.exact import (annulus_critical_speed, annulus_frequency, spin_stress,
                            spinning_annulus_frequency, _omega2_galerkin)


@pytest.fixture(scope="module")
def disk():
    return load_case("paper").disk


def test_spin_stress_satisfies_equilibrium_and_boundary_conditions(disk):
    omega = 2 * math.pi * 20000 / 60
    sr, st = spin_stress(disk, omega)
    r = np.linspace(disk.a, disk.b, 2001)
    # radial equilibrium d(r sigma_r)/dr - sigma_t + rho Omega^2 r^2 = 0 by central differences (error ~ dr^2,
    # 1e-6 of the inertia term rho Omega^2 r^2 at this step)
    d = np.gradient(r * sr(r), r)[1:-1]
    res = d - st(r)[1:-1] + disk.rho * omega**2 * r[1:-1] ** 2
    assert np.max(np.abs(res)) < 1e-6 * disk.rho * omega**2 * disk.b**2
    # traction-free rim, and the clamp u(a) = 0: plane-stress u = r (sigma_t - nu sigma_r) / E vanishes at a
    scale = disk.rho * omega**2 * disk.b**2
    assert abs(float(sr(disk.b))) < 1e-12 * scale
    assert abs(float(disk.a * (st(disk.a) - disk.nu * sr(disk.a)) / disk.E)) < 1e-15 * disk.b


def test_rayleigh_ritz_at_rest_matches_the_bessel_solution(disk):
    # the Bessel-determinant roots (annulus_frequency) are built from neither method; the degree-18
    # integrated-Legendre basis is measured at <= 2e-10 of them (round-off), 2e-9 allows x10
    for n in range(4):
        for s in range(2):
            f = spinning_annulus_frequency(disk, n, s, 0.0)
            assert f == pytest.approx(annulus_frequency(disk, n, s), rel=2e-9)


def test_shooting_and_rayleigh_ritz_agree_at_speed(disk):
    # strong form (ODE from the clamp, free-edge determinant) vs weak form (energy, natural free edge):
    # measured differences <= 6e-10 at 20000 rpm; the reference is claimed to 1e-8
    for n, s in [(0, 0), (1, 0), (2, 0), (3, 0), (2, 1)]:
        fg = spinning_annulus_frequency(disk, n, s, 20000.0, method="galerkin")
        fs = spinning_annulus_frequency(disk, n, s, 20000.0, method="shooting")
        assert fg == pytest.approx(fs, rel=1e-8)
        # membrane stiffening raises every rotating-frame frequency (by 10-40 % at 20000 rpm for s = 0)
        assert fg > spinning_annulus_frequency(disk, n, s, 0.0) * 1.05 if s == 0 else True


def test_rayleigh_ritz_is_converged(disk):
    omega = 2 * math.pi * 30000 / 60
    for n in (0, 2, 4):
        w_16, w_18 = _omega2_galerkin(disk, n, omega, 16)[:3], _omega2_galerkin(disk, n, omega, 18)[:3]
        # exponential convergence down to round-off: the lowest three omega^2 move by <= 4e-10 (measured)
        # between degrees 16 and 18, so the frequencies are converged to ~2e-10 (claimed: 1e-8)
        assert np.max(np.abs(w_18 / w_16 - 1)) < 2e-9


def test_space_frame_waves_and_critical_speeds(disk):
    f_rot = spinning_annulus_frequency(disk, 2, 0, 10000.0)
    shift = 2 * 10000 / 60
    # Eulerian waves: exactly f_rot +- n Omega / 2 pi (definition; the tests of the models rely on it)
    assert spinning_annulus_frequency(disk, 2, 0, 10000.0, "forward") == pytest.approx(f_rot + shift, rel=1e-15)
    assert spinning_annulus_frequency(disk, 2, 0, 10000.0, "backward") == pytest.approx(f_rot - shift, rel=1e-15)
    c2, c3 = annulus_critical_speed(disk, 2), annulus_critical_speed(disk, 3)
    # paper disk: 25216.876 and 26521.151 rpm (Rayleigh-Ritz); inside the default speed range
    assert 25000 < c2 < 25500 and 26300 < c3 < 26800 and case_max_rpm() >= 40000
    # independent check: the *shooting* backward frequency at the Rayleigh-Ritz critical speed is zero
    # relative to the wave speed n Omega / 2 pi (measured 2e-10; 1e-8 is the reference's claim)
    for n, c in ((2, c2), (3, c3)):
        fb = spinning_annulus_frequency(disk, n, 0, c, "backward", method="shooting")
        assert abs(fb) < 1e-8 * n * c / 60
    # no critical speed for n = 0 and n = 1: their rotating frequencies stay above n Omega
    assert annulus_critical_speed(disk, 0) is None and annulus_critical_speed(disk, 1) is None


def case_max_rpm():
    from diskxval.case import Speeds
    return Speeds().max_rpm
