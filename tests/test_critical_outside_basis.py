"""Critical speeds of nodal diameters the reduced basis lacks are listed with the exact estimate (issue 22, item 2)."""
import json

import numpy as np
import pytest

from diskxval import load_case
from diskxval.compare.critical import critical_outside_basis
from diskxval.exact import annulus_critical_speed
from diskxval.workflows.campbell import run_campbell

#: an explicit basis of n <= 4 (the "auto" one grows to hold every critical speed in range: test_auto_sizes)
FIXED = ["reduced.diameters=4"]

#: the issue's sweep: reaches n = 2..5 critical speeds of the paper disk (n = 5 at 38399 rpm)
SPEEDS = np.linspace(0.0, 40000.0, 81)
#: the issue's figure for n = 5 (Rayleigh-Ritz exact annulus, 38399.298 rpm)
N5_RPM = 38399.0


@pytest.fixture(scope="module")
def default_run():
    return run_campbell(load_case("paper", FIXED), "disk", "reduced", SPEEDS)


@pytest.fixture(scope="module")
def run_n5():
    return run_campbell(load_case("paper", ["reduced.diameters=5"]), "disk", "reduced", SPEEDS)


def test_default_basis_lists_n5_outside_with_the_exact_speed(default_run):
    out = default_run.critical_outside_basis
    assert [(c["n"], c["s"], c["model"]) for c in out] == [(5, 0, "reduced")]
    # the estimate is the exact annulus critical speed; 1e-4 is the bound on 38399 rpm (a wrong n or
    # s family would be off by > 10 %: n = 4 is 32285 rpm)
    assert out[0]["speed_rpm_exact"] == pytest.approx(N5_RPM, rel=1e-4)
    assert out[0]["reason"].startswith("not computed: outside the basis (n = 5")
    # the computed critical speeds are n = 2, 3, 4 only: the model indeed lacks n = 5
    assert sorted(c.n for c in default_run.critical if c.order == 0) == [2, 3, 4]
    # reported, never silent: in the summary and in the JSON of the result
    assert "outside the basis (n = 5" in default_run.summary()
    d = json.loads(json.dumps(default_run.to_dict()))
    assert [c["n"] for c in d["critical_outside_basis"]] == [5]


def test_estimate_matches_a_model_that_holds_n5(default_run, run_n5):
    # the reduced model with n = 5 in its basis computes the n = 5 critical speed itself: an independent check
    # of the estimate (built from the Bessel/Rayleigh-Ritz annulus, not from this model); the reduced model is
    # measured 1.5e-6 from the exact value, 1e-4 is the bound
    est = default_run.critical_outside_basis[0]["speed_rpm_exact"]
    c5 = [c.speed_rpm for c in run_n5.critical if c.order == 0 and c.n == 5]
    assert len(c5) == 1 and c5[0] == pytest.approx(est, rel=1e-4)
    # with n = 5 in the basis it is computed, so nothing is listed as outside (n = 6 lies above 40000 rpm)
    assert run_n5.critical_outside_basis == ()
    assert "outside the basis" not in run_n5.summary()


def test_range_reaching_no_missing_n_lists_nothing():
    # 0-30000 rpm reaches n = 2, 3 (25217, 26521 rpm) but not n = 4 (32285) nor n = 5: nothing is missing
    # even with a basis of n <= 3; with n <= 2 the n = 3 critical speed is missing and listed
    disk = load_case("paper").disk
    assert critical_outside_basis(disk, 0.0, 30000.0, 3) == []
    assert [c["n"] for c in critical_outside_basis(disk, 0.0, 30000.0, 2)] == [3]
    res = run_campbell(load_case("paper", FIXED), "disk", "reduced", np.linspace(0.0, 30000.0, 31))
    assert res.critical_outside_basis == () and res.to_dict()["critical_outside_basis"] == []


def test_scan_lists_every_missing_n_in_range_and_flags_a_moving_hub():
    disk = load_case("paper").disk
    out = critical_outside_basis(disk, 0.0, 40000.0, 1, system="full")
    # every n from the first missing one up to the highest n whose critical speed is in range (n = 6 is not)
    assert [c["n"] for c in out] == [2, 3, 4, 5]
    assert annulus_critical_speed(disk, 6) > 40000.0
    # the lower end of the range counts too: 30000-40000 rpm holds n = 4 and 5 only
    assert [c["n"] for c in critical_outside_basis(disk, 30000.0, 40000.0, 1)] == [4, 5]
    # on a moving hub the clamped estimate is approximate, and the reason says so; system base has no disk
    assert all("approximate on system full" in c["reason"] for c in out)
    assert "approximate" not in critical_outside_basis(disk, 0.0, 40000.0, 4)[0]["reason"]
    assert critical_outside_basis(disk, 0.0, 40000.0, 1, system="base") == []


def test_merged_result_keeps_the_outside_list(default_run):
    both = default_run.merged(default_run)
    assert [c["n"] for c in both.critical_outside_basis] == [5, 5]


def test_cli_prints_and_writes_the_outside_list(tmp_path, capsys):
    # the command on the top of its range (30000-40000 rpm, fewer solves, still reaches n = 5): the
    # summary names n = 5 and the JSON file written carries the list
    from diskxval.workflows.cli import main
    args = ["campbell", "--system", "disk", "--model", "reduced", "--speeds", "30000:40000:21", "--out", str(tmp_path),
            "--set", "reduced.diameters=4"]
    assert main(args + ["--quiet"]) == 0
    out = capsys.readouterr().out
    assert "critical speeds outside the basis (not computed):" in out and "(n = 5;" in out and "38399.30 rpm" in out
    saved = json.loads((tmp_path / "campbell_disk_reduced.json").read_text())
    assert [(c["n"], round(c["speed_rpm_exact"])) for c in saved["critical_outside_basis"]] == [(5, 38399)]
