"""Issue 22 item 1: both models sized from the band of interest, with no size settings at all.

The reduced ``"auto"`` sizes come from the reduced model's own convergence estimate (reduced/sizing.py); they
are checked here against things the estimate was not built from: exact plate frequencies (Navier SSSS, Levy
SCSC), the exact clamped-annulus critical speed, a much richer reduced basis, and the FE model.  The FE
``"auto"`` count is checked against an independent, larger solve.

FE runs use the paper case's Argyris 2 mm mesh: converged below the asserted 1e-3 (its own error against
1 mm is <= 1.1e-4 on the full system, docs/reduced.md section 5).
"""
from functools import lru_cache

import numpy as np
import pytest

from diskxval import fem, load_case, reduced
from diskxval.band import band_edge_hz
from diskxval.compare.run import compare_modes
from diskxval.exact import annulus_critical_speed, levy_plate_frequencies, ss_plate_frequency
from diskxval.reduced.sizing import choose_sizes

BAND = 5000.0


@lru_cache(maxsize=None)
def _fe(edges: str, system: str, rpm: float = 0.0):
    return fem.build(load_case("paper", [f"baseplate.edges={edges}"]), system).solve(rpm)


def _in_band(modes, fmax=BAND):
    f = np.asarray(modes.frequency_hz)
    return np.sort(f[(f > 1.0) & (f <= fmax)])


def test_the_paper_case_sets_no_size():
    case = load_case("paper")
    assert (case.reduced.diameters, case.reduced.radial, case.reduced.plate_modes, case.fem.n_modes) == ("auto",) * 4
    assert case.compare.band_hz == BAND


def test_ssss_plate_auto_within_1e_4_of_navier():
    # issue 22: the default 40-function basis was +2.2 % high on SSSS (4,1); auto must be <= 1e-4 of exact
    case = load_case("paper", ["baseplate.edges=SSSS"])
    got = _in_band(reduced.build(case, "base").solve())
    exact = np.sort([ss_plate_frequency(case.baseplate, m, n) for m in range(1, 12) for n in range(1, 12)])
    exact = exact[exact <= BAND]
    assert len(got) == len(exact) >= 10
    assert np.max(np.abs(got / exact - 1)) <= 1e-4


def test_scsc_plate_auto_within_1e_4_of_levy():
    case = load_case("paper", ["baseplate.edges=SCSC"])
    got = _in_band(reduced.build(case, "base").solve())
    exact = np.sort(levy_plate_frequencies(case.baseplate, BAND))
    assert len(got) == len(exact) >= 8
    assert np.max(np.abs(got / exact - 1)) <= 1e-4


@pytest.mark.parametrize("edges", ["SSSS", "SCSC", "FCFC", "CFFF", "CCCC"])
def test_base_auto_within_1e_3_of_fe(edges):
    case = load_case("paper", [f"baseplate.edges={edges}"])
    cmp = compare_modes(reduced.build(case, "base").solve(), _fe(edges, "base"), case)
    pairs = [p for p in cmp.pairs if max(p.freq_a, p.freq_b) <= BAND and p.freq_b > 1.0]
    fe_in_band = _in_band(_fe(edges, "base"))
    assert len(pairs) == len(fe_in_band)
    assert max(abs(p.error_pct) for p in pairs) <= 0.1   # 1e-3


@pytest.mark.parametrize("edges", ["SSSS", "SCSC", "FCFC", "CFFF", "CCCC"])
def test_full_auto_within_1e_3_of_fe(edges):
    # FCFC is the slowest plate to converge (its 4580 Hz plate-foot mode needs ~300 plate functions)
    case = load_case("paper", [f"baseplate.edges={edges}"])
    cmp = compare_modes(reduced.build(case, "full").solve(), _fe(edges, "full"), case)
    pairs = [p for p in cmp.pairs if max(p.freq_a, p.freq_b) <= BAND and p.freq_b > 1.0]
    assert len(pairs) == len(_in_band(_fe(edges, "full")))
    assert max(abs(p.error_pct) for p in pairs) <= 0.1


