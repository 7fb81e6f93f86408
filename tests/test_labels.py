"""Labels a reader can lean on: unique per speed, whirl of rocking modes, part mix, rigid-body modes."""
import warnings

import numpy as np
import pytest

from diskxval import fem
from diskxval import reduced
from diskxval import load_case
from diskxval.modes import ModeLabel, UnsupportedPlateWarning, unique_labels
from diskxval.compare.run import compare_modes


def _repeats_are_degenerate(modes, tol):
    """Every text that repeats belongs to one group of modes within ``tol`` of each other in frequency."""
    by = {}
    for f, lab in zip(modes.frequency_hz, modes.labels):
        by.setdefault(lab.text, []).append(f)
    return all((max(v) - min(v)) <= tol * max(v) for v in by.values() if len(v) > 1)


@pytest.mark.parametrize("rpm", [0.0, 5000.0])
def test_labels_unique_within_system_and_speed(rpm):
    case = load_case("paper")
    modes = reduced.build(case, "full").solve(rpm)
    # 1.4 % is the baseplate's physical split of the rocking pair; a repeated text may only be one such group
    assert _repeats_are_degenerate(modes, case.compare.cluster_tol)
    texts = [l.text for l in modes.labels]
    assert len(set(texts)) > 0.5 * len(texts)          # pairs share a text, nothing else does


def test_unique_labels_indexes_a_family_repeated_at_another_frequency():
    lab = ModeLabel(1, 0, "standing", "rocking")
    out = unique_labels([lab, lab, lab, lab], [1938.3, 1938.3, 5683.3, 5683.4], 0.02)
    # the tilt pair and the radial-translation pair: same family text, two distinct modes
    assert [l.text for l in out] == ["(0,1) rocking standing"] * 2 + ["(0,1) rocking standing #2"] * 2


def test_rocking_whirl_at_speed_and_part_mix():
    case = load_case("paper")
    rotor = reduced.build(case, "rotor").solve(5000.0)
    rock = [(f, l) for f, l in zip(rotor.frequency_hz, rotor.labels) if l.part == "rocking" and f < 2500]
    # the gyroscopic rocking pair splits into a backward (lower) and a forward (higher) whirl, n = 1
    assert [l.whirl for _, l in rock] == ["backward", "forward"] and all(l.n == 1 for _, l in rock)
    full = reduced.build(case, "full").solve(5000.0)
    rock = [l for f, l in zip(full.frequency_hz, full.labels) if l.part == "rocking" and f < 1200]
    # on the asymmetric plate the whirls are elliptical (|rho| ~ 0.15-0.2) but keep their sense: never standing
    assert len(rock) == 2 and {l.whirl for l in rock} == {"backward", "forward"}
    rest = reduced.build(case, "full").solve(0.0)
    mixed = [l for l in rest.labels if l.mix]
    # the 592 Hz axial mode carries 46 % axial and 38 % disk energy: no part dominates (< 60 %)
    assert any(l.mix == "axial+disk" and l.part == "axial" and "axial+disk" in l.text for l in mixed)
    # at rest (undamped) every eigenvector is real: nothing travels
    assert all(l.whirl == "standing" for l in rest.labels)


def test_free_plate_rigid_body_modes_are_labelled_paired_and_warned():
    case = load_case("paper", ["baseplate.edges=FFFF", "fem.mesh_size=4e-3", "fem.n_modes=10"])
    with pytest.warns(UnsupportedPlateWarning, match="unsupported"):
        a = reduced.build(case, "base").solve(0.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UnsupportedPlateWarning)
        b = fem.build(case, "base").solve(0.0)
    for m in (a, b):
        # three rigid-body modes (heave and two tilts) at 0 Hz, then elastic plate modes
        assert [l.text for l in m.labels[:3]] == ["rigid-body"] * 3 and not m.labels[3].rigid
        assert np.all(m.frequency_hz[:3] == 0.0) and m.frequency_hz[3] > 100.0
    cmp = compare_modes(a, b, case)
    rigid = [p for p in cmp.pairs if a.labels[p.a_index].rigid]
    # paired at 0 Hz: the rigid spans of the two models coincide (MAC after rotation ~1)
    assert len(rigid) == 3 and all(p.mac > 0.999 for p in rigid)


