"""Campbell events do not depend on the speed grid (issue 22, item 5).

The paper case, reduced model, on four grids over one range (26, 41, 81 and 201 speeds: steps of 400, 250,
125 and 50 rpm, the coarsest 8 times the finest): every grid must list the same veerings, approaches,
crossings and critical speeds, at the same speeds.  Before the events were placed by solves of their own,
the full system's 444 rpm veering was read off grid neighbours, crossing speeds were linear interpolations
(1203.2 rpm on 26 points, 1204.3 on 81), and the 201-point grid alone listed "approaches" at its first
interior sample (a cos/sin pair assigned at will within the tracker's tie tolerance).
"""
import numpy as np
import pytest

from diskxval import load_case
from diskxval.workflows.campbell import run_campbell

GRIDS = (26, 41, 81, 201)
#: Brent's tolerance on crossings, zone edges and critical speeds is 1e-7 of the largest speed (1e-3 rpm at
#: 10000 rpm); a veering's minimum is the bounded minimisation of a quadratic to 1e-5 of its bracket.  Measured
#: spreads over the four grids: veering 7e-4 rpm, crossings 4e-4 rpm, critical speeds 3e-6 rpm; 1e-2 rpm is ten
#: times that, a hundredth of the 1 rpm the issue asks for and 5000 times below the finest step (50 rpm).
SPEED_TOL = VEER_TOL = 1e-2


def _strip(label: str) -> str:
    """Label without its "#k" (the index among equal labels)."""
    return label.split(" #")[0]


def _events(res):
    (tr,) = res.tracked
    ev = [("veering", tuple(map(_strip, v.labels_before)), v.speed_rpm, v.gap_hz, v.exchange) for v in tr.veerings]
    ev += [("approach", tuple(map(_strip, v.labels_before)), v.speed_rpm, v.gap_hz, v.exchange)
           for v in tr.approaches]
    ev += [("crossing", tuple(sorted(map(_strip, c.labels))), c.speed_rpm, c.freq_hz, float(c.clean))
           for c in tr.crossings]
    ev += [(f"critical order {c.order}", (c.n, c.s), c.speed_rpm, c.frequency_hz, 0.0) for c in res.critical]
    return sorted(ev, key=lambda e: (e[0], e[2]))


@pytest.fixture(scope="module", params=[("full", 0, 10000), ("rotor", 0, 10000), ("disk", 20000, 35000)],
                ids=lambda p: p[0])
def sweeps(request):
    system, lo, hi = request.param
    case = load_case("paper")
    return system, [_events(run_campbell(case, system, "reduced", np.linspace(lo, hi, n))) for n in GRIDS]


def test_every_grid_lists_the_same_events_at_the_same_speeds(sweeps):
    system, runs = sweeps
    ref = runs[0]
    # something to compare: the full system's veering and its crossings, the rotor's and the disk's crossings,
    # and the disk's three order-0 critical speeds (n = 2, 3, 4) between 20000 and 35000 rpm
    kinds = {e[0] for e in ref}
    assert "crossing" in kinds
    assert {"full": "veering" in kinds, "rotor": True, "disk": "critical order 0" in kinds}[system]
    for n, ev in zip(GRIDS[1:], runs[1:]):
        # the same kinds, labels and classification (a veering on one grid is a veering on all)
        assert [(e[0], e[1]) for e in ev] == [(e[0], e[1]) for e in ref], f"{system}: {n} vs {GRIDS[0]} points"
        for a, b in zip(ev, ref):
            tol = VEER_TOL if a[0] in ("veering", "approach") else SPEED_TOL
            assert a[2] == pytest.approx(b[2], abs=tol), (system, n, a[:2])
            # gap or frequency [Hz]: 1e-6 relative (round-off of the re-solves at nearly the same speed)
            assert a[3] == pytest.approx(b[3], rel=1e-6), (system, n, a[:2])
            # exchange (read at the zone edges, placed by the gap) or the crossing's "clean": 1e-3
            assert a[4] == pytest.approx(b[4], abs=1e-3), (system, n, a[:2])


def test_the_paper_veering_is_a_veering_on_every_grid(sweeps):
    system, runs = sweeps
    if system != "full":
        pytest.skip("the 444 rpm veering is the full system's (hub heave and tilt through the plate)")
    for ev in runs:
        (v,) = [e for e in ev if e[0] == "veering" and e[2] < 1000]
        # 443.65 rpm, 6.8675 Hz (the 444 rpm, 6.87 Hz); the exchange read at the zone edges is 0.614,
        # above exchange_min = 0.5 on every grid (it was 0.551 from the sweep's ends, and 0.36 on a 0-20000
        # sweep, where the far end's shapes decided)
        assert v[2] == pytest.approx(443.65, abs=0.01) and v[3] == pytest.approx(6.8675, abs=1e-3)
        assert v[4] == pytest.approx(0.614, abs=5e-3)
        assert not [e for e in ev if e[0] == "approach"]


def test_a_standing_wave_at_rest_exchanges_with_the_travelling_wave_it_becomes():
    # paper-fit's (0,0) / (0,1) veering at 625 rpm: its lower zone edge is at rest, where the (0,1) partner is a
    # standing wave (MAC 1/2 with the travelling backward wave it turns into). Read as a family (the span of a
    # shape and its conjugate) the exchange is 0.608 on a 500 rpm and a 50 rpm grid; the plain MAC read 0.485
    # there (an "approach"), the old sample-based reading 0.515 -- both a coin toss around exchange_min = 0.5
    from diskxval.compare.models import build_model
    from diskxval.compare.tracking import track
    model = build_model(load_case("paper-fit"), "full", "reduced")
    for speeds in (np.linspace(0, 3000, 7), np.linspace(0, 3000, 61)):
        tr = track(speeds, model.solve, n_branches=4)
        (v,) = tr.veerings
        assert not tr.approaches and v.zone_rpm[0] == 0.0 and v.partial
        assert {_strip(t) for t in v.labels_before} == {"(0,0) disk", "(0,1) disk standing"}
        # speed as in SPEED_TOL; exchange 5e-3 (the re-solves at nearly the same zone edge)
        assert v.speed_rpm == pytest.approx(625.18, abs=1e-2) and v.exchange == pytest.approx(0.608, abs=5e-3)
