"""The confinement summary's figures (paper Figs. 18–19) drawn with Bokeh directly.

Built once per session with a fixed, small set of renderers (lines of every N in one
multi-line renderer per style, markers in one scatter, error bars in one segment
renderer), then updated by replacing their data sources: a sweep that finishes its systems
four at a time only sends data, where a HoloViews layout of one overlay per N and series
took seconds of server time to build.  Axes against H/(N d) (log), stresslets over
N <S_sphere^H> (the mean stresslet of N free spheres in the same slit, paper Eqs. 20–22);
amplitudes are max − min of the initial oscillation, as the paper defines them.
"""
import numpy as np
import pandas as pd
from bokeh.layouts import gridplot
from bokeh.models import (
    Column,
    ColumnDataSource,
    FixedTicker,
    Legend,
    LegendItem,
    Pane,
    Range1d,
)
from bokeh.plotting import figure

from chainslit.app.orbitplots import on_document
from chainslit.app.plots import COLORS, HEIGHT, WIDTH, _with_ends, log_ticks

XLABEL = "H / (N d)  (log scale)"
PANELS = (("short", "Fig. 18: ⟨S_xy⟩, t = 0 (filled) and long time (open, dashed)",
           "⟨S_xy⟩ / (N ⟨S_sphere⟩)"),
          ("N1", "Fig. 19: N1 oscillation", "N1 amplitude (max − min) / (N ⟨S_sphere⟩)"),
          ("N2", "Fig. 19: N2 oscillation", "N2 amplitude (max − min) / (N ⟨S_sphere⟩)"))
"""(key, title, y label) of each figure."""
SERIES = {"short": (("eq20_short", "t = 0", 1.0), ("eq20_long", "long time", 0.0)),
          "N1": (("N1_amplitude", "", 1.0),), "N2": (("N2_amplitude", "", 1.0),)}
"""Figure key -> (column, label suffix, marker fill alpha) of its series."""


def colour(n, ns):
    """The colour of chain length ``n`` among the lengths ``ns`` shown (one per N)."""
    return COLORS[sorted(ns).index(n) % len(COLORS)]


def figure_data(frame, key, ns):
    """Data of one figure from a confinement frame (chainslit.app.data.confinement_frame):
    lines (solid and dashed, one per N and series), markers, and error bars (the standard
    error of Eq. 20, Fig. 18 only); plus the data's y extent (lo, hi), or None."""
    frame = frame.sort_values("H_over_N")
    lines = {"solid": {"xs": [], "ys": [], "color": []},
             "dashed": {"xs": [], "ys": [], "color": []}}
    marks = {"x": [], "y": [], "color": [], "fill": [], "label": []}
    bars = {"x0": [], "y0": [], "x1": [], "y1": [], "color": []}
    lo, hi = np.inf, -np.inf
    for n in sorted(ns):
        grp = frame[frame["N"] == n]
        if grp.empty:
            continue
        c = colour(n, ns)
        x = grp["H_over_N"].to_numpy(dtype=float)
        for col, suffix, fill in SERIES[key]:
            y = grp[col].to_numpy(dtype=float)
            style = lines["solid" if fill else "dashed"]
            style["xs"].append(x)
            style["ys"].append(y)
            style["color"].append(c)
            label = f"N={n}" + (f" {suffix}" if suffix else "")
            marks["x"] += list(x)
            marks["y"] += list(y)
            marks["color"] += [c] * len(x)
            marks["fill"] += [fill] * len(x)
            marks["label"] += [label] * len(x)
            if key == "short":
                se = grp[f"{col}_se"].to_numpy(dtype=float)
                bars["x0"] += list(x)
                bars["x1"] += list(x)
                bars["y0"] += list(y - se)
                bars["y1"] += list(y + se)
                bars["color"] += [c] * len(x)
                y = np.concatenate([y - se, y + se])
            finite = y[np.isfinite(y)]
            if finite.size:
                lo, hi = min(lo, float(finite.min())), max(hi, float(finite.max()))
    extent = (lo, hi) if lo <= hi else None
    return lines, marks, bars, extent


