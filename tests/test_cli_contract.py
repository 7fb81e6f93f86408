"""The exit-code contract of every command (README, --help): 0, 1, 2, 3, 130; reproducible output."""
import json
import os
import signal
import subprocess
import sys
import time

import pytest

from diskxval.workflows.cli import EXIT_CODES, build_parser, main

COMMANDS = ("case", "modes", "campbell", "compare", "converge", "shapes", "validate")
PAPER_STEP = ["validate", "--case", "paper-fit", "--steps", "paper", "--quiet"]  # ~3 s: the cheapest step


def _one_line(err):
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


@pytest.mark.parametrize("command", COMMANDS)
def test_help_states_the_contract_and_defaults(command, capsys):
    assert main([command, "--help"]) == 0
    text = capsys.readouterr().out
    assert "exit codes: 0 success" in text and "3 numerical failure" in text and "130 interrupted" in text
    assert "(default: paper)" in text  # --case shows its default


def test_every_registered_command_is_covered():
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    assert set(COMMANDS) <= set(sub.choices)
    for name, parser in sub.choices.items():  # commands registered by other modules get the contract too
        assert EXIT_CODES in parser.format_help().replace("\n", "\n"), name


def test_validate_set_has_help(capsys):
    assert main(["validate", "--help"]) == 0
    assert "override a case field" in capsys.readouterr().out


def test_exit_0_case_and_modes(capsys):
    assert main(["case", "--case", "paper-fit"]) == 0
    assert main(["modes", "--case", "paper-fit", "--system", "disk", "--count", "3"]) == 0
    assert "reduced model, system disk" in capsys.readouterr().out


def test_exit_0_and_1_validate_and_byte_identical_output(tmp_path, capsys):
    a, b, c = tmp_path / "a", tmp_path / "b", tmp_path / "c"
    assert main(PAPER_STEP + ["--out", str(a)]) == 0
    assert main(PAPER_STEP + ["--out", str(b)]) == 0
    for name in ("results.json", "report.md", "index.html"):  # identical inputs, identical bytes
        assert (a / name).read_bytes() == (b / name).read_bytes(), name
    results, timings = json.loads((a / "results.json").read_text()), json.loads((a / "timings.json").read_text())
    assert "timings" not in results and "paper" in timings["steps"]
    # a tolerance no model can meet makes the same run a failed check: exit 1, not 2 or 3
    assert main(PAPER_STEP + ["--out", str(c), "--set", "checks.paper_fit_pct=1e-9"]) == 1
    assert "FAIL" in capsys.readouterr().out


def test_validate_rerun_keeps_user_files(tmp_path, capsys):
    out = tmp_path / "r"
    out.mkdir()
    (out / "notes.md").write_text("mine")
    assert main(PAPER_STEP + ["--out", str(out)]) == 0
    first = json.loads((out / ".diskxval-validate.json").read_text())["files"]
    assert main(PAPER_STEP + ["--out", str(out)]) == 0
    assert (out / "notes.md").read_text() == "mine"
    assert sorted(json.loads((out / ".diskxval-validate.json").read_text())["files"]) == sorted(first)
    assert {"index.html", "report.md", "results.json", "timings.json"} <= set(first)


def test_modes_json_is_reproducible_and_has_no_timings(capsys):
    argv = ["modes", "--case", "paper-fit", "--system", "rotor", "--json"]
    assert main(argv) == 0
    first = capsys.readouterr().out
    assert main(argv) == 0
    assert capsys.readouterr().out == first
    info = json.loads(first)["info"]
    assert not any(k.endswith("_s") or k.startswith("t_") for k in info), info
    assert main(argv + ["--timings"]) == 0
    assert "solve_s" in json.loads(capsys.readouterr().out)["info"]["timings"]  # only when asked for


CALLS = {  # command -> the library call it makes (patched to fail), extra argv
    "modes": ("diskxval.compare.models", "build_model", []),
    "compare": ("diskxval.compare.models", "compare_both", []),
    "campbell": ("diskxval.workflows.campbell", "run_campbell", ["--out", "o"]),
    "converge": ("diskxval.workflows.convergence", "run_convergence", ["--out", "o"]),
    "shapes": ("diskxval.compare.models", "compare_both", ["--out", "o"]),
    "validate": ("diskxval.workflows.validate", "run_validate", ["--out", "o"]),
}


