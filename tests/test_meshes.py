"""Mesh generators, the stored ladder, and one-line errors for bad mesh files."""
import numpy as np
import pytest
import meshio

from diskxval import fem
from diskxval import CaseError, load_case
from diskxval.meshes.annulus import annulus, standard_annulus
from diskxval.meshes.check import boundary_nodes, check_annulus, read_mesh, write_mesh
from diskxval.meshes.ladder import SIZES, ladder_path
from diskxval.meshes.rectangle import foot_cells, rectangle

CASE = load_case("paper", ["fem.element=morley", "fem.mesh_size=3e-3"])


def _angles(p, t):
    e = [p[:, t[(k + 1) % 3]] - p[:, t[k]] for k in range(3)]
    out = []
    for k in range(3):
        u, v = e[k], -e[k - 1]
        out.append(np.degrees(np.arccos(np.sum(u * v, 0) / np.linalg.norm(u, axis=0) / np.linalg.norm(v, axis=0))))
    return np.array(out)


def test_annulus_nodes_on_circles_and_good_triangles():
    a, b = 5.5e-3, 23e-3
    p, t = standard_annulus(a, b, 1.5e-3)
    r = np.hypot(*p[:, boundary_nodes(t)])
    # every boundary node lies on its circle to rounding (so the polygon converges to the circle)
    assert np.minimum(abs(r - a), abs(r - b)).max() < 1e-15
    # strip triangulation keeps triangles well shaped (measured minimum angle ~ 34 degrees)
    assert _angles(p, t).min() > 25
    # polygon area approaches the annulus area from below at O(h^2): within 0.1 % here
    e1, e2 = p[:, t[1]] - p[:, t[0]], p[:, t[2]] - p[:, t[0]]
    area = 0.5 * np.sum(e1[0] * e2[1] - e1[1] * e2[0])
    assert area == pytest.approx(np.pi * (b**2 - a**2), rel=1e-3)
    assert np.array_equal(standard_annulus(a, b, 1.5e-3)[1], t)  # deterministic


def test_rectangle_resolves_the_foot_patch():
    p, t = rectangle(74e-3, 53e-3, 3e-3, foot=(26.5e-3, 20e-3, 4e-3))
    c = foot_cells(p, t, 26.5e-3, 20e-3, 4e-3)
    e1, e2 = p[:, t[1, c]] - p[:, t[0, c]], p[:, t[2, c]] - p[:, t[0, c]]
    # the patch is an exact union of cells: its area is foot^2 to rounding
    assert 0.5 * np.abs(e1[0] * e2[1] - e1[1] * e2[0]).sum() == pytest.approx(16e-6, rel=1e-12)
    q, _ = rectangle(74e-3, 53e-3, 3e-3, foot=(30e-3, 21e-3, 0.0))
    # a point foot is a mesh node (exact point evaluation of w and its slopes)
    assert np.min(np.hypot(q[0] - 30e-3, q[1] - 21e-3)) < 1e-15


def test_ladder_files_exist_pass_the_checks_and_halve():
    d = CASE.disk
    cells = []
    for h in SIZES:
        p, t = read_mesh(ladder_path("disk", h))
        check_annulus(p, t, d.a, d.b, "ladder")
        check_annulus(*read_mesh(ladder_path("disk_argyris", h)), d.a, d.b, "ladder")
        cells.append(t.shape[1])
        p, t = read_mesh(ladder_path("base", h))
        j = load_case("paper").joint
        c = foot_cells(p, t, j.xi, j.zeta, j.foot)
        e1, e2 = p[:, t[1, c]] - p[:, t[0, c]], p[:, t[2, c]] - p[:, t[0, c]]
        # the stored plate meshes resolve the paper case's foot patch (regenerate if the case changes:
        # python -m diskxval.meshes.ladder)
        assert 0.5 * np.abs(e1[0] * e2[1] - e1[1] * e2[0]).sum() == pytest.approx(j.foot**2, rel=1e-9)
    # halving h multiplies the cell count by 2.4, 2.9, 3.3 (measured): the graded boundary rings are
    # a large share of the coarse meshes, the ratio tends to 4 as the interior takes over
    ratios = np.array(cells[1:]) / np.array(cells[:-1])
    assert np.all((ratios > 2.0) & (ratios < 4.5)) and np.all(np.diff(ratios) > 0)
    assert sum(ladder_path(k, h).stat().st_size for k in ("disk", "disk_argyris", "base") for h in SIZES) < 3e6


