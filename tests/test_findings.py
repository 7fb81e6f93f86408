"""Reference matching with conditions, computed findings, the reading of the Ritz column, missing values.

All on the reduced model (cheap): findings are a function of table rows and the case, so comparing the
reduced model with itself gives rows whose 'converged' values are the exact annulus (disk) or the model.
"""
import dataclasses
import math

import pytest

from diskxval.compare.models import build_model
from diskxval.compare.run import compare_modes
from diskxval.compare.tables import condition_mismatches, match_reference, no_negative_zero
from diskxval.case import CaseError, load_case
from diskxval.workflows import findings, studies

CHEAP = ["reduced.radial=4", "reduced.plate_modes=16"]


def _rows(case, system):
    m = build_model(case, system, "reduced").solve(0.0)
    return compare_modes(m, m, case).rows(studies.exact_for(case, system))


def test_missing_values_fail_never_dropped():
    # a reference row without a matching mode is None: the check value must be NaN (which fails), not 0.2
    assert math.isnan(studies.max_abs([None, None, 0.2]))
    assert math.isnan(studies.max_abs([]))
    assert studies.max_abs([0.1, -0.3]) == 0.3
    assert studies.worst([0.1, -0.3, 0.2]) == -0.3 and studies.worst([0.1, None]) is None
    assert no_negative_zero(format(-0.001, "+.2f")) == "0.00" and no_negative_zero("-0.10") == "-0.10"


def test_all_clamped_reference_not_attached_to_another_plate():
    ccc = load_case("paper", CHEAP)
    # another plate drops the paper's reference (tests/test_reference_drive.py); carried over by hand here,
    # the conditions still keep its CCCC rows off the SSSS plate
    sss = dataclasses.replace(load_case("paper", CHEAP + ["baseplate.edges=SSSS"]), reference=ccc.reference)
    assert condition_mismatches(sss.reference, {"system": "base"}, sss) == [("baseplate.edges", "CCCC", "SSSS")]
    assert condition_mismatches(sss.reference, {"system": "disk"}, sss) == []   # the disk has no plate
    clamped = {r["paper_label"]: r["analytical"] for r in _rows(ccc, "base") if r["paper_label"]}
    assert clamped["(1,1)"] == 972.0                          # Table 3(b) on the CCCC plate it belongs to
    rows = _rows(sss, "base")
    assert not any(r["paper_label"] for r in rows)             # never beside the SSSS plate
    found = findings.coverage_findings(sss, "base", rows)
    assert [f["rule"] for f in found] == ["conditions"] and len(found[0]["rows"]) == 4   # the 4 rows of 3(b)
    assert "baseplate.edges = CCCC" in found[0]["text"] and "SSSS" in found[0]["text"]


def test_findings_follow_the_numbers():
    case = load_case("paper", CHEAP)
    rows = _rows(case, "disk")
    fs = {(f["rule"], f["label"], f["column"]): f for f in findings.row_findings(case, "disk", rows)}
    # E = 2.5 GPa: exact (0,1) 427.84 Hz; the paper's Ritz 425 Hz is 0.66 % below it (> 0.5 % margin)
    f = fs[("ritz_bound", "(0,1)", "analytical")]
    assert f["dev_pct"] == pytest.approx(100 * (425 / 427.84 - 1), abs=0.01)   # exact value to 2 decimals
    assert fs[("agreement", "(0,1)", "analytical")]["verdict"] == "agrees"     # within 1 %
    assert fs[("agreement", "(0,3)", "fem")]["verdict"] == "disagrees"         # 994 vs 1008.4: -1.4 %
    # changing a case field changes the findings: at E = 2.4 GPa (0,1) is 419.2 Hz, below 425: no bound
    soft = dataclasses.replace(load_case("paper", CHEAP + ["disk.E=2.4e9"]), reference=case.reference)  # by hand
    fs2 = findings.row_findings(soft, "disk", _rows(soft, "disk"))
    assert not [f for f in fs2 if f["rule"] == "ritz_bound" and f["label"] == "(0,1)"]
    f01 = next(f for f in fs2 if f["rule"] == "agreement" and f["label"] == "(0,1)" and f["column"] == "analytical")
    assert f01["dev_pct"] == pytest.approx(100 * (425 / (427.84 * math.sqrt(2.4 / 2.5)) - 1), abs=0.01)


def test_no_reference_rows_no_findings():
    case = load_case("hdd35", ["reduced.plate_modes=16", "reduced.radial=4"])
    assert not studies.has_reading(case) and case.reference == {}
    assert findings.row_findings(case, "disk", _rows(case, "disk")) == []
    with pytest.raises(CaseError, match="no reference rows"):
        studies.paper_reading(case)


