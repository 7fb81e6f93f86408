"""Eigen-solvers: projection against the direct sparse solve, dense checks, damping, pairs."""
import numpy as np
import pytest
import scipy.linalg as la

from diskxval import fem
from diskxval import load_case
from diskxval.fem import eigen

CASE = load_case("paper", ["fem.element=morley", "fem.mesh_size=4e-3"])


def test_projection_matches_the_direct_gyroscopic_solve():
    model = fem.build(CASE, "full")
    for rpm in (5000.0, 10000.0):
        proj = model.solve(rpm, n_modes=16)
        direct = model.solve(rpm, n_modes=16, method="direct")
        assert proj.info["solver"] == "projection" and direct.info["solver"] == "direct"
        # rest modes + static corrections of K2, G1: measured 2e-8 at 5000 rpm, 2.4e-7 at 10000 rpm
        assert proj.frequency_hz == pytest.approx(direct.frequency_hz, rel=2e-6)


def test_conservative_roots_are_the_first_order_solve_s():
    # the Hermitian route of a conservative spinning solve (K > 0, G skew) against the general real eigen-solve of the
    # first-order form it replaces, on a random system: the same roots to round-off (1e-12 of the largest: LAPACK's
    # backward errors, measured 1e-14) and the same displacement shapes (MAC 1 - 1e-10 for separated roots)
    from diskxval.fem.gyroscopic import conservative_roots, upper_half
    rng = np.random.default_rng(3)
    q = 40
    X = rng.standard_normal((q, q))
    K = X @ X.T + 0.5 * np.eye(q)
    B = rng.standard_normal((q, q))
    G = 2.0 * (B - B.T)
    lam, Y = conservative_roots(K, G, 10)
    ref, R = upper_half(*la.eig(np.block([[np.zeros((q, q)), np.eye(q)], [-K, -G]])), damped=False)
    scale = np.abs(ref).max()
    assert np.max(np.abs(lam - ref[:10])) < 1e-12 * scale and np.all(lam.real == 0)
    R = R[:q, :10]
    mac = np.abs(np.sum(Y.conj() * R, axis=0)) ** 2 / (np.sum(np.abs(Y) ** 2, axis=0) * np.sum(np.abs(R) ** 2, axis=0))
    assert mac.min() > 1 - 1e-10
    assert conservative_roots(K - 2 * np.abs(np.linalg.eigvalsh(K)).min() * np.eye(q) - np.eye(q), G, 10) is None
    Z = np.diag(np.r_[0.0, np.ones(q - 1)])   # a zero root (a free structure): the general solve's business
    assert conservative_roots(Z + 1e-30 * np.eye(q), np.zeros((q, q)), 3) is None


def test_direct_solve_matches_a_dense_solve():
    model = fem.build(CASE.with_overrides(["fem.mesh_size=10e-3"]), "rotor")
    M, C, G, K = model.matrices(8000.0)
    n = M.shape[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-la.solve(M.toarray(), K.toarray()), -la.solve(M.toarray(), G.toarray())]])
    lam = la.eigvals(A)
    dense = np.sort(lam.imag[lam.imag > 0])[:10] / (2 * np.pi)
    sparse = model.solve(8000.0, n_modes=10, method="direct").frequency_hz[:10]
    assert sparse == pytest.approx(dense, rel=1e-9)  # same matrices, exact arithmetic up to rounding


def test_factorisation_backends_agree():
    model = fem.build(CASE, "disk")
    M, C, G, K = model.matrices(0.0)
    w_mmd, _ = eigen.solve_symmetric(K, M, 6, backend="superlu")
    w_col, _ = eigen.solve_symmetric(K, M, 6, backend="superlu-colamd")
    w_par, _ = eigen.solve_symmetric(K, M, 6, backend="pardiso")
    assert w_mmd == pytest.approx(w_col, rel=1e-10)  # orderings change speed, not answers
    assert w_par == pytest.approx(w_mmd, rel=1e-10)  # nor does the factorisation (PARDISO's LDL^T)
    try:
        import sksparse.cholmod  # noqa: F401  (optional backend)
    except ImportError:
        return
    w_chol, _ = eigen.solve_symmetric(K, M, 6, backend="cholmod")
    assert w_chol == pytest.approx(w_mmd, rel=1e-10)


