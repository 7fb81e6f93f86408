"""The hub's reaction to the disk's clamp pull (docs/physics.md "Hub reaction"), in both models.

Without it a free (FFFF) plate under the spinning rotor flutters (a growing pair at 1.975 Hz, damping
ratio -0.80, at 3000 rpm); with it the undamped system is conservative: G skew, K symmetric, no
growing mode, and the rigid free tilt of rotor + plate is a gyroscopic body's nutation.
"""
import math

import numpy as np
import pytest

from diskxval import fem, load_case, reduced
from diskxval.reduced.membrane import stresses
from diskxval.reduced.spindle import hub_reaction

# an FFFF plate is the point here: its UnsupportedPlateWarning (rigid-body modes labelled) is expected
pytestmark = pytest.mark.filterwarnings("ignore::diskxval.mode_labels.UnsupportedPlateWarning")

RPM = 3000.0
FREE = ["baseplate.edges=FFFF", "rotor.cz=0", "rotor.cr=0", "rotor.ctheta=0",
        "fem.element=morley", "fem.mesh_size=6e-3", "reduced.plate_modes=20", "reduced.radial=4"]
#: an eigensolver's backward error: |d lambda| ~ eps kappa |lambda_max|; measured max Re / max |lambda| <= 1e-14
#: in both models, while the omitted term's 16.6 rad/s gave 1.3e-3 (FE, 24 modes) and 7e-6 (reduced, all modes)
ROUND_OFF = 1e-9


def _models(extra=()):
    case = load_case("paper", FREE + list(extra))
    return case, {"reduced": reduced.build(case, "full"), "fem": fem.build(case, "full")}


def _eigenvalues(name, model, rpm=RPM):
    if name == "reduced":
        return np.asarray(model.eigen(rpm)[0])
    return np.asarray(model.solve(rpm, n_modes=24).eigenvalues)


@pytest.fixture(scope="module")
def free():
    return _models()


@pytest.mark.parametrize("name", ["reduced", "fem"])
def test_free_plate_under_spinning_rotor_has_no_growing_mode(free, name):
    case, models = free
    lam = _eigenvalues(name, models[name])
    assert max(lam.real) <= ROUND_OFF * max(abs(lam))
    # the former flutter pair is now the free body's nutation, undamped: 4.100 Hz in the reduced model and the
    # default Argyris 2 mm FE; this 6 mm Morley FE's coarse plate and disk put it 0.6 % lower (4.077 Hz)
    f = np.sort(lam.imag) / (2 * math.pi)
    assert f[np.searchsorted(f, 1.0)] == pytest.approx(4.100, rel=1e-3 if name == "reduced" else 1e-2)


def _absmax(X):
    return abs(X).max() if hasattr(X, "tocsr") else np.abs(X).max()


@pytest.mark.parametrize("name", ["reduced", "fem"])
def test_whole_system_is_conservative(free, name):
    """C = 0, G skew, K symmetric (the hub term is a potential: it joins K, never G or a circulatory part)."""
    case, models = free
    M, C, G, K = models[name].matrices(RPM)
    assert _absmax(C) == 0
    # both models add transposed pairs (G1 from A - A^T, K from symmetric forms and J^T k J): round-off only
    assert _absmax(G + G.T) <= 1e-14 * _absmax(G)
    assert _absmax(K - K.T) <= 1e-12 * _absmax(K)


@pytest.mark.parametrize("name", ["reduced", "fem"])
def test_rigid_tilt_has_no_spin_stiffness(free, name):
    """A rigid tilt of the rotor stores no Omega^2 energy: the disk's prestress of it is -h pi a^2 sigma_r(a)
    (plus the centrifugal part, cancelled by the kinetic softening) and the hub term cancels it; measured
    1e-14 of the hub term in both models (the FE through its discrete clamp reaction)."""
    case, models = free
    hub = hub_reaction(case.disk)[3, 3]
    om2 = case.omega(RPM) ** 2
    K_spin, K_rest = (models[name].matrices(rpm)[3] for rpm in (RPM, 0.0))
    k = models[name].layout["spindle"][0] + 3 if name == "fem" else models[name].assembly.slices["spindle"].start + 3
    tilt = [k, k + 1]
    K2 = (K_spin - K_rest)[tilt][:, tilt]
    K2 = K2.toarray() if hasattr(K2, "toarray") else K2
    # (K(Omega) - K(0)) / Omega^2 rounds at eps k_theta / (Omega^2 hub) = 3e-12 of the hub term at 3000 rpm
    assert np.abs(K2).max() / om2 <= 1e-10 * hub


def test_hub_term_is_the_closed_form_and_the_fe_reaction_converges_to_it():
    disk = load_case("paper").disk
    k = hub_reaction(disk)[3, 3]
    assert k == pytest.approx(disk.h * math.pi * disk.a**2 * float(stresses(disk, 1.0, disk.a)[0]), rel=1e-15)
    # 3.6e-3 k_theta at 20000 rpm (physics.md)
    om = 20000 * math.pi / 30
    assert k * om**2 / load_case("paper").rotor.k_theta == pytest.approx(3.6e-3, rel=0.02)
    # the FE's discrete clamp reaction: the polygonal rim (chords at r = a) makes it 0.5 % low at 1 mm
    from skfem import MeshTri
    from diskxval.fem.plane_stress import SpinStress
    from diskxval.meshes.annulus import annulus
    errs = []
    for size in (3e-3, 1e-3):
        H = SpinStress(MeshTri(*annulus(disk.a, disk.b, size)), disk).hub_reaction() * disk.h
        errs.append(abs(H[0, 0] / k - 1))
        assert abs(H[0, 1]) < 1e-4 * k and H[1, 1] == pytest.approx(H[0, 0], rel=1e-4)
    assert errs[1] < 6e-3 and errs[1] < errs[0] / 3


