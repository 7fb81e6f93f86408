"""Base excitation load ``M r`` of both models (issue 24): effective masses against closed forms and the sum rule.

With mass-normalised modes ``phi_i`` the effective mass of mode ``i`` is ``(phi_i^T M r)^2``, and over every mode
``sum_i (phi_i^T M r)^2 = (M r)^T M^-1 (M r)`` -> ``r^T M r``, the moving mass (Craig & Kurdila, *Fundamentals of
Structural Dynamics*, §10.4).  Checked against

* the simply supported rectangle: mode ``(m, n)`` carries ``64 / (pi^4 m^2 n^2)`` of the plate's mass for odd
  ``m``, ``n`` and nothing otherwise (``int sin = 2 L / (m pi)`` for odd ``m``);
* the clamped-free annulus on a fixed hub: the exact Bessel modes (``diskxval.exact.annulus_mode``) integrated by
  Gauss-Legendre, independent of either model;
* the rotor on its bearings, where ``r`` is in both models' span, so the sum is the rotor's mass exactly;
* the two models against each other on the full drive.
"""
import numpy as np
import pytest
import scipy.linalg as la
import scipy.sparse.linalg as sla

from diskxval import CaseError, fem, load_case, reduced
from diskxval.exact import annulus_frequency, annulus_mode, ss_plate_frequency
from diskxval.fem import base_motion as fbm
from diskxval.reduced import base_motion as rbm
from diskxval.threads import single_threaded_blas

SS = ["baseplate.edges=SSSS"]
ODD = [(1, 1), (1, 3), (3, 1), (3, 3)]


def navier_share(m: int, n: int) -> float:
    """Effective mass of the SS rectangle's mode (m, n) over the plate's mass."""
    return 64.0 / (np.pi**4 * m * m * n * n) if m % 2 and n % 2 else 0.0


def reduced_effective(model):
    """Frequencies [Hz], effective masses [kg] of every mode of a reduced model at rest, and the all-mode sum."""
    M, _, _, K = model.matrices(0.0)
    L = rbm.influence_load(model)
    with single_threaded_blas():                       # a shared 2-core machine: BLAS threads only contend
        w2, V = la.eigh(K, M)                          # V^T M V = I: mass-normalised
        total = float(L @ np.linalg.solve(M, L))
    return np.sqrt(np.abs(w2)) / (2 * np.pi), (V.T @ L) ** 2, total


def fem_effective(model, n_modes: int):
    """The same for the FE's lowest ``n_modes`` (the all-mode sum by one sparse solve ``M x = L``)."""
    M = model.matrices(0.0)[0]
    L = fbm.influence_load(model)
    modes = model.solve(0.0, n_modes=n_modes)
    V = np.real(modes.vectors)
    return np.asarray(modes.frequency_hz), (V.T @ L) ** 2, float(L @ sla.spsolve(M.tocsc(), L))


def at(f, values, target):
    return values[int(np.argmin(np.abs(f - target)))]


def plate_mass(case):
    p = case.baseplate
    return p.rho * p.h * p.La * p.Lb


def test_ss_plate_effective_masses_reduced():
    # beam functions of an SS edge are the sines: the exact modes, so only round-off is left (1e-12)
    model = reduced.build(load_case("paper", SS + ["reduced.plate_basis=beam", "reduced.plate_modes=36"]), "base")
    f, me, _ = reduced_effective(model)
    p, mass = model.case.baseplate, plate_mass(model.case)
    for m, n in ODD + [(1, 5), (5, 1), (2, 1), (1, 2), (2, 2)]:
        assert abs(at(f, me, ss_plate_frequency(p, m, n)) / mass - navier_share(m, n)) < 1e-12, (m, n)
    # the Legendre basis (auto, 122 functions) converges to them: 6.2e-7 measured on (1, 3); 1e-5 leaves
    # room for a changed basis size, not for a wrong load (a 1 % error in one integral is 2e-2)
    model = reduced.build(load_case("paper", SS), "base")
    f, me, _ = reduced_effective(model)
    for m, n in ODD:
        assert abs(at(f, me, ss_plate_frequency(p, m, n)) / mass - navier_share(m, n)) < 1e-5, (m, n)


def test_ss_plate_effective_masses_fem():
    # Argyris 6 mm: 2.7e-8 measured (quintic shapes, the SS modes converge fast); 1e-6
    model = fem.build(load_case("paper", SS + ["fem.mesh_size=6e-3"]), "base")
    f, me, _ = fem_effective(model, 12)
    p, mass = model.case.baseplate, plate_mass(model.case)
    for m, n in ODD + [(1, 5), (5, 1), (2, 1), (1, 2)]:
        assert abs(at(f, me, ss_plate_frequency(p, m, n)) / mass - navier_share(m, n)) < 1e-6, (m, n)


