"""What a browser shows of the dashboard: a probe read in the page, for the browser tests
and the load benchmark (scripts/dashboard_load.py).

:data:`FIGURES_JS`, evaluated in a page (Playwright's ``page.evaluate``), lists every Bokeh
plot shown on the active tab with its plot area (Bokeh's own layout frame, CSS px) and what
is drawn inside it (non-background canvas pixels, and how many pixel columns and rows hold
them, in CSS px);
:func:`drawn` says whether one such figure shows data.

:func:`served` runs ``chainslit serve`` in a subprocess for them.
"""
import contextlib
import os
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run"]
"""Flags for Debian's chromium run headless on a build machine."""

FIGURES_JS = r"""() => {
  // Every Bokeh plot shown on the page (on the active tab): its plot area (the frame, from
  // Bokeh's own layout) and what is drawn inside it, read back from its canvases.
  const ink = (r, g, b) => Math.max(r, g, b) - Math.min(r, g, b) > 40 || Math.max(r, g, b) < 170;
  const kept = (r, g, b) => b - r > 60 && g - r > 30 && r < 200;    // blue: a kept orbit
  const out = [];
  for (const view of Bokeh.index.all_views()) {
    if (view.frame == null || view.canvas_view == null || !view.el.isConnected ||
        !view.el.checkVisibility({visibilityProperty: true}))
      continue;              // not a plot, or not shown (hidden tabs have visibility: hidden)
    const frame = view.frame.bbox;
    const axis = (view.model.left || [])[0];
    const fig = {title: view.model.title ? view.model.title.text : "",
                 ylabel: axis ? String(axis.axis_label) : "",
                 width: frame.width, height: frame.height, ink: 0, columns: 0, rows: 0, kept: 0};
    out.push(fig);
    if (!(frame.width > 0 && frame.height > 0))
      continue;
    const canvas = view.canvas_view.compose().canvas;           // all layers of the plot
    const scale = canvas.width / view.canvas_view.bbox.width;   // device pixels per CSS px
    // inside the frame, less 1 px at each edge (its outline)
    const x0 = Math.ceil((frame.left + 1) * scale), y0 = Math.ceil((frame.top + 1) * scale);
    const w = Math.floor((frame.width - 2) * scale), h = Math.floor((frame.height - 2) * scale);
    if (w <= 0 || h <= 0)
      continue;
    const px = canvas.getContext("2d").getImageData(x0, y0, w, h).data;
    const columns = new Set(), rows = new Set();
    for (let i = 0; i < px.length; i += 4) {
      if (px[i + 3] == 0 || !ink(px[i], px[i + 1], px[i + 2]))
        continue;                            // background, grid lines, light fills
      fig.ink += 1;
      columns.add((i / 4) % w);
      rows.add(Math.floor(i / 4 / w));
      if (kept(px[i], px[i + 1], px[i + 2]))
        fig.kept += 1;
    }
    fig.columns = columns.size / scale;
    fig.rows = rows.size / scale;
  }
  return out;
}"""
"""JavaScript: () -> [{title, ylabel, width, height, ink, columns, rows, kept}] per shown
figure."""


def drawn(fig):
    """A plot area with data in it: more than the dashed time marker of the orbit plots (a
    vertical line, at most 3 px columns wide)."""
    return fig["width"] > 0 and fig["height"] > 0 and fig["columns"] >= 5 and fig["ink"] >= 20


def free_port():
    """A TCP port free on the loopback interface now."""
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class ServerFailed(RuntimeError):
    """The dashboard server exited or did not answer in time (the message holds its log)."""


@contextlib.contextmanager
def served(folder, args=(), env=None, timeout=60.0):
    """``chainslit serve`` in a subprocess on a free loopback port, run in ``folder`` (its
    log is ``folder``/server.log; user-built tables go to ``folder``/tables).

    Yields (URL, seconds to the first HTTP 200, process, log path); the server is stopped
    (SIGTERM, then SIGKILL after 10 s) on exit.  Raises :class:`ServerFailed` when the
    server exits or has not answered within ``timeout`` s.
    """
    folder = Path(folder)
    port = free_port()
    env = dict(os.environ if env is None else env, OPENBLAS_NUM_THREADS="1",
               OMP_NUM_THREADS="1", CHAINSLIT_TABLES=str(folder / "tables"))
    log_path = folder / "server.log"
    start = time.perf_counter()
    with open(log_path, "w") as log:
        proc = subprocess.Popen([sys.executable, "-m", "chainslit", "serve", "--port",
                                 str(port), "--address", "127.0.0.1", *args],
                                cwd=folder, env=env, stdout=log, stderr=subprocess.STDOUT)
        url = f"http://127.0.0.1:{port}/"
        try:
            while True:
                try:
                    with urllib.request.urlopen(url, timeout=5) as resp:
                        if resp.status == 200:
                            break
                except OSError:
                    pass
                if proc.poll() is not None or time.perf_counter() - start > timeout:
                    raise ServerFailed(f"the server did not start: {log_path.read_text()}")
                time.sleep(0.2)
            yield url, time.perf_counter() - start, proc, log_path
        finally:
            proc.terminate()
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()


def fills(fig, share=0.3):
    """Whether what is drawn spans at least ``share`` of the plot area's height: a figure
    whose axes did not follow its data draws a thin sliver (or nothing) inside them."""
    return drawn(fig) and fig["rows"] >= share * fig["height"]

