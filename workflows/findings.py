"""Findings about a case's reference columns, computed from this run's numbers by stated rules.

Nothing here is fixed prose: each finding is one rule applied to one reference value (or one group
of rows), with its threshold and the numbers it used, and its sentence is generated from them.
``validate`` prints the sentences and writes the dicts to ``results.json`` (``findings``).

Rules (thresholds are module constants, quoted in every finding):

* ``agreement`` — a reference value agrees with this run's converged value (the exact solution
  where one exists, else the FE) when ``|ref - converged| / converged <= AGREE_PCT``; otherwise
  it disagrees by that much (signed: positive = the reference is higher).
* ``ritz_bound`` — for a column the case declares an assumed-mode (Ritz) estimate
  (``reference.ritz_columns``): a Ritz value is an upper bound of the exact eigenvalue of the
  model it discretises, so a value more than ``max(RITZ_MARGIN_PCT, 2 |reduced - FE| / FE)`` below
  the converged value of *this case's* model cannot come from this case's properties.
* ``conditions`` — reference rows whose conditions (``reference.conditions``, e.g. the plate edges)
  differ from the case's are not attached to any table (:func:`compare.tables.condition_mismatches`).
* ``unmatched`` — a reference row whose conditions hold but no mode of this run with its label lies
  within ``compare.freq_tol`` of it.
* ``reading`` — the reference's reading (``reference.reading``) reproduces a table when its largest
  ``|ours - ref| / ref`` over that table's Ritz values is within the check tolerance ``paper_fit_pct``.
* ``test`` — a measured mode paired (by MAC, on the test DOFs) with both models: both within
  ``AGREE_PCT`` of it ``agrees``; the two models closer to each other than ``SHARED_FRACTION`` of the
  FE's difference from the test share the difference (``case properties``: the drive or the test
  differs from the case, not the reduced model's approximation); otherwise the FE closer to the test
  (``reduction``: the reduced basis adds to the difference) or the reduced closer (``mixed``).
"""
from __future__ import annotations

from collections import Counter

from diskxval.compare.tables import REF_COLUMNS, condition_mismatches, no_negative_zero, reference_slots, reference_source

#: a reference value "agrees" with the converged value within this many percent
AGREE_PCT = 1.0
#: least margin [%] below the converged value before a Ritz value is called unreachable
RITZ_MARGIN_PCT = 0.5
#: the two models "share" a difference from the test when |reduced - FE| <= this fraction of |FE - test|
SHARED_FRACTION = 0.5


def _finding(rule, threshold, verdict, text, **data) -> dict:
    return {"rule": rule, "threshold": threshold, "verdict": verdict, "text": text, **data}


def _pct(x: float, digits: int = 1) -> str:
    """Signed percentage without a negative zero."""
    return no_negative_zero(f"{x:+.{digits}f}")


def _ref_name(source, col) -> str:
    return f"{source} {col}"


