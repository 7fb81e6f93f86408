"""Bad options and outputs are refused before any work (README: "checked before any work"), cut-off UFF
files are refused, and ``reference.conditions`` may be written as a nested table.

Each refusal runs ``workflows.cli.main`` in a fresh working folder with every model builder patched to
fail the test: a refusal that comes after a model was built (the old behaviour of each case here) fails
with "model built", not with a slow pass.  The wall-clock bound is loose on purpose (a shared, loaded
machine); the patched builders are the real check.
"""
import dataclasses
import os
import time
from pathlib import Path

import pytest
import tomli_w

from diskxval.case import load_case
from diskxval.errors import CaseError
from diskxval.measured import SYNTHETIC
from diskxval.workflows.cli import main

COARSE = ["--set", "fem.element=morley", "--set", "fem.mesh_size=6e-3"]
LOOSE_S = 10.0  # an in-process refusal takes well under a second; ten allows for a loaded 2-core machine


def _snapshot(folder):
    return sorted(os.path.relpath(os.path.join(d, f), folder) for d, dirs, files in os.walk(folder)
                  for f in files + dirs)


@pytest.fixture
def work(tmp_path, monkeypatch):
    """A fresh working folder in which building or solving any model fails the test."""
    import diskxval.compare.models as models
    import diskxval.fem as fem
    import diskxval.reduced as reduced
    import diskxval.workflows.campbell as campbell
    import diskxval.workflows.validate as validate

    def built(*args, **kwargs):
        raise AssertionError("model built before the input was refused")
    for module, name in ((models, "build_model"), (models, "compare_both"), (fem, "build"), (reduced, "build"),
                         (campbell, "run_campbell"), (validate, "run_steps")):
        monkeypatch.setattr(module, name, built)
    monkeypatch.chdir(tmp_path)
    (tmp_path / "keep.txt").write_text("the user's own file")
    return tmp_path


def _refused(argv, words, folder, capsys):
    before = _snapshot(folder)
    t0 = time.monotonic()
    code = main(argv)
    elapsed = time.monotonic() - t0
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert code == 2, (argv, code, err)
    assert len(lines) == 1 and "Traceback" not in err, err
    for w in words:
        assert w in lines[0], (w, lines[0])
    assert _snapshot(folder) == before, "a refused input wrote something"
    assert elapsed < LOOSE_S, elapsed
    return lines[0]


def test_vtu_in_a_missing_folder_is_refused_and_nothing_is_made(work, capsys):
    vtu = work / "nonexistent" / "dir" / "x.vtu"
    line = _refused(["modes", "--model", "fem", "--system", "disk", *COARSE, "--vtu", str(vtu)],
                    ["--vtu", "does not exist", str(vtu.parent)], work, capsys)
    assert not (work / "nonexistent").exists(), line  # the folder tree used to be created


@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="needs Linux /proc (refuses new files even for root)")
@pytest.mark.parametrize("argv, words", [
    (["campbell", "--case", "paper-fit", "--out", "/proc/x"], ["--out", "'/proc/x'", "cannot write in '/proc'"]),
    (["modes", "--model", "fem", "--system", "disk", "--vtu", "/proc/x.vtu"], ["--vtu", "cannot write in '/proc'"]),
    (["converge", "--case", "paper-fit", "--out", "/proc/x/y"], ["--out", "cannot write in '/proc'"]),
    (["fit", "--case", "paper-fit", "--system", "disk", "--params", "disk.E", "--to", "paper:analytical",
      "--out", "/proc/x"], ["--out", "cannot write in '/proc'"]),
])
def test_an_unwritable_place_that_passes_permission_bits_is_refused_first(argv, words, work, capsys):
    line = _refused(argv, words, work, capsys)
    assert "diskxval-tmp" not in line  # the old late failure named the temporary file, not the user's path