@pytest.mark.parametrize("rpm", [0.0, 20000.0])
def test_paper_full_system_to_5_khz_within_0p1_percent(rpm):
    # issue 22: every pair to 5 kHz within 0.1 % at 0 and 20000 rpm (the old defaults: +0.128 % at 4.9 kHz, and
    # the FE's 20 modes reached only 2.6 kHz)
    case = load_case("paper")
    red = reduced.build(case, "full", [rpm]).solve(rpm)
    fe_modes = _fe("CCCC", "full", rpm)
    assert float(np.max(fe_modes.frequency_hz)) >= band_edge_hz(case)   # the FE reaches the band edge
    cmp = compare_modes(red, fe_modes, case)
    pairs = [p for p in cmp.pairs if max(p.freq_a, p.freq_b) <= BAND]
    assert len(pairs) == len(_in_band(fe_modes)) >= 30
    assert max(abs(p.error_pct) for p in pairs) <= 0.1, max(pairs, key=lambda p: abs(p.error_pct))


def test_auto_estimate_is_an_honest_bound():
    # the chosen FCFC full sizes against a much richer basis (P = 600, S = 12) at the range's ends: within the
    # stated accuracy 1e-4 (the estimate is the change from the next basis, not the error: SAFETY = 0.5)
    case = load_case("paper", ["baseplate.edges=FCFC"])
    sizes = choose_sizes(case, "full")
    rich = case.with_overrides([f"reduced.diameters={sizes.diameters}", "reduced.radial=12",
                                "reduced.plate_modes=600"])
    for rpm in (0.0, 10000.0):
        f = _in_band(reduced.build(case, "full").solve(rpm))
        g = _in_band(reduced.build(rich, "full").solve(rpm))
        assert len(f) == len(g)
        assert np.max(np.abs(f - g) / g) <= 1e-4


def test_disk_campbell_to_40000_rpm_holds_n5_in_the_auto_basis():
    # issue 22: n = 5's critical speed (exact clamped annulus 38399.3 rpm) lies in a 0-40000 rpm range: the
    # auto basis must hold n = 5.  A 1.5 kHz band keeps n = 5 (2642 Hz at rest, its backward wave 1.9 kHz at
    # 10000 rpm) out of the default 0-10000 rpm basis, so only the Campbell's own range can bring it in
    from diskxval.workflows.campbell import run_campbell
    case = load_case("paper", ["compare.band_hz=1500"])
    assert choose_sizes(case, "disk").diameters == 4
    speeds = np.linspace(0, 40000, 81)
    res = run_campbell(case, "disk", "reduced", speeds)
    assert choose_sizes(case, "disk", speeds).diameters >= 5
    assert not res.critical_outside_basis
    crit = {(c.n, c.s): c.speed_rpm for c in res.critical if c.order == 0}
    exact = annulus_critical_speed(case.disk, 5, 0)
    assert abs(crit[(5, 0)] / exact - 1) <= 1e-4


def test_diameters_cover_the_band_in_the_space_fixed_frame():
    # every n whose lowest space-fixed frequency enters the band edge somewhere in 0..top is in the basis;
    # the first n left out stays above the edge at every speed (the exact annulus, not the model's scan)
    from diskxval.exact import spinning_annulus_frequency
    case = load_case("paper")
    for asked in (0.0, 20000.0, 30000.0):
        sizes = choose_sizes(case, "disk", [asked])
        N, top = sizes.diameters, sizes.top_rpm
        assert top == max(asked, 10000.0)   # speeds.campbell reaches 10000 rpm
        edge = band_edge_hz(case)
        speeds = np.linspace(0, top, 9)
        low = lambda n: min(abs(spinning_annulus_frequency(case.disk, n, 0, s, frame="rotating") - n * s / 60)
                            for s in speeds)
        assert low(N) <= edge < low(N + 1)


def test_an_explicit_number_wins_and_the_reasons_are_given():
    case = load_case("paper", ["reduced.diameters=3"])
    sizes = choose_sizes(case, "full")
    assert sizes.diameters == 3 and "diameters" not in sizes.chosen
    assert set(sizes.chosen) == {"radial", "plate_modes"}
    d = sizes.to_dict()
    assert "radial" in d["reasons"] and "plate_modes" in d["reasons"] and "system" in d["reasons"]
    assert 0 < d["estimate"] <= 0.5e-4


