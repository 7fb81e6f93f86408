"""diskxval correlate: the synthetic test recovers its pairs, units do not matter, bad input exits 2."""
import json

import numpy as np
import pytest

from diskxval.compare.models import build_model
from diskxval import load_case
from diskxval.measured import SYNTHETIC
from diskxval.measured.correlation import correlate
from diskxval.measured.csvio import write_csv
from diskxval.measured.examples.make_synthetic import LEFT_OUT, N_MODES
from diskxval.measured.source import load_test
from diskxval.measured.uff import read_uff, write_uff
from diskxval.workflows.cli import main

#: Morley 2 mm (~2 s instead of Argyris' ~7 s): pairs the synthetic test with MAC >= 0.99; a 4 mm Morley
#: mesh distorts the (0,4) and plate shapes enough (MAC 0.85) to blur what these tests check
FE = ["--set", "fem.element=morley", "--set", "fem.mesh_size=2e-3"]



@pytest.fixture(scope="module")
def result(tmp_path_factory):
    out = tmp_path_factory.mktemp("cor") / "correlate"
    import io
    from contextlib import redirect_stdout, redirect_stderr
    buf, err = io.StringIO(), io.StringIO()
    with redirect_stdout(buf), redirect_stderr(err):
        rc = main(["correlate", "--test", str(SYNTHETIC), "--system", "full", *FE, "--out", str(out),
                   "--quiet", "--json"])
    return rc, json.loads(buf.getvalue()), out


@pytest.fixture(scope="module")
def nominal_labels():
    case = load_case("paper")
    return [lab.text for lab in build_model(case, "full", "reduced").solve(0.0).labels[:N_MODES]]


def test_json_interface(result):
    rc, d, out = result
    assert rc == 0
    for model in ("reduced", "fem"):
        assert {"pairs", "unpaired"} <= set(d[model])
        for p in d[model]["pairs"]:
            assert {"test_hz", "model_hz", "error_pct", "mac"} <= set(p)
            # error_pct is the model judged against the test, in per cent
            assert p["error_pct"] == pytest.approx(100 * (p["model_hz"] - p["test_hz"]) / p["test_hz"], rel=1e-12)
    assert 0 <= d["automac_max_offdiag"] < 1
    files = sorted(p.name for p in out.iterdir() if not p.name.startswith("."))
    assert files == ["automac_test.png", "correlate.json", "correlate.md", "correlate.txt", "mac_fem.png",
                     "mac_reduced.png"]
    assert json.loads((out / "correlate.json").read_text()) == d


@pytest.mark.parametrize("model", ["reduced", "fem"])
def test_synthetic_pairs_are_recovered_and_the_left_out_mode_is_unpaired(result, nominal_labels, model):
    _, d, _ = result
    m = d[model]
    ids = [p["test_mode_id"] for p in m["pairs"]]
    # every one of the 13 test modes is paired, each with a distinct model mode
    assert sorted(ids) == [k for k in range(1, N_MODES + 1) if k != LEFT_OUT]
    assert len({p["model_index"] for p in m["pairs"]}) == len(ids)
    # ... of the same kind as the FE mode it was made from (nominal labels, order unchanged by the perturbation)
    for p in m["pairs"]:
        assert p["model_label"] == nominal_labels[p["test_mode_id"] - 1]
    # the left-out mode (FE mode 6, the (1,0) axial) is the only unpaired mode in band, on the model side
    assert [(u["side"], u["index"]) for u in m["unpaired"]] == [("model", LEFT_OUT - 1)]
    # 3 % shape noise costs ~1e-3 of MAC and the perturbation a little more: 0.98 leaves margin
    assert min(p["mac"] for p in m["pairs"]) > 0.98


def test_disk_mode_errors_follow_the_perturbed_modulus(result):
    _, d, _ = result
    # the test's disk is 4 % stiffer: pure disk modes scale with sqrt(E), the model is 1.9 % low;
    # 0.5 % frequency noise (3 sigma 1.5 %) and foot/plate coupling keep each error within [-3.5, -0.4] %
    pairs = [p for p in d["reduced"]["pairs"] if p["model_label"].startswith(("(0,2)", "(0,3)", "(0,4)"))]
    assert len(pairs) == 6
    for p in pairs:
        assert -3.5 < p["error_pct"] < -0.4


