"""Measured data files: export -> import round trips (CSV exact, UFF to its E13.5 format) and bad input."""
import doctest
import importlib
import math

import numpy as np
import pytest

from diskxval.compare.models import build_model
from diskxval import load_case
from diskxval.errors import CaseError
from diskxval.measured.csvio import read_csv, write_csv
from diskxval.measured.planning import canonical_pairs, default_points, model_data
from diskxval.measured.source import load_test
from diskxval.measured.uff import quantise, read_uff, write_uff

#: a coarse reduced model: the round trip does not depend on how converged the shapes are
COARSE = ["reduced.diameters=3", "reduced.radial=3", "reduced.plate_modes=12"]


@pytest.fixture(scope="module")
def case():
    return load_case("paper", COARSE)


@pytest.fixture(scope="module", params=[0.0, 6000.0], ids=["rest", "6000rpm"])
def modes(request, case):
    # at rest the shapes are real (UFF analysis type 2), spinning they are complex travelling waves (type 3)
    return build_model(case, "full", "reduced").solve(request.param).select(np.arange(12))


@pytest.mark.parametrize("module", ["diskxval.measured.units", "diskxval.measured.data", "diskxval.measured.uff", "diskxval.measured.csvio",
                                    "diskxval.measured.geometry", "diskxval.measured.planning", "diskxval.measured.grid", "diskxval.measured",
                                    "diskxval.measured.source", "diskxval.measured.correlation", "diskxval.workflows.export",
                                    "diskxval.workflows.correlate"])
def test_doctests(module):
    # the docstring Examples are the API's documentation: each runs and shows what it says
    res = doctest.testmod(importlib.import_module(module), optionflags=doctest.ELLIPSIS)
    assert res.failed == 0 and res.attempted > 0


@pytest.mark.parametrize("units", ["m", "mm", "in"])
def test_csv_round_trip_gives_the_model_modes_on_the_points(tmp_path, case, modes, units):
    ids, xyz = default_points(case, "full")
    data, dropped = model_data(modes, case, ids, xyz)
    assert dropped == [] and data.ndof == 36
    path = write_csv(tmp_path / "t.csv", data, units=units)
    test = load_test(path, case, "full")
    # CSV keeps every float's repr; the only loss is the unit factor (x * f / f): 1e-12 is ~1e4 ulps of margin
    # the model evaluated at the *imported* points, its repeated pairs in the export's basis (canonical_pairs)
    pred = canonical_pairs(test.grid.predict(modes), modes.frequency_hz)
    scale = np.abs(pred).max(axis=0)
    assert np.abs(test.modes.vectors - pred).max(axis=0).max() <= 1e-12 * scale.max()
    assert np.allclose(test.modes.frequency_hz, modes.frequency_hz, rtol=1e-12, atol=0)
    assert np.allclose(test.modes.damping_ratio, modes.damping_ratio, rtol=1e-12, atol=1e-15)
    assert np.allclose(test.points.xyz, xyz, rtol=0, atol=1e-12 * 0.074)


@pytest.mark.parametrize("units", ["m", "mm", "in"])
def test_uff_round_trip(tmp_path, case, modes, units):
    ids, xyz = default_points(case, "full")
    q = quantise(xyz, units)
    data, _ = model_data(modes, case, ids, q)
    path = write_uff(tmp_path / "t.uff", data, units=units)
    back = read_uff(path)
    assert back.info["units"] == units and back.info["complex"] == (modes.speed_rpm > 0)
    # dataset 15 stores coordinates as E13.5; the export evaluates the model at exactly those values,
    # so the imported points are the exported ones to round-off (1e-12 of the plate size)
    assert np.abs(back.coords - q).max() <= 1e-12 * 0.074
    # dataset 55 stores shapes as E13.5: six significant digits, each value within 5e-6 of itself
    # (half a unit in the sixth digit), plus one unit-conversion round-off
    ref = data.shapes
    got = back.shapes
    assert np.all(np.abs(got - ref) <= 5.0001e-6 * np.maximum(np.abs(ref.real), np.abs(ref.imag)) * 2 + 1e-300)
    assert np.allclose(back.frequency_hz, modes.frequency_hz, rtol=5.0001e-6, atol=0)
    # and the model at the imported points is what was exported, to 1e-12 (the points did not move)
    test = load_test(path, case, "full")
    pred = canonical_pairs(test.grid.predict(modes), modes.frequency_hz)   # repeated pairs in the export's basis
    assert np.abs(pred - ref).max() <= 1e-12 * np.abs(ref).max()
    # a second export of the imported data is the same file, byte for byte (E13.5 is a fixed point)
    again = write_uff(tmp_path / "again.uff", back, units=units)
    assert again.read_bytes() == path.read_bytes()