def row_findings(case, system: str, rows: list) -> list:
    """``agreement`` and ``ritz_bound`` findings for the reference values attached to ``rows``.

    Parameters
    ----------
    case : Case
    system : str
    rows : list of dict
        :func:`compare.tables.build_rows` output (reference and exact values attached).

    Returns
    -------
    list of dict
        One finding per (row, column): ``rule``, ``threshold`` [%], ``verdict``, ``text``, ``system``,
        ``table``, ``label``, ``column``, ``ref_hz``, ``converged_hz``, ``converged_from``, ``dev_pct``.
    """
    source = reference_source(case.reference)
    ritz = set(case.reference.get("ritz_columns", ()))
    out, seen = [], set()
    for r in rows:
        if not r.get("paper_label"):
            continue
        if r.get("exact"):
            conv, frm = r["exact"], "exact"
        elif r.get("f_b") is not None:
            conv, frm = r["f_b"], "FE"
        else:
            conv, frm = r["f_a"], "reduced"
        gap = (abs(r["f_a"] - r["f_b"]) / r["f_b"] * 100) if r.get("f_a") and r.get("f_b") else 0.0
        where = f"{system} Table {r['paper_table']} {r['paper_label']}"
        for col in REF_COLUMNS:
            v = r.get(col)
            key = (r["paper_table"], r["paper_label"], col, v)
            if v is None or key in seen:  # both members of a cos/sin pair carry the same value: one finding
                continue
            seen.add(key)
            dev = 100 * (v - conv) / conv
            base = dict(system=system, table=r["paper_table"], label=r["paper_label"], column=col, ref_hz=v,
                        converged_hz=conv, converged_from=frm, dev_pct=dev)
            name = _ref_name(source, col)
            if abs(dev) <= AGREE_PCT:
                out.append(_finding("agreement", AGREE_PCT, "agrees",
                                    f"{where}: {name} {v:g} Hz agrees with this run's {frm} {conv:.1f} Hz "
                                    f"({dev:+.2f} %, within {AGREE_PCT:g} %)", **base))
            else:
                out.append(_finding("agreement", AGREE_PCT, "disagrees",
                                    f"{where}: {name} {v:g} Hz differs from this run's {frm} {conv:.1f} Hz by "
                                    f"{dev:+.2f} % (more than {AGREE_PCT:g} %)", **base))
            margin = max(RITZ_MARGIN_PCT, 2 * gap)
            if col in ritz and dev < -margin:
                out.append(_finding("ritz_bound", margin, "unreachable",
                                    f"{where}: {name} {v:g} Hz lies {-dev:.2f} % below this run's converged "
                                    f"{conv:.1f} Hz ({frm}); a Ritz estimate is an upper bound of its model, so "
                                    f"this value was not computed with this case's properties (margin "
                                    f"{margin:.2f} %)", **base))
    return out


def coverage_findings(case, system: str, rows: list) -> list:
    """``conditions`` and ``unmatched`` findings: reference rows of ``system`` not attached, and why."""
    ref = case.reference
    if not ref:
        return []
    out = []
    skipped = [row for row in ref.get("rows", []) if row.get("system") == system
               and condition_mismatches(ref, row, case)]
    if skipped:
        mism = condition_mismatches(ref, skipped[0], case)
        what = ", ".join(f"{k} = {w}" for k, w, _ in mism)
        have = ", ".join(f"{k} = {h}" for k, _, h in mism)
        tables = sorted({str(row.get("table", "")) for row in skipped})
        out.append(_finding("conditions", None, "not attached",
                            f"{system}: {len(skipped)} {reference_source(ref)} rows (Table "
                            f"{', '.join(tables)}) hold for {what}; the case has {have}, so they are not "
                            "compared", system=system, rows=[row.get("label") for row in skipped],
                            conditions=[list(m) for m in mism]))
    slots = reference_slots(ref, system, case)
    want = Counter(s["row"] for s in slots)
    got = Counter(r["ref_row"] for r in rows if r.get("ref_row") is not None)
    tol = case.compare.freq_tol
    for k, n in want.items():
        if got.get(k, 0) < n:
            row = ref["rows"][k]
            out.append(_finding("unmatched", tol, "no mode",
                                f"{system} Table {row.get('table', '')} {row.get('label', '')}: "
                                f"{n - got.get(k, 0)} of {n} reference values have no mode of this run with the "
                                f"same label within freq_tol = {tol:g}", system=system,
                                table=row.get("table", ""), label=row.get("label", "")))
    return out


