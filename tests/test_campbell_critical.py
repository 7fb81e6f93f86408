"""Critical speeds: both models against the exact spinning annulus, and a sweep that reports each once."""
import numpy as np
import pytest
from scipy.optimize import brentq

from diskxval import fem
from diskxval import reduced
from diskxval import load_case
from diskxval.exact import annulus_critical_speed
from diskxval.workflows.campbell import run_campbell

#: three disks: the paper's, a thicker one and a stiffer one (critical speeds 25-35 krpm, inside max_rpm)
DISKS = [[], ["disk.h=0.8e-3"], ["disk.E=3.5e9"]]


def _model_critical(model, exact):
    """The model's own critical speed near ``exact``: Brent on its stiffness eigenvalue crossing zero.

    The bracket is exact +- 3e-4, three times the tolerance asserted: a model further off has no sign
    change there and brentq raises (the test fails).
    """
    lo, hi = exact * (1 - 3e-4), exact * (1 + 3e-4)
    j = model.stiffness_inertia(lo)
    return brentq(lambda s: model.stiffness_eigenvalue(s, j), lo, hi, xtol=1e-3)


@pytest.mark.parametrize("overrides", DISKS)
def test_reduced_critical_speeds_match_exact(overrides):
    case = load_case("paper", overrides)
    crit = {n: annulus_critical_speed(case.disk, n) for n in (2, 3)}
    model = reduced.build(case, "disk", speeds_rpm=[1.001 * max(crit.values())])   # sized up to the bracket's top
    for n in (2, 3):
        exact = crit[n]
        # converged reduced basis (8 radial functions): measured 1.5e-5 (n = 2) and 1.1e-5 (n = 3) for all three
        # disks (the relative error is scale-free: h and E only rescale the speed); 1e-4 is the brief's bound
        assert _model_critical(model, exact) == pytest.approx(exact, rel=1e-4)


def test_fem_critical_speeds_match_exact():
    # Argyris 2 mm (the paper case's converged mesh): the polygonal rim costs 5.4e-5 (n = 2) and 7.9e-5
    # (n = 3), identical for every disk of this geometry (h and E rescale the speed only), so the two other
    # disks are checked on n = 2; 3 mm would be 1.3e-4 and 1.8e-4 (> 1e-4)
    for k, overrides in enumerate(DISKS):
        case = load_case("paper", overrides + ["fem.mesh_size=2e-3"])
        model = fem.build(case, "disk")
        for n in ((2, 3) if k == 0 else (2,)):
            exact = annulus_critical_speed(case.disk, n)
            assert _model_critical(model, exact) == pytest.approx(exact, rel=1e-4)


def test_label_changes_without_a_zero_crossing_are_not_critical_speeds():
    # system full at 0-10000 rpm: the rocking/axial veering exchanges labels and many branches cross,
    # but no backward wave reaches 0 Hz (the first critical speed is near 25000 rpm)
    case = load_case("paper")
    res = run_campbell(case, "full", "reduced", np.linspace(0, 10000, 11), n_branches=10)
    tr = res.tracked[0]
    changes = sum(len(set(tr.labels[b])) > 1 for b in range(tr.n_branches))
    assert changes >= 1 and res.critical == ()
    assert "no critical speed in range" in res.summary()


def test_sweep_reports_each_critical_speed_once_paired_between_models(tmp_path):
    case = load_case("paper", ["fem.mesh_size=4e-3", "fem.n_modes=10"])   # coarse FE: the test is the bookkeeping
    # 2000 rpm steps: the n = 2 (25217) and n = 3 (26521) zeros fall inside steps, not on samples
    speeds = np.linspace(22000, 30000, 5)
    res = run_campbell(case, "disk", "both", speeds, n_branches=8)
    for tr in res.tracked:
        crit = res.critical_of(tr.model)
        # exactly the n = 2 and n = 3 backward waves, once each, nothing false (no n = 0, 1 or 4 zero here)
        assert [(c.n, c.s, c.order) for c in crit] == [(2, 0, 0), (3, 0, 0)], tr.model
        assert all("backward" in c.label and c.branch >= 0 for c in crit)
        model = reduced.build(case, "disk", speeds) if tr.model == "reduced" else fem.build(case, "disk")
        for c in crit:
            # root-found to xtol 1e-9 of the speed: agrees with an independent brentq to its xtol (1e-3 rpm)
            assert c.speed_rpm == pytest.approx(_model_critical(model, c.speed_rpm), abs=2e-3)
            # the tracked branch is continuous through 0 Hz: its signed frequency changes sign exactly once
            sf = tr.signed_freq[c.branch]
            assert np.count_nonzero(np.diff(np.sign(sf[np.isfinite(sf)])) != 0) == 1
    d = res.to_dict()
    pairs = d["critical_speed_pairs"]
    # both models find n = 2 and n = 3; the coarse FE (4 mm) sits 2-5e-4 above the reduced model
    assert [(p["n"], p["s"]) for p in pairs] == [(2, 0), (3, 0)]
    assert all(0 < p["diff_rel"] < 1e-3 for p in pairs)
    # the exact reference rides along on system disk: reduced within 2e-5 of it (measured 1.5e-5, 1.1e-5)
    errs = {(e["model"], e["n"]): e["error_rel"] for e in d["exact_errors"]}
    assert abs(errs[("reduced", 2)]) < 2e-5 and abs(errs[("reduced", 3)]) < 2e-5
    assert "critical speeds (root-found)" in res.summary() and "no instability" in res.summary()
    paths = res.save(tmp_path)
    assert all(p.exists() for p in paths)


