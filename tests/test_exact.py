"""The exact references themselves, checked against things they were not built from."""
import math

import numpy as np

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


def test_ss_plate_closed_form_scaling():
    plate = load_case("paper").baseplate
    # omega ~ h (D/(rho h) ~ h^2): doubling h doubles every frequency, to round-off
    f1 = ss_plate_frequency(plate, 2, 1)
    thick = type(plate)(**{**plate.__dict__, "h": 2 * plate.h})
    assert math.isclose(ss_plate_frequency(thick, 2, 1), 2 * f1, rel_tol=1e-12)
    # square plate symmetry: (1,2) == (2,1)
    square = type(plate)(**{**plate.__dict__, "Lb": plate.La})
    assert math.isclose(ss_plate_frequency(square, 1, 2), ss_plate_frequency(square, 2, 1), rel_tol=1e-14)
