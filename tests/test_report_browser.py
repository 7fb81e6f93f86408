"""The validation report in a real browser: headless Chromium (Debian ``chromium``) driven by Playwright.

A small report is produced in a temporary folder by the real ``validate`` pipeline (steps ``at_rest``
and ``convergence`` on coarse settings: ~17 s; the images step would add a minute of rendering and its
PNGs are checked in tests/test_images.py and tests/test_validate.py), then opened from disk at a
1280 px wide window.  ``.ci/run`` installs ``chromium``; ``playwright install`` (a browser download)
is not used: Playwright drives the system Chromium through ``executable_path``.
"""
from __future__ import annotations

import os
import shutil
from pathlib import Path
from urllib.parse import unquote, urlparse

import pytest

from diskxval.case import load_case
from diskxval.workflows import validate

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]
WIDTH = 1280  # px: a laptop page; nothing may stick out sideways
COARSE = ["fem.mesh_size=8e-3", "fem.n_modes=8", "reduced.radial=2", "reduced.plate_modes=8"]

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


@pytest.fixture(scope="module")
def opened(tmp_path_factory):
    sync_playwright = _browser()
    out = tmp_path_factory.mktemp("browser") / "report"
    from diskxval.measured import SYNTHETIC
    from diskxval.workflows.validate_measured import with_test
    # with the committed synthetic test, so the modal-test section (tables, MAC figures) is checked too
    validate.run_validate(with_test(load_case("paper", COARSE), SYNTHETIC), out, steps=("at_rest", "convergence"))
    messages = []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS, headless=True)
        try:
            page = browser.new_page(viewport={"width": WIDTH, "height": 900})
            page.on("console", lambda m: messages.append((m.type, m.text)))
            page.on("pageerror", lambda e: messages.append(("pageerror", str(e))))
            page.goto((out / "index.html").as_uri(), wait_until="load")
            data = {
                "images": page.evaluate("Array.from(document.images).map(i => [i.getAttribute('src'), i.complete, "
                                        "i.naturalWidth, i.naturalHeight])"),
                "links": page.evaluate("Array.from(document.querySelectorAll('a[href]')).map(a => "
                                       "[a.getAttribute('href'), a.hash ? !!document.getElementById("
                                       "decodeURIComponent(a.hash.slice(1))) : null])"),
                "layout": page.evaluate(OVERFLOW_JS),
                "tables": page.evaluate("document.querySelectorAll('table').length"),
            }
            # the overflow check itself can fail: a table wider than the page is reported
            page.evaluate("() => { const t = document.createElement('table'); t.style.width = '2000px'; t.style.maxWidth = 'none';"
                          " t.innerHTML = '<tr><td>x</td></tr>'; document.body.appendChild(t); }")
            data["control"] = page.evaluate(OVERFLOW_JS)
        finally:
            browser.close()
    return out, data, messages


def test_every_image_decodes(opened):
    out, data, _ = opened
    imgs = data["images"]
    assert len(imgs) >= 4  # the convergence figures of the coarse report (4 measured)
    bad = [src for src, complete, w, h in imgs if not (complete and w > 0 and h > 0)]
    assert not bad, bad


def test_every_internal_link_resolves(opened):
    out, data, _ = opened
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
    _, data, _ = opened
    lay = data["layout"]
    assert data["tables"] >= 6  # checks, comparison, convergence and modal-test tables
    assert any("mac_" in (src or "") for src, *_ in data["images"])  # the test's MAC figures are on the page
    assert lay["client"] <= WIDTH and lay["scroll"] <= lay["client"], lay
    assert lay["wide"] == [], lay["wide"]
    # and the same measurement does see an element that sticks out
    assert data["control"]["scroll"] > WIDTH and data["control"]["wide"]


def test_no_console_errors(opened):
    _, _, messages = opened
    assert [m for m in messages if m[0] in ("error", "pageerror")] == []
