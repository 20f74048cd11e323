"""The dashboard under load: response times seen by three simultaneous users.

Serves the dashboard (``chainslit serve`` in a subprocess, as ``make serve`` does) and drives
it with three users in Debian's chromium (Playwright): while the server is idle, then while
one user runs the heaviest view (the confinement summary at 10⁴ trajectories per system, a
minute or more of ensembles), another opens pages and moves a slider, and a third reloads.
A thread fetches one of the server's static files every 0.1 s throughout: its wait is the
time the server's event loop was not answering.

Measured, in seconds, against the dashboard's targets:

* ``first plot``: a new page to every orbit-explorer figure drawn (plot area and data, read
  from the page by :mod:`chainslit.app.probe`), idle and under load;
* ``slider step``: one θ0 key step to the figures redrawn (the drawn pixels change), idle
  and under load;
* ``tab first open``: a tab's first click to its content shown (the view built, its status
  text shown) on an idle server; the time to its figures drawn with data is reported beside
  it (for the ensemble views it includes computing the ensembles);
* ``static file``: the longest wait for the static file, idle and under load;

and, from the server's own log (``CHAINSLIT_LOOP_LAG``), every stall of its event loop.

Usage::

    python scripts/dashboard_load.py [--out bench-out] [--steps 5] [--strict]

Writes dashboard_load.json and dashboard_load.md to ``--out``; exits 1 with ``--strict``
when a target is missed (otherwise it only reports: CI runs it as a report).
"""
import argparse
import json
import os
import platform
import re
import shutil
import statistics
import sys
import tempfile
import threading
import time
import urllib.parse
import urllib.request
from pathlib import Path

from chainslit.app import probe

TARGETS = {
    "first plot, idle": 2.0,
    "first plot, under load": 3.0,
    "slider step, idle": 0.5,
    "slider step, under load": 1.0,
    "tab first open, idle (slowest tab)": 1.0,
    "static file, idle (longest wait)": 0.5,
    "static file, under load (longest wait)": 0.5,
}
"""Target of each measurement (s): every one is met when its worst value is at most this."""

ORBIT_FIGURES = 10
"""Bokeh figures of the orbit explorer: the chain's two views and eight time series."""
TABS = {"Period distribution": (1, "closed orbits"), "Stress decay": (9, "kept"),
        "Table explorer": (2, "Download (x, c) CSV"), "Speed–accuracy": (1, "rows"),
        "Calculator": (0, "Choose a configuration"),
        "Brownian chains": (0, "Choose a system and Pe"), "Guide": (0, "What each tab shows"),
        "Confinement summary": (3, "systems computed")}
"""Tab -> (figures it draws when shown, a text it shows when ready), in the order opened:
the confinement summary last, since showing it starts 32 ensembles (the machine is not idle
after it)."""
POLL = 0.05


def figures(page):
    return page.evaluate(probe.FIGURES_JS)


def wait_drawn(page, count, timeout=120.0):
    """Seconds until ``count`` figures are drawn on the shown tab; their ink signature."""
    start = time.perf_counter()
    while time.perf_counter() - start < timeout:
        figs = figures(page)
        if len(figs) >= count and all(probe.drawn(f) for f in figs):
            return time.perf_counter() - start, signature(figs)
        page.wait_for_timeout(POLL * 1000)
    raise TimeoutError(f"{count} figures not drawn within {timeout:g} s")


def signature(figs):
    return tuple((f["ink"], f["columns"]) for f in figs)


def first_plot(context, url):
    """Seconds from opening a page to every orbit figure drawn; the page."""
    page = context.new_page()
    start = time.perf_counter()
    page.goto(url)
    wait_drawn(page, ORBIT_FIGURES)
    return time.perf_counter() - start, page


