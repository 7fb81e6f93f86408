"""The validation report: schema, images, atomic replacement, exit codes."""
import json
import re
import subprocess
import sys

import pytest

from workflows import validate
from workflows.image_checks import is_blank
from diskxval.case import load_case

COARSE = ["fem.mesh_size=3e-3", "fem.n_modes=14", "reduced.radial=4", "reduced.plate_modes=16"]


@pytest.fixture(scope="module")
def report_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("rep") / "paper"
    case = load_case("paper", COARSE)
    report = validate.run_validate(case, out, steps=("at_rest", "paper", "images"))
    return out, report


def test_results_json_schema(report_dir):
    out, report = report_dir
    data = json.loads((out / "results.json").read_text())
    assert set(data) >= {"title", "passed", "checks", "results", "figures"}
    assert "timings" not in data and "steps" in json.loads((out / "timings.json").read_text())  # times kept apart
    assert isinstance(data["passed"], bool) and data["passed"] == report.passed
    for c in data["checks"]:
        assert set(c) >= {"name", "value", "tolerance", "passed", "description"}
        assert c["passed"] == (c["value"] is not None and c["value"] <= c["tolerance"])
    for system in ("disk", "base", "rotor", "full"):
        rest = data["results"]["at_rest"][system]
        assert rest["comparison"]["pairs"], system
        pair = rest["comparison"]["pairs"][0]
        assert {"a", "b", "mac", "error_pct"} <= set(pair)
    assert data["results"]["paper_reading"]["rows"]


def test_every_linked_image_exists_and_is_not_blank(report_dir):
    out, _ = report_dir
    html = (out / "index.html").read_text()
    md = (out / "report.md").read_text()
    links = re.findall(r"<img src='([^']+)'", html)
    assert len(links) >= 8  # disk, base and full pairs
    assert set(links) == set(re.findall(r"!\[[^\]]*\]\(([^)]+)\)", md))
    for link in links:
        assert (out / link).is_file(), link
        assert not is_blank(out / link), link


def test_images_read_back_the_labelled_mode(report_dir):
    _, report = report_dir
    checks = {c.name: c for c in report.checks}
    assert checks["images show the labelled mode"].value == 0


def test_interrupted_run_keeps_the_old_report(tmp_path, monkeypatch):
    out = tmp_path / "paper"
    case = load_case("paper-fit")
    validate.run_validate(case, out, steps=("paper",))
    before = (out / "results.json").read_text()

    def boom(*a, **k):
        raise KeyboardInterrupt
    monkeypatch.setattr(validate.studies, "paper_reading", boom)
    with pytest.raises(KeyboardInterrupt):
        validate.run_validate(case, out, steps=("paper",))
    assert (out / "results.json").read_text() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["paper"]  # no temporary folder left behind


def test_exit_code_follows_the_checks(tmp_path):
    base = [sys.executable, "-m", "workflows.cli", "validate", "--case", "paper-fit", "--steps", "paper", "--quiet"]
    ok = subprocess.run(base + ["--out", str(tmp_path / "a")], capture_output=True, text=True, timeout=300)
    assert ok.returncode == 0, ok.stdout + ok.stderr
    bad = subprocess.run(base + ["--out", str(tmp_path / "b"), "--set", "checks.paper_fit_pct=1e-9"],
                         capture_output=True, text=True, timeout=300)
    assert bad.returncode == 1 and "FAIL" in bad.stdout
    user = subprocess.run(base + ["--out", str(tmp_path / "c"), "--set", "checks.paper_fit_pct=-1"],
                          capture_output=True, text=True, timeout=300)
    assert user.returncode == 2 and len(user.stderr.strip().splitlines()) == 1


def test_at_rest_and_reading_values(report_dir):
    out, report = report_dir
    checks = {c.name: c for c in report.checks}
    # COARSE: 4 radial functions per n leave the reduced disk 0.336 % stiff (measured; FE 3 mm is 0.017 %)
    assert checks["disk: reduced vs FE frequency"].value == pytest.approx(0.336, abs=0.002)
    assert checks["disk: FE vs exact annulus"].value == pytest.approx(0.0174, abs=0.001)
    assert checks["disk: every in-band mode paired"].value == 0 and checks["disk: every in-band mode paired"].passed
    assert "0 unpaired, required 0" in checks["full: every in-band mode paired"].description
    # the reading (case paper-fit, not the coarse case): +0.415 % worst, Tables 3(a) and 4 as the case declares
    assert checks["paper-fit reproduces paper Tables 3a, 4"].value == pytest.approx(0.415, abs=0.002)
    md = (out / "report.md").read_text()
    assert "(reduced - FE)/FE [%]" in md and "paper analytical [Hz]" in md
    assert not re.search(r"(?<![\d.])-0\.0+(?![\d])", md)          # no negative zero anywhere
    # the convention: the coarse reduced disk over-predicts, so its signed worst error is positive
    assert "signed worst +0.336 %" in checks["disk: reduced vs FE frequency"].description
    data = json.loads((out / "results.json").read_text())["results"]
    rules = {(f["rule"], f.get("system"), f.get("label")) for f in data["findings"]}
    assert ("ritz_bound", "disk", "(0,3)") in rules                   # 993 < exact 1008.42 by 1.53 %
    assert {f["rule"] for f in data["findings"]} >= {"agreement", "ritz_bound", "reading"}
