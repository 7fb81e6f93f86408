"""Every bad or edge input of issue 8, through the real CLI: one line, the right exit code, nothing written.

Each case runs ``workflows.cli.main`` in a fresh working folder (``tmp_path``).  An input that is
refused must exit 2 *before* any computation, print exactly one line on stderr naming what the user
set, and leave the folder exactly as it was (no report folder, no temporary, no half-written file).
"""
import os
import sys

import pytest

from diskxval.workflows.cli import main

# (id, argv, words that must appear in the one stderr line); every one of these exits 2
OPTIONS = [
    ("count-0", ["modes", "--count", "0"], ["--count", "'0'", ">= 1"]),
    ("count-neg", ["modes", "--count", "-1"], ["--count", "'-1'", ">= 1"]),
    ("count-text", ["modes", "--count", "many"], ["--count", "'many'", "integer"]),
    ("count-float", ["modes", "--count", "2.5"], ["--count", "'2.5'", "integer"]),
    ("fmax-neg", ["modes", "--fmax", "-1"], ["--fmax", "'-1'", "> 0"]),
    ("fmax-nan", ["modes", "--fmax", "nan"], ["--fmax", "'nan'", "finite"]),
    ("fmax-inf", ["modes", "--fmax", "inf"], ["--fmax", "'inf'", "finite"]),
    ("fmax-zero", ["modes", "--fmax", "0"], ["--fmax", "'0'", "> 0"]),
    ("shapes-count-0", ["shapes", "--count", "0"], ["--count", "'0'"]),
    ("converge-modes-0", ["converge", "--modes", "0"], ["--modes", "'0'"]),
    ("steps-empty", ["validate", "--steps", ""], ["--steps", "''", "at_rest"]),
    ("steps-comma", ["validate", "--steps", ","], ["--steps", "','"]),
    ("steps-bogus", ["validate", "--steps", "bogus"], ["--steps", "bogus", "at_rest"]),
    ("steps-hole", ["validate", "--steps", "at_rest,,images"], ["--steps", "at_rest,,images"]),
    ("jobs-0", ["validate", "--jobs", "0"], ["--jobs", "'0'", ">= 1"]),
    ("jobs-neg", ["validate", "--jobs", "-3"], ["--jobs", "'-3'"]),
    ("speed-neg", ["modes", "--speed", "-5"], ["--speed", "'-5'", ">= 0"]),
    ("speed-nan", ["modes", "--speed", "nan"], ["--speed", "'nan'"]),
    ("speed-inf", ["compare", "--speed", "inf"], ["--speed", "'inf'"]),
    ("speed-huge", ["modes", "--speed", "1e9"], ["speed", "1000000000", "speeds.max_rpm"]),
    ("speeds-reversed", ["campbell", "--speeds", "5:1:3"], ["--speeds", "5:1:3"]),
    ("speeds-one", ["campbell", "--speeds", "0:10:1"], ["--speeds", "count"]),
    ("speeds-text", ["campbell", "--speeds", "fast"], ["--speeds", "fast", "start:stop:count"]),
    ("system", ["modes", "--system", "wing"], ["--system", "wing"]),
    ("model", ["modes", "--model", "quad"], ["--model", "quad"]),
    ("max-dofs-0", ["modes", "--max-dofs", "0"], ["--max-dofs", "'0'"]),
    ("format", ["compare", "--format", "pdf"], ["--format", "pdf"]),
    ("command", ["frobnicate"], ["frobnicate"]),
    ("vtu-needs-fem", ["modes", "--vtu", "m.vtu"], ["--vtu", "--model fem"]),
]

SETS = [
    ("edges", "baseplate.edges=CCXC", ["baseplate.edges", "'CCXC'", "S, C, F"]),
    ("radial-0", "reduced.radial=0", ["reduced.radial", "0", ">= 1"]),
    ("nu", "disk.nu=0.7", ["disk.nu", "0.7", "< 0.5"]),
    ("E-neg", "disk.E=-1", ["disk.E", "-1", "> 0"]),
    ("a-above-b", "disk.a=0.03", ["disk.a = 0.03", "disk.b = 0.023", "disk.a < disk.b"]),
    ("foot-too-large", "joint.foot=0.2", ["joint.foot = 0.2", "min(baseplate.La, baseplate.Lb) = 0.053"]),
    ("xi-off-plate", "joint.xi=1", ["joint.xi", "1.0", "La"]),
    ("element", "fem.element=quad", ["fem.element", "'quad'", "morley, argyris"]),
    ("hub-mass", "rotor.mass=0.001", ["rotor.mass", "includes_disk"]),
    ("unknown-field", "disk.zz=1", ["disk.zz", "unknown field"]),
    ("unknown-section", "nosection.x=1", ["nosection.x", "section"]),
    ("no-equals", "reduced.radial", ["reduced.radial", "section.key=value"]),
    ("campbell-range", "speeds.campbell=0:1e9:3", ["speeds.campbell", "rpm"]),
    ("diameters-float", "reduced.diameters=2.5", ["reduced.diameters", "integer"]),
    ("check-misspelled", "checks.at_rest_eror_pct=1", ["checks.at_rest_eror_pct", "at_rest_error_pct"]),
    ("check-negative", "checks.at_rest_mac=-1", ["checks.at_rest_mac", "> 0"]),
    ("h-nan", "disk.h=nan", ["disk.h", "nan", "finite"]),
    ("bool", "rotor.includes_disk=maybe", ["rotor.includes_disk", "maybe", "true or false"]),
    ("mesh-size-huge", "fem.mesh_size=1", ["fem.mesh_size", "disk.b - disk.a"]),
    ("max-dofs-neg", "fem.max_dofs=-1", ["fem.max_dofs", ">= 0"]),
    ("name", "name=x", ["--set name", "section.key"]),
]