@pytest.mark.parametrize("argv, words", [
    (["export", "--model", "fem", "--system", "disk", "--format", "csv", "--out", "e.csv", "--sensors", "8",
      "--set", "fem.n_modes=20"],   # a number: known before the solve ("auto" is checked after it)
     ["--sensors = 8", "20 (modes written", "64 (candidate points)"]),
    (["export", "--model", "reduced", "--system", "disk", "--case", "paper-fit", "--format", "csv", "--out", "e.csv",
      "--sensors", "6"], ["--sensors = 6", "expected 7"]),  # paper-fit's reduced disk: 1 x (2 x 3 + 1) DOFs = 7 modes
    (["export", "--model", "fem", "--format", "csv", "--out", "e.csv", "--sensors", "0"], ["--sensors", "'0'"]),
    (["export", "--model", "fem", "--format", "csv", "--out", "sub/e.csv"], ["--out", "does not exist"]),
    (["validate", "--case", "hdd35", "--steps", "at_rest,paper", "--out", "v"], ["--steps paper", "hdd35"]),
    (["validate", "--jobs", "3"], ["--jobs", "'3'", "<= 2"]),
    (["campbell", "--speeds", ""], ["--speeds", "''", "start:stop:count"]),
    (["fit", "--case", "paper-fit", "--system", "disk", "--params", "disk.E", "--to", "nothere.uff"],
     ["--to", "nothere.uff", "no such file"]),
    (["fit", "--case", "paper-fit", "--system", "disk", "--params", "disk.E", "--to", "fem", "--weights", "1,x"],
     ["--weights", "1,x"]),
    (["fit", "--case", "paper-fit", "--system", "disk", "--params", "disk.E", "--to", "paper:analytical",
      "--bounds", ""], ["--bounds", "''"]),
    (["correlate", "--test", ""], ["--test", "''", "expected"]),       # used to be a ValueError traceback, exit 1
    (["validate", "--test", ""], ["--test", "''", "expected"]),        # used to run without the test
    (["converge", "--case", "paper-fit", "--model", "fem", "--max-dofs", "3000"],
     ["converge ladder fem.mesh_size (morley), rung 4", "fem.max_dofs = 3000"]),  # rungs 1-3 fit, rung 4 not
    # compare used to build and solve the reduced model before the FE size guard spoke
    (["compare", "--system", "disk", "--set", "reduced.diameters=4", "--max-dofs", "100"],   # reduced: 72 DOFs
     ["fem model too large", "fem.max_dofs = 100"]),
    (["shapes", "--system", "disk", "--model", "fem", "--max-dofs", "100"], ["fem.max_dofs = 100"]),
])
def test_known_late_failures_now_fail_first(argv, words, work, capsys):
    _refused(argv, words, work, capsys)


# ----------------------------------------------------------------------------- cut-off UFF files
def _cut(tmp_path, n_bytes):
    raw = SYNTHETIC.read_bytes()
    path = tmp_path / "cut.uff"
    path.write_bytes(raw[:n_bytes(len(raw))])
    (tmp_path / "cut.toml").write_bytes(SYNTHETIC.with_suffix(".toml").read_bytes())
    return path