def test_sum_rule_reduced_plate_converges():
    # sines: the all-mode sum is exactly the Navier sum over the kept (m, n) -- an identity, round-off (1e-12) --
    # and it rises to the plate's mass as sines are added (16 -> 144: 0.837 -> 0.941)
    case = load_case("paper", SS)
    sums = []
    for count in (16, 64, 144):
        model = reduced.build(case.with_overrides(["reduced.plate_basis=beam", f"reduced.plate_modes={count}"]), "base")
        _, _, total = reduced_effective(model)
        navier = sum(navier_share(i + 1, j + 1) for i, j in model.assembly.plate.pairs)
        assert abs(total / plate_mass(case) - navier) < 1e-12
        assert rbm.moving_mass(model) == plate_mass(case)
        sums.append(total / plate_mass(case))
    assert sums[0] < sums[1] < sums[2] < 1
    # Legendre products + foot shapes: deficit 9.1e-2, 3.6e-2, 2.3e-2 measured at 20, 60, 120 functions
    deficits = [1 - reduced_effective(reduced.build(case.with_overrides([f"reduced.plate_modes={c}"]), "base"))[2]
                / plate_mass(case) for c in (20, 60, 120)]
    assert deficits[0] > deficits[1] > deficits[2] and deficits[2] < 3e-2


def test_sum_rule_fem_plate_first_order_in_h():
    # the FE's all-mode sum misses the consistent mass next to the supported nodes: a share ~ h / L
    # (measured 1.57e-2 at 8 mm, 7.7e-3 at 4 mm: ratio 2.04); first order means a ratio near 2 (1.7 .. 2.3)
    deficit = []
    for h in (8e-3, 4e-3):
        model = fem.build(load_case("paper", SS + [f"fem.mesh_size={h}"]), "base")
        M = model.matrices(0.0)[0]
        L = fbm.influence_load(model)
        assert abs(fbm.moving_mass(model) / plate_mass(model.case) - 1) < 1e-12   # the rectangle, meshed exactly
        deficit.append(1 - float(L @ sla.spsolve(M.tocsc(), L)) / fbm.moving_mass(model))
    assert 0 < deficit[1] < deficit[0] < 2e-2
    assert 1.7 < deficit[0] / deficit[1] < 2.3


def test_rotor_sum_rule_exact_in_both_models():
    # a rigid translation is in both rotors' spans (hub z with the disk's W = z): the sum is the moving mass to
    # round-off (1e-10), and the reduced model's moving mass is the case's rotor mass
    case = load_case("paper", ["fem.mesh_size=8e-3", "fem.element=morley"])
    model = reduced.build(case, "rotor")
    _, me, total = reduced_effective(model)
    assert abs(total / case.rotor.mass - 1) < 1e-10 and abs(me.sum() / total - 1) < 1e-10
    assert abs(rbm.moving_mass(model) / case.rotor.mass - 1) < 1e-12
    fe = fem.build(case, "rotor")
    M = fe.matrices(0.0)[0]
    L = fbm.influence_load(fe)
    assert abs(float(L @ sla.spsolve(M.tocsc(), L)) / fbm.moving_mass(fe) - 1) < 1e-10


def exact_disk_shares(disk, count: int = 3) -> list:
    """(frequency [Hz], effective mass / disk mass) of the exact annulus's axisymmetric modes (s, 0)."""
    x, w = np.polynomial.legendre.leggauss(200)
    r = disk.a + (disk.b - disk.a) * (x + 1) / 2
    w = w * (disk.b - disk.a) / 2
    out = []
    for s in range(count):
        R = annulus_mode(disk, 0, s)(r)
        rho_h = disk.rho * disk.h
        out.append((annulus_frequency(disk, 0, s), (2 * np.pi * rho_h * (w * R) @ r) ** 2
                    / (2 * np.pi * rho_h * (w * R * R) @ r) / disk.mass))
    return out


def test_disk_effective_masses_against_the_exact_annulus():
    case = load_case("paper", ["fem.mesh_size=6e-3"])
    exact = exact_disk_shares(case.disk)
    # reduced (auto sizes): 3e-7, 2e-6, 1.6e-5 measured (relative) on (0,0), (1,0), (2,0); 5e-5
    f, me, _ = reduced_effective(reduced.build(case, "disk"))
    for fe, share in exact:
        assert abs(at(f, me, fe) / case.disk.mass / share - 1) < 5e-5
    # FE Argyris 6 mm, over its own (polygonal) disk mass: 5e-5, 1.7e-4, 1.5e-4 measured; 5e-4 (O(h^2) shapes)
    model = fem.build(case, "disk")
    f, me, total = fem_effective(model, 30)
    for fe, share in exact:
        assert abs(at(f, me, fe) / fbm.moving_mass(model) / share - 1) < 5e-4
    assert 0 < 1 - total / fbm.moving_mass(model) < 2e-3     # the clamp ring's share (9.4e-4 measured)


def test_disk_sum_rule_converges_with_radial_functions():
    # the clamped radial functions cannot hold W = 1 at the clamp: the deficit falls as they are added
    # (0.154, 0.057, 0.018 measured at 2, 4, 8): at least halving per doubling
    d = []
    for radial in (2, 4, 8):
        model = reduced.build(load_case("paper", [f"reduced.radial={radial}", "reduced.diameters=1"]), "disk")
        d.append(1 - reduced_effective(model)[2] / rbm.moving_mass(model))
    assert d[0] > 2 * d[1] > 4 * d[2] > 0


