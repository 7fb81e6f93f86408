"""The validation report in a real browser: headless Chromium (Debian ``chromium``) driven by Playwright.

A small report is produced in a temporary folder by the real ``validate`` pipeline (steps ``at_rest``,
``campbell`` and ``convergence`` on coarse settings, the Campbell sweep to 30000 rpm so that it holds critical
speeds: ~35 s; the images step would add a minute of rendering and its PNGs are checked in tests/test_images.py
and tests/test_validate.py), then opened from disk at a 1280 px wide window.  A small sweep's trust map page
is opened too.  The interactive (plotly) figures must render, answer a real mouse hover with the mode's
label, whirl, MAC and error, and hide a trace on a legend click; nothing may be fetched from the network.
``.ci/run`` installs ``chromium``; ``playwright install`` (a browser download) is not used: Playwright
drives the system Chromium through ``executable_path``.
"""
from __future__ import annotations

import os
import shutil
from pathlib import Path
from urllib.parse import unquote, urlparse

import numpy as np
import pytest

from diskxval.case import load_case
from diskxval.workflows import validate

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]
WIDTH = 1280  # px: a laptop page; nothing may stick out sideways
COARSE = ["fem.mesh_size=8e-3", "fem.n_modes=8", "reduced.radial=2", "reduced.plate_modes=8"]
CAMPBELL = ["speeds.campbell=0:30000:31"]   # past the coarse models' order-0 critical speeds (25200-26700 rpm)
SWEEP = ["fem.element=morley", "fem.mesh_size=6e-3", "fem.n_modes=8"]

#: every table header word that the layout split over two lines (a break inside a word)
BROKEN_WORDS_JS = """() => {
  const broken = [];
  for (const th of document.querySelectorAll('th')) {
    const walk = document.createTreeWalker(th, NodeFilter.SHOW_TEXT);
    for (let node = walk.nextNode(); node; node = walk.nextNode()) {
      for (const m of node.data.matchAll(/\\S+/g)) {
        const r = document.createRange();
        r.setStart(node, m.index); r.setEnd(node, m.index + m[0].length);
        const tops = new Set(Array.from(r.getClientRects()).filter(b => b.width > 0).map(b => Math.round(b.top)));
        if (tops.size > 1) broken.push(m[0]);
      }
    }
  }
  return broken;
}"""

#: each plotly figure: id, whether it drew its SVG, its traces' names and legend groups, its drawn traces
PLOTS_JS = """() => Array.from(document.querySelectorAll('.plotly-graph-div')).map(gd => ({
  id: gd.id, svg: gd.querySelectorAll('.main-svg').length,
  names: (gd.data || []).map(t => t.name), groups: (gd.data || []).map(t => t.legendgroup || ''),
  drawn: gd.querySelectorAll('.scatterlayer .trace').length,
  xaxes: Object.keys(gd._fullLayout || {}).filter(k => /^xaxis\\d*$/.test(k)).sort().map(k =>
    [k, gd._fullLayout[k].type, (gd._fullLayout[k].title || {}).text || '']),
}))"""

#: the page position of point ``i`` of trace ``k`` of figure ``id`` (for a real mouse hover)
POINT_JS = """([id, k, i]) => {
  const gd = document.getElementById(id), t = gd._fullData[k];
  const xa = gd._fullLayout[t.xaxis.replace('x', 'xaxis')], ya = gd._fullLayout[t.yaxis.replace('y', 'yaxis')];
  const box = gd.querySelector('.draglayer .' + t.xaxis + t.yaxis + ' .nsewdrag').getBoundingClientRect();
  return [box.left + xa.l2p(xa.d2l(t.x[i])), box.top + ya.l2p(ya.d2l(t.y[i]))];
}"""

OVERFLOW_JS = """() => {
  const w = document.documentElement.clientWidth;
  const wide = Array.from(document.querySelectorAll('table, figure, img, pre, nav'))
    .map(e => { const r = e.getBoundingClientRect(); return [e.tagName, Math.round(r.left), Math.round(r.right)]; })
    .filter(x => x[1] < 0 || x[2] > w);
  return {client: w, scroll: document.documentElement.scrollWidth, wide: wide};
}"""


def _browser():
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        sync_playwright = None
    missing = sync_playwright is None or not Path(CHROMIUM).is_file()
    if missing:
        why = "the Python package playwright" if sync_playwright is None else f"Chromium at {CHROMIUM}"
        if os.environ.get("CI"):
            pytest.fail(f"{why} is missing: .ci/run installs it (Debian chromium, pip .[test])")
        pytest.skip(f"{why} not installed (Debian package chromium; pip install -e '.[test]')")
    return sync_playwright


def _hover(page, fig_id, trace, point) -> str:
    """Move the real mouse onto one data point; the hover label's text (plotly draws it in the DOM)."""
    page.locator(f"#{fig_id}").scroll_into_view_if_needed()
    x, y = page.evaluate(POINT_JS, [fig_id, trace, point])
    page.mouse.move(x, y)
    page.wait_for_selector(f"#{fig_id} .hoverlayer .hovertext", timeout=5000)
    text = page.evaluate(f"document.querySelector('#{fig_id} .hoverlayer').textContent")
    page.mouse.move(1, 1)
    return text