def test_test_observer_reads_the_measured_values(tmp_path, case, modes):
    ids, xyz = default_points(case, "full")
    data, _ = model_data(modes, case, ids, xyz)
    test = load_test(write_csv(tmp_path / "t.csv", data), case, "full")
    g = test.grid
    k = np.flatnonzero(g.part == "disk")
    # the Modes protocol on the test points returns exactly the test's own readings (a selection, no arithmetic)
    assert np.array_equal(test.modes.disk_w(g.r[k], g.theta[k]), test.modes.vectors[k])
    with pytest.raises(ValueError, match="no transverse test DOF"):
        test.modes.disk_w([0.9 * case.disk.b], [0.123])


def _uff_blocks(tmp_path, name, blocks):
    path = tmp_path / name
    path.write_text("".join(f"{'-1':>6}\n{b}{'-1':>6}\n" for b in blocks))
    return path


NODES = f"{15:>6}\n" + "".join(f"{i:>10}{0:>10}{0:>10}{0:>10}{x:13.5E}{0.0:13.5E}{0.0:13.5E}\n"
                               for i, x in ((1, 0.07), (2, 0.072)))


def _mode55(nodes=(1, 2), value="  1.00000e-03"):
    head = "".join(f"{'NONE':<80}\n" for _ in range(5))
    rec = f"{1:>10}{2:>10}{2:>10}{8:>10}{2:>10}{3:>10}\n{2:>10}{4:>10}{1:>10}{1:>10}\n"
    rec += f"{400.0:13.5e}{0.0:13.5e}{0.01:13.5e}{0.0:13.5e}\n"
    body = "".join(f"{n:>10}\n{0.0:13.5e}{0.0:13.5e}{value}\n" for n in nodes)
    return f"{55:>6}\n" + head + rec + body


def _units164(code, length):
    return f"{164:>6}\n{code:>10}{'MM':>20}{1:>10}\n{length:25.16e}{length:25.16e}{1.0:25.16e}\n{0.0:25.16e}\n"


@pytest.mark.parametrize("blocks, words", [
    ([_mode55()], ["no node geometry", "15 or 2411"]),
    ([NODES, _mode55((1, 2, 7))], ["dataset 55", "nodes 7", "not in the geometry"]),
    ([_units164(5, 1.0), NODES, _mode55()], ["dataset 164", "length factor 1", "unknown units"]),
    ([_units164(12, 1.0), NODES, _mode55()], ["dataset 164", "code 12", "unknown"]),
    ([NODES, _mode55(value="          nan")], ["dataset 55", "NaN"]),
    ([NODES, f"{2412:>6}\n         1\n", _mode55()], ["dataset 2412", "not supported"]),
    ([NODES], ["no mode shapes", "dataset 55"]),
])
def test_bad_uff_names_file_dataset_and_problem(tmp_path, blocks, words):
    path = _uff_blocks(tmp_path, "bad.uff", blocks)
    with pytest.raises(CaseError) as exc:
        read_uff(path)
    msg = str(exc.value)
    assert "\n" not in msg and str(path) in msg
    for w in words:
        assert w in msg


