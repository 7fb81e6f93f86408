"""Reuse between sweep points (reduced/cache.py, issue 11 item 6): a cache hit is the fresh build, a changed
dependency misses, and the faster static-shape assembly (separable operators, Kronecker rich block) is the
dense assembly it replaced."""
import numpy as np
import pytest
from scipy.linalg import cho_factor, cho_solve, eigh

from diskxval import reduced
from diskxval import load_case
from diskxval.reduced import cache
from diskxval.reduced.assemble import DISKS
from diskxval.reduced.baseplate import BEAM_PLATES, product_matrices
from diskxval.reduced.plate_ritz import PLATES, _patch_rows, build_legendre_plate
from diskxval.reduced.products import SeparableProducts, kron_stiffness

MATRICES = ("M", "G1", "K0", "K2", "C")
#: fixed sizes: the "auto" sizing builds plates and disks of its own, which these exact hit/miss counts would see
FIXED = ["reduced.diameters=4", "reduced.radial=8", "reduced.plate_modes=40"]


def _eigs(model):
    return np.sort(model.eigen(3000.0)[0].imag)


def _fresh(case, system="full"):
    with cache.disabled():
        return reduced.build(case, system)


@pytest.mark.parametrize("overrides", [
    ["baseplate.h=5e-4"], ["baseplate.E=70e9", "baseplate.rho=2700"], ["rotor.kz=1e7", "rotor.kr=3e6"],
    ["disk.h=1e-3"], ["joint.l=0.008"], ["joint.xi=0.03"],
    ["reduced.plate_basis=beam", "reduced.plate_modes=30", "baseplate.h=3e-4"],
])
def test_cache_hit_is_the_fresh_build(overrides):
    cache.clear()
    base = ["reduced.plate_basis=beam", "reduced.plate_modes=30"] if "reduced.plate_basis=beam" in overrides else []
    reduced.build(load_case("paper", base), "full")        # warm: the paper geometry is cached
    case = load_case("paper", overrides)
    warm = reduced.build(case, "full")
    fresh = _fresh(case)
    assert sum(h for h, _, _ in cache.stats().values()) > 0   # the warm build did reuse something
    # the fresh build runs the same arithmetic (unit plate matrices scaled by D and rho h), so the
    # matrices are bit-identical: results never depend on which points a worker solved before
    for name in MATRICES:
        assert np.array_equal(getattr(warm.assembly, name), getattr(fresh.assembly, name)), name
    np.testing.assert_allclose(_eigs(warm), _eigs(fresh), rtol=1e-12, atol=0)  # the brief's tolerance


def test_disabled_builds_afresh_and_leaves_every_cache_alone():
    # every cache-hit test above compares a warm build with _fresh(); if cache.disabled() stopped bypassing the
    # caches, "fresh" would be the cached build itself and those comparisons could not fail.  So: exact counts
    # and object identities
    cache.clear()
    case = load_case("paper")
    warm = reduced.build(case, "full")
    before = cache.stats()
    fresh = _fresh(case)
    assert cache.stats() == before                   # no hit, no miss, no entry added or evicted
    for name in ("T", "M", "K"):                     # the geometry-only arrays were built again: new objects
        assert getattr(fresh.assembly.plate, name) is not getattr(warm.assembly.plate, name), name
    assert fresh.assembly.disk.M is not warm.assembly.disk.M
    again = reduced.build(case, "full")              # outside the block the cache serves the stored values
    assert again.assembly.plate.T is warm.assembly.plate.T and again.assembly.disk.M is warm.assembly.disk.M


def test_disabled_bypasses_the_lru_and_memo_themselves():
    import diskxval.cache as shared
    lru, store, built = shared.LRU("test: disabled bypass", 4), {}, []

    def make():
        built.append(object())
        return built[-1]

    first = lru.get("k", make)
    with cache.disabled():
        inside = [lru.get("k", make), shared.memo(store, "k", make)]
    # exact: inside the block both build (two more calls), return what they built, count and store nothing
    assert len(built) == 3 and inside == built[1:] and first is built[0]
    assert (lru.hits, lru.misses, len(lru)) == (0, 1, 1) and store == {}
    assert lru.get("k", make) is first and len(built) == 3  # and the stored value is served again afterwards