def _nutation_hz(case, name, model, rpm):
    """Closed form: rotor + rigid plate as one free gyroscopic body, q = (w0, phi_x, phi_y) at the foot.

    w = w0 + phi_x (y - zeta) - phi_y (x - xi); the rotor follows (z = w0, theta = phi, x = l phi_y,
    y = -l phi_x).  det(lambda M3 + Omega Ip [e_0]x) = lambda^3 det M3 + lambda (Omega Ip)^2 M3[0, 0]."""
    p, j, r, d = case.baseplate, case.joint, case.rotor, case.disk
    hub = r.hub(d)
    if name == "fem":  # the FE disk's own (polygonal) mass and inertia
        m_d, I_d = model.disk.mass_total(), model.disk.tilt_inertia()
    else:
        m_d, I_d = d.mass, d.diametral_inertia
    m, It, Ip = hub["mass"] + m_d, hub["It"] + I_d, hub["Ip"] + 2 * I_d
    mu = p.rho * p.h * p.La * p.Lb
    X = (p.La / 2 - j.xi, p.Lb / 2 - j.zeta)              # plate centroid from the foot
    S2 = [p.La**2 / 12 + X[0] ** 2, p.Lb**2 / 12 + X[1] ** 2]  # second moments per unit mass about the foot
    M3 = mu * np.array([[1, X[1], -X[0]], [X[1], S2[1], -X[0] * X[1]], [-X[0], -X[0] * X[1], S2[0]]])
    M3 += np.diag([m, It + m * j.l**2, It + m * j.l**2])
    return case.omega(rpm) * Ip * math.sqrt(M3[0, 0] / np.linalg.det(M3)) / (2 * math.pi)


@pytest.mark.parametrize("name, tol", [("reduced", 1e-5), ("fem", 2e-3)])
def test_rigid_free_plate_nutation_matches_the_closed_form(name, tol):
    """A very stiff free plate (E x 1e5): rotor + plate nutate as one gyroscopic body.

    The flexible disk lowers the nutation by c Omega^2 (its Coriolis loads bend it: -4.4e-4 at 1500 rpm,
    -1.7e-3 at 3000 in the reduced model), so the rigid limit is the Richardson intercept of the relative
    error at 1500 and 3000 rpm.  It is sensitive to the hub term: a residual tilt stiffness eps Omega^2
    shifts it by about 1.3 eps / (h pi a^2 sigma_r(a)).  Measured: 3.6e-6 (reduced: the Omega^4 rest),
    2.5e-4 (FE: its near-zero roots come out at up to 0.6 rad/s, i.e. ~1e-3 of this nutation at 1500 rpm).
    """
    case, models = _models(["baseplate.E=2.1e16"])
    model = models[name]
    errors = []
    for rpm in (1500.0, 3000.0):
        lam = _eigenvalues(name, model, rpm)
        assert max(lam.real) <= ROUND_OFF * max(abs(lam))
        f_closed = _nutation_hz(case, name, model, rpm)
        f = lam.imag / (2 * math.pi)
        errors.append(f[np.argmin(abs(f - f_closed))] / f_closed - 1)
    assert abs(errors[0]) < 1e-3 and abs(errors[1]) < 5e-3       # near the closed form at each speed
    assert abs((4 * errors[0] - errors[1]) / 3) < tol              # and on it in the rigid limit
    assert np.count_nonzero(abs(lam) < 1e-4 * max(abs(lam))) >= 2  # z and the slow precession: zero


@pytest.mark.parametrize("name", ["reduced", "fem"])
def test_stiff_rotor_whirls_at_speed_are_the_rigid_rotor_closed_form(name):
    """Rigid base, disk E x 1e5: I_t w^2 -+ I_p Omega w - k_theta = 0 at 10000 rpm.

    Without the hub term both models were -4.4e-4 / -5.1e-4 low (the negative tilt stiffness, 9e-4 k_theta);
    with it -1.6e-5 / -2.7e-5 (reduced) and -1.9e-5 / -3.1e-5 (FE, with its mesh's own disk inertia), the
    stiff disk's residual flexibility (-2.1e-5 / -2.5e-5 at rest).  So 6e-5.
    """
    extra = {"reduced": ["reduced.radial=2", "reduced.diameters=1"],
             "fem": ["fem.element=argyris", "fem.mesh_size=6e-3"]}[name]
    case = load_case("paper", ["disk.E=2.5e14"] + extra)
    r, rpm = case.rotor, 10000.0
    om = case.omega(rpm)
    if name == "reduced":
        w = reduced.build(case, "rotor").solve(rpm).frequency_hz * 2 * math.pi
        It, Ip = r.It, r.Ip
    else:
        model = fem.build(case, "rotor")
        w = model.solve(rpm, n_modes=6).frequency_hz * 2 * math.pi
        hub, I_d = r.hub(case.disk), model.disk.tilt_inertia()
        It, Ip = hub["It"] + I_d, hub["Ip"] + 2 * I_d
    root = math.sqrt((Ip * om) ** 2 + 4 * It * r.k_theta)
    for ref in ((Ip * om + root) / (2 * It), (-Ip * om + root) / (2 * It)):
        assert w[np.argmin(abs(w - ref))] == pytest.approx(ref, rel=6e-5)
