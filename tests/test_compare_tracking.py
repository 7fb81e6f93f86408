"""Campbell tracking on toys with known answers: veering, crossing, hidden veering, travelling waves."""
import json

import numpy as np
import pytest

from diskxval import load_case
from toys import annulus_modes, two_dof_frequencies, two_dof_modes
from diskxval.compare.tracking import match_events, track

# the toy frequency matrix [[400 + 0.02 rpm, c], [c, 500]]: diagonal entries meet at 5000 rpm, gap there 2c
V_RPM = 5000.0
SPEEDS = np.linspace(0, 10000, 8)        # 1428.6 rpm steps: 5000 is not a sample, refinement must find it


@pytest.fixture(scope="module")
def case():
    return load_case("paper")


def test_veering_speed_and_gap_match_analytic(case):
    c = 10.0
    tr = track(SPEEDS, lambda s: two_dof_modes(case, s, coupling=c))
    assert len(tr.veerings) == 1 and not tr.crossings and not tr.approaches
    v = tr.veerings[0]
    # bounded minimisation with xatol = 1e-5 of the bracket (~3000 rpm): speed to < 1 rpm, gap to 1e-6 Hz
    assert v.speed_rpm == pytest.approx(V_RPM, abs=1.0)
    assert v.gap_hz == pytest.approx(2 * c, abs=1e-6)
    f = two_dof_frequencies(v.speed_rpm, coupling=c)
    assert v.freq_hz == pytest.approx(f.mean(), rel=1e-9)
    # the two branches swap character: (0,0) below -> above, and vice versa
    assert v.labels_before == ("(0,0) disk", "(1,0) disk") and v.labels_after == ("(1,0) disk", "(0,0) disk")
    # the zone edges are where the relative gap is back to 3x its minimum: Brent on the re-solved gap puts them
    # at the analytic speeds (xtol 1e-7 of 10000 rpm = 1e-3 rpm; 1e-2 allows the minimum's own 1e-5 rel. error)
    from scipy.optimize import brentq

    def rel(s):
        f = two_dof_frequencies(s, coupling=c)
        return (f[1] - f[0]) / f.mean()
    edges = [brentq(lambda s: rel(s) - 3 * v.gap_rel, *b, xtol=1e-9) for b in ((0, V_RPM), (V_RPM, 10000))]
    assert v.zone_rpm == pytest.approx(edges, abs=1e-2) and not v.partial
    # the characters are read at those edges: a two-mode veering there has exchanged 1 - 1/3^2 = 8/9 (orthonormal
    # shapes: the MAC is the squared cosine of twice the mixing angle, asin(1/3) at the edge); 4e-5 off because
    # the gap is relative to a mean frequency that moves across the zone
    assert v.exchange == pytest.approx(8 / 9, abs=1e-3)
    # frequency-continuous branches: the lower branch stays the lower one everywhere
    assert np.all(tr.freq[0] < tr.freq[1])
    json.dumps(tr.to_dict())


def test_crossing_of_different_symmetry(case):
    tr = track(SPEEDS, lambda s: two_dof_modes(case, s, coupling=0.0, same_symmetry=False))
    assert not tr.veerings and not tr.approaches and not tr.ambiguous
    (cx,) = tr.crossings
    # frequencies are linear in speed, so linear interpolation of the sign change is exact (round-off)
    assert cx.speed_rpm == pytest.approx(V_RPM, abs=1e-6)
    assert cx.freq_hz == pytest.approx(500.0, abs=1e-9)
    # each branch keeps its own shape (MAC 1), the two are orthogonal (MAC 0), also at the crossing speed
    assert cx.clean and cx.mac_own == pytest.approx(1.0, abs=1e-9) and cx.mac_cross < 1e-9
    assert cx.mac_at_crossing == pytest.approx(1.0, abs=1e-9)


def test_narrow_veering_is_not_taken_for_a_crossing(case):
    # c = 0.5 Hz: the veering is ~50 rpm wide, 30 times narrower than the step; MAC across the step is
    # ~0.995 with the *character*, so only the check at the would-be crossing speed reveals the mixing
    c = 0.5
    tr = track(SPEEDS, lambda s: two_dof_modes(case, s, coupling=c))
    assert not tr.crossings
    (v,) = tr.veerings
    assert v.speed_rpm == pytest.approx(V_RPM, abs=1.0) and v.gap_hz == pytest.approx(2 * c, abs=1e-6)
    # the refined step (4 halvings: 89 rpm) is still wider than the veering: flagged, not forced
    assert tr.ambiguous and all(a.speed_from <= V_RPM + 90 and a.speed_to >= V_RPM - 90 for a in tr.ambiguous)