def test_hand_written_uff_reads_in_si(tmp_path):
    path = _uff_blocks(tmp_path, "ok.uff", [_units164(5, 1000.0), NODES, _mode55()])
    d = read_uff(path)
    # 164 code 5 = mm: coordinates 0.07 mm -> 7e-5 m, shapes 1e-3 mm -> 1e-6 m (divide by the factor 1000)
    assert d.coords[:, 0].tolist() == pytest.approx([7e-5, 7.2e-5], rel=1e-12)
    assert d.shapes[:, 0].real.tolist() == pytest.approx([1e-6, 1e-6], rel=1e-12)
    assert d.frequency_hz[0] == 400.0 and d.damping[0] == 0.01 and d.dof_dir.tolist() == [[0, 0, 1]] * 2


HEADER = "point,x,y,z,direction,mode,frequency,damping,real,imag\n"


@pytest.mark.parametrize("text, words", [
    ("point,x,y,z,mode,frequency,damping,real\n1,0,0,0,1,400,0,1\n", ["missing columns", "direction", "imag"]),
    (HEADER + "1,0.07,0,0,+z,1,400,0.01,nan,0\n", ["line 2", "real", "NaN"]),
    (HEADER + "1,0.07,0,0,+q,1,400,0.01,1,0\n", ["line 2", "direction", "+q"]),
    (HEADER + "1,0.07,0,0,+z,1,400,0.01,1,0\n1,0.08,0,0,+z,2,500,0.01,1,0\n", ["line 3", "point 1", "coordinates"]),
    (HEADER + "1,0.07,0,0,+z,1,400,0.01,1,0\n2,0.072,0,0,+z,1,401,0.01,1,0\n", ["line 3", "mode 1", "frequency"]),
    ("# length_unit = furlong\n" + HEADER + "1,0.07,0,0,+z,1,400,0.01,1,0\n", ["furlong", "unknown length unit"]),
    (HEADER + "1,0.07,0,0,+z,1,-400,0.01,1,0\n", ["mode 1", "frequency"]),
    (HEADER + "1,0.07,0,0,+z,1,400,-0.01,1,0\n", ["mode 1", "damping"]),
])
def test_bad_csv_names_file_column_and_problem(tmp_path, text, words):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(CaseError) as exc:
        read_csv(path)
    msg = str(exc.value)
    assert "\n" not in msg and str(path) in msg
    for w in words:
        assert w in msg


def test_csv_errors_name_the_file_line_after_comment_and_blank_lines(tmp_path):
    # physical line numbers: 2 comment lines, the header (3), a row (4), a comment (5), a blank line (6), row 7
    text = ("# written by hand\n# length_unit = mm\n" + HEADER + "1,70,0,0,+z,1,400,0.01,1,0\n# more\n\n"
            + "2,72,0,0,+z,1,400,0.01,{},0\n")
    path = tmp_path / "c.csv"
    path.write_text(text.format("1"))
    assert read_csv(path).node_ids.tolist() == [1, 2]   # the comments and the blank line are no rows
    path.write_text(text.format("nan"))
    with pytest.raises(CaseError, match=r"c\.csv: line 7: column real = 'nan'"):
        read_csv(path)


@pytest.mark.parametrize("column, value", [("point", "3.7"), ("point", "1e300"), ("mode", "1.5")])
def test_a_non_integer_id_is_one_line_naming_the_line_and_the_value(tmp_path, column, value):
    # "3.7" used to become point 3 (int(float(...))): a silent merge with another point's row
    row = dict(point="1", x="0.07", y="0", z="0", direction="+z", mode="1", frequency="400", damping="0.01",
               real="1", imag="0")
    row[column] = value
    path = tmp_path / "ids.csv"
    path.write_text("# a comment first\n" + HEADER + "3,0.08,0,0,+z,1,400,0.01,1,0\n" + ",".join(row.values()) + "\n")
    with pytest.raises(CaseError) as exc:
        read_csv(path)
    assert str(exc.value) == f"{path}: line 4: column {column} = {value!r}: expected an integer id"
    path.write_text(HEADER + "3.0,0.08,0,0,+z,2.0,400,0.01,1,0\n")  # an integral value written as a float is fine
    assert read_csv(path).node_ids.tolist() == [3] and read_csv(path).mode_ids.tolist() == [2]


