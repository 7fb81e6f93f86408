"""Case-driven studies: the plate's stiffness under the foot, the thickness plan, tracked thickness branches,
and when the pivot statement is a theorem."""
import pytest

from diskxval.case import load_case
from workflows import studies

CHEAP = ["reduced.radial=3", "reduced.plate_modes=16"]


def test_foot_stiffness_is_the_plate_point_stiffness():
    # simply supported square plate, central point load: w = alpha P a^2 / D, alpha = 0.01160
    # (Timoshenko & Woinowsky-Krieger, Table 8); the table's 4 digits limit the agreement to ~5e-4
    case = load_case("paper", ["baseplate.edges=SSSS", "baseplate.La=60e-3", "baseplate.Lb=60e-3",
                               "joint.xi=30e-3", "joint.zeta=30e-3", "joint.foot=0.0"])
    p = case.baseplate
    k = studies.foot_stiffness(case)
    assert k["axial"] == pytest.approx(p.D / (0.01160 * p.La**2), rel=5e-4)
    # stiffness ~ h^3 exactly (D ~ h^3, the modal sum's mass-normalised shapes ~ 1/h, omega^2 ~ h^2)
    thick = studies.foot_stiffness(case.with_overrides([f"baseplate.h={2 * p.h!r}"]))
    assert thick["axial"] / k["axial"] == pytest.approx(8.0, rel=1e-9)
    assert thick["tilt"] / k["tilt"] == pytest.approx(8.0, rel=1e-9)


def test_thickness_plan_respects_the_case():
    for name in ("paper", "hdd35"):
        case = load_case(name)
        plan = studies.thickness_plan(case)
        p = case.baseplate
        assert plan["h_rigid"] < min(p.La, p.Lb) / 5            # never beyond the thin-plate limit
        assert p.h in plan["reduced"] and p.h in plan["fem"]      # the case's own thickness is a point
        assert set(plan["fem"]) <= set(plan["reduced"])           # each FE point pairs with a reduced solve
        assert plan["reduced"][0] == pytest.approx(studies.THIN_FACTOR * p.h, rel=1e-12)
        # ratio grows as h^3 from the case's thickness to the rigid point
        assert plan["ratio"] == pytest.approx(plan["ratio_case"] * (plan["h_rigid"] / p.h) ** 3, rel=1e-12)
    # a plate with min(La, Lb) <= 25 mm used to be refused at the fixed 5 mm point; now the plan stays inside
    small = load_case("paper", ["baseplate.La=40e-3", "baseplate.Lb=24e-3", "joint.xi=20e-3", "joint.zeta=12e-3"])
    assert studies.thickness_plan(small)["h_rigid"] < 24e-3 / 5


def test_thickness_branches_are_tracked():
    case = load_case("paper", CHEAP)
    hs = studies.thickness_plan(case, n_reduced=6)["reduced"]
    sweep = studies.thickness_sweep(case, hs)["reduced"]
    by = {}
    for b in sweep["branches"]:
        by.setdefault(b["label"], []).append(b)
    # an n = 2 disk mode exerts no net force or moment on the hub: it is the same at every thickness,
    # so its tracked branch must be flat (sorting frequencies would not guarantee this at a crossing)
    rotor02 = sweep["rotor_hz"][sweep["rotor_labels"].index("(0,2) disk standing")]
    for b in by["(0,2) disk standing"]:
        assert all(f == pytest.approx(rotor02, rel=1e-9) for f in b["hz"])
    assert all(f is not None for b in sweep["branches"] for f in b["hz"][:len(hs)])
    # thickest plate (179 x the supports' stiffness) vs rigid base: measured 2.7e-4 %
    assert studies.rigid_limit_error_pct(sweep) < 1e-3


def test_pivot_theorem_only_for_doubly_symmetric_edges():
    assert studies.doubly_symmetric("CCCC") and studies.doubly_symmetric("SFSF")
    assert not studies.doubly_symmetric("CSCF") and not studies.doubly_symmetric("CCCS")
    sym = load_case("paper", CHEAP)
    # doubly symmetric: a centre foot decouples axial and rocking exactly (round-off level)
    assert studies.pivot_coupling(sym, "reduced")["coupling_centre"] < 1e-15
    asym = load_case("paper", CHEAP + ["baseplate.edges=CCCF"])
    # one free edge: the centre is no symmetry point and a centre foot couples them strongly
    # (measured 0.174 of the energy in the worst mode; 0.1 separates "coupled" from round-off by 14 decades)
    c = studies.pivot_coupling(asym, "reduced")["coupling_centre"]
    assert 0.1 < c < 0.5
