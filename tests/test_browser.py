"""Open every page of the built book in headless Chromium and check it.

Checks: MathJax typeset the equations (no raw TeX left outside code), every
image and animation frame loaded, no error output or traceback is shown,
internal links resolve, and nothing is wider than the content column.
Saves screenshots of the scorecard and the simulation chapter under
``_build/screenshots``. Without Chromium, playwright or a MathJax the pages
can load (a local one through TSPAPER_MATHJAX_DIR, or the CDN) this skips
with its reason, unless TSPAPER_REQUIRE_BROWSER=1 (set by .ci/run).
"""

from __future__ import annotations

import functools
import http.server
import os
import shutil
import threading
from urllib.parse import urljoin, urlparse

import pytest

from .book_build import ROOT, chapters

pytestmark = [pytest.mark.notebooks, pytest.mark.xdist_group("book")]

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
FLAGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]

VISIBLE_TEXT = """() => {
  const main = document.querySelector('main') || document.body;
  const copy = main.cloneNode(true);
  copy.querySelectorAll('pre, code, .cell_input, script, style, mjx-container').forEach(e => e.remove());
  return copy.innerText;
}"""


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


def _unavailable(reason):
    if os.environ.get("TSPAPER_REQUIRE_BROWSER") == "1":
        pytest.fail(f"browser checks required but unavailable: {reason}")
    pytest.skip(reason)


def _need_browser():
    if CHROMIUM is None:
        _unavailable("Chromium is not installed (apt-get install chromium)")
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        _unavailable("playwright is not installed")


def _mathjax_loads(browser, base):
    """Whether the MathJax script of the pages loads (the CDN may be unreachable)."""
    from playwright.sync_api import Error

    page = browser.new_page()
    try:
        page.goto(urljoin(base, f"{chapters()[0]}.html"), wait_until="load")
        # The inline configuration defines window.MathJax; only the loaded
        # script defines MathJax.startup.
        return page.evaluate("() => Boolean(window.MathJax && MathJax.startup)")
    except Error:
        return False
    finally:
        page.close()


@pytest.fixture(scope="module")
def site(built_book):
    _need_browser()
    assert built_book.returncode == 0, built_book.log[-3000:]
    server = http.server.ThreadingHTTPServer(
        ("127.0.0.1", 0),
        functools.partial(_QuietHandler, directory=str(built_book.html)),
    )
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    base = f"http://127.0.0.1:{server.server_address[1]}/"
    from playwright.sync_api import sync_playwright

    try:
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
            try:
                if not _mathjax_loads(browser, base):
                    local = os.environ.get("TSPAPER_MATHJAX_DIR")
                    _unavailable(
                        f"MathJax from TSPAPER_MATHJAX_DIR={local} does not load"
                        if local
                        else "MathJax does not load: the CDN is unreachable and "
                        "TSPAPER_MATHJAX_DIR is unset (see the README)"
                    )
                yield browser, base, built_book.html
            finally:
                browser.close()
    finally:
        server.shutdown()


@pytest.mark.parametrize("chapter", chapters())
def test_page_renders_cleanly_in_chromium(site, chapter):
    browser, base, html = site
    page = browser.new_page(viewport={"width": 1300, "height": 900})
    page.goto(urljoin(base, f"{chapter}.html"), wait_until="load")
    page.evaluate(
        "async () => { if (window.MathJax && MathJax.startup) "
        "{ await MathJax.startup.promise; } }"
    )
    page.wait_for_timeout(300)
    text = page.evaluate(VISIBLE_TEXT)
    raw = [m for m in ("$$", "\\begin", "\\(", "\\[", "\\frac") if m in text]
    assert not raw, f"untypeset TeX on {chapter}: {raw}"
    source = (ROOT / "book" / f"{chapter}.md").read_text()
    if "$" in source:
        assert page.locator("mjx-container").count() > 0, (
            f"no MathJax output on {chapter}"
        )
    broken = page.evaluate(
        "() => Array.from(document.images)"
        ".filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.src)"
    )
    assert not broken, f"images not loaded on {chapter}: {broken[:3]}"
    assert page.locator(".output.traceback, .output.error, .output.stderr").count() == 0
    assert "Traceback (most recent call last)" not in text
    hrefs = page.evaluate(
        "() => Array.from(document.querySelectorAll('a[href]'))"
        ".map(a => a.getAttribute('href'))"
    )
    missing = []
    for href in hrefs:
        url = urlparse(urljoin(f"{base}{chapter}.html", href))
        if url.netloc != urlparse(base).netloc or not url.path.endswith(".html"):
            continue
        target = html / url.path.lstrip("/")
        if not target.exists():
            missing.append(href)
        elif url.fragment and f'id="{url.fragment}"' not in target.read_text():
            missing.append(href)
    assert not missing, f"broken internal links on {chapter}: {missing}"
    if chapter in ("scorecard", "simulation"):
        shots = ROOT / "_build" / "screenshots"
        shots.mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(shots / f"{chapter}.png"), full_page=True)
    page.close()


def _rgb(hex_colour: str) -> str:
    h = hex_colour.lstrip("#")
    return "rgb({}, {}, {})".format(*(int(h[i : i + 2], 16) for i in (0, 2, 4)))