@pytest.mark.parametrize("values", [[1e-3, -5e-4], [1e-3 + 2e-4j, -5e-4 - 1e-4j]], ids=["real", "complex"])
@pytest.mark.xfail(strict=True, reason="pyuff 2.5 reads a scalar dataset 55 (one value per node) as every 6th "
                   "value (real) or refuses it (complex), so measured/uff.py parses those blocks itself "
                   "(_scalar55). If this XPASSes, pyuff got it right: drop the workaround and this canary.")
def test_canary_pyuff_reads_a_scalar_dataset_55_itself(tmp_path, values):
    import pyuff
    path = _uff_blocks(tmp_path, "canary.uff", [NODES, _scalar55(values)])
    s = pyuff.UFF(str(path)).read_sets(1)
    # E13.5 holds these values exactly (5 significant digits); what the workaround returns for the same file
    assert np.asarray(s["node_nums"]).tolist() == [1, 2]
    assert np.asarray(s["r1"]).tolist() == pytest.approx(values, rel=1e-12)


def test_damping_and_complex_eigenvalue_survive(tmp_path, case, modes):
    # a damped test: the eigenvalue is rebuilt from (damped frequency, ratio) and gives both back
    ids, xyz = default_points(case, "full")
    data, _ = model_data(modes, case, ids, xyz)
    object.__setattr__(data, "damping", np.linspace(0.005, 0.05, data.nmodes))
    test = load_test(write_csv(tmp_path / "d.csv", data), case, "full")
    assert np.allclose(test.modes.damping_ratio, data.damping, rtol=1e-12)
    assert np.allclose(test.modes.frequency_hz, data.frequency_hz, rtol=1e-12)
    lam = test.modes.eigenvalues
    assert np.allclose(-lam.real / np.abs(lam), data.damping, rtol=1e-12)
    assert math.isclose(float(np.abs(lam[0])), 2 * np.pi * data.frequency_hz[0] / np.sqrt(1 - 0.005**2), rel_tol=1e-12)


def test_nodes_from_dataset_2411(tmp_path):
    import pyuff
    path = tmp_path / "n2411.uff"
    uff = pyuff.UFF(str(path))
    uff.write_sets([{"type": 2411, "node_nums": [1, 2], "def_cs": [0, 0], "disp_cs": [0, 0], "color": [0, 0],
                     "x": [0.07, 0.0712345678901234], "y": [0.01, 0.02], "z": [0.0, 0.0]}], mode="overwrite")
    path.write_text(path.read_text() + "".join(f"{'-1':>6}\n{b}{'-1':>6}\n" for b in [_mode55()]))
    d = read_uff(path)
    # 2411 stores coordinates as D25.16: the 16-digit value comes back to round-off
    assert d.coords[1, 0] == pytest.approx(0.0712345678901234, rel=1e-15)
    assert d.ndof == 2 and d.frequency_hz.tolist() == [400.0]


def test_round_off_damping_is_accepted(tmp_path):
    # an FE eigenvalue at speed can carry Re(lambda) ~ +1e-13: a ratio of -1e-15 is round-off, not a growing mode
    path = tmp_path / "r.csv"
    path.write_text(HEADER + "1,0.07,0,0,+z,1,400,-1e-15,1,0\n")
    assert read_csv(path).damping[0] == -1e-15


