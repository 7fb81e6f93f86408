"""The validation report document: sections, tables, figures, checks -> index.html, report.md, results.json.

This module only *renders*; :mod:`workflows.validate` decides what goes in.  A figure that has an
interactive form (the Campbell diagram, drawn from its result in ``results``) is a plotly figure in
``index.html`` (:mod:`workflows.report_interactive`: plotly.js once, from the report folder, fixed div ids) and its PNG in
``report.md``; every other image in the HTML is a link to its full-size file.
Everything is written into a staging folder whose files are then renamed one by
one into the output folder (:class:`diskxval.io.OwnedFolder`), so an interrupted
run leaves the previous report intact and a user's own files are never touched.
"""
from __future__ import annotations

import html
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

from diskxval.io import atomic_write_text, jsonable, split_timings

from .report_interactive import has_interactive, interactive_figure, plotly_script, write_plotly_js

#: the page's style.  Cells wrap anywhere (a long token never widens a table past the page), but a header
#: breaks only between words: with ``anywhere`` its narrowest width is one letter, so a table squeezed by a
#: long column printed "resul t" and "toleranc e".  Images are shown at most 560 px wide, each a link to its
#: full-size file (the Campbell labels are readable only there); an interactive figure takes the full width.
CSS = ("body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222}"
       "table{border-collapse:collapse;margin:1em 0;font-size:90%;max-width:100%}td,th{border:1px solid #bbb;"
       "padding:3px 7px;text-align:right;overflow-wrap:anywhere}"
       "th{background:#eee;overflow-wrap:normal;word-break:normal;hyphens:none}"
       "caption{text-align:left;font-style:italic}"
       ".PASS{color:#070;font-weight:bold}.FAIL{color:#b00;font-weight:bold}"
       "figure{display:inline-block;margin:0.5em;vertical-align:top;max-width:calc(100% - 1em)}"
       "figure.interactive{display:block;width:calc(100% - 1em)}"
       "img{max-width:min(560px,100%);height:auto;border:1px solid #ddd}"
       "figcaption{font-size:85%;max-width:560px}figure.interactive figcaption{max-width:none}"
       "nav li{margin:0.15em 0}")


@dataclass(frozen=True)
class Check:
    """One PASS/FAIL statement: ``value`` compared with ``tolerance`` (``value <= tolerance`` passes)."""
    name: str
    description: str
    value: float
    tolerance: float
    unit: str = ""

    @property
    def passed(self) -> bool:
        return bool(math.isfinite(self.value) and self.value <= self.tolerance)

    def to_dict(self) -> dict:
        return {"name": self.name, "description": self.description,
                "value": self.value if math.isfinite(self.value) else None, "tolerance": self.tolerance,
                "unit": self.unit, "passed": self.passed}


