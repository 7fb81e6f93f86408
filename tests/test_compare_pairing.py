"""Pairing of two mode sets: repeated modes, invariances, unmatched modes, cluster-size mismatch."""
import dataclasses
import json
import math

import numpy as np
import pytest

from diskxval import load_case
from diskxval.compare.run import compare_modes
from toys import annulus_modes


@pytest.fixture(scope="module")
def case():
    return load_case("paper")


def _quarter_turn(n):
    # rotate every cos/sin pair by n*alpha = 45 degrees: each FE vector is then exactly half cos, half sin
    return math.pi / (4 * n)


def test_rotated_pairs_fail_per_vector_but_pair_by_cluster(case):
    a = annulus_modes(case, model="reduced")
    b = annulus_modes(case, angle=_quarter_turn, freq_scale=1.01, model="fem")
    # per-vector MAC (no clusters): each rotated vector has MAC cos^2(45 deg) = 0.5 with either partner,
    # below the 0.6 floor, so all 10 modes of the 5 pairs (n >= 1) stay unpaired; only the 2 n = 0 modes pair
    per_vector = compare_modes(a, b, case, cluster_tol=0.0)
    assert len(per_vector.pairs) == 2
    assert max(u["best_mac"] for u in per_vector.unpaired) == pytest.approx(0.5, abs=1e-3)
    # with clusters every mode pairs, MAC 1 after Procrustes, frequency error exactly the imposed 1 %
    # as (a - b)/b = 1/1.01 - 1 (a judged against b)
    cmp = compare_modes(a, b, case)
    assert len(cmp.pairs) == len(a) == 14 and not cmp.unpaired
    assert min(p.mac for p in cmp.pairs) == pytest.approx(1.0, abs=1e-9)
    assert all(p.error_pct == pytest.approx(100 * (1 / 1.01 - 1), abs=1e-9) for p in cmp.pairs)
    # raw (unrotated) MAC of the rotated members really was ~0.5, i.e. the rotation did the work
    assert max(p.mac_raw for p in cmp.pairs if p.rotated) == pytest.approx(0.5, abs=1e-3)


def _replace(modes, order=None, factors=None):
    m = modes if order is None else modes.select(order)
    if factors is not None:
        m = dataclasses.replace(m, vectors=m.vectors * factors[None, :])
    return m


@pytest.mark.parametrize("speed", [0.0, 3000.0])
def test_invariant_to_permutation_scaling_and_phase(case, speed):
    a = annulus_modes(case, speed, model="reduced")
    b = annulus_modes(case, speed, angle=0.3, freq_scale=lambda n, s: 1 + 0.01 * n + 0.02 * s, model="fem")
    ref = compare_modes(a, b, case)
    rng = np.random.default_rng(3)
    perm = rng.permutation(len(b))
    fac = rng.uniform(0.1, 10, len(b)) * np.exp(1j * rng.uniform(-np.pi, np.pi, len(b)))
    alt = compare_modes(a, _replace(b, perm, fac), case)
    key = lambda c: sorted((p.a_index, round(p.mac, 9), round(p.error_pct, 9)) for p in c.pairs)
    # the same a modes pair with the same MAC and error whatever b's order, scale and complex phase
    assert key(alt) == key(ref)
    assert len(ref.pairs) == 14
    if speed > 0:
        # travelling waves are distinct (no degeneracy): each b index maps through the permutation exactly
        inv = {int(j): i for i, j in enumerate(perm)}
        assert sorted((p.a_index, perm[p.b_index]) for p in alt.pairs) == sorted(
            (p.a_index, p.b_index) for p in ref.pairs)
        assert inv  # (permutation used)
        # complex gyroscopic shapes pair without rotation, MAC 1 to round-off
        assert min(p.mac_raw for p in ref.pairs) == pytest.approx(1.0, abs=1e-9)


def test_unmatched_family_is_reported_not_dropped(case):
    a = annulus_modes(case, model="reduced")
    b = annulus_modes(case, angle=0.2, model="fem", drop=[(2, 0)])      # FE misses the (0,2) pair
    cmp = compare_modes(a, b, case)
    # every mode is accounted for: paired or listed unpaired with a reason
    assert len(cmp.pairs) + sum(u["side"] == "a" for u in cmp.unpaired) == len(a)
    assert len(cmp.pairs) + sum(u["side"] == "b" for u in cmp.unpaired) == len(b)
    miss = [u for u in cmp.unpaired if u["side"] == "a"]
    assert [u["label"] for u in miss] == ["(0,2) disk standing"] * 2
    # the nearest b modes (540 and 1310 Hz) are 44 % and 27 % away from 960 Hz, beyond freq_tol = 25 %
    assert all(u["reason"] == "no fem mode within freq_tol = 0.25" for u in miss)
    # with a looser tolerance the reason becomes the shape: only the (1,2) family shares n = 2, and the toy's
    # radial profiles R_0, R_1 overlap weakly (MAC 0.041), far below the floor
    loose = compare_modes(a, b, case, freq_tol=0.6)
    miss = [u for u in loose.unpaired if u["side"] == "a"]
    assert len(miss) == 2 and max(u["best_mac"] for u in miss) == pytest.approx(0.0408, abs=1e-3)
    assert {b.labels[u["best_index"]].text for u in miss} == {"(1,2) disk standing"}
    assert all("mac_floor" in u["reason"] for u in miss)
    assert cmp.summary["n_unpaired_a"] == 2
    # and the table shows them, with the missing side blank
    assert cmp.table().count("unpaired:") == 2
    d = cmp.to_dict()
    json.dumps(d)
    assert {"a", "b", "mac", "error_pct"} <= set(d["pairs"][0]) and len(d["unpaired"]) == 2