def _scalar55(values, analysis=2, record8=(400.0, 0.0, 0.01, 0.0), data_ch=1):
    """A dataset 55 with one value per node (data characteristic 1): real values, or complex (data type 5)."""
    cplx = any(isinstance(v, complex) for v in values)
    head = "".join(f"{'NONE':<80}\n" for _ in range(5))
    rec = f"{1:>10}{analysis:>10}{data_ch:>10}{8:>10}{5 if cplx else 2:>10}{1:>10}\n"
    rec += f"{2:>10}{len(record8):>10}{1:>10}{1:>10}\n" + "".join(f"{v:13.5e}" for v in record8) + "\n"
    body = "".join(f"{n:>10}\n" + (f"{v.real:13.5e}{v.imag:13.5e}" if cplx else f"{v:13.5e}") + "\n"
                   for n, v in zip((1, 2), values))
    return f"{55:>6}\n" + head + rec + body


def test_scalar_dataset_55_is_the_displacement_along_the_direction(tmp_path):
    path = _uff_blocks(tmp_path, "scalar.uff", [_units164(5, 1000.0), NODES, _scalar55([1e-3, -5e-4])])
    d = read_uff(path)
    # no direction: +z; the values are mm in the file (164 code 5), so 1e-3 mm = 1e-6 m, exactly as written
    assert d.dof_dir.tolist() == [[0, 0, 1]] * 2 and d.dof_node.tolist() == [0, 1]
    assert d.shapes[:, 0].real.tolist() == pytest.approx([1e-6, -5e-7], rel=1e-12)
    assert d.frequency_hz.tolist() == [400.0] and d.damping.tolist() == [0.01]
    # the same file read as a 3-DOF vector (0, 0, v) gives the same test (pyuff alone reads every 6th value)
    vec = _uff_blocks(tmp_path, "vector.uff", [_units164(5, 1000.0), NODES,
                                               _mode55(value="  1.00000e-03")])
    assert read_uff(vec).shapes[0, 0] == d.shapes[0, 0]
    # with a measurement direction the scalar is the response along it (a sensor pointing down reads +v)
    down = read_uff(path, direction=[0.0, 0.0, -1.0])
    assert down.dof_dir.tolist() == [[0, 0, -1]] * 2
    assert down.shapes[:, 0].real.tolist() == pytest.approx([1e-6, -5e-7], rel=1e-12)


def test_complex_scalar_dataset_55(tmp_path):
    lam = complex(-25.0, 2513.0)
    path = _uff_blocks(tmp_path, "c.uff", [NODES, _scalar55([1e-3 + 2e-4j, -5e-4 - 1e-4j], analysis=3,
                                                             record8=(lam.real, lam.imag, 0, 0, 0, 0))])
    d = read_uff(path)
    # real and imaginary parts as written (E13.5 holds these exactly); f = Im(lambda)/2pi, zeta = -Re/|lambda|
    assert d.shapes[:, 0].tolist() == pytest.approx([1e-3 + 2e-4j, -5e-4 - 1e-4j], rel=1e-12)
    assert d.frequency_hz[0] == pytest.approx(2513.0 / (2 * np.pi), rel=1e-14)
    assert d.damping[0] == pytest.approx(25.0 / abs(lam), rel=1e-14) and d.info["complex"]


@pytest.mark.parametrize("block, words", [
    (_scalar55([1e-3, 1e-3], data_ch=2), ["dataset 55", "data characteristic 2 with 1 values per node"]),
    (_scalar55([1e-3, 1e-3], record8=()), ["dataset 55", "record 8 holds 0 values"]),
    (_scalar55([1e-3, 1e-3]).replace("  1.00000e-03\n", "  1.0000x-03\n", 1), ["dataset 55", "scalar records"]),
])
def test_bad_scalar_dataset_55(tmp_path, block, words):
    path = _uff_blocks(tmp_path, "bad.uff", [NODES, block])
    with pytest.raises(CaseError) as exc:
        read_uff(path)
    assert str(path) in str(exc.value) and all(w in str(exc.value) for w in words)