GUARDS = [  # size guards and mesh files: refused before anything is built
    ("mesh-1e-4", ["modes", "--model", "fem", "--set", "fem.mesh_size=1e-4"], ["fem model too large", "DOFs", "GiB"]),
    ("mesh-1e-6", ["modes", "--model", "fem", "--set", "fem.mesh_size=1e-6"], ["fem.mesh_size = 1e-06", "DOFs"]),
    ("mesh-compare", ["compare", "--system", "disk", "--set", "fem.mesh_size=1e-5"], ["fem model too large"]),
    ("max-dofs-fem", ["modes", "--model", "fem", "--system", "disk", "--max-dofs", "100"],
     ["fem.max_dofs = 100", "--max-dofs"]),
    ("max-dofs-reduced", ["modes", "--system", "full", "--max-dofs", "100", "--set", "reduced.diameters=4",
                          "--set", "reduced.radial=8", "--set", "reduced.plate_modes=60"],
     ["reduced.max_dofs = 100", "137 DOFs"]),  # 8 x (2 x 4 + 1) disk + 5 spindle + 60 plate = 137
    ("mesh-missing", ["modes", "--model", "fem", "--system", "disk", "--set", "fem.mesh=/nonexistent/m.vtu"],
     ["/nonexistent/m.vtu"]),
]


def _snapshot(folder):
    return sorted(os.path.relpath(os.path.join(d, f), folder) for d, dirs, files in os.walk(folder)
                  for f in files + dirs)


def _run_refused(argv, words, folder, capsys):
    before = _snapshot(folder)
    code = main(argv)
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert code == 2, (argv, code, err)
    assert len(lines) == 1 and "Traceback" not in err, err
    for w in words:
        assert w in lines[0], (w, lines[0])
    assert _snapshot(folder) == before, "an input refused with exit 2 wrote something"
    return lines[0]


@pytest.fixture
def work(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "keep.txt").write_text("the user's own file")
    return tmp_path


@pytest.mark.parametrize("argv, words", [c[1:] for c in OPTIONS], ids=[c[0] for c in OPTIONS])
def test_bad_options_exit_2(argv, words, work, capsys):
    _run_refused(argv, words, work, capsys)


@pytest.mark.parametrize("override, words", [c[1:] for c in SETS], ids=[c[0] for c in SETS])
def test_bad_set_values_exit_2(override, words, work, capsys):
    _run_refused(["case", "--set", override], words, work, capsys)


@pytest.mark.parametrize("argv, words", [c[1:] for c in GUARDS], ids=[c[0] for c in GUARDS])
def test_size_guards_and_mesh_files_exit_2(argv, words, work, capsys):
    _run_refused(argv, words, work, capsys)


FILES = {  # case-file content (bytes) -> words of the refusal
    "empty": (b"", ["is empty", "diskxval case --case paper > mine.toml", 'base = "paper"']),
    "partial": (b"[disk]\nE = 2e9\n", ["misses", "disk.a", "names no base", 'base = "paper"']),
    "not-utf8": (b'base = "paper"\n[disk]\nE = 2e9 # \xe9\xff\n', ["not UTF-8", "offset"]),
    "not-toml": (b"[disk\na = 1", ["not valid TOML"]),
    "unknown-section": (b'base = "paper"\n[dsk]\na = 1\n', ["dsk: unknown section"]),
    "unknown-field-no-base": (b"[disk]\naa = 1\n", ["disk.aa: unknown field"]),
    "bad-base": (b'base = "nope"\n', ["base = 'nope'", "no such embedded case", "paper-fit"]),
    "base-number": (b"base = 3\n", ["base = 3", "embedded case name"]),
    "check-typo": (b'base = "paper"\n[checks]\nunpaird = 1\n', ["checks.unpaird", "did you mean 'unpaired'"]),
    "name-path": (b'base = "paper"\nname = "../../etc"\n', ["name = '../../etc'"]),
    "includes-disk-missing": (
        b'base = "paper"\n', None),  # placeholder replaced below (needs a complete file minus one field)
    "value-in-file": (b'base = "paper"\n[joint]\nfoot = 0.06\n', ["joint.foot = 0.06"]),
}