@pytest.mark.parametrize("override, store", [
    ("baseplate.La=0.08", PLATES), ("baseplate.Lb=0.05", PLATES), ("baseplate.nu=0.28", PLATES),
    ("baseplate.edges=CCCS", PLATES), ("joint.xi=0.03", PLATES), ("joint.zeta=0.02", PLATES),
    ("joint.foot=0.008", PLATES), ("reduced.plate_modes=36", PLATES),
    ("disk.a=0.006", DISKS), ("disk.b=0.0225", DISKS), ("disk.h=5e-4", DISKS), ("disk.rho=1100", DISKS),
    ("disk.E=3e9", DISKS), ("disk.nu=0.35", DISKS), ("reduced.diameters=3", DISKS), ("reduced.radial=6", DISKS),
])
def test_a_changed_dependency_misses(override, store):
    cache.clear()
    reduced.build(load_case("paper", FIXED), "full")
    misses = store.misses
    case = load_case("paper", FIXED + [override])
    warm = reduced.build(case, "full")
    assert store.misses == misses + 1          # exactly one new entry for the changed field
    np.testing.assert_allclose(_eigs(warm), _eigs(_fresh(case)), rtol=1e-12, atol=0)


def test_material_and_thickness_hit_the_plate_and_scale_it_exactly():
    # K_B = D K_1 and M_B = rho h M_1 (eqs. 2, 9): a plate-only system's frequencies scale as h sqrt(E / rho)
    # (D / rho h = E h^2 / 12 (1 - nu^2) rho).  Doubling h and E, quartering rho: factor 2 sqrt(8) exactly,
    # up to the eigen-solver's round-off (measured 1e-15; 1e-12 leaves room, a wrong scaling is O(1))
    cache.clear()
    a = reduced.build(load_case("paper", FIXED), "base")
    b = reduced.build(load_case("paper", FIXED + ["baseplate.h=8e-4", "baseplate.E=420e9", "baseplate.rho=2050"]),
                      "base")
    assert PLATES.hits == 1 and PLATES.misses == 1
    fa, fb = _eigs(a), _eigs(b)
    np.testing.assert_allclose(fb / fa, 2 * np.sqrt(8.0), rtol=1e-12)


def test_beam_basis_is_cached_on_its_own_fields():
    cache.clear()
    case = load_case("paper-fit")
    reduced.build(case, "base")
    reduced.build(case.with_overrides(["baseplate.h=5e-4", "joint.xi=0.03"]), "base")  # beam ignores the foot
    assert (BEAM_PLATES.hits, BEAM_PLATES.misses) == (1, 1)
    reduced.build(case.with_overrides(["baseplate.edges=CCCS"]), "base")
    assert BEAM_PLATES.misses == 2


def test_shared_arrays_are_read_only():
    cache.clear()
    case = load_case("paper")
    model = reduced.build(case, "full")
    pb, db = model.assembly.plate, model.assembly.disk
    for arr in (pb.T, db.M, pb.patch_average(case.joint.xi, case.joint.zeta, case.joint.foot)):
        with pytest.raises(ValueError):
            arr[0, 0] = 1.0        # a caller changing a shared value would change every later point
    pb.M[0, 0] += 0.0              # the scaled copy belongs to this model
    assert reduced.build(case, "full").assembly.plate.T is pb.T   # hit: the same shapes


def test_separable_operators_and_kronecker_block_equal_the_dense_product_matrices():
    # the paper's rich set (37 kept + 625 rich products, repeats included): M v, K v and the rich block
    # against reduced.baseplate.product_matrices, to round-off of the sums (entries up to ~1e12)
    pb = build_legendre_plate(load_case("paper").baseplate, 40, load_case("paper").joint)
    Ax, Ay = pb.fx.matrices(0.074), pb.fy.matrices(0.053)
    M, K = product_matrices(Ax, Ay, pb.pi, pb.pj, 1.0, 0.3, 1.0)
    op = SeparableProducts(Ax, Ay, pb.pi, pb.pj, 0.3)
    V = np.random.default_rng(0).standard_normal((pb.pi.size, 4))
    assert np.abs(op.mass(V) - M @ V).max() <= 1e-13 * np.abs(M @ V).max()
    assert np.abs(op.stiffness(V) - K @ V).max() <= 1e-13 * np.abs(K @ V).max()
    nk = 37
    Kr = kron_stiffness(Ax, Ay, pb.fx.rich, pb.fy.rich, 0.3)
    assert np.abs(Kr - K[nk:, nk:]).max() <= 1e-14 * np.abs(K).max()


