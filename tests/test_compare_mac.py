"""MAC primitives: invariances, clusters, principal angles, Procrustes, assignment with an 'unpaired' option."""
import numpy as np
import pytest

from diskxval.compare.mac import assign, automac, find_clusters, mac_matrix, procrustes, subspace_mac


def _rand(shape, seed=0):
    rng = np.random.default_rng(seed)
    return rng.standard_normal(shape) + 1j * rng.standard_normal(shape)


def test_mac_invariant_to_scale_and_complex_phase():
    A = _rand((50, 4))
    B = A * np.array([3.0, -0.2, 1e-6, 7.0]) * np.exp(1j * np.array([0.3, 2.0, -1.0, 3.1]))
    # a Hermitian MAC ignores any complex factor on a mode: the diagonal must be 1 to round-off
    assert np.allclose(np.diag(mac_matrix(A, B)), 1.0, atol=1e-12)
    # and the whole matrix equals the AutoMAC of A
    assert np.allclose(mac_matrix(A, B), automac(A), atol=1e-12)


def test_mac_of_orthogonal_travelling_waves_is_zero():
    t = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    fwd, bwd = np.exp(-1j * t), np.exp(1j * t)
    # forward and backward waves of one family are orthogonal on a full circle (exact for a uniform grid)
    assert mac_matrix(fwd[:, None], bwd[:, None])[0, 0] == pytest.approx(0.0, abs=1e-25)
    # while a standing wave cos = (fwd + bwd)/2 is half of each: per-vector MAC is useless across speeds
    assert mac_matrix(np.cos(t)[:, None], fwd[:, None])[0, 0] == pytest.approx(0.5, abs=1e-12)


def test_clusters_chain_by_relative_gap():
    f = [100.0, 300.0, 100.5, 200.0, 101.9, 0.0, 0.0]
    cl = [c.tolist() for c in find_clusters(f, 0.02)]
    # 100 -> 100.5 (0.5 % gap) -> 101.9 (1.4 % gap) chain into one cluster; two zero (rigid) modes pair up
    assert cl == [[5, 6], [0, 2, 4], [3], [1]]


def test_subspace_mac_is_basis_free_and_procrustes_recovers_rotation():
    A, _ = np.linalg.qr(_rand((40, 2), 1))   # modes are orthonormal in the mass-weighted observation space
    R = np.array([[np.cos(0.7), -np.sin(0.7)], [np.sin(0.7), np.cos(0.7)]]) * np.exp(0.4j)
    B = A @ R
    assert subspace_mac(A, B) == pytest.approx(1.0, abs=1e-12)   # same span, any basis
    # per-vector MAC on the rotated basis is far from 1 (cos^2-like), the reason clusters are needed
    assert mac_matrix(A[:, :1], B[:, :1])[0, 0] < 0.9
    An = A / np.linalg.norm(A, axis=0)
    Bn = B / np.linalg.norm(B, axis=0)
    T = procrustes(An, Bn)
    assert np.allclose(T.conj().T @ T, np.eye(2), atol=1e-12)      # unitary
    assert np.allclose(np.diag(mac_matrix(An, Bn @ T)), 1.0, atol=1e-10)


def test_procrustes_larger_side_keeps_complement():
    Y = np.eye(3, dtype=complex)
    X = Y[:, [1]]
    T = procrustes(X, Y)
    Z = Y @ T
    # first column reproduces X, the other two span what X has not
    assert mac_matrix(X, Z[:, :1])[0, 0] == pytest.approx(1.0, abs=1e-12)
    assert np.abs(X.conj().T @ Z[:, 1:]).max() < 1e-12


def test_assign_prefers_one_good_pair_to_two_mediocre():
    cost = np.array([[0.01, 0.30], [0.30, 5.0]])
    forbidden = np.array([[False, False], [False, True]])
    # (0,0) + two unpaired = 0.01 + 2*0.2 = 0.41 < 0.30 + 0.30: the clear match wins
    assert assign(cost, 0.2, forbidden) == [(0, 0)]
    # with cheap unpairing forbidden pairs never appear and rectangular input works
    assert assign(np.array([[0.1, 0.0, 0.2]]), 0.2, np.array([[False, True, False]])) == [(0, 0)]
