"""The validation report: schema, images, atomic replacement, exit codes."""
import json
import re
import subprocess
import sys

import pytest

from diskxval.workflows import validate
from diskxval.workflows.image_checks import is_blank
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
    base = [sys.executable, "-m", "diskxval.workflows.cli", "validate", "--case", "paper-fit", "--steps", "paper", "--quiet"]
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


# ----------------------------------------------------------------------------- a modal test (issue 12)
@pytest.fixture(scope="module")
def tested_dir(tmp_path_factory):
    from diskxval.measured import SYNTHETIC
    from diskxval.workflows.validate_measured import with_test
    out = tmp_path_factory.mktemp("rep") / "tested"
    case = with_test(load_case("paper", COARSE), SYNTHETIC)
    return out, validate.run_validate(case, out, steps=("at_rest",))


def _at_rest_table(md: str, system: str) -> list:
    """The rows (cells) of one system's at-rest table in report.md, header first."""
    block = md.split(f"*System {system} at rest")[1].split("\n\n")[1]
    return [[c.strip() for c in line.strip("|").split("|")] for line in block.splitlines() if "---" not in line]


def test_a_test_adds_to_the_report_and_changes_nothing_else(report_dir, tested_dir):
    (out0, rep0), (out, rep) = report_dir, tested_dir
    d0, d = (json.loads((o / "results.json").read_text()) for o in (out0, out))
    # the at-rest numbers, the at-rest checks and the other systems' tables are those of a run without a test
    assert d["results"]["at_rest"] == d0["results"]["at_rest"]
    at_rest0 = [c for c in d0["checks"] if c["name"].split(":")[0] in ("disk", "base", "rotor", "full")]
    assert [c for c in d["checks"] if "test" not in c["name"]] == at_rest0
    assert [c["name"] for c in d["checks"] if "test" in c["name"]] == [
        "full: reduced vs test frequency", "full: reduced vs test shape", "full: every test mode paired"]
    md0, md = (o.joinpath("report.md").read_text() for o in (out0, out))
    for system in ("disk", "base", "rotor"):
        assert _at_rest_table(md, system) == _at_rest_table(md0, system)
    assert "test_correlation" not in d0["results"] and "measured" not in d0["results"]["case"]
    assert d["results"]["case"]["measured"]["test"].endswith("synthetic.uff")


def test_experiment_column_is_filled_by_mac_pairing(tested_dir):
    from diskxval.measured.examples.make_synthetic import N_MODES
    out, _ = tested_dir
    table = _at_rest_table((out / "report.md").read_text(), "full")
    head, rows = table[0], table[1:]
    col = head.index("test exp. [Hz]")
    tc = json.loads((out / "results.json").read_text())["results"]["test_correlation"]
    test_hz = sorted(round(m["frequency_hz"], 2) for m in tc["test"]["modes"])
    # each of the 13 measured modes sits in exactly one row; the left-out (1,0) axial mode's row has none
    assert sorted(float(r[col]) for r in rows if r[col] != "-") == test_hz and len(test_hz) == N_MODES - 1
    axial = [r for r in rows if r[0].startswith("(1,0) axial")]
    assert len(axial) == 1 and axial[0][col] == "-"
    # by MAC, not by label: the 1006.57 Hz test mode, which the test's own points call '(2,1) baseplate'
    # (no hub sensors), is in the row of the reduced (1,1) rocking mode it was made from
    rock = next(r for r in rows if r[col] == "1006.57")
    assert rock[0].startswith("(1,1) rocking")
    assert next(m for m in tc["test"]["modes"] if abs(m["frequency_hz"] - 1006.57) < 0.01)["label"] == "(2,1) baseplate"
    # the error column is (reduced - test)/test of the row's own numbers (two decimals each: 5e-3 Hz rounding)
    err = head.index("(reduced - test)/test [%]")
    for r in rows:
        if r[col] != "-":
            assert float(r[err]) == pytest.approx(100 * (float(r[1]) - float(r[col])) / float(r[col]), abs=0.011)


def test_test_checks_follow_the_perturbation(tested_dir):
    out, report = tested_dir
    checks = {c.name: c for c in report.checks}
    tc = json.loads((out / "results.json").read_text())["results"]["test_correlation"]
    band = tc["band_hz"]
    pairs = [p for p in tc["reduced"]["pairs"] if p["test_hz"] <= band]
    freq = checks["full: reduced vs test frequency"]
    assert freq.value == max(abs(p["error_pct"]) for p in pairs)
    # the synthetic drive's 12 mm foot (case: 10 mm) stiffens the rocking mode: the nominal model is 5.9 % low
    # there (0.5 % frequency noise on the test), so the default 5 % check fails, as it should
    assert freq.value == pytest.approx(5.9, abs=0.5) and freq.tolerance == 5.0 and not freq.passed
    # 3 % shape noise costs ~1e-3 of MAC; the COARSE reduced model's shapes a few 1e-3 more
    assert 0 < checks["full: reduced vs test shape"].value < 0.02
    assert checks["full: every test mode paired"].value == 0
    # the left-out mode is reported as a model mode the test did not find, for both models, never checked
    for model in ("reduced", "fem"):
        assert [(u["side"], u["label"]) for u in tc[model]["unpaired"]] == [("model", "(1,0) axial+disk")]
    assert tc["automac_max_offdiag"] == pytest.approx(0.548, abs=0.005)  # docs/measured.md, same test file
    # made from the FE of a perturbed drive: every difference is the drive's, the two models share it
    assert {f["verdict"] for f in tc["findings"]} == {"case properties"} and len(tc["findings"]) == len(pairs)


