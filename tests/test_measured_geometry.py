"""Geometry: the TOML transform, the named-point fit, part mapping and the points on no part."""
import numpy as np
import pytest

from diskxval.compare.models import build_model
from diskxval import load_case
from diskxval.errors import CaseError
from diskxval.measured import SYNTHETIC
from diskxval.measured.csvio import write_csv
from diskxval.measured.geometry import fit_rigid, load_geometry, rotation_from_angles
from diskxval.measured.planning import default_points, model_data
from diskxval.measured.source import load_test
from diskxval.measured.uff import read_uff, write_uff


@pytest.fixture(scope="module")
def case():
    return load_case("paper")


def test_synthetic_toml_puts_the_points_back_on_the_case(case):
    test = load_test(SYNTHETIC, case, "full")
    ids, xyz = default_points(case, "full")
    row = {int(i): k for k, i in enumerate(test.points.node_ids)}
    got = test.points.xyz[[row[int(i)] for i in ids]]
    # the file is in mm in a frame rotated 90 deg about z with its origin at the foot; after the TOML's
    # transform the points are the default ones to the file's six digits (5e-6 of 14 mm ~ 1e-7 m)
    assert np.abs(got - xyz).max() < 2e-7
    assert test.unmapped == [] and test.off_system == [] and test.grid.size == 36
    parts = dict(zip(test.points.node_ids.tolist(), test.points.part.tolist()))
    assert {parts[i] for i in ids if i < 900} == {"disk"} and {parts[i] for i in ids if i >= 900} == {"base"}


def test_fit_from_named_points_equals_the_given_transform(tmp_path, case):
    # the same test frame, now located by four named landmarks (their test coordinates added as extra nodes)
    R = rotation_from_angles([0, 0, 90])
    t = np.array([case.joint.xi, case.joint.zeta, 0.0])
    marks = {"plate_corner_00": (0, 0, 0), "plate_corner_a0": (case.baseplate.La, 0, 0),
             "plate_corner_0b": (0, case.baseplate.Lb, 0), "hub": (case.joint.xi, case.joint.zeta, case.joint.l)}
    data = read_uff(SYNTHETIC)
    ids = list(range(1, 5))
    extra = (np.array(list(marks.values()), float) - t) @ R
    from diskxval.measured.data import MeasuredData
    d2 = MeasuredData("f", np.concatenate([data.node_ids, ids]), np.vstack([data.coords, extra]), data.dof_node,
                      data.dof_dir, data.shapes, data.frequency_hz, data.damping, data.mode_ids)
    path = write_uff(tmp_path / "fit.uff", d2, units="mm")      # dataset 15 keeps geometry-only nodes
    (tmp_path / "fit.toml").write_text("[fit]\ntolerance = 1e-6\npoints = {"
                                      + ", ".join(f'"{i}" = "{m}"' for i, m in zip(ids, marks)) + "}\n")
    fitted = load_test(path, case, "full")
    given = load_test(SYNTHETIC, case, "full")
    # the landmarks' test coordinates are stored to six digits (E13.5 in mm: <= 1.3e-7 m off), so the fit
    # is exact up to that: residual and moved points well below 1 micrometre
    assert fitted.fit_rms < 1e-6
    assert np.abs(fitted.grid.r - given.grid.r).max() < 1e-6 and np.abs(fitted.grid.x - given.grid.x).max() < 1e-6
    assert np.array_equal(fitted.grid.part, given.grid.part)


def test_fit_rigid_recovers_a_general_rotation():
    rng = np.random.default_rng(3)
    P = rng.normal(size=(6, 3))
    R0 = rotation_from_angles([17.0, -40.0, 123.0])
    R, t = fit_rigid(P, P @ R0.T + [0.1, -0.2, 0.3])
    # exact correspondences: the least-squares rotation is the true one to round-off
    assert np.abs(R - R0).max() < 1e-12 and np.abs(t - [0.1, -0.2, 0.3]).max() < 1e-12
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12)