def test_a_crossing_check_probes_without_recording_and_a_split_solves_again(case):
    # the would-be crossing of the narrow veering (c = 0.5 Hz) is checked at one speed, by probe_fn; its mixed shapes
    # split the step there, and the split solves that speed again with solve_fn: every recorded speed comes from
    # solve_fn, the same branches as without a probe (the FE's probe skips its spectrum count, campbell.py)
    solved, probed = [], []
    sol = lambda s: solved.append(s) or two_dof_modes(case, s, coupling=0.5)
    tr = track(SPEEDS, sol, probe_fn=lambda s: probed.append(s) or two_dof_modes(case, s, coupling=0.5))
    ref = track(SPEEDS, lambda s: two_dof_modes(case, s, coupling=0.5))
    assert probed and set(tr.speeds) <= set(solved) and set(probed) & set(tr.speeds)
    assert np.array_equal(tr.speeds, ref.speeds) and np.array_equal(tr.freq, ref.freq)
    # a clean crossing's check passes: its probe speed is never recorded, never solved by solve_fn
    solved, probed = [], []
    tr = track(SPEEDS, lambda s: solved.append(s) or two_dof_modes(case, s, coupling=0.0, same_symmetry=False),
               probe_fn=lambda s: probed.append(s) or two_dof_modes(case, s, coupling=0.0, same_symmetry=False))
    assert probed == [pytest.approx(V_RPM)] and V_RPM not in solved and len(tr.crossings) == 1


def test_travelling_waves_from_rest_and_their_crossings(case):
    speeds = np.arange(0, 12001, 1000.0)
    tr = track(speeds, lambda s: annulus_modes(case, s, angle=0.3))
    # degenerate cos/sin pairs at rest are re-based onto the travelling waves: no ambiguity, no veering
    assert not tr.ambiguous and not tr.veerings
    # (0,1) backward falls as 540 - rpm/60 and crosses the (0,0) mode at 430 Hz, i.e. at 6600 rpm
    cx = [c for c in tr.crossings if set(c.labels) == {"(0,0) disk", "(0,1) disk backward"}]
    assert len(cx) == 1 and cx[0].speed_rpm == pytest.approx(6600.0, abs=1e-6)
    assert all(c.clean for c in tr.crossings) and len(tr.crossings) == 14
    # each rest pair splits into one forward and one backward branch, slopes +-n/60 Hz per rpm
    b = [k for k in range(tr.n_branches) if tr.labels[k][0] == "(0,3) disk standing"]
    slopes = sorted((tr.freq[k, -1] - tr.freq[k, 0]) / 12000 for k in b)
    assert slopes == pytest.approx([-3 / 60, 3 / 60], abs=1e-12)


def test_plot_writes_one_figure_atomically(case, tmp_path):
    a = track(SPEEDS, lambda s: two_dof_modes(case, s, coupling=10.0))
    b = track(SPEEDS, lambda s: two_dof_modes(case, s, coupling=12.0, model="fem"))
    out = a.plot(tmp_path / "campbell.png", other=b, orders=(1,))
    assert out.exists() and out.stat().st_size > 10_000            # a real PNG, not an empty canvas
    assert sorted(p.name for p in tmp_path.iterdir()) == ["campbell.png"]   # no temporary left behind
    # the two models' events pair up: one veering, same speed, gaps 2c = 20 and 24 Hz
    (e,) = match_events(a, b)
    assert e["kind"] == "veering" and e["speed_a"] == pytest.approx(e["speed_b"], abs=1.0)
    assert (e["gap_a"], e["gap_b"]) == pytest.approx((20.0, 24.0), abs=1e-6)


