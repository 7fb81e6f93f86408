"""Frequency tables: reference matching (split pairs), exact values, the five renderings."""
import csv
import io
import json

import pytest

from diskxval import load_case
from diskxval.compare.run import compare_modes
from diskxval.compare.tables import attach_reference, reference_slots
from toys import annulus_frequency, annulus_modes


@pytest.fixture(scope="module")
def case():
    return load_case("paper")


@pytest.fixture(scope="module")
def cmp(case):
    a = annulus_modes(case, model="reduced")
    b = annulus_modes(case, angle=0.3, freq_scale=1.02, model="fem")
    return compare_modes(a, b, case)


def _row(f, n, s, part="disk"):
    lab = {"n": n, "s": s, "plate_mn": None, "part": part, "whirl": "standing", "label": ""}
    return {"f_a": f, "f_b": f, "lab_a": lab, "lab_b": lab}


def test_split_pair_row_matches_two_modes_in_frequency_order(case):
    slots = reference_slots(case.reference, "full")
    # Table 4 flexible: rocking [414, 417] is two slots; four scalar rows: (0,2) and (0,3) pairs count twice
    assert sorted(s["freq"] for s in slots if s["label"] == "Rocking") == [414.0, 417.0]
    rows = [_row(416.9, 1, 0), _row(414.2, 1, 0), _row(401.0, 0, 0), _row(585.0, 0, 1), _row(1200.0, 0, 0)]
    n = attach_reference(rows, case.reference, "full", 0.25)
    # the lower rocking mode gets 414, the upper 417 (least total relative difference), the axial 402,
    # the out-of-phase mode (one nodal circle) 583; the 1200 Hz mode is > 25 % from any (0,0) row
    assert [r.get("analytical") for r in rows] == [417.0, 414.0, 402.0, 583.0, None]
    assert n == 4


def test_table3a_values_attached_at_rest_only(case, cmp):
    rows = cmp.rows()
    by = {r["label"]: r for r in rows}
    # toy (0,0) at 430 Hz takes the paper's (0,0) row 443/448/450; toy (0,1) pair at 540 Hz takes 425/427/418
    assert (by["(0,0) disk"]["analytical"], by["(0,0) disk"]["fem"], by["(0,0) disk"]["experiment"]) == (
        443.0, 448.0, 450.0)
    assert [r["experiment"] for r in rows if r["label"] == "(0,1) disk standing"] == [418.0, 418.0]
    # the toy's (0,2) pair is at 960 Hz, 43 % from the paper's 543: not attached
    assert all(r["analytical"] is None for r in rows if r["label"] == "(0,2) disk standing")
    spinning = compare_modes(annulus_modes(case, 500.0), annulus_modes(case, 500.0, angle=0.1), case)
    assert all(r["analytical"] is None for r in spinning.rows())   # Table 3 numbers are for 0 rpm


def test_exact_values_by_label_and_callable(cmp):
    exact = {"(0,0) disk": 430.0}
    rows = cmp.rows(exact=exact)
    r = next(r for r in rows if r["label"] == "(0,0) disk")
    # toy a is exact (0 %), b carries the imposed +2 %
    assert r["error_exact_a_pct"] == pytest.approx(0.0, abs=1e-9)
    assert r["error_exact_b_pct"] == pytest.approx(2.0, abs=1e-9)
    rows = cmp.rows(exact=lambda d: annulus_frequency(d["n"], d["s"]))
    assert max(abs(r["error_exact_b_pct"] - 2.0) for r in rows) < 1e-9


def test_renderings(cmp):
    text = cmp.table()
    assert text.splitlines()[0] == "reduced vs fem: system disk, 0 rpm"
    assert len(text.splitlines()) == 3 + 14                    # title, header, rule, one line per pair
    md = cmp.table("md").splitlines()
    assert md[2].startswith("| mode | reduced [Hz] | fem [Hz]") and len(md) == 4 + 14
    tex = cmp.table("tex")
    assert r"\toprule" in tex and r"(reduced - fem)/fem [\%]" in tex
    rows = list(csv.DictReader(io.StringIO(cmp.table("csv"))))
    # (reduced - fem)/fem with fem = 1.02 x reduced: 1/1.02 - 1 = -1.96 % (csv keeps 6 digits)
    assert len(rows) == 14 and float(rows[0]["error_pct"]) == pytest.approx(100 * (1 / 1.02 - 1), abs=1e-4)
    js = json.loads(cmp.table("json"))
    assert len(js) == 14 and js[0]["mac"] == pytest.approx(1.0, abs=1e-9)
    with pytest.raises(ValueError, match="fmt"):
        cmp.table("html")


def test_only_the_reference_columns_a_source_fills_are_shown(cmp):
    from diskxval.compare.tables import render
    rows = cmp.rows(reference=False)
    for r in rows:   # a modal test fills only the experiment column (measured.correlation.fill_experiment)
        r.update(experiment=(r["f_b"] or r["f_a"]) * 1.01, ref_source="test")
    head = render(rows, "text").splitlines()[0]
    assert "test exp. [Hz]" in head and "analyt." not in head and "FEM" not in head
    # ... with each row's value (1.01 x its frequency, to the Hz) in it; the CSV keeps every column
    shown = [r for r in rows if not r.get("out_of_band")]
    lines = render(rows, "text").splitlines()[2:2 + len(shown)]
    assert all(f"{r['experiment']:.0f}" in line.split() for r, line in zip(shown, lines))
    assert render(rows, "csv").splitlines()[0].split(",")[14:17] == ["analytical", "fem", "experiment"]
