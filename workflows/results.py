"""The results of the commands that had no result object of their own: thin wrappers, no second copy of any logic.

Each holds what the command computed (a :class:`~diskxval.Modes`, a :class:`~diskxval.compare.run.Comparison`, the
convergence studies, a sweep's :class:`~diskxval.workflows.sweep.result.SweepResult`, validate's report) and gives
it the API's interface: ``to_dict`` / ``to_json`` (the ``--json`` output, byte for byte), ``to_dataframe`` or
``to_xarray``, ``save(folder)``, ``plot()`` (a matplotlib figure), ``summary()`` (what the command prints) and
``_repr_html_``.  Any other attribute is the wrapped object's (``dx.modes(...).frequency_hz``).

Example
-------
>>> import diskxval as dx
>>> r = dx.modes("paper-fit", "disk")
>>> type(r).__name__, round(float(r.to_dataframe()["frequency_hz"].iloc[0])), "<table" in r._repr_html_()
('ModesResult', 427, True)
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from diskxval.io import atomic_write_text

from .notebook import ResultMixin, fmt, mark, page, pairs_table, paragraph, table
from .sizes_text import size_lines
from .figure_agg import tight_layout

#: ``modes`` lists this band by default [Hz] when the case sets no ``compare.band_hz``
DEFAULT_BAND_HZ = 10000.0


def default_band_hz(case) -> float:
    """The band ``modes`` lists by default: the case's band of interest, else 10 kHz."""
    return case.compare.band_hz if case.compare.band_hz > 0 else DEFAULT_BAND_HZ


def model_notes(modes, fmax: float, default: bool) -> list:
    """Plain-words notes under a mode table: the band cut, the sizes used (and why), what the basis cannot show."""
    notes = [f"note: modes listed up to {fmax:g} Hz" + (" (default band; --fmax to change)" if default else "")]
    notes += size_lines(modes.info, modes.model, modes.system, why=True)
    if modes.model == "reduced" and modes.system != "base":
        st = modes.info["settings"]
        d = st["diameters"]
        notes.append(f"note: the reduced disk basis holds n = 0..{d} nodal diameters with {st['radial']} "
                     f"radial functions each: disk modes with n > {d} are not represented (reduced.diameters)")
    return notes


class Delegate:
    """Attributes a wrapper lacks are its wrapped object's (named by ``_wrapped``)."""

    _wrapped = ""

    def __getattr__(self, name):
        if name.startswith("_"):
            raise AttributeError(name)
        return getattr(object.__getattribute__(self, self._wrapped), name)


def _dataframe(rows):
    import pandas as pd   # installed with xarray, a dependency
    return pd.DataFrame(rows)


@dataclass(frozen=True)
class ModesResult(Delegate, ResultMixin):
    """``dx.modes``: one model's modes at one speed, listed up to ``fmax`` (``count`` rows at most)."""
    modes: object = field(repr=False)
    fmax: float
    count: int = 30
    default_band: bool = True
    vtu: Path | None = None
    _wrapped = "modes"

    def to_dict(self) -> dict:
        return self.modes.to_dict()

    def summary(self) -> str:
        """The table and its notes, as ``diskxval modes`` prints them."""
        return "\n".join([self.modes.table(fmax=self.fmax, count=self.count),
                          *model_notes(self.modes, self.fmax, self.default_band)])

    def to_dataframe(self):
        """One row per mode (every mode, as the JSON)."""
        return _dataframe(self.modes.to_dict()["modes"])

    def plot(self):
        """Frequencies by mode number, coloured by the part that carries the mode's kinetic energy."""
        from .figure_agg import subplots
        d = self.modes.to_dict()["modes"]
        fig, ax = subplots(figsize=(6.4, 3.6))
        for k, part in enumerate(sorted({m["part"] for m in d})):
            sel = [m for m in d if m["part"] == part]
            ax.plot([m["index"] for m in sel], [m["frequency_hz"] for m in sel], "o", color=f"C{k}", label=part)
        ax.axhline(self.fmax, color="0.5", ls=":", lw=0.8)
        ax.set(xlabel="mode", ylabel="frequency [Hz]",
               title=f"{self.modes.model} {self.modes.system}, {self.modes.speed_rpm:g} rpm")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
        tight_layout(fig)
        return fig

    def save(self, folder, stem: str | None = None) -> list:
        """``<stem>.json`` (the ``--json`` text) and ``<stem>.txt`` (the table) in ``folder``."""
        stem = stem or f"modes_{self.modes.system}_{self.modes.model}"
        folder = Path(folder)
        return [atomic_write_text(folder / f"{stem}.json", self.to_json()),
                atomic_write_text(folder / f"{stem}.txt", self.summary() + "\n")]

    def html(self) -> str:
        d = [m for m in self.modes.to_dict()["modes"] if m["frequency_hz"] <= self.fmax][:self.count]
        rows = [[m["index"], fmt(m["frequency_hz"], ".2f"), m["label"], m["part"], m["whirl"]] for m in d]
        return page(f"{self.modes.model} model, system {self.modes.system}, {self.modes.speed_rpm:g} rpm",
                    table(["mode", "f [Hz]", "label", "part", "whirl"], rows, text_columns=(2, 3, 4),
                          caption=f"modes up to {self.fmax:g} Hz"))