def test_full_drive_effective_masses_reduced_vs_fem():
    # the drive's modes that carry the support motion (rocking pair, axial in/out of phase, plate modes): the
    # two models' shares of the moving mass agree to 2.8e-4 (absolute, FE 6 mm) measured; 1e-3
    case = load_case("paper", ["fem.mesh_size=6e-3"])
    rm, model = reduced.build(case, "full"), fem.build(case, "full")
    fr, mr, _ = reduced_effective(rm)
    ff, mf, _ = fem_effective(model, 30)
    mass_r, mass_f = rbm.moving_mass(rm), fbm.moving_mass(model)
    big = np.argsort(-mf)[:6]                    # 592, 412, 1550, 398, 3761, 4278 Hz
    for k in big:
        assert abs(at(fr, mr, ff[k]) / mass_r - mf[k] / mass_f) < 1e-3, ff[k]
    assert mf[big].sum() / mass_f > 0.7          # they carry most of it (0.747 measured)


def clamped_circle_share() -> float:
    """Effective mass / plate mass of the clamped circular plate's fundamental mode: ``W = J0(l r) - J0(l) / I0(l)
    I0(l r)`` on the unit disk, ``l`` the first root of ``J0 I1 + I0 J1`` (Leissa, *Vibration of Plates*, §2.1)."""
    from scipy.optimize import brentq
    from scipy.special import iv, jv
    lam = brentq(lambda v: jv(0, v) * iv(1, v) + iv(0, v) * jv(1, v), 2.5, 3.5)      # 3.19622
    x, w = np.polynomial.legendre.leggauss(200)
    r, w = (x + 1) / 2, w / 2
    W = jv(0, lam * r) - jv(0, lam) / iv(0, lam) * iv(0, lam * r)
    return float((2 * np.pi * (w * W) @ r) ** 2 / (2 * np.pi * (w * W * W) @ r) / np.pi)


def test_fem_general_plate_load():
    # a clamped circular plate (gmsh, supports as a reduction R): the moving mass is the polygon's rho h area
    # (6.7e-5 short of pi R^2 measured at 6 mm; 1e-3), and the fundamental carries the exact Bessel share 0.53107
    # (Argyris 6 mm: 2.6e-5 off measured; 1e-4)
    case = load_case("paper", ["baseplate.shape=outline", "baseplate.outline={circle = [0.03, 0.03, 0.04]}",
                               'baseplate.supports=[{kind = "clamped", on = "outline"}]', "fem.mesh_size=6e-3",
                               "joint.xi=0.03", "joint.zeta=0.03"])
    model = fem.build(case, "base")
    p = case.baseplate
    assert abs(fbm.moving_mass(model) / (p.rho * p.h * np.pi * 0.04**2) - 1) < 1e-3
    f, me, total = fem_effective(model, 6)
    assert abs(me[0] / fbm.moving_mass(model) / clamped_circle_share() - 1) < 1e-4
    assert me[0] < total < fbm.moving_mass(model)


def test_modal_baseplate_carries_the_fe_participation(tmp_path):
    # the FE's modal file writes phi^T M r per mode; the reduced model's modal baseplate uses it as its plate load.
    # Its base-excitation receptance then equals the FE's as the Ritz plate's does: measured FRAC 1 - 5e-8 (modal)
    # and 1 - 7e-9 (Ritz), the largest difference 1.7e-3 of the peak (60 modes, no inertial residual); a wrong sign
    # or a missing factor would give FRAC ~ 1 but an amplitude off by >= 2, hence the amplitude bound
    import xarray as xr
    from diskxval.compare.frf import frf
    from diskxval.compare.frf_metrics import frac
    from diskxval.fem.modal_export import write_baseplate_modal
    from diskxval.receptance import Damping
    case = load_case("paper", ["fem.mesh_size=6e-3"])
    path = write_baseplate_modal(case, tmp_path / "plate.nc", 60, grid=40)   # w read bilinearly on the grid
    modal = case.with_overrides(["reduced.plate=modal", f"reduced.plate_file={path}"])
    f = np.linspace(20.0, 3000.0, 150)
    H = {name: frf(c, "base", m, 0.0, ["support:z"], ["base:0.03,0.02"], f, Damping(zeta=0.01)).values[0, 0]
         for name, c, m in (("modal", modal, "reduced"), ("fem", case, "fem"))}
    assert frac(H["modal"], H["fem"]) > 1 - 1e-6
    assert np.max(np.abs(H["modal"] - H["fem"])) < 5e-3 * np.max(np.abs(H["fem"]))
    # a file without them (another program's, an older diskxval's): one line naming the setting, not a wrong load
    bare = tmp_path / "bare.nc"
    with xr.open_dataset(path, engine="scipy") as ds:
        ds.load().drop_vars("participation").to_netcdf(bare, engine="scipy")
    model = reduced.build(case.with_overrides(["reduced.plate=modal", f"reduced.plate_file={bare}",
                                               "reduced.plate_modes=6"]), "base")
    with pytest.raises(CaseError, match="participation"):
        rbm.influence_load(model)

