"""``[baseplate] shape = "mesh"``: a baseplate from a user's mesh file (meshio), its groups and thickness field.

The reference is the outline route on the *same* triangles: an outline case is meshed by gmsh
(:func:`diskxval.meshes.outline.outline_mesh`), those triangles are written as Gmsh 4.1 (gmsh's own writer),
Gmsh 2.2, VTU and Abaqus files with the supports and the region as named groups, and read back as
``shape = "mesh"``.  Same nodes (written at full precision), same cells, same elements: the stiffness and mass
are the same numbers, and the supports' rows differ only by how their frames are found (the exact edge vs the
group's facets: on a straight edge both are the edge's direction, to rounding), so the frequencies agree to
round-off; 1e-8 leaves a margin of five orders over the 1e-13 measured and is far below what a dropped support
or thickness changes (tens of per cent).  The foot patch's averages are checked on a mesh that does not resolve
the patch against a polynomial's exact averages.
"""
import math

import meshio
import numpy as np
import pytest
from skfem import MeshTri

from diskxval import CaseError, fem, load_case
from diskxval.fem.geometry import BOUNDARY_REFINE
from diskxval.meshes.mesh_file import patch_quadrature, read_mesh_file
from diskxval.meshes.outline import outline_mesh
from diskxval.workflows.cli import main

RECT = "[[0, 0], [0.074, 0], [0.074, 0.053], [0, 0.053]]"
SETTINGS = ["fem.mesh_size=6e-3", "fem.n_modes=8"]
OUTLINE = ["baseplate.shape=outline", f"baseplate.outline={RECT}",
           "baseplate.regions=[{circle = [0.0265, 0.0265, 0.012], h = 0.8e-3}]",
           'baseplate.supports=[{kind = "clamped", on = "edge:0"}, {kind = "simply", on = "edge:2"}, '
           '{kind = "point", at = [0.06, 0.01], kz = 5e6}, {kind = "point", at = [0.01, 0.045]}]'] + SETTINGS
#: the same supports and region on the file's groups (names in .msh / .inp; numbers in .vtu, tagged cells)
NAMED = ('[{kind = "clamped", on = "group:mount"}, {kind = "simply", on = "group:far"}, '
         '{kind = "point", at = "group:screw", kz = 5e6}, {kind = "point", at = "group:pin"}]')
NUMBERED = ('[{kind = "clamped", on = "group:3"}, {kind = "simply", on = "group:4"}, '
            '{kind = "point", at = "group:5", kz = 5e6}, {kind = "point", at = "group:6"}]')
GROUPS = ("plate", "boss", "mount", "far", "screw", "pin")   # gmsh physical tags 1..6 in this order


def _freqs(case, system="base"):
    return np.asarray(fem.build(case, system).solve().frequency_hz)


def _blocks(case):
    """The outline case's gmsh triangles as meshio blocks: plate, boss (triangles), mount, far (lines), screw, pin."""
    om = outline_mesh(case.baseplate, case.joint, case.fem.mesh_size, curve_refine=BOUNDARY_REFINE[case.fem.element])
    m = MeshTri(om.p, om.t)
    pts = np.column_stack([om.p.T, np.zeros(om.p.shape[1])])
    blocks = [("triangle", om.t.T[om.region == -1]), ("triangle", om.t.T[om.region == 0]),
              ("line", m.facets[:, om.curves["edge:0"]].T), ("line", m.facets[:, om.curves["edge:2"]].T),
              ("vertex", np.array([[om.points[0]]])), ("vertex", np.array([[om.points[1]]]))]
    return om, pts, blocks


