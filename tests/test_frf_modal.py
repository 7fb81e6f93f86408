"""The FE's fast modal route (its projected system) and modal damping per family, in both models (issue 24)."""
import numpy as np
import pytest

from diskxval import fem, load_case, reduced
from diskxval.case import CaseError
from diskxval.mode_family import mode_families, ring_grid
from diskxval.receptance import Damping, damping_of, modal_decomposition, parse_damping, parse_station

CASE = load_case("paper", ["fem.mesh_size=6e-3"])
INS = [parse_station("base:0.06,0.045"), parse_station("hub:x")]
OUTS = [parse_station("disk:0.0207,0"), parse_station("hub:tx"), parse_station("base:0.03,0.02")]
FREQS = np.linspace(50.0, 3000.0, 60)


@pytest.fixture(scope="module")
def full_fem():
    return fem.build(CASE, "full")


@pytest.mark.parametrize("rpm", [0.0, 5400.0])
def test_fe_modal_route_is_the_direct_solution(full_fem, rpm):
    # the projected system (rest modes to 2 x 3 kHz, spin and damper corrections, the inputs' static responses)
    # against one sparse LU per frequency, Rayleigh damping on top of the bearings' dampers: measured 1.4e-4 of each
    # output's largest curve at both speeds (the rest modes above 6 kHz represented statically; per curve, the hub's
    # x force to its tilt theta_x, a coupling 1e-4 of the tilt's others at rest, is the only one above 3e-5); 1e-3
    # is the 1 % / 10
    from diskxval.fem.frf import receptance
    d = Damping(alpha=10.0, beta=1e-6)
    H0 = receptance(full_fem, rpm, INS, OUTS, FREQS, d, route="direct")
    H1 = receptance(full_fem, rpm, INS, OUTS, FREQS, d, route="modal")
    peak = np.abs(H0).max(axis=(1, 2), keepdims=True)
    assert np.max(np.abs(H1 - H0) / peak) < 1e-3
    # the inputs' static responses make the route exact as w -> 0 (Galerkin on a space holding K^-1 F): at 50 Hz
    # measured 4e-8 of the value with them, 1.2e-3 without them (the modes above the basis missing)
    from diskxval.fem.projection import projected_system
    from diskxval.receptance import modal_response, station_rows
    B_in, B_out = (station_rows(full_fem.observer, s, full_fem.ndof) for s in (INS, OUTS))
    p = projected_system(full_fem, rpm, 2 * FREQS.max())
    H2 = modal_response(p.M, p.C, p.G, p.K, p.rows(B_in), p.rows(B_out), 2 * np.pi * FREQS, d)
    low = lambda H: np.abs(H[..., 0] - H0[..., 0]) / np.abs(H0[..., 0])
    big = np.abs(H0[..., 0]) > 1e-3 * peak[..., 0]
    assert np.max(low(H1)[big]) < 1e-6 < 1e-4 < np.max(low(H2)[big])


def _ratios(lam):
    up = lam.imag > 1.0
    return -lam.real[up] / np.abs(lam[up]), lam.imag[up]


def _expected(modes, families, default):
    """The ratio each mode should get, from the Modes labels (mode_labels' own reading of part, s and n)."""
    part = {"disk": "disk", "rocking": "spindle", "axial": "spindle", "baseplate": "base"}
    table = dict(families)
    out = []
    for lab in modes.labels:
        key = f"disk {lab.s},{lab.n}" if lab.part == "disk" else part[lab.part]
        out.append(table.get(key, table.get(key.split(" ")[0], default)))
    return np.array(out)


@pytest.mark.parametrize("rpm", [0.0, 5400.0])
def test_family_ratios_go_to_the_right_modes_reduced(rpm):
    # undamped structure (the case's bearing dampers off): every root's ratio is the one its family was given. The
    # family is read by mode_family (kinetic shares, ring harmonics), the expectation by the Modes labels
    # (mode_labels' nodal-line reading): two readings of the same shapes. Ratios are set exactly, so 1e-9 is
    # round-off
    case = load_case("paper", ["rotor.cz=0", "rotor.cr=0", "rotor.ctheta=0"])
    model = reduced.build(case, "full")
    d = parse_damping("modal:0.01,base=0.04,spindle=0.03,disk:0/1=0.02")
    from diskxval.reduced.frf import classifier
    M, C, G, K = model.matrices(rpm)
    lam, X, Y = modal_decomposition(M, C, G, K, d, classifier(model))
    zeta, w = _ratios(lam)
    modes = model.solve(rpm, fmax=5000.0)
    band = modes.frequency_hz < 5000.0
    got = np.array([zeta[np.argmin(np.abs(w - 2 * np.pi * f))] for f in modes.frequency_hz[band]])
    want = _expected(modes, d.families, d.zeta)[band]
    assert len(set(want.tolist())) == 4          # every family occurs in the paper drive's band
    assert np.max(np.abs(got - want)) < 1e-9