def test_a_ladder_mesh_gives_the_same_model_as_the_generator():
    for element, kind in (("morley", "disk"), ("argyris", "disk_argyris")):
        case = CASE.with_overrides([f"fem.element={element}", "fem.mesh_size=6e-3"])
        gen = fem.build(case, "disk").solve(0.0, n_modes=4)
        lad = fem.build(case.with_overrides([f"fem.mesh={ladder_path(kind, 6e-3)}"]), "disk").solve(0.0, n_modes=4)
        # same mesh, same model: only the factorisation's rounding differs (the file's node order is another
        # sparsity pattern); measured 1.8e-12 with PARDISO + block Lanczos, so 1e-11; a changed mesh shows at 1e-6
        assert lad.frequency_hz == pytest.approx(gen.frequency_hz, rel=1e-11)


def _bad(tmp_path, name, points, cells):
    path = tmp_path / name
    meshio.write(str(path), meshio.Mesh(np.column_stack([points, np.zeros(len(points))]), cells))
    return path


def _one_line_error(path, match):
    with pytest.raises(CaseError) as exc:
        read_mesh(path)
    msg = str(exc.value)
    assert "\n" not in msg and str(path) in msg and match in msg
    return msg


def test_bad_meshes_give_one_clear_line(tmp_path):
    sq = np.array([[0.0, 0], [1, 0], [1, 1], [0, 1]])
    _one_line_error(_bad(tmp_path, "quad.vtu", sq, [("quad", np.array([[0, 1, 2, 3]]))]), "triangles only")
    line = np.array([[0.0, 0], [1, 0], [2, 0]])
    _one_line_error(_bad(tmp_path, "flat.vtu", line, [("triangle", np.array([[0, 1, 2]]))]), "degenerate")
    # two cells on the same side of their shared edge: folded over
    fold = np.array([[0.0, 0], [1, 0], [0.5, 1], [0.5, 0.5]])
    _one_line_error(_bad(tmp_path, "fold.vtu", fold, [("triangle", np.array([[0, 1, 2], [0, 1, 3]]))]), "inverted")
    three = np.array([[0.0, 0], [1, 0], [0.5, 1], [0.5, -1], [0.5, 2]])
    cells = [("triangle", np.array([[0, 1, 2], [0, 1, 3], [1, 0, 4]]))]
    _one_line_error(_bad(tmp_path, "nm.vtu", three, cells), "non-manifold")
    (tmp_path / "junk.vtu").write_text("not a mesh")
    _one_line_error(tmp_path / "junk.vtu", "cannot read")
    _one_line_error(tmp_path / "missing.vtu", "no such file")


def test_orphan_nodes_are_removed_and_wrong_domains_rejected(tmp_path):
    p, t = annulus(5.5e-3, 23e-3, 3e-3)
    extra = np.hstack([p, [[1.0], [1.0]]])  # an orphan node far away
    path = tmp_path / "orphan.vtu"
    write_mesh(path, extra, t)
    q, s = read_mesh(path)
    assert q.shape[1] == p.shape[1]
    wrong = tmp_path / "wrong.vtu"
    write_mesh(wrong, *annulus(5e-3, 23e-3, 3e-3))  # inner radius 5 mm, case says 5.5 mm
    with pytest.raises(CaseError) as exc:
        fem.build(CASE.with_overrides([f"fem.mesh={wrong}"]), "disk")
    assert "\n" not in str(exc.value) and str(wrong) in str(exc.value) and "r = a" in str(exc.value)