def _without_includes_disk():
    from diskxval.case import load_case
    text = load_case("paper").to_toml()
    return "\n".join(ln for ln in text.splitlines() if not ln.startswith("includes_disk")).encode()


@pytest.mark.parametrize("name", sorted(FILES))
def test_bad_case_files_exit_2(name, work, capsys):
    content, words = FILES[name]
    if name == "includes-disk-missing":  # a complete file that forgets includes_disk: never a silent default
        content, words = _without_includes_disk(), ["rotor.includes_disk", "names no base"]
    path = work / f"{name}.toml"
    path.write_bytes(content)
    _run_refused(["case", "--case", str(path)], words, work, capsys)


def test_base_cycle_exit_2(work, capsys):
    (work / "a.toml").write_text('base = "b.toml"\n')
    (work / "b.toml").write_text('base = "a.toml"\n')
    _run_refused(["case", "--case", "a.toml"], ["base cycle"], work, capsys)


def test_case_path_is_a_folder_or_missing(work, capsys):
    (work / "folder").mkdir()
    _run_refused(["case", "--case", "folder"], ["is a folder"], work, capsys)
    _run_refused(["case", "--case", "missing.toml"], ["missing.toml", "no such file", "paper"], work, capsys)


@pytest.mark.parametrize("command", ["validate", "campbell", "converge", "shapes"])
def test_out_that_is_a_file_is_refused_before_any_work(command, work, capsys):
    line = _run_refused([command, "--out", "keep.txt"], ["--out", "keep.txt", "existing file"], work, capsys)
    assert (work / "keep.txt").read_text() == "the user's own file", line


@pytest.mark.parametrize("command", ["validate", "campbell", "converge", "shapes"])
@pytest.mark.parametrize("where, words", [
    (".", ["working folder"]), ("..", ["working folder"]), ("", ["folder path"]),
    ("keep.txt/sub", ["keep.txt", "is a file"]),
])
def test_unusable_out_is_refused(command, where, words, work, capsys):
    _run_refused([command, "--out", where], ["--out", *words], work, capsys)


@pytest.mark.parametrize("vtu, words", [
    ("sub", ["is a folder"]), ("shapes.txt", ["ending in .vtu"]), ("keep.txt/m.vtu", ["is a file"]), ("", [".vtu"]),
])
def test_unusable_vtu_is_refused_before_the_solve(vtu, words, work, capsys):
    (work / "sub").mkdir()
    _run_refused(["modes", "--model", "fem", "--vtu", vtu], ["--vtu", *words], work, capsys)


def test_existing_vtu_of_an_earlier_run_is_rewritten(work, capsys):
    # the user's own earlier export is the file they asked to replace: refusing it was a bug
    args = ["modes", "--model", "fem", "--system", "disk", "--set", "fem.element=morley",
            "--set", "fem.mesh_size=4e-3", "--count", "1", "--quiet", "--vtu", "m.vtu"]
    assert main(args) == 0
    first = (work / "m.vtu").stat().st_size
    assert main(args) == 0
    assert (work / "m.vtu").stat().st_size == first > 0


def test_unwritable_out_is_refused(work, capsys):
    if os.geteuid() != 0:
        ro = work / "ro"
        ro.mkdir()
        ro.chmod(0o500)
        try:
            _run_refused(["campbell", "--out", "ro/out"], ["--out", "cannot write"], work, capsys)
        finally:
            ro.chmod(0o700)
        return
    # root (CI's container) ignores mode bits (CAP_DAC_OVERRIDE); procfs refuses new entries in /proc/sys to
    # every user, root included, so that is a folder root cannot write in
    if not os.path.isdir("/proc/sys") or os.access("/proc/sys", os.W_OK):
        pytest.skip("running as root without a /proc/sys that refuses root: no folder here is unwritable to root")
    _run_refused(["campbell", "--out", "/proc/sys/diskxval-out"], ["--out", "cannot write", "/proc/sys"], work,
                 capsys)


def test_bom_case_file_is_accepted(work, capsys):
    path = work / "bom.toml"
    path.write_bytes(b'\xef\xbb\xbfbase = "paper"\n[disk]\nE = 2.0e9\n')
    assert main(["case", "--case", str(path)]) == 0
    out = capsys.readouterr().out
    # the BOM is dropped, the base filled in, the field set by the file kept, the name from the file name
    assert "E = 2000000000.0" in out and 'name = "bom"' in out and "includes_disk = true" in out


def test_python_m_entry_point_returns_the_code():
    import subprocess
    proc = subprocess.run([sys.executable, "-m", "diskxval.workflows.cli", "modes", "--count", "0"], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1
