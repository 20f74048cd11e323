"""States reported by users, checked in Debian's chromium with Playwright on the served
dashboard (never Playwright's own browser download); skipped when either is missing.

A valid H/d after an invalid one, N = 8 (no table), the chain drawing's axes after the
system changes, and out-of-range calculator and Brownian inputs.  The view logic behind
them is also tested without a browser (test_view_states.py); here the browser's side: what
Bokeh's widgets send and what its figures show.  Loopback only; every wait is bounded.
"""
import os
import re
import time

import pytest

pytest.importorskip("panel")
pytest.importorskip("playwright.sync_api", reason="playwright is not installed")

from chainslit.app import probe
from chainslit.app.probe import CHROMIUM_ARGS

CHROMIUM = "/usr/bin/chromium"


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    """(URL, server log path) of the dashboard served in a subprocess; user-built tables go
    to a temporary directory (none is built here)."""
    if not os.access(CHROMIUM, os.X_OK):
        pytest.skip(f"Debian's chromium is not at {CHROMIUM} (apt-get install -y chromium)")
    try:
        with probe.served(tmp_path_factory.mktemp("serve")) as (url, _, _, log):
            yield url, log
    except probe.ServerFailed as exc:
        pytest.fail(str(exc))


def _page(p, url):
    browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
    page = browser.new_page(viewport={"width": 1500, "height": 1100})
    page.goto(url)
    page.get_by_text("period γ̇T").first.wait_for(timeout=60000)
    return browser, page


def _tab(page, title):
    return page.locator("div.bk-tab").filter(has_text=re.compile(f"^{re.escape(title)}$"))


def _enter(page, label, value):
    box = page.get_by_label(label, exact=True).filter(visible=True)
    box.fill(value)
    box.press("Enter")
    return box


def _no_traceback(log):
    text = log.read_text()
    assert "Traceback" not in text, text[-3000:]


def test_h_and_n_inputs_recover(served):
    """A valid H/d after an invalid one brings the orbit back; N = 8 keeps the H/d."""
    from playwright.sync_api import expect, sync_playwright

    url, log = served
    with sync_playwright() as p:
        browser, page = _page(p, url)
        try:
            summary = page.get_by_text(re.compile(r"^(No orbit shown|N=\d)")).first
            for bad in ("0.5", "abc"):
                _enter(page, "H/d (wall separation)", bad)
                expect(page.get_by_text(re.compile(rf"No orbit shown: H/d must be .*got "
                                                   rf"'{bad}'")).first).to_be_visible(timeout=15000)
                expect(page.locator("canvas:visible")).to_have_count(0, timeout=15000)
                box = _enter(page, "H/d (wall separation)", "4")   # the H/d of before
                expect(summary).to_contain_text("N=2, H/d=4", timeout=15000)
                expect(page.get_by_text("period γ̇T").first).to_be_visible()
                page.locator("canvas:visible").first.wait_for(timeout=15000)
                expect(page.get_by_text(re.compile("H/d must be"))).to_have_count(0)
            n = page.get_by_label("N (spheres in the chain)").filter(visible=True)
            n.select_option("8")                       # no table for N = 8: a build offered
            expect(page.get_by_text(re.compile(r"No table for N=8, H/d=4\b")).first
                   ).to_be_visible(timeout=15000)
            expect(box).to_have_value("4")
            page.wait_for_timeout(1000)                # a late reset of the box would show now
            expect(box).to_have_value("4")
            expect(page.get_by_text(re.compile("got ''"))).to_have_count(0)
            n.select_option("2")
            expect(summary).to_contain_text("N=2, H/d=4", timeout=15000)
            expect(box).to_have_value("4")
        finally:
            browser.close()
    _no_traceback(log)


CHAIN_JS = r"""() => {
  // The chain drawings: their axis ranges, and the heights of the walls and sphere centres.
  const out = [];
  for (const doc of Bokeh.documents)
    for (const m of doc.all_models) {
      if (!m.title || !m.renderers || !/side view|end view/.test(m.title.text || ""))
        continue;
      const fig = {title: m.title.text, x_range: m.x_range.type,
                   y: [m.y_range.start, m.y_range.end], walls: [], spheres: []};
      for (const r of m.renderers) {
        const data = r.data_source ? r.data_source.data : {};
        if (r.glyph.type == "Segment") fig.walls = Array.from(data.y || []);
        if (r.glyph.type == "Circle") fig.spheres = Array.from(data.v || []);
      }
      out.push(fig);
    }
  return out;
}"""


