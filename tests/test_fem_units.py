"""Reuse between builds (fem/units.py, the ordering cache of fem/eigen.py): same numbers as a fresh build."""
import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as sla
from skfem import MeshTri

from diskxval import fem
from diskxval import load_case
from diskxval.fem import eigen, units
from diskxval.fem.assembly import assemble
from diskxval.fem.forms import bending, mass, prestress, spin, spin_softening
from diskxval.fem.plane_stress import SpinStress
from diskxval.meshes.annulus import annulus

COARSE = ["fem.mesh_size=6e-3", "fem.n_modes=8"]


def _rel(A, B) -> float:
    return float(abs(A - B).max() / abs(B).max())


@pytest.mark.parametrize("element", ["morley", "argyris"])
def test_scaled_unit_matrices_equal_a_fresh_assembly(element):
    # K = D [K_lap - (1 - nu) K_twist] and rho h M_1 are exact identities of the forms; scaling only rounds
    # (1e-16 per entry measured), so 1e-12 leaves room while any wrong coefficient (nu, h^3, rho) is O(1)
    disk = load_case("paper", ["disk.nu=0.22", "disk.h=0.6e-3", "disk.rho=2400", "disk.E=1.1e11"]).disk
    mesh = MeshTri(*annulus(disk.a, disk.b, 6e-3))
    u = units.PlateUnits(mesh, element)
    b = u.basis
    rho_h = disk.rho * disk.h
    assert _rel(u.bending(disk.D, disk.nu), assemble(bending, b, D=disk.D, nu=disk.nu)) < 1e-12
    assert _rel(u.mass(rho_h), assemble(mass, b, rho_h=rho_h)) < 1e-12
    A, B = u.spin(rho_h)
    assert _rel(A, assemble(spin, b, rho_h=rho_h)) < 1e-12
    assert _rel(B, assemble(spin_softening, b, rho_h=rho_h)) < 1e-12
    # the prestress from a plane-stress solve with the real E and rho (E cancels, rho scales the stress)
    fresh = assemble(prestress, b, h=disk.h, **SpinStress(mesh, disk).stress(b))
    assert _rel(u.prestress(disk), fresh) < 1e-12


def test_cache_hit_gives_the_numbers_of_a_fresh_build():
    case = load_case("paper", COARSE)
    units.clear()
    fresh = fem.build(case, "full").solve(0.0)
    n_cached = len(units._CACHE)
    hit = fem.build(case, "full")
    assert len(units._CACHE) == n_cached                          # disk and plate meshes reused, none added
    again = hit.solve(0.0)
    # bit for bit: the same unit matrices, scalings and (deterministic) ordering
    assert np.array_equal(again.eigenvalues, fresh.eigenvalues)
    assert np.array_equal(again.vectors, fresh.vectors)


def test_a_changed_geometry_field_misses_the_cache():
    case = load_case("paper", COARSE)
    units.clear()
    a = fem.build(case, "full")
    b = fem.build(case.with_overrides(["joint.xi=0.03"]), "full")   # the plate mesh resolves the foot: new mesh
    assert b.base.units is not a.base.units and b.disk.units is a.disk.units
    c = fem.build(case.with_overrides(["disk.b=0.022"]), "full")     # another annulus
    assert c.disk.units is not a.disk.units
    d = fem.build(case.with_overrides(["baseplate.h=1.1e-3", "disk.h=0.6e-3"]), "full")  # thickness: hit
    assert d.disk.units is a.disk.units and d.base.units is a.base.units


def test_disk_modulus_scales_every_frequency_by_sqrt_e_through_the_cache():
    # K is linear in E and nothing else depends on it (the prestress does not): 4 E gives 2x every
    # frequency; exact in the model, so only the solver's rounding is left: the two shifted matrices differ
    # (SHIFT is fixed, the spectrum moves), measured 1.5e-12 with PARDISO + block Lanczos -> 1e-11
    case = load_case("paper", COARSE)
    f1 = fem.build(case, "disk").solve(0.0).frequency_hz
    f4 = fem.build(case.with_overrides([f"disk.E={4 * case.disk.E!r}"]), "disk").solve(0.0).frequency_hz
    np.testing.assert_allclose(f4, 2 * f1, rtol=1e-11)


