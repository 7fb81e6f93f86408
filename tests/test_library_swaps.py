"""Library swaps: SciPy's Rotation (test-geometry rotation, Kabsch fit), brentq (observed order) and ARPACK
(``eigsh`` on the project's factorisation) against what they replace, computed here from first principles."""
import math

import numpy as np
import pytest

from diskxval import fem, load_case
from diskxval.errors import CaseError
from diskxval.fem import eigen
from diskxval.measured.geometry import fit_rigid, rotation_from_angles
from diskxval.workflows.convergence import observed_order


def _axis_rotations(deg):
    """``Rz Ry Rx`` written out (the hand-made matrices rotation_from_angles used before SciPy's Rotation)."""
    ax, ay, az = np.radians(deg)
    Rx = np.array([[1, 0, 0], [0, math.cos(ax), -math.sin(ax)], [0, math.sin(ax), math.cos(ax)]])
    Ry = np.array([[math.cos(ay), 0, math.sin(ay)], [0, 1, 0], [-math.sin(ay), 0, math.cos(ay)]])
    Rz = np.array([[math.cos(az), -math.sin(az), 0], [math.sin(az), math.cos(az), 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def _kabsch(P, Q):
    """The hand-written Kabsch fit (SVD of the cross-covariance, det correction) that fit_rigid replaced."""
    cp, cq = P.mean(axis=0), Q.mean(axis=0)
    U, _, Vt = np.linalg.svd((P - cp).T @ (Q - cq))
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(Vt.T @ U.T))])
    R = Vt.T @ D @ U.T
    return R, cq - R @ cp


def _random_rotation(rng):
    """A uniformly random proper rotation: QR of a Gaussian matrix, signs fixed, det +1."""
    Q, R = np.linalg.qr(rng.standard_normal((3, 3)))
    Q = Q * np.sign(np.diag(R))
    return Q if np.linalg.det(Q) > 0 else -Q


