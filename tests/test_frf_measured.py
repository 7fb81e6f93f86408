"""Measured FRFs (issue 24, part 4): a synthetic hammer test identified back into the model's modes, correlated and
overlaid; the FRF CSV; export --frf; bad input exits 2 with one line and writes nothing.

The synthetic hammer test: the reduced model's receptances of the paper's baseplate (system base, at rest, 1 % modal
damping on every mode, the modal route: exactly ``sum phi phi^T / (w_r^2 - w^2 + 2 i zeta w_r w)``) at 12 points of a
4 x 3 grid off the plate's nodal lines, the force at one of them (the driving point), 2 Hz lines from 0 to 3598 Hz,
written as UFF 58 by ``write_frf_uff``; the band 600-3400 Hz holds the model's five lowest modes (970.8-2883.4 Hz,
the next at 3833 Hz).
"""
import json

import numpy as np
import pytest

from diskxval import load_case
from diskxval.compare.frf import frf
from diskxval.compare.mac import mac_matrix
from diskxval.compare.models import build_model
from diskxval.errors import CaseError
from diskxval.measured.frf_csv import read_frf_csv, write_frf_csv
from diskxval.measured.frf_data import MeasuredFRF
from diskxval.measured.frf_ident import IdentSettings, identify
from diskxval.measured.frf_overlay import run_overlay
from diskxval.measured.frf_uff import read_frf_uff, station_frf, write_frf_uff
from diskxval.measured.source import load_test
from diskxval.receptance import Damping
from diskxval.workflows.cli import main

BAND = (600.0, 3400.0)
ZETA = 0.01
#: a coarse Morley FE (about 1 s for the plate): the command's run, not the FE's accuracy, is checked here
FE = ["--set", "fem.element=morley", "--set", "fem.mesh_size=4e-3"]


@pytest.fixture(scope="module")
def hammer(tmp_path_factory):
    case = load_case("paper")
    p = case.baseplate
    X, Y = np.meshgrid(np.array([0.13, 0.36, 0.59, 0.83]) * p.La, np.array([0.21, 0.46, 0.77]) * p.Lb)
    X, Y = X.ravel(), Y.ravel()
    points = [f"base:{x:.5f},{y:.5f}" for x, y in zip(X, Y)]
    f = np.arange(0.0, 3600.0, 2.0)
    H = frf(case, "base", "reduced", 0.0, [points[10]], points, f, Damping(zeta=ZETA), route="modal")
    folder = tmp_path_factory.mktemp("hammer")
    path = write_frf_uff(folder / "hammer.uff", H, origin=(case.joint.xi, case.joint.zeta))
    modes = build_model(case, "base", "reduced").solve(0.0)
    inband = np.flatnonzero((modes.frequency_hz > BAND[0]) & (modes.frequency_hz < BAND[1]))
    return {"case": case, "H": H, "path": path, "folder": folder, "f_model": modes.frequency_hz[inband],
            "phi_model": modes.base_w(X, Y)[:, inband]}


def _check_frequencies(f_id, f_model, tol):
    assert len(f_id) == len(f_model)
    err = np.max(np.abs(np.asarray(f_id) / f_model - 1))
    assert err < tol, f"largest relative frequency error {err:.3g} >= {tol:g}"


def _check_damping(zeta_id, tol):
    err = np.max(np.abs(np.asarray(zeta_id) - ZETA))
    assert err < tol, f"largest damping error {err:.3g} >= {tol:g}"


def _check_shapes(shapes, phi, floor=0.99):
    m = np.diag(mac_matrix(shapes, phi))
    assert m.min() >= floor, f"lowest MAC {m.min():.4f} < {floor}"


def _identified(hammer, path=None):
    test = load_test(path or hammer["path"], hammer["case"], "base", identification=IdentSettings(band_hz=BAND))
    return test, test.frf.identification


