"""Same inputs, same numbers: eigenvectors are phase-normalised before anything is saved or compared."""
import numpy as np

from diskxval import fem
from diskxval import reduced
from diskxval.case import load_case


def _same(a, b):
    assert np.array_equal(a.eigenvalues, b.eigenvalues)
    assert np.array_equal(a.vectors, b.vectors)
    assert [l.text for l in a.labels] == [l.text for l in b.labels]


def test_two_builds_give_identical_modes():
    case = load_case("paper", ["fem.mesh_size=4e-3", "fem.element=morley", "fem.n_modes=10"])
    for build in (reduced.build, fem.build):
        _same(build(case, "full").solve(3000.0), build(case, "full").solve(3000.0))


def test_phase_rule_makes_the_largest_observed_value_real_positive():
    # the rule is applied on a fixed subset of the label grid, identically for both models
    from diskxval.modes import PHASE_POINTS_DISK, label_grid
    case = load_case("paper-fit")
    m = reduced.build(case, "disk").solve(3000.0)  # travelling waves: genuinely complex shapes
    R, T, _, _ = label_grid(case)
    W = m.disk_w(R.ravel()[PHASE_POINTS_DISK], T.ravel()[PHASE_POINTS_DISK])
    mag = np.abs(W)
    k = np.argmax(mag >= (1 - 1e-6) * mag.max(axis=0), axis=0)  # first value within 1e-6 of the largest
    top = W[k, np.arange(W.shape[1])]
    assert np.all(np.abs(top.imag) <= 1e-12 * np.abs(top)) and np.all(top.real > 0)
