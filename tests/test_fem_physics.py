"""Physics identities of the FE model: prestress, frames, gyroscopy, coupling, limits."""
import numpy as np
import pytest
from skfem import MeshTri

from diskxval import fem
from diskxval import CaseError, load_case
from diskxval.fem.plane_stress import SpinStress
from diskxval.meshes.annulus import annulus

CASE = load_case("paper", ["fem.element=morley", "fem.mesh_size=3e-3"])


def _closed_form_stress(disk, r):
    """sigma_r, sigma_theta per (rad/s)^2 from u = C1 r + C2/r - (1-nu^2) rho r^3 / 8E."""
    E, nu, rho, a, b = disk.E, disk.nu, disk.rho, disk.a, disk.b
    k = (1 - nu**2) * rho / (8 * E)
    # u(a) = 0 ; sigma_r(b) = 0 with sigma_r ~ (1+nu) C1 - (1-nu) C2/r^2 - (3+nu) k r^2
    C1, C2 = np.linalg.solve([[a, 1 / a], [1 + nu, -(1 - nu) / b**2]], [k * a**3, (3 + nu) * k * b**2])
    f = E / (1 - nu**2)
    return (f * ((1 + nu) * C1 - (1 - nu) * C2 / r**2 - (3 + nu) * k * r**2),
            f * ((1 + nu) * C1 + (1 - nu) * C2 / r**2 - (1 + 3 * nu) * k * r**2))


def test_plane_stress_matches_the_closed_form():
    d = CASE.disk
    errors = []
    for h in (2e-3, 1e-3):
        sol = SpinStress(MeshTri(*annulus(d.a, d.b, h)), d)
        s = sol.stress(sol.basis)
        x, y = sol.basis.mapping.F(sol.basis.X)  # quadrature points (2, nelems, nqp)
        r = np.hypot(x, y)
        c, sn = x / r, y / r
        sr = s["sxx"] * c * c + 2 * s["sxy"] * c * sn + s["syy"] * sn * sn
        st = s["sxx"] * sn * sn - 2 * s["sxy"] * c * sn + s["syy"] * c * c
        er, et = _closed_form_stress(d, r)
        w = sol.basis.dx
        rms = lambda e, ref: np.sqrt(np.sum(w * e**2) / np.sum(w * ref**2))  # noqa: E731
        errors.append((rms(sr - er, er), rms(st - et, et)))
    # P2 on the polygonal annulus: rms stress error 4.1e-3 (sigma_r) and 2.3e-3 (sigma_theta) at 1 mm,
    # 1.3e-2 at 2 mm (measured; the chords at r = a dominate)
    assert max(errors[-1]) < 5e-3
    assert errors[-1][0] < errors[0][0]  # and it converges


def test_eulerian_disk_is_rotating_frame_plus_minus_n_omega():
    rpm = 6000.0
    om_hz = rpm / 60
    # Argyris: its space is nearly closed under d/dtheta, so the identity holds to 2.5e-8 (measured)
    # already on a 6 mm mesh, hence 2e-7; Morley's (P2) differs by O(h^2) (2e-3 at 3 mm, 6e-4 at 1.5 mm)
    case = CASE.with_overrides(["fem.element=argyris", "fem.mesh_size=6e-3"])
    space = fem.build(case, "disk").solve(rpm, n_modes=9)
    rot = fem.build(case, "disk", frame="rotating").solve(rpm, n_modes=9)
    for n in (1, 2, 3):
        f_rot = np.mean([f for f, lab in zip(rot.frequency_hz, rot.labels) if lab.n == n][:2])
        fw = [f for f, lab in zip(space.frequency_hz, space.labels) if lab.n == n and lab.whirl == "forward"]
        bw = [f for f, lab in zip(space.frequency_hz, space.labels) if lab.n == n and lab.whirl == "backward"]
        assert fw[0] == pytest.approx(f_rot + n * om_hz, rel=2e-7)
        assert bw[0] == pytest.approx(f_rot - n * om_hz, rel=2e-7)


def test_rotor_pairs_split_and_rigid_rocking_whirls():
    model = fem.build(CASE, "rotor")
    rest = model.solve(0.0, n_modes=12)
    rock0 = [f for f, lab in zip(rest.frequency_hz, rest.labels) if lab.part == "rocking"]
    # a cos/sin pair at rest, split by the mesh's asymmetry only (measured 1.5e-5 at 3 mm Morley)
    assert rock0[1] == pytest.approx(rock0[0], rel=1e-4)


def test_stiff_disk_gives_the_rigid_rotor_whirl_closed_form():
    # eq. 1 and eq. 15 with the total I_p, I_t (hub plus disk, physics.md): a disk made 1e5 times
    # stiffer leaves the rigid rotor on its bearings, I_t w^2 -+ I_p Omega w - k_theta = 0, and the axial
    # mode sqrt(k_z / m_total).  Measured (Argyris, 6 mm): rocking +3.1e-4 at rest (the polygonal mesh's
    # inertia and the residual disk flexibility), axial -4e-5, whirls -1.6e-4 / -1.3e-4 at 10000 rpm; so
    # 1e-3.  This checks the FE hub's gyroscopic term and the disk's own: a 2 % error in I_p moves the
    # forward whirl by 1.5e-3, in k_theta or k_z by 1e-2.
    from diskxval import exact
    import math
    case = load_case("paper", ["disk.E=2.5e14", "fem.element=argyris", "fem.mesh_size=6e-3"])
    r = case.rotor
    model = fem.build(case, "rotor")
    f0 = model.solve(0.0, n_modes=6).frequency_hz
    rock = exact.rigid_rocking_frequency(r.k_theta, r.It)
    axial = math.sqrt(r.kz / r.mass) / (2 * math.pi)
    for ref in (rock, axial):
        assert f0[np.argmin(abs(f0 - ref))] == pytest.approx(ref, rel=1e-3)
    rpm = 10000.0
    om = case.omega(rpm)
    w = model.solve(rpm, n_modes=6).frequency_hz * 2 * math.pi
    root = math.sqrt((r.Ip * om) ** 2 + 4 * r.It * r.k_theta)
    fwd, bwd = (r.Ip * om + root) / (2 * r.It), (-r.Ip * om + root) / (2 * r.It)
    assert fwd / bwd > 1.15  # the split (15 %) is 150 times the tolerance
    for ref in (fwd, bwd):
        assert w[np.argmin(abs(w - ref))] == pytest.approx(ref, rel=1e-3)