def test_cached_ordering_is_deterministic_and_solves():
    model = fem.build(load_case("paper", COARSE), "full")
    M, _, _, K = model.matrices(0.0)
    s = eigen.scale_factors(K)
    A = (eigen.scaled(K, s) - eigen.SHIFT * eigen.scaled(M, s)).tocsc()
    b = np.random.default_rng(3).standard_normal(A.shape[0])
    eigen.ORDERINGS.clear()
    x1 = eigen.factorize(A)(b)                  # computes the ordering
    x2 = eigen.factorize(A)(b)                  # reuses it
    assert np.array_equal(x1, x2)               # the factor never depends on what was factorised before
    x0 = sla.splu(A, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.1, options=dict(SymmetricMode=True)).solve(b)
    # against SuperLU's own ordering run: the same solve to rounding (condition of the scaled matrix ~1e5)
    assert np.abs(x1 - x0).max() < 1e-9 * np.abs(x0).max()
    assert np.abs(A @ x1 - b).max() < 1e-8 * np.abs(b).max()


def test_scaled_equals_the_diagonal_products():
    rng = np.random.default_rng(0)
    A = sp.random(40, 40, density=0.2, random_state=rng).tocsr()
    s = rng.uniform(0.5, 2.0, 40)
    S = sp.diags(s)
    # the same products (s_i a_ij) s_j, in the same order: bit for bit
    assert np.array_equal(eigen.scaled(A, s).toarray(), (S @ A @ S).toarray())


def test_coupled_matrices_from_projected_units_equal_a_direct_projection():
    # the system matrices from cached T^T X_1 T, scaled, against T^T X T of freshly assembled part matrices
    # plus the joint terms (the pre-cache route); rounding only (1e-12)
    from diskxval.fem import coupling
    case = load_case("paper", COARSE + ["baseplate.h=0.8e-3", "disk.nu=0.25"])
    model = fem.build(case, "full")
    d, b, maps = model.disk, model.base, model.maps
    Td, Tb = maps["disk"], maps["base"]
    Kd = assemble(bending, d.basis, D=case.disk.D, nu=case.disk.nu)
    Kb = assemble(bending, b.basis, D=case.baseplate.D, nu=case.baseplate.nu)
    r = case.rotor
    L = coupling.bearing_operator(maps, b.foot_operator(case.joint), case.joint.l, model.ndof)
    K0 = Td.T @ Kd @ Td + Tb.T @ Kb @ Tb + L.T @ sp.diags([r.kz, r.kr, r.kr, r.k_theta, r.k_theta]) @ L
    assert _rel(model._K0, K0) < 1e-12
    Md = assemble(mass, d.basis, rho_h=case.disk.rho * case.disk.h)
    Mb = assemble(mass, b.basis, rho_h=case.baseplate.rho * case.baseplate.h)
    M_parts = Td.T @ Md @ Td + Tb.T @ Mb @ Tb
    P = maps["spindle"]
    hub, m_d = r.hub(case.disk), float(d.rigid[:, 0] @ Md @ d.rigid[:, 0])  # 1^T M 1 of W = 1
    hub_mass = [hub["mass"], hub["mass"] + m_d, hub["mass"] + m_d, hub["It"], hub["It"]]
    assert _rel(model._M, M_parts + P.T @ sp.diags(hub_mass) @ P) < 1e-12
    model.matrices(1.0)
    G1, K2 = model._spin                                               # per rad/s and per (rad/s)^2
    A = assemble(spin, d.basis, rho_h=case.disk.rho * case.disk.h)
    Ip = r.hub(case.disk)["Ip"]
    skew = sp.csr_matrix(([Ip, -Ip], ([3, 4], [4, 3])), shape=(5, 5))
    assert _rel(G1, Td.T @ (A - A.T) @ Td + P.T @ skew @ P) < 1e-12
    sol = SpinStress(d.mesh, case.disk)
    S = assemble(prestress, d.basis, h=case.disk.h, **sol.stress(d.basis))
    B = assemble(spin_softening, d.basis, rho_h=case.disk.rho * case.disk.h)
    H = np.zeros((5, 5))
    H[3:, 3:] = case.disk.h * sol.hub_reaction()                       # the hub reaction (physics.md)
    assert _rel(K2, Td.T @ (S - B) @ Td + P.T @ sp.csr_matrix(H) @ P) < 1e-12


def test_cache_hit_at_speed_gives_the_numbers_of_a_fresh_build():
    # spin, softening and the unit prestress come from the cache on the second build; the first one
    # builds them (and every ordering) from nothing: bit-identical frequencies and shares at 6000 rpm
    from diskxval.fem import coupling
    case = load_case("paper", COARSE)
    units.clear()
    coupling._PROJECTIONS.clear()
    eigen.ORDERINGS.clear()
    fresh = fem.build(case, "rotor").solve(6000.0)
    hit = fem.build(case, "rotor").solve(6000.0)
    assert np.array_equal(hit.eigenvalues, fresh.eigenvalues)
    assert np.array_equal(hit.energy, fresh.energy)