@dataclass(frozen=True)
class CompareResult(Delegate, ResultMixin):
    """``dx.compare``: reduced vs FE paired by MAC, marked against validate's at-rest tolerances."""
    comparison: object = field(repr=False)
    reference_dropped: str = ""
    error_tol_pct: float | None = None
    mac_tol: float | None = None
    _wrapped = "comparison"

    def to_dict(self) -> dict:
        out = self.comparison.to_dict()
        if self.reference_dropped:   # why the table has no reference column
            out["reference_dropped"] = self.reference_dropped
        return out

    def summary(self, fmt: str = "text") -> str:
        """The frequency table (``text``, ``md``, ``tex`` or ``csv``), as ``diskxval compare --format`` prints it."""
        return self.comparison.table(fmt=fmt)

    def pairs(self) -> list:
        """Table rows reduced to ``label, f_a, f_b, error_pct, mac, note`` (paired and unpaired modes)."""
        return [{k: r[k] for k in ("label", "f_a", "f_b", "error_pct", "mac", "note")}
                for r in self.comparison.rows(reference=False)]

    def to_dataframe(self):
        return _dataframe(self.pairs()).rename(columns={"f_a": "reduced_hz", "f_b": "fem_hz"})

    def plot(self):
        """Each pair's frequency error [%] and 1 - MAC against the FE frequency (the tolerances dotted)."""
        from .figure_agg import subplots
        ps = [p for p in self.pairs() if p["error_pct"] is not None]
        fig, (a, b) = subplots(2, 1, figsize=(6.4, 4.8), sharex=True)
        a.plot([p["f_b"] for p in ps], [p["error_pct"] for p in ps], "o")
        b.semilogy([p["f_b"] for p in ps], [max(1 - p["mac"], 1e-12) for p in ps], "o")
        for ax, tol in ((a, self.error_tol_pct), (b, self.mac_tol)):
            if tol is not None:
                ax.axhline(tol, color="0.5", ls=":")
            ax.grid(alpha=0.3)
        if self.error_tol_pct is not None:
            a.axhline(-self.error_tol_pct, color="0.5", ls=":")
        a.set_ylabel("(reduced - fem) / fem [%]")
        b.set(xlabel="fem frequency [Hz]", ylabel="1 - MAC")
        tight_layout(fig)
        return fig

    def save(self, folder, stem: str | None = None) -> list:
        """``<stem>.json`` (the ``--json`` text), ``<stem>.md`` and ``<stem>.csv`` (the table) in ``folder``."""
        stem = stem or f"compare_{self.comparison.modes_a.system}"
        folder = Path(folder)
        return [atomic_write_text(folder / f"{stem}.json", self.to_json()),
                atomic_write_text(folder / f"{stem}.md", self.summary("md") + "\n"),
                atomic_write_text(folder / f"{stem}.csv", self.summary("csv"))]

    def html(self) -> str:
        a = self.comparison.modes_a
        return page(f"reduced vs fem: system {a.system}, {a.speed_rpm:g} rpm",
                    pairs_table(self.pairs(), ("reduced", "fem"), self.error_tol_pct, self.mac_tol))