def _legend_toggle(page, fig_id, name) -> tuple:
    """Click the legend entry ``name``; the figure's drawn traces before and after, and the trace's state."""
    before = page.evaluate(f"document.querySelectorAll('#{fig_id} .scatterlayer .trace').length")
    page.locator(f"#{fig_id} .legend .traces").filter(has_text=name).first.click()
    # plotly waits out its double-click delay before toggling
    page.wait_for_function(f"document.getElementById('{fig_id}').data.some(t => t.visible === 'legendonly')",
                           timeout=5000)
    after = page.evaluate(f"document.querySelectorAll('#{fig_id} .scatterlayer .trace').length")
    return before, after


def _gif_motion(page) -> list:
    """Each report GIF as the browser shows it, screenshot now and 300 ms later (it animates): ``(src, decoded,
    share of pixels changed)``. (Screenshots, not a canvas: a file: image taints the canvas.)"""
    import imageio.v3 as iio
    out = []
    for src in page.evaluate("Array.from(document.images).map(i => i.getAttribute('src'))"
                             ".filter(s => s.endsWith('.gif'))"):
        img = page.locator(f"img[src='{src}']").first
        img.scroll_into_view_if_needed()
        ok = page.evaluate(f"(() => {{ const i = document.querySelector(\"img[src='{src}']\"); "
                           "return i.complete && i.naturalWidth > 0; })()")
        a = iio.imread(img.screenshot(), extension=".png")
        page.wait_for_timeout(300)
        b = iio.imread(img.screenshot(), extension=".png")
        same = a.shape == b.shape
        out.append((src, bool(ok), float(np.mean(np.any(a != b, axis=-1))) if same else 1.0))
    return out


def _sweep_page(tmp):
    from diskxval.workflows.sweep import SweepDefinition, run_sweep
    res = run_sweep(load_case("paper", SWEEP), SweepDefinition.from_specs(["disk.h=log:0.2e-3:1e-3:3"], fe="all"),
                    "disk", workers=0, n_modes=3)
    res.plot(tmp)
    return tmp / "index.html"


@pytest.fixture(scope="module")
def opened(tmp_path_factory):
    sync_playwright = _browser()
    out = tmp_path_factory.mktemp("browser") / "report"
    from diskxval.measured import SYNTHETIC
    from diskxval.workflows.validate_measured import with_test
    # with the committed synthetic test, so the modal-test section (tables, MAC figures) is checked too
    validate.run_validate(with_test(load_case("paper", COARSE + CAMPBELL), SYNTHETIC), out,
                          steps=("at_rest", "campbell", "convergence", "animations"))
    trust = _sweep_page(tmp_path_factory.mktemp("trust"))
    messages, requests = [], []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS, headless=True)
        try:
            page = browser.new_page(viewport={"width": WIDTH, "height": 900})
            page.on("console", lambda m: messages.append((m.type, m.text)))
            page.on("pageerror", lambda e: messages.append(("pageerror", str(e))))
            page.on("request", lambda r: requests.append(r.url))
            page.goto((out / "index.html").as_uri(), wait_until="load")
            data = {
                "images": page.evaluate("Array.from(document.images).map(i => [i.getAttribute('src'), i.complete, "
                                        "i.naturalWidth, i.naturalHeight, i.closest('a') && "
                                        "i.closest('a').getAttribute('href')])"),
                "links": page.evaluate("Array.from(document.querySelectorAll('a[href]')).map(a => "
                                       "[a.getAttribute('href'), a.hash ? !!document.getElementById("
                                       "decodeURIComponent(a.hash.slice(1))) : null])"),
                "layout": page.evaluate(OVERFLOW_JS),
                "tables": page.evaluate("document.querySelectorAll('table').length"),
                "plots": page.evaluate(PLOTS_JS),
                "broken": {WIDTH: page.evaluate(BROKEN_WORDS_JS)},
            }
            data["gifs"] = _gif_motion(page)
            k = next(i for i, g in enumerate(data["plots"][0]["groups"]) if g == "fem")
            data["hover"] = _hover(page, "plotly-campbell-full", k, 3)
            data["toggle"] = _legend_toggle(page, "plotly-campbell-full", data["plots"][0]["names"][0])
            page.set_viewport_size({"width": 800, "height": 900})   # the narrowest page the layout is made for
            data["broken"][800] = page.evaluate(BROKEN_WORDS_JS)
            # the measurement itself can fail: the old rule (headers wrap anywhere) splits words at 800 px
            page.add_style_tag(content="th{overflow-wrap:anywhere !important}")
            data["broken_control"] = page.evaluate(BROKEN_WORDS_JS)
            page.set_viewport_size({"width": WIDTH, "height": 900})
            # the overflow check itself can fail: a table wider than the page is reported
            page.evaluate("() => { const t = document.createElement('table'); t.style.width = '2000px'; t.style.maxWidth = 'none';"
                          " t.innerHTML = '<tr><td>x</td></tr>'; document.body.appendChild(t); }")
            data["control"] = page.evaluate(OVERFLOW_JS)
            page.goto(trust.as_uri(), wait_until="load")
            data["trust"] = {"plots": page.evaluate(PLOTS_JS), "hover": _hover(page, "trust-1d", 0, 1)}
        finally:
            browser.close()
    return out, data, messages, requests


