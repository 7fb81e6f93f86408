"""One stored pattern per layout (fem/pattern.py, fem.coupling.assemble) and the products on it (fem/spmm.py,
fem.eigen.scaled_pencil / shifted): the same values as the sparse sums they replace, bit for bit."""
import numpy as np
import pytest
import scipy.sparse as sp

from diskxval import fem
from diskxval import load_case
from diskxval.memory import keep_freed_memory
from diskxval.fem import coupling, eigen, pardiso, spmm
from diskxval.fem.pattern import MAX_RUNS, UnionPattern, same_array, same_pattern

COARSE = ["fem.element=morley", "fem.mesh_size=4e-3"]


def _terms(seed=0, n=60):
    rng = np.random.default_rng(seed)
    out = []
    for density in (0.05, 0.1, 0.02):
        A = sp.random(n, n, density=density, random_state=rng, format="csr")
        out.append(sp.csr_matrix(A + A.T))
    return out


def _bitwise(A, B) -> bool:
    A, B = sp.csr_matrix(A).copy(), sp.csr_matrix(B).copy()
    for X in (A, B):
        X.eliminate_zeros()
        X.sort_indices()
    return np.array_equal(A.indptr, B.indptr) and np.array_equal(A.indices, B.indices) and \
        np.array_equal(A.data, B.data)


def test_fill_is_the_sparse_sum_bit_for_bit():
    # each entry receives its terms in the given order and 0 + x = x exactly: not a tolerance, the same bits
    T = _terms()
    u = UnionPattern(T)
    for X in T[:2]:
        u.keep(X)  # kept terms (runs or add.at) and a term met once (searchsorted) take both placement paths
    c = (2.5, -0.75, 1.0)
    A = u.fill(list(zip(T, c)))
    assert _bitwise(A, (c[0] * T[0] + c[1] * T[1]) + c[2] * T[2])
    assert A.nnz == u.nnz and not A.indices.flags.writeable  # the stored pattern, shared read-only


def test_kept_terms_of_one_pattern_share_positions_and_contiguous_runs_use_slices():
    A = sp.csr_matrix(sp.random(40, 40, density=0.2, random_state=3))
    B = sp.csr_matrix((np.arange(1.0, A.nnz + 1), A.indices, A.indptr), shape=A.shape)  # A's pattern
    u = UnionPattern([A, sp.identity(40, format="csr")])
    u.keep(A), u.keep(B)
    assert u.positions(A) is u.positions(B)
    runs = u._runs[id(u.positions(A))]
    assert (runs is None) == (len(np.flatnonzero(np.diff(u.positions(A)) != 1)) + 1 > MAX_RUNS - 1)
    assert _bitwise(u.fill([(A, 2.0), (B, 3.0)]), 2.0 * A + 3.0 * B)


def test_a_term_outside_the_pattern_is_refused():
    u = UnionPattern([sp.identity(5, format="csr")])
    with pytest.raises(ValueError, match="outside the stored pattern"):
        u.positions(sp.csr_matrix(np.ones((5, 5))))


@pytest.mark.parametrize("system", ["disk", "base", "rotor", "full"])
def test_coupled_mass_and_stiffness_share_one_pattern_and_keep_the_sparse_sum_values(system):
    case = load_case("paper", COARSE)
    model = fem.build(case, system)
    M, _, _, K = model.matrices(0.0)
    assert same_pattern(M, K) and same_array(M.indices, K.indices)  # one stored pattern: K - sigma M is a vector operation
    # the route it replaces: sum of the projected, scaled units and the spindle and bearing blocks
    proj = coupling.projection(system, model.disk, model.base)
    M0 = sp.csr_matrix(M.shape)
    K0 = sp.csr_matrix(M.shape)
    for name, part in (("disk", model.disk), ("base", model.base)):
        if name in proj.layout:
            M0 = M0 + proj.unit(name, "M1") * part.scale["rho_h"]
            K0 = K0 + proj.bending(name, part.scale)
    if "spindle" in proj.layout:  # the hub mass and bearing stiffness blocks, as sparse products
        hub, r = case.rotor.hub(case.disk), case.rotor
        m_d = model.disk.mass_total()
        P = proj.maps["spindle"]
        M0 = M0 + P.T @ sp.diags([hub["mass"], hub["mass"] + m_d, hub["mass"] + m_d, hub["It"], hub["It"]]) @ P
        foot = model.base.foot_operator(case.joint) if "base" in proj.layout else None
        L = coupling.bearing_operator(proj.maps, foot, case.joint.l, proj.n)
        K0 = K0 + L.T @ sp.diags([r.kz, r.kr, r.kr, r.k_theta, r.k_theta]) @ L
    assert _bitwise(M, M0) and _bitwise(K, K0)


def test_scaled_pencil_and_shift_on_the_stored_pattern_equal_the_general_route():
    case = load_case("paper", COARSE)
    M, _, _, K = fem.build(case, "full").matrices(0.0)
    s, Ks, Ms = eigen.scaled_pencil(K, M)
    assert same_array(Ks.indices, Ms.indices)
    s2 = eigen.scale_factors(K)
    assert np.array_equal(s, s2)
    assert _bitwise(Ks, eigen.scaled(K, s)) and _bitwise(Ms, eigen.scaled(M, s))
    assert _bitwise(eigen.shifted(Ks, Ms, -3.5), eigen.scaled(K, s) - (-3.5) * eigen.scaled(M, s))


@pytest.mark.skipif(not pardiso.available(), reason="MKL not loadable here")
def test_mkl_block_products_equal_scipys_to_rounding():
    # both sum each row's products in stored order up to SIMD regrouping: a few ulps apart (2e-16 measured)
    A = sp.csr_matrix(sp.random(300, 200, density=0.05, random_state=4))
    op = spmm.product(A)
    assert isinstance(op, spmm.MKLProduct)
    X = np.random.default_rng(5).standard_normal((200, 4))
    for x in (X, X[:, 0], np.asfortranarray(X), X.astype(complex) * (1 + 1j)):
        ref = A @ x
        got = op @ x
        assert got.shape == ref.shape
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-14 * np.abs(ref).max())
    assert np.array_equal(op @ X, op @ X)  # deterministic
    # stored zeros (a shared pattern) and empty rows: dropped from MKL's copy, the product unchanged
    Z = sp.csr_matrix(A.multiply(np.arange(300)[:, None] % 7 != 0))  # every 7th row empty
    Zs = sp.csr_matrix((np.where(np.arange(A.nnz) % 3 == 0, 0.0, A.data), A.indices, A.indptr), shape=A.shape)
    T = sp.csr_matrix(A.multiply(np.arange(300)[:, None] < 290))  # trailing empty rows
    for B in (Z, Zs, T, sp.csr_matrix((300, 200))):
        np.testing.assert_allclose(spmm.MKLProduct(B) @ X, B @ X, rtol=0, atol=1e-14 * max(np.abs(B @ X).max(), 1.0))
    with pytest.raises(ValueError, match="rows"):
        op @ np.ones((3, 2))


def test_without_the_pardiso_backend_the_mass_products_stay_scipys(monkeypatch):
    monkeypatch.setenv("DISKXVAL_FEM_SOLVER", "superlu")
    M = sp.identity(4, format="csr")
    assert eigen.mass_product(M, None) is M


def test_keep_freed_memory_is_set_once_and_answers_the_same():
    first = keep_freed_memory()
    assert keep_freed_memory() is first