def test_backward_wave_branch_continues_through_zero_with_the_exact_signed_frequency():
    from diskxval import reduced
    from diskxval.exact import spinning_annulus_frequency
    case = load_case("paper")
    model = reduced.build(case, "disk")
    speeds = np.linspace(20000, 30000, 6)
    tr = track(speeds, lambda s: model.solve(s, fmax=2500), n_branches=8)
    assert not tr.ambiguous          # the top branch leaves the 2500 Hz window and ends, unflagged
    for n in (2, 3):
        (b,) = [k for k in range(tr.n_branches) if tr.labels[k][0] == f"(0,{n}) disk backward"]
        exact = [spinning_annulus_frequency(case.disk, n, 0, s, "backward") for s in tr.speeds]
        # one branch, signed: positive before the critical speed, negative (reflected) after, equal to the
        # exact f_rot - n Omega / 2 pi within 0.05 Hz (the converged reduced basis is ~1e-5 of f_rot ~ 900 Hz)
        assert np.max(np.abs(tr.signed_freq[b] - exact)) < 0.05
        assert tr.sign[b, 0] == 1 and tr.sign[b, -1] == -1 and tr.labels[b][-1].endswith("(reflected)")


def test_critical_and_plot_module_examples_run():
    import doctest
    import diskxval.compare.campbell_plot
    from diskxval import compare
    import diskxval.compare.critical
    from diskxval import compare
    for mod in (compare.critical, compare.campbell_plot):
        res = doctest.testmod(mod, optionflags=doctest.ELLIPSIS)
        assert res.attempted > 0 and res.failed == 0


def test_plot_labels_never_overlap():
    from diskxval.compare.campbell_plot import spread_labels
    rng = np.random.default_rng(3)
    for _ in range(50):
        y = np.concatenate([rng.uniform(0, 1000, 12), np.full(5, 500.0)])   # clusters of equal end points
        p = spread_labels(y, 0.0, 1000.0, 30.0)
        q = np.sort(p)
        # at least one gap apart (1e-9 for round-off), inside the axis, and in the order of their branches
        assert np.all(np.diff(q) >= 30.0 - 1e-9) and q[0] >= -1e-9 and q[-1] <= 1000.0 + 1e-9
        assert np.array_equal(np.argsort(p, kind="stable"), np.argsort(y, kind="stable"))


def test_disk_sweep_through_critical_speeds_crosses_different_n_and_reports_no_veering():
    # the paper disk over 20000-30000 rpm (51 speeds, the CLI's `campbell --system disk` sweep): past the
    # critical speeds the reflected (0,3) wave and the (0,3) forward wave have one observed shape (MAC 1);
    # rotating a near-degenerate group onto both mixed the (0,3) forward / (1,2) backward crossing 50/50
    # and reported it as a 0.00 Hz "veering". Different n on an axisymmetric disk never couple: they cross.
    from diskxval import reduced
    from scipy.optimize import brentq
    from diskxval.exact import spinning_annulus_frequency
    from diskxval.modes import reflected_text
    from diskxval.workflows.campbell import run_campbell
    case = load_case("paper", ["reduced.diameters=4", "reduced.radial=8"])   # the branch set of the original report
    res = run_campbell(case, "disk", "reduced", np.linspace(20000, 30000, 51))
    (tr,) = res.tracked
    assert not tr.veerings and not tr.approaches and not tr.ambiguous
    assert all(c.clean for c in tr.crossings)
    for n3, (s, n) in (("(0,3) disk forward", (1, 2)), ("(0,3) disk forward", (1, 1))):
        (cx,) = [c for c in tr.crossings if set(c.labels) == {n3, f"({s},{n}) disk backward"}]
        def gap(rpm):
            return (spinning_annulus_frequency(case.disk, 3, 0, rpm, "forward")
                    - spinning_annulus_frequency(case.disk, n, s, rpm, "backward"))
        exact = brentq(gap, 28000, 30500, xtol=1e-6)     # 29814.78 and 28836.52 rpm
        # measured 0.56 and 0.11 rpm off: the reduced basis (~1e-5 of 2.9 kHz, 0.03 Hz) over the relative slope
        # of the two branches (0.084 Hz/rpm) is ~0.4 rpm, plus the linear interpolation across a 200 rpm step
        assert cx.speed_rpm == pytest.approx(exact, abs=2.0)
    # no "#2" on any branch, and the reflected branch name is the Modes label at that speed (one definition)
    assert not any("#" in t for b in tr.labels for t in b)
    end = reduced.build(case, "disk").solve(float(tr.speeds[-1]), fmax=8000)
    for n in (2, 3):
        (b,) = [k for k in range(tr.n_branches) if tr.labels[k][0] == f"(0,{n}) disk backward"]
        text = end.labels[tr.mode_index[b, -1]].text
        assert tr.labels[b][-1] == text == reflected_text(f"(0,{n}) disk forward") == f"(0,{n}) disk backward (reflected)"