def test_reflected_backward_waves_past_the_critical_speed_in_both_models():
    # 28000 rpm: past the paper disk's n = 2 (25217 rpm) and n = 3 (26521 rpm) critical speeds; coarse FE
    # (4 mm, 14 modes: up to the (0,3) forward wave at 2758 Hz) -- the test is the labelling rule, not accuracy
    from diskxval.compare.models import build_model
    from diskxval.exact import spinning_annulus_frequency
    from diskxval.modes import REFLECTED
    case = load_case("paper", ["fem.mesh_size=4e-3", "fem.n_modes=14"])
    rpm = 28000.0
    for name, tol_hz in (("reduced", 0.05), ("fem", 0.5)):
        modes = build_model(case, "disk", name).solve(rpm)
        texts = [l.text for l in modes.labels]
        # one text per mode family: no "#2" anywhere on the axisymmetric disk (its pairs split at speed)
        assert not any("#" in t for t in texts) and len(set(texts)) == len(texts), name
        for n in (2, 3):
            refl = [(f, l) for f, l in zip(modes.frequency_hz, modes.labels) if (l.s, l.n) == (0, n) and l.reflected]
            fwd = [f for f, l in zip(modes.frequency_hz, modes.labels) if l.text == f"(0,{n}) disk forward"]
            assert len(refl) == 1 and len(fwd) == 1, (name, n)
            (f_b, lab), (f_f,) = refl[0], fwd
            assert lab.whirl == REFLECTED and lab.text == f"(0,{n}) disk backward (reflected)"
            # the labelling rule: below n Omega / 2 pi (f_rot - n Omega / 2 pi < 0), the true forward wave above
            assert f_b < n * rpm / 60 < f_f
            # kinematics of one rotating-frame frequency seen both ways: |f_b| + f_f = 2 n Omega / 2 pi exactly
            # (measured 1e-14 relative in the reduced model, 1e-9 in the FE model: round-off and solver tolerance)
            assert f_b + f_f == pytest.approx(2 * n * rpm / 60, rel=1e-7)
            # and the exact annulus: signed backward frequency -38.23 / -42.28 Hz (reduced within 0.009 Hz, its
            # basis error ~1e-5 of f_rot; 4 mm FE within 0.24 Hz, 3e-4 of f_rot ~ 1.4 kHz, the coarse mesh)
            exact = spinning_annulus_frequency(case.disk, n, 0, rpm, "backward")
            assert exact < 0 and abs(f_b + exact) < tol_hz


def test_rocking_forward_whirl_below_1x_is_not_a_reflection():
    # It = 2e-6 > Ip: the forward rocking whirl meets 1X near 37079 rpm (test_campbell_critical); above it the
    # whirl is below rpm / 60 but it is the spindle's forward whirl in the space frame, not a reflected wave
    case = load_case("paper", ["rotor.It=2e-6"])
    rpm = 39000.0
    modes = reduced.build(case, "rotor").solve(rpm)
    rock = [(f, l) for f, l in zip(modes.frequency_hz, modes.labels) if l.part == "rocking" and f < rpm / 60]
    assert any(l.whirl == "forward" for _, l in rock) and not any(l.reflected for _, l in rock)
    # the disk's waves past their critical speeds on this rotor (n = 2, 3, 4, 5: 25217, 26521, 32285, 38399 rpm,
    # the fixed-hub values, test_campbell_critical) are reflected, each once: the hub does not feel n >= 2
    assert sorted(l.n for l in modes.labels if l.reflected) == [2, 3, 4, 5]


# ---------------------------------------------------------------------------------------------------------------
# issue 22: distinct modes never share a text; exactly repeated pairs at speed; nodal circles of the elastic part
# ---------------------------------------------------------------------------------------------------------------
from diskxval.compare.models import build_model  # noqa: E402
from diskxval.modes import BOTH_WHIRLS, REPEAT_TOL  # noqa: E402


def _near(modes, f0, rel=1e-3):
    """Labels of the modes within ``rel`` of ``f0`` [Hz]."""
    return [l for f, l in zip(modes.frequency_hz, modes.labels) if abs(f / f0 - 1) < rel]


