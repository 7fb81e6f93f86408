"""Test-analysis correlation: a :class:`measured.source.TestSet` paired with each model on the test DOFs.

Each model's modes are paired with the test's by :func:`compare.run.compare_modes` on the test's
:class:`measured.grid.MeasuredGrid` (side ``a`` = test, ``b`` = model): repeated-frequency clusters,
subspace similarity, Hungarian assignment, rotation inside matched clusters, the case's
``compare.mac_floor`` / ``freq_tol`` gates.  ``error_pct = 100 (f_model - f_test) / f_test`` with ``f_test``
the measured frequency of the pair's test mode (:func:`measured_hz`), also inside a rotated test cluster.

Reported: per model the pairs, the unpaired modes in band (test modes no model mode matches, model modes
the test missed), the model modes above the test's highest mode (``out_of_band``, not judged), the raw
cross-MAC matrix; for the test its AutoMAC on its own DOFs (off-diagonal near 1: these sensors cannot
tell two modes apart) and the largest off-diagonal value ``automac_max_offdiag``.

Example
-------
>>> from diskxval import load_case
>>> from diskxval.compare.models import build_model
>>> from diskxval.measured import SYNTHETIC
>>> from diskxval.measured.source import load_test
>>> case = load_case("paper")
>>> test = load_test(SYNTHETIC, case, "full")
>>> cor = correlate(test, {"reduced": build_model(case, "full", "reduced").solve(0.0)}, case)
>>> d = cor.to_dict()
>>> len(d["reduced"]["pairs"]) > 5, 0 <= d["automac_max_offdiag"] < 1
(True, True)
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from diskxval.compare.mac import automac
from diskxval.compare.run import Comparison, compare_modes
from diskxval.case import Case
from diskxval.io import jsonable

from .source import TestSet

MODEL_ORDER = ("reduced", "fem")
#: cross-MAC columns reported: model modes up to this multiple of the test's highest frequency
CROSS_MAC_BAND = 1.25


def measured_hz(pair, test) -> float:
    """The measured frequency [Hz] of a pair's test mode (``a``): the file's, also when the pairing rotated
    a repeated test cluster (whose combined vector has a ``|T|^2``-weighted mean frequency, ``pair.freq_a``)."""
    return float(test.frequency_hz[pair.a_index])


def error_pct(pair, test=None) -> float:
    """``100 (f_model - f_test) / f_test`` of a test (``a``) - model (``b``) pair: the model judged against the test.

    ``test``: the test ``Modes``; ``f_test`` is then :func:`measured_hz` (else ``pair.freq_a``).
    """
    ft = pair.freq_a if test is None else measured_hz(pair, test)
    return 100.0 * (pair.freq_b - ft) / ft if ft > 0 else float("nan")


def _sides(reason: str, model: str) -> str:
    """A pairing reason in the test's words: ``a#3`` -> ``test#3``, ``b#5`` -> ``fem#5``, ``no b mode`` -> ``no fem mode``."""
    reason = re.sub(r"\ba#", "test#", re.sub(r"\bb#", f"{model}#", reason))
    return re.sub(r"\bno b mode", f"no {model} mode", re.sub(r"\bno a mode", "no test mode", reason))


