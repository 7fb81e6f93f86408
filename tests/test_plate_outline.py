"""Issue 23 parts 1-2: a general baseplate in the case (outline, holes, regions, supports) and its gmsh mesh.

The geometry checks are asserted against hand-made shapes; the mesh against exact areas (the outline less its
holes; the foot patch, resolved exactly), the point supports (mesh nodes at their coordinates) and the
boundary curves (every boundary facet on exactly one outline edge or hole).
"""
import math

import numpy as np
import pytest

from diskxval import CaseError, load_case
from diskxval.meshes.outline import outline_mesh
from diskxval.meshes.rectangle import foot_cells
from diskxval.plate_geometry import Circle, Polygon, parse_curve, plate_area
from diskxval.workflows.cli import main

RECT = "[[0, 0], [0.074, 0], [0.074, 0.053], [0, 0.053]]"
PLATE = ["baseplate.shape=outline", f"baseplate.outline={RECT}",
         "baseplate.holes=[{circle = [0.06, 0.04, 0.005]}, {polygon = [[0.005, 0.04], [0.015, 0.04], [0.015, 0.048], "
         "[0.005, 0.048]]}]",
         "baseplate.regions=[{circle = [0.0265, 0.0265, 0.012], h = 0.8e-3}]",
         'baseplate.supports=[{kind = "clamped", on = "edge:0"}, {kind = "simply", on = "hole:1"}, '
         '{kind = "point", at = [0.06, 0.01], kz = 5e6}, {kind = "point", at = [0.01, 0.01]}]']


def _case(extra=()):
    return load_case("paper", PLATE + list(extra))


def test_outline_case_reads_validates_and_round_trips(tmp_path):
    case = _case()
    p = case.baseplate
    assert p.shape == "outline" and isinstance(p.outline, Polygon) and isinstance(p.holes[0], Circle)
    assert math.isnan(p.La) and p.edges == ""          # the rectangle's fields are dropped with the shape
    assert plate_area(p) == pytest.approx(0.074 * 0.053 - math.pi * 0.005**2 - 0.010 * 0.008, rel=1e-12)
    path = tmp_path / "plate.toml"
    path.write_text(case.to_toml())
    assert load_case(path).baseplate == p             # TOML round trip: the same hashable geometry
    # a rectangle case writes none of the new fields: its TOML and results read as before
    assert "shape" not in load_case("paper").to_dict()["baseplate"]


@pytest.mark.parametrize("override, words", [
    ("baseplate.outline=[[0, 0], [0.07, 0.05], [0.07, 0], [0, 0.05]]", ["edges", "cross", "simple polygon"]),
    ("baseplate.outline=[[0, 0], [0, 0.053], [0.074, 0.053], [0.074, 0]]", ["clockwise"]),
    ("baseplate.holes=[{circle = [0.073, 0.04, 0.005]}]", ["baseplate.holes[0]", "not inside"]),
    ("baseplate.holes=[{circle = [0.02, 0.02, 0.01]}, {circle = [0.01, 0.044, 0.003]}]", ["foot patch", "hole"]),
    ('baseplate.supports=[{kind = "point", at = [0.06, 0.04]}]', ["baseplate.supports[0].at", "not on the plate"]),
    ('baseplate.supports=[{kind = "clamped", on = "edge:4"}]', ["edge:4", "0 <= K < 4"]),
    ('baseplate.supports=[{kind = "clamped", on = "hole:2"}]', ["hole:2", "0 <= K < 2"]),
    ('baseplate.supports=[{kind = "glued", on = "outline"}]', ["baseplate.supports[0]", "kind"]),
    ('baseplate.supports=[{kind = "point", at = [0.06, 0.01], kz = -1}]', ["kz", "> 0"]),
    ("baseplate.regions=[{circle = [0.03, 0.03, 0.01]}]", ["regions[0]", "none of h, E, rho, nu"]),
    ("baseplate.regions=[{circle = [0.03, 0.03, 0.01], h = -1}]", ["regions[0].h", "> 0"]),
    ("baseplate.La=0.07", ["baseplate.La", "rectangle"]),
])
def test_bad_geometry_is_one_line_exit_2(override, words, capsys):
    assert main(["case", *sum((["--set", o] for o in PLATE + [override]), [])]) == 2
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert len(err) == 1 and "Traceback" not in err[0], err
    for w in words:
        assert w in err[0], (w, err[0])


def test_polygon_and_circle_geometry():
    sq = parse_curve("x", [[0, 0], [1, 0], [1, 1], [0, 1]])
    c = parse_curve("y", {"circle": [0.5, 0.5, 0.2]})
    assert sq.area == 1.0 and sq.contains((0.5, 0.5)) and not sq.contains((1.5, 0.5))
    assert sq.contains_curve(c) and not c.contains_curve(sq)
    assert parse_curve("z", {"circle": [0.9, 0.5, 0.2]}).crosses(sq)      # reaches past x = 1
    assert sq.distance((0.5, 0.1)) == pytest.approx(0.1)


