"""The validate step "thickness" on a general baseplate (docs/baseplates.md, "Thickness study on a general plate").

One factor scales every thickness of the plate; without springs the modal baseplate of each thickness is the FE's
file of the case's plate scaled exactly (one FE solve); the thick plate is checked against the rigid base only when
the rigid supports hold the plate by themselves.  Coarse settings (Morley, 8 mm): the numbers asserted are the
models' own at these settings, each tolerance says why.
"""
import math

import meshio
import numpy as np
import pytest
from skfem import MeshTri

from diskxval import CaseError, load_case
from diskxval.compare.models import build_model
from diskxval.progress import SILENT
from diskxval.workflows import studies, validate
from diskxval.workflows import thickness_plate, thickness_study

CHEAP = ["fem.element=morley", "fem.mesh_size=8e-3", "fem.n_modes=12", "reduced.radial=3", "reduced.plate_modes=16",
         "reduced.diameters=3"]
#: hdd35-cast clamped on its outline (rigid supports only) with a 3.5 mm boss: the thin-plate cap on the boss
#: then allows s = 5.5, where the foot is 209 x stiffer than the bearings (the 5 mm boss stops at 97.5 x)
CLAMPED = CHEAP + ['baseplate.supports=[{kind = "clamped", on = "outline"}]',
                   "baseplate.regions=[{circle = [0.0508, 0.05, 0.018], h = 3.5e-3}]"]


def _checks(sections):
    return {c.name: c for s in sections for c in s.checks}


@pytest.fixture(scope="module")
def clamped():
    return load_case("hdd35-cast", CLAMPED)


@pytest.fixture
def no_cluster(monkeypatch):
    """Any attempt to start a Dask cluster fails the test (the step solves its points in this process)."""
    from diskxval.workflows.sweep import engine

    def refuse(*args, **kwargs):
        raise AssertionError("a Dask cluster was started")
    monkeypatch.setattr(engine, "dask_client", refuse)


def _rigid_error(rotor, case):
    """Largest |full - rotor| / rotor [%] of the reduced model on ``case`` (NaN when a rotor mode has no match)."""
    return studies.max_abs(r["error_pct"] for r in thickness_study._rigid_match(rotor, build_model(case, "full", "reduced")
                                                                          .solve(0.0), 8))


def test_the_factor_scales_the_plate_and_every_region_that_sets_h():
    case = load_case("hdd35-cast", ["baseplate.regions=[{circle = [0.0508, 0.05, 0.018], h = 5e-3}, "
                                    "{circle = [0.02, 0.12, 0.005], E = 200e9}]"])
    c = studies.thickness_scaled(case, 1.5)
    assert c.baseplate.h == 1.5 * 2.5e-3 and c.baseplate.regions[0].h == 1.5 * 5e-3
    assert math.isnan(c.baseplate.regions[1].h) and c.baseplate.regions[1].E == 200e9   # the plate's own h: scaled
    assert studies.thickness_scaled(load_case("paper"), 2.0).baseplate.h == 2 * load_case("paper").baseplate.h


def test_the_scaled_modal_file_is_the_fe_file_of_the_thicker_plate(clamped):
    """K ~ s^3, M ~ s without springs: the scaled file equals the one the FE writes for the thicker plate."""
    import xarray as xr
    from diskxval.fem.modal_export import baseplate_modal
    s = 2.7
    with xr.open_dataset(thickness_plate._scaled_modal_file(clamped, s), engine="scipy") as ds:
        scaled = ds.load()
    direct = baseplate_modal(studies.thickness_scaled(clamped, s), 20, grid=60)
    # two eigen-solves of the same matrices up to a scalar: rounding only (measured <= 1e-11 Morley, 1e-9 Argyris)
    assert np.allclose(scaled.frequency_hz.values[:20], direct.frequency_hz.values, rtol=1e-8, atol=0)
    G, Gd = scaled.static_flexibility.values, direct.static_flexibility.values
    assert np.max(np.abs(G - Gd)) < 1e-8 * np.abs(Gd).max()
    # shapes up to sign (an eigenvector's sign is arbitrary); no repeated plate frequencies on this plate
    assert np.max(np.abs(np.abs(scaled.foot_shape.values[:, :20]) - np.abs(direct.foot_shape.values))) \
        < 1e-7 * np.abs(direct.foot_shape.values).max()


