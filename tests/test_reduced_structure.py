"""Reduced model: matrix properties, API, normalisation, SSSS plate, joint geometry."""
import math

import numpy as np
import pytest

from diskxval import reduced
from diskxval import Modes, load_case
from diskxval import exact

SYSTEMS = ("disk", "base", "rotor", "full")


@pytest.mark.parametrize("system", SYSTEMS)
def test_matrix_properties(system):
    # assembled from symmetric quadratic forms: symmetry/skewness hold to round-off (1e-12 of the
    # largest entry); M must factor by Cholesky (positive definite).
    case = load_case("paper", ["reduced.radial=3", "reduced.plate_modes=12"])
    model = reduced.build(case, system)
    M, C, G, K = model.matrices(6000.0)
    assert M.shape == (model.ndof, model.ndof) and model.system == system
    # the model's case is the given one with the "auto" sizes (here: diameters) as chosen, nothing else changed
    assert model.case == model.sizes.apply(case) and model.case.disk is case.disk
    assert isinstance(model.case.reduced.diameters, int) or system == "base"
    np.linalg.cholesky(M)
    for A, sign in ((M, 1), (K, 1), (C, 1), (G, -1)):
        assert np.max(np.abs(A - sign * A.T)) <= 1e-12 * max(np.max(np.abs(A)), 1e-300)
    if system in ("disk", "rotor", "full"):
        assert np.max(np.abs(G)) > 0
    # K at speed = K0 + Omega^2 K2 exactly (cached blocks, only combined per speed)
    K0 = model.matrices(0.0)[3]
    K2 = (K - K0) / case.omega(6000.0) ** 2
    np.testing.assert_allclose(model.matrices(3000.0)[3], K0 + case.omega(3000.0) ** 2 * K2, rtol=1e-12,
                               atol=1e-12 * np.max(np.abs(K0)))


def test_solve_returns_normalised_modes():
    # Im(lambda) >= 0; one root per DOF for an undamped gyroscopic system
    from quadrature import energy_shares, kinetic_energies
    case = load_case("paper", ["reduced.radial=4", "reduced.plate_modes=20"])
    model = reduced.build(case, "full")
    modes = model.solve(4000.0)
    assert isinstance(modes, Modes) and modes.model == "reduced" and modes.frame == "space"
    V = modes.vectors
    assert len(modes) == model.ndof and np.all(modes.eigenvalues.imag >= 0)
    # v^H M v = 1, checked against the kinetic energy integrated from the *observed* shapes (Gauss
    # quadrature of rho h |W|^2 over the exact annulus and plate, plus the rigid hub), not against M:
    # the modes below 5 kHz (28 of 61; above, 100 x 100 points under-resolve the plate functions) agree
    # to 1e-7 measured, so 1e-5
    low = modes.select(np.flatnonzero(modes.frequency_hz < 5000.0))
    assert len(low) >= 28
    np.testing.assert_allclose(kinetic_energies(low)["total"], 1.0, rtol=1e-5)
    # the energy shares likewise from the observed fields (disk motion minus the rigid hub): measured 1e-7
    np.testing.assert_allclose(low.energy, energy_shares(low), atol=1e-5)
    assert np.max(modes.energy[:, 3]) > 0.01 and np.max(modes.energy[:, 1]) > 0.1  # plate and rocking present
    M_, C_, G_, K_ = model.matrices(4000.0)
    # gyroscopic orthogonality (not imposed by any normalisation): for undamped roots i != j,
    # (lambda_i + lambda_j) v_j^H M v_i + v_j^H G v_i = 0; round-off 1e-10 of |lambda| |v^H M v|
    lam = modes.eigenvalues
    MV, GV = V.conj().T @ M_ @ V, V.conj().T @ G_ @ V
    resid = (lam[None, :] + lam[:, None]) * MV + GV
    np.fill_diagonal(resid, 0.0)
    assert np.abs(resid).max() < 1e-10 * np.abs(lam).max()
    for j in range(len(modes)):  # residual of the quadratic eigenproblem, 1e-9 of |K v|
        lam, v = modes.eigenvalues[j], V[:, j]
        assert np.linalg.norm((lam**2 * M_ + lam * (C_ + G_) + K_) @ v) < 1e-9 * np.linalg.norm(K_ @ v)
    sweep = model.campbell([0.0, 2500.0])
    assert [m.speed_rpm for m in sweep] == [0.0, 2500.0]
    # deterministic: same numbers twice
    again = reduced.build(case, "full").solve(4000.0)
    np.testing.assert_array_equal(again.eigenvalues, modes.eigenvalues)


def test_damped_state_space_path():
    # with dampers the general first-order solve is used; damping ratios positive, and the
    # frequencies move by O(zeta^2) only (zeta <= 3e-3 here: measured 4.4e-6, so 2e-5)
    case = load_case("paper-fit", ["rotor.cz=0.5", "rotor.ctheta=1e-5"])
    model = reduced.build(case, "full")
    lam, V = model.eigen(3000.0)
    und = np.sort(reduced.build(load_case("paper-fit"), "full").eigen(3000.0)[0].imag)
    assert len(lam) == model.ndof and np.all(lam.real <= 1e-9 * np.abs(lam))
    assert np.any(lam.real < 0)
    np.testing.assert_allclose(np.sort(lam.imag), und, rtol=2e-5)