@pytest.mark.parametrize("n_bytes, words", [
    # the first third: 151, 164, 15 and three complete modes, then the fourth mode's block cut off
    (lambda n: n // 3, ["6 complete datasets", "1 x 151, 1 x 164, 1 x 15, 3 x 55", "dataset 55 (block 7)"]),
    # the closing delimiter of the last mode cut inside: 12 of the 13 modes complete
    (lambda n: n - 2, ["15 complete datasets", "12 x 55", "block 16"]),
    # only the opening delimiter of the header survives
    (lambda n: 7, ["0 complete datasets", "block 1"]),
])
def test_cut_off_uff_is_refused_naming_what_is_missing(n_bytes, words, tmp_path):
    from diskxval.measured.uff import read_uff
    path = _cut(tmp_path, n_bytes)
    with pytest.raises(CaseError) as exc:
        read_uff(path)
    msg = str(exc.value)
    assert msg.startswith(f"{path}: cut off") and "no closing -1" in msg, msg
    for w in words:
        assert w in msg, (w, msg)


def test_a_complete_uff_still_reads_with_or_without_its_last_newline(tmp_path):
    from diskxval.measured.uff import read_uff
    # the shipped example holds 13 modes (14 computed, one left out on purpose: make_synthetic.LEFT_OUT)
    assert read_uff(SYNTHETIC).nmodes == 13
    assert read_uff(_cut(tmp_path, lambda n: n - 1)).nmodes == 13  # only the final line break missing


def test_cut_off_uff_stops_correlate_before_any_model(work, capsys):
    path = _cut(work, lambda n: n // 3)
    _refused(["correlate", "--test", str(path), "--system", "full", "--out", "c"], [str(path), "cut off", "3 x 55"],
             work, capsys)


# ----------------------------------------------------------------------------- reference.conditions
def _case_file(tmp_path, name, conditions, row_conditions=None):
    data = load_case("paper-fit").to_dict()
    data["name"] = name
    data["reference"]["conditions"] = conditions
    if row_conditions is not None:
        data["reference"]["rows"][0]["conditions"] = row_conditions
    path = tmp_path / f"{name}.toml"
    path.write_bytes(tomli_w.dumps(data).encode())
    return path


def test_nested_conditions_read_as_the_dotted_key(tmp_path, capsys):
    from diskxval.compare.tables import condition_mismatches
    dotted = _case_file(tmp_path, "dotted", {"baseplate.edges": "CCCC"})
    nested = _case_file(tmp_path, "nested", {"baseplate": {"edges": "CCCC"}})
    assert load_case(nested).reference == load_case(dotted).reference == load_case("paper-fit").reference
    # the condition is applied, not dropped: another edge support makes the base rows inapplicable
    # another plate drops the reference (tests/test_reference_drive.py): carried over by hand to test the condition
    soft = dataclasses.replace(load_case(nested, ["baseplate.edges=SSSS"]), reference=load_case(nested).reference)
    assert condition_mismatches(soft.reference, {"system": "base"}, soft) == [("baseplate.edges", "CCCC", "SSSS")]
    # and compare, which crashed on it (AttributeError, exit 1), prints the same table as for the dotted key
    outs = []
    for path in (dotted, nested):
        assert main(["compare", "--case", str(path), "--system", "base", *COARSE, "--quiet"]) == 0
        outs.append(capsys.readouterr().out)
    assert outs[0] == outs[1] and " 972 " in outs[0] + " "  # the paper's (1,1) plate value is in the table


@pytest.mark.parametrize("conditions, row, words", [
    ({"baseplate": {"edgs": "CCCC"}}, None, ["reference.conditions.baseplate.edgs", "unknown field", "edges"]),
    ({"plate": {"edges": "CCCC"}}, None, ["reference.conditions.plate.edges", "section.field"]),
    ({"joint": {"foot": -1.0}}, None, ["reference.conditions.joint.foot = -1.0", ">= 0"]),
    ({"baseplate": {"edges": "CCCC"}}, {"disk": {"hh": 1e-3}}, ["reference.rows[0].conditions.disk.hh",
                                                                "unknown field"]),
    ("CCCC", None, ["reference.conditions = 'CCCC'", "expected a table"]),
])
def test_bad_conditions_are_refused_by_name(conditions, row, words, work, capsys):
    path = _case_file(work, "bad", conditions, row)
    _refused(["case", "--case", str(path)], words, work, capsys)


# ----------------------------------------------------------------------------- help text
@pytest.mark.parametrize("command, words", [
    ("export", ["UFF (datasets 151, 164, 15, 55)", "--sensors N", "the folder must", "examples:"]),
    ("correlate", ["pair", "AutoMAC", "read and checked before any model is built", "examples:"]),
    ("validate", ["--jobs", "1, or 2"]),
])
def test_help_describes_the_command(command, words, capsys):
    assert main([command, "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    for w in words:
        assert " ".join(w.split()) in text, (command, w)


def test_no_module_imports_the_cli():
    # the command modules share workflows.args; only the entry point (and tests) import workflows.cli
    root = Path(__file__).resolve().parents[1]
    hits = [str(p.relative_to(root)) for folder in ("diskxval", "reduced", "fem", "compare", "meshes", "workflows",
                                                     "measured")
            for p in (root / folder).rglob("*.py")
            if any(ln.lstrip().startswith(("from diskxval.workflows.cli import", "from .cli import",
                                           "import diskxval.workflows.cli"))
                   for ln in p.read_text().splitlines())]
    assert hits == [], hits