def test_round_trip_identifies_the_models_own_modes(hammer):
    # measured: frequencies within 2.0e-7, damping within 2.4e-7 of 0.01, MAC >= 0.99945 (the five modes), the
    # mass-normalised shapes' scale within 4 % (the driving point is measured). The FRFs are an exact rational
    # function of the modes, so what is left is the residual terms that stand for the modes outside the band (a
    # constant and a 1/w^2: they bend the fit near the band's ends) and the file's 12 digits. Tolerances: 1e-5 in
    # frequency (1/200 of the 2 Hz line spacing at 1 kHz: a pole one line off fails by 100x), 1e-5 in damping
    # (1e-3 of the ratio), MAC 0.99 (the issue's).
    test, ident = _identified(hammer)
    _check_frequencies(ident.frequency_hz, hammer["f_model"], 1e-5)
    _check_damping(ident.damping_ratio, 1e-5)
    _check_shapes(ident.shapes, hammer["phi_model"])
    assert ident.mass_normalised
    scale = np.abs(np.sum(ident.shapes * hammer["phi_model"].conj(), 0)) / np.sum(np.abs(hammer["phi_model"]) ** 2, 0)
    assert np.max(np.abs(scale - 1)) < 0.05
    # the test's Modes carry the damped frequencies, as a dataset 55 does
    assert np.allclose(test.modes.frequency_hz, hammer["f_model"] * np.sqrt(1 - ZETA**2), rtol=1e-5)
    assert [lab.text for lab in test.modes.labels][:2] == ["(1,1) baseplate", "(2,1) baseplate"]
    # the checks can fail: a pole one line (2 Hz) off, a damping 1 % off, two shapes swapped
    with pytest.raises(AssertionError):
        _check_frequencies(ident.frequency_hz + 2.0, hammer["f_model"], 1e-5)
    with pytest.raises(AssertionError):
        _check_damping(ident.damping_ratio * 1.01, 1e-5)
    with pytest.raises(AssertionError):
        _check_shapes(ident.shapes[:, [1, 0, 2, 3, 4]], hammer["phi_model"])


def test_noisy_hammer_test_still_identifies(hammer):
    # complex white noise of 2 % of each FRF's RMS (fixed seed): measured frequencies within 1.2e-4, damping within
    # 3.3e-4 of 0.01, MAC >= 0.9994; the tolerances 1e-3, 2e-3 (a fifth of the ratio) and 0.99
    H = hammer["H"]
    rng = np.random.default_rng(24)
    rms = np.sqrt(np.mean(np.abs(H.values) ** 2, axis=-1, keepdims=True))
    noisy = H.values + 0.02 * rms * (rng.standard_normal(H.shape) + 1j * rng.standard_normal(H.shape)) / np.sqrt(2)
    case = hammer["case"]
    path = write_frf_uff(hammer["folder"] / "noisy.uff", H.copy(data=noisy), origin=(case.joint.xi, case.joint.zeta))
    _, ident = _identified(hammer, path)
    _check_frequencies(ident.frequency_hz, hammer["f_model"], 1e-3)
    _check_damping(ident.damping_ratio, 2e-3)
    _check_shapes(ident.shapes, hammer["phi_model"])
    assert ident.synthesis_frac().min() > 0.99


def test_overlay_of_the_noiseless_test_with_its_own_model(hammer):
    # the model that made the test, at the identified damping: FRAC = 1 to the file's digits (>= 0.99 asked); the
    # FRAC notices a wrong damping (3 % instead of 1 %: peaks a third as high): it is not 1 whatever the model
    test, ident = _identified(hammer)
    case = hammer["case"]
    ok = run_overlay(case, test, {"reduced": Damping(zeta=float(np.median(ident.damping_ratio)))})
    d = ok.to_dict()["models"]["reduced"]
    assert d["frac_min"] >= 0.99 and d["csac_min"] >= 0.99 and len(d["frac"]) == 12
    wrong = run_overlay(case, test, {"reduced": Damping(zeta=0.03)}).to_dict()["models"]["reduced"]
    assert wrong["frac_min"] < 0.99