@dataclass(frozen=True)
class ConvergeResult(ResultMixin):
    """``dx.converge``: the studies of one system, ``(stem, Convergence)`` each (the stem names its files)."""
    system: str
    studies: tuple = field(default=(), repr=False)

    def to_dict(self) -> list:
        return [s.to_dict() for _, s in self.studies]

    def summary(self) -> str:
        return "\n\n".join(s.table() for _, s in self.studies)

    def to_dataframe(self):
        """One row per study, followed mode and rung: the frequency and the rung's size."""
        return _dataframe([{"parameter": s.parameter, "model": s.model, "mode": m.label, "rung": k, "dofs": s.dofs[k],
                            "frequency_hz": v, "exact_hz": m.exact}
                           for _, s in self.studies for m in s.modes for k, v in enumerate(m.values)])

    def plot(self, study: int = 0, against: str = "dofs"):
        """One study's log-log error figure (against ``dofs`` or ``seconds``)."""
        return self.studies[study][1].figure(against)

    def save(self, folder, timings: bool = False) -> list:
        """Per study ``<stem>.json`` (no wall-clock times), ``<stem>_timings.json`` and the log-log PNG against DOFs;
        with ``timings`` also the one against seconds (a measurement: it differs from run to run)."""
        from diskxval.io import split_timings
        folder, paths = Path(folder), []
        for stem, study in self.studies:
            data, times = split_timings(study.to_dict())   # the numbers apart from their wall-clock times
            paths += [atomic_write_text(folder / f"{stem}.json", json.dumps(data, indent=2) + "\n"),
                      atomic_write_text(folder / f"{stem}_timings.json", json.dumps(times, indent=2) + "\n")]
            paths += study.write_figures(folder, stem, timings)
        return paths

    def html(self) -> str:
        parts = []
        for _, s in self.studies:
            rows = [[m.label, fmt(m.values[-1], ".3f"), fmt(m.extrapolated, ".3f"), fmt(m.error_estimate, ".2g"),
                     fmt(m.order, ".2f"), fmt(None if m.error_to_exact is None else m.error_to_exact[-1], ".2e")]
                    for m in s.modes]
            parts.append(table(["mode", "finest [Hz]", "extrapolated [Hz]", "est err [Hz]", "order", "rel err [-]"],
                               rows, caption=f"{s.model} {s.system}: {s.parameter}, {len(s.dofs)} rungs up to "
                                             f"{s.dofs[-1]} DOFs"))
        return page(f"convergence: system {self.system}", *parts)


@dataclass(frozen=True)
class SweepOutcome(Delegate, ResultMixin):
    """``dx.sweep``: a sweep's :class:`~diskxval.workflows.sweep.result.SweepResult` (``result``) and its folder."""
    result: object = field(repr=False)
    out: Path | None = None
    _wrapped = "result"

    def to_dict(self) -> dict:
        return self.result.to_dict()

    def to_json(self, timings: bool = False) -> str:
        """``sweep --json``: strict JSON (no NaN), as the store's ``sweep.json``."""
        return json.dumps(self.to_dict(), indent=2, allow_nan=False) + "\n"

    def summary(self) -> str:
        return self.result.summary()

    def to_xarray(self):
        """The gridded ``xarray.Dataset`` (the definition's dimensions, and ``mode``)."""
        return self.result.dataset

    def save(self, folder) -> list:
        """``sweep.json`` and the trust map (``index.html`` + PNGs) in ``folder``."""
        return self.result.save(folder) + self.result.plot(folder)

    def worst(self) -> list:
        """Per point: its parameters, status, largest |error| [%] and lowest MAC of its pairs (None without FE)."""
        out = []
        for p in self.to_dict()["points"]:
            pairs = p.get("pairs") or []
            errs = [abs(q["error_pct"]) for q in pairs if q["error_pct"] is not None and np.isfinite(q["error_pct"])]
            out.append({"params": p["params"], "status": p["status"], "max_abs_error_pct": max(errs, default=None),
                        "min_mac": min((q["mac"] for q in pairs), default=None)})
        return out

    def plot(self):
        """The largest |reduced - FE| / FE [%] per point (against the first swept value), the tolerance dotted."""
        from .figure_agg import subplots
        w = [r for r in self.worst() if r["max_abs_error_pct"] is not None]
        fig, ax = subplots(figsize=(6.4, 3.6))
        key = next(iter(w[0]["params"])) if w else "point"
        ax.plot([r["params"][key] for r in w] if w else [], [r["max_abs_error_pct"] for r in w], "o")
        ax.axhline(self.result.tol_pct, color="0.5", ls=":")
        ax.set(xlabel=key, ylabel="largest |error| [%]", title=f"sweep {self.result.case.name} {self.result.system}")
        ax.grid(alpha=0.3)
        tight_layout(fig)
        return fig

    def html(self) -> str:
        tol = self.result.tol_pct
        w = self.worst()
        rows = [[", ".join(f"{k}={v:g}" for k, v in r["params"].items()), r["status"],
                 fmt(r["max_abs_error_pct"], ".3f"), fmt(r["min_mac"], ".4f")] for r in w]
        marks = [["", "" if r["status"] == "ok" else "bad", mark(r["max_abs_error_pct"], tol), ""] for r in w]
        return page(self.result.summary().splitlines()[0],
                    table(["point", "status", "largest |error| [%]", "lowest MAC"], rows, marks,
                          caption=f"reduced vs FE per point (green: <= {tol:g} %)", text_columns=(0, 1)),
                    *[paragraph(s) for s in self.to_dict()["answer"]])