def test_mm_and_inch_files_give_the_same_correlation(tmp_path):
    case = load_case("paper")
    reduced = build_model(case, "full", "reduced").solve(0.0)
    data = read_uff(SYNTHETIC)
    geom = SYNTHETIC.with_suffix(".toml").read_text()
    results = {}
    for name, writer, units in (("mm.uff", write_uff, "mm"), ("in.uff", write_uff, "in"),
                                ("mm.csv", write_csv, "mm"), ("in.csv", write_csv, "in")):
        path = writer(tmp_path / name, data, units=units)
        path.with_suffix(".toml").write_text(geom)
        results[name] = correlate(load_test(path, case, "full"), {"reduced": reduced}, case).to_dict()["reduced"]
    for a, b, tol in (("mm.uff", "in.uff", 2e-5), ("mm.csv", "in.csv", 1e-12), ("mm.uff", "mm.csv", 1e-12)):
        pa, pb = results[a]["pairs"], results[b]["pairs"]
        assert [(p["test_index"], p["model_index"]) for p in pa] == [(p["test_index"], p["model_index"]) for p in pb]
        # CSV keeps full precision: identical to round-off; two UFF files round to six digits in different
        # units, so shapes differ by up to 1e-5 relative and MACs and test frequencies by about as much
        assert np.allclose([p["mac"] for p in pa], [p["mac"] for p in pb], rtol=0, atol=tol)
        assert np.allclose([p["test_hz"] for p in pa], [p["test_hz"] for p in pb], rtol=tol)
        ua, ub = results[a]["unpaired"], results[b]["unpaired"]
        assert [(u["side"], u["index"], u["label"]) for u in ua] == [(u["side"], u["index"], u["label"]) for u in ub]
        # a MAC of ~1e-4 (the left-out mode against the nearest test mode) carries round-off of the readers' own
        assert np.allclose([u["best_mac"] for u in ua], [u["best_mac"] for u in ub], rtol=0, atol=tol)


def _bad_files(tmp):
    good = SYNTHETIC.read_text()
    nodes = good.index("    -1\n    15")
    end = good.index("    -1\n", good.index("    15", nodes) + 1) + 7
    yield "no geometry", tmp / "nogeo.uff", good[:nodes] + good[end:], "no node geometry"
    yield "units", tmp / "units.uff", good.replace("         5                  MM", "        17                  MM"), "units code 17"
    bad_node = good.replace("\n       912\n", "\n      9912\n", 1)
    yield "node ids", tmp / "ids.uff", bad_node, "not in the geometry"
    yield "NaN", tmp / "nan.csv", ("point,x,y,z,direction,mode,frequency,damping,real,imag\n"
                                   "1,0.07,0.01,0,+z,1,400,0.01,nan,0\n"), "NaN"
    yield "dataset", tmp / "ds.uff", good + "    -1\n    58\n    -1\n", "dataset 58"
    yield "columns", tmp / "cols.csv", "point,x,y,z,mode\n1,0,0,0,1\n", "missing columns"


@pytest.mark.parametrize("kind", ["no geometry", "units", "node ids", "NaN", "dataset", "columns"])
def test_bad_test_file_exits_2_with_one_line_and_writes_nothing(tmp_path, capsys, kind):
    name, path, text, words = next(b for b in _bad_files(tmp_path) if b[0] == kind)
    path.write_text(text)
    out = tmp_path / "out"
    rc = main(["correlate", "--test", str(path), "--system", "full", "--out", str(out), "--quiet"])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1 and str(path) in err and words in err
    assert not out.exists()


def test_out_that_is_a_file_is_refused_before_work(tmp_path, capsys):
    f = tmp_path / "taken"
    f.write_text("keep me")
    rc = main(["correlate", "--test", str(SYNTHETIC), "--system", "full", "--out", str(f), "--quiet"])
    assert rc == 2 and "--out" in capsys.readouterr().err and f.read_text() == "keep me"


