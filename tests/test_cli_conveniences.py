"""The command line's small conveniences and loose ends: --version, defaults in --help, JSON alone on stdout,
progress bars, warnings as one line, and each loose end of issue 25 (a test each)."""
import argparse
import io
import json
import os
import signal
import subprocess
import sys
import time
from importlib import metadata

import pytest

from diskxval.progress import Progress
from diskxval.workflows.cli import build_parser, main

CLI = [sys.executable, "-m", "diskxval.workflows.cli"]


def _one_line(err):
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def test_version_is_the_package_metadata(capsys):
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"diskxval {metadata.version('diskxval')}"


def _subparsers():
    return next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))


def test_every_help_shows_every_default():
    missing = []
    for name, parser in _subparsers().choices.items():
        for action in parser._actions:
            if action.help in (None, argparse.SUPPRESS) or action.default in (None, False, [], argparse.SUPPRESS):
                continue   # an option without a value of its own (a flag, or "the case's" default) says so itself
            if "default" not in parser.formatter_class(name)._get_help_string(action):
                missing.append(f"{name} {action.option_strings}")
    assert missing == []
    text = _subparsers().choices["campbell"].format_help()
    assert "(default: reduced)" in text and "(default: paper)" in text


def test_the_command_list_has_help_for_every_command(capsys):
    helps = {a.dest: a.help for a in _subparsers()._choices_actions}
    assert set(helps) == set(_subparsers().choices) and all(helps.values()), helps
    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    assert "a model's modes at test points" in out and "correlate a modal test" in out


def test_json_stdout_is_json_alone_and_wrote_lines_go_to_stderr(tmp_path, capsys):
    argv = ["campbell", "--case", "paper-fit", "--system", "disk", "--speeds", "0:3000:3", "--out", str(tmp_path),
            "--json"]
    assert main(argv) == 0
    cap = capsys.readouterr()
    json.loads(cap.out)
    assert [ln.split()[0] for ln in cap.err.splitlines()] == ["wrote"] * 3
    assert main(argv + ["--quiet"]) == 0
    cap = capsys.readouterr()
    json.loads(cap.out)
    assert cap.err == ""
    assert main(argv[:-1]) == 0            # without --json: the summary and the wrote lines, on stdout
    assert capsys.readouterr().out.count("wrote ") == 3


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_progress_is_a_bar_on_a_terminal_lines_elsewhere_and_silent_when_quiet():
    tty, log, quiet = _Terminal(), io.StringIO(), _Terminal()
    for stream, q in ((tty, False), (log, False), (quiet, True)):
        p = Progress(q, stream)
        with p.bar(3, "validate") as bar:
            for k in range(3):
                bar.show(f"step {k} ...")
                p.say("inner message")
                bar.update(f"step {k}: 0.1 s")
    assert "[diskxval] validate" in tty.getvalue() and "3/3" in tty.getvalue()
    assert log.getvalue().splitlines() == ["[diskxval] step 0 ...", "[diskxval] inner message",
                                           "[diskxval] step 0: 0.1 s", "[diskxval] step 1 ...",
                                           "[diskxval] inner message", "[diskxval] step 1: 0.1 s",
                                           "[diskxval] step 2 ...", "[diskxval] inner message",
                                           "[diskxval] step 2: 0.1 s"]
    assert quiet.getvalue() == ""


def test_sweep_progress_is_a_bar_on_a_terminal():
    from diskxval.workflows.sweep.engine import Eta
    tty = _Terminal()
    eta = Eta(4, stream=tty)
    for k in range(4):
        eta.tick(failed=k == 2)
    eta.close()
    assert "[diskxval] sweep" in tty.getvalue() and "4/4" in tty.getvalue() and "1 failed" in tty.getvalue()


def test_a_warning_is_one_diskxval_line_silenced_by_quiet(capsys):
    argv = ["modes", "--system", "base", "--set", "baseplate.edges=FFFF", "--count", "2"]
    assert main(argv) == 0
    err = capsys.readouterr().err
    warn = [ln for ln in err.splitlines() if "warning" in ln.lower()]
    assert warn == ["diskxval: warning: baseplate.edges = 'FFFF': the plate is unsupported; its rigid-body modes "
                    "(0 Hz) are labelled 'rigid-body'"]
    assert ".py:" not in err and "UnsupportedPlateWarning" not in err
    assert main(argv + ["--quiet"]) == 0
    assert "warning" not in capsys.readouterr().err