def test_fe_auto_lists_every_mode_to_the_band_edge():
    # the Sturm count against an independent solve with 12 more modes: the same modes below the edge
    case = load_case("paper", ["fem.mesh_size=4e-3", "fem.element=morley"])
    model = fem.build(case, "base")
    auto = model.solve()
    edge = band_edge_hz(case)
    more = model.solve(n_modes=len(auto.frequency_hz) + 12)
    below = np.asarray(more.frequency_hz)[np.asarray(more.frequency_hz) < edge]
    assert model.band_count() == len(below)
    assert np.allclose(np.asarray(auto.frequency_hz)[:len(below)], below, rtol=1e-9)
    assert max(auto.frequency_hz) >= edge
    assert auto.info["n_modes"]["chosen"] == "auto"


def test_zero_band_with_auto_sizes_is_refused(capsys):
    # one line naming the field, exit 2; with every size a number the band may be 0 (everything computed)
    from diskxval.workflows.cli import main
    assert main(["modes", "--system", "disk", "--set", "compare.band_hz=0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "compare.band_hz = 0" in err[0] and "Traceback" not in err[0]
    assert main(["modes", "--system", "disk", "--set", "compare.band_hz=0", "--set", "reduced.diameters=3",
                 "--set", "reduced.radial=4"]) == 0


def test_band_limited_solve_is_the_full_solve_cut_at_the_band():
    # the Campbell's fmax solve (LAPACK ?heevx on the coupled group) against the full eigh, cut at the same
    # frequency: the same roots to round-off (1e-10 relative: both are backward-stable Hermitian solvers) and
    # the same shapes (|v_a^H M v_b| = 1 to 1e-8)
    case = load_case("paper")
    model = reduced.build(case, "full")
    for rpm in (3000.0, 10000.0):
        full, cut = model.solve(rpm), model.solve(rpm, fmax=BAND)
        keep = np.asarray(full.frequency_hz) <= BAND
        np.testing.assert_allclose(cut.frequency_hz, np.asarray(full.frequency_hz)[keep], rtol=1e-10)
        lam_f, V_f = model.eigen(rpm)
        lam_c, V_c = model.eigen(rpm, fmax=BAND)
        M = model.assembly.M
        for j in range(len(lam_c)):
            i = int(np.argmin(np.abs(lam_f - lam_c[j])))
            assert abs(V_f[:, i].conj() @ M @ V_c[:, j]) == pytest.approx(1.0, abs=1e-8)


def test_frequencies_without_vectors_are_the_solve_s():
    # the sizing's eigenvalue-only route against the full solve, at rest (symmetric), spinning (Hermitian) and
    # damped (general): the same sorted |Im lambda| to round-off
    for over in ([], ["rotor.cz=5.0", "rotor.ctheta=1e-4"]):
        model = reduced.build(load_case("paper", over), "full")
        for rpm in (0.0, 7000.0):
            om = model.case.omega(rpm)
            f = np.sort(np.abs(model.solver.solve(om)[0].imag))
            np.testing.assert_allclose(model.solver.frequencies(om), f, rtol=1e-9, atol=1e-6)


def test_solve_above_the_sized_range_warns():
    # automatic sizes hold 0 .. top rpm only; a faster solve reports an accuracy nobody checked: a warning, once
    import warnings
    from diskxval.errors import SizingRangeWarning
    case = load_case("paper")
    model = reduced.build(case, "disk", speeds_rpm=[6000.0])
    top = model.sizes.top_rpm
    with warnings.catch_warnings():
        warnings.simplefilter("error", SizingRangeWarning)
        model.solve(top)                                   # the top itself is inside: no warning
        with pytest.raises(SizingRangeWarning, match="speed_rpm = .*above .* rpm.*speeds_rpm"):
            model.solve(1.01 * top)
        with pytest.raises(SizingRangeWarning):
            model.stiffness_spectrum(-1.02 * top)          # either direction of spin
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        model.solve(1.03 * top)
        model.solve(1.03 * top)
    assert sum(issubclass(w.category, SizingRangeWarning) for w in seen) == 1   # once per speed and model
    with warnings.catch_warnings():
        warnings.simplefilter("error", SizingRangeWarning)
        fixed = reduced.build(load_case("paper", ["reduced.diameters=4", "reduced.radial=4"]), "disk")
        assert len(fixed.solve(3 * top).frequency_hz) > 0  # explicit sizes: no sized range to leave