@pytest.mark.parametrize("command", sorted(CALLS))
@pytest.mark.parametrize("failure, code, line", [
    ("numerical", 3, "diskxval: numerical failure: eigen solver: 3 of 20 modes did not converge"),
    ("ctrl-c", 130, "diskxval: interrupted"),
])
def test_exit_3_and_130_for_every_command(command, failure, code, line, monkeypatch, tmp_path, capsys):
    import importlib
    from diskxval.errors import NumericalError
    module, name, extra = CALLS[command]

    def fail(*args, **kwargs):
        if failure == "numerical":
            raise NumericalError("eigen solver: 3 of 20 modes did not converge\n(ARPACK)")  # folded to one line
        raise KeyboardInterrupt
    monkeypatch.setattr(importlib.import_module(module), name, fail)
    monkeypatch.chdir(tmp_path)
    assert main([command, "--case", "paper-fit", "--quiet", *extra]) == code
    assert _one_line(capsys.readouterr().err).startswith(line)
    assert os.listdir(tmp_path) == []  # a failed run leaves nothing behind


def test_exit_2_on_an_output_error_after_the_checks(monkeypatch, tmp_path, capsys):
    import diskxval.workflows.campbell
    from diskxval import workflows

    def disk_full(*args, **kwargs):
        raise OSError(28, "No space left on device", str(tmp_path / "x.csv"))
    monkeypatch.setattr(workflows.campbell.Campbell, "save", disk_full)
    code = main(["campbell", "--case", "paper-fit", "--speeds", "0:100:2", "--out", str(tmp_path / "o"), "--quiet"])
    assert code == 2 and "No space left on device" in _one_line(capsys.readouterr().err)


def test_ctrl_c_exits_130_with_one_line(tmp_path):
    proc = subprocess.Popen([sys.executable, "-m", "diskxval.workflows.cli", "modes", "--model", "fem", "--quiet",
                             "--set", "fem.mesh_size=1e-3"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, cwd=tmp_path)
    time.sleep(2.0)  # past the imports of workflows.cli, inside the build or solve
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, (proc.returncode, err)
    assert _one_line(err) == "diskxval: interrupted"
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("argv, wrote", [
    (["compare", "--system", "disk", "--set", "fem.element=morley", "--set", "fem.mesh_size=6e-3"], None),
    (["converge", "--model", "reduced", "--system", "disk", "--modes", "3"], "converge/disk_reduced_0.json"),
    (["shapes", "--model", "reduced", "--system", "disk", "--count", "1"], "shapes/disk_reduced_mode00.png"),
])
def test_exit_0_writing_commands_use_their_own_folder(argv, wrote, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(argv + ["--case", "paper-fit", "--quiet"]) == 0
    written = sorted(str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*") if p.is_file())
    if wrote is None:  # compare only prints
        assert written == []
    else:  # reports/<case>/<command>/..., nothing elsewhere
        assert f"reports/paper-fit/{wrote}" in written
        assert all(w.startswith(f"reports/paper-fit/{argv[0]}/") for w in written), written
    if argv[0] == "converge":  # the study's numbers without its wall-clock times (those go to *_timings.json)
        study = json.loads((tmp_path / "reports/paper-fit/converge/disk_reduced_0.json").read_text())
        assert "seconds" not in study and len(study["dofs"]) == 7  # radial ladder 1, 2, 3, 4, 6, 8, 10


def test_sigterm_exits_143_and_leaves_no_temporaries(tmp_path):
    proc = subprocess.Popen([sys.executable, "-m", "diskxval.workflows.cli", "validate", "--case", "paper-fit", "--quiet",
                             "--steps", "at_rest", "--out", "r", "--set", "fem.element=morley",
                             "--set", "fem.mesh_size=4e-3"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, cwd=tmp_path)
    # signal inside the at-rest step, once the staging folder exists (polled: a fixed sleep raced a fast machine)
    deadline = time.monotonic() + 60
    while not (tmp_path / "r").is_dir() or not any((tmp_path / "r").iterdir()):
        assert proc.poll() is None and time.monotonic() < deadline, "validate ended before its staging folder"
        time.sleep(0.02)
    proc.send_signal(signal.SIGTERM)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 143, (proc.returncode, err)
    assert _one_line(err) == "diskxval: terminated"
    assert os.listdir(tmp_path) == []  # staging folder and the output folder it made are gone