def reading_findings(case, reading: dict, tolerance_pct: float) -> list:
    """``reading`` findings: per table, whether ``reference.reading`` reproduces the Ritz column."""
    from .studies import max_abs
    source = reference_source(case.reference)
    checked = set(case.reference.get("reading_tables", ()))
    out = []
    for table in dict.fromkeys(r["table"] for r in reading["rows"]):
        rs = [r for r in reading["rows"] if r["table"] == table]
        err = max_abs([r["error_pct"] for r in rs])
        missing = [r["label"] for r in rs if r["ours_hz"] is None]
        ok = err == err and err <= tolerance_pct  # NaN (a missing mode) never reproduces
        worst = max((r for r in rs if r["error_pct"] is not None), key=lambda r: abs(r["error_pct"]), default=None)
        detail = (f"largest |ours - {source}| / {source} {err:.2f} %" if err == err else
                  f"no mode for {', '.join(missing)}" + (f"; largest difference {abs(worst['error_pct']):.2f} % "
                                                         f"({worst['label']})" if worst else ""))
        verdict = "reproduces" if ok else "does not reproduce"
        out.append(_finding("reading", tolerance_pct, verdict,
                            f"Table {table}: case {reading['case']} {verdict} the {source} {reading['column']} "
                            f"column ({len(rs)} values; {detail}; threshold {tolerance_pct:g} %)"
                            + ("" if table in checked else "; not among the tables the reading claims "
                               "(reference.reading_tables), so shown, not checked"),
                            table=table, max_abs_error_pct=err if err == err else None, missing=missing,
                            checked=table in checked))
    return out


def test_findings(cor, band_hz: float = float("inf")) -> list:
    """``test`` findings: per measured mode in band paired with both models, whose difference it is.

    Parameters
    ----------
    cor : measured.correlation.Correlation
        With ``reduced`` and ``fem`` comparisons (test = side ``a``).
    band_hz : float
        Test modes above it are not judged.

    Returns
    -------
    list of dict
        ``rule`` ``"test"``, ``threshold`` [%], ``verdict`` (``agrees``, ``case properties``,
        ``reduction``, ``mixed``), ``text``, ``system``, ``label`` (the reduced partner's), ``test_index``,
        ``test_hz``, ``reduced_hz``, ``fem_hz``, ``dev_reduced_pct``, ``dev_fem_pct`` (model vs test),
        ``gap_pct`` ((reduced - FE)/FE).

    Example
    -------
    >>> from types import SimpleNamespace as NS
    >>> from diskxval.modes import ModeLabel
    >>> lab = NS(labels=[ModeLabel(0, 1, "standing", "disk", None)])
    >>> test = NS(system="disk", frequency_hz=[400.0])
    >>> red = NS(pairs=[NS(a_index=0, b_index=0, freq_a=400.0, freq_b=392.0)], modes_b=lab, modes_a=test)
    >>> fem = NS(pairs=[NS(a_index=0, b_index=0, freq_a=400.0, freq_b=392.4)])
    >>> [f["verdict"] for f in test_findings(NS(comparisons={"reduced": red, "fem": fem}))]
    ['case properties']
    """
    red, fem = cor.comparisons["reduced"], cor.comparisons["fem"]
    test = red.modes_a
    by_test = {p.a_index: p for p in fem.pairs}
    out = []
    for p in red.pairs:
        q = by_test.get(p.a_index)
        ft = float(test.frequency_hz[p.a_index])  # measured, also inside a rotated test cluster
        if q is None or ft > band_hz:
            continue
        fr, ff, system = p.freq_b, q.freq_b, test.system
        dr, df, gap = 100 * (fr - ft) / ft, 100 * (ff - ft) / ft, 100 * (fr - ff) / ff
        label = red.modes_b.labels[p.b_index].text
        where = f"{system} {label} (test {ft:.1f} Hz)"
        if max(abs(dr), abs(df)) <= AGREE_PCT:
            verdict, what = "agrees", f"both models agree with the test within {AGREE_PCT:g} %"
        elif abs(gap) <= SHARED_FRACTION * abs(df):
            verdict, what = "case properties", (f"both models differ from the test by about the same amount "
                                                f"(|reduced - FE| <= {SHARED_FRACTION:g} |FE - test|): the drive or "
                                                "the test differs from the case, not the reduced approximation")
        elif abs(df) < abs(dr):
            verdict, what = "reduction", "the FE is closer to the test: the reduced basis adds to the difference"
        else:
            verdict, what = "mixed", "the reduced model is closer to the test than the FE (compensating errors)"
        out.append(_finding("test", AGREE_PCT, verdict, f"{where}: reduced {_pct(dr, 2)} %, FE {_pct(df, 2)} %; {what}",
                            system=system, label=label, test_index=p.a_index, test_hz=ft, reduced_hz=fr, fem_hz=ff,
                            dev_reduced_pct=dr, dev_fem_pct=df, gap_pct=gap))
    return out