@pytest.mark.parametrize("model", ["reduced", "fem"])
def test_full_system_at_rest_distinct_modes_have_distinct_texts(model):
    # default FE mesh: its cos/sin pairs are repeated to ~3e-8 (a 4 mm Morley mesh splits them by ~1e-3,
    # more than REPEAT_TOL, and would number them as two modes); 40 modes reach 5 kHz
    case = load_case("paper", ["fem.n_modes=40"])
    modes = build_model(case, "full", model).solve(0.0)
    # a text shared by two modes only within an exactly repeated group
    assert _repeats_are_degenerate(modes, REPEAT_TOL)
    # the rocking pair split 1.4 % by the rectangular plate: two modes, two texts
    assert [l.text for l in _near(modes, 397.79)] == ["(0,1) disk standing"]
    assert [l.text for l in _near(modes, 403.52)] == ["(0,1) disk standing #2"]
    # the (1,1) disk pair split 0.4 % likewise; an exact cos/sin pair ((0,2), 547.6 Hz) still shares
    assert [l.text for l in _near(modes, 3099.3)] == ["(1,1) disk standing #2"]
    assert [l.text for l in _near(modes, 547.57)] == ["(0,2) disk standing"] * 2


@pytest.mark.parametrize("rpm", [10000.0, 20000.0])
@pytest.mark.parametrize("model", ["reduced", "fem"])
def test_repeated_radial_translation_pair_at_speed_reads_both_whirls(model, rpm):
    case = load_case("paper", ["fem.n_modes=30"])           # 30 FE modes reach the 5683 Hz pair
    modes = build_model(case, "rotor", model).solve(rpm)
    pair = _near(modes, 5683.35, rel=2e-5)
    # the hub's radial translation: x and y decoupled from the tilt, so forward and backward whirl share one
    # frequency at any speed (split ~1e-15) and the solver's basis is arbitrary: both read forward+backward
    assert len(pair) == 2 and all(l.whirl == BOTH_WHIRLS for l in pair)
    assert {l.text for l in pair} == {"(0,1) rocking forward+backward"}
    # no other mode is taken for a repeated pair (the gyroscopically split ones keep their sense; the axial
    # mode 7e-4 / 1.3e-4 away is not a member), and the split tilt pair still reads backward below forward
    assert sum(l.whirl == BOTH_WHIRLS for l in modes.labels) == 2
    assert [l.whirl for f, l in zip(modes.frequency_hz, modes.labels) if l.part == "rocking" and f < 2500] == [
        "backward", "forward"]


@pytest.mark.parametrize("model", ["reduced", "fem"])
def test_nodal_circles_of_the_elastic_deflection_when_the_hub_moves(model):
    case = load_case("paper", ["fem.n_modes=30"])
    rotor = build_model(case, "rotor", model).solve(0.0)
    full = build_model(case, "full", model).solve(0.0)
    # disk-dominated: the absolute field of these modes has a ~6 % circle at r ~ 6.5 mm from the hub's
    # motion (two sign changes on 400 radii from a); the disk's elastic deflection (field minus the rigid hub
    # motion) has one: s = 1
    assert {l.s for l in _near(rotor, 3073.6)} == {1}
    assert [l.text for l in _near(full, 2845.0)] == ["(1,0) disk"]
    assert {(l.s, l.n) for l in _near(full, 3086.8) + _near(full, 3099.3)} == {(1, 1)}
    # a softer tilt bearing (50 N m/rad) moves the hub's circle out past the first label radius: counted on the
    # space-fixed field it reads s = 2 (the old rule did); the elastic deflection still has one circle
    soft = build_model(load_case("paper", ["fem.n_modes=30", "rotor.ktheta=50"]), "rotor", model).solve(0.0)
    assert [l.text for l in _near(soft, 3172.5)] == ["(1,1) disk standing"] * 2
    # a mode dominated by the hub's motion is read on the space-fixed field from the clamp radius on: the
    # rocking pair and the axial mode, whose disk rim moves against the hub (one circle; elastic part: none)
    assert {(l.s, l.n) for l in _near(rotor, 1938.31)} == {(1, 1)}
    assert [l.text for l in _near(full, 592.15)] == ["(1,0) axial+disk"]