def test_reading_of_the_analytical_column():
    pr = studies.paper_reading(load_case("paper"))
    assert pr["case"] == "paper-fit" and pr["column"] == "analytical"
    by = {(r["table"], r["system"], r["label"], r["paper_hz"]): r for r in pr["rows"]}
    # paper-fit's measured reading (docs/reduced.md): (0,1) 426.76 Hz vs 425, +0.415 %
    assert by[("3a", "disk", "(0,1)", 425.0)]["error_pct"] == pytest.approx(0.415, abs=0.002)
    # the 2-mode plate has no (1,2) mode: kept as missing, so a check over table 3b would fail
    assert by[("3b", "base", "(1,2)", 2596.0)]["ours_hz"] is None
    t34 = [r["error_pct"] for r in pr["rows"] if r["table"] in ("3a", "4")]
    assert studies.max_abs(t34) == pytest.approx(0.415, abs=0.002)
    assert math.isnan(studies.max_abs([r["error_pct"] for r in pr["rows"]]))
    out = findings.reading_findings(load_case("paper"), pr, 1.0)
    verdict = {f["table"]: f["verdict"] for f in out}
    assert verdict == {"3a": "reproduces", "3b": "does not reproduce", "4": "reproduces"}


def test_one_matching_rule_for_a_single_model():
    case = load_case("paper-fit")
    m = build_model(case, "full", "reduced").solve(0.0)
    table = [{"f_a": float(m.frequency_hz[i]), "f_b": None, "lab_a": m.mode_dict(i), "lab_b": None}
             for i in range(len(m))]
    matched = match_reference(table, case.reference, "full", case.compare.freq_tol, case)
    rocking = [table[j]["f_a"] for s, j in matched if s["label"] == "Rocking"]
    # the split pair [414, 417] takes the two (0,1) modes in frequency order (measured 414.89, 417.75)
    assert rocking == sorted(rocking) and rocking[0] == pytest.approx(414.89, abs=0.01)


def test_docstring_examples_run():
    # the examples in the docstrings of the modules this file covers are part of their documentation
    import doctest
    for mod in (findings, studies):
        res = doctest.testmod(mod)
        assert res.failed == 0 and res.attempted >= 2, mod.__name__


def _test_cor(rows):
    """A stand-in Correlation: one test mode per (test, reduced, FE) triple, paired with both models."""
    from types import SimpleNamespace as NS
    from diskxval.modes import ModeLabel
    labels = [ModeLabel(k, 0, "standing", "disk", None) for k in range(len(rows))]
    red = NS(pairs=[NS(a_index=k, b_index=k, freq_a=t, freq_b=r) for k, (t, r, _) in enumerate(rows)],
             modes_b=NS(labels=labels), modes_a=NS(system="full", frequency_hz=[t for t, _, _ in rows]))
    fem = NS(pairs=[NS(a_index=k, b_index=k, freq_a=t, freq_b=f) for k, (t, _, f) in enumerate(rows)])
    return NS(comparisons={"reduced": red, "fem": fem})


def test_test_findings_say_whose_difference_it_is():
    # (test, reduced, FE) [Hz]; the rule's thresholds are AGREE_PCT = 1 % and SHARED_FRACTION = 0.5
    rows = [(1000.0, 1005.0, 1004.0),   # both within 1 %                                  -> agrees
            (1000.0, 962.0, 960.0),     # both -4 %, |red - FE| 0.2 % <= 0.5 x 4 %         -> case properties
            (1000.0, 1040.0, 1002.0),   # FE +0.2 %, reduced +4 %: the reduction's         -> reduction
            (1000.0, 1010.0, 1040.0),   # reduced nearer than FE, models 2.9 % apart      -> mixed
            (3000.0, 2000.0, 2000.0)]   # above the band: not judged
    f = findings.test_findings(_test_cor(rows), band_hz=2000.0)
    assert [x["verdict"] for x in f] == ["agrees", "case properties", "reduction", "mixed"]
    # the numbers a finding carries are (model - test)/test and (reduced - FE)/FE, in per cent
    assert f[1]["dev_reduced_pct"] == pytest.approx(-3.8, abs=1e-12)
    assert f[1]["dev_fem_pct"] == pytest.approx(-4.0, abs=1e-12)
    assert f[1]["gap_pct"] == pytest.approx(100 * 2 / 960, rel=1e-12)
    lines = findings.summarise(f)
    assert len(lines) == 4 and all(line.startswith("full, test: ") for line in lines)
    assert "on 1 mode: (0,1) disk standing at 1000 Hz (reduced -3.8 %, FE -4.0 %)" in lines[1]


def test_a_test_mode_paired_with_one_model_only_is_not_judged():
    cor = _test_cor([(1000.0, 1005.0, 1004.0), (1200.0, 1100.0, 1100.0)])
    cor.comparisons["fem"].pairs.pop()  # the FE found no partner for the second test mode
    assert [x["test_index"] for x in findings.test_findings(cor)] == [0]


def test_test_findings_print_no_negative_zero():
    # (FE - test)/test = -0.004 % rounds to zero: printed as 0.0 / 0.00, never -0.0
    f = findings.test_findings(_test_cor([(2500.0, 2499.9, 2499.9)]))
    line = findings.summarise(f)[0]
    assert "(reduced 0.0 %, FE 0.0 %)" in line and "-0.0" not in line and "-0.00" not in f[0]["text"]
