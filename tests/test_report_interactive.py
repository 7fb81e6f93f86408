"""The report's interactive figures and page fixes, without a browser (tests/test_report_browser.py opens them).

* the Campbell figure is built from the Campbell result's JSON form: every branch of both models, the critical
  speeds marked, each point's hover naming label, whirl, MAC and error (the error recomputable from the stored
  frequencies);
* the page loads plotly.js once, from its own folder (no network: it works offline), in fixed-id divs, so the same
  results give the same bytes; a page without an interactive figure carries no plotly.js at all;
* every report image is a link to its own full-size file;
* table headers break only between words (the CSS).
"""
from __future__ import annotations

import json
import re
from html.parser import HTMLParser
from pathlib import Path

import pytest

from diskxval.workflows import report_interactive as ri
from diskxval.workflows.report import CSS, Report, Section, Table

ROOT = Path(__file__).resolve().parents[1]


def _branch(k, label, freqs, part="disk", whirl="forward"):
    return {"branch": k, "label": label, "frequency_hz": freqs, "labels": [f"{label} {whirl}"] * len(freqs),
            "part": [part] * len(freqs), "mac_step": [1.0] + [0.9995] * (len(freqs) - 1)}


def campbell_result() -> dict:
    """Two models over 0..10000 rpm: the reduced at 3 speeds, the FE at 2; one critical speed, one veering."""
    red = {"model": "reduced", "speeds_rpm": [0.0, 5000.0, 10000.0], "veerings": [],
           "branches": [_branch(0, "(0,2) disk", [100.0, 105.0, 110.0]),
                        _branch(1, "(1,1) rocking", [300.0, 250.0, 200.0], "rocking", "backward")]}
    fem = {"model": "fem", "speeds_rpm": [0.0, 10000.0],
           "veerings": [{"speed_rpm": 5000.0, "freq_hz": 200.0, "labels_before": ["a", "b"], "gap_hz": 3.0}],
           "branches": [_branch(0, "(0,2) disk", [100.0, 100.0]),
                        _branch(1, "(1,1) rocking", [300.0, 200.0], "rocking", "backward")]}
    return {"case": "test", "system": "full", "orders": [1, 2], "fmax_hz": 400.0, "models": [red, fem],
            "critical_speeds": [{"model": "fem", "label": "(0,2) disk backward", "n": 2, "s": 0, "order": 0,
                                 "speed_rpm": 9000.0, "frequency_hz": 0.0}],
            "instabilities": [], "branch_agreement": [{"branches": [0, 0], "mac": 0.99871}, {"branches": [1, 1]}]}


def test_campbell_figure_draws_every_branch_marks_critical_speeds_and_hovers_label_whirl_mac_error():
    fig = ri.campbell_figure(campbell_result())
    by_name = {t.name: t for t in fig.data}
    branches = [t for t in fig.data if t.legendgroup in ("reduced", "fem")]
    assert len(branches) == 4 and [t.legendgroup for t in branches] == ["reduced", "reduced", "fem", "fem"]
    crit = by_name["critical speeds"]
    assert list(crit.x) == [9000.0] and crit.marker.symbol == "diamond"
    assert {s.x0 for s in fig.layout.shapes} == {9000.0}   # and a vertical line at it
    assert "veerings" in by_name and "1X" in by_name and "2X" in by_name
    fe0 = branches[2]
    for word in ("customdata[0]", "whirl", "MAC", "error"):
        assert word in fe0.hovertemplate
    label, whirl, part, mac, err, pair_mac = fe0.customdata[1]
    assert (label, whirl, part, mac) == ("(0,2) disk forward", "forward", "disk", "0.9995")
    assert err == "+10.000 % at this speed"   # (110 - 100) / 100: the reduced branch at the FE's speed
    # the pairing MAC (reduced vs FE, the one that paired the branches) on both members; none stored: "-"
    assert pair_mac == branches[0].customdata[0][5] == "0.9987" and "reduced vs FE" in fe0.hovertemplate
    assert branches[3].customdata[0][5] == "-"
    assert branches[0].customdata[0][4] == "+10.000 % worst over the FE speeds"
    assert branches[3].customdata[0][1] == "backward"
    assert fig.layout.yaxis.range[1] == 400.0 and fig.layout.xaxis.title.text == "speed [rpm]"


def test_campbell_figure_of_the_committed_report_results():
    # the real results.json (what validate writes): every branch becomes a trace, nothing is recomputed
    data = json.loads((ROOT / "reports/examples/paper/results.json").read_text())["results"]["campbell"]
    fig = ri.campbell_figure(data)
    n = sum(len(m["branches"]) for m in data["models"])
    assert len([t for t in fig.data if t.legendgroup in ("reduced", "fem")]) == n
    fe = [t for t in fig.data if t.legendgroup == "fem"]
    assert all(row[4].endswith("at this speed") for t in fe for row in t.customdata)  # every FE branch paired


