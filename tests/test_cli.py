"""The command line: tables, JSON, and one clear line with exit code 2 for user mistakes."""
import json
import subprocess
import sys

import pytest

from diskxval.workflows.cli import main


def run(*args):
    proc = subprocess.run([sys.executable, "-m", "diskxval.workflows.cli", *args], capture_output=True, text=True, timeout=300)
    return proc.returncode, proc.stdout, proc.stderr


def test_modes_json_has_the_documented_fields(capsys):
    assert main(["modes", "--case", "paper-fit", "--model", "reduced", "--system", "rotor", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["model"] == "reduced" and data["system"] == "rotor"
    first = data["modes"][0]
    for key in ("frequency_hz", "n", "s", "whirl", "part", "label"):
        assert key in first
    # the rotor's lowest mode is the (0,1) pair near the paper's 417 Hz (paper-fit reading, Table 4)
    assert first["n"] == 1 and abs(first["frequency_hz"] - 417) / 417 < 0.01


def test_modes_table_at_speed(capsys):
    assert main(["modes", "--case", "paper-fit", "--system", "disk", "--speed", "3000"]) == 0
    out = capsys.readouterr().out
    assert "forward" in out and "backward" in out  # a spinning disk's pairs split into travelling waves


@pytest.mark.parametrize("args, words", [
    (["modes", "--set", "baseplate.edges=CCXC"], ["baseplate.edges", "CCXC"]),
    (["modes", "--set", "reduced.radial=0"], ["reduced.radial"]),
    (["modes", "--case", "nope"], ["nope", "paper"]),
    (["modes", "--speed", "-5"], ["speed", "-5"]),
    (["modes", "--system", "wing"], ["wing"]),
    (["campbell", "--speeds", "5:1:3"], ["--speeds"]),
    (["validate", "--steps", "bogus"], ["bogus"]),
])
def test_user_mistakes_exit_2_with_one_line(args, words):
    code, out, err = run(*args)
    assert code == 2
    lines = [l for l in err.strip().splitlines() if l.strip()]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    for w in words:
        assert w in lines[0]


def test_bad_case_file_exit_2(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('base = "paper"\n[disk]\nnu = 0.7\n')
    code, _, err = run("modes", "--case", str(bad))
    assert code == 2 and "disk.nu = 0.7" in err and len(err.strip().splitlines()) == 1