def summarise(findings: list) -> list:
    """Sentences for the report: one per ``conditions``/``unmatched``/``reading`` finding, one per
    column for the ``ritz_bound`` findings, and per (system, table, column) one line grouping the
    ``agreement`` verdicts.

    Parameters
    ----------
    findings : list of dict
        From :func:`row_findings`, :func:`coverage_findings`, :func:`reading_findings`.

    Returns
    -------
    list of str

    Example
    -------
    >>> f = {"rule": "agreement", "system": "disk", "table": "3a", "column": "fem", "label": "(0,0)",
    ...      "verdict": "agrees", "dev_pct": -0.05, "converged_from": "exact"}
    >>> summarise([f])
    ["disk, Table 3a, fem column vs this run's exact: agrees within 1 % on (0,0)"]
    """
    lines, groups, bound, tests = [], {}, {}, {}
    for f in findings:
        if f["rule"] == "agreement":
            groups.setdefault((f["system"], f["table"], f["column"]), []).append(f)
        elif f["rule"] == "test":
            tests.setdefault((f["system"], f["verdict"]), []).append(f)
        elif f["rule"] == "ritz_bound":
            bound.setdefault(f["column"], []).append(f)
        else:
            lines.append(f["text"])
    for col, fs in bound.items():
        items = ", ".join(f"{f['system']} {f['label']} {f['ref_hz']:g} Hz ({f['dev_pct']:+.2f} %, margin "
                          f"{f['threshold']:.2f} %)" for f in fs)
        lines.append(f"The {col} column is a Ritz (assumed-mode) estimate, an upper bound of the model it "
                     f"discretises; these values lie below this run's converged values by more than the margin, "
                     f"so they were not computed with this case's properties: {items}.")
    for (system, table, col), fs in groups.items():
        agree = [f for f in fs if f["verdict"] == "agrees"]
        dis = [f for f in fs if f["verdict"] != "agrees"]
        parts = []
        if agree:
            parts.append(f"agrees within {AGREE_PCT:g} % on {', '.join(dict.fromkeys(f['label'] for f in agree))}")
        if dis:
            seen = dict.fromkeys(f"{f['label']} ({f['dev_pct']:+.1f} %)" for f in dis)
            parts.append(f"differs by more than {AGREE_PCT:g} % on {', '.join(seen)}")
        src = fs[0]["converged_from"]
        lines.append(f"{system}, Table {table}, {col} column vs this run's {src}: " + "; ".join(parts))
    words = {"agrees": f"both models agree with it within {AGREE_PCT:g} %",
             "case properties": "both models differ from it by about the same amount (the drive or the test differs "
                                "from the case, not the reduced approximation)",
             "reduction": "the FE is closer to it than the reduced model (the reduced basis adds to the difference)",
             "mixed": "the reduced model is closer to it than the FE (compensating errors)"}
    for (system, verdict), fs in tests.items():
        items = ", ".join(f"{f['label']} at {f['test_hz']:.0f} Hz (reduced {_pct(f['dev_reduced_pct'])} %, FE "
                          f"{_pct(f['dev_fem_pct'])} %)" for f in fs)
        lines.append(f"{system}, test: {words[verdict]} on {len(fs)} mode{'s' if len(fs) != 1 else ''}: {items}")
    return lines