def test_ssss_plate_equals_closed_form():
    # SSSS products of sines are the exact modes: the Ritz solution equals the closed form to
    # round-off (1e-10), and the kept set is the lowest closed-form frequencies.
    case = load_case("paper", ["baseplate.edges=SSSS", "reduced.plate_modes=30", "reduced.plate_basis=beam"])
    model = reduced.build(case, "base")
    f = np.sort(model.eigen(0.0)[0].imag) / (2 * math.pi)
    ref = sorted(exact.ss_plate_frequency(case.baseplate, m, n) for m in range(1, 15) for n in range(1, 15))
    np.testing.assert_allclose(f, ref[:30], rtol=1e-10)


def test_cccc_plate_converges_from_above():
    # Ritz bounds: adding plate functions can only lower each frequency (1e-12 round-off margin);
    # 2 modes (Warburton-like products) vs 100 differ by 0.12 % (measured) for the (1,1) mode, so 2.5e-3.
    case = load_case("paper")
    f = {}
    for P in (2, 20, 100):
        f[P] = np.sort(reduced.build(case.with_overrides([f"reduced.plate_modes={P}"]), "base").eigen(0.0)[0].imag)
    assert np.all(f[20][:2] <= f[2] * (1 + 1e-12)) and np.all(f[100][:20] <= f[20] * (1 + 1e-12))
    assert f[2][0] == pytest.approx(f[100][0], rel=2.5e-3)


def test_free_edges_give_rigid_plate_modes():
    # FFFF: three rigid-body modes (heave, two rotations) at zero frequency (round-off: 1e-6 of f1)
    case = load_case("paper", ["baseplate.edges=FFFF", "reduced.plate_modes=20"])
    f = np.sort(reduced.build(case, "base").eigen(0.0)[0].imag)
    assert np.all(f[:3] < 1e-6 * f[3]) and f[3] > 0


def test_patch_average_tends_to_point_value():
    # a patch average differs from the point value by O(foot^2): 1e-6 m foot -> 1e-9 relative
    from diskxval.reduced.plate import build_plate
    p = load_case("paper").baseplate
    pb = build_plate(p, 10)
    point = pb.patch_average(0.03, 0.02, 0.0)
    tiny = pb.patch_average(0.03, 0.02, 1e-6)
    np.testing.assert_allclose(tiny, point, rtol=1e-8, atol=1e-8 * np.abs(point).max())
    direct = np.vstack([pb.evaluate([0.03], [0.02], dx, dy)[0] for dx, dy in ((0, 0), (1, 0), (0, 1))])
    np.testing.assert_allclose(point, direct, rtol=1e-12, atol=1e-12 * np.abs(point).max())


def test_observer_contract_and_clamp_kinematics():
    # physics.md sign conventions, exact to round-off: at r = a, W = z + a(sin θ θx − cos θ θy) and
    # dW/dr = sin θ θx − cos θ θy (elastic part clamped); None for parts a system lacks.
    case = load_case("paper", ["reduced.radial=3", "reduced.plate_modes=6"])
    model = reduced.build(case, "full")
    obs = model.observer
    sl = model.assembly.slices["spindle"]
    rng = np.random.default_rng(1)
    q = rng.standard_normal(model.ndof)
    th = np.linspace(0, 2 * np.pi, 7)
    a = case.disk.a
    z, x, y, tx, ty = q[sl]
    W = obs.disk(np.full_like(th, a), th) @ q
    np.testing.assert_allclose(W, z + a * (np.sin(th) * tx - np.cos(th) * ty), rtol=1e-12, atol=1e-14)
    h = 1e-10  # one-sided difference: w_D ~ (r-a)^2 gives an O(h/(b-a)^2) ~ 1e-5 error, round-off ~1e-6
    dW = (obs.disk(np.full_like(th, a + h), th) @ q - W) / h
    np.testing.assert_allclose(dW, np.sin(th) * tx - np.cos(th) * ty, atol=1e-4 * np.abs(q).max())
    S = obs.spindle()
    assert S.shape == (5, model.ndof)
    np.testing.assert_array_equal(S @ q, q[sl])
    assert obs.base(np.array([0.0, case.baseplate.La]), np.array([0.01, 0.02])).shape == (2, model.ndof)
    # clamped edges: the plate does not move on its boundary
    assert np.max(np.abs(obs.base(np.array([0.0, case.baseplate.La]), np.array([0.01, 0.02])) @ q)) < 1e-10
    disk_only = reduced.build(case, "disk").observer
    assert disk_only.base(np.array([0.01]), np.array([0.01])) is None and disk_only.spindle() is None
    assert reduced.build(case, "base").observer.disk(np.array([0.01]), np.array([0.0])) is None
