"""Complete FE spectra: inertia (Sturm) counts, no missing or doubled mode, multiplicities as the reduced model's."""
from collections import Counter

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.optimize import brentq

from diskxval import fem
from diskxval import reduced
from diskxval import load_case
from diskxval.errors import NumericalError
from diskxval.fem import eigen


def test_inertia_counts_negative_eigenvalues_like_a_dense_solver():
    rng = np.random.default_rng(1)
    A = sp.random(60, 60, density=0.1, random_state=rng)
    S = (A + A.T + sp.diags(rng.uniform(-3, 3, 60))).tocsc()          # symmetric, indefinite
    # Sylvester on the LDL^T pivots vs numpy's dense eigenvalues (an independent algorithm): exact counts
    assert eigen.inertia(S) == int(np.sum(np.linalg.eigvalsh(S.toarray()) < 0))
    B = sp.random(60, 60, density=0.1, random_state=rng)
    H = (S + 1j * (B - B.T)).tocsc()                                  # complex Hermitian
    assert eigen.inertia(H) == int(np.sum(np.linalg.eigvalsh(H.toarray()) < 0))


@pytest.fixture(scope="module")
def disk_model():
    # Argyris 4 mm: coarse, but every count below is exact whatever the mesh accuracy
    return fem.build(load_case("paper", ["fem.mesh_size=4e-3", "speeds.max_rpm=40000"]), "disk")


def test_symmetric_count_names_a_missing_mode(disk_model):
    M, _, _, K = disk_model.matrices(0.0)
    w2, _ = eigen.solve_symmetric(K, M, 12)
    assert eigen.check_symmetric_count(K, M, w2, 8) >= 8
    with pytest.raises(NumericalError, match=r"has (\d+) eigenvalues below .* found (\d+)"):
        eigen.check_symmetric_count(K, M, np.delete(w2, 1), 8)     # one member of the (0,1) pair gone


def test_gyroscopic_count_past_critical_speeds(disk_model):
    # 30000 rpm: past the n = 2 and n = 3 critical speeds, reflected waves count -1 in the inertia change
    om = disk_model.case.omega(30000.0)
    M, _, G, K = disk_model.matrices(30000.0)
    rb = disk_model.rest_basis(14)                                   # the basis solve(n_modes=8) uses
    lam, V = rb.solve(om, 14)
    assert disk_model.stiffness_inertia(30000.0) == 4                 # two pairs of K past zero
    assert eigen.check_gyroscopic_count(M, G, K, lam, V, 10) >= 10
    with pytest.raises(NumericalError, match="computed modes there account for"):
        eigen.check_gyroscopic_count(M, G, K, np.delete(lam, 3), np.delete(V, 3, axis=1), 10)


def test_a_probe_skips_only_the_count(disk_model, monkeypatch):
    # certify=False (the Campbell tracker's check of a crossing) gives the certified solve's modes, bit for bit,
    # without calling the spectrum count; info says which it was
    certified = disk_model.solve(12000.0, n_modes=8)
    calls = []
    monkeypatch.setattr(eigen, "check_gyroscopic_count", lambda *a, **k: calls.append(1) or 0)
    probe = disk_model.solve(12000.0, n_modes=8, certify=False)
    assert not calls and probe.info["certified"] is False and certified.info["certified"] is True
    assert np.array_equal(probe.frequency_hz, certified.frequency_hz) and np.array_equal(probe.vectors,
                                                                                         certified.vectors)
    with pytest.raises(NumericalError, match="could be certified"):    # the count still runs by default
        disk_model.solve(12500.0, n_modes=8)


def test_zero_frequency_mode_listed_once_at_the_exact_critical_speed(disk_model):
    j = disk_model.stiffness_inertia(24000.0)
    crit = brentq(lambda s: disk_model.stiffness_eigenvalue(s, j), 24000.0, 26000.0, xtol=1e-9)
    modes = disk_model.solve(crit, n_modes=8)
    # the n = 2 backward wave stands still: one mode at ~0 Hz (not its conjugate as well), labels unique
    assert np.count_nonzero(modes.frequency_hz < 1.0) == 1
    assert modes.frequency_hz[1] > 10.0