def test_correlate_command_identifies_and_pairs_the_modes(hammer, tmp_path, capsys):
    out = tmp_path / "cor"
    rc = main(["correlate", "--test", str(hammer["path"]), "--system", "base", "--band", "600:3400", *FE,
               "--out", str(out), "--quiet", "--json"])
    d = json.loads(capsys.readouterr().out)
    assert rc == 0
    pairs = d["reduced"]["pairs"]
    assert len(pairs) == 5 and d["reduced"]["unpaired"] == [] and min(p["mac"] for p in pairs) >= 0.99
    assert [p["test_index"] for p in pairs] == [p["model_index"] for p in pairs] == list(range(5))
    assert max(abs(p["error_pct"]) for p in pairs) < 0.01     # the damped vs undamped frequency: zeta^2/2 = 5e-5
    assert len(d["fem"]["pairs"]) == 5 and min(p["mac"] for p in d["fem"]["pairs"]) >= 0.99
    ident = d["test"]["identification"]
    assert ident["band_hz"][0] == 600.0 and len(ident["modes"]) == 5 and ident["driving_point"] == "11:3"
    assert d["frf_overlay"]["models"]["reduced"]["frac_min"] >= 0.99
    files = sorted(p.name for p in out.iterdir() if not p.name.startswith("."))
    assert {"stability.png", "frf_overlay.png", "frf_overlay.csv", "mac_reduced.png", "correlate.md"} <= set(files)
    md = (out / "correlate.md").read_text()
    assert "![stability diagram](stability.png)" in md and "FRAC reduced" in md


def test_frf_csv_reads_as_the_uff(hammer, tmp_path):
    # the same FRFs as CSV (mm, every digit) give the same modes as the UFF (E20.11: 12 digits), both as close to the
    # model's as the round trip's tolerances ask
    case, H = hammer["case"], hammer["H"]
    measured = station_frf(H, (case.joint.xi, case.joint.zeta))
    path = write_frf_csv(tmp_path / "hammer.csv", measured, units="mm", comment="synthetic")
    back = read_frf_csv(path)
    assert np.allclose(back.H, measured.H, rtol=1e-12) and np.allclose(back.coords, measured.coords, rtol=1e-12)
    _, a = _identified(hammer, path)
    _, b = _identified(hammer)
    for ident in (a, b):
        _check_frequencies(ident.frequency_hz, hammer["f_model"], 1e-5)
        _check_damping(ident.damping_ratio, 1e-5)
    assert np.allclose(a.frequency_hz, b.frequency_hz, rtol=1e-6, atol=0)


def test_export_frf_writes_the_models_frfs(tmp_path, capsys):
    out = tmp_path / "e.uff"
    rc = main(["export", "--frf", "--model", "reduced", "--system", "full", "--input", "base:0.06,0.045", "--output",
               "disk:0.0207,0.3", "--output", "hub:x", "--freqs", "0:1000:501", "--damping", "modal:0.02",
               "--out", str(out), "--quiet", "--json"])
    res = json.loads(capsys.readouterr().out)
    assert rc == 0 and res["lines"] == 501 and res["outputs"] == ["disk:0.0207,0.3,z", "hub:x"]
    case = load_case("paper")
    H = frf(case, "full", "reduced", 0.0, ["base:0.06,0.045"], ["disk:0.0207,0.3", "hub:x"], np.linspace(0, 1000, 501),
            Damping(zeta=0.02))
    back = read_frf_uff(out)
    assert np.max(np.abs(back.values[:, 0, 1:] - H.values[:, 0, 1:]) / np.abs(H.values[:, 0, 1:])) < 1e-10
    # the disk and hub nodes sit at the disk's height: read as a test they land on the disk and the hub
    test = load_test(out, case, "full", identification=IdentSettings(band_hz=(300, 980), max_order=20))
    assert sorted(test.grid.part.tolist()) == ["disk", "spindle"]


def _first58(lines) -> int:
    """Line index of the first dataset 58's number (the line after its opening ``-1``)."""
    return next(k for k in range(1, len(lines)) if lines[k].strip() == "58" and lines[k - 1].strip() == "-1")


