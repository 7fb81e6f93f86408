"""Integration: the real reduced and FE models of the paper system, compared through compare/.

The full system runs at a 2.5 mm FE mesh (Argyris), where the two models agree to 0.012 % (measured);
the disk and base checks use a 3 mm mesh to stay fast.
"""
import json

import numpy as np
import pytest

from diskxval import fem
from diskxval import reduced
from diskxval.compare.run import compare_modes
from diskxval.compare.tracking import track
from diskxval import load_case


@pytest.fixture(scope="module")
def case():
    return load_case("paper", overrides=["fem.mesh_size=3e-3"])


@pytest.fixture(scope="module")
def full_case():
    return load_case("paper", overrides=["fem.mesh_size=2.5e-3"])   # ~10k FE DOFs, ~1 s


def test_full_system_at_rest_reduced_and_fe_agree(full_case):
    case = full_case
    a, b = reduced.build(case, "full").solve(0.0), fem.build(case, "full").solve(0.0)
    cmp = compare_modes(a, b, case)
    # every reduced mode FE also computed (up to ~3.1 kHz, 19 modes) finds its FE partner
    assert cmp.summary["n_unpaired_a"] == 0 and len(cmp.pairs) >= 15
    # same shapes (measured min MAC 0.9999988 after in-cluster rotation, so 1 - 1e-5) and frequencies
    # within 0.1 % (measured max 0.012 %, the (0,4) pair: Argyris at 2.5 mm is 1e-4 stiff; 0.1 % is the
    # bound test_paper_settings_are_converged guarantees for the reduced settings)
    assert min(p.mac for p in cmp.pairs) > 1 - 1e-5
    assert max(abs(p.error_pct) for p in cmp.pairs) < 0.1
    # no in-band FE mode is left: the "auto" basis holds every n reaching the 5 kHz band (n <= 8; the old fixed
    # n <= 4 left the (0,5) pair unpaired)
    assert {u["label"] for u in cmp.unpaired if not u["out_of_band"]} == set()
    # the mass-weighted observation space reproduces mass orthogonality: distinct in-band modes of either
    # model have AutoMAC < 1e-3 (measured ~4e-5 for both), so a MAC near 1 really means "same shape"
    assert cmp.summary["automac_offdiag_max_a"] < 1e-3 and cmp.summary["automac_offdiag_max_b"] < 1e-3
    # nothing silently dropped: every FE mode is paired or listed
    assert len(cmp.pairs) + sum(u["side"] == "b" for u in cmp.unpaired) == len(b)
    # the paper's flexible-base Table 4 values are attached, the split rocking pair in frequency order
    rows = [r for r in cmp.rows() if r["paper_label"] == "Rocking"]
    assert [r["analytical"] for r in rows] == [414.0, 417.0]
    json.dumps(cmp.to_dict())


def test_disk_system_matches_table3a_families(case):
    a, b = reduced.build(case, "disk").solve(0.0), fem.build(case, "disk").solve(0.0)
    cmp = compare_modes(a, b, case)
    rows = {r["paper_label"]: r for r in cmp.rows() if r["paper_table"] == "3a"}
    # all four Table 3(a) families found in both models and paired
    assert set(rows) == {"(0,0)", "(0,1)", "(0,2)", "(0,3)"} and all(r["kind"] == "pair" for r in rows.values())
    # each within 2 % of the paper's analytical value (E as printed; measured 0.67 %, 1.15 %, 0.84 % and
    # 1.57 % for (0,1), (0,0), (0,2), (0,3), both models alike: the paper's own Ritz reading differs)
    assert all(abs(r[k] / r["analytical"] - 1) < 0.02 for r in rows.values() for k in ("f_a", "f_b"))
    # and the two models agree with each other 100 times closer (measured <= 1.6e-4 at this 3 mm mesh)
    assert all(abs(r["f_a"] / r["f_b"] - 1) < 5e-4 for r in rows.values())


def test_reduced_campbell_tracks_without_losing_branches(case):
    mdl = reduced.build(case, "rotor")     # rigid base: 5x cheaper solves than "full", same gyroscopy
    tr = track(np.linspace(0, 6000, 7), mdl.solve, n_branches=8)
    # 8 branches requested, none lost (a lost branch would leave NaN), few solves (< 40)
    assert tr.n_branches >= 8 and np.isfinite(tr.freq).all()
    assert tr.settings["solves"] < 40
    # a cos/sin pair leaving its rest degeneracy is a tie, not a crossing: no crossing near 0 rpm
    assert tr.crossings and min(c.speed_rpm for c in tr.crossings) > 500.0
    # gyroscopic splitting: the (0,2) family separates by 2 x 2 x 100 Hz at 6000 rpm (stationary frame,
    # f_fwd - f_bwd = 2 n Omega / 2 pi): an exact identity of the Eulerian disk (docs/physics.md 3.3),
    # measured to 1e-14, so 1e-9 (round-off of the eigen-solver)
    k = [b for b in range(tr.n_branches) if tr.labels[b][-1].startswith("(0,2) disk")]
    split = abs(tr.freq[k[0], -1] - tr.freq[k[1], -1])
    assert split == pytest.approx(400.0, rel=1e-9)


def test_base_system_matches_table3b_by_plate_mn(case):
    a, b = reduced.build(case, "base").solve(0.0), fem.build(case, "base").solve(0.0)
    cmp = compare_modes(a, b, case)
    rows = {r["paper_label"]: r for r in cmp.rows() if r["paper_table"] == "3b"}
    # all four Table 3(b) rows attach by half-wave counts (m, n), not by frequency order: both models put
    # (1,2) below (3,1) (about 2320 < 2580 Hz) while the paper's FEM column has it above (2280 > 2220)
    assert set(rows) == {"(1,1)", "(2,1)", "(3,1)", "(1,2)"}
    assert all(r["kind"] == "pair" and r["mac"] > 0.99 for r in rows.values())
    # the clamped (1,1) plate mode: both models within 0.2 % of the paper's 972 Hz (CCCC, DESIGN 3.5;
    # measured 970.8 Hz, -0.12 %: the paper prints 3 digits of its own approximation) ...
    assert abs(rows["(1,1)"]["f_a"] / 972.0 - 1) < 2e-3 and abs(rows["(1,1)"]["f_b"] / 972.0 - 1) < 2e-3
    # ... and within 1e-4 of each other for every Table 3(b) row (measured <= 1e-5)
    assert all(abs(r["f_a"] / r["f_b"] - 1) < 1e-4 for r in rows.values())
