"""Reduced model, rotor and full systems: coupling physics of paper section 3."""
import math

import numpy as np
import pytest

from diskxval import reduced
from diskxval import load_case
from diskxval.reduced.energy import kinetic_shares


def _f(model, rpm=0.0):
    return np.sort(model.eigen(rpm)[0].imag) / (2 * math.pi)


def _axial_rocking(model, case, rpm, band=(420.0, 445.0)):
    """(frequency, axial share, rocking share) of the modes in a band, by frequency."""
    lam, V = model.eigen(rpm)
    e = kinetic_shares(model.assembly, case, V)
    e = e / e.sum(1, keepdims=True)
    f = lam.imag / (2 * math.pi)
    o = [i for i in np.argsort(f) if band[0] < f[i] < band[1]]
    return [(f[i], e[i, 2], e[i, 1]) for i in o]


def test_centre_pivot_decouples_axial_and_rocking():
    # Paper section 3: with the pivot at xi = La/2, zeta = Lb/2 symmetric plate modes have no slope
    # and antisymmetric ones no deflection at the foot, so z and the tilts never mix.  On a 0.5 mm
    # CCCC plate the forward rocking branch (rising) meets the axial one (~432 Hz) near 1225 rpm:
    # centred, the branches *cross* (order flips, gap < 0.5 Hz at 1225 rpm) and every mode stays
    # pure (min(axial, rocking) share < 1e-12, round-off); off-centre (the paper's foot) they veer
    # (gap > 2 Hz everywhere) and mix (both shares > 1e-3 near the veering).
    over = ["reduced.radial=4", "reduced.plate_modes=30", "baseplate.h=0.5e-3"]
    case = load_case("paper", over + ["joint.xi=37e-3"])
    model = reduced.build(case, "full")
    order = {}
    for rpm in (1000.0, 1200.0, 1225.0, 1250.0, 1500.0):
        modes = _axial_rocking(model, case, rpm)
        assert len(modes) == 2 and max(min(a, r) for _, a, r in modes) < 1e-12
        order[rpm] = [a > r for _, a, r in modes]  # True = axial-type
        if rpm == 1225.0:
            assert abs(modes[1][0] - modes[0][0]) < 0.5
    assert order[1000.0] == [False, True] and order[1500.0] == [True, False]  # crossed
    off_case = load_case("paper", over + ["joint.xi=26.5e-3"])
    off = reduced.build(off_case, "full")
    gaps, mix = [], []
    for rpm in np.arange(1000.0, 1751.0, 50.0):
        modes = _axial_rocking(off, off_case, rpm)
        gaps.append(modes[1][0] - modes[0][0])
        mix.append(min(min(a, r) for _, a, r in modes))
    assert min(gaps) > 2.0 and max(mix) > 1e-3


def test_thick_plate_tends_to_rigid_base():
    # Table 4 / Fig. 5: h_B = 10 mm makes the plate ~25x stiffer per unit area than 0.4 mm cubed;
    # the remaining foot compliance moves the rotor modes by ~4e-5, so 2e-4 is the bound, and
    # the gap must shrink monotonically with thickness.
    case = load_case("paper", ["reduced.radial=4", "reduced.plate_modes=30"])
    fr = _f(reduced.build(case, "rotor"))[:10]
    gaps = []
    for h in (0.4e-3, 2e-3, 10e-3):
        ff = _f(reduced.build(case.with_overrides([f"baseplate.h={h}"]), "full"))
        gaps.append(max(abs(ff[np.argmin(abs(ff - x))] / x - 1) for x in fr))
    assert gaps[0] > gaps[1] > gaps[2]
    assert gaps[2] < 2e-4


def _rocking(case):
    """Lowest frequency of the full system (the backward/y-rocking branch, Table 4)."""
    return _f(reduced.build(case, "full"))[0]


def test_rocking_converges_with_finite_foot_and_not_with_point():
    # docs/physics.md 6: with a 10 mm foot, doubling the plate modes 100 -> 200 changes the
    # rocking frequency by < 0.05 % and each doubling changes it less; with a point foot a
    # moment on a Kirchhoff plate has no finite stiffness, so it keeps falling by > 0.5 % per doubling.
    base = load_case("paper", ["reduced.radial=3", "reduced.plate_basis=beam"])  # the beam basis's mode-count behaviour
    foot = [_rocking(base.with_overrides([f"reduced.plate_modes={P}", "joint.foot=10e-3"])) for P in (25, 50, 100, 200)]
    point = [_rocking(base.with_overrides([f"reduced.plate_modes={P}", "joint.foot=0.0"])) for P in (25, 50, 100, 200)]
    d_foot = -np.diff(foot)
    d_point = -np.diff(point)
    assert np.all(d_foot > -1e-9 * foot[0])            # Ritz: monotone from above
    assert d_foot[-1] < 5e-4 * foot[-1] and d_foot[-1] < d_foot[0]
    assert np.all(d_point > 5e-3 * point[-1])
    assert point[-1] < foot[-1]


