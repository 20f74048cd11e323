"""The orbit explorer's figures drawn with Bokeh directly: built once per session, then
updated by replacing their data sources.

A HoloViews pane costs about 0.2 s of server time to build and a DynamicMap update tens of
milliseconds; a Bokeh figure about 0.04 s to build and a data update almost nothing, so the
page's first plot and every slider step stay fast for all sessions.  Same axes, labels and
units as :mod:`chainslit.app.plots` (time as gammadot t, lengths in d, stresslets over
S_INF).
"""
import threading

import numpy as np
import panel as pn
from bokeh.layouts import gridplot
from bokeh.models import Column, ColumnDataSource, DataRange1d, Pane, Range1d, Span
from bokeh.plotting import figure

from chainslit.app.plots import _ORBIT_PANELS, COLORS, HEIGHT, P_COLORS, T_LABEL, WIDTH

MAX_KEPT = 5
"""Orbits kept for comparison (one line per figure each)."""


def on_document(fn):
    """Run ``fn`` (which changes Bokeh models) under the session document's lock: on a
    worker thread it is scheduled on the server's event loop, else run now."""
    doc = pn.state.curdoc
    if doc is not None and doc.session_context is not None and \
            threading.current_thread() is not threading.main_thread():
        doc.add_next_tick_callback(fn)
    else:
        fn()


def _figure(ylabel, log=False, title="", width=WIDTH, height=HEIGHT):
    fig = figure(width=width, height=height, title=title, x_axis_label=T_LABEL,
                 y_axis_label=ylabel, y_axis_type="log" if log else "linear",
                 tools="pan,wheel_zoom,box_zoom,reset,save")
    return fig


class OrbitFigures:
    """θ, φ, p, gap (log), x, S_xy, S1, S2 against gammadot t, up to five kept orbits in
    colour under the current one (black), and a dashed marker at the drawing's time."""

    def __init__(self):
        self.figures, self.current, self.kept = [], [], []
        self.marker = []
        # the samples where a contact force acts, on the gap panel (red dots)
        self.contact = ColumnDataSource({"t": [], "y": []})
        for col, label, log in _ORBIT_PANELS:
            fig = _figure(label, log)
            if col == "p":
                src = ColumnDataSource({"t": [], "px": [], "py": [], "pz": []})
                for c in ("px", "py", "pz"):
                    fig.line("t", c, source=src, color=P_COLORS[c], line_width=1.2,
                             legend_label=c)
                fig.legend.location = "top_right"
                fig.y_range = Range1d(-1.05, 1.05)
                self.kept.append(None)
            else:
                # every kept orbit in one renderer (a line renderer costs about 10 ms to build)
                kept = ColumnDataSource({"xs": [], "ys": [], "color": []})
                fig.multi_line("xs", "ys", source=kept, line_color="color", line_width=1.0,
                               line_alpha=0.8)
                self.kept.append(kept)
                src = ColumnDataSource({"t": [], "y": []})
                fig.line("t", "y", source=src, color="black", line_width=1.2)
                if col == "gap":     # no legend on the data: the summary names the dots
                    fig.scatter("t", "y", source=self.contact, color="#d62728", size=4)
                if col == "x":
                    # a chain that does not drift moves by round-off (1e-10 d): show at
                    # least 0.01 d of height, not ticks of 2.00000000015
                    fig.y_range = DataRange1d(min_interval=0.01)
            span = Span(location=0.0, dimension="height", line_color="red", line_dash="dashed",
                        line_width=1)
            fig.add_layout(span)
            self.marker.append(span)
            self.current.append(src)
            self.figures.append(fig)
        self.grid = gridplot(self.figures, ncols=3, merge_tools=True, toolbar_location="right")
        # The grid is its own layout root (a Bokeh Pane, not a layout, holds it).  Inside the
        # page's nested layouts BokehJS 3.9 never computes the layout of a GridPlot's figures
        # (their plot areas stay 0 x 0 and nothing is drawn: bokeh/bokeh#13384), a Bokeh
        # layout root computes its own on every resize.  Shown and hidden through a Panel
        # layout, like the chain drawings.
        self.panes = [pn.Column(pn.pane.Bokeh(Column(Pane(elements=[self.grid]))))]

    def update(self, frame, title="", kept=()):
        """Show one orbit frame (chainslit.app.data.orbit_frame) and the kept (label, frame)."""
        for pane in self.panes:
            pane.visible = True
        on_document(lambda: self._update(frame, title, kept))

    def _update(self, frame, title, kept):
        for i, ((col, _, log), src) in enumerate(zip(_ORBIT_PANELS, self.current, strict=True)):
            if col == "p":
                src.data = {"t": frame["t"].to_numpy(), **{c: frame[c].to_numpy()
                                                          for c in ("px", "py", "pz")}}
            else:
                src.data = _series(frame, col, log)
                lines = [_series(old, col, log) for _, old in kept]
                self.kept[i].data = {"xs": [d["t"] for d in lines], "ys": [d["y"] for d in lines],
                                     "color": [COLORS[j % len(COLORS)] for j in range(len(kept))]}
        force = frame["contact_force"].to_numpy() if "contact_force" in frame else None
        on = force > 0 if force is not None else np.zeros(len(frame), bool)
        self.contact.data = {"t": frame["t"].to_numpy()[on], "y": frame["gap"].to_numpy()[on]}
        self.figures[0].title.text = title + (
            "  (kept: " + "; ".join(f"{COLORS[j % len(COLORS)]} {k[0]}" for j, k in
                                    enumerate(kept)) + ")" if kept else "")

    def set_time(self, t):
        """Move the time markers to gammadot t."""
        def move():
            for span in self.marker:
                span.location = float(t)

        on_document(move)

    def hide(self):
        """Hide every figure (their content is stale)."""
        for pane in self.panes:
            pane.visible = False