@dataclass
class Table:
    """A table with a header row; cells are already formatted strings."""
    header: Sequence[str]
    rows: Sequence[Sequence[str]]
    caption: str = ""

    def markdown(self) -> str:
        out = [f"*{self.caption}*", ""] if self.caption else []
        out.append("| " + " | ".join(self.header) + " |")
        out.append("|" + "|".join("---" for _ in self.header) + "|")
        out += ["| " + " | ".join(str(c) for c in r) + " |" for r in self.rows]
        return "\n".join(out)

    def html(self) -> str:
        head = "".join(f"<th>{html.escape(str(h))}</th>" for h in self.header)
        body = "".join("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in r) + "</tr>" for r in self.rows)
        cap = f"<caption>{html.escape(self.caption)}</caption>" if self.caption else ""
        return f"<table>{cap}<thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


@dataclass
class Section:
    title: str
    text: str = ""                       #: paragraphs, blank-line separated (plain text)
    tables: list = field(default_factory=list)
    figures: list = field(default_factory=list)   #: (relative path, caption)
    checks: list = field(default_factory=list)
    #: ``{figure path: HTML}``: interactive figures drawn where the step ran (:func:`live_figures`), so that
    #: writing the report does not draw them after every step has finished; a figure not here is drawn then
    live: dict = field(default_factory=dict)


@dataclass
class Report:
    """Collects sections and results; :meth:`write` renders them."""
    title: str
    intro: str = ""
    sections: list = field(default_factory=list)
    results: dict = field(default_factory=dict)
    timings: dict = field(default_factory=dict)

    def add(self, section: Section) -> Section:
        self.sections.append(section)
        return section

    @property
    def checks(self) -> list:
        return [c for s in self.sections for c in s.checks]

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    # -- rendering ------------------------------------------------------------
    def summary_table(self) -> Table:
        rows = [[c.name, "PASS" if c.passed else "FAIL", _fmt(c.value) + (f" {c.unit}" if c.unit else ""),
                 _fmt(c.tolerance) + (f" {c.unit}" if c.unit else ""), c.description] for c in self.checks]
        return Table(["check", "result", "value", "tolerance", "what"], rows)

    def markdown(self) -> str:
        out = [f"# {self.title}", "", f"**Overall: {'PASS' if self.passed else 'FAIL'}** "
               f"({sum(c.passed for c in self.checks)}/{len(self.checks)} checks pass)", "", self.intro, "",
               "## Checks", "", self.summary_table().markdown(), ""]
        for s in self.sections:
            out += [f"## {s.title}", ""]
            if s.text:
                out += [s.text, ""]
            for t in s.tables:
                out += [t.markdown(), ""]
            for path, cap in s.figures:
                out += [f"![{cap}]({path})", "", f"*{cap}*", ""]
        if self.timings:
            out += ["## Timings", "", Table(["step", "seconds"],
                                           [[k, f"{v:.2f}"] for k, v in self.timings.items()]).markdown(), ""]
        return "\n".join(out)

    def html(self) -> str:
        """The report as one HTML page: contents with in-page links, sections, tables, figures.

        Laid out for a page of any width down to ~800 px: tables and figures never exceed the text
        width (long cells wrap, images scale down), so nothing overflows sideways.
        """
        verdict = "PASS" if self.passed else "FAIL"
        ids = _anchors(["Checks"] + [s.title for s in self.sections] + (["Timings"] if self.timings else []))
        toc = "".join(f"<li><a href='#{a}'>{html.escape(t)}</a></li>" for t, a in ids)
        live = any(has_interactive(p, self.results) for s in self.sections for p, _ in s.figures)
        parts = [f"<!doctype html><html lang='en'><head><meta charset='utf-8'>"
                 "<meta name='viewport' content='width=device-width, initial-scale=1'>"
                 f"<title>{html.escape(self.title)}</title>"
                 f"<style>{CSS}</style>{plotly_script() if live else ''}</head>"
                 f"<body><h1>{html.escape(self.title)}</h1>",
                 f"<p class='{verdict}'>Overall: {verdict} ({sum(c.passed for c in self.checks)}/"
                 f"{len(self.checks)} checks pass)</p>", _paras(self.intro),
                 f"<nav><h2>Contents</h2><ul>{toc}</ul></nav>",
                 f"<h2 id='{ids[0][1]}'>Checks</h2>", self.summary_table().html()
                 .replace("<td>PASS</td>", "<td class='PASS'>PASS</td>").replace("<td>FAIL</td>", "<td class='FAIL'>FAIL</td>")]
        for s, (_, a) in zip(self.sections, ids[1:]):
            parts.append(f"<h2 id='{a}'>{html.escape(s.title)}</h2>{_paras(s.text)}")
            parts += [t.html() for t in s.tables]
            parts += [figure_html(p, c, self.results, s.live.get(p)) for p, c in s.figures]
        if self.timings:
            parts.append(f"<h2 id='{ids[-1][1]}'>Timings</h2>" + Table(["step", "seconds"],
                                                    [[k, f"{v:.2f}"] for k, v in self.timings.items()]).html())
        parts.append("</body></html>")
        return "\n".join(parts)

    def to_dict(self) -> dict:
        return {"title": self.title, "passed": self.passed, "checks": [c.to_dict() for c in self.checks],
                "results": jsonable(self.results), "timings": self.timings,
                "figures": [p for s in self.sections for p, _ in s.figures]}

    def write(self, folder: Path) -> list:
        """Write ``index.html``, ``report.md``, ``results.json`` and ``timings.json`` into ``folder``.

        Timings go to ``timings.json`` only: the other three files depend on the inputs alone, so
        identical inputs give byte-identical files (a committed example report does not change on re-runs).
        ``timings.json`` holds ``steps`` (each step's wall-clock seconds and ``total``) and ``results``:
        every ``"timings"`` entry of the results (:func:`diskxval.io.split_timings`) under its path, e.g.
        ``"results.at_rest.disk.timings": {"reduced_s": ..., "fem_s": ...}``; nothing else is moved.

        Parameters
        ----------
        folder : Path
            Figures already written there.

        Returns
        -------
        list of Path
        """
        import dataclasses
        folder = Path(folder)
        timeless = dataclasses.replace(self, timings={})
        data = timeless.to_dict()
        data.pop("timings", None)
        data, inner = split_timings(data)  # each result's own "timings" entry (at-rest solves, convergence rungs)
        timings = {"steps": dict(self.timings), "results": inner}
        texts = {"index.html": timeless.html(), "report.md": timeless.markdown(),
                 "results.json": json.dumps(data, indent=2) + "\n",
                 "timings.json": json.dumps(jsonable(timings), indent=2) + "\n"}
        paths = [atomic_write_text(folder / name, text) for name, text in texts.items()]
        if any(has_interactive(p, self.results) for sec in self.sections for p, _ in sec.figures):
            paths.append(write_plotly_js(folder))   # the interactive figures' library, beside the page
        return paths


def figure_html(path: str, caption: str, results: dict, live: str | None = None) -> str:
    """One report figure in HTML: the interactive figure where there is one, else the image as a link to itself.

    Parameters
    ----------
    path : str
        The figure's file, relative to the report folder.
    caption : str
    results : dict
        The report's results, from which :func:`workflows.report_interactive.interactive_figure` draws.
    live : str, optional
        The interactive figure already drawn (:func:`live_figures`); else drawn here from ``results``.

    Returns
    -------
    str
        A ``<figure>``; the PNG stays linked from an interactive one (report.md shows the PNG).

    Example
    -------
    >>> figure_html("a.png", "A", {})
    "<figure><a href='a.png' title='full size'><img src='a.png' alt='A'></a><figcaption>A</figcaption></figure>"
    """
    p, c = html.escape(path), html.escape(caption)
    if live is None:
        live = interactive_figure(path, results, figure_div_id(path))
    if live is None:
        return (f"<figure><a href='{p}' title='full size'><img src='{p}' alt='{c}'></a>"
                f"<figcaption>{c}</figcaption></figure>")
    return (f"<figure class='interactive'>{live}<figcaption>{c}. Interactive: a point's hover gives its label, "
            "whirl, MAC and error; a legend entry hides or shows its trace (double-click: only that one). "
            f"<a href='{p}'>The static figure</a>.</figcaption></figure>")


def figure_div_id(path: str) -> str:
    """The ``<div>`` id of the interactive figure of ``path``: fixed, so that the page's bytes are.

    Example
    -------
    >>> figure_div_id("campbell_full.png")
    'plotly-campbell-full'
    """
    return "plotly-" + _anchors([Path(path).with_suffix("").as_posix()])[0][1]


def live_figures(figures, results: dict) -> dict:
    """``{path: HTML}`` of the interactive ones among ``figures``, drawn from a step's ``results``.

    validate calls it as each step ends, where the step ran (a lane, the second process): the Campbell diagram's
    plotly figure then costs nothing after the last step (docs/validate.md, Benchmark).  The same HTML as
    :func:`figure_html` draws from the report's results, which hold the step's.

    Parameters
    ----------
    figures : sequence of (str, str)
        A section's ``(path, caption)``.
    results : dict
        The step's results (``{"campbell": ...}``).

    Returns
    -------
    dict

    Example
    -------
    >>> live_figures([("a.png", "A")], {})
    {}
    """
    drawn = {p: interactive_figure(p, results, figure_div_id(p)) for p, _ in figures}
    return {p: html for p, html in drawn.items() if html is not None}


def _anchors(titles) -> list:
    """``(title, id)`` with unique, URL-safe ids (``"Campbell diagram"`` -> ``"campbell-diagram"``)."""
    import re
    out, seen = [], set()
    for t in titles:
        base = re.sub(r"[^a-z0-9]+", "-", t.lower()).strip("-") or "section"
        a, k = base, 2
        while a in seen:
            a, k = f"{base}-{k}", k + 1
        seen.add(a)
        out.append((t, a))
    return out


def _paras(text: str) -> str:
    return "".join(f"<p>{html.escape(p.strip())}</p>" for p in text.split("\n\n") if p.strip())


def _fmt(x: Any) -> str:
    if isinstance(x, float):
        if not math.isfinite(x):
            return "n/a"
        return f"{x:.4g}"
    return str(x)