def test_all_rigid_supports_thick_plate_is_the_rigid_base(clamped, tmp_path, no_cluster):
    secs, res = validate.step_thickness(clamped, SILENT, tmp_path, {})
    plan, red = res["thickness_sweep"]["plan"], res["thickness_sweep"]["reduced"]
    c = _checks(secs)
    # the cap: the 3.5 mm boss at 95 % of min(101.6, 146) mm / 5
    assert plan["factor_rigid"] == pytest.approx(0.95 * 0.1016 / 5 / 3.5e-3, rel=1e-12) and plan["capped"]
    assert plan["reduced"][-1] == pytest.approx(plan["factor_rigid"] * 2.5e-3, rel=1e-12)   # the axis: the plate's h
    # no springs: the stiffness measured on the top plate's file is the s^3 law (rounding of the scaling)
    assert plan["ratio"] == pytest.approx(plan["ratio_case"] * plan["factor_rigid"] ** 3, rel=1e-9)
    assert plan["ratio"] > studies.RIGID_RATIO_MIN                    # measured 209 x
    assert red["fe_baseplate_solves"] == 1 and red["thicknesses_visited"] >= len(plan["reduced"])
    for name in ("thick plate -> rigid base (reduced)", "thick plate -> rigid base (FE)"):
        # the thick_base_pct tolerance (0.5 %) passes: measured 0.139 % reduced, 0.143 % FE (a series
        # compliance of the plate 1/209 of the bearings' moves the (1,0) axial mode by ~ its energy share of that)
        assert c[name].value < 0.2 and c[name].passed
    assert "taken as rigid" in secs[0].text and "one FE solve" in secs[0].text
    assert (tmp_path / "thickness_sweep.png").stat().st_size > 10_000


def test_the_frequencies_approach_the_rotor_s_as_s_cubed(clamped):
    """The plate is a compliance in series with the bearings, ~ s^-3: the rigid-base error falls as s^-3."""
    rotor = build_model(clamped, "rotor", "reduced").solve(0.0)
    at = thickness_plate.thickness_cases(clamped)
    s = (2.0, 3.5, 5.5)
    err = [_rigid_error(rotor, at(f * clamped.baseplate.h)) for f in s]   # measured 2.96, 0.551, 0.139 %
    assert err[0] > err[1] > err[2]
    # first order in the compliance; the second-order share is of the error's own size (3 % at s = 2): 5 %
    for k in (0, 1):
        assert err[k] / err[k + 1] == pytest.approx((s[k + 1] / s[k]) ** 3, rel=0.05)


def test_without_scaling_the_regions_the_check_would_fail(clamped):
    """The plate at the top thickness with the boss left at 3.5 mm: a thin disc under the foot, no rigid base."""
    rotor = build_model(clamped, "rotor", "reduced").solve(0.0)
    s = 0.95 * 0.1016 / 5 / 3.5e-3
    h = s * clamped.baseplate.h
    scaled = _rigid_error(rotor, thickness_plate.thickness_cases(clamped)(h))
    unscaled = _rigid_error(rotor, clamped.with_overrides([f"baseplate.h={h!r}"]))
    # measured 0.139 % scaled, 1.73 % unscaled: the tolerance (0.5 %) separates them by 3x on either side
    assert scaled < 0.5 < 1.0 < unscaled


def test_screws_on_springs_bound_the_foot_however_thick_the_plate():
    case = load_case("hdd35-cast", CHEAP)
    lim = studies.support_limit(case)
    assert not lim["holds"] and lim["springs"] == 6
    # a rigid plate on the six screws (kz = 5e6): x symmetric about the foot, so the axial and the two tilt
    # stiffnesses are the hand sums (tilt about y softer); exact to rounding
    kz, dx, dy = 5e6, 0.0468, np.array([-0.040, 0.023, 0.086] * 2)
    assert lim["bound"]["axial"] == pytest.approx(kz * (6 - dy.sum() ** 2 / (dy ** 2).sum()), rel=1e-9)
    assert lim["bound"]["tilt"] == pytest.approx(kz * 6 * dx ** 2, rel=1e-9)
    assert lim["bound_ratio"] == pytest.approx(lim["bound"]["axial"] / case.rotor.kz, rel=1e-12)   # 12.5 x
    plan = studies.thickness_plan(case)
    # stiffening the plate only stiffens the foot, up to the rigid plate on the springs: measured 8.1 x <= 12.5 x,
    # and far below the s^3 law (27 x), which holds only on rigid supports
    assert plan["ratio"] <= lim["bound_ratio"] and plan["ratio"] < 0.5 * plan["ratio_law"]
    assert plan["factor_rigid"] == pytest.approx(0.95 * 0.1016 / 5 / 5e-3, rel=1e-12)   # the cap on the 5 mm boss


