"""Frequency tables like the paper's: rows, reference values, and five renderings.

A table has one row per paired mode (and one per unpaired mode, with the
missing side blank, so nothing is dropped): label, the two models'
frequencies, their difference, the MAC, and, where they exist, the paper's
published Analytical / FEM / Experiment values and an exact value supplied by
the caller.

Reference matching.  The case's ``reference.rows`` of the same system are
turned into *slots*: a row with a list value such as ``[414, 417]`` gives one
slot per entry (a split pair, matched in frequency order); a scalar row of a
disk family with ``n >= 1`` gives two slots with the same value (the two modes
of a pair); other rows one slot.  A slot may take a table row whose label
(either model's) has the same ``(n, s)`` — or the same ``plate_mn`` for
baseplate rows — and whose frequency is within ``freq_tol`` of the slot's
value; slots and rows are then assigned one-to-one by least relative
frequency difference (``linear_sum_assignment``).  The paper's numbers are
for a disk at rest, so they are attached only at 0 rpm.

Conditions.  A reference holds only for the boundary conditions it was
obtained with: ``reference.conditions`` (for example
``{"baseplate.edges" = "CCCC"}``) applies to every row of a system that
contains that section (``baseplate`` in ``base`` and ``full``), and a row's
own ``conditions`` table replaces it.  A row whose conditions differ from the
case's is not attached (:func:`condition_mismatches`); the paper's all-clamped
plate values are never shown beside an FFFF plate.  This one rule
(:func:`match_reference`) serves the tables and the validation report's
reading of the reference.

Source.  ``reference.source`` names where the numbers come from (``"paper"``
for the embedded cases); table headers say ``<source> analytical`` etc.
"""
from __future__ import annotations

import csv
import io
import json
import math
from typing import Callable, Mapping, Sequence

import numpy as np

from .mac import assign, relative_gap

REF_COLUMNS = ("analytical", "fem", "experiment")
FORMATS = ("text", "md", "tex", "csv", "json")
#: case sections each system contains (a reference condition on a section applies to these systems)
SYSTEM_SECTIONS = {"disk": ("disk",), "base": ("baseplate",), "rotor": ("disk", "rotor"),
                   "full": ("disk", "rotor", "baseplate", "joint")}


def reference_source(reference: Mapping | None) -> str:
    """Name of the reference's source (``reference.source``, default ``"reference"``).

    Example
    -------
    >>> reference_source({"source": "paper"}), reference_source({})
    ('paper', 'reference')
    """
    return str((reference or {}).get("source", "reference"))


def condition_mismatches(reference: Mapping | None, row: Mapping, case) -> list:
    """``(field, reference value, case value)`` for every condition of ``row`` the case does not meet.

    Parameters
    ----------
    reference : mapping
        ``case.reference``; its ``conditions`` apply to rows of systems containing the section.
    row : mapping
        One ``reference.rows`` entry; its own ``conditions`` replace the reference-wide ones.
    case : Case or None
        ``None``: no condition is checked.

    Returns
    -------
    list of tuple

    Example
    -------
    >>> from diskxval.case import load_case
    >>> case = load_case("paper", ["baseplate.edges=FFFF"])
    >>> condition_mismatches({"conditions": {"baseplate.edges": "CCCC"}}, {"system": "base"}, case)
    [('baseplate.edges', 'CCCC', 'FFFF')]
    >>> condition_mismatches({"conditions": {"baseplate.edges": "CCCC"}}, {"system": "disk"}, case)
    []
    """
    if case is None:
        return []
    conds = row.get("conditions", (reference or {}).get("conditions", {})) or {}
    sections = SYSTEM_SECTIONS.get(row.get("system"), ())
    out = []
    for key, want in conds.items():
        sec, _, name = str(key).partition(".")
        if sec not in sections:
            continue
        have = getattr(getattr(case, sec), name)
        if have != want:
            out.append((str(key), want, have))
    return out