def test_split_pair_against_degenerate_pair(case):
    a = annulus_modes(case, model="reduced")
    b = annulus_modes(case, angle=_quarter_turn, model="fem")
    # split b's (0,1) pair by 3 %, beyond cluster_tol = 2 %: a has a 2-cluster, b two singletons
    lam = b.eigenvalues.copy()
    lam[2] *= 1.03
    b = dataclasses.replace(b, eigenvalues=lam)
    cmp = compare_modes(a, b, case)
    assert not cmp.unpaired and len(cmp.pairs) == 14
    fam = sorted((p for p in cmp.pairs if p.freq_b > 540 * 0.99 and p.freq_b < 540 * 1.04), key=lambda p: p.freq_b)
    assert len(fam) == 2
    # a's degenerate basis is rotated onto each b vector: MAC 1 for both, the second found among leftovers
    assert [p.stage for p in fam] == ["cluster", "leftover"]
    assert min(p.mac for p in fam) == pytest.approx(1.0, abs=1e-9)
    # frequency errors are the imposed ones, (a - b)/b: 0 % and 1/1.03 - 1 = -2.91 %
    assert [round(p.error_pct, 9) for p in fam] == [0.0, round(100 * (1 / 1.03 - 1), 9)]


def test_symmetric_and_validates_inputs(case):
    a = annulus_modes(case, model="reduced")
    b = annulus_modes(case, angle=0.5, freq_scale=0.97, model="fem")
    ab, ba = compare_modes(a, b, case), compare_modes(b, a, case)
    assert len(ab.pairs) == len(ba.pairs) == 14
    # swapping sides flips the sign of the error (a - b)/b: +3.09 % (1/0.97 - 1) one way, -3 % the other
    assert ab.pairs[0].error_pct == pytest.approx(100 * (1 / 0.97 - 1), abs=1e-9)
    assert ba.pairs[0].error_pct == pytest.approx(-3.0, abs=1e-9)
    with pytest.raises(ValueError, match="speeds differ"):
        compare_modes(a, annulus_modes(case, 100.0), case)


def test_aligned_b_turns_a_rotated_pair_onto_a():
    # the "FE" annulus turned by pi/8: its n = 2 pair is rotated by pi/4 against the reduced one, so the
    # best single FE member has MAC cos^2(pi/4) = 0.5; the aligned combination matches to round-off
    from diskxval.compare.mac import mac_matrix as mac
    from diskxval.compare.run import compare_modes
    from toys import annulus_modes
    from diskxval import load_case
    case = load_case("paper")
    a = annulus_modes(case, model="reduced")
    b = annulus_modes(case, angle=np.pi / 8, model="fem")
    cmp = compare_modes(a, b, case)
    pair = next(p for p in cmp.pairs if p.rotated == "b" and a.labels[p.a_index].n == 2)
    obs_a = cmp.grid.observe(a.select([pair.a_index]))
    raw = float(mac(obs_a, cmp.grid.observe(b.select([pair.b_index])))[0, 0])
    aligned = float(mac(obs_a, cmp.grid.observe(cmp.aligned_b(pair)))[0, 0])
    assert aligned > 1 - 1e-9
    assert abs(raw - 0.5) < 1e-6


def test_unpaired_reasons_name_the_sides():
    # a mode with no counterpart in band is explained in the caller's words, for every kind of reason
    import numpy as np
    from diskxval.compare.pairing import pair_observed
    A, B = np.eye(3), np.eye(3)[:, [0, 2]]
    res = pair_observed(A, [10.0, 15.0, 20.0], B, [10.0, 20.0], names=("reduced", "fem"), freq_tol=0.6)
    (u,) = res.unpaired
    assert u["index"] == 1 and u["reason"] == "best MAC 0.00 with fem mode 0 < mac_floor = 0.6"
    far = pair_observed(A, [10.0, 15.0, 20.0], B, [10.0, 20.0], names=("reduced", "fem"), freq_tol=0.1)
    assert far.unpaired[0]["reason"] == "no fem mode within freq_tol = 0.1"
