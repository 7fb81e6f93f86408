"""The exact references themselves, checked against things they were not built from."""
import math

import numpy as np
import pytest

from diskxval.case import load_case
from diskxval.exact import annulus_frequency, annulus_mode, ss_plate_frequency


def test_annulus_mode_satisfies_the_plate_equation_and_boundary_conditions():
    disk = load_case("paper").disk
    nu = disk.nu
    for n, s in [(0, 0), (2, 1), (3, 0)]:
        R = annulus_mode(disk, n, s)
        k = math.sqrt(2 * math.pi * annulus_frequency(disk, n, s) / math.sqrt(disk.D / (disk.rho * disk.h)))
        # local polynomial fits give derivatives independent of exact.py's Bessel algebra;
        # degree 10 over 15 % of the span is accurate to ~1e-6 relative for these smooth shapes
        def derivs(x0, lo, hi):
            x = np.linspace(lo, hi, 60)
            p = np.polynomial.Polynomial.fit(x, R(x), 10)
            return [p.deriv(m)(x0) for m in range(5)]
        span = disk.b - disk.a
        rm = disk.a + 0.5 * span
        w, w1, w2, w3, w4 = derivs(rm, rm - 0.1 * span, rm + 0.1 * span)
        # plate equation  (d2 + d/r/r - n^2/r^2)^2 W = k^4 W  at an interior point
        bih = (w4 + 2 * w3 / rm - (1 + 2 * n**2) * w2 / rm**2 + (1 + 2 * n**2) * w1 / rm**3
               + (n**4 - 4 * n**2) * w / rm**4)
        assert abs(bih - k**4 * w) < 1e-4 * k**4 * max(abs(w), 0.1)
        b = disk.b
        w, w1, w2, w3, _ = derivs(b, b - 0.15 * span, b)
        moment = w2 + nu * (w1 / b - n**2 * w / b**2)
        lap_r = w3 + w2 / b - w1 / b**2 - n**2 * w1 / b**2 + 2 * n**2 * w / b**3
        shear = lap_r - (1 - nu) * n**2 * (w1 / b**2 - w / b**3)
        # free edge: moment and Kirchhoff shear vanish relative to their natural scales k^2, k^3
        assert abs(moment) < 1e-4 * k**2
        assert abs(shear) < 1e-3 * k**3
        # clamped at a: W(a) = 0 to round-off relative to max |W| = 1
        assert abs(R(disk.a)) < 1e-9
        # nodal circles: s sign changes between a and b
        q = R(np.linspace(disk.a + 1e-4, disk.b, 400))
        assert np.count_nonzero(np.diff(np.sign(q))) == s


def test_annulus_roots_ordered_by_circles():
    disk = load_case("paper").disk
    for n in range(4):
        f = [annulus_frequency(disk, n, s) for s in range(3)]
        assert f[0] < f[1] < f[2]


def test_ss_plate_frequency_solves_the_plate_equation():
    # checked against the plate equation, not the formula: the mode w = sin(m pi x/La) sin(n pi y/Lb)
    # must satisfy D lap^2 w = rho h omega^2 w, with omega from ss_plate_frequency.  The biharmonic is
    # taken by central finite differences (step 1e-3 of the plate: truncation ~1e-6, round-off of the
    # fourth difference ~1e-5; measured 2e-6 to 1.4e-5), so 1e-4 holds and a wrong factor (2 pi, D,
    # rho h, a half-wave count) fails by far.
    plate = load_case("paper").baseplate
    La, Lb, D, rho_h = plate.La, plate.Lb, plate.D, plate.rho * plate.h
    dx = 1e-3 * min(La, Lb)
    for m, n in [(1, 1), (2, 1), (1, 3), (4, 2)]:
        w = lambda x, y: np.sin(m * np.pi * x / La) * np.sin(n * np.pi * y / Lb)  # noqa: E731
        lap = lambda f: (lambda x, y: (f(x + dx, y) + f(x - dx, y) + f(x, y + dx) + f(x, y - dx)  # noqa: E731
                                       - 4 * f(x, y)) / dx**2)
        x0, y0 = 0.37 * La / m, 0.29 * Lb / n  # inside the first half-wave, away from nodal lines
        omega = 2 * math.pi * ss_plate_frequency(plate, m, n)
        assert D * lap(lap(w))(x0, y0) == pytest.approx(rho_h * omega**2 * w(x0, y0), rel=1e-4)