# ----------------------------------------------------------------------------- the loose ends, a test each
@pytest.mark.parametrize("argv, words", [
    (["validate", "--jobs", "3"], ["--jobs", "'3'", "<= 2"]),
    (["campbell", "--speeds", ""], ["--speeds = ''", "start:stop:count"]),
    (["unbalance", "--output", "hub:x", "--speeds", ""], ["--speeds = ''", "start:stop:count"]),
    (["campbell", "--speeds", "-1000:1000:5"], ["--speeds = '-1000:1000:5'", "0 <= start <= stop"]),
    (["unbalance", "--output", "hub:x", "--speeds", "-1000:1000:5"], ["--speeds = '-1000:1000:5'", "0 <= start"]),
    (["modes", "--speed", "-5e3"], ["--speed", "'-5e3'", ">= 0"]),
    (["fit", "--system", "disk", "--params", "disk.E", "--to", "nothere.uff"], ["--to 'nothere.uff'", "no such file"]),
])
def test_loose_end_is_one_line_exit_2(argv, words, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    line = _one_line(capsys.readouterr().err)
    for w in words:
        assert w in line, (w, line)
    assert os.listdir(tmp_path) == []


def test_sweep_summary_counts_points_once(tmp_path, capsys):
    # the adaptive pass solves some points again with the FE: never more "solved" than there are points
    assert main(["sweep", "--system", "disk", "--param", "disk.E=2e9:3e9:3", "--fe", "adaptive:2:1", "--workers", "0",
                 "--modes", "4", "--set", "fem.element=morley", "--set", "fem.mesh_size=6e-3", "--out",
                 str(tmp_path), "--quiet"]) == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert "3 points over 3 disk.E (3 solved, 1 of them again with the FE (adaptive); 0 from the store" in first


def _startup_seconds() -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", "pass"], check=True)
    return time.perf_counter() - t0


def test_ctrl_c_in_the_first_moments_is_one_line_and_130(tmp_path):
    # the interpreter's own start-up (site, .pth files) is before any diskxval code; from there on, a Ctrl-C is
    # one line -- also during the imports of NumPy and the commands (0.3 s), which used to print a traceback
    start = 2 * _startup_seconds()   # past the interpreter's start-up even when this one runs slower
    for delay in (0.0, 0.1, 0.2):
        proc = subprocess.Popen(CLI + ["modes", "--system", "disk", "--quiet"], stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True, cwd=tmp_path)
        time.sleep(start + delay)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
        if proc.returncode == 0:   # finished before the signal (a fast machine): nothing to judge
            continue
        assert proc.returncode == 130, (delay, proc.returncode, err)
        assert _one_line(err) == "diskxval: interrupted"


def _sweep(tmp_path, *extra):
    return subprocess.Popen(CLI + ["sweep", "--system", "disk", "--param", "disk.E=2e9:3e9:16", "--fe", "all",
                                   "--set", "fem.element=morley", "--set", "fem.mesh_size=3e-3", "--workers", "2",
                                   "--out", str(tmp_path / "s"), *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path,
                            start_new_session=True)


def test_ctrl_c_during_a_dask_sweep_is_one_line_without_worker_tracebacks(tmp_path):
    proc = _sweep(tmp_path)
    for line in proc.stderr:   # the first finished point: the workers are busy with the others
        if "points" in line:
            break
    assert proc.poll() is None, "the sweep ended before its first point was reported"
    os.killpg(proc.pid, signal.SIGINT)   # as a terminal's Ctrl-C: the whole process group, workers included
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err
    lines = [ln for ln in err.splitlines() if not ln.startswith("[diskxval] sweep: ")]
    assert len(lines) == 1 and lines[0].startswith("diskxval: interrupted; finished points are kept in"), err


def test_a_dask_sweep_leaves_no_dask_noise(tmp_path):
    proc = _sweep(tmp_path, "--quiet", "--json")
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err
    assert err == "" and json.loads(out)["n_points"] == 16
