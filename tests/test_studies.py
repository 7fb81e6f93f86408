"""Case-driven studies: the plate's stiffness under the foot, the thickness plan, tracked thickness branches,
and when the pivot statement is a theorem; the thickness and pivot points through the sweep engine equal
direct solves."""
import numpy as np
import pytest

from diskxval.case import load_case
from diskxval.workflows import studies

CHEAP = ["reduced.radial=3", "reduced.plate_modes=16"]


def test_foot_stiffness_is_the_plate_point_stiffness():
    # simply supported square plate, central point load: w = alpha P a^2 / D, alpha = 0.01160
    # (Timoshenko & Woinowsky-Krieger, Table 8); the table's 4 digits limit the agreement to ~5e-4
    # fixed plate size: "auto" would size the thicker plate's basis anew, and the h^3 law holds for one basis
    case = load_case("paper", ["baseplate.edges=SSSS", "baseplate.La=60e-3", "baseplate.Lb=60e-3",
                               "joint.xi=30e-3", "joint.zeta=30e-3", "joint.foot=0.0", "reduced.plate_modes=40"])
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


# ----------------------------------------------------------------------------- the studies through the sweep engine
CHEAP_FE = CHEAP + ["fem.mesh_size=6e-3", "fem.n_modes=12"]


def _direct_pairs(case, h):
    """FE pairs at thickness ``h`` solved here, without the engine: ``[(reduced mode's eigenfrequency, FE Hz)]``
    (a pair's own ``freq_a`` is that of the rotated reduced vector when a cluster was combined)."""
    from diskxval.compare.models import build_model
    from diskxval.compare.run import compare_modes
    c = case.with_overrides([f"baseplate.h={h!r}"])
    red = build_model(c, "full", "reduced").solve(0.0)
    fe = build_model(c, "full", "fem").solve(0.0)
    return [(float(red.frequency_hz[p.a_index]), p.freq_b) for p in compare_modes(red, fe, c).pairs]


def test_thickness_fe_points_through_the_engine_are_the_direct_pairs():
    case = load_case("paper", CHEAP_FE)
    plan = studies.thickness_plan(case, n_reduced=6, n_fem=3)
    sweep = studies.thickness_sweep(case, plan["reduced"], plan["fem"])
    red, fe = sweep["reduced"], sweep["fem"]
    assert fe["thickness_m"] == sorted(plan["fem"])       # the FE ran at exactly the plan's thicknesses
    h_red = np.array(red["thickness_m"])
    n_checked = 0
    for q, h in enumerate(fe["thickness_m"]):
        pairs = _direct_pairs(case, h)
        k = int(np.argmin(np.abs(h_red - h)))
        for b_red, b_fe in zip(red["branches"], fe["branches"]):
            f_red, f_fe = b_red["hz"][k], b_fe["hz"][q]
            # the branch's reduced mode at h (the tracker solved h to an ulp: 1e-9 finds it, far below the
            # 1e-3 gap between distinct modes here) and the FE mode it pairs with in a direct comparison;
            # the same solves, so the FE value agrees to round-off (1e-12)
            partners = [fb for fa, fb in pairs if abs(fa - f_red) <= 1e-9 * f_red]
            assert (f_fe is None) == (not partners)
            if f_fe is not None:
                assert min(abs(f_fe - fb) for fb in partners) <= 1e-12 * f_fe
                n_checked += 1
            # the 12 FE modes reach past 1.9 kHz at every thickness here: a branch below 1.5 kHz has a partner
            assert f_fe is not None or f_red > 1500
    assert n_checked >= 2 * len(red["branches"])   # not a test of nothing: most points carry an FE value


def test_pivot_through_the_engine_is_the_direct_coupling():
    from diskxval.compare.models import build_model
    case = load_case("paper", CHEAP_FE)
    p = case.baseplate
    centre = case.with_overrides([f"joint.xi={p.La / 2!r}", f"joint.zeta={p.Lb / 2!r}"])
    rows = studies.pivot_couplings(case, [6000.0, 0.0])
    assert [(r["model"], r["speed_rpm"]) for r in rows] == [("reduced", 0.0), ("reduced", 6000.0),
                                                              ("fem", 0.0), ("fem", 6000.0)]
    for r in rows:
        for foot, c in (("centre", centre), ("case", case)):
            direct = studies.coupling_measure(build_model(c, "full", r["model"]).solve(r["speed_rpm"]))
            # same solve, every mode: equal to round-off (1e-12 relative; the centre foot's values are
            # round-off themselves, 1e-13 and below, so absolutely within 1e-15 of each other)
            assert r[f"coupling_{foot}"] == pytest.approx(direct, rel=1e-12, abs=1e-15)
        assert r["coupling_case"] > 1e-3 > 1e-6 > r["coupling_centre"]   # the foot off centre does couple


def test_docstring_examples():
    import doctest
    res = doctest.testmod(studies)
    # every example runs (attempted > 0) and none fails: they are the studies' documentation
    assert res.attempted > 0 and res.failed == 0