def test_points_on_no_part_are_reported_and_dropped(tmp_path, case):
    modes = build_model(case, "full", "reduced").solve(0.0).select(np.arange(6))
    ids, xyz = default_points(case, "full")
    data, _ = model_data(modes, case, ids, xyz)
    from diskxval.measured.data import MeasuredData
    far = np.array([[0.2, 0.2, 0.0], [0.06, 0.04, 0.03]])      # off the plate; above the plate between planes
    d2 = MeasuredData("x", np.concatenate([data.node_ids, [77, 78]]), np.vstack([data.coords, far]),
                      np.concatenate([data.dof_node, [36, 37]]), np.vstack([data.dof_dir, [[0, 0, 1]] * 2]),
                      np.vstack([data.shapes, np.ones((2, data.nmodes))]), data.frequency_hz, data.damping)
    test = load_test(write_csv(tmp_path / "far.csv", d2), case, "full")
    assert test.unmapped == [77, 78] and test.grid.size == 36
    rotor = load_test(write_csv(tmp_path / "far.csv", d2), case, "rotor")
    # the rotor system (rigid baseplate) has no plate: the 12 plate points are on a part outside it
    assert rotor.off_system == [int(i) for i in ids if i >= 900] and rotor.grid.size == 24


@pytest.mark.parametrize("toml, words", [
    ("[transform]\nrotation = [[1, 0, 0], [0, 1, 0], [0, 0, 2]]\n", ["transform.rotation", "rotation matrix"]),
    ("[fit]\npoints = {\"101\" = \"foot\", \"102\" = \"hub\"}\n", [">= 3 points"]),
    ("[fit]\npoints = {\"101\" = \"moon\", \"102\" = \"hub\", \"103\" = \"foot\"}\n", ["moon", "unknown landmark"]),
    ("colour = 3\n", ["unknown keys", "colour"]),
    ("direction = \"+w\"\n", ["direction", "+w"]),
])
def test_bad_geometry_toml(tmp_path, toml, words):
    p = tmp_path / "g.toml"
    p.write_text(toml)
    with pytest.raises(CaseError) as exc:
        load_geometry(p)
    for w in words:
        assert w in str(exc.value)


def test_fit_refuses_collinear_and_inconsistent_points(tmp_path, case):
    data = read_uff(SYNTHETIC)
    path = write_uff(tmp_path / "s.uff", data, units="mm")
    # 101 and 107 face each other across the centre and 201 lies on the same ray as 101: a line
    for pts, word in (('"101" = "foot", "107" = "hub", "201" = "plate_corner_00"', "collinear"),
                      # a triangle of disk points cannot be moved rigidly onto three plate corners 74 mm apart
                      ('"101" = "plate_corner_00", "105" = "plate_corner_a0", "109" = "plate_corner_ab"',
                       "from its named position")):
        (tmp_path / "s.toml").write_text(f"[fit]\npoints = {{{pts}}}\n")
        with pytest.raises(CaseError) as exc:
            load_test(path, case, "full")
        assert word in str(exc.value) and "\n" not in str(exc.value)


def test_uff_direction_from_the_toml(tmp_path, case):
    data = read_uff(SYNTHETIC)
    path = write_uff(tmp_path / "down.uff", data, units="mm")
    (tmp_path / "down.toml").write_text('direction = "-z"\n' + SYNTHETIC.with_suffix(".toml").read_text())
    down, up = load_test(path, case, "full"), load_test(SYNTHETIC, case, "full")
    # projecting the same global vectors on -z negates every reading and the sensors' direction with it,
    # so a model's prediction (d . u) is negated too: identical correlation
    assert np.array_equal(down.modes.vectors, -up.modes.vectors)
    assert np.array_equal(down.grid.direction, -up.grid.direction)
    modes = build_model(case, "full", "reduced").solve(0.0)
    assert np.array_equal(down.grid.predict(modes), -up.grid.predict(modes))


def test_nearer_plane_wins_when_the_planes_are_close(case):
    from diskxval.measured.geometry import Geometry, map_points
    g = Geometry(disk_height=1e-3, plane_tolerance=2e-3)
    x, y = case.joint.xi + 0.015, case.joint.zeta          # over the disk and over the plate at once
    m = map_points(case, "full", [1, 2, 3, 4], [[x, y, 0.2e-3], [x, y, 0.6e-3], [x, y, 0.5e-3], [x, y, 2.5e-3]], g)
    # 0.2 mm: nearer the plate; 0.6 mm: nearer the disk; 0.5 mm: a tie goes to the disk (the visible part);
    # 2.5 mm is 1.5 mm above the disk (inside the 2 mm tolerance) and 2.5 mm above the plate (outside)
    assert m.part.tolist() == ["base", "disk", "disk", "disk"]