@dataclass(frozen=True)
class Correlation:
    """A test paired with one or more models.

    Attributes
    ----------
    test : TestSet
    comparisons : dict
        Model name -> :class:`compare.run.Comparison` (``a`` = test, ``b`` = model).
    automac : ndarray (m, m)
        The test's AutoMAC on its DOFs.
    case : Case
    """
    test: TestSet = field(repr=False)
    comparisons: Mapping = field(repr=False)
    automac: np.ndarray = field(repr=False)
    case: Case = field(repr=False)

    @property
    def automac_max_offdiag(self) -> float:
        """Largest off-diagonal AutoMAC of the test set (0 for a single mode)."""
        a = self.automac
        return float((a - np.diag(np.diag(a))).max(initial=0.0))

    def model_dict(self, name: str) -> dict:
        """One model's entry of :meth:`to_dict`."""
        cmp: Comparison = self.comparisons[name]
        t, m = cmp.modes_a, cmp.modes_b
        pairs = [{"test_index": p.a_index, "model_index": p.b_index, "test_mode_id": t.info["mode_ids"][p.a_index],
                  "test_hz": measured_hz(p, t), "model_hz": p.freq_b, "error_pct": error_pct(p, t), "mac": p.mac,
                  "mac_raw": p.mac_raw, "test_label": t.labels[p.a_index].text,
                  "model_label": m.labels[p.b_index].text, "rotated": p.rotated, "stage": p.stage}
                 for p in cmp.pairs]
        unpaired, oob = [], []
        for u in cmp.unpaired:
            side = "test" if u["side"] == "a" else "model"
            item = {"side": side, "index": u["index"], "frequency_hz": u["frequency_hz"], "label": u["label"],
                    "reason": _sides(u["reason"], name), "best_mac": u["best_mac"]}
            if side == "test":
                item["test_mode_id"] = t.info["mode_ids"][u["index"]]
            (oob if u["out_of_band"] else unpaired).append(item)
        errs = [abs(p["error_pct"]) for p in pairs if math.isfinite(p["error_pct"])]
        near = np.flatnonzero(m.frequency_hz <= CROSS_MAC_BAND * t.frequency_hz.max(initial=0.0))
        return {"model": name, "pairs": pairs, "unpaired": unpaired, "out_of_band": oob,
                "summary": {"n_pairs": len(pairs), "n_unpaired_test": sum(u["side"] == "test" for u in unpaired),
                            "n_unpaired_model": sum(u["side"] == "model" for u in unpaired),
                            "max_abs_error_pct": max(errs) if errs else None,
                            "min_mac": min((p["mac"] for p in pairs), default=None)},
                "cross_mac_model_index": [int(k) for k in near], "cross_mac": cmp.mac[:, near],
                "settings": dict(cmp.settings)}

    def to_dict(self) -> dict:
        """The JSON interface: one entry per model, ``automac_max_offdiag``, the test and its AutoMAC."""
        out = {"case": self.case.name, "system": self.test.modes.system, "speed_rpm": self.test.modes.speed_rpm}
        for name in self.comparisons:
            out[name] = self.model_dict(name)
        out["automac_max_offdiag"] = self.automac_max_offdiag
        out["test"] = dict(self.test.summary(), automac=self.automac)
        return jsonable(out)

    def rows(self) -> list:
        """One row per test mode (with each model's partner) and per model mode the test missed."""
        t = self.test.modes
        rows = [{"test_index": i, "label": t.labels[i].text, "test_label": t.labels[i].text,
                 "test_hz": float(t.frequency_hz[i]),
                 "damping": float(t.damping_ratio[i]), "note": ""} for i in range(len(t))]
        extra = []
        for name, cmp in self.comparisons.items():
            for p in cmp.pairs:
                rows[p.a_index].update({f"{name}_hz": p.freq_b, f"{name}_err": error_pct(p, t), f"{name}_mac": p.mac})
                if rows[p.a_index]["label"] == rows[p.a_index]["test_label"] and name == next(iter(self.comparisons)):
                    rows[p.a_index]["label"] = cmp.modes_b.labels[p.b_index].text   # the model's label names the row
            for u in cmp.unpaired:
                if u["side"] == "b" and not u["out_of_band"]:
                    extra.append({"test_index": None, "label": u["label"], "test_label": None, "test_hz": None,
                                  "damping": None,
                                  f"{name}_hz": u["frequency_hz"], "note": f"{name} mode #{u['index']} not in the test"})
                elif u["side"] == "a":
                    r = rows[u["index"]]
                    r["note"] = (r["note"] + "; " if r["note"] else "") + f"no {name} partner"
        all_rows = rows + extra
        all_rows.sort(key=lambda r: r["test_hz"] if r["test_hz"] is not None else
                      min(v for k, v in r.items() if k.endswith("_hz") and v is not None))
        return all_rows

    def cells(self, long_heads: bool = False) -> tuple:
        """``(title, heads, cells)`` of the test-analysis table: :meth:`rows` as formatted strings.

        ``long_heads``: each model's error column says ``(<model> - test)/test [%]`` (for a report
        table read on its own) instead of ``diff [%]``.
        """
        from diskxval.compare.tables import no_negative_zero
        names = list(self.comparisons)
        cols = [("label", "mode", "s"), ("test_label", "test label", "s"), ("test_hz", "experiment [Hz]", ".2f")]
        for n in names:
            err = f"({n} - test)/test [%]" if long_heads else "diff [%]"
            cols += [(f"{n}_hz", f"{n} [Hz]", ".2f"), (f"{n}_err", err, "+.2f"), (f"{n}_mac", "MAC", ".3f")]
        cols.append(("note", "note", "s"))
        cells = [[("-" if r.get(k) is None else no_negative_zero(format(r[k], f))) for k, _, f in cols]
                 for r in self.rows()]
        title = (f"test {self.test.data.source} vs {', '.join(names)}: system {self.test.modes.system}, "
                 f"{self.test.modes.speed_rpm:g} rpm; test AutoMAC max off-diagonal {self.automac_max_offdiag:.3f}")
        return title, [h for _, h, _ in cols], cells

    def table(self, fmt: str = "text") -> str:
        """The test-analysis table as ``text`` or ``md``: the Experiment column beside each model's."""
        title, heads, cells = self.cells()
        cols = heads
        if fmt == "md":
            lines = [f"**{title}**", "", "| " + " | ".join(heads) + " |", "|" + "---|" * len(heads)]
            lines += ["| " + " | ".join("" if c == "-" and i == len(cols) - 1 else c for i, c in enumerate(row)) + " |"
                      for row in cells]
            return "\n".join(lines)
        widths = [max(len(h), *(len(c[i]) for c in cells)) for i, h in enumerate(heads)]

        def line(vals):
            return "  ".join(v.ljust(w) if i in (0, len(cols) - 1) else v.rjust(w)
                             for i, (v, w) in enumerate(zip(vals, widths))).rstrip()
        return "\n".join([title, line(heads), "  ".join("-" * w for w in widths)] + [line(c) for c in cells])