def test_rotation_from_angles_is_rz_ry_rx_about_fixed_axes():
    rng = np.random.default_rng(11)
    for deg in rng.uniform(-360.0, 360.0, (200, 3)):
        # the same rotation computed two ways: a few ulps of the entries (measured 5.6e-16 over 500 draws)
        np.testing.assert_allclose(rotation_from_angles(deg), _axis_rotations(deg), rtol=0, atol=4e-15)
    # exact orientation checks: 90 deg about z takes x to y; about x (applied first) takes y to z
    np.testing.assert_allclose(rotation_from_angles([0, 0, 90]) @ [1.0, 0, 0], [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(rotation_from_angles([90, 0, 90]) @ [0, 1.0, 0], [0, 0, 1], atol=1e-15)


def test_kabsch_fit_recovers_a_known_rotation_and_equals_the_hand_written_fit():
    rng = np.random.default_rng(5)
    for trial in range(50):
        R0, t0 = _random_rotation(rng), rng.normal(size=3)
        P = rng.normal(size=(4 + trial % 5, 3))
        R, t = fit_rigid(P, P @ R0.T + t0)
        # noise-free: the fit is exact up to rounding of an SVD of O(1) data (measured < 1e-15)
        np.testing.assert_allclose(R, R0, atol=1e-12)
        np.testing.assert_allclose(t, t0, atol=1e-12)
        Q = P @ R0.T + t0 + 1e-2 * rng.normal(size=P.shape)  # noisy: the least-squares rotation, not R0
        Rh, th = _kabsch(P, Q)
        R, t = fit_rigid(P, Q)
        # the same minimiser computed by another SVD: equal to rounding times the problem's conditioning
        # (well-separated singular values here; measured 1e-15, 1.3e-14 on unrelated random point sets)
        assert np.abs(R - Rh).max() < 1e-12 and np.abs(t - th).max() < 1e-12
        assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12)


def test_kabsch_fit_never_returns_a_reflection():
    rng = np.random.default_rng(8)
    P = rng.normal(size=(6, 3))
    mirrored = P * [1.0, 1.0, -1.0]  # the best orthogonal map is the mirror: a rotation must not be it
    R, _ = fit_rigid(P, mirrored)
    Rh, _ = _kabsch(P, mirrored)
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(R, Rh, atol=1e-12)  # the det-corrected Kabsch solution (measured 4e-16)


def _bisection(h, f):
    """The 200-step bisection ``observed_order`` used before brentq, as it was."""
    (h1, h2, h3), (f1, f2, f3) = h[-3:], f[-3:]
    target = (f1 - f2) / (f2 - f3)

    def g(p):
        return (h1**p - h2**p) / (h2**p - h3**p) - target

    lo, hi = 1e-3, 40.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if g(lo) * g(mid) <= 0 else (mid, hi)
    return 0.5 * (lo + hi)


def test_observed_order_by_brentq_equals_the_bisection():
    rng = np.random.default_rng(2)
    for _ in range(300):
        h = np.sort(rng.uniform(0.02, 1.0, 3))[::-1]
        p = rng.uniform(0.3, 8.0)
        f = 1.0 + h**p + 0.05 * rng.normal() * h**(p + 1)
        got = observed_order(h, f)
        if math.isnan(got):
            continue
        # both stop where the computed ratio changes sign; they differ by its rounding over its slope
        # (measured up to 8e-11 relative over 2000 draws, where two h are close and the ratio is flat)
        assert got == pytest.approx(_bisection(h, f), rel=1e-9)
    # an exact power law with refinement ratios 2 and 3: p recovered to rounding
    h = np.array([0.6, 0.3, 0.1])
    assert observed_order(h, 2.0 - 0.7 * h**2.5) == pytest.approx(2.5, rel=1e-10)
    assert math.isnan(observed_order([0.3, 0.2, 0.1], [1.0, 0.9, 0.95]))  # not monotone


def _cluster_mac(Va, Vb, M, w2, rel: float = 1e-6):
    """Per vector of ``Va``: the share of its M-norm in the span of the ``Vb`` vectors of its eigenvalue
    cluster (the MAC for a simple mode; a repeated pair's vectors are any basis of their plane)."""
    out = []
    for j in range(Va.shape[1]):
        near = np.flatnonzero(np.abs(w2 - w2[j]) <= rel * abs(w2[j]))
        c = Vb[:, near].T @ (M @ Va[:, j])
        out.append(float(c @ c / (Va[:, j] @ (M @ Va[:, j]))))
    return np.array(out)


@pytest.mark.parametrize("system", ["disk", "full"])
def test_arpack_and_block_lanczos_give_the_same_modes(system):
    case = load_case("paper-fit", ["fem.element=morley", "fem.mesh_size=6e-3"])
    M, _, _, K = fem.build(case, system).matrices(0.0)
    w_l, V_l = eigen.solve_symmetric(K, M, 16)  # the default: block Lanczos
    w_a, V_a = eigen.solve_symmetric(K, M, 16, eigensolver="arpack")
    # the same factorisation of the same scaled pencil and the same convergence test (residual 1e-10 in
    # (K - sigma M)^-1 M, so eigenvalue errors ~1e-20): what is left is the rounding of the shifted operator
    # (condition ~1e8 here), measured 2e-14 (disk) and 1e-13 (full); 1e-10 is the documented FE agreement
    np.testing.assert_allclose(w_a, w_l, rtol=1e-10)
    np.testing.assert_allclose(V_a.T @ (M @ V_a), np.eye(16), atol=1e-12)  # M-orthonormal, as the Lanczos's
    # vectors: eigenvector errors ~ residual / relative gap (1e-10 / 1e-3 at the closest split pair): MAC 1
    assert _cluster_mac(V_a, V_l, M, w_l).min() > 1 - 1e-8
    assert _cluster_mac(V_l, V_a, M, w_l).min() > 1 - 1e-8


def test_the_eigensolver_is_chosen_by_the_environment(monkeypatch):
    case = load_case("paper-fit", ["fem.element=morley", "fem.mesh_size=6e-3"])
    default = fem.build(case, "full").solve(0.0)
    monkeypatch.setenv("DISKXVAL_FEM_EIGENSOLVER", "arpack")
    assert eigen.eigensolver_name(None) == "arpack"
    fallback = fem.build(case, "full").solve(0.0)  # the whole solve: ARPACK, then the Sturm count certifies it
    assert fallback.frequency_hz == pytest.approx(default.frequency_hz, rel=1e-10)  # as above
    assert [lab.text for lab in fallback.labels] == [lab.text for lab in default.labels]
    monkeypatch.setenv("DISKXVAL_FEM_EIGENSOLVER", "lapack")
    with pytest.raises(CaseError, match=r"^DISKXVAL_FEM_EIGENSOLVER = 'lapack': expected one of lanczos, arpack$"):
        fem.build(case, "disk").solve(0.0)


def test_a_bad_eigensolver_setting_is_one_line_and_exit_2(monkeypatch, capsys, tmp_path):
    from diskxval.workflows.cli import main
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("DISKXVAL_FEM_EIGENSOLVER", "lapack")
    rc = main(["modes", "--model", "fem", "--set", "fem.element=morley", "--set", "fem.mesh_size=6e-3"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "DISKXVAL_FEM_EIGENSOLVER = 'lapack'" in err[0]
    assert not any(tmp_path.iterdir())  # nothing written