def test_a_spinning_test_correlates_with_its_own_model_exactly(tmp_path):
    from diskxval.measured.planning import default_points, model_data
    case = load_case("paper", ["reduced.diameters=3", "reduced.radial=3", "reduced.plate_modes=12"])
    modes = build_model(case, "full", "reduced").solve(6000.0)
    ids, xyz = default_points(case, "full")
    data, _ = model_data(modes.select(np.arange(10)), case, ids, xyz)
    path = write_csv(tmp_path / "spin.csv", data)
    (tmp_path / "spin.toml").write_text("speed_rpm = 6000.0\n")
    test = load_test(path, case, "full")
    assert test.modes.speed_rpm == 6000.0 and np.abs(test.modes.vectors.imag).max() > 0   # travelling waves
    d = correlate(test, {"reduced": modes}, case).to_dict()["reduced"]
    # the model's own complex modes at the test points: every one pairs with itself, MAC 1 and no error
    # (to round-off; split forward/backward pairs are resolved by the complex shapes)
    assert [(p["test_index"], p["model_index"]) for p in d["pairs"]] == [(k, k) for k in range(10)]
    assert min(p["mac"] for p in d["pairs"]) > 1 - 1e-9 and max(abs(p["error_pct"]) for p in d["pairs"]) < 1e-9
    assert d["unpaired"] == []


def test_experiment_column_of_the_model_table():
    from diskxval.compare.run import compare_modes
    from diskxval.measured.correlation import fill_experiment
    case = load_case("paper")
    red = build_model(case, "full", "reduced").solve(0.0)
    cor = correlate(load_test(SYNTHETIC, case, "full"), {"reduced": red}, case)
    rows = compare_modes(red, red, case).rows(reference=False)
    n = fill_experiment(rows, cor)
    f_test = cor.test.modes.frequency_hz
    paired = {p.b_index: f_test[p.a_index] for p in cor.comparisons["reduced"].pairs}
    # each row of a paired reduced mode shows that test mode's measured frequency (the file's, also where the
    # pairing rotated a repeated test cluster: its combined vector has a weighted-mean frequency); the
    # left-out mode's row none
    assert n == len(paired) == N_MODES - 1
    for r in rows:
        assert r["experiment"] == paired.get(r["a_index"])
    assert next(r for r in rows if r["a_index"] == LEFT_OUT - 1)["experiment"] is None


def test_a_test_column_beside_the_published_experiment_column():
    from diskxval.compare.run import compare_modes
    from diskxval.measured.correlation import fill_experiment
    case = load_case("paper", ["reduced.radial=4", "reduced.plate_modes=16"])
    red = build_model(case, "full", "reduced").solve(0.0)
    cor = correlate(load_test(SYNTHETIC, case, "full"), {"reduced": red}, case)
    rows = compare_modes(red, red, case).rows()       # with the paper's values attached
    published = [(r["experiment"], r["ref_source"]) for r in rows]
    n = fill_experiment(rows, cor, column="test")
    # the paper's Experiment values and their source stay; the test goes into its own column, by MAC pair
    assert [(r["experiment"], r["ref_source"]) for r in rows] == published
    paired = {p.b_index: (cor.test.modes.frequency_hz[p.a_index], p.a_index) for p in cor.comparisons["reduced"].pairs}
    assert n == len(paired) == N_MODES - 1
    for r in rows:
        assert (r.get("test"), r.get("test_index")) == paired.get(r["a_index"], (None, None))


def test_report_table_headers_name_the_error_and_never_print_negative_zero():
    case = load_case("paper", ["reduced.radial=4", "reduced.plate_modes=16"])
    red = build_model(case, "full", "reduced").solve(0.0)
    cor = correlate(load_test(SYNTHETIC, case, "full"), {"reduced": red}, case)
    title, heads, cells = cor.cells(long_heads=True)
    assert "(reduced - test)/test [%]" in heads and "diff [%]" not in heads
    assert len(cells) == len(cor.rows()) and all(len(c) == len(heads) for c in cells)
    assert not any(c.startswith("-0.0") and c.strip("-0.") == "" for row in cells for c in row)
    assert cor.table("text").splitlines()[0] == title


def test_test_hz_is_the_measured_frequency(result):
    _, d, _ = result
    measured = {m["index"]: m["frequency_hz"] for m in d["test"]["modes"]}
    for model in ("reduced", "fem"):
        # the file's frequency of the paired test mode, exactly: the (0,3) pair and the 1007 Hz mode form one
        # test cluster (within cluster_tol), rotated onto the model's pair, whose mixed vectors have mean frequencies
        assert all(p["test_hz"] == measured[p["test_index"]] for p in d[model]["pairs"])
