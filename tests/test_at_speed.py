"""Reduced vs FE at speed: the full system (disk, spindle, flexible baseplate) spinning.

The two models share no code below the case: the reduced model's gyroscopic, spin-softening and
membrane-prestress terms (eq. 6, 15) come from its Jacobi radial functions and closed-form stresses, the
FE model's from a plane-stress FE solve and element quadrature.  If either term is wrong in either model
the frequencies at speed part by far more than at rest.

FE settings: Argyris on a 5 mm mesh (coarse but sufficient: ~6200 DOFs, the FE error is O(h^2) and
measured 0.056 %, 0.069 %, 0.089 % at 4000, 8000, 12000 rpm, 0.036 %, 0.043 %, 0.056 % at 4 mm); the
reduced model runs at the case's own (converged) settings.
"""
import numpy as np
import pytest

from diskxval import fem
from diskxval import reduced
from diskxval.compare.run import compare_modes
from diskxval import load_case

SPEEDS = (4000.0, 8000.0, 12000.0)
FMAX = 2000.0  # Hz: the band of the paper's Table 4 and Fig. 4 (12 modes at every speed)


@pytest.fixture(scope="module")
def comparisons():
    case = load_case("paper", overrides=["fem.mesh_size=5e-3", "fem.element=argyris"])
    red, fe = reduced.build(case, "full"), fem.build(case, "full")
    out = {}
    for rpm in SPEEDS:
        a, b = red.solve(rpm), fe.solve(rpm)
        out[rpm] = (a, b, compare_modes(a, b, case))
    return case, out


@pytest.mark.parametrize("rpm", SPEEDS)
def test_every_mode_below_2khz_pairs_with_the_same_whirl(comparisons, rpm):
    _, res = comparisons
    a, b, cmp = res[rpm]
    pairs = [p for p in cmp.pairs if p.freq_b < FMAX]
    # 12 modes in the band at each speed (measured); none of the reduced ones is left unpaired
    assert len(pairs) >= 12
    assert not [u for u in cmp.unpaired if u["side"] == "a" and u["frequency_hz"] < FMAX]
    # forward / backward / standing as read from each model's own observed field: a Coriolis sign or a
    # wrong frame in either model would swap them
    assert all(a.labels[p.a_index].whirl == b.labels[p.b_index].whirl for p in pairs)
    assert {a.labels[p.a_index].whirl for p in pairs} >= {"forward", "backward"}
    # same complex shapes: measured min MAC 0.9999993, so 1 - 1e-5
    assert min(p.mac for p in pairs) > 1 - 1e-5


@pytest.mark.parametrize("rpm", SPEEDS)
def test_frequencies_at_speed_agree(comparisons, rpm):
    _, res = comparisons
    a, b, cmp = res[rpm]
    pairs = [p for p in cmp.pairs if p.freq_b < FMAX]
    err = np.array([abs(p.freq_a / p.freq_b - 1) for p in pairs])
    # within 0.15 %: twice the measured FE discretisation error at 5 mm (max 0.089 %, the (0,3) backward
    # wave at 12000 rpm).  The speed terms are large here (the (0,2) backward wave falls from 548 Hz at
    # rest to 226 Hz at 12000 rpm, the (0,0) mode stiffens by 5 %), so a 2 % error in the speed, 5 % in
    # the Coriolis term or 10 % in the prestress of either model fails by a wide margin.
    assert err.max() < 1.5e-3


def test_speed_moves_the_modes_far_more_than_the_models_differ(comparisons):
    # the check above is not vacuous: across 4000 -> 12000 rpm these waves move by more than 10 %
    # (backward waves fall, forward waves rise), over 60 times the 0.15 % agreement bound
    _, res = comparisons
    lo = {(a.labels[p.a_index].text): p.freq_b for a, b, cmp in [res[SPEEDS[0]]] for p in cmp.pairs}
    hi = {(a.labels[p.a_index].text): p.freq_b for a, b, cmp in [res[SPEEDS[-1]]] for p in cmp.pairs}
    moved = [abs(hi[k] / lo[k] - 1) for k in ("(0,2) disk backward", "(0,2) disk forward", "(0,3) disk backward")]
    assert min(moved) > 0.1