def slider_step(page, timeout=30.0):
    """Seconds from one θ0 key step to the orbit figures redrawn (their pixels change)."""
    before = signature(figures(page))
    page.locator(".noUi-handle").filter(visible=True).nth(1).focus()
    start = time.perf_counter()
    page.keyboard.press("ArrowRight")
    while time.perf_counter() - start < timeout:
        figs = figures(page)
        if signature(figs) != before and len(figs) >= ORBIT_FIGURES and \
                all(probe.drawn(f) for f in figs):
            return time.perf_counter() - start
        page.wait_for_timeout(POLL * 1000)
    raise TimeoutError(f"the orbit figures did not change within {timeout:g} s")


def tab(page, title):
    return page.locator("div.bk-tab").filter(has_text=re.compile(f"^{re.escape(title)}$"))


def tab_first_open(page, title):
    """Seconds from a tab's first click to its content shown (its ready text: the view is
    built and usable), and to its figures drawn with data (for the ensemble views this
    includes computing the ensembles, 32 of them for the confinement summary)."""
    count, text = TABS[title]
    start = time.perf_counter()
    tab(page, title).click()
    page.get_by_text(text).filter(visible=True).first.wait_for(timeout=180000)
    shown = time.perf_counter() - start
    if count:
        wait_drawn(page, count, timeout=180.0)
    return shown, time.perf_counter() - start


class StaticProbe(threading.Thread):
    """Fetches ``url`` every 0.1 s; ``waits`` holds (time, seconds) of every fetch."""

    def __init__(self, url):
        super().__init__(daemon=True)
        self.url, self.waits, self.done = url, [], threading.Event()

    def run(self):
        while not self.done.is_set():
            start = time.perf_counter()
            with urllib.request.urlopen(self.url, timeout=60) as resp:
                resp.read()
            self.waits.append((start, time.perf_counter() - start))
            self.done.wait(0.1)

    def longest(self, since, until):
        inside = [w for t, w in self.waits if since <= t <= until]
        return max(inside) if inside else float("nan")


def static_url(url):
    """A static file the page loads (the first script under /static/)."""
    with urllib.request.urlopen(url, timeout=30) as resp:
        html = resp.read().decode()
    found = re.search(r'src="([^"]*static/[^"]+\.js[^"]*)"', html)
    if found is None:
        raise RuntimeError("the page loads no script under /static/")
    return urllib.parse.urljoin(url, found.group(1))


def start_heavy(page, seed):
    """Start the confinement summary at 10⁴ trajectories per system (new seed)."""
    tab(page, "Confinement summary").click()
    page.get_by_text("systems computed").filter(visible=True).first.wait_for(timeout=180000)
    page.get_by_label("trajectories per system").filter(visible=True).select_option("10000")
    box = page.get_by_label("seed (integer ≥ 0)").filter(visible=True)
    box.fill(str(seed))
    box.press("Enter")
    page.get_by_text(re.compile(rf"computing N=\d, H/d=[\d.]+, 10000 trajectories, seed {seed}")
                     ).first.wait_for(timeout=60000)


