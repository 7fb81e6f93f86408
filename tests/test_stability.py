"""Stability: a two-DOF toy with known flutter gives its instability zone; damped bearings decay alike in both models."""
import math

import numpy as np
import pytest

from diskxval import fem
from diskxval import reduced
from diskxval import load_case
from diskxval.modes import make_modes
from diskxval.compare.critical import find_instabilities
from diskxval.compare.run import compare_modes
from diskxval.compare.tracking import track
from toys import FieldObserver, radial

K1, K2 = (2 * math.pi * 400.0) ** 2, (2 * math.pi * 500.0) ** 2
ONSET_RPM = 6000.0
ETA = (K2 - K1) / (2 * ONSET_RPM * 2 * math.pi / 60)   # circulatory coupling per rad/s: flutter from 6000 rpm


def _toy(case, rpm):
    """q'' + (K + Omega N) q = 0, N = eta [[0, 1], [-1, 0]] (a follower-force toy): the two frequencies
    meet at the onset speed and leave as a complex pair, lambda^2 = -mu, mu = eig(K + Omega N)."""
    om = rpm * 2 * math.pi / 60
    A = np.array([[K1, om * ETA], [-om * ETA, K2]])
    mu, X = np.linalg.eig(A)
    lam = 1j * np.sqrt(mu.astype(complex))
    lam = np.where(lam.imag < 0, -lam, lam)            # the root with Im >= 0 of each pair
    X = X / np.linalg.norm(X, axis=0)
    obs = FieldObserver([lambda r, t: radial(case, 0)(r), lambda r, t: radial(case, 1)(r)])
    return make_modes("toy", "disk", case, rpm, lam, X, obs, np.tile([1.0, 0, 0, 0], (2, 1)))


def _growth(rpm):
    """Analytic Re(lambda) of the growing root [1/s]."""
    om = rpm * 2 * math.pi / 60
    disc = complex(((K2 - K1) / 2) ** 2 - (om * ETA) ** 2)
    mu = (K1 + K2) / 2 + np.sqrt(disc)
    return max((1j * np.sqrt(m)).real * np.sign((1j * np.sqrt(m)).imag) for m in (mu, (K1 + K2) - mu))


def test_two_dof_flutter_zone_and_growth_rate():
    case = load_case("paper", ["speeds.max_rpm=40000"])
    speeds = np.linspace(0, 10000, 11)                  # the onset (6000) falls on a sample; edges are refined
    solve = lambda s: _toy(case, s)
    tr = track(speeds, solve, case)
    (z,) = find_instabilities(tr, solve)
    # one zone, from the onset to the end of the sweep; Brent on the growth rate with extra solves finds the
    # edge to < 1 rpm (the growth rises as sqrt(rpm - onset), the threshold 1e-7 |lambda| sits 1e-6 rpm above)
    assert z.speed_from == pytest.approx(ONSET_RPM, abs=1.0) and z.speed_to == 10000.0 and z.partial
    # largest growth at the end of the sweep, equal to the analytic root (round-off of a 2x2 eig)
    assert z.at_rpm == 10000.0
    assert z.max_growth_per_s == pytest.approx(_growth(10000.0), rel=1e-9)
    # below the onset both roots are undamped: decay rate 0 to round-off
    k = np.flatnonzero(tr.speeds < ONSET_RPM - 1)
    assert np.nanmax(np.abs(tr.decay_rate[:, k])) < 1e-6


def test_toy_without_coupling_is_stable():
    case = load_case("paper")
    solve = lambda s: _toy(case, 0.0)                  # speed-independent, no circulatory force
    tr = track(np.linspace(0, 10000, 5), solve, case)
    assert find_instabilities(tr, solve) == []


def test_damped_bearings_decay_alike_in_both_models():
    # non-zero bearing dampers (rotor.cz, cr, ctheta): both models' decay rates -Re(lambda) of the paired
    # modes agree; measured <= 1.3e-3 relative with the coarse 4 mm FE mesh (the same size as its frequency
    # error on the coupled (1,1) disk pair), so 3e-3
    case = load_case("paper", ["fem.mesh_size=4e-3", "fem.n_modes=16", "rotor.cr=30.0", "rotor.ctheta=2e-4",
                               "rotor.cz=10.0"])
    ra, fb = reduced.build(case, "rotor"), fem.build(case, "rotor")
    for rpm in (0.0, 8000.0):
        a, b = ra.solve(rpm), fb.solve(rpm)
        cmp = compare_modes(a, b, case)
        checked = 0
        for p in cmp.pairs:
            da, db = -a.eigenvalues[p.a_index].real, -b.eigenvalues[p.b_index].real
            if da > 0.1:                                  # modes the bearings damp (1 to 550 1/s here)
                assert db == pytest.approx(da, rel=3e-3), a.labels[p.a_index].text
                checked += 1
        # the (0,1) pair, the rocking pair and the coupled (1,1) disk pair at least
        assert checked >= 6
        # every decay rate positive: damping never destabilises a gyroscopic rotor on isotropic bearings
        assert np.all(-a.eigenvalues.real >= -1e-9) and np.all(-b.eigenvalues.real >= -1e-6)
