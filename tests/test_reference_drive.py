"""Published numbers belong to one drive (issue 22, item 8): ``[reference]`` records the drive it was
measured on and is used only on that drive, by every route a drive can change -- an edited copy of
``diskxval case``, ``base =``, ``--set``, the Python API -- else dropped with one line saying so.

Everything cheap: the reduced model compared with itself for table rows (a function of rows and
case), and one coarse ``validate --steps at_rest`` (Morley, 6 mm) for the report and results.
"""
import json

import pytest

from diskxval.case import CaseError, case_from_dict, load_case
from diskxval.compare.models import build_model
from diskxval.compare.run import compare_modes
from diskxval.workflows import studies, validate
from diskxval.workflows.cli import main

CHEAP = ["reduced.radial=4", "reduced.plate_modes=16"]
COARSE = ["--set", "fem.element=morley", "--set", "fem.mesh_size=6e-3"]
DROPPED_B = "reference dropped: the case's drive differs from the drive the paper measured (disk.b)"


def _paper_values(case, system="disk"):
    """The reference values the compare table attaches (reduced vs itself: rows exist for every mode)."""
    m = build_model(case, system, "reduced").solve(0.0)
    rows = compare_modes(m, m, case).rows(studies.exact_for(case, system))
    return [(r["paper_label"], r["analytical"]) for r in rows if r.get("paper_label") or r.get("analytical")]


def _copied_paper(tmp_path, capsys, old=None, new=None):
    assert main(["case", "--case", "paper"]) == 0
    text = capsys.readouterr().out
    if old is not None:
        assert text.count(old) == 2     # in [disk] and in [reference.drive.disk]: the drive's line comes first
        text = text.replace(old, new, 1)
    path = tmp_path / "my.toml"
    path.write_text(text)
    return path, text


def test_case_prints_the_drive_its_reference_belongs_to(tmp_path, capsys):
    path, text = _copied_paper(tmp_path, capsys)
    head = text.split("\n[reference]\n")[0].splitlines()[-2:]
    assert head[0].startswith("# published values of ONE drive") and "[reference.drive]" in head[1]
    assert "[reference.drive.disk]" in text and "[reference.drive.joint]" in text
    paper = load_case("paper")
    copy = load_case(path)
    assert copy.reference == paper.reference and copy.reference_dropped == ""   # the unedited copy keeps it
    assert paper.reference["drive"]["disk"]["b"] == 23e-3 and paper.reference["drive"]["joint"]["foot"] == 10e-3


def test_copied_template_with_an_edited_drive_drops_the_reference(tmp_path, capsys):
    path, _ = _copied_paper(tmp_path, capsys, "b = 0.023\n", "b = 0.025\n")
    case = load_case(path)
    assert case.disk.b == 0.025 and case.reference == {} and case.reference_dropped == DROPPED_B
    assert _paper_values(case) == [] and _paper_values(load_case("paper", CHEAP))    # the paper's case has them
    assert "paper" not in validate.default_steps(case) and not studies.has_reading(case)
    with pytest.raises(CaseError, match="no reference rows"):
        validate.check_steps(case, ("paper",))
    # written out and read back it says the same (the comment line and reference.dropped)
    text = case.to_toml()
    assert f"# {DROPPED_B}\n[reference]\n" in text
    (tmp_path / "again.toml").write_text(text)
    assert load_case(tmp_path / "again.toml") == case
    # the drive set back is the paper's drive again: its numbers apply again
    assert load_case(tmp_path / "again.toml", ["disk.b=0.023"]).reference == load_case("paper").reference
    # a fit to the published values starts from another drive on purpose: its targets still load
    from diskxval.workflows.fit.targets import load_targets
    got = load_targets("paper:analytical", case, "disk")
    # Table 3(a)'s 4 rows; n = 1, 2, 3 are repeated pairs, one slot per member: 7 targets, as on the paper's drive
    assert len(got) == 7 and got.labels == load_targets("paper:analytical", load_case("paper"), "disk").labels


def test_set_drive_field_validate_has_no_paper_prose_check_or_column(tmp_path, capsys):
    out = tmp_path / "r"
    rc = main(["validate", "--case", "paper", "--steps", "at_rest", *COARSE, "--set", "disk.b=0.025",
               "--set", "disk.a=0.006", "--out", str(out), "--quiet"])
    err = capsys.readouterr().err
    assert rc in (0, 1)                          # pass or fail of the coarse checks: not what this test is about
    said = "reference dropped: the case's drive differs from the drive the paper measured (disk.a, disk.b)"
    assert err.splitlines().count(said) == 1     # once on stderr, even under --quiet
    md = (out / "report.md").read_text()
    assert "What this run finds about" not in md and "paper analytical" not in md and "paper FEM" not in md
    assert "The case's [reference] was dropped: the case's drive differs" in md
    data = json.loads((out / "results.json").read_text())
    assert data["results"]["case"]["reference"]["dropped"] == said
    assert data["results"]["findings"] == []
    assert not [c for c in data["checks"] if "paper" in c["name"].lower()]