def _two_branches(gap_mid, labels=("(0,0) disk", "(1,0) disk")):
    """Two branches around 100 Hz whose characters e1, e2 swap across speed 2 with a gap ``gap_mid`` there."""
    S = np.arange(5.0)
    half = np.array([2.0, 1.0, gap_mid / 2, 1.0, 2.0])
    freq = np.vstack([100 - half, 100 + half])
    e1, e2, mid = np.eye(2, dtype=complex)[:, [0]], np.eye(2, dtype=complex)[:, [1]], np.full((2, 1), 2 ** -0.5)
    lo = [e1, e1, mid, e2, e2]
    hi = [e2, e2, np.array([[2 ** -0.5], [-2 ** -0.5]], complex), e1, e1]
    shapes = [np.hstack([a, b]) for a, b in zip(lo, hi)]
    labs = (tuple([labels[0]] * 2 + ["?"] + [labels[1]] * 2), tuple([labels[1]] * 2 + ["?"] + [labels[0]] * 2))
    return S, freq, np.vstack([np.zeros(5, int), np.ones(5, int)]), shapes, labs


def test_a_veering_needs_a_resolved_gap_and_two_waves_that_can_couple():
    from diskxval.compare.events import find_veerings
    args = dict(veer_tol=0.1, exchange_min=0.5, zone_factor=3.0, data=None, tie_tol=1e-3)
    # a 1 Hz gap at 100 Hz (1e-2, ten times the tie tolerance) with a full exchange: a veering
    (v,), appr = find_veerings(*_two_branches(1.0), **args)
    assert not appr and v.gap_hz == pytest.approx(1.0, abs=1e-12) and v.exchange == pytest.approx(1.0, abs=1e-12)
    # 0.05 Hz (5e-4 < 1e-3): the tracker's tie, a basis the solver picks at will -- not a veering, an approach
    veer, (a,) = find_veerings(*_two_branches(0.05), **args)
    assert not veer and "tie tolerance" in a.reason
    # the same resolved gap between (0,3) and (1,2) disk waves: they cannot couple (n >= 2 has no net hub load),
    # on any system; (0,0)/(0,1) can on a non-axisymmetric one (hub heave and tilt through the plate), not on the disk
    veer, (a,) = find_veerings(*_two_branches(1.0, ("(0,3) disk forward", "(1,2) disk backward")), **args)
    assert not veer and "different n" in a.reason
    assert len(find_veerings(*_two_branches(1.0, ("(0,1) disk standing", "(0,0) disk")), **args)[0]) == 1
    veer, (a,) = find_veerings(*_two_branches(1.0, ("(0,1) disk standing", "(0,0) disk")), **args, axisymmetric=True)
    assert not veer and "different n" in a.reason


@pytest.mark.parametrize("model", ["reduced", "fem"])
def test_paper_full_system_axial_rocking_veering_is_still_found(model):
    # paper section 4 / Fig. 4: the (0,1) and (0,0) disk-dominated modes couple through the hub heave and
    # tilt on the plate and veer near 440 rpm with a 6.87 Hz gap (measured: reduced 443.7 rpm, 6.868 Hz;
    # FE at 6 mm 441.7 rpm, 6.870 Hz) -- 1.7e-2 of 410 Hz, 17 times the tie tolerance
    from diskxval.compare.models import build_model
    case = load_case("paper", ["fem.mesh_size=6e-3", "fem.n_modes=12"])   # coarse FE: its gap is converged
    tr = track(np.linspace(0, 1500, 7), build_model(case, "full", model).solve, n_branches=6)
    (v,) = tr.veerings
    # the upper member of the plate-split (0,1) pair (403.5 Hz at rest) is the one that veers: "#2" (issue 22)
    assert set(v.labels_before) == {"(0,1) disk standing #2", "(0,0) disk"} and v.exchange >= 0.5
    # 440 +- 10 rpm: the two models' minima differ by 2 rpm, a 6 mm mesh moves it by 1.3 rpm (4 mm: 443.0)
    assert v.speed_rpm == pytest.approx(442.7, abs=10.0)
    # gap 6.87 Hz: the coupling stiffness through the plate, both models within 0.02 Hz of each other
    assert v.gap_hz == pytest.approx(6.87, abs=0.05) and v.gap_rel > 10 * tr.settings["degenerate_tol"]