def test_the_travelling_wave_gifs_play(opened):
    # the report's two animations (lowest forward/backward pair): the browser decodes each and shows it moving
    # (measured: a few % of the pixels change in 300 ms at 20 fps); the file itself has >= 24 frames, all distinct
    import imageio.v3 as iio
    out, data, _, _ = opened
    gifs = data["gifs"]
    assert len(gifs) == 2 and all(ok for _, ok, _ in gifs), gifs
    assert all(moved > 1e-3 for _, _, moved in gifs), gifs
    for src, _, _ in gifs:
        frames = iio.imread(out / src, index=None)
        assert frames.shape[0] >= 24
        assert min(np.abs(frames[k].astype(int) - frames[k + 1]).mean() for k in range(len(frames) - 1)) > 0


def test_every_image_decodes(opened):
    out, data, _, _ = opened
    imgs = data["images"]
    assert len(imgs) >= 4  # the convergence figures of the coarse report (4 measured)
    bad = [src for src, complete, w, h, _ in imgs if not (complete and w > 0 and h > 0)]
    assert not bad, bad


def test_every_internal_link_resolves(opened):
    out, data, _, _ = opened
    links = data["links"]
    assert len(links) >= 3  # the contents list links every section
    for href, anchor_found in links:
        u = urlparse(href)
        if u.scheme in ("http", "https", "mailto"):
            continue  # not internal
        if href.startswith("#"):
            assert anchor_found, href  # an element with that id exists in the page
        else:
            assert (out / unquote(u.path)).is_file(), href


def test_nothing_overflows_a_1280_px_page(opened):
    _, data, _, _ = opened
    lay = data["layout"]
    assert data["tables"] >= 6  # checks, comparison, convergence and modal-test tables
    assert any("mac_" in (src or "") for src, *_ in data["images"])  # the test's MAC figures are on the page
    assert lay["client"] <= WIDTH and lay["scroll"] <= lay["client"], lay
    assert lay["wide"] == [], lay["wide"]
    # and the same measurement does see an element that sticks out
    assert data["control"]["scroll"] > WIDTH and data["control"]["wide"]


def test_no_console_errors(opened):
    _, _, messages, _ = opened
    assert [m for m in messages if m[0] in ("error", "pageerror")] == []


def test_nothing_is_fetched_from_the_network(opened):
    # plotly.js comes from the report's own folder: the pages work offline (a CDN script would show here as an https
    # request)
    _, _, _, requests = opened
    assert requests and all(u.split(":", 1)[0] in ("file", "data", "blob", "about") for u in requests), requests


def test_every_image_links_to_its_full_size_file(opened):
    _, data, _, _ = opened
    assert all(href == src for src, *_, href in data["images"]), data["images"]


def test_table_headers_never_break_inside_a_word(opened):
    _, data, _, _ = opened
    assert data["broken"] == {WIDTH: [], 800: []}
    assert data["broken_control"], "the measurement must see a word split when headers may wrap anywhere"


def test_the_campbell_figure_renders_hovers_and_toggles(opened):
    out, data, _, _ = opened
    plots = {p["id"]: p for p in data["plots"]}
    camp = plots["plotly-campbell-full"]
    assert camp["svg"] >= 1 and camp["drawn"] >= 10   # drawn, every branch of both models a trace
    assert {"reduced", "fem"} <= set(camp["groups"]) and "critical speeds" in camp["names"]
    assert camp["xaxes"] == [["xaxis", "linear", "speed [rpm]"]]
    hover = data["hover"]
    for word in ("fem", "rpm", "whirl", "MAC", "error", "disk"):
        assert word in hover, hover
    before, after = data["toggle"]
    assert after == before - 1   # the clicked branch left the plot; the DOM changed
    page = (out / "index.html").read_text()
    assert page.count('src="plotly.min.js"') == 1 and (out / "plotly.min.js").is_file()   # loaded once, offline


def test_the_trust_map_page_renders_on_log_axes_with_units_and_hovers(opened):
    _, data, _, _ = opened
    (fig,) = data["trust"]["plots"]
    assert fig["id"] == "trust-1d" and fig["svg"] >= 1 and fig["drawn"] >= 2
    assert ["xaxis2", "log", "disk.h [m]"] in fig["xaxes"]
    hover = data["trust"]["hover"]
    for word in ("disk family", "worst |error|", "whirl", "lowest MAC"):
        assert word in hover, hover