def test_family_ratios_go_to_the_right_modes_fem():
    # the same on the FE's projected system at rest (the FE's kinetic shares and observer)
    case = load_case("paper", ["fem.mesh_size=6e-3", "rotor.cz=0", "rotor.cr=0", "rotor.ctheta=0"])
    model = fem.build(case, "full")
    from diskxval.fem.frf import classifier
    from diskxval.fem.projection import projected_system
    d = parse_damping("modal:0.01,base=0.04,spindle=0.03,disk:0/1=0.02")
    p = projected_system(model, 0.0, 5000.0)
    lam, X, Y = modal_decomposition(p.M, p.C, p.G, p.K, d, classifier(model, p.Q))
    zeta, w = _ratios(lam)
    modes = model.solve(0.0)
    band = modes.frequency_hz < 4000.0
    got = np.array([zeta[np.argmin(np.abs(w - 2 * np.pi * f))] for f in modes.frequency_hz[band]])
    assert np.max(np.abs(got - _expected(modes, d.families, d.zeta)[band])) < 1e-9


def test_disk_indices_of_exact_fields():
    # (s, n) of analytic ring fields: standing, travelling (complex) and axisymmetric; a wrong n or s fails
    from diskxval.mode_family import disk_indices
    R, T, shape = ring_grid(0.01, 0.05)
    r, t = R.reshape(shape), T.reshape(shape)
    fields = [np.cos(2 * t) * (r - 0.03), np.exp(1j * 3 * t) * np.ones_like(r), (r - 0.02) * (r - 0.04) + 0 * t,
              np.sin(t) * r]
    assert disk_indices(np.array(fields)) == [(1, 2), (0, 3), (2, 0), (0, 1)]
    assert mode_families(np.eye(2), np.array([[0, 1, 0, 0], [0, 0, 0, 1.0]])) == ["spindle", "base"]


def test_damping_section_round_trip_and_bad_values():
    case = load_case("paper", ["damping.zeta=0.02", "damping.spindle=0.05", "damping.disk_modes=0/0=0.03 1/2=0.01"])
    d = damping_of(case.damping)
    assert (d.zeta, d.families) == (0.02, (("spindle", 0.05), ("disk 0,0", 0.03), ("disk 1,2", 0.01)))
    from diskxval.case import case_from_dict
    assert damping_of(case_from_dict(case.to_dict()).damping) == d
    assert "damping" not in load_case("paper").to_dict()          # a case without the section is unchanged
    for bad, field in (("damping.zeta=1.5", "damping.zeta"), ("damping.base=-0.1", "damping.base")):
        with pytest.raises(CaseError, match=field):
            load_case("paper", [bad])
    with pytest.raises(CaseError, match="disk_modes"):
        damping_of(load_case("paper", ["damping.disk_modes=0-0:0.1"]).damping)


@pytest.mark.parametrize("model, tol", [("reduced", 1e-4), ("fem", 1e-3)])
def test_spindle_is_a_single_dof_in_the_rigid_disk_limit(model, tol):
    # a rigid disk (E x 1e4: its first own mode near 44 kHz) on the bearings: the hub's axial receptance is
    # 1 / (kz - m w^2 + i w cz) and its tilt 1 / (k_theta - It w^2) (paper eq. 1's stiffness, the totals' mass and
    # inertia). Measured (100 Hz - 5 kHz axial, to 2.5 kHz tilt): reduced 7e-5 / 2.5e-5 (the disk's residual
    # flexibility, (f / 44 kHz)^2), FE 3e-4 / 9.5e-4 (its 6 mm annulus' mass and inertia)
    from diskxval.compare.frf import frf
    case = load_case("paper", ["disk.E=2e15", "rotor.cz=50.0", "fem.mesh_size=6e-3"])
    r = case.rotor
    f = np.array([100.0, 1000.0, 2500.0, 4000.0, 5000.0])
    w = 2 * np.pi * f
    Hz = frf(case, "rotor", model, 0.0, ["hub:z"], ["hub:z"], f, Damping()).values[0, 0]
    assert np.max(np.abs(Hz * (r.kz - r.mass * w**2 + 1j * w * r.cz) - 1)) < tol
    Ht = frf(case, "rotor", model, 0.0, ["hub:tx"], ["hub:tx"], f[:3], Damping()).values[0, 0]
    assert np.max(np.abs(Ht * (r.k_theta - r.It * w[:3] ** 2) - 1)) < 2 * tol


