"""Labels a reader can lean on: unique per speed, whirl of rocking modes, part mix, rigid-body modes."""
import warnings

import numpy as np
import pytest

import fem
import reduced
from diskxval import load_case
from diskxval.modes import ModeLabel, UnsupportedPlateWarning, unique_labels
from compare.run import compare_modes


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