def reference_slots(reference: Mapping, system: str, case=None) -> list:
    """Reference slots of one system (see module docstring).

    Parameters
    ----------
    reference : mapping
        ``case.reference`` (a ``rows`` list of tables).
    system : str
    case : Case, optional
        Rows whose ``conditions`` the case does not meet give no slot.

    Returns
    -------
    list of dict
        ``{"row", "table", "label", "key", "values", "freq"}`` per slot.

    Example
    -------
    >>> ref = {"rows": [{"system": "full", "label": "Rocking", "n": 1, "s": 0, "analytical": [414.0, 417.0]}]}
    >>> [s["values"]["analytical"] for s in reference_slots(ref, "full")]
    [414.0, 417.0]
    """
    slots = []
    for k, row in enumerate(reference.get("rows", []) if reference else []):
        if row.get("system") != system or condition_mismatches(reference, row, case):
            continue
        if row.get("plate_mn") is not None:
            key = ("mn", tuple(int(v) for v in row["plate_mn"]))
        else:
            key = ("ns", (int(row.get("n", 0)), int(row.get("s", 0))))
        lists = [len(row[c]) for c in REF_COLUMNS if isinstance(row.get(c), (list, tuple))]
        count = max(lists) if lists else (2 if key[0] == "ns" and key[1][0] >= 1 else 1)
        for j in range(count):
            vals = {}
            for c in REF_COLUMNS:
                v = row.get(c)
                if isinstance(v, (list, tuple)):
                    v = v[min(j, len(v) - 1)] if len(v) else None
                vals[c] = None if v is None else float(v)
            freq = next((vals[c] for c in REF_COLUMNS if vals[c] is not None), None)
            if freq is not None:
                slots.append({"row": k, "table": row.get("table", ""), "label": row.get("label", ""),
                              "key": key, "values": vals, "freq": freq})
    return slots


def _keys(row: Mapping) -> set:
    keys = set()
    for side in ("a", "b"):
        lab = row.get(f"lab_{side}")
        if lab is None:
            continue
        keys.add(("ns", (lab["n"], lab["s"])))
        if lab.get("plate_mn"):
            keys.add(("mn", tuple(lab["plate_mn"])))
    return keys


def match_reference(rows: list, reference: Mapping, system: str, freq_tol: float, case=None) -> list:
    """The one reference-matching rule: each slot of ``system`` with the table row it belongs to.

    Parameters
    ----------
    rows : list of dict
        Rows with ``f_a``/``f_b`` [Hz] and ``lab_a``/``lab_b`` mode dicts (either may be None).
    reference : mapping
    system : str
    freq_tol : float
        Largest relative frequency difference between a slot and its row.
    case : Case, optional
        Rows whose conditions the case does not meet are left out (:func:`condition_mismatches`).

    Returns
    -------
    list of (dict, int or None)
        ``(slot, row index)``; ``None`` when no row with the slot's label lies within ``freq_tol``
        (a missing mode, which a check must count as a failure).

    Example
    -------
    >>> ref = {"rows": [{"system": "disk", "label": "(0,0)", "n": 0, "s": 0, "analytical": 443.0}]}
    >>> rows = [{"f_a": 448.1, "f_b": None, "lab_a": {"n": 0, "s": 0}, "lab_b": None}]
    >>> [(s["label"], j) for s, j in match_reference(rows, ref, "disk", 0.25)]
    [('(0,0)', 0)]
    """
    slots = reference_slots(reference, system, case)
    if not slots:
        return []
    if not rows:
        return [(s, None) for s in slots]
    f = np.array([r["f_a"] if r["f_a"] is not None else r["f_b"] for r in rows], float)
    keys = [_keys(r) for r in rows]
    F = np.array([s["freq"] for s in slots])
    gap = relative_gap(F[:, None], f[None, :])
    ok = np.array([[s["key"] in k for k in keys] for s in slots]) & (gap <= freq_tol)
    matched = assign(gap, 1.0, ~ok)
    # a split row such as [414, 417] gives its values in frequency order, whatever the assignment's tie-break
    by_row: dict = {}
    for i, j in matched:
        by_row.setdefault(slots[i]["row"], []).append((i, j))
    row_of: dict = {}
    for items in by_row.values():
        slot_ids = sorted(i for i, _ in items)
        row_ids = sorted((j for _, j in items), key=lambda j: f[j])
        row_of.update(zip(slot_ids, row_ids))
    return [(s, row_of.get(i)) for i, s in enumerate(slots)]


