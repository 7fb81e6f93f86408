"""Reduced model, disk alone: bases, membrane stress, exact references, frames."""
import math

import numpy as np
import pytest

from diskxval import reduced
from diskxval import CaseError, load_case
from diskxval import exact
from diskxval.reduced.membrane import radial_displacement, stresses


def _per_harmonic(model, omega=0.0):
    """Sorted frequencies [Hz] of each disk harmonic n (the disk groups are one per n)."""
    a = model.assembly
    out = {}
    for g, gs in zip(a.groups, model.solver.solvers):
        n = a.disk.dofs[g[0]].n
        out[n] = np.sort(gs.solve(omega)[0].imag) / (2 * math.pi)
    return out


def test_radial_basis_converges_to_bessel_annulus():
    # 12 Jacobi functions per n: the Ritz error decays exponentially (measured 1.6e-10 for (0,0) up to
    # 6.2e-8 for (1,3)), so 3e-7; a wrong energy term or material constant fails at once.
    case = load_case("paper", ["reduced.radial=12", "reduced.diameters=3"])
    f = _per_harmonic(reduced.build(case, "disk"))
    for n in range(4):
        modes = f[n] if n == 0 else f[n][::2]  # n >= 1: cos/sin pairs
        for s in range(2):
            ref = exact.annulus_frequency(case.disk, n, s)
            assert modes[s] == pytest.approx(ref, rel=3e-7)
            assert modes[s] >= ref * (1 - 1e-9)  # Ritz: from above (round-off margin)


def test_paper_radial_function_meets_natural_bcs():
    # the paper's R_n (eq. 20) must be a comparison function: zero moment and Kirchhoff shear at b
    # (to round-off, 1e-9 of the typical term), clamped at a, normalised R_n(b) = 1.
    from diskxval.reduced.disk_basis import RadialSet
    d = load_case("paper").disk
    for n in range(4):
        rs = RadialSet(d, n, 1)
        c = rs.paper
        poly = np.polynomial.Polynomial([(d.a / d.b) ** 2, -2 * d.a / d.b, 1.0]) * np.polynomial.Polynomial(c)
        R = [poly.deriv(k)(1.0) for k in range(4)]
        nu, n2 = d.nu, n * n
        moment = R[2] + nu * (R[1] - n2 * R[0])
        shear = R[3] + R[2] - R[1] - n2 * R[1] + 2 * n2 * R[0] - (1 - nu) * n2 * (R[1] - R[0])
        scale = max(abs(v) for v in R)
        assert abs(moment) < 1e-9 * scale and abs(shear) < 1e-9 * scale
        assert R[0] == pytest.approx(1.0, abs=1e-12)
        assert abs(poly(d.a / d.b)) < 1e-14 and abs(poly.deriv(1)(d.a / d.b)) < 1e-13


def test_membrane_closed_form_solves_eq6():
    # eq. 6 residual by finite differences (step 1e-6 b: truncation ~1e-9 relative), BCs to round-off
    d = load_case("paper").disk
    om = 1000.0
    r = np.linspace(d.a * 1.01, d.b * 0.99, 50)
    sr, st = stresses(d, om, r)
    eps = 1e-6 * d.b
    dsr = (stresses(d, om, r + eps)[0] - stresses(d, om, r - eps)[0]) / (2 * eps)
    resid = dsr + (sr - st) / r + d.rho * om**2 * r
    assert np.max(np.abs(resid)) < 1e-6 * d.rho * om**2 * d.b
    assert abs(radial_displacement(d, om, d.a)) < 1e-18
    assert abs(stresses(d, om, d.b)[0]) < 1e-9 * d.rho * om**2 * d.b**2


def test_space_frame_is_rotating_frame_plus_minus_n_omega():
    # docs/physics.md 3.3: exact algebraic identity of the Eulerian disk, so only round-off
    # (1e-9 relative) separates the two computations.
    case = load_case("paper", ["reduced.radial=4", "reduced.diameters=3"])
    model = reduced.build(case, "disk")
    rpm = 8000.0
    om = case.omega(rpm)
    space = np.sort(model.eigen(rpm)[0].imag)
    lam_r, V_r = model.eigen(rpm, frame="rotating")
    a = model.assembly
    harm = np.array([d.n for d in a.disk.dofs])
    expect = []
    for j, lam in enumerate(lam_r):
        n = harm[np.argmax(np.abs(V_r[:, j]))]
        w = lam.imag
        expect += [w] if n == 0 else [abs(w - n * om), w + n * om]
    expect = np.sort(expect)
    # each rotating-frame cos/sin pair gives the same two waves: keep one copy of each
    uniq = np.array([x for i, x in enumerate(expect) if i == 0 or abs(x - expect[i - 1]) > 1e-6 * x])
    space_u = np.array([x for i, x in enumerate(space) if i == 0 or abs(x - space[i - 1]) > 1e-6 * x])
    assert len(uniq) == len(space_u)
    np.testing.assert_allclose(space_u, uniq, rtol=1e-9)
    # membrane stiffening raises the rotating-frame frequencies (sanity, not a tolerance)
    assert np.all(np.sort(lam_r.imag) > np.sort(model.eigen(0.0)[0].imag))


def test_rotating_frame_only_for_disk_and_bad_system():
    case = load_case("paper-fit")
    with pytest.raises(CaseError):
        reduced.build(case, "spindle")
    with pytest.raises(CaseError):
        reduced.build(case, "rotor").matrices(1000.0, frame="rotating")
