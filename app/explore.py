"""Dashboard views over the tables themselves and over the models' cost: the table
explorer (a response over (θ, φ) at a height, a stored function over (x, c)) and the
speed–accuracy chart.  Stresslets over S_INF, velocities in gammadot d, lengths in d.
"""
import panel as pn
import param

from chainslit.app import data, plots
from chainslit.app.components import SystemView, batched, download_button

UNREACHABLE = ("<span style='display:inline-block;width:14px;height:14px;background:"
               f"{plots.UNREACHABLE_COLOR};border:1px solid #999;vertical-align:middle'></span>"
               " grey: no configuration — the chain at this height and orientation would "
               "overlap a wall (or, in a jammed slit, lies beyond the table's tilt range).")
"""Legend of the unreachable region of both maps, in their colour (plots.UNREACHABLE_COLOR)."""

# table explorer
class TableExplorer(SystemView):
    """Shipped coefficients: a response over (theta, phi) at a height; a function over (x, c)."""

    quantity = param.Selector(objects=list(data.QUANTITIES), default="S_xy",
                              label="quantity over (θ, φ)")
    x = param.Number(2.0, bounds=(0.5, 3.5), step=0.01, label="centre height x/d")
    function = param.Selector(objects=["s12"], default="s12", label="stored function over (x, c)")
    log_gap = param.Boolean(True, label="vertical axis: log10 of the gap")

    def __init__(self, systems, **params):
        super().__init__(systems, **params)
        self.angles = pn.pane.HoloViews(None, linked_axes=False)
        self.functions = pn.pane.HoloViews(None, linked_axes=False)
        self._shown = {}
        self.stale = pn.pane.Markdown("", width=600)
        self.maps = pn.Column(self.angles, self.functions)   # hidden as one layout
        self._h_changed()
        self.param.watch(self._h_changed, ["n", "h"])
        self.param.watch(self.update_angles, ["n", "h", "quantity", "x"])
        self.param.watch(self.update_functions, ["n", "h", "function", "log_gap"])
        self.update_angles()
        self.update_functions()

    def mark_stale(self, reason):
        """No table for the inputs: hide both maps and say why."""
        self._shown = {}
        self.maps.visible = False
        self.stale.object = "**No maps shown**" + (f": {reason}" if reason else
                                                  ": no table for this system yet.")

    def table_changed(self):
        self._shown = {}
        self._h_changed()
        self.update_angles()
        self.update_functions()

    def _h_changed(self, *events):
        if not self.show_table_state():
            self.mark_stale(self.system_error)
            return
        self.current_table()
        self.stale.object = ""
        self.maps.visible = True
        self.param.x.bounds = (0.501, float(self.h) - 0.501)
        self.x = round(0.5 * float(self.h), 3)
        names = data.stored_functions(data.table(self.n, self.h))
        self.param.function.objects = names
        if self.function not in names:
            self.function = "s12" if "s12" in names else names[0]

    def angle_frame(self):
        """Frame of the (theta, phi) map."""
        if not self.valid():
            return None
        return data.angle_frame(data.table(self.n, self.h), self.x, self.quantity)

    def function_frame(self):
        """Frame of the (x, c) map."""
        if not self.valid():
            return None
        return data.function_frame(data.table(self.n, self.h), self.function)

    @batched
    def update_angles(self, *events):
        """Redraw the (theta, phi) map."""
        key = (self.n, self.h, self.quantity, self.x, self._table_path)
        if self.valid() and key != self._shown.get("angles"):
            self._shown["angles"] = key
            label = data.QUANTITIES[self.quantity][0]
            self.angles.object = plots.angle_map(
                self.angle_frame(), label,
                title=f"{data.system_label(self.n, self.h)}, x/d = {self.x:g}")

    @batched
    def update_functions(self, *events):
        """Redraw the (x, c) map."""
        key = (self.n, self.h, self.function, self.log_gap, self._table_path)
        if self.valid() and key != self._shown.get("functions"):
            self._shown["functions"] = key
            self.functions.object = plots.function_map(
                self.function_frame(), data.function_label(self.function), self.log_gap,
                title=f"{data.system_label(self.n, self.h)}: {self.function} at the nodes")

    def panel(self):
        """Layout of the view."""
        left = pn.Column(
            *self.system_widgets(),
            pn.widgets.Select.from_param(self.param.quantity, width=200),
            pn.widgets.FloatSlider.from_param(self.param.x, width=300),
            download_button(self.angle_frame, "angles.csv", "Download (θ, φ) CSV"),
            pn.pane.Markdown(UNREACHABLE, width=320),
            pn.widgets.Select.from_param(self.param.function, width=200),
            pn.widgets.Checkbox.from_param(self.param.log_gap),
            download_button(self.function_frame, "functions.csv", "Download (x, c) CSV"),
            pn.pane.Markdown("Stored functions (chainslit.chain.orient): the body-frame responses to "
                             "the strains E_A (u1, u2, w3, s11, s12, s22) and E_B (u3, w1, w2, "
                             "s13, s23) at tilt cosine c = p_x; x ≤ H/2 and c ≥ 0 give the "
                             "rest by symmetry.", width=320), width=340)
        return pn.Row(left, pn.Column(self.stale, self.maps))


# speed–accuracy
class SpeedAccuracy(param.Parameterized):
    """Cost against accuracy of the models, from ``chainslit bench`` output if it exists."""

    reload = param.Event(label="Reload bench.csv")

    def __init__(self, **params):
        super().__init__(**params)
        self.frame = None
        self.note = pn.pane.Markdown("", width=600)
        self.plot = pn.pane.HoloViews(None, linked_axes=False, visible=False)
        self.param.watch(self.update, "reload")
        self.update()

    @batched
    def update(self, *events):
        """Read the benchmark CSV and redraw (or say it is not measured yet)."""
        path = data.bench_path()
        self.frame = data.bench_frame(path)
        if self.frame is None:
            self.note.object = (f"**Not measured yet**: no benchmark data at `{path}`. "
                                "Run `make bench` (or `chainslit bench --quick --out bench-out`)"
                                " and press Reload.")
            self.plot.visible = False
            return
        self.note.object = f"From `{path}` ({len(self.frame)} rows)."
        self.plot.object = plots.speed_accuracy_plot(self.frame)
        self.plot.visible = True

    def panel(self):
        """Layout of the view."""
        return pn.Column(pn.Row(pn.widgets.Button.from_param(self.param.reload, width=200),
                                download_button(lambda: self.frame, "bench.csv")),
                         self.note, self.plot)