def test_forward_whirl_rises_backward_falls():
    # eq. 15 gyroscopics: the rocking pair splits; forward rises, backward falls with speed.
    # Labels come from make_modes (observed field); the change at 3000 rpm is ~15 Hz (>> 0.1 Hz).
    case = load_case("paper", ["reduced.radial=4"])
    model = reduced.build(case, "rotor")
    m0 = model.solve(0.0)
    pair0 = [i for i, l in enumerate(m0.labels) if l.n == 1]
    f_rock0 = m0.frequency_hz[pair0[0]]
    f_hub0 = m0.frequency_hz[[i for i in pair0 if m0.labels[i].part == "rocking"][0]]
    for rpm in (1500.0, 3000.0):
        m = model.solve(rpm)
        fw = [m.frequency_hz[i] for i, l in enumerate(m.labels) if l.n == 1 and l.whirl == "forward"]
        bw = [m.frequency_hz[i] for i, l in enumerate(m.labels) if l.n == 1 and l.whirl == "backward"]
        # lowest (disk-dominated) rocking pair
        assert min(fw) > f_rock0 + 0.1 and min(bw) < f_rock0 - 0.1
        # hub rocking pair (part = rocking, ~1.9 kHz)
        hub = [(m.frequency_hz[i], l.whirl) for i, l in enumerate(m.labels) if l.n == 1 and l.part == "rocking"]
        assert any(f > f_hub0 + 0.1 for f, w in hub if w == "forward")
        assert any(f < f_hub0 - 0.1 for f, w in hub if w == "backward")


def test_rigid_rocking_without_disk_flexibility():
    # a very stiff disk (E x 1e5) leaves the rigid rotor: rocking at sqrt(k_theta / I_t,total)/2pi
    # (eq. 1) and axial at sqrt(k_z / m_total)/2pi; the residual disk flexibility leaves -2e-5 and -8e-5
    # (measured), so 3e-4: a 1 % error in k_theta, k_z, I_t or the mass (5e-3 in frequency) fails
    from diskxval import exact
    case = load_case("paper", ["disk.E=2.5e14", "reduced.radial=2", "reduced.diameters=1"])
    f = _f(reduced.build(case, "rotor"))
    r = case.rotor
    rock = exact.rigid_rocking_frequency(r.k_theta, r.It)
    axial = math.sqrt(r.kz / r.mass) / (2 * math.pi)
    assert f[np.argmin(abs(f - rock))] == pytest.approx(rock, rel=3e-4)
    assert f[np.argmin(abs(f - axial))] == pytest.approx(axial, rel=3e-4)


def test_paper_settings_are_converged():
    # the embedded `paper` settings (radial 8, 60 plate modes, 10 mm foot) must sit within 0.1 %
    # of a much richer model (radial 10, 160 plate modes) for the Table-4 modes (all below 700 Hz,
    # measured gap <= 3.3e-4), and within 0.5 % for the plate-coupled rocking modes near 1 kHz
    # (measured 1.7e-3 and 3.2e-3: the slow tail of the foot-patch coupling, docs/reduced.md 5).
    case = load_case("paper")
    f = _f(reduced.build(case, "full"))
    rich = _f(reduced.build(case.with_overrides(["reduced.radial=10", "reduced.plate_modes=160"]), "full"))
    low, mid = f < 700.0, f < 1100.0
    np.testing.assert_allclose(f[low], rich[:low.sum()], rtol=1e-3)
    np.testing.assert_allclose(f[mid], rich[:mid.sum()], rtol=5e-3)
    assert np.all(rich[:mid.sum()] <= f[mid] * (1 + 1e-12))  # Ritz: richer is lower


def test_rigid_rotor_gyroscopic_whirl_frequencies():
    # eq. 15 with the disk's own share (physics.md): a stiff disk leaves the rigid rotor
    # I_t w^2 -+ I_p Omega w - k_theta = 0 with the *total* I_p, I_t; the residual disk flexibility
    # (E x 1e5: measured 2e-5 at rest; -1.6e-5 / -2.7e-5 at 10000 rpm now that the hub reaction term is in,
    # tests/test_hub_reaction.py checks 6e-5) stays below 1e-3, which catches a wrong I_p (5 % of the split).
    case = load_case("paper", ["disk.E=2.5e14", "reduced.radial=2", "reduced.diameters=1"])
    r = case.rotor
    rpm = 10000.0
    om = case.omega(rpm)
    f = _f(reduced.build(case, "rotor"), rpm) * 2 * math.pi
    root = math.sqrt((r.Ip * om) ** 2 + 4 * r.It * r.k_theta)
    fwd, bwd = (r.Ip * om + root) / (2 * r.It), (-r.Ip * om + root) / (2 * r.It)
    assert fwd / bwd > 1.05  # the split is resolvable at this speed
    for ref in (fwd, bwd):
        assert f[np.argmin(abs(f - ref))] == pytest.approx(ref, rel=1e-3)