def test_test_section_figures_exist(tested_dir):
    out, _ = tested_dir
    md = (out / "report.md").read_text()
    assert "## Modal test vs both models: synthetic.uff (system full, at rest)" in md
    for name in ("test_mac_reduced.png", "test_mac_fem.png", "test_automac.png"):
        assert f"]({name})" in md and not is_blank(out / name), name


def test_a_tolerance_from_the_case_applies(tmp_path):
    from diskxval.measured import SYNTHETIC
    from diskxval.workflows import validate_measured as vm
    case = vm.with_test(load_case("paper", COARSE + ["checks.test_reduced_pct=7"]), SYNTHETIC)
    assert validate.tolerance(case, "test_reduced_pct") == 7.0 and validate.DEFAULT_CHECKS["test_unpaired"] == 0


PLATE_CSV = ("point,x,y,z,direction,mode,frequency,damping,real,imag\n"
             "1,0.005,0.005,0,+z,1,1500,0.01,1.0,0\n2,0.07,0.05,0,+z,1,1500,0.01,0.5,0\n")


def _bad_tests(tmp):
    """(what, argv after `validate`, words the one line must hold) for each refused test input."""
    from diskxval.measured import SYNTHETIC
    garbage = tmp / "garbage.uff"
    garbage.write_text("not a universal file\n")
    plate = tmp / "plate.csv"
    plate.write_text(PLATE_CSV)
    spin = tmp / "spin" / "synthetic.uff"
    spin.parent.mkdir()
    spin.write_bytes(SYNTHETIC.read_bytes())
    spin.with_suffix(".toml").write_text("speed_rpm = 6000.0\n" + SYNTHETIC.with_suffix(".toml").read_text())
    yield "missing", ["--test", str(tmp / "nope.uff")], ["--test", "nope.uff", "no such file"]
    yield "unreadable", ["--test", str(garbage)], [str(garbage), "no UFF datasets"]
    yield "system", ["--test", str(SYNTHETIC), "--test-system", "plate"], ["--test-system", "plate"]
    yield "system field", ["--test", str(SYNTHETIC), "--set", "measured.system=plate"], ["measured.system", "plate"]
    yield "no point", ["--test", str(plate), "--test-system", "disk"], [str(plate), "system 'disk'"]
    yield "spinning", ["--test", str(spin)], ["speed_rpm = 6000", "at rest"]
    yield "no at_rest", ["--test", str(SYNTHETIC), "--steps", "paper"], ["--steps paper", "at_rest"]
    yield "geometry", ["--test", str(SYNTHETIC), "--set", f"measured.geometry={tmp / 'g.toml'}"], ["g.toml"]
    yield "system alone", ["--test-system", "full"], ["--test-system full", "without a test"]


@pytest.mark.parametrize("kind", ["missing", "unreadable", "system", "system field", "no point", "spinning",
                                  "no at_rest", "geometry", "system alone"])
def test_bad_test_input_exits_2_before_any_work(tmp_path, capsys, monkeypatch, kind):
    from diskxval.workflows.cli import main
    _, argv, words = next(b for b in _bad_tests(tmp_path) if b[0] == kind)

    def no_models(*a, **k):  # the refusal must come before any model is built
        raise AssertionError("a model was built")
    monkeypatch.setattr(validate.studies, "at_rest", no_models)
    monkeypatch.setattr(validate.studies, "paper_reading", no_models)
    out = tmp_path / "out"
    rc = main(["validate", "--steps", "at_rest", *argv, "--out", str(out), "--quiet"])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1 and all(w in err for w in words), err
    assert not out.exists()  # nothing written


def test_case_file_names_its_test_relative_to_itself(tmp_path, monkeypatch):
    from diskxval.measured import SYNTHETIC
    from diskxval.workflows import validate_measured as vm
    (tmp_path / "drive").mkdir()
    for suffix in (".uff", ".toml"):   # the test and its geometry TOML beside the case file
        (tmp_path / "drive" / f"synthetic{suffix}").write_bytes(SYNTHETIC.with_suffix(suffix).read_bytes())
    case_file = tmp_path / "drive" / "tested.toml"
    case_file.write_text('base = "paper"\n[measured]\ntest = "synthetic.uff"\nsystem = "full"\n')
    monkeypatch.chdir(tmp_path)       # the working folder is not the case file's
    case = load_case(case_file)
    assert case.measured.test == str(tmp_path / "drive" / "synthetic.uff")
    assert case.reference == load_case("paper").reference  # a test is no change of the drive: references stay
    test = vm.load(case)
    assert (test.modes.system, len(test.modes), test.grid.size) == ("full", 13, 36)   # 24 disk + 12 plate points
    again = tmp_path / "again.toml"   # the resolved case (absolute path) round-trips through its TOML
    again.write_text(case.to_toml())
    assert load_case(again).measured == case.measured and case.to_dict()["measured"]["system"] == "full"


def test_validate_measured_docstring_example_runs():
    import doctest
    from diskxval.workflows import validate_measured
    res = doctest.testmod(validate_measured)
    assert res.attempted >= 3 and res.failed == 0  # the module's example is part of its documentation