def _bad_files(hammer, tmp):
    lines = hammer["path"].read_text().split("\n")
    k = _first58(lines)                       # then id1-id5, record 6 (function, DOFs), 7 (points), 8, 9 (ordinate)

    def edited(row, text):
        out = list(lines)
        out[k + row] = text + out[k + row][len(text):]
        return "\n".join(out)
    yield "lengths", edited(7, f"{6:10d}{1799:10d}"), "num_pts = 1799"
    yield "function type", edited(6, f"{1:5d}"), "function type 1"
    yield "ordinate type", edited(9, f"{2:10d}"), "ordinate spec data type 2"
    other = write_frf_uff(tmp / "other.uff", hammer["H"].isel(frequency=slice(0, 900))).read_text().split("\n")
    j = _first58(other)
    stop = next(i for i in range(j + 1, len(other)) if other[i].strip() == "-1")
    yield "frequency lines", "\n".join(lines[:-1] + other[j - 1:stop + 1]) + "\n", "different frequency lines"
    yield "no 58 and no 55", "\n".join(lines[:k - 1]) + "\n", "no mode shapes (dataset 55) and no FRFs (dataset 58)"
    yield "no stable poles", "\n".join(lines), "no stable poles"


@pytest.mark.parametrize("kind", ["lengths", "function type", "ordinate type", "frequency lines", "no 58 and no 55",
                                  "no stable poles"])
def test_bad_frf_input_exits_2_with_one_line_and_writes_nothing(hammer, tmp_path, capsys, kind):
    _, text, words = next(b for b in _bad_files(hammer, tmp_path) if b[0] == kind)
    path = tmp_path / "bad.uff"
    path.write_text(text)
    out = tmp_path / "out"
    extra = ["--band", "3000:3300", "--max-order", "8"] if kind == "no stable poles" else []  # a band without a mode
    rc = main(["correlate", "--test", str(path), "--system", "base", *extra, "--out", str(out), "--quiet"])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1 and str(path) in err and words in err, err
    assert not out.exists()


@pytest.mark.parametrize("args, words", [
    (["--band", "100:50"], ["--band", "0 < LO < HI"]),
    (["--band", "10:9000"], ["--band", "2 to 3598 Hz"]),
    (["--max-order", "1000"], ["--max-order", "<= 200"]),
    (["--overlay-damping", "modal:2"], ["--overlay-damping", "0 <= zeta < 1"]),
])
def test_bad_identification_options_exit_2(hammer, tmp_path, capsys, args, words):
    out = tmp_path / "out"
    rc = main(["correlate", "--test", str(hammer["path"]), "--system", "base", *args, "--out", str(out), "--quiet"])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1 and all(w in err for w in words), err
    assert not out.exists()


@pytest.mark.wheel
def test_identification_of_an_analytic_three_mode_test_via_csv(tmp_path):
    # no model, no test data: three modes (120, 190, 260 Hz; 1, 2, 1.5 %) at four points, force at a point that is
    # not measured (shapes then known to a common factor), through the FRF CSV; frequencies to 1e-6, damping to 1e-5
    f = np.arange(0.0, 400.0, 0.25)
    s = 2j * np.pi * f
    phi = np.array([[1.0, 0.4, 0.3], [0.7, -0.8, 0.5], [0.2, -0.3, -1.0], [-0.5, 0.9, 0.6]])
    fr, zr = np.array([120.0, 190.0, 260.0]), np.array([0.01, 0.02, 0.015])
    ref = np.array([0.6, 0.5, -0.4])                              # the force point's shape values
    wr = 2 * np.pi * fr
    H = sum(np.outer(phi[:, r] * ref[r], 1 / (s**2 + 2 * zr[r] * wr[r] * s + wr[r] ** 2)) for r in range(3))
    coords = np.array([[0.01 * k, 0.0, 0.0] for k in range(5)])
    frf_in = MeasuredFRF("analytic", f, H, np.arange(1, 6), coords, np.arange(4), np.tile([0.0, 0, 1], (4, 1)),
                         np.full(4, 3), 4, np.array([0.0, 0, 1]), 3)
    path = write_frf_csv(tmp_path / "a.csv", frf_in, units="mm")
    ident = identify(read_frf_csv(path), IdentSettings(band_hz=(60.0, 390.0), max_order=16))
    assert np.allclose(ident.frequency_hz, fr, rtol=1e-6) and np.allclose(ident.damping_ratio, zr, atol=1e-5)
    assert not ident.mass_normalised and np.diag(mac_matrix(ident.shapes, phi)).min() > 0.9999
    with pytest.raises(CaseError, match="no stable poles"):
        identify(read_frf_csv(path), IdentSettings(band_hz=(300.0, 390.0), max_order=8))