def test_springs_step_reports_not_checks(monkeypatch, tmp_path, no_cluster):
    """Few thicknesses (each is an FE solve of the baseplate with springs): the section's decision and words."""
    case = load_case("hdd35-cast", CHEAP)
    plan = studies.thickness_plan
    monkeypatch.setattr(studies, "thickness_plan", lambda c, progress=SILENT: plan(c, 4, 2, progress))
    secs, res = validate.step_thickness(case, SILENT, tmp_path, {})
    assert not secs[0].checks
    assert "reported, not checked" in secs[0].text and "12.5 x the rotor's supports" in secs[0].text
    red = res["thickness_sweep"]["reduced"]
    assert red["fe_baseplate_solves"] == red["thicknesses_visited"]   # one FE solve per thickness with springs


# ----------------------------------------------------------------------------- a plate from a mesh file
RECT = "[[0, 0], [0.074, 0], [0.074, 0.053], [0, 0.053]]"


@pytest.fixture(scope="module")
def mesh_files(tmp_path_factory):
    """The paper's 74 x 53 mm plate as a VTU (groups by number: 1 plate, 2 boss, 3 far edge y = Lb, 4 pin), with
    and without a thickness field."""
    from diskxval.fem.geometry import BOUNDARY_REFINE
    from diskxval.meshes.outline import outline_mesh
    case = load_case("paper", ["baseplate.shape=outline", f"baseplate.outline={RECT}",
                               "baseplate.regions=[{circle = [0.0265, 0.0265, 0.012], h = 0.8e-3}]",
                               'baseplate.supports=[{kind = "simply", on = "edge:2"}, '
                               '{kind = "point", at = [0.01, 0.045]}]', "fem.mesh_size=8e-3"])
    om = outline_mesh(case.baseplate, case.joint, 8e-3, curve_refine=BOUNDARY_REFINE["morley"])
    m = MeshTri(om.p, om.t)
    pts = np.column_stack([om.p.T, np.zeros(om.p.shape[1])])
    blocks = [("triangle", om.t.T[om.region == -1]), ("triangle", om.t.T[om.region == 0]),
              ("line", m.facets[:, om.curves["edge:2"]].T), ("vertex", np.array([[om.points[0]]]))]
    tags = [np.full(len(c), k + 1) for k, (_, c) in enumerate(blocks)]
    folder = tmp_path_factory.mktemp("thickness-meshes")
    meshio.write(folder / "plain.vtu", meshio.Mesh(pts, blocks, cell_data={"gmsh:physical": tags}))
    thick = [np.full(len(c), 0.8e-3 if k == 1 else 0.6e-3) for k, (_, c) in enumerate(blocks)]
    meshio.write(folder / "thick.vtu", meshio.Mesh(pts, blocks, cell_data={"gmsh:physical": tags, "thickness": thick}))
    return folder


def _mesh_case(path, supports):
    return load_case("paper", ["baseplate.shape=mesh", f"baseplate.mesh={path}", f"baseplate.supports={supports}",
                               'baseplate.regions=[{group = "2", h = 0.8e-3}]'] + CHEAP)


def test_a_mesh_plate_scales_its_groups_and_its_supports_are_read_from_them(mesh_files):
    both = _mesh_case(mesh_files / "plain.vtu", '[{kind = "simply", on = "group:3"}, {kind = "point", at = "group:4"}]')
    assert studies.thickness_scaled(both, 2.0).baseplate.regions[0].h == 1.6e-3
    # the far edge (a line) and the pin off it: three points not on one line hold the plate
    assert studies.support_limit(both)["holds"]
    edge = _mesh_case(mesh_files / "plain.vtu", '[{kind = "simply", on = "group:3"}]')
    lim = studies.support_limit(edge)
    # a straight simply supported edge alone lets the plate turn about it: nothing holds that motion
    assert not lim["holds"] and lim["bound_ratio"] == 0.0


def test_a_mesh_file_s_thickness_field_is_not_run_and_says_why(mesh_files, tmp_path):
    case = _mesh_case(mesh_files / "thick.vtu", '[{kind = "simply", on = "group:3"}, {kind = "point", at = "group:4"}]')
    with pytest.raises(CaseError, match=r"^baseplate\.mesh = .*'thickness' cell field"):
        studies.thickness_plan(case)
    secs, res = validate.step_thickness(case, SILENT, tmp_path, {})
    assert secs[0].text.startswith("Not run: baseplate.mesh") and not secs[0].checks
    assert "not_run" in res["thickness_sweep"]