def attach_reference(rows: list, reference: Mapping, system: str, freq_tol: float, case=None) -> int:
    """Fill the ``analytical``, ``fem``, ``experiment`` (and ``paper_*``, ``ref_source``) fields in place.

    Uses :func:`match_reference`; returns the number of rows that received reference values.
    """
    source = reference_source(reference)
    for s, j in match_reference(rows, reference, system, freq_tol, case):
        if j is not None:
            rows[j].update({c: s["values"][c] for c in REF_COLUMNS})
            rows[j]["paper_table"], rows[j]["paper_label"], rows[j]["ref_source"] = s["table"], s["label"], source
            rows[j]["ref_row"] = s["row"]  # index in reference.rows: lets a reader count unmatched slots
    return sum(1 for r in rows if r.get("paper_label"))


def _exact_value(exact, mode_dict: Mapping):
    if exact is None:
        return None
    if callable(exact):
        v = exact(mode_dict)
    else:
        v = exact.get(mode_dict["index"], exact.get(mode_dict["label"]))
    return None if v is None else float(v)


def build_rows(cmp, exact: Callable | Mapping | None = None, reference: bool = True) -> list:
    """Table rows of a :class:`compare.run.Comparison`.

    Parameters
    ----------
    cmp : Comparison
    exact : callable or mapping, optional
        Exact frequency [Hz] per mode: ``exact(mode_dict_of_a) -> float | None``,
        or a dict keyed by ``a`` mode index (int) or label text such as
        ``"(0,1) disk"`` (str).  For rows with no ``a`` mode the ``b`` mode is used.
    reference : bool
        Attach the case's published values (only at 0 rpm).

    Returns
    -------
    list of dict
        Keys: ``kind`` (``pair``, ``only_a``, ``only_b``), ``out_of_band``, ``a_index``,
        ``b_index``, ``label``, ``label_b``, ``n``, ``s``, ``whirl``, ``part``, ``plate_mn`` (of the
        ``a`` mode, or ``b`` for rows without one), ``whirl_a/b``, ``part_a/b``, ``f_a``, ``f_b``, ``error_pct``,
        ``mac``, ``analytical``, ``fem``, ``experiment``, ``paper_table``,
        ``paper_label``, ``exact``, ``error_exact_a_pct``, ``error_exact_b_pct``,
        ``note``; sorted by frequency.
    """
    ma, mb = cmp.modes_a, cmp.modes_b
    rows = []
    blank = {"analytical": None, "fem": None, "experiment": None, "paper_table": "", "paper_label": "", "ref_source": "", "ref_row": None,
             "exact": None, "error_exact_a_pct": None, "error_exact_b_pct": None}
    for p in cmp.pairs:
        da, db = ma.mode_dict(p.a_index), mb.mode_dict(p.b_index)
        note = ""
        if da["label"] != db["label"]:
            note = f"{mb.model} label {db['label']}"
        if p.rotated and p.mix and p.mix[0][1] < 0.98:  # a real mixing, not a mere re-ordering or phase
            turned, onto = (mb.model, ma.model) if p.rotated == "b" else (ma.model, mb.model)
            note = (note + "; " if note else "") + (f"{turned} repeated pair combined to match {onto} "
                                                    f"(MAC {p.mac_raw:.2f} before)")
        rows.append(dict(blank, kind="pair", out_of_band=False, a_index=p.a_index, b_index=p.b_index, label=da["label"],
                         label_b=db["label"], lab_a=da, lab_b=db, f_a=p.freq_a, f_b=p.freq_b,
                         error_pct=p.error_pct, mac=p.mac, note=note))
    for u in cmp.unpaired:
        side = u["side"]
        d = (ma if side == "a" else mb).mode_dict(u["index"])
        rows.append(dict(blank, kind=f"only_{side}", a_index=u["index"] if side == "a" else None,
                         b_index=u["index"] if side == "b" else None, label=d["label"],
                         label_b=d["label"] if side == "b" else "", lab_a=d if side == "a" else None,
                         lab_b=d if side == "b" else None, f_a=u["frequency_hz"] if side == "a" else None,
                         f_b=u["frequency_hz"] if side == "b" else None, error_pct=None, mac=None,
                         out_of_band=bool(u.get("out_of_band")), note="unpaired: " + u["reason"]))
    rows.sort(key=lambda r: (r["f_a"] if r["f_a"] is not None else r["f_b"], r["kind"]))
    if reference and ma.case is not None and abs(ma.speed_rpm) < 1e-9:
        attach_reference(rows, ma.case.reference, ma.system, cmp.settings["freq_tol"], ma.case)
    for r in rows:
        d = r["lab_a"] or r["lab_b"]
        ex = _exact_value(exact, d)
        r["exact"] = ex
        if ex:
            r["error_exact_a_pct"] = None if r["f_a"] is None else 100 * (r["f_a"] - ex) / ex
            r["error_exact_b_pct"] = None if r["f_b"] is None else 100 * (r["f_b"] - ex) / ex
    for r in rows:
        lab = r["lab_a"] or r["lab_b"]
        r.update(n=lab["n"], s=lab["s"], whirl=lab["whirl"], part=lab["part"],
                 plate_mn=list(lab["plate_mn"]) if lab.get("plate_mn") else None)
        for side in ("a", "b"):
            lab = r.pop(f"lab_{side}")
            r[f"whirl_{side}"] = lab["whirl"] if lab else None
            r[f"part_{side}"] = lab["part"] if lab else None
    return rows