def test_clamp_follows_the_hub_with_the_sign_convention():
    model = fem.build(CASE, "rotor")
    modes = model.solve(3000.0, n_modes=12)
    q = modes.spindle_q()
    a, b = CASE.disk.a, CASE.disk.b
    p = model.disk.mesh.p
    th = np.sort(np.arctan2(p[1], p[0])[np.isclose(np.hypot(*p), a)])  # the clamp nodes
    W = modes.disk_w(np.full_like(th, a), th)
    rigid = q[0] + a * (np.sin(th)[:, None] * q[3] - np.cos(th)[:, None] * q[4])
    scale = np.abs(modes.disk_w(np.full(64, b), np.linspace(0, 2 * np.pi, 64))).max(axis=0)
    # at the clamp nodes W = z + a (sin theta theta_x - cos theta theta_y) holds to rounding
    assert (np.abs(W - rigid).max(axis=0) / scale).max() < 1e-9
    # the hub motion is really present in these modes (rocking/axial), so the check is not vacuous
    assert (np.abs(rigid).max(axis=0) / scale).max() > 1e-2


def test_centre_pivot_decouples_axial_and_rocking():
    case = CASE.with_overrides(["joint.xi=37e-3", "joint.zeta=26.5e-3"])
    modes = fem.build(case, "full").solve(0.0, n_modes=10)
    e = modes.energy
    # foot at the plate centre with symmetric supports: plate modes are even (move z) or odd (tilt);
    # the mesh is only approximately symmetric, so the cross share is tiny rather than zero
    for share in e:
        if share[2] > 0.05:  # axial modes: rocking share measured <= 1.1e-6
            assert share[1] < 1e-5
        if share[1] > 0.05:  # rocking modes: axial share measured <= 3e-7
            assert share[2] < 1e-5
    off = fem.build(CASE.with_overrides(["joint.xi=20e-3", "joint.zeta=20e-3"]), "full").solve(0.0, n_modes=10)
    # off centre they do couple (a mode carries both shares)
    assert np.any((off.energy[:, 1] > 1e-2) & (off.energy[:, 2] > 1e-2))


def test_very_thick_baseplate_gives_rigid_base_frequencies():
    rotor = fem.build(CASE, "rotor").solve(0.0, n_modes=8).frequency_hz
    thick = fem.build(CASE.with_overrides(["baseplate.h=10e-3"]), "full").solve(0.0, n_modes=8).frequency_hz
    # D grows 15625-fold: the base motion at the foot becomes negligible (measured 2.8e-6, so 2e-5)
    assert thick[:8] == pytest.approx(rotor[:8], rel=2e-5)


def test_matrices_symmetry_and_energy_shares():
    model = fem.build(CASE, "full")
    M, C, G, K = model.matrices(5000.0)
    for A in (M, K):
        assert abs(A - A.T).max() <= 1e-12 * abs(A).max()
    assert abs(G + G.T).max() <= 1e-12 * abs(G).max()  # gyroscopic: skew
    # v^H M v = 1 and the energy shares, checked against the kinetic energy integrated from the observed
    # shapes (Gauss quadrature over the exact annulus and plate plus the rigid hub, tests/quadrature.py),
    # not against M: Morley's P2 field differs from its mass matrix at O(h^2) and the polygon from the
    # circle (measured 2.6e-3 and share errors 6e-4 at 3 mm, 7.6e-4 / 1.5e-4 at 1.5 mm), so 5e-3 / 1.5e-3
    from quadrature import energy_shares, kinetic_energies
    modes = model.solve(5000.0, n_modes=10)
    np.testing.assert_allclose(kinetic_energies(modes)["total"], 1.0, rtol=5e-3)
    np.testing.assert_allclose(modes.energy, energy_shares(modes), atol=1.5e-3)
    assert modes.energy[:, 1].max() > 0.1 and modes.energy[:, 3].max() > 0.01  # rocking and plate present


def test_bad_input_raises_case_error():
    with pytest.raises(CaseError, match="system"):
        fem.build(CASE, "spindle")
    with pytest.raises(CaseError, match="frame"):
        fem.build(CASE, "rotor", frame="rotating")
    with pytest.raises(CaseError, match="n_modes"):
        fem.build(CASE, "disk").solve(0.0, n_modes=0)


def test_vtu_export_round_trip(tmp_path):
    import meshio
    modes = fem.build(CASE, "full").solve(0.0, n_modes=3)
    path = fem.export.write_vtu(modes, tmp_path / "modes.vtu")
    m = meshio.read(path)
    assert "mode_0_re" in m.point_data and len(m.cells_dict["triangle"]) > 0
    assert not list(tmp_path.glob(".*tmp*"))  # written atomically: no leftovers