class ConfinementFigures:
    """Fig. 18's stress and Fig. 19's two amplitudes against H/(N d), one colour per N; one
    toolbar.  :meth:`update` shows a confinement frame over the chains given."""

    def __init__(self):
        self.figures, self.sources = [], []
        for key, title, ylabel in PANELS:
            wide = key == "short"
            fig = figure(width=int((2.6 if wide else 1.3) * WIDTH), height=int(1.3 * HEIGHT),
                         title=title, x_axis_label=XLABEL, y_axis_label=ylabel,
                         x_axis_type="log", tools="pan,wheel_zoom,box_zoom,reset,save",
                         x_range=Range1d(0.9, 11.0), y_range=Range1d(0.0, 1.0))
            lines, marks, bars, _ = figure_data(pd.DataFrame(columns=["N", "H_over_N"]), key,
                                                [])
            src = {"solid": ColumnDataSource(lines["solid"]),
                   "dashed": ColumnDataSource(lines["dashed"]),
                   "marks": ColumnDataSource(marks), "bars": ColumnDataSource(bars)}
            fig.multi_line("xs", "ys", source=src["solid"], line_color="color", line_width=1.5)
            fig.multi_line("xs", "ys", source=src["dashed"], line_color="color", line_width=1.5,
                           line_dash="dashed")
            if key == "short":
                fig.segment("x0", "y0", "x1", "y1", source=src["bars"], line_color="color",
                            line_width=1.2)
            dots = fig.scatter("x", "y", source=src["marks"], size=7, line_color="color",
                               fill_color="color", fill_alpha="fill", line_width=1.5)
            fig.xaxis.ticker = FixedTicker(ticks=[1, 2, 5, 10])
            if wide:      # the key outside the plot area, beside it: never on the data
                fig.add_layout(Legend(items=[LegendItem(label={"field": "label"},
                                                        renderers=[dots])],
                                      location="top_left"), "right")
            self.figures.append(fig)
            self.sources.append(src)
        self.grid = gridplot([[self.figures[0], None], self.figures[1:]], merge_tools=True,
                             toolbar_location="right")
        # Fig. 18 spans both columns, the two Fig. 19 panels share the row below
        self.grid.children = [(fig, row, col, 1, 2) if fig is self.figures[0] else
                              (fig, row, col) for fig, row, col, *_ in self.grid.children]
        # a Bokeh layout root, as the orbit figures (bokeh/bokeh#13384)
        self.root = Column(Pane(elements=[self.grid]))

    def update(self, frame, chains):
        """Show ``frame`` (rows of the systems computed so far) on axes spanning every
        system of ``chains`` (the (n, h) of the summary)."""
        ns = sorted({int(n) for n, _ in chains})
        ratios = [float(h) / int(n) for n, h in chains] or [1.0, 10.0]
        xlo, xhi = min(ratios), max(ratios)
        ticks = _with_ends(log_ticks(xlo, xhi), pd.DataFrame({"H_over_N": ratios}))
        datas = [figure_data(frame, key, ns) for key, _, _ in PANELS]
        on_document(lambda: self._update(datas, (xlo / 1.15, xhi * 1.15), ticks))

    def _update(self, datas, xlim, ticks):
        for fig, src, (lines, marks, bars, extent) in zip(self.figures, self.sources, datas,
                                                         strict=True):
            src["solid"].data, src["dashed"].data = lines["solid"], lines["dashed"]
            src["marks"].data, src["bars"].data = marks, bars
            fig.x_range.start, fig.x_range.end = xlim
            fig.xaxis.ticker.ticks = list(ticks)
            if extent is not None:
                lo, hi = extent
                pad = 0.08 * max(hi - lo, 1e-3 * max(abs(hi), 1.0))
                fig.y_range.start, fig.y_range.end = lo - pad, hi + pad