def test_order_one_forward_rocking_whirl_meets_1x():
    # a rotor with transverse inertia well above its polar one (It = 2e-6 > Ip = 0.4e-6 kg m^2): the forward
    # rocking whirl rises slower than the spin and meets 1X (the paper's rotor, Ip > It, never does)
    case = load_case("paper", ["rotor.It=2e-6"])
    speeds = np.linspace(0, 40000, 21)
    res = run_campbell(case, "rotor", "reduced", speeds, n_branches=12)
    (c,) = [c for c in res.critical if c.order == 1]
    assert c.n == 1 and "rocking forward" in c.label
    # the model's own value: at the root its forward rocking whirl is at rpm / 60 (Brent xtol 1e-9 of the speed);
    # the same model: "auto" sizes for the sweep's range
    modes = reduced.build(case, "rotor", speeds).solve(c.speed_rpm)
    f = [f for f, l in zip(modes.frequency_hz, modes.labels) if l.part == "rocking" and l.whirl == "forward"][0]
    assert f == pytest.approx(c.speed_rpm / 60, rel=1e-8)
    # rigid-rotor check (It w^2 - Ip W w - k_theta = 0 at w = W): sqrt(k / (It - Ip)) = 38273 rpm; the flexible
    # disk and the translation coupling lower it by 3.1 % (measured 37079 rpm)
    rigid = np.sqrt(case.rotor.k_theta / (case.rotor.It - case.rotor.Ip)) * 60 / (2 * np.pi)
    assert 0.95 * rigid < c.speed_rpm < rigid
    # the order-0 critical speeds of the disk are unchanged by the rotor (n >= 2 waves do not move the hub): the
    # exact fixed-hub annulus values within the "auto" basis's accuracy 1e-4 (n = 5 at 38399 rpm: the auto basis
    # sized for 0-40000 rpm holds it)
    got = [x.speed_rpm for x in res.critical if x.order == 0]
    exact = [annulus_critical_speed(case.disk, n) for n in (2, 3, 4, 5)]
    assert len(got) == 4 and np.allclose(got, exact, rtol=1e-4), (got, exact)


def test_merged_result_keeps_what_each_model_reported():
    # validate combines a reduced and an FE sweep: nothing either reported may be dropped by the merge
    import dataclasses as dc

    from diskxval import load_case
    from diskxval.workflows.campbell import run_campbell
    case = load_case("paper", ["reduced.radial=2"])
    a = run_campbell(case, "disk", "reduced", np.linspace(24000.0, 27000.0, 7))
    b = dc.replace(a, tracked=tuple(dc.replace(t, model="fem") for t in a.tracked),
                   critical=tuple(dc.replace(c, model="fem") for c in a.critical))
    both = a.merged(b)
    assert len(both.tracked) == 2 and len(both.critical) == 2 * len(a.critical) >= 2
    assert both.instabilities == a.instabilities + b.instabilities and both.exact == a.exact
    assert [p["n"] for p in both.critical_pairs()] == [c.n for c in a.critical]


def test_summary_lists_an_approach_with_the_criterion_it_misses():
    import dataclasses

    from diskxval.compare.events import Veering
    case = load_case("paper")
    res = run_campbell(case, "full", "reduced", np.linspace(0, 1000, 6), n_branches=4)
    near = Veering(branches=(0, 1), speed_rpm=512.0, gap_hz=0.01, freq_hz=420.0, gap_rel=2.4e-5, zone_rpm=(400.0, 600.0),
                   exchange=1.0, mixing=0.3, labels_before=("(0,3) disk forward", "(1,2) disk backward"),
                   labels_after=("(1,2) disk backward", "(0,3) disk forward"), refined=True, partial=False,
                   reason="gap 2.4e-05 of f < tie_tol 1e-3: a crossing")
    tr = dataclasses.replace(res.tracked[0], approaches=(near,))
    text = dataclasses.replace(res, tracked=(tr,)).summary()
    # the summary names what was rejected and why, beside the real veerings
    assert "approach (not a veering) ('(0,3) disk forward', '(1,2) disk backward') near 512 rpm" in text
    assert "tie_tol 1e-3: a crossing" in text