def measure(url, steps):
    from playwright.sync_api import sync_playwright

    results, notes = {}, []
    static = StaticProbe(static_url(url))
    static.start()
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=shutil.which("chromium"),
                                    args=probe.CHROMIUM_ARGS)
        try:
            users = [browser.new_context(viewport={"width": 1500, "height": 1100})
                     for _ in range(3)]
            idle_from = time.perf_counter()
            loads = []
            for _ in range(3):
                seconds, page = first_plot(users[1], url)
                loads.append(seconds)
                page.close()
            results["first plot, idle"] = loads
            watcher = first_plot(users[1], url)[1]
            results["slider step, idle"] = [slider_step(watcher) for _ in range(steps)]
            tabs_page = first_plot(users[2], url)[1]
            opened = {t: tab_first_open(tabs_page, t) for t in TABS}
            results["tab first open, idle (slowest tab)"] = [s for s, _ in opened.values()]
            notes.append("tab first open, content shown / figures drawn with data: " + ", ".join(
                f"{t} {s:.2f} / {d:.2f} s" for t, (s, d) in opened.items()))
            tabs_page.close()
            idle_to = time.perf_counter()
            results["static file, idle (longest wait)"] = [static.longest(idle_from, idle_to)]

            heavy = first_plot(users[0], url)[1]
            start_heavy(heavy, seed=int(time.time()) % 100000 + 100)
            load_from = time.perf_counter()
            reloader = first_plot(users[2], url)[1]
            loads, stepped = [], []
            for _ in range(3):
                reloader.reload(wait_until="commit")
                seconds, page = first_plot(users[2], url)
                loads.append(seconds)
                page.close()
                stepped += [slider_step(watcher) for _ in range(max(1, steps // 3))]
            results["first plot, under load"] = loads
            results["slider step, under load"] = stepped
            load_to = time.perf_counter()
            still = heavy.get_by_text(re.compile(r"computing N=\d")).first.is_visible()
            notes.append("the heavy run was " + ("still running" if still else "finished")
                         + " when the measurements under load ended")
            results["static file, under load (longest wait)"] = [
                static.longest(load_from, load_to)]
            heavy.get_by_role("button", name="Cancel").filter(visible=True).click()
        finally:
            static.done.set()
            browser.close()
    return results, notes


def chainslit_lag():
    from chainslit.app.main import LAG_REPORT_S

    return LAG_REPORT_S


def report(results, notes, meta):
    rows, missed = [], []
    for name, target in TARGETS.items():
        values = results.get(name, [])
        worst = max(values) if values else float("nan")
        ok = worst <= target
        if not ok:
            missed.append(name)
        rows.append({"measurement": name, "target_s": target, "worst_s": worst,
                     "median_s": statistics.median(values) if values else float("nan"),
                     "values_s": values, "met": ok})
    lines = [f"# Dashboard under load ({meta['date']})", "",
             f"Machine: {meta['machine']}; command: `{meta['command']}`; server start to the "
             f"first HTTP answer {meta['server_start_s']:.1f} s.", "",
             "| measurement | target (s) | median (s) | worst (s) | met? |",
             "|---|---|---|---|---|"]
    lines += [f"| {r['measurement']} | {r['target_s']:g} | {r['median_s']:.2f} | "
              f"{r['worst_s']:.2f} | {'met' if r['met'] else '**missed**'} |" for r in rows]
    lines += ["", *[f"- {n}" for n in notes]]
    return rows, missed, "\n".join(lines) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="bench-out", help="folder for the report")
    ap.add_argument("--steps", type=int, default=6, help="slider steps per phase")
    ap.add_argument("--strict", action="store_true", help="exit 1 when a target is missed")
    args = ap.parse_args(argv)
    if args.steps < 1:
        ap.error(f"--steps must be at least 1, got {args.steps}")
    if shutil.which("chromium") is None:
        print("dashboard_load: Debian's chromium is not on PATH; nothing measured",
              file=sys.stderr)
        return 2
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, CHAINSLIT_LOOP_LAG="1")    # the server logs its loop's stalls
    with tempfile.TemporaryDirectory() as tmp, \
            probe.served(tmp, env=env) as (url, started, _, log):
        results, notes = measure(url, args.steps)
        lags = [float(m.group(1)) for m in re.finditer(r"loop lag ([\d.]+) s", log.read_text())]
    notes.append(f"server event-loop stalls over {chainslit_lag()} s during the whole run: "
                 f"{len(lags)}, longest {max(lags, default=0.0):.2f} s, over 0.5 s: "
                 f"{sum(lag > 0.5 for lag in lags)}")
    meta = {"date": time.strftime("%Y-%m-%d"), "server_start_s": started,
            "machine": f"{platform.machine()}, {os.cpu_count()} cores, "
                       f"{platform.python_implementation()} {platform.python_version()}",
            "command": "python scripts/dashboard_load.py " + " ".join(argv or sys.argv[1:])}
    rows, missed, text = report(results, notes, meta)
    (out / "dashboard_load.json").write_text(json.dumps({"meta": meta, "rows": rows,
                                                         "notes": notes}, indent=1))
    (out / "dashboard_load.md").write_text(text)
    print(text)
    return 1 if (missed and args.strict) else 0


if __name__ == "__main__":
    sys.exit(main())