def _report(results) -> Report:
    r = Report("t", intro="x")
    s = r.add(Section("Campbell"))
    s.figures += [("campbell_full.png", "Campbell diagram"), ("images/full_00_00.png", "a mode")]
    s.tables.append(Table(["check", "result", "tolerance"], [["a", "PASS", "1"]]))
    r.results = results
    return r


def test_the_page_embeds_plotly_once_inline_with_fixed_ids_and_the_same_bytes(tmp_path):
    page = _report({"campbell": campbell_result()}).html()
    assert page.count('id="plotly-campbell-full"') == 1
    # nothing from the network: the one script is plotly.js from the report's own folder
    assert re.findall(r"<script[^>]*\bsrc\s*=\s*['\"]([^'\"]+)", page) == ["plotly.min.js"]
    head = ri.plotly_script()[:200]
    assert page.count(head) == 1 and page.index(head) < page.index("<body>")  # plotly.js once, in the head
    assert "cdn.plot.ly/plotly" not in page.replace(ri.plotly_script(), "")
    assert _report({"campbell": campbell_result()}).html() == page   # no random div ids
    r = _report({"campbell": campbell_result()})
    r.write(tmp_path)
    md = (tmp_path / "report.md").read_text()
    assert "](campbell_full.png)" in md   # report.md keeps the static PNG
    assert (tmp_path / "index.html").read_text() == page
    from plotly.offline import get_plotlyjs
    assert (tmp_path / "plotly.min.js").read_text() == get_plotlyjs()   # the library the page loads, offline


def test_an_interactive_figure_drawn_by_its_step_is_the_page_s_and_is_not_drawn_again(monkeypatch):
    from diskxval.workflows import report as rep
    results = {"campbell": campbell_result()}
    page = _report(results).html()
    r = _report(results)
    live = rep.live_figures(r.sections[0].figures, results)   # what validate does as the step ends
    assert list(live) == ["campbell_full.png"]                  # the PNG of a mode has no interactive form
    r.sections[0].live.update(live)

    def drawn_again(path, *args):
        if path in live:
            raise AssertionError("the interactive figure was drawn again while writing the page")
        return ri.interactive_figure(path, *args)
    monkeypatch.setattr(rep, "interactive_figure", drawn_again)
    assert r.html() == page   # the same bytes, the figure not drawn a second time
    with pytest.raises(AssertionError, match="drawn again"):
        _report(results).html()   # a section without it draws it as the page is written


def test_a_page_without_an_interactive_figure_carries_no_plotly():
    page = _report({}).html()   # no Campbell result: the PNG as an image, no 4.8 MB script
    assert "plotly-graph-div" not in page and len(page) < 20000
    assert "<img src='campbell_full.png'" in page


class _Images(HTMLParser):
    """Each <img>'s src with the href of the <a> it sits in (None: not in a link)."""

    def __init__(self):
        super().__init__()
        self.stack, self.found = [], []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "a":
            self.stack.append(a.get("href"))
        elif tag == "img":
            self.found.append((a.get("src"), self.stack[-1] if self.stack else None))

    def handle_endtag(self, tag):
        if tag == "a" and self.stack:
            self.stack.pop()


def test_every_report_image_links_to_its_full_size_file():
    p = _Images()
    p.feed(_report({}).html())
    assert len(p.found) == 2 and all(src == href for src, href in p.found), p.found


def _effective(css: str, selector: str) -> dict:
    """The declarations that apply to a bare ``selector`` in order (a later rule wins, as in the cascade)."""
    out = {}
    for block in css.split("}"):
        if "{" not in block:
            continue
        sels, body = block.split("{", 1)
        if selector in (s.strip() for s in sels.split(",")):
            out.update({k.strip(): v.strip() for k, v in (d.split(":", 1) for d in body.split(";") if ":" in d)})
    return out


def test_table_headers_break_only_between_words():
    # "overflow-wrap:anywhere" on th let a squeezed column print "resul t" and "toleranc e"
    th = _effective(CSS, "th")
    assert (th["overflow-wrap"], th["word-break"], th["hyphens"]) == ("normal", "normal", "none"), th
    assert _effective(CSS, "td")["overflow-wrap"] == "anywhere"  # cells still wrap: no table wider than the page


@pytest.mark.parametrize("label, whirl", [("(0,2) disk forward #2", "forward"), ("(0,1) disk standing", "standing"),
                                          ("(0,3) disk backward (reflected)", "backward (reflected)"),
                                          ("(1,1) rocking forward+backward", "forward+backward"), ("(0,0) disk", "-")])
def test_whirl_is_read_from_the_label(label, whirl):
    assert ri.whirl_of(label) == whirl


def test_docstring_examples():
    import doctest
    from diskxval.workflows import report
    for mod in (ri, report):
        res = doctest.testmod(mod)
        assert res.attempted > 0 and res.failed == 0, mod.__name__
