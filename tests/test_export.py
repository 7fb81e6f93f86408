"""diskxval export and pre-test planning: files, points, effective-independence sensors, the example."""
import io
import json
from contextlib import redirect_stdout

import numpy as np
import pytest

from diskxval.compare.models import build_model
from diskxval import load_case, reduced
from diskxval.measured import SYNTHETIC
from diskxval.measured.planning import candidate_points, effective_independence, model_data
from diskxval.measured.source import load_test
from diskxval.workflows.cli import main

COARSE = ["--set", "reduced.diameters=3", "--set", "reduced.radial=3", "--set", "reduced.plate_modes=12"]


def run(*args):
    buf = io.StringIO()
    with redirect_stdout(buf):
        rc = main(["export", *args, *COARSE, "--quiet"])
    return rc, buf.getvalue()


def test_export_is_deterministic_and_reads_back(tmp_path):
    a, b = tmp_path / "a.uff", tmp_path / "b.uff"
    assert run("--model", "reduced", "--system", "full", "--format", "uff", "--out", str(a), "--units", "mm")[0] == 0
    assert run("--model", "reduced", "--system", "full", "--format", "uff", "--out", str(b), "--units", "mm")[0] == 0
    # exporting again over an earlier file replaces it (same bytes again)
    assert run("--model", "reduced", "--system", "full", "--format", "uff", "--out", str(b), "--units", "mm")[0] == 0
    # identical inputs give byte-identical files (dataset 151 carries fixed dates, not the clock)
    assert a.read_bytes() == b.read_bytes()
    case = load_case("paper", [s for s in COARSE if s != "--set"])
    test = load_test(a, case, "full")
    # the default point set: 24 disk + 12 plate points; fem.n_modes = "auto": every reduced mode in the band
    in_band = sum(f <= case.compare.band_hz for f in reduced.build(case, "full").solve().frequency_hz)
    assert test.grid.size == 36 and len(test.modes) == in_band >= 20


def test_points_file_with_directions(tmp_path):
    pts = tmp_path / "pts.csv"
    pts.write_text("# length_unit = mm\npoint,x,y,z,direction\n1,36.5,26.5,5,+z\n2,36.5,26.5,5,-z\n"
                   "3,60,40,0,+z\n4,300,300,0,+z\n5,60,40,0,0 0.6 0.8\n")
    out = tmp_path / "m.csv"
    rc, text = run("--model", "reduced", "--system", "full", "--format", "csv", "--out", str(out),
                   "--points", str(pts), "--modes", "4")
    assert rc == 0 and "4 points" in text       # point 4 is off the plate: left out with a warning
    case = load_case("paper", [s for s in COARSE if s != "--set"])
    test = load_test(out, case, "full")
    v = test.modes.vectors
    # the same disk point read along +z and -z: equal and opposite readings (to round-off)
    assert np.allclose(v[0], -v[1], rtol=1e-12, atol=0)
    # an oblique sensor on the plate reads the transverse motion times its z-component (Kirchhoff mid-plane:
    # no in-plane motion), so point 5 reads 0.8 of point 3 at the same place
    assert np.allclose(v[3], 0.8 * v[2], rtol=1e-12, atol=0)


def test_points_from_a_test_file(tmp_path):
    out = tmp_path / "at_test.csv"
    rc, text = run("--model", "reduced", "--system", "full", "--format", "csv", "--out", str(out),
                   "--points", str(SYNTHETIC), "--modes", "3")
    case = load_case("paper", [s for s in COARSE if s != "--set"])
    # the synthetic test's 36 nodes, placed on the case by its TOML: a pre-test export at the test's points
    assert rc == 0 and load_test(out, case, "full").grid.size == 36


def test_effective_independence_on_a_designed_set():
    phi = np.array([[1.0, 0], [0, 1], [0.01, 0], [0, 0.01], [0.7, 0.7]])
    # the weak rows carry no information; of the rest, the oblique row is what the two axes already give
    assert effective_independence(phi, 2).tolist() == [0, 1]