def fill_experiment(rows: list, cor: Correlation, name_a: str = "reduced", name_b: str = "fem",
                    column: str = "experiment") -> int:
    """Fill the experiment column of reduced-vs-FE table rows from a test, in place: paired by MAC, not label.

    A row gets the measured frequency of the test mode paired with its ``a`` mode (in ``cor``'s ``name_a``
    comparison, on the test DOFs), else with its ``b`` mode, and that mode's index as ``test_index``.
    With ``column="experiment"`` (a table without published values) ``ref_source`` becomes ``"test"``
    so the column reads "test exp. [Hz]"; another ``column`` (``validate``: ``"test"``) leaves a
    published Experiment value and its source in place.  The models in ``cor`` must be the very
    ``Modes`` the rows were built from.

    Parameters
    ----------
    rows : list of dict
        :func:`compare.tables.build_rows` of ``name_a`` (a) vs ``name_b`` (b).
    cor : Correlation
    name_a, name_b : str
    column : str
        Row key that receives the test frequency [Hz].

    Returns
    -------
    int
        Rows that received a test frequency.
    """
    test_of = {name: {p.b_index: (measured_hz(p, cmp.modes_a), p.a_index) for p in cmp.pairs}
               for name, cmp in cor.comparisons.items()}
    n = 0
    for r in rows:
        hit = test_of.get(name_a, {}).get(r.get("a_index")) if r.get("a_index") is not None else None
        if hit is None and r.get("b_index") is not None:
            hit = test_of.get(name_b, {}).get(r["b_index"])
        if hit is not None:
            r.update({column: hit[0], "test_index": hit[1]})
            if column == "experiment":
                r["ref_source"] = "test"
            n += 1
    return n


def correlate(test: TestSet, models: Mapping, case: Case | None = None) -> Correlation:
    """Pair a test with each model's modes on the test DOFs.

    Parameters
    ----------
    test : TestSet
        From :func:`measured.source.load_test`.
    models : mapping
        Model name -> :class:`diskxval.modes.Modes` of the test's system at the test's speed.
    case : Case, optional
        Tolerances (``case.compare``); default the test modes' case.

    Returns
    -------
    Correlation
    """
    case = case if case is not None else test.modes.case
    cmps = {name: compare_modes(test.modes, modes, case, grid=test.grid) for name, modes in models.items()}
    return Correlation(test, cmps, automac(test.grid.observe(test.modes)), case)