@pytest.mark.parametrize("system", ["disk", "rotor"])
def test_multiplicities_match_the_reduced_model_with_40_modes(system):
    case = load_case("paper", ["fem.mesh_size=4e-3", "fem.n_modes=40"])
    a, b = reduced.build(case, system).solve(0.0), fem.build(case, system).solve(0.0)
    assert len(b) >= 40

    def groups(m, top):
        """Multiplicities of the frequency groups below ``top`` (FE mesh splits < 1e-4 < 5e-4; the axial mode
        and the radial-translation pair are 1e-3 apart) among the
        families the reduced basis holds (n <= 4 diameters)."""
        f = np.array([x for x, l in zip(m.frequency_hz, m.labels) if x < top and l.n <= a.info['settings']['diameters']])
        edges = np.flatnonzero(np.diff(f) > 5e-4 * f[1:]) + 1
        return [len(g) for g in np.split(f, edges)], [float(g[0]) for g in np.split(f, edges)]

    top = 0.98 * min(a.frequency_hz.max(), b.frequency_hz.max())
    (ma, fa), (mb, fb) = groups(a, top), groups(b, top)
    # every degenerate pair is there twice in both (e.g. the rotor's radial-translation pair near 5.7 kHz,
    # which the all-ones Lanczos start lost), single modes once, nothing listed twice; the groups are the
    # same modes (frequencies within 1 %, the coarse mesh's error is below 0.2 %)
    assert mb == ma and max(m for m in mb) == 2
    assert np.allclose(fb, fa, rtol=1e-2)


def test_random_start_is_deterministic(disk_model):
    f1 = disk_model.solve(0.0, n_modes=10).frequency_hz
    f2 = fem.build(disk_model.case, "disk").solve(0.0, n_modes=10).frequency_hz
    assert np.array_equal(f1, f2)   # fixed seed: byte-identical


def test_stiffness_inertia_from_monotonicity_equals_a_factorisation_at_every_speed():
    # neg K(Omega) is non-decreasing in Omega^2 (K0 > 0): two equal counts fix every speed between them, so
    # the model answers most speeds without factorising. Each answer must equal a direct LDL^T count (exact
    # integers), below, between and past the n = 2 and n = 3 critical speeds (25217, 26521 rpm, paper disk)
    model = fem.build(load_case("paper", ["fem.mesh_size=4e-3", "speeds.max_rpm=40000"]), "disk")
    model.solve(5000.0, n_modes=8)                                   # rest basis, the probe, the count at 5000
    proven = max(t for t, n in model._negatives.items() if n == 0)
    assert proven >= model.case.omega(24000.0) ** 2                  # one probe at 98 % of the Ritz estimate
    made = len(model._negatives)
    assert model.stiffness_inertia(12000.0) == 0 and len(model._negatives) == made   # bracketed: no factorisation
    for rpm in (3000.0, 24000.0, 25800.0, 27000.0, 30000.0, 24500.0, 26000.0):
        M, _, _, K = model.matrices(rpm)
        s = eigen.scale_factors(model._K0)
        assert model.stiffness_inertia(rpm) == eigen.inertia(eigen.scaled(K, s)), rpm
    assert model.stiffness_inertia(27000.0) == 4 and model.stiffness_inertia(25800.0) == 2


def test_fast_hermitian_count_equals_the_real_form_count_on_fe_matrices(disk_model):
    # the gyroscopic count's two routes (1x1-pivot L D L^H of H, Bunch-Kaufman L D L^T of its real form) must give
    # the same integer on the FE's own H(w) = K - w^2 M + i w G, at shifts anywhere (not only in gaps) and speeds
    # past the first critical speeds (an indefinite K(Omega))
    from diskxval.fem.pardiso_hermitian import hermitian_negatives
    from diskxval.fem.dofscale import scale_factors, scaled
    for rpm in (5000.0, 30000.0):
        M, _, G, K = disk_model.matrices(rpm)
        s = scale_factors(K)
        for f in (40.0, 333.0, 1234.0, 2900.0):
            w = 2 * np.pi * f
            H = scaled(K - w * w * M + 1j * w * G, s)
            assert hermitian_negatives(H) == eigen.inertia(H, real_form=True)


def test_a_wrong_fast_count_is_recounted_on_the_real_form_before_failing(disk_model, monkeypatch):
    # the 1x1-pivot count has no growth bound of its own: a count that disagrees with the modes is taken again with
    # Bunch-Kaufman pivots, so a bad fast count can never fail a complete solve
    import diskxval.fem.pardiso_hermitian as ph
    om = disk_model.case.omega(5000.0)
    M, _, G, K = disk_model.matrices(5000.0)
    lam, V = disk_model.rest_basis(14).solve(om, 14)
    calls = []
    honest = ph.hermitian_negatives
    monkeypatch.setattr(ph, "hermitian_negatives", lambda H: calls.append(1) or honest(H) + 1)
    assert eigen.check_gyroscopic_count(M, G, K, lam, V, 10) >= 10
    assert calls  # the fast route was taken (and was wrong by one) before the real form's recount