@pytest.mark.parametrize("h", [4e-3, 2e-3])
def test_gmsh_mesh_resolves_holes_foot_regions_and_points(h):
    case = _case()
    p, j = case.baseplate, case.joint
    m = outline_mesh(p, j, h)
    # circles are meshed as inscribed polygons: the area error is the chord segments', <= 2 pi r h^2 / (8 r) per
    # circle and shrinking as h^2; the polygonal hole and the outline are exact
    chords = 2 * math.pi * h**2 / 8
    assert 0 < m.area() - plate_area(p) <= chords
    e1, e2 = m.p[:, m.t[1]] - m.p[:, m.t[0]], m.p[:, m.t[2]] - m.p[:, m.t[0]]
    area = 0.5 * (e1[0] * e2[1] - e1[1] * e2[0])
    assert np.all(area > 0)                                              # counter-clockwise cells
    assert area[foot_cells(m.p, m.t, j.xi, j.zeta, j.foot)].sum() == pytest.approx(j.foot**2, rel=1e-12)
    reg = area[m.region == 0].sum()
    assert reg == pytest.approx(math.pi * 0.012**2, rel=h**2 / 0.012**2)   # inscribed polygon of the region circle
    for node, sup in zip(m.points, [s for s in p.supports if s.kind == "point"]):
        np.testing.assert_allclose(m.p[:, node], sup.at, atol=1e-12)
    # every boundary facet lies on exactly one outline edge or hole
    from skfem import MeshTri
    bf = MeshTri(m.p, m.t).boundary_facets()
    parts = [m.curves[k] for k in m.curves if k != "outline"]
    assert sum(len(x) for x in parts) == len(bf) and len(np.unique(np.concatenate(parts))) == len(bf)
    assert len(m.curves["outline"]) == sum(len(m.curves[f"edge:{k}"]) for k in range(4))


def test_mesh_is_deterministic_and_cached():
    from diskxval import cache
    case = _case()
    a = outline_mesh(case.baseplate, case.joint, 3e-3)
    assert outline_mesh(case.baseplate, case.joint, 3e-3) is a
    with cache.disabled():
        b = outline_mesh(case.baseplate, case.joint, 3e-3)
    assert b is not a and np.array_equal(a.p, b.p) and np.array_equal(a.t, b.t)


def test_a_mesh_made_off_the_main_thread_equals_one_made_on_it():
    # validate --jobs 1 runs its steps on two lanes (threads): gmsh must not touch the signal handlers there (Python
    # allows that on the main thread only), and the mesh is the same
    import signal
    import threading
    from diskxval import cache
    case = _case()
    handler, out = signal.getsignal(signal.SIGINT), {}

    def make():
        try:
            with cache.disabled():
                out["mesh"] = outline_mesh(case.baseplate, case.joint, 3e-3)
        except BaseException as exc:   # noqa: BLE001 -- reported by the assertion below
            out["error"] = exc
    t = threading.Thread(target=make)
    t.start()
    t.join()
    assert "error" not in out, out.get("error")
    a = outline_mesh(case.baseplate, case.joint, 3e-3)
    assert np.array_equal(a.p, out["mesh"].p) and np.array_equal(a.t, out["mesh"].t)
    assert signal.getsignal(signal.SIGINT) is handler   # Ctrl-C still reaches diskxval's own handler


def test_circular_outline_mesh():
    case = load_case("paper", ["baseplate.shape=outline", "baseplate.outline={circle = [0.03, 0.03, 0.04]}",
                               'baseplate.supports=[{kind = "clamped", on = "outline"}]'])
    m = outline_mesh(case.baseplate, case.joint, 3e-3)
    assert 0 < math.pi * 0.04**2 - m.area() <= 2 * math.pi * 3e-3**2 / 8 * 1.5 and set(m.curves) == {"outline"}
    r = np.hypot(*(m.p[:, np.unique(MeshTri_facets(m))] - 0.03))
    np.testing.assert_allclose(r, 0.04, rtol=1e-9)                      # boundary nodes on the circle


def MeshTri_facets(m):
    from skfem import MeshTri
    mesh = MeshTri(m.p, m.t)
    return mesh.facets[:, m.curves["outline"]].ravel()


def test_every_command_route_takes_a_general_plate(capsys):
    # the disk and the rotor do not use the baseplate; the FE model solves the full system on the general plate
    # (tests/test_fem_outline.py); through the commands the reduced model gets a modal baseplate written from the
    # FE's own modes (compare.models.fe_modal_baseplate), and says so in its settings
    sets = sum((["--set", o] for o in PLATE + ["fem.mesh_size=4e-3"]), [])
    assert main(["modes", "--system", "rotor", "--quiet", *sets]) == 0
    assert main(["modes", "--system", "full", "--model", "fem", "--quiet", *sets]) == 0
    assert "baseplate" in capsys.readouterr().out
    assert main(["modes", "--system", "full", "--model", "reduced", "--quiet", "--json", *sets]) == 0
    import json
    info = json.loads(capsys.readouterr().out)["info"]["settings"]
    assert info["plate"] == "modal" and info["plate_source"].startswith("diskxval FE")

def test_the_reduced_library_refuses_a_general_plate_without_a_modal_file():
    # reduced/ reads a modal file but never makes one (it does not import fem/): a Ritz plate on an outline is
    # refused with one line naming what to set
    from diskxval import reduced
    with pytest.raises(CaseError, match='reduced.plate = "modal"'):
        reduced.build(_case(), "base")


def test_validate_leaves_out_the_rectangle_s_steps_on_a_general_plate(capsys):
    # pivot is the rectangle's theorem: left out of the default steps with a sentence in the report's
    # introduction, and refused by name when asked for (one line, exit 2); thickness and images run on an outline
    from diskxval.workflows.validate import RECTANGLE_ONLY, default_steps, left_out
    case = _case()
    assert not set(default_steps(case)) & set(RECTANGLE_ONLY)
    assert set(left_out(case)) == set(RECTANGLE_ONLY) == {"pivot"}
    assert {"images", "thickness"} <= set(default_steps(case))
    assert set(RECTANGLE_ONLY) <= set(default_steps(load_case("paper")))
    assert main(["validate", "--steps", "at_rest,pivot", *sum((["--set", o] for o in PLATE), [])]) == 2
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln.startswith("diskxval: error")]
    assert len(err) == 1 and "--steps pivot" in err[0] and "rectangle" in err[0]