@dataclass(frozen=True)
class ValidateResult(Delegate, ResultMixin):
    """``dx.validate``: the report (:class:`~diskxval.workflows.report.Report`) published in ``out``."""
    report: object = field(repr=False)
    out: Path
    case: str = ""
    _wrapped = "report"

    @property
    def passed(self) -> bool:
        return self.report.passed

    def to_dict(self) -> dict:
        """``validate --json``: the verdict, every check, and where the report is."""
        return {"case": self.case, "passed": self.report.passed, "out": str(self.out),
                "report": str(Path(self.out) / "index.html"), "checks": [c.to_dict() for c in self.report.checks]}

    def summary(self) -> str:
        """The verdict line and each failed check, as ``diskxval validate`` prints them."""
        checks = self.report.checks
        failed = [c for c in checks if not c.passed]
        lines = [f"{'PASS' if self.passed else 'FAIL'}: {len(checks) - len(failed)}/{len(checks)} checks pass; "
                 f"report in {self.out}/index.html"]
        return "\n".join(lines + [f"  FAIL {c.name}: {c.value:.4g} > {c.tolerance:.4g} {c.unit}" for c in failed])

    def to_dataframe(self):
        return _dataframe([c.to_dict() for c in self.report.checks])

    def plot(self):
        """Each check's value over its tolerance (1 is the limit; red: failed)."""
        from .figure_agg import subplots
        checks = self.report.checks
        fig, ax = subplots(figsize=(6.4, 0.6 + 0.25 * max(len(checks), 1)))
        ratio = [c.value / c.tolerance if c.tolerance and np.isfinite(c.value) else (0.0 if c.passed else 2.0)
                 for c in checks]
        ax.barh(range(len(checks)), ratio, color=["C2" if c.passed else "C3" for c in checks])
        ax.axvline(1.0, color="k", lw=0.8)
        ax.set_yticks(range(len(checks)), [c.name for c in checks], fontsize=6)
        ax.set_xlabel("value / tolerance")
        tight_layout(fig)
        return fig

    def save(self, folder) -> list:
        """The report's files in ``folder``: copied from ``out`` (the report itself is published there)."""
        import shutil
        folder, src = Path(folder), Path(self.out)
        if folder.resolve() != src.resolve():
            shutil.copytree(src, folder, dirs_exist_ok=True)
        return sorted(p for p in folder.rglob("*") if p.is_file() and not p.name.startswith("."))

    def html(self) -> str:
        checks = self.report.checks
        rows = [[c.name, "PASS" if c.passed else "FAIL", fmt(c.value), fmt(c.tolerance), c.unit, c.description]
                for c in checks]
        marks = [["", "ok" if c.passed else "bad", "", "", "", ""] for c in checks]
        return page(self.summary().splitlines()[0],
                    table(["check", "result", "value", "tolerance", "unit", "what"], rows, marks,
                          text_columns=(0, 1, 4, 5)))


__all__ = ["ModesResult", "CompareResult", "ConvergeResult", "SweepOutcome", "ValidateResult", "default_band_hz",
           "model_notes", "DEFAULT_BAND_HZ"]