def test_sensor_choice_beats_random_sets():
    case = load_case("paper", [s for s in COARSE if s != "--set"])
    modes = build_model(case, "full", "reduced").solve(0.0).select(np.arange(8))
    ids, xyz = candidate_points(case, "full")
    data, _ = model_data(modes, case, ids, xyz)
    phi = data.shapes / np.linalg.norm(data.shapes, axis=0)
    keep = effective_independence(phi, 12)

    def logdet(rows):
        F = phi[rows].conj().T @ phi[rows]
        return np.linalg.slogdet(F)[1]
    rng = np.random.default_rng(0)
    rand = [logdet(rng.choice(len(phi), 12, replace=False)) for _ in range(200)]
    # effective independence maximises det(Phi^H Phi) greedily: better than every one of 200 random sets
    assert logdet(keep) > max(rand)


def test_sensors_option_reports_automac(tmp_path):
    out = tmp_path / "s.uff"
    buf = io.StringIO()
    with redirect_stdout(buf):
        rc = main(["export", "--model", "reduced", "--system", "full", "--format", "uff", "--out", str(out),
                   "--sensors", "16", "--modes", "8", "--json", "--quiet", *COARSE])
    res = json.loads(buf.getvalue())
    assert rc == 0 and len(res["sensors"]) == 16 and res["points"] == 16
    # 16 sensors for 8 modes: the AutoMAC must show them apart (off-diagonal < 0.9)
    assert 0 <= res["automac_max_offdiag"] < 0.9


@pytest.mark.parametrize("args, words", [
    (["--format", "uff", "--out", "x.csv"], ["--out", ".uff"]),
    (["--format", "csv", "--out", "OUTDIR"], ["--out", "folder"]),
    (["--format", "csv", "--out", "p.csv", "--points", "nope.csv"], ["--points", "no such file"]),
    (["--format", "csv", "--out", "p.csv", "--points", "BADPTS"], ["missing columns", "z"]),
    (["--format", "csv", "--out", "p.csv", "--sensors", "2"], ["sensors = 2"]),
])
def test_bad_export_input(tmp_path, capsys, monkeypatch, args, words):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "OUTDIR").mkdir()
    (tmp_path / "BADPTS").write_text("point,x,y\n1,0,0\n")
    rc = main(["export", "--model", "reduced", "--system", "full", *args, "--quiet", *COARSE])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1
    for w in words:
        assert w in err
    assert not (tmp_path / "p.csv").exists() and not (tmp_path / "x.csv").exists()


def test_committed_example_is_what_its_script_makes(tmp_path):
    from diskxval.measured.examples.make_synthetic import make
    path = make(tmp_path)
    # the script is deterministic (seeded noise, fixed dates): it re-makes the committed files byte for byte
    assert path.read_bytes() == SYNTHETIC.read_bytes()
    assert (tmp_path / "synthetic.toml").read_text() == SYNTHETIC.with_suffix(".toml").read_text()


def test_degenerate_pairs_are_exported_in_one_basis_whatever_the_solver_returns():
    from diskxval.measured.planning import canonical_pairs
    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 2 * np.pi, 24, endpoint=False)
    pair = np.c_[np.cos(2 * t), np.sin(2 * t)] * (1 + 0.1 * rng.standard_normal((24, 1)))
    single = rng.standard_normal((24, 1))
    ref = canonical_pairs(np.c_[single, pair], [400.0, 550.0, 550.0 * (1 + 3e-8)])
    for _ in range(5):
        a = rng.uniform(0, 2 * np.pi)
        Q = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]) @ np.diag([1.0, rng.choice([-1.0, 1.0])])
        got = canonical_pairs(np.c_[single, pair @ Q], [400.0, 550.0, 550.0 * (1 + 3e-8)])
        # any rotation or reflection of the pair gives the same readings to round-off (1e-14 of a unit reading)
        assert np.abs(got - ref).max() < 1e-14
    # a mode outside any group is untouched, and the group's readings span the same plane
    assert np.array_equal(ref[:, 0], single[:, 0])
    assert np.allclose(ref[:, 1:] @ np.linalg.lstsq(ref[:, 1:], pair, rcond=None)[0], pair, atol=1e-13)
    # distinct modes 2 % apart are never turned together
    far = canonical_pairs(pair, [550.0, 561.0])
    assert np.array_equal(far, pair)