def _driving_point_errors(model, overrides=()):
    from diskxval.compare.frf import frf
    from test_frf import FREQS as F7, IN, navier
    case = load_case("paper", ["baseplate.edges=SSSS", *overrides])
    ref = navier(case.baseplate, F7, zeta=0.01, out=IN)
    H = frf(case, "base", model, 0.0, [f"base:{IN[0]},{IN[1]}"], [f"base:{IN[0]},{IN[1]}"], F7, Damping(zeta=0.01))
    return np.abs(H.values[0, 0] / ref - 1)


def test_fe_driving_point_receptance_is_the_navier_series():
    # force and response at the same plate point, modal damping 1 % (the FE's modal route) against the Navier
    # series: measured 1.2e-4 at 50 Hz (the point load's local convergence on the 2 mm mesh) to 3.7e-3 at 4 kHz;
    # the 1 % is the bound
    assert np.max(_driving_point_errors("fem")) < 1e-2


def test_reduced_driving_point_receptance_converges_slowly_with_the_plate_basis():
    # where the cheap model breaks: a point force's local static deflection needs many global plate functions.
    # The reduced driving-point receptance of the SSSS plate is off by 1.1 % at 50 Hz and up to 8.5 % at 1.5 kHz
    # with its automatic 122 functions (the transfer receptance: 5.9e-3), converging as P^-0.8 (measured at 122,
    # 200, 400 functions: 0.0845, 0.0489, 0.0283 at 1.5 kHz; fitted order 0.92 there). Asserted: the order lies
    # in 0.6-1.3 and the automatic basis is worse than 1 % (so a fix of the basis would show here)
    P = np.array([122, 200, 400])
    err = np.array([_driving_point_errors("reduced", [f"reduced.plate_modes={p}"])[3] for p in P])
    order = -np.polyfit(np.log(P), np.log(err), 1)[0]
    assert 0.6 < order < 1.3, (err, order)
    assert err[0] > 1e-2


def test_fe_receptance_converges_with_the_mesh():
    # the Morley plate's transfer receptance (SSSS, direct route) against the Navier series on 8, 5.7, 4 mm meshes:
    # below the first resonance (50, 400 Hz) the error falls as h^1.7-1.9 (measured 0.051 -> 0.016 and
    # 0.17 -> 0.048; the element's w converges as h^2); asserted: a fitted order in 1.4-2.6 at both. (Near a
    # resonance the 0.3 % damping turns the frequency error into large, non-monotone amplitude errors.)
    from diskxval.compare.frf import frf
    from test_frf import DAMP, IN, OUT, navier
    f = np.array([50.0, 400.0])
    hs = np.array([8e-3, 5.657e-3, 4e-3])
    errs = []
    for h in hs:
        case = load_case("paper", ["baseplate.edges=SSSS", "fem.element=morley", f"fem.mesh_size={h}"])
        H = frf(case, "base", "fem", 0.0, [f"base:{IN[0]},{IN[1]}"], [f"base:{OUT[0]},{OUT[1]}"], f, DAMP)
        errs.append(np.abs(H.values[0, 0] / navier(case.baseplate, f) - 1))
    orders = np.polyfit(np.log(hs), np.log(np.array(errs)), 1)[0]
    assert np.all((1.4 < orders) & (orders < 2.6)), orders


def test_modal_routes_are_reciprocal_at_rest(full_fem):
    # at rest H_jk = H_kj (Maxwell-Betti). By direct solution it holds by construction (symmetric matrices, the same
    # rows in and out); the modal routes reach it through complex eigenvectors and the projected basis (whose
    # static vectors belong to the inputs only), so it checks their left/right vector algebra: measured 5e-16 (FE)
    # and 2.6e-14 (reduced) of the largest entry; 1e-8 allows round-off of the 2n-companion eigen-solution
    from diskxval.fem.frf import receptance as fem_receptance
    from diskxval.reduced.frf import receptance as red_receptance
    st = [parse_station(s) for s in ("disk:0.02,0.4", "base:0.06,0.045", "hub:tx")]
    d = Damping(zeta=0.01)
    H1 = fem_receptance(full_fem, 0.0, st, st, FREQS[::6], d, route="modal")
    H2 = red_receptance(reduced.build(CASE, "full"), 0.0, st, st, FREQS[::6], d, route="modal")
    for H in (H1, H2):
        assert np.max(np.abs(H - H.transpose(1, 0, 2))) <= 1e-8 * np.max(np.abs(H))