def test_scorecard_fits_the_column_and_colours_every_verdict(site):
    from tspaper.paper.render import VERDICT_COLOURS

    browser, base, _ = site
    page = browser.new_page(viewport={"width": 1300, "height": 900})
    page.goto(urljoin(base, "scorecard.html"), wait_until="load")
    widths = page.evaluate("""() => {
      const t = document.querySelector('table.scorecard');
      const col = document.querySelector('main article') || document.querySelector('main');
      return [t.getBoundingClientRect().width, col.getBoundingClientRect().width];
    }""")
    assert widths[0] <= widths[1] + 1, (
        f"scorecard {widths[0]} px wider than column {widths[1]} px"
    )
    chips = page.evaluate("""() => Array.from(document.querySelectorAll('table.scorecard .sc-chip'))
      .map(c => [c.textContent, getComputedStyle(c).backgroundColor])""")
    rows = page.locator("table.scorecard tbody tr").count()
    assert len(chips) == rows > 0
    wrong = [(v, c) for v, c in chips if c != _rgb(VERDICT_COLOURS[v])]
    assert not wrong, f"verdict chips without their colour: {wrong[:3]}"
    assert page.locator(".sc-summary .sc-chip").count() >= 2
    shots = ROOT / "_build" / "screenshots"
    shots.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(shots / "scorecard-1300px.png"), full_page=True)
    page.close()


# Elements that must fit the content column, and the column itself.
COLUMN = "article.bd-article"
WIDE = {
    "display equation": 'mjx-container[display="true"]',
    "code": "div.highlight pre",
    "table": "table",
    # Any other output (images, HTML); outputs holding one of the elements
    # above are measured through that element.
    "output": ".cell_output > .output",
}
SCROLL_INTENDED = "tspaper-scroll"

OVERFLOWS = """async ([column, wide, scroll]) => {
  if (window.MathJax && MathJax.startup) { await MathJax.startup.promise; }
  document.querySelectorAll('details').forEach(d => { d.open = true; });
  await new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)));
  const col = document.querySelector(column);
  if (!col) return null;
  const cs = getComputedStyle(col), box = col.getBoundingClientRect();
  const px = (style, side) =>
    parseFloat(style['padding' + side]) + parseFloat(style['border' + side + 'Width']);
  const left = box.left + px(cs, 'Left'), right = box.right - px(cs, 'Right');
  const fits = (l, r) => l >= left - 1 && r <= right + 1;
  const measured = Object.values(wide).slice(0, -1).join(', ');
  const heading = e => {
    const s = e.closest('section'), h = s && s.querySelector('h1, h2, h3, h4');
    return h ? h.textContent.replace(/#$/, '').trim() : '';
  };
  const tex = e => {
    const doc = MathJax.startup.document;
    const item = doc ? Array.from(doc.math).find(m => m.typesetRoot === e) : null;
    return item ? item.math.replace(/\\s+/g, ' ').trim().slice(0, 70) : '';
  };
  const found = [];
  for (const [kind, selector] of Object.entries(wide)) {
    col.querySelectorAll(selector).forEach(e => {
      if (kind === 'output' && e.querySelector(measured)) return;
      const b = e.getBoundingClientRect();
      if (b.width === 0 && b.height === 0) return;
      const frame = e.clientWidth ? b.width - e.clientWidth : 0;
      const width = Math.max(b.width, e.scrollWidth + frame);
      if (fits(b.left, b.left + width)) return;
      const wrapper = e.closest('.' + scroll);
      if (wrapper && col.contains(wrapper)) {
        const w = wrapper.getBoundingClientRect();
        if (fits(w.left, w.right)) return;
      }
      const item = {kind, section: heading(e), width: Math.round(width),
                    column: Math.round(right - left),
                    past: Math.round(Math.max(b.left + width - right, left - b.left))};
      if (kind === 'display equation') item.tex = tex(e);
      if (kind === 'code') {
        const lines = e.textContent.split('\\n');
        const probe = document.createElement('span');
        probe.textContent = 'x'.repeat(100);
        e.appendChild(probe);
        const char = probe.getBoundingClientRect().width / 100;
        probe.remove();
        const ps = getComputedStyle(e);
        const inner = e.clientWidth - parseFloat(ps.paddingLeft)
          - parseFloat(ps.paddingRight);
        item.fits = Math.floor(inner / char + 1e-6);
        item.longest = Math.max(...lines.map(l => l.length));
        item.line = lines.find(l => l.length === item.longest).trim().slice(0, 60);
      }
      found.push(item);
    });
  }
  return found;
}"""


def _describe(item):
    where = f'{item["kind"]} in "{item["section"]}": {item["width"]} px wide,'
    where += f" {item['past']} px past the column ({item['column']} px)"
    if "tex" in item:
        where += f" ({item['tex']} ...)"
    if "longest" in item:
        where += (
            f" (a line of {item['longest']} characters; the block fits "
            f"{item['fits']}: {item['line']} ...)"
        )
    return where


@pytest.mark.parametrize("chapter", chapters())
def test_nothing_is_wider_than_the_column(site, chapter):
    """At 1300 px no display equation, code block or table is wider than the column.

    The column is the content box of ``article.bd-article`` (its width less
    its padding). Checked: MathJax display equations, code cells' source
    (``div.highlight pre``), every table, and any other cell output. Cells
    collapsed by ``hide-input`` are opened first, as a reader would.

    An element's width is what it needs to show all of its content (its
    scrollWidth, plus borders): an equation that MathJax lets scroll, or a
    table whose wrapper scrolls, counts at its full width, because a reader
    sees it cut off. 1 px is allowed for rounding. The one exception is
    scrolling by intent: an element inside a wrapper of class
    ``tspaper-scroll`` fits if that wrapper fits the column.
    """
    browser, base, _ = site
    page = browser.new_page(viewport={"width": 1300, "height": 900})
    page.goto(urljoin(base, f"{chapter}.html"), wait_until="load")
    found = page.evaluate(OVERFLOWS, [COLUMN, WIDE, SCROLL_INTENDED])
    page.close()
    assert found is not None, f"no {COLUMN} on {chapter}"
    assert not found, f"{len(found)} too wide on {chapter}:\n" + "\n".join(
        map(_describe, found)
    )