def _series(frame, col, log):
    t = frame["t"].to_numpy()
    y = frame[col].to_numpy(dtype=float)
    if log:
        keep = y > 0
        t, y = t[keep], y[keep]
    return {"t": t, "y": np.where(np.isfinite(y), y, np.nan)}


class ChainFigures:
    """The chain between the walls to scale: side view (flow y across) and end view
    (vorticity z across); lengths in d."""

    def __init__(self):
        self.figures, self.spheres, self.axes, self.walls = [], [], [], []
        for view in ("y", "z"):
            # fixed ranges, set for each system in _update: BokehJS auto ranges keep the
            # start/end of their first drawing and undo later changes from Python
            fig = figure(width=WIDTH, height=WIDTH, x_range=Range1d(-4.0, 4.0),
                         y_range=Range1d(-0.3, 7.7),
                         x_axis_label=f"{view}  [d]", y_axis_label="x  [d]",
                         tools="", toolbar_location=None,
                         title="side view" if view == "y" else "end view")
            walls = ColumnDataSource({"x0": [], "x1": [], "y": []})
            fig.segment("x0", "y", "x1", "y", source=walls, color="#555555", line_width=4)
            spheres = ColumnDataSource({"h": [], "v": []})
            fig.circle("h", "v", radius=0.5, source=spheres, fill_color="#9ecae1",
                       line_color="#08519c", fill_alpha=0.8)
            axis = ColumnDataSource({"h": [], "v": []})
            fig.line("h", "v", source=axis, color="#08519c", line_width=1)
            self.figures.append(fig)
            self.spheres.append(spheres)
            self.axes.append(axis)
            self.walls.append(walls)
        self.panes = [pn.Row(*[pn.pane.Bokeh(fig) for fig in self.figures])]

    def update(self, frame, h, title=""):
        """Draw a chain frame (chainslit.app.data.chain_frame) in a slit of width h."""
        for pane in self.panes:
            pane.visible = True
        on_document(lambda: self._update(frame, h, title))

    def _update(self, frame, h, title):
        n = len(frame)
        half = 0.5 * n + 0.75
        span = min(float(h) + 0.6, max(8.0, 2 * half))
        low = min(max(-0.3, float(frame["x"].mean()) - 0.5 * span), float(h) + 0.3 - span)
        for view, fig, sph, ax, walls in zip("yz", self.figures, self.spheres, self.axes,
                                             self.walls, strict=True):
            sph.data = {"h": frame[view].to_numpy(), "v": frame["x"].to_numpy()}
            ax.data = dict(sph.data)
            walls.data = {"x0": [-half, -half], "x1": [half, half], "y": [0.0, float(h)]}
            side = max(2 * half, span)
            fig.x_range.start, fig.x_range.end = -0.5 * side, 0.5 * side
            fig.y_range.start, fig.y_range.end = low, low + side
            name = "side view, upper wall moves +y →" if view == "y" else "end view, z: vorticity"
            fig.title.text = f"{title} {name}".strip()

    def hide(self):
        """Hide both drawings."""
        for pane in self.panes:
            pane.visible = False