def test_set_drive_field_compare_json_says_why(capsys):
    rc = main(["compare", "--case", "paper", "--system", "disk", *COARSE, "--set", "disk.b=0.025", "--json",
               "--quiet"])
    cap = capsys.readouterr()
    assert rc == 0 and cap.err.strip() == DROPPED_B
    data = json.loads(cap.out)
    assert data["reference_dropped"] == DROPPED_B
    assert not any(r.get(c) is not None for r in data["table"] for c in ("analytical", "fem", "experiment"))


def test_base_paper_with_a_changed_drive_drops_it_and_settings_keep_it(tmp_path):
    (tmp_path / "soft.toml").write_text('base = "paper"\n[joint]\nfoot = 0.0\n')
    soft = load_case(tmp_path / "soft.toml")
    assert soft.reference == {} and soft.reference_dropped.endswith("the paper measured (joint.foot)")
    (tmp_path / "fine.toml").write_text('base = "paper"\n[fem]\nmesh_size = 6e-3\n[reduced]\nradial = 4\n')
    fine = load_case(tmp_path / "fine.toml")
    assert fine.reference == load_case("paper").reference and studies.has_reading(fine)
    # a drive value written again as it was is the same drive
    (tmp_path / "same.toml").write_text('base = "paper"\n[disk]\nb = 23.0e-3\n')
    assert load_case(tmp_path / "same.toml").reference == load_case("paper").reference


@pytest.mark.parametrize("change, fields", [
    (["disk.E=2.4e9"], "disk.E"),
    (["rotor.kr=8e6", "baseplate.edges=SSSS"], "rotor.kr, baseplate.edges"),
    (["joint.xi=0.03"], "joint.xi"),
])
def test_python_api_drive_overrides_drop_it(change, fields):
    for case in (load_case("paper", change), load_case("paper").with_overrides(change)):
        assert case.reference == {} and case.reference_dropped.endswith(f"the paper measured ({fields})")
        assert _paper_values(case.with_overrides(CHEAP)) == []
    data = load_case("paper").to_dict()
    data["disk"]["h"] = 0.7e-3                  # a dict built by hand carries the recorded drive too
    assert case_from_dict(data).reference_dropped.endswith("(disk.h)")


def test_settings_overrides_keep_every_reference_and_check():
    settings = ["fem.mesh_size=6e-3", "fem.element=morley", "reduced.radial=4", "compare.freq_tol=0.3",
                "speeds.campbell=0:5000:11", "checks.at_rest_mac=0.1"]
    for name in ("paper", "paper-fit"):
        case, kept = load_case(name), load_case(name, settings)
        assert kept.reference == case.reference and kept.reference_dropped == "" and len(kept.reference["rows"]) == 17
        assert "paper" in validate.default_steps(kept)
    assert _paper_values(load_case("paper", CHEAP))[0] == ("(0,1)", 425.0)   # Table 3(a)'s first row, attached
    # paper-fit records its own drive (the reading's E = 2.4 GPa, point foot): its reading keeps its rows
    fit = load_case("paper-fit")
    assert fit.reference["drive"]["disk"]["E"] == 2.4e9 and fit.reference["drive"]["joint"]["foot"] == 0.0
    assert studies.reading_case(load_case("paper")).reference == fit.reference
    hdd = load_case("hdd35", settings)
    assert hdd.reference == {} and hdd.reference_dropped == "" and "paper" not in validate.default_steps(hdd)
    assert "ONE drive" not in hdd.to_toml()      # no published values: no note about them


def test_recorded_drive_checked_and_partial_drive_compared_section_by_section(tmp_path):
    data = load_case("hdd35").to_dict()
    data["reference"] = {"source": "test", "drive": {"disk": data["disk"]},   # holds for this platter, any base
                         "rows": [{"table": "t", "system": "disk", "label": "(0,0)", "n": 0, "s": 0,
                                   "experiment": 500.0}]}
    case = case_from_dict(data)
    assert case.reference["drive"] == {"disk": data["disk"]}
    assert case.with_overrides(["baseplate.h=3e-3"]).reference == case.reference   # an unrecorded section
    assert case.with_overrides(["disk.h=1.5e-3"]).reference_dropped.endswith("the test measured (disk.h)")
    data["reference"]["drive"] = {"disk": {"hh": 1.0}}
    with pytest.raises(CaseError, match=r"reference.drive.disk.hh: unknown field"):
        case_from_dict(data)
    data["reference"]["drive"] = {"fem": {"n_modes": 20}}
    with pytest.raises(CaseError, match=r"reference.drive.fem: not a drive section"):
        case_from_dict(data)