def _chain_shows(page, h, walls, seconds=15.0):
    """The chain drawings once their data are those of H/d = h; whether both show every
    sphere (and, with ``walls``, both walls) inside their vertical range."""
    end = time.perf_counter() + seconds
    while True:
        figs = page.evaluate(CHAIN_JS)
        arrived = len(figs) == 2 and all(f["walls"] and max(f["walls"]) == h and f["spheres"]
                                         for f in figs)

        def inside(f):
            lo, hi = f["y"]
            shown = f["spheres"] + (f["walls"] if walls else [])
            return all(lo <= v <= hi for v in shown) and \
                all(lo + 0.5 <= v <= hi - 0.5 for v in f["spheres"])    # whole spheres

        ok = arrived and all(inside(f) for f in figs)
        if ok or time.perf_counter() > end:
            return ok, figs
        page.wait_for_timeout(250)


def test_chain_drawing_follows_the_system(served):
    """At H/d = 6 (after 4) both walls are in the picture; without walls the chain is."""
    from playwright.sync_api import expect, sync_playwright

    url, log = served
    with sync_playwright() as p:
        browser, page = _page(p, url)
        try:
            ok, figs = _chain_shows(page, 4.0, walls=True)
            assert ok, figs
            summary = page.get_by_text(re.compile(r"^(No orbit shown|N=\d)")).first
            _enter(page, "H/d (wall separation)", "6")
            expect(summary).to_contain_text("N=2, H/d=6", timeout=15000)
            at_6, figs_6 = _chain_shows(page, 6.0, walls=True)
            page.locator("input[type=checkbox]:visible").first.check()   # "no walls", the only one
            expect(summary).to_contain_text("N=2, H/d=100", timeout=15000)
            free, figs_free = _chain_shows(page, 100.0, walls=False)
        finally:
            browser.close()
    _no_traceback(log)
    assert at_6, f"H/d = 6: a wall or sphere outside the drawing: {figs_6}"
    assert free, f"no walls: the chain outside the drawing: {figs_free}"


def test_out_of_range_inputs_are_refused(served):
    """The calculator's θ and L and the Brownian seed: refused with their name, never
    replaced by the previous value."""
    from playwright.sync_api import expect, sync_playwright

    url, log = served
    with sync_playwright() as p:
        browser, page = _page(p, url)
        try:
            _tab(page, "Calculator").click()
            theta = _enter(page, "θ [deg] (from vorticity z)", "200")
            refusal = "θ: must be a number in 0–180°, got 200"
            expect(page.get_by_text(refusal).first).to_be_visible(timeout=15000)
            compute = page.get_by_role("button", name="Compute")
            compute.click()
            expect(page.get_by_text(f"No result: {refusal}").first).to_be_visible(timeout=15000)
            expect(theta).to_have_value("200")
            expect(page.get_by_text(re.compile("this call took"))).to_have_count(0)
            _enter(page, "θ [deg] (from vorticity z)", "80")
            page.get_by_label("model").filter(visible=True).select_option("slit-multipole")
            order = _enter(page, "L (multipole order, slit-multipole)", "13")
            expect(page.get_by_text(re.compile(r"next: slit-multipole L=13")).first
                   ).to_be_visible(timeout=15000)
            compute.click()
            expect(page.get_by_text("No result: L: the multipole order must be an integer "
                                    "2–12, got 13").first).to_be_visible(timeout=15000)
            expect(order).to_have_value("13")
            _enter(page, "L (multipole order, slit-multipole)", "3")
            expect(page.get_by_text(re.compile(r"next: slit-multipole L=3")).first
                   ).to_be_visible(timeout=15000)
            compute.click()
            expect(page.get_by_text(re.compile(r"slit-multipole L=3: this call took")).first
                   ).to_be_visible(timeout=30000)

            _tab(page, "Brownian chains").click()
            seed = page.get_by_label("seed (integer ≥ 0)").filter(visible=True)
            seed.wait_for(timeout=60000)
            seed.fill("-1")
            seed.press("Enter")
            refused = page.get_by_text(re.compile(r"Not run: seed must be an integer >= 0, "
                                                  r"got -1")).first
            expect(refused).to_be_visible(timeout=15000)
            page.get_by_role("button", name="Run").filter(visible=True).click()
            page.wait_for_timeout(1000)
            expect(refused).to_be_visible()
            expect(page.get_by_text(re.compile(r"^running N ="))).to_have_count(0)
            expect(seed).to_have_value("-1")
        finally:
            browser.close()
    _no_traceback(log)
