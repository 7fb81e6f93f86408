"""Each validate step on cheap settings, with asserted values; the second embedded drive (hdd35) on a cheap
subset of steps: case-driven checks and prose, no paper sentences."""
import json
import re

import pytest

from diskxval.case import load_case
from diskxval.progress import SILENT
from diskxval.workflows import validate

CHEAP = ["fem.mesh_size=5e-3", "fem.n_modes=10", "reduced.radial=3", "reduced.plate_modes=16",
         "speeds.campbell=0:6000:7"]


def _checks(sections):
    return {c.name: c for s in sections for c in s.checks}


@pytest.fixture(scope="module")
def paper():
    return load_case("paper", CHEAP)


def test_campbell_step(paper, tmp_path):
    secs, res = validate.step_campbell(paper, SILENT, tmp_path, {}, fem_speeds=4)
    c = _checks(secs)
    agree = res["campbell"]["agreement"]
    # every branch of one model has a partner at the top speed, and the count check says so as a count
    assert c["Campbell: every branch paired"].value == 0 and not agree["unpaired_fem"]
    # 3 radial functions and 16 plate modes against a 4 mm FE: measured 1.29 % at worst
    assert c["Campbell: reduced vs FE branches"].value == pytest.approx(1.29, abs=0.05)
    text = secs[0].text
    ntr = [len(t["speeds_rpm"]) for t in res["campbell"]["models"]]
    assert f"({ntr[1]} in all)" in text and "4 requested speeds" in text   # FE speeds incl. refinements stated
    vs = sum(len(t["veerings"]) for t in res["campbell"]["models"])
    assert ("No veering was found" in text) == (vs == 0)


@pytest.fixture
def no_cluster(monkeypatch):
    """Any attempt to start a Dask cluster fails the test (validate --jobs 1 solves its points in-process)."""
    import dask.distributed
    from diskxval.workflows.sweep import engine

    def refuse(*args, **kwargs):
        raise AssertionError("a Dask cluster was started")
    monkeypatch.setattr(engine, "dask_client", refuse)
    monkeypatch.setattr(dask.distributed, "LocalCluster", refuse)
    monkeypatch.setattr(dask.distributed, "Client", refuse)


def test_thickness_step(paper, tmp_path, no_cluster):
    secs, res = validate.step_thickness(paper, SILENT, tmp_path, {})
    plan = res["thickness_sweep"]["plan"]
    c = _checks(secs)
    # the rigid point sits at 95 % of min(La, Lb)/5 = 10.6 mm and is ~179 x the supports' stiffness
    assert plan["h_rigid"] == pytest.approx(0.95 * 53e-3 / 5, rel=1e-12) and plan["capped"]
    assert plan["ratio"] == pytest.approx(179, rel=0.02)
    for name in ("thick plate -> rigid base (reduced)", "thick plate -> rigid base (FE)"):
        assert c[name].value < 1e-3                                     # measured 2.7e-4 %
    assert (tmp_path / "thickness_sweep.png").stat().st_size > 10_000
    assert f"{plan['ratio']:.3g} x" in secs[0].text


def test_jobs_1_pivot_runs_its_points_in_process(paper, tmp_path, no_cluster):
    report = validate.run_validate(paper, tmp_path / "v", jobs=1, steps=("pivot",))
    rows = json.loads((tmp_path / "v" / "results.json").read_text())["results"]["pivot"]["rows"]
    # CCCC edges: the centre foot decouples both models at rest and at the top speed (round-off, < 1e-12;
    # the check's tolerance is 1e-6) while the case's foot, 10.5 mm off centre in x, couples (> 1e-3)
    assert [(r["model"], r["speed_rpm"]) for r in rows] == [("reduced", 0.0), ("reduced", 6000.0),
                                                              ("fem", 0.0), ("fem", 6000.0)]
    assert all(r["coupling_centre"] < 1e-12 and r["coupling_case"] > 1e-3 for r in rows)
    assert report.passed and len(report.checks) == 4
    # the guard is live: asking the same study for workers does reach for a cluster
    from diskxval.workflows import studies
    with pytest.raises(AssertionError, match="cluster was started"):
        studies.pivot_couplings(paper, [0.0], workers=2)


def test_convergence_step(tmp_path):
    # a 4 mm h0 (8, 5.6, 4 mm rungs): at 5 mm the Morley ladder is not yet asymptotic (|p - 2| = 1.5)
    case = load_case("paper", CHEAP + ["fem.mesh_size=4e-3"])
    secs, res = validate.step_convergence(case, SILENT, tmp_path, {})
    c = _checks(secs)
    # the case's element (argyris) and Morley are both studied; each has its own named checks
    assert c["FE morley: observed order in h"].value < 0.5             # |p - 2|, measured 0.32 at 8/5.6/4 mm
    assert c["FE argyris: error to exact falls with h"].value == 0
    assert c["FE morley: error to exact falls with h"].value == 0
    assert c["FE argyris: finest rung vs exact"].value == pytest.approx(0.029, abs=0.003)
    # the last rung of each reduced ladder is the case's own setting (the at-rest tables' setting)
    conv = res["convergence"]
    assert conv[0]["ladder"][-1] == ["reduced.radial=3"] and conv[1]["ladder"][-1] == ["reduced.plate_modes=16"]


@pytest.fixture(scope="module")
def hdd(tmp_path_factory):
    out = tmp_path_factory.mktemp("hdd") / "hdd35"
    case = load_case("hdd35", ["fem.mesh_size=10e-3", "fem.n_modes=10", "reduced.radial=3",
                               "reduced.plate_modes=48"])
    return out, case, validate.run_validate(case, out, steps=("at_rest", "pivot"))


def test_second_drive_is_case_driven(hdd):
    out, case, report = hdd
    assert "paper" not in validate.default_steps(case)                # no reference rows: no reading
    checks = {c.name: c for c in report.checks}
    assert not [n for n in checks if "centre foot" in n]               # CCSS: the pivot is not a theorem
    # the platter against the exact annulus: 3 radial functions, measured +0.827 % (a Ritz basis: from above)
    assert checks["disk: reduced vs exact annulus"].value == pytest.approx(0.827, abs=0.005)
    assert "signed worst +0.8" in checks["disk: reduced vs exact annulus"].description
    md = (out / "report.md").read_text()
    assert "reported, not checked" in md
    for fixed in ("paper", "2.4 GPa", "972", "414, 417", "Fig. 4", "as the paper states"):
        assert fixed not in md, fixed
    data = json.loads((out / "results.json").read_text())["results"]
    assert data["findings"] == [] and data["pivot"]["doubly_symmetric"] is False
    assert not re.search(r"(?<![\d.])-0\.0+(?![\d])", md)


def test_every_step_has_one_place_in_the_lanes_and_in_the_two_process_groups():
    # a step missing from LANE_ORDER or GROUPS would not run with --jobs 1 (a lane order is sorted by it) or --jobs 2;
    # a step that needs another's state (images, paper: at_rest's pairs) must share that step's process group
    steps = list(validate.STEPS)
    assert sorted(validate.LANE_ORDER) == sorted(steps)
    assert sorted(s for g in validate.GROUPS for s in g) == sorted(steps)
    for step, needs in validate.NEEDS.items():
        for need in needs:
            assert need in steps and any(step in g and need in g for g in validate.GROUPS), (step, need)