def _columns(rows, name_a: str, name_b: str):
    cols = [("label", "mode", "s"), ("f_a", f"{name_a} [Hz]", ".2f"), ("f_b", f"{name_b} [Hz]", ".2f"),
            ("error_pct", error_header(name_a, name_b), "+.2f"), ("mac", "MAC", ".3f")]
    if any(r.get(c) is not None for r in rows for c in REF_COLUMNS):
        src = next((r["ref_source"] for r in rows if r.get("ref_source")), "reference")
        # only the columns the source fills (a test fills experiment alone; a system may lack a paper column)
        cols += [(c, f"{src} {name} [Hz]", ".0f") for c, name in
                 (("analytical", "analyt."), ("fem", "FEM"), ("experiment", "exp.")) if any(r.get(c) is not None
                                                                                          for r in rows)]
    if any(r.get("exact") is not None for r in rows):
        cols += [("exact", "exact [Hz]", ".2f"), ("error_exact_a_pct", f"{name_a} vs exact [%]", "+.3f"),
                 ("error_exact_b_pct", f"{name_b} vs exact [%]", "+.3f")]
    cols.append(("note", "note", "s"))
    return cols


def error_header(name_a: str = "reduced", name_b: str = "fem") -> str:
    """Header of an error column: ``(a - b)/b [%]``, the ``a`` model judged against ``b``."""
    return f"({name_a} - {name_b})/{name_b} [%]"


def no_negative_zero(text: str) -> str:
    """``"-0.00"`` -> ``"0.00"``: a value that rounds to zero has no sign.

    Example
    -------
    >>> no_negative_zero(format(-0.001, "+.2f")), no_negative_zero("-0.10")
    ('0.00', '-0.10')
    """
    if text[:1] in "+-" and not any(ch in "123456789" for ch in text.split("e")[0]):
        return text[1:]
    return text


def _cell(v, fmt: str, dash: str = "-") -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return dash
    return no_negative_zero(format(v, fmt))


def render(rows: Sequence[Mapping], fmt: str = "text", name_a: str = "reduced", name_b: str = "fem",
           title: str = "") -> str:
    """Render table rows as ``text``, ``md`` (Markdown), ``tex`` (LaTeX), ``csv`` or ``json``.

    Parameters
    ----------
    rows : sequence of dict
        From :func:`build_rows`.
    fmt : str
        One of :data:`FORMATS`.
    name_a, name_b : str
        Model names for the column headers.
    title : str
        First line (text), heading (md), caption (tex); not written in csv/json.

    Returns
    -------
    str

    Example
    -------
    >>> print(render([{"label": "(0,0) disk", "f_a": 443.0, "f_b": 447.0, "error_pct": 0.9, "mac": 0.99,
    ...                "note": ""}], "md"))
    | mode | reduced [Hz] | fem [Hz] | (reduced - fem)/fem [%] | MAC | note |
    |---|---|---|---|---|---|
    | (0,0) disk | 443.00 | 447.00 | +0.90 | 0.990 |  |
    """
    if fmt not in FORMATS:
        raise ValueError(f"fmt = {fmt!r}: expected one of {', '.join(FORMATS)}")
    if fmt == "json":
        return json.dumps([dict(r) for r in rows], indent=2)
    if fmt == "csv":
        return _render_csv(rows)
    # modes above the other model's band cannot be judged: one footer line instead of many empty rows
    footer = _out_of_band_footer(rows, name_a, name_b)
    rows = [r for r in rows if not r.get("out_of_band")]
    cols = _columns(rows, name_a, name_b)
    cells = [[_cell(r.get(k), f, "" if fmt == "md" and k == "note" else "-") for k, _, f in cols] for r in rows]
    heads = [h for _, h, _ in cols]
    draw = {"md": _render_md, "tex": _render_tex, "text": _render_text}[fmt]
    return draw(heads, cells, footer, title)


