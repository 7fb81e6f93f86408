"""The Legendre plate basis (reduced.plate_basis = "legendre", issue 14) against exact plate solutions.

References are independent of the basis: the SSSS closed form, Levy's solutions for plates simply
supported on x = 0, La (diskxval.exact.levy_plate_frequencies, its own 4x4 determinant), and for
CCCC, which has no closed form, a converged FE run stated below.
"""
import math

import numpy as np
import pytest

from diskxval import reduced
from diskxval import exact, load_case
from diskxval.reduced.c1_space import C1Space
from diskxval.reduced.plate_ritz import legendre_functions
from diskxval.reduced.polynomials import gauss_legendre


def _plate_hz(edges, P, extra=()):
    case = load_case("paper", [f"baseplate.edges={edges}", f"reduced.plate_modes={P}", *extra])
    f = np.sort(reduced.build(case, "base").eigen(0.0)[0].imag) / (2 * math.pi)
    return case, f[f > 1.0]   # rigid-body modes (free plates) sit at round-off


@pytest.mark.parametrize("left,right", [("C", "C"), ("S", "C"), ("F", "F"), ("C", "F"), ("S", "S")])
def test_legendre_functions_orthonormal_and_admissible(left, right):
    # the Jacobi weight is the square of the edge factor: orthonormal to round-off (1e-12), and the
    # edge conditions (S: X = 0; C: X = X' = 0) hold exactly (1e-12 of the functions' size)
    s, w = gauss_legendre(0.0, 1.0, 40)
    X = legendre_functions(left, right, 30, s)
    np.testing.assert_allclose((X * w) @ X.T, np.eye(30), atol=1e-12)
    for end, kind in ((0.0, left), (1.0, right)):
        for order in {"S": (0,), "C": (0, 1), "F": ()}[kind]:
            vals = legendre_functions(left, right, 30, np.array([end]), order)
            big = np.abs(legendre_functions(left, right, 30, np.array([0.3]), order)).max()
            assert np.abs(vals).max() < 1e-12 * big


def test_c1_space_is_c1_and_holds_polynomials():
    # C1 across the knots: at k -+ 1e-15 value and slope differ by < 1e-8 of their size (a jump would
    # be O(1); continuity leaves |f''| 2e-15 ~ 1e-10); a cubic meeting the clamp is
    # reproduced exactly by least squares (the space holds every admissible polynomial of its degree)
    sp = C1Space([0.0, 0.31, 0.45, 1.0], 10, "C", "F")
    for k in (0.31, 0.45):
        for order in (0, 1):
            jump = sp(np.array([k - 1e-15]), order) - sp(np.array([k + 1e-15]), order)
            assert np.abs(jump).max() < 1e-8 * np.abs(sp(np.array([k]), order)).max()
    s, w = sp.rule(12)
    target = s**2 * (1 + 3 * s)           # clamped at s = 0: value and slope zero
    c = np.linalg.lstsq((sp(s) * np.sqrt(w)).T, target * np.sqrt(w), rcond=None)[0]
    xs = np.linspace(0, 1, 17)
    np.testing.assert_allclose(c @ sp(xs), xs**2 * (1 + 3 * xs), atol=1e-12)


def test_ssss_plate_exact():
    # polynomials are not the sines, but the Ritz values converge exponentially: 120 functions
    # put the six lowest within 1e-6 of the closed form (measured <= 2.3e-11)
    case, f = _plate_hz("SSSS", 120)
    ref = sorted(exact.ss_plate_frequency(case.baseplate, m, n) for m in range(1, 8) for n in range(1, 8))
    np.testing.assert_allclose(f[:6], ref[:6], rtol=1e-6)
    assert np.all(f[:6] >= np.array(ref[:6]) * (1 - 1e-10))   # Ritz: from above (round-off 1e-10)


@pytest.mark.parametrize("edges", ["SCSC", "SFSF", "SCSF"])
def test_levy_plates_to_1e_6(edges):
    # Levy solutions (clamped, free and mixed y-edges): the five lowest within 1e-6 at 120 functions
    # (measured <= 8.4e-10); free edges need no special functions in the Legendre basis
    case, f = _plate_hz(edges, 120)
    ref = exact.levy_plate_frequencies(case.baseplate, 1.05 * f[4])
    np.testing.assert_allclose(f[:5], ref[:5], rtol=1e-6)
    assert np.all(f[:5] >= np.array(ref[:5]) * (1 - 1e-10))   # Ritz: from above (round-off 1e-10)


def test_cccc_plate_against_converged_fe():
    # CCCC has no closed form.  Reference: the FE model (Argyris quintics) of this plate,
    # `fem.build(load_case("paper", ["fem.mesh_size=1e-3"]), "base").solve(0.0)` (2026-12-16, 35807 DOFs):
    # the 2 mm mesh differs from these by <= 1e-8, so they are converged far below the asserted 1e-6.
    # The Legendre basis at 160 functions: measured <= 1e-7 on the five lowest.
    fe_1mm = [970.8110994, 1576.4410921, 2323.1294749, 2583.2025492, 2883.3374038]
    _, f = _plate_hz("CCCC", 160)
    np.testing.assert_allclose(f[:5], fe_1mm, rtol=1e-6)


def test_free_plate_rigid_modes_and_identity_mass():
    # FFFF: three rigid-body modes at zero (round-off: 1e-6 of the first elastic one); the static foot
    # shapes are made M-orthonormal, so M_B = rho h La Lb I to round-off (1e-12)
    case = load_case("paper", ["baseplate.edges=FFFF"])
    model = reduced.build(case, "full")
    f = np.sort(reduced.build(case, "base").eigen(0.0)[0].imag)
    assert np.all(f[:3] < 1e-6 * f[3]) and f[3] > 0
    p = case.baseplate
    Mb = model.assembly.plate.M
    np.testing.assert_allclose(Mb / (p.rho * p.h * p.La * p.Lb), np.eye(Mb.shape[0]), atol=1e-12)
    assert model.assembly.plate.names[-3:] == ["static w", "static w_x", "static w_y"]


def test_static_shapes_carry_the_foot_flexibility():
    # the foot's static flexibility (diagonal of B K^-1 B^T, B = foot averages of w, w_x, w_y) is the
    # rich space's for any plate_modes >= 4: 40 and 200 DOFs agree to 1e-5 (measured 1.0e-6).  The beam
    # products, an independent basis, approach it from below (Ritz: too stiff) -- 1.8 % short in
    # rotation at 60 modes, 0.7 % at 200 (measured) -- which is the issue-14 error of the old default.
    case = load_case("paper")
    j = case.joint

    def flex(P, basis="legendre"):
        c = case.with_overrides([f"reduced.plate_modes={P}", f"reduced.plate_basis={basis}"])
        pb = reduced.build(c, "base").assembly.plate
        B = pb.patch_average(j.xi, j.zeta, j.foot)
        return np.diag(B @ np.linalg.solve(pb.K, B.T))

    leg40, leg200 = flex(40), flex(200)
    beam60, beam200 = flex(60, "beam"), flex(200, "beam")
    np.testing.assert_allclose(leg40, leg200, rtol=1e-5)
    assert np.all(beam60 < beam200) and np.all(beam200 < leg40)
    assert np.all(leg40 / beam200 - 1 < 1e-2) and np.max(leg40 / beam60 - 1) > 1e-2