def _write_gmsh41(path, pts, blocks):
    """A Gmsh 4.1 file written by gmsh itself: one discrete entity and one named physical group per block."""
    import gmsh
    gmsh.initialize(["-noenv"], readConfigFiles=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("plate")
        dims = {"triangle": (2, 2), "line": (1, 1), "vertex": (0, 15)}   # entity dim, gmsh element type
        tags = [gmsh.model.addDiscreteEntity(dims[kind][0]) for kind, _ in blocks]
        gmsh.model.mesh.addNodes(2, tags[0], np.arange(1, len(pts) + 1), pts.ravel())
        first = 1
        for (kind, cells), tag, name in zip(blocks, tags, GROUPS):
            dim, etype = dims[kind]
            gmsh.model.mesh.addElementsByType(tag, etype, np.arange(first, first + len(cells)), (cells + 1).ravel())
            first += len(cells)
            gmsh.model.addPhysicalGroup(dim, [tag], name=name)
        gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
        gmsh.write(str(path))
    finally:
        gmsh.finalize()


@pytest.fixture(scope="module")
def outline_case():
    return load_case("paper", OUTLINE)


@pytest.fixture(scope="module")
def files(outline_case, tmp_path_factory):
    """The outline case's mesh in four formats, and a VTU with the boss as a thickness field instead."""
    folder = tmp_path_factory.mktemp("meshes")
    om, pts, blocks = _blocks(outline_case)
    tags = [np.full(len(c), k + 1) for k, (_, c) in enumerate(blocks)]
    names = {name: np.array([k + 1, {"triangle": 2, "line": 1, "vertex": 0}[blocks[k][0]]])
             for k, name in enumerate(GROUPS)}
    _write_gmsh41(folder / "plate.msh", pts, blocks)
    meshio.write(folder / "plate22.msh", meshio.Mesh(pts, blocks, cell_data={"gmsh:physical": tags,
                 "gmsh:geometrical": tags}, field_data=names), file_format="gmsh22", binary=False)
    meshio.write(folder / "plate.vtu", meshio.Mesh(pts, blocks, cell_data={"gmsh:physical": tags}))
    h = outline_case.baseplate.h
    thick = [np.full(len(c), 0.8e-3 if k == 1 else h) for k, (_, c) in enumerate(blocks)]
    meshio.write(folder / "thick.vtu", meshio.Mesh(pts, blocks, cell_data={"gmsh:physical": tags, "thickness": thick}))
    # Abaqus: element sets (triangles, lines) and node sets; meshio's writer has no point cells
    sets = {name: [np.arange(len(c)) if j == k else np.zeros(0, int) for j, (_, c) in enumerate(blocks[:4])]
            for k, name in enumerate(GROUPS[:4])}
    meshio.write(folder / "plate.inp", meshio.Mesh(pts, blocks[:4], cell_sets=sets,
                                                   point_sets={"screw": np.array([om.points[0]]),
                                                               "pin": np.array([om.points[1]])}))
    return folder


def _mesh_case(path, supports=NAMED, regions='[{group = "boss", h = 0.8e-3}]', extra=()):
    over = ["baseplate.shape=mesh", f"baseplate.mesh={path}", f"baseplate.supports={supports}"]
    over += [f"baseplate.regions={regions}"] if regions else []
    return load_case("paper", over + SETTINGS + list(extra))


@pytest.fixture(scope="module")
def reference(outline_case):
    return _freqs(outline_case)


@pytest.mark.parametrize("name, supports, regions", [
    ("plate.msh", NAMED, '[{group = "boss", h = 0.8e-3}]'),
    ("plate22.msh", NAMED, '[{group = "boss", h = 0.8e-3}]'),
    ("plate.inp", NAMED, '[{group = "boss", h = 0.8e-3}]'),
    ("plate.vtu", NUMBERED, '[{group = "2", h = 0.8e-3}]'),
    ("thick.vtu", NUMBERED, ""),                       # the boss as the file's thickness field
])
def test_a_mesh_file_is_the_outline_model_on_the_same_mesh(files, reference, name, supports, regions):
    # clamped and simply supported edges, a spring and a rigid point, a thicker boss: every kind of group
    f = _freqs(_mesh_case(files / name, supports, regions))
    np.testing.assert_allclose(f[:8], reference[:8], rtol=1e-8)


def test_dropping_a_support_group_or_the_thickness_field_is_caught(files, reference):
    # each group carries its share: without it the frequencies move by orders of magnitude more than the 1e-8
    # (measured: 67 % without the simply supported edge, 16 % without the spring, 12 % without the thickness)
    change = lambda f: float(np.max(np.abs(f[:8] / reference[:8] - 1)))
    no_far = NAMED.replace('{kind = "simply", on = "group:far"}, ', "")
    assert change(_freqs(_mesh_case(files / "plate.msh", no_far))) > 0.3
    no_screw = NAMED.replace('{kind = "point", at = "group:screw", kz = 5e6}, ', "")
    assert change(_freqs(_mesh_case(files / "plate.msh", no_screw))) > 0.05
    # the same tags without the thickness field: the boss is gone (a thinner plate: lower frequencies)
    assert change(_freqs(_mesh_case(files / "plate.vtu", NUMBERED, ""))) > 0.05


@pytest.mark.parametrize("kind", ["simply", "clamped"])
def test_a_circle_s_facets_stand_for_the_circle(tmp_path, kind):
    # on a curved edge the support's frame comes from the facets (the circle through a node and its neighbours,
    # which is the circle itself for nodes on it): the exact-curve route's rows, curvature term included
    sup = f'[{{kind = "{kind}", on = "outline"}}]'
    case = load_case("paper", ["baseplate.shape=outline", "baseplate.outline={circle = [0.03, 0.03, 0.028]}",
                               f"baseplate.supports={sup}", "fem.mesh_size=8e-3", "fem.n_modes=6"])
    om = outline_mesh(case.baseplate, case.joint, 8e-3, curve_refine=BOUNDARY_REFINE["argyris"])
    lines = MeshTri(om.p, om.t).facets[:, om.curves["outline"]].T
    pts = np.column_stack([om.p.T, np.zeros(om.p.shape[1])])
    meshio.write(tmp_path / "c.vtu", meshio.Mesh(pts, [("triangle", om.t.T), ("line", lines)],
                                                 cell_data={"group": [np.zeros(om.t.shape[1], int),
                                                                      np.ones(len(lines), int)]}))
    mesh = load_case("paper", ["baseplate.shape=mesh", f"baseplate.mesh={tmp_path / 'c.vtu'}",
                               f'baseplate.supports=[{{kind = "{kind}", on = "group:1"}}]', "fem.mesh_size=8e-3",
                               "fem.n_modes=6"])
    np.testing.assert_allclose(_freqs(mesh)[:6], _freqs(case)[:6], rtol=1e-8)


def test_full_system_fe_on_the_mesh_file_is_the_outline_s(files, outline_case):
    # the rotor on the plate: the foot averages by clipped cells (mesh file) vs by the patch's cells (gmsh mesh,
    # which resolves the patch) on the same triangles; measured 3e-13
    f = _freqs(_mesh_case(files / "plate22.msh"), "full")
    np.testing.assert_allclose(f[:12], _freqs(outline_case, "full")[:12], rtol=1e-8)


def test_the_foot_averages_are_exact_on_a_mesh_that_does_not_resolve_the_patch(tmp_path):
    # a structured mesh whose lines cross the 10 mm foot patch: the averages are integrals over each cell's clipped
    # part; a cubic w (in Argyris's space) has known averages of w, w_x, w_y
    from diskxval.fem.outline_part import outline_part
    from diskxval.meshes.rectangle import rectangle
    p, t = rectangle(0.074, 0.053, 7e-3)
    meshio.write(tmp_path / "r.vtu", meshio.Mesh(np.column_stack([p.T, np.zeros(p.shape[1])]), [("triangle", t.T)]))
    case = _mesh_case(tmp_path / "r.vtu", "[]", "")
    j = case.joint
    _, w, _ = patch_quadrature(p, t, j.xi, j.zeta, j.foot)
    assert w.sum() == pytest.approx(j.foot**2, rel=1e-13)
    part = outline_part(case)
    f = lambda x: x[0]**3 - 2 * x[0] * x[1]**2 + x[1]
    q = part.basis.project(f)
    a, b = j.foot / 2, j.foot / 2
    x0, x1, y0, y1 = j.xi - a, j.xi + a, j.zeta - b, j.zeta + b
    area = j.foot**2
    mean_w = ((x1**4 - x0**4) / 4 * (y1 - y0) - (x1**2 - x0**2) * (y1**3 - y0**3) / 3
              + (x1 - x0) * (y1**2 - y0**2) / 2) / area
    mean_wx = (((x1**3 - x0**3) * (y1 - y0)) - 2 * (x1 - x0) * (y1**3 - y0**3) / 3) / area
    mean_wy = (-2 * (x1**2 - x0**2) / 2 * (y1**2 - y0**2) + (x1 - x0) * (y1 - y0)) / area
    got = part.foot_operator(j) @ q
    np.testing.assert_allclose(got, [mean_w, mean_wx, mean_wy], rtol=1e-10)   # measured 2.4e-12; by centroids: 13 %


def test_full_system_compare_on_a_mesh_file_case(files, tmp_path, monkeypatch, capsys):
    # the reduced side takes the FE-written modal baseplate of the mesh plate; the mesh path is relative to the
    # case file's folder, run from another folder
    (tmp_path / "plate.msh").write_bytes((files / "plate.msh").read_bytes())
    toml = _toml(tmp_path, "plate.msh", NAMED, 'regions = [{group = "boss", h = 0.8e-3}]\n',
                 "[fem]\nmesh_size = 6e-3\n")
    run = tmp_path / "elsewhere"
    run.mkdir()
    monkeypatch.chdir(run)
    assert main(["compare", "--case", str(toml), "--system", "full", "--json"]) == 0
    import json
    out = json.loads(capsys.readouterr().out)
    assert out["sizes"]["a"]["settings"]["plate"] == "modal"
    assert out["sizes"]["a"]["settings"]["plate_source"].startswith("diskxval FE")
    s = out["summary"]
    assert s["n_pairs"] >= 30 and s["n_unpaired_a"] == s["n_unpaired_b"] == 0
    assert s["max_abs_error_pct"] < 0.5 and s["min_mac"] > 0.99    # measured 0.08 %, 0.9987 (the 6 mm disk mesh)


def _toml(folder, mesh, supports=NAMED, plate_lines="", tail=""):
    text = f'base = "paper"\n[baseplate]\nshape = "mesh"\nmesh = "{mesh}"\n'
    if supports is not None:
        text += f"supports = {supports}\n"
    path = folder / "drive.toml"
    path.write_text(text + plate_lines + tail)
    return path


SQUARE = np.array([[0, 0, 0], [0.07, 0, 0], [0.07, 0.05, 0], [0, 0.05, 0]], float)
TWO = [("triangle", np.array([[0, 1, 2], [0, 2, 3]]))]


@pytest.mark.parametrize("make, supports, plate_lines, tail, words", [
    (None, NAMED, "", "", ["baseplate.mesh", "no such file"]),
    ("bent", NAMED, "", "", ["baseplate.mesh", "flat"]),
    ("quads", NAMED, "", "", ["baseplate.mesh", "quad"]),
    ("plain", '[{kind = "clamped", on = "group:mount"}]', "", "",
     ["baseplate.supports[0].on", "no group 'mount'", "its groups: none"]),
    ("named", '[{kind = "clamped", on = "group:mnt"}]', "", "", ["baseplate.supports[0].on", "'group:mnt'", "mount"]),
    ("named", None, "", "", ["baseplate.supports", "required", "supports = []"]),
    ("named", NAMED, "", "[joint]\nxi = 0.071\n", ["joint.xi", "foot patch", "not on baseplate.mesh"]),
    ("named", '[{kind = "point", at = "group:mount"}]', "", "", ["baseplate.supports[0].at", "vertex"]),
    ("named", '[{kind = "clamped", on = "edge:0"}]', "", "", ["baseplate.supports[0].on", "group:NAME"]),
    ("named", NAMED, 'regions = [{group = "nope", h = 1e-3}]\n', "", ["baseplate.regions[0].group", "no group 'nope'"]),
    ("named", NAMED, "La = 0.07\n", "", ["baseplate.La", "rectangle"]),
])
def test_bad_mesh_inputs_are_one_line_exit_2_nothing_written(files, tmp_path, monkeypatch, capsys, make, supports,
                                                              plate_lines, tail, words):
    if make == "bent":
        meshio.write(tmp_path / "m.vtu", meshio.Mesh(SQUARE + [[0, 0, 0], [0, 0, 0], [0, 0, 0.01], [0, 0, 0]], TWO))
    elif make == "quads":
        meshio.write(tmp_path / "m.vtu", meshio.Mesh(SQUARE, [("quad", np.array([[0, 1, 2, 3]]))]))
    elif make == "plain":
        meshio.write(tmp_path / "m.vtu", meshio.Mesh(SQUARE, TWO))
    elif make == "named":
        (tmp_path / "m.msh").write_bytes((files / "plate.msh").read_bytes())
    toml = _toml(tmp_path, "m.msh" if make == "named" else "m.vtu", supports, plate_lines, tail)
    run = tmp_path / "run"
    run.mkdir()
    monkeypatch.chdir(run)
    before = sorted(str(p) for p in tmp_path.rglob("*"))
    assert main(["modes", "--case", str(toml), "--system", "base", "--model", "fem"]) == 2
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert len(err) == 1 and "Traceback" not in err[0], err
    for w in words:
        assert w in err[0], (w, err[0])
    assert sorted(str(p) for p in tmp_path.rglob("*")) == before        # nothing written


def test_the_file_is_read_once_per_version_and_its_hash_is_the_plate_s(files, tmp_path):
    from diskxval.plate_geometry import plate_fingerprint
    path = tmp_path / "p.msh"
    path.write_bytes((files / "plate.msh").read_bytes())
    assert read_mesh_file(path) is read_mesh_file(path)                  # cached per (path, mtime, size)
    case = _mesh_case(path)
    before = plate_fingerprint(case.baseplate)
    text = path.read_text().replace("$EndMeshFormat", "$EndMeshFormat\n$Comment\nedited\n$EndComment", 1)
    path.write_text(text)
    assert read_mesh_file(path) is not read_mesh_file(files / "plate.msh")
    assert plate_fingerprint(case.baseplate) != before                    # a modal file of the old mesh is refused
    assert math.isclose(read_mesh_file(path).area(), 0.074 * 0.053, rel_tol=1e-12)
    with pytest.raises(CaseError, match="baseplate.h"):
        _mesh_case(path, extra=["baseplate.h=0.02"])


def test_a_mesh_case_round_trips_and_a_shape_switch_drops_the_outline_s_fields(files, tmp_path):
    case = _mesh_case(files / "plate.msh")
    path = tmp_path / "again.toml"
    path.write_text(case.to_toml())
    assert load_case(path).baseplate == case.baseplate
    free = _mesh_case(files / "plate.msh", "[]", "")
    assert free.baseplate.supports == () and "supports = []" in free.to_toml()   # free-free, said explicitly
    path.write_text(free.to_toml())
    assert load_case(path).baseplate == free.baseplate
    # from an outline case: outline, holes, regions, supports do not carry over to the mesh
    switched = load_case("hdd35-cast", ["baseplate.shape=mesh", f"baseplate.mesh={files / 'plate.msh'}",
                                        f"baseplate.supports={NAMED}", "joint.xi=0.0265", "joint.zeta=0.0265"])
    assert switched.baseplate.outline is None and switched.baseplate.holes == () and switched.baseplate.regions == ()
    assert "mesh" not in load_case("paper").to_dict()["baseplate"]             # a rectangle reads as before