@pytest.mark.parametrize("edges", ["CCCC", "FFFF", "CSFC"])
def test_static_shapes_equal_the_dense_solve(edges):
    # The previous algorithm, written out densely: Cholesky of the 625 x 625 rich block of
    # product_matrices, inertia relief, Gram-Schmidt with the dense M.  Plate frequencies of both bases
    # agree to 1e-11 (the solve's round-off: the static shapes are ~1e6 times stiffer than the lowest mode)
    case = load_case("paper", [f"baseplate.edges={edges}"])
    plate, joint = case.baseplate, case.joint
    with cache.disabled():
        pb = build_legendre_plate(plate, 40, joint)
    Ax, Ay = pb.fx.matrices(plate.La), pb.fy.matrices(plate.Lb)
    Mu, Ku = product_matrices(Ax, Ay, pb.pi, pb.pj, plate.D, plate.nu, plate.rho * plate.h)
    nk = 37
    loads = _patch_rows(pb, joint.xi, joint.zeta, joint.foot, 16).T
    Kr = Ku[nk:, nk:]
    el = np.flatnonzero(np.diag(Kr) > 1e-12 * np.diag(Kr).max())
    U = np.zeros((Ku.shape[0], 3))
    U[nk + el] = cho_solve(cho_factor(Kr[np.ix_(el, el)]), loads[nk + el])
    m0 = Mu[0, 0]
    S = np.zeros_like(U)
    for k in range(3):
        v = U[:, k].copy()
        for _ in range(2):
            v[:nk] -= Mu[:nk] @ v / m0
            v -= S[:, :k] @ (S[:, :k].T @ (Mu @ v)) / m0
        S[:, k] = v / np.sqrt(v @ Mu @ v / m0)
    T = pb.T.copy()
    T[:, nk:] = S
    mu_dense = eigh(T.T @ Ku @ T, T.T @ Mu @ T, eigvals_only=True)
    mu = eigh(pb.K, pb.M, eigvals_only=True)
    scale = mu.max()
    assert np.abs(mu - mu_dense).max() <= 1e-11 * scale
    keep = mu > 1e-6 * scale                  # elastic modes (FFFF has three rigid ones)
    np.testing.assert_allclose(mu[keep], mu_dense[keep], rtol=1e-10)


def test_a_grid_row_of_twenty_foot_positions_hits_on_the_next_row():
    # a grid sweep moves its last parameter fastest: (h, xi) visits the 20 xi plates once per h row,
    # so the cache must hold a whole row (an LRU smaller than the cycle would miss every time)
    cache.clear()
    case = load_case("paper")
    xis = np.linspace(0.01, 0.06, 20)
    for h in (4e-4, 5e-4):
        for xi in xis:
            c = case.with_overrides([f"baseplate.h={h}", f"joint.xi={xi}"])
            build_legendre_plate(c.baseplate, 40, c.joint)
    assert (PLATES.misses, PLATES.hits) == (20, 20)


@pytest.mark.parametrize("dx, dy", [(0, 0), (1, 0), (0, 2)])
def test_grid_evaluation_equals_the_products_at_scattered_points(dx, dy):
    # evaluate() on a tensor grid uses X^T C Y per function; 50 scattered grid points use the products
    # X_pi Y_pj T directly: the same numbers to round-off of the sums (1e-12 of the largest value)
    case = load_case("paper")
    pb = reduced.build(case, "base").assembly.plate
    x, y = np.linspace(0, case.baseplate.La, 25), np.linspace(0, case.baseplate.Lb, 25)
    X, Y = (a.ravel() for a in np.meshgrid(x, y, indexing="ij"))
    grid = pb.evaluate(X, Y, dx, dy)
    pick = np.random.default_rng(3).choice(X.size, 50, replace=False)
    direct = pb.evaluate(X[pick], Y[pick], dx, dy)
    assert np.abs(grid[pick] - direct).max() <= 1e-12 * np.abs(grid).max()
