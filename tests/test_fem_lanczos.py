"""fem.lanczos.block_lanczos against dense eigen-solutions, ARPACK and its own invariants."""
import numpy as np
import pytest
import scipy.linalg as la
import scipy.sparse as sp
import scipy.sparse.linalg as sla

from diskxval import fem, load_case
from diskxval.errors import NumericalError
from diskxval.fem import eigen
from diskxval.fem.lanczos import block_lanczos


def _pencil(n, seed, spectrum):
    """A sparse symmetric pencil with a known spectrum: K = B^T diag(spectrum) B, M = B^T B, B banded."""
    rng = np.random.default_rng(seed)
    B = sp.identity(n) + sp.diags([0.3 * rng.standard_normal(n - 1), 0.2 * rng.standard_normal(n - 2)], [1, 2])
    B = sp.csr_matrix(B)
    return (B.T @ sp.diags(spectrum) @ B).tocsr(), (B.T @ B).tocsr()


def _solver(K, M, sigma):
    lu = sla.splu((K - sigma * M).tocsc())
    return lu.solve


def _check(K, M, lam, V, k, rtol):
    exact = la.eigh(K.toarray(), M.toarray(), eigvals_only=True)[:k]
    lam = np.sort(lam)
    # residuals and eigenvalues against the dense solve of the same pencil
    np.testing.assert_allclose(lam, exact, rtol=rtol, atol=rtol * abs(exact).max())
    np.testing.assert_allclose(V.T @ (M @ V), np.eye(k), atol=1e-12)  # M-orthonormal to round-off
    return exact


def test_lowest_modes_of_a_pencil_with_repeated_pairs_match_the_dense_solution():
    # pairs (multiplicity 2, as the disk's n >= 1 modes) and a near-pair 1e-9 apart (a mesh-split pair):
    # block Lanczos must return both members; the eigenvalues are exact to the solve's rounding (1e-12)
    n = 600
    spec = np.arange(1.0, n + 1.0) ** 2
    spec[1] = spec[2] = 9.0
    spec[5] = spec[6] = 50.0
    spec[8], spec[9] = 90.0, 90.0 * (1 + 1e-9)
    K, M = _pencil(n, 1, spec)
    lam, V = block_lanczos(K, M, _solver(K, M, -1.0), -1.0, 20)
    _check(K, M, lam, V, 20, 1e-11)
    # each repeated group's vectors span the dense solution's eigenspace: principal angles below 1e-8
    # (vector error ~ residual 1e-10 / relative gap to the next group ~1e-2)
    w, U = la.eigh(K.toarray(), M.toarray())
    order = np.argsort(lam)
    lam, V = lam[order], V[:, order]
    for lo, hi in ((1, 3), (5, 7), (8, 10), (10, 11)):
        cos = la.svdvals(U[:, lo:hi].T @ (M @ V[:, lo:hi]))
        assert cos.min() > 1 - 1e-8


def test_rigid_body_modes_below_the_shift_are_found_as_zero():
    # K singular (3 zero eigenvalues, a free structure) and a negative shift: the zeros come out at round-off
    n = 300
    spec = np.r_[np.zeros(3), np.arange(1.0, n - 2.0) ** 2]
    K, M = _pencil(n, 2, spec)
    lam, V = block_lanczos(K, M, _solver(K, M, -0.5), -0.5, 8)
    exact = _check(K, M, lam, V, 8, 1e-10)
    assert np.allclose(np.sort(lam)[:3], 0.0, atol=1e-10) and np.all(exact[3:] > 0.5)


def test_an_invariant_krylov_space_is_extended_with_new_random_directions():
    # 3 distinct eigenvalues (multiplicity 40 each): a block of 8 spans an invariant space after 3 steps (24
    # dimensions), so the 12 lowest copies need the random-extension path; dense answer to 1e-10
    n = 120
    K, M = _pencil(n, 3, np.repeat([2.0, 5.0, 11.0], 40))
    lam, V = block_lanczos(K, M, _solver(K, M, 0.0), 0.0, 12, block=8)
    _check(K, M, lam, V, 12, 1e-10)


def test_a_multiplicity_within_the_block_size_is_found_whole():
    # 4 copies with a block of 6 (the FE's pairs have 2 with a block of 6): all four, to 1e-10
    n = 300
    spec = np.r_[np.full(4, 4.0), np.arange(10.0, 10.0 + n - 4)]
    K, M = _pencil(n, 8, spec)
    lam, V = block_lanczos(K, M, _solver(K, M, 0.0), 0.0, 8, block=6)
    _check(K, M, lam, V, 8, 1e-10)


def test_a_small_basis_forces_thick_restarts_and_still_converges():
    n = 500
    K, M = _pencil(n, 4, np.arange(1.0, n + 1.0) ** 1.5)
    solve = _solver(K, M, 0.0)
    calls = []
    lam, V = block_lanczos(K, M, lambda B: calls.append(B.shape[1]) or solve(B), 0.0, 10, block=4, max_basis=26)
    _check(K, M, lam, V, 10, 1e-10)
    assert sum(calls) > 26  # more columns solved than the basis holds: it restarted


def test_a_hopeless_budget_is_a_numerical_error_not_a_silent_answer():
    n = 500
    K, M = _pencil(n, 5, np.arange(1.0, n + 1.0))
    with pytest.raises(NumericalError, match="not converged"):
        block_lanczos(K, M, _solver(K, M, 0.0), 0.0, 10, block=2, max_basis=14, max_restarts=1, tol=1e-14)


def test_same_problem_gives_the_same_bits():
    n = 400
    K, M = _pencil(n, 6, np.arange(1.0, n + 1.0) ** 2)
    solve = _solver(K, M, -1.0)
    a = block_lanczos(K, M, solve, -1.0, 12)
    block_lanczos(K, M, solve, -1.0, 5, block=3)  # other work in between
    b = block_lanczos(K, M, solve, -1.0, 12)
    assert a[0].tobytes() == b[0].tobytes() and a[1].tobytes() == b[1].tobytes()


def test_fe_plate_modes_agree_with_arpack():
    # the paper's disk (Morley, 4 mm): the same pencil solved by ARPACK's single-vector Lanczos; both converge to
    # round-off of the shifted operator, whose conditioning (1e8 on these plate matrices) leaves ~1e-11
    model = fem.build(load_case("paper", ["fem.element=morley", "fem.mesh_size=4e-3"]), "disk")
    M, _, _, K = model.matrices(0.0)
    s = eigen.scale_factors(K)
    Ks, Ms = eigen.scaled(K, s), eigen.scaled(M, s)
    lu = sla.splu((Ks - eigen.SHIFT * Ms).tocsc())
    n = Ks.shape[0]
    op = sla.LinearOperator((n, n), matvec=lambda x: lu.solve(np.asarray(x, float)), dtype=float)
    ref = np.sort(sla.eigsh(Ks, 16, Ms, sigma=eigen.SHIFT, OPinv=op, which="LM",
                            v0=np.random.default_rng(0).standard_normal(n))[0])
    lam, V = block_lanczos(Ks, Ms, lu.solve, eigen.SHIFT, 16)
    np.testing.assert_allclose(np.sort(lam), ref, rtol=1e-10)
    np.testing.assert_allclose(V.T @ (Ms @ V), np.eye(16), atol=1e-12)


def test_bad_k_is_refused():
    K, M = _pencil(100, 7, np.arange(1.0, 101.0))
    with pytest.raises(ValueError, match="k = 100"):
        block_lanczos(K, M, _solver(K, M, 0.0), 0.0, 100)