#: CSV columns, in order (every row has all of them; blank where a value does not apply).
CSV_KEYS = ["kind", "out_of_band", "a_index", "b_index", "label", "label_b", "n", "s", "whirl", "part", "f_a",
            "f_b", "error_pct", "mac", *REF_COLUMNS, "paper_table", "paper_label", "exact", "error_exact_a_pct",
            "error_exact_b_pct", "note"]


def _render_csv(rows) -> str:
    """All rows (out-of-band ones too) with every key of :data:`CSV_KEYS`, floats to 6 significant digits."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CSV_KEYS)
    for r in rows:
        w.writerow(["" if r.get(k) is None else (f"{r[k]:.6g}" if isinstance(r[k], float) else r[k])
                    for k in CSV_KEYS])
    return buf.getvalue()


def _out_of_band_footer(rows, name_a: str, name_b: str) -> list:
    """One line per side for the modes above the other model's highest computed mode."""
    oob = [r for r in rows if r.get("out_of_band")]
    footer = []
    for side, name, other in (("a", name_a, name_b), ("b", name_b, name_a)):
        fs = [r[f"f_{side}"] for r in oob if r["kind"] == f"only_{side}"]
        if fs:
            footer.append(f"{len(fs)} {name} modes ({min(fs):.0f} to {max(fs):.0f} Hz) lie above {other}'s "
                          "highest computed mode and were not compared.")
    return footer


def _render_md(heads, cells, footer, title) -> str:
    out = ([f"**{title}**", ""] if title else []) + ["| " + " | ".join(heads) + " |", "|" + "---|" * len(heads)]
    out += ["| " + " | ".join(c) + " |" for c in cells]
    out += ([""] + footer) if footer else []
    return "\n".join(out)


def _render_tex(heads, cells, footer, title) -> str:
    esc = str.maketrans({"%": r"\%", "_": r"\_", "&": r"\&", "#": r"\#", "$": r"\$", "<": r"$<$", ">": r"$>$"})
    spec = "l" + "r" * (len(heads) - 2) + "l"
    out = [r"\begin{table}[htbp]", r"\centering"]
    if title:
        out.append(r"\caption{" + title.translate(esc) + "}")
    out += [r"\begin{tabular}{" + spec + "}", r"\toprule", " & ".join(h.translate(esc) for h in heads) + r" \\",
            r"\midrule"]
    out += [" & ".join(c.translate(esc) for c in row) + r" \\" for row in cells]
    out += [r"\bottomrule", r"\end{tabular}"]
    out += [r"\par\footnotesize " + f.translate(esc) for f in footer]
    out += [r"\end{table}"]
    return "\n".join(out)


def _render_text(heads, cells, footer, title) -> str:
    """Fixed-width columns: first and last (label, note) left-aligned, numbers right-aligned."""
    widths = [max(len(h), *(len(c[i]) for c in cells)) if cells else len(h) for i, h in enumerate(heads)]
    left = {0, len(heads) - 1}

    def line(vals):
        return "  ".join(v.ljust(w) if i in left else v.rjust(w) for i, (v, w) in enumerate(zip(vals, widths)))
    out = ([title] if title else []) + [line(heads).rstrip(), "  ".join("-" * w for w in widths)]
    out += [line(c).rstrip() for c in cells]
    return "\n".join(out + footer)