def test_the_superlu_fallback_gives_the_default_answer(monkeypatch):
    # where MKL does not load the whole FE solve (Lanczos, Sturm count, labels) runs on SuperLU: the same
    # modes to the shifted operator's rounding (1e-10; measured 1e-12 here) and the same labels
    default = fem.build(CASE, "full").solve(0.0)
    monkeypatch.setenv("DISKXVAL_FEM_SOLVER", "superlu")
    fallback = fem.build(CASE, "full").solve(0.0)
    assert eigen.factor_backend(None) == "superlu"
    assert fallback.frequency_hz == pytest.approx(default.frequency_hz, rel=1e-10)
    assert [lab.text for lab in fallback.labels] == [lab.text for lab in default.labels]


def test_auto_falls_back_to_superlu_and_a_forced_pardiso_says_why(monkeypatch):
    from diskxval.fem import pardiso
    monkeypatch.delenv("DISKXVAL_FEM_SOLVER", raising=False)
    monkeypatch.setattr(pardiso, "available", lambda: False)
    monkeypatch.setattr(pardiso, "unavailable_reason", lambda: "libmkl_rt not found")
    assert eigen.factor_backend(None) == "superlu"
    with pytest.raises(ValueError, match="pardiso: MKL PARDISO is not available .libmkl_rt not found"):
        eigen.factor_backend("pardiso")


def test_a_bad_solver_setting_is_one_line_and_exit_2(monkeypatch, capsys, tmp_path):
    from diskxval.workflows.cli import main
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("DISKXVAL_FEM_SOLVER", "bogus")
    rc = main(["modes", "--model", "fem", "--set", "fem.element=morley", "--set", "fem.mesh_size=6e-3"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "DISKXVAL_FEM_SOLVER = 'bogus'" in err[0] and "Traceback" not in err[0]
    assert not any(tmp_path.iterdir())  # nothing written


def test_dampers_give_positive_damping_and_both_solvers_agree():
    case = CASE.with_overrides(["rotor.cz=20.0", "rotor.cr=20.0", "rotor.ctheta=1e-4"])
    model = fem.build(case, "rotor")
    proj, direct = model.solve(0.0, n_modes=10), model.solve(0.0, n_modes=10, method="direct")
    assert np.all(proj.damping_ratio >= -1e-12) and proj.damping_ratio.max() > 1e-3
    assert proj.frequency_hz == pytest.approx(direct.frequency_hz, rel=1e-8)  # measured 1.4e-9
    assert proj.damping_ratio == pytest.approx(direct.damping_ratio, rel=1e-4, abs=1e-9)


def test_a_repeated_pair_is_never_cut_in_half():
    modes = fem.build(CASE, "disk").solve(0.0, n_modes=1)
    # the lowest disk mode is the (0,1) cos/sin pair: asking for one returns both
    assert len(modes) == 2 and modes.labels[0].n == 1 == modes.labels[1].n


def test_fast_assembly_equals_scikit_fem_assembly():
    from skfem import Basis, MeshTri
    from diskxval.fem.assembly import assemble
    from diskxval.fem.elements import Argyris, Morley
    from diskxval.fem.forms import bending, mass, prestress, spin, spin_softening
    from diskxval.meshes.annulus import standard_annulus
    mesh = MeshTri(*standard_annulus(5.5e-3, 23e-3, 6e-3))
    for elem, order in ((Morley(), 4), (Argyris(), 10)):
        b = Basis(mesh, elem, intorder=order)
        s = np.linspace(1.0, 2.0, b.dx.size).reshape(b.dx.shape)  # a varying stress field
        for form, kw in ((bending, dict(D=2.0, nu=0.3)), (mass, dict(rho_h=1.5)), (spin, dict(rho_h=1.5)),
                         (spin_softening, dict(rho_h=1.5)), (prestress, dict(h=1.0, sxx=s, syy=2 * s, sxy=0.5 * s))):
            ref = form.assemble(b, **kw)
            # same sums in a different order: equal to rounding
            assert abs(assemble(form, b, **kw) - ref).max() <= 1e-12 * abs(ref).max()
