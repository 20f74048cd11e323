"""Dashboard view "Calculator": the response of one configuration, any model.

U, U' = U − x e_y (the velocity relative to the undisturbed flow), Ω, the stresslet S
and S1 = S_yy − S_xx, S2 = S_xx − S_zz of a force- and torque-free chain at height x with
orientation p (paper Eqs. 3–5), from the direct engine (``chainslit.chain_response``), with
the call's cost timed here and the model's error measured by ``chainslit bench`` in the
benchmark scene nearest to the configuration.  Velocities in gammadot d, Ω in gammadot,
stresslets over S_INF.  Served, the call runs in the quick worker process
(chainslit.app.workers), so a slow model never stops the server.
"""
import asyncio
import math

import numpy as np
import pandas as pd
import panel as pn
import param

from chainslit import flows
from chainslit.app import data, workers
from chainslit.app.components import batched, download_button

MODELS = ("free", "superposition", "slit-fts", "slit-multipole")
"""The ladder of models, cheapest first (chainslit.chain.registry)."""

ORDERS = (2, 12)
"""Multipole orders L the calculator offers (the engine takes 2..30; cost grows fast)."""


def _number(value, name, lo=None, hi=None, unit=""):
    """``value`` as a float in [lo, hi], or a ValueError naming the input ``name``."""
    where = "" if lo is None else f" in {lo:g}–{hi:g}{unit}"
    try:
        out = float(value)
    except (TypeError, ValueError):
        out = math.nan
    if not math.isfinite(out) or (lo is not None and not lo <= out <= hi):
        got = ("nothing" if value is None else f"{value:g}" if isinstance(value, (int, float))
               else f"{value!r}")
        raise ValueError(f"{name}: must be a number{where}, got {got}")
    return out


def check_inputs(n, h_text, x, theta_deg, phi_deg, model, order):
    """The calculator's inputs as (n, h, x, theta, phi, model, L), or a ValueError naming
    the first bad one: N, H/d, x, θ (0–180°), φ (0–360°), the model, or L (an integer
    2–12, checked for slit-multipole only).  Nothing out of range is replaced."""
    n, h = data.check_system(n, h_text)
    x = _number(x, "x")
    theta = _number(theta_deg, "θ", 0.0, 180.0, "°")
    phi = _number(phi_deg, "φ", 0.0, 360.0, "°")
    if model not in MODELS:
        raise ValueError(f"model must be one of {', '.join(MODELS)}, got {model!r}")
    if model == "slit-multipole":
        lo, hi = ORDERS
        if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or \
                not lo <= int(order) <= hi:
            got = "nothing" if order is None else f"{order!r}"
            raise ValueError(f"L: the multipole order must be an integer {lo}–{hi}, got {got}")
        order = int(order)
    return n, h, x, theta, phi, model, order


def response_frame(n, h, x, theta_deg, phi_deg, model, order=None):
    """One configuration's response as rows (quantity, value, unit), and the call's seconds.

    Raises ValueError naming the argument for a configuration that overlaps a wall or a
    bad model option.
    """
    from chainslit.chain.geometry import S_INF, orientation

    p = orientation(math.radians(theta_deg), math.radians(phi_deg))
    lo, hi = data.height_range(n, h, p)
    if not lo <= x <= hi:
        raise ValueError(f"x: the chain's centre must lie in [{lo:.4g}, {hi:.4g}] d at this "
                         f"orientation (it would overlap a wall), got {x:g}")
    options = {"L": int(order)} if model == "slit-multipole" else {}
    flow = flows.DEFAULT
    args = (int(n), float(h), float(x), tuple(float(c) for c in p), model, options)
    if workers.active():     # the served app: the quick worker process
        u, w, s, seconds = workers.call("chainslit.app.workers:chain_response", *args,
                                        pool="quick")
    else:
        u, w, s, seconds = workers.chain_response(*args)
    s = s / S_INF
    rows = [(f"U_{c}", u[i], "γ̇d") for i, c in enumerate("xyz")]
    u_rel = u - flow.velocity(float(x), float(h))
    rows += [(f"U'_{c}", u_rel[i], "γ̇d") for i, c in enumerate("xyz")]
    rows += [(f"Ω_{c}", w[i], "γ̇") for i, c in enumerate("xyz")]
    rows += [(f"S_{a}{b}", s[i, j], "S∞") for i, a in enumerate("xyz")
             for j, b in enumerate("xyz") if j >= i]
    rows += [("S1 = S_yy − S_xx", s[1, 1] - s[0, 0], "S∞"),
             ("S2 = S_xx − S_zz", s[0, 0] - s[2, 2], "S∞")]
    frame = pd.DataFrame(rows, columns=["quantity", "value", "unit"])
    return frame, seconds


def measured_error(n, h, model, order=None):
    """The benchmark row of ``model`` (and L) measured on N = n, in the scene whose H/d is
    nearest to h, or None when the model (order) was not measured on N = n: an error
    measured on spheres says nothing about a chain, nor one of a chain about another N.

    Returns a dict scene, error (largest deviation of U', Ω, S from the reference, in
    gammadot d, gammadot and S_INF), cost_s.
    """
    from chainslit.measure.speeddata import DATA_FILE

    raw = pd.read_csv(DATA_FILE)
    rows = raw[(raw["kind"] == "model") & (raw["method"] == model) &
               (raw["n"].astype(int) == int(n))]
    if model == "slit-multipole":
        rows = rows[rows["setting"] == f"L={int(order)}"]
    if rows.empty:
        return None
    dist = (np.log(rows["h"].astype(float) / float(h))).abs()
    best = rows.loc[dist.idxmin()]
    return {"scene": best["scene"], "error": float(best["error"]),
            "cost_s": float(best["cost_s"])}


class Calculator(param.Parameterized):
    """U, U', Ω, S, S1, S2 of one configuration from any model, with cost and error."""

    n = param.Selector(objects=list(range(1, data.MAX_N + 1)), default=2,
                       label="N (spheres in the chain)")
    h_text = param.String("4", label="H/d (wall separation)")
    # No bounds on the inputs: a bounded Bokeh spinner drops an out-of-range entry and keeps
    # the old value (silently computed with); check_inputs refuses it with its name instead.
    x = param.Number(2.0, allow_None=True, label="x/d (centre height)")
    theta = param.Number(80.0, allow_None=True, label="θ [deg] (from vorticity z)")
    phi = param.Number(90.0, allow_None=True, label="φ [deg] (in x–y from x)")
    model = param.Selector(objects=list(MODELS), default="slit-fts", label="model")
    order = param.Integer(4, allow_None=True, label="L (multipole order, slit-multipole)")
    compute = param.Event(label="Compute")

    def __init__(self, **params):
        super().__init__(**params)
        self.frame = None
        self.result = pn.pane.Markdown("", width=420, visible=False)
        self.summary = pn.pane.Markdown("Choose a configuration and press **Compute**.",
                                        width=420)
        self.param.watch(lambda e: pn.state.execute(self._compute), "compute")
        self.param.watch(self._stale, ["n", "h_text", "x", "theta", "phi", "model", "order"])

    def _stale(self, *events):
        def show(v):
            return "?" if v is None else f"{v:g}"

        name = f"{self.model} L={self.order}" if self.model == "slit-multipole" else self.model
        what = (f"next: {name} at x/d = {show(self.x)}, θ = {show(self.theta)}°, "
                f"φ = {show(self.phi)}°")
        try:
            self._inputs()
            todo = "press **Compute**."
        except ValueError as exc:
            todo = f"not computed: **{exc}**"
        self.summary.object = (f"*The table shows the previous configuration; {what}:* {todo}"
                               if self.frame is not None else f"*{what}:* {todo}")

    def _inputs(self):
        return check_inputs(self.n, self.h_text, self.x, self.theta, self.phi, self.model,
                            self.order)

    async def _compute(self):
        try:
            args = self._inputs()
        except ValueError as exc:
            self._fail(str(exc))
            return
        self.summary.object = f"computing with {self.model}…"
        loop = asyncio.get_running_loop()
        try:
            frame, seconds = await loop.run_in_executor(None, lambda: response_frame(*args))
        except ValueError as exc:
            self._fail(str(exc))
            return
        self._show(args, frame, seconds)

    @batched
    def _fail(self, message):
        self.frame = None
        self.result.visible = False
        self.summary.object = f"**No result**: {message}"

    @batched
    def _show(self, args, frame, seconds):
        n, h, x, theta, phi, model, order = args
        self.frame = frame
        self.result.object = "| quantity | value | unit |\n|---|---|---|\n" + "\n".join(
            f"| {q} | {v:+.6e} | {u} |" for q, v, u in frame.itertuples(index=False))
        self.result.visible = True
        name = f"{model} L={order}" if model == "slit-multipole" else model
        err = measured_error(n, h, model, order)
        measured = (f"no benchmark measurement of {name} on N = {n}" if err is None else
                    f"measured error {err['error']:.2g} (largest deviation of U′, Ω, S from "
                    f"the reference) in the benchmark scene *{err['scene']}*")
        self.summary.object = (f"**{data.system_label(n, h)}**, x/d = {x:g}, θ = {theta:g}°, "
                               f"φ = {phi:g}°  \n**model** {name}: this call took "
                               f"{1e3 * seconds:.1f} ms; {measured}")

    def panel(self):
        """Layout of the view."""
        controls = pn.Column(
            pn.widgets.Select.from_param(self.param.n, width=200),
            pn.widgets.TextInput.from_param(self.param.h_text, width=200),
            pn.widgets.FloatInput.from_param(self.param.x, width=200, step=0.05),
            pn.widgets.FloatInput.from_param(self.param.theta, width=200, step=1.0,
                                             placeholder="0–180"),
            pn.widgets.FloatInput.from_param(self.param.phi, width=200, step=1.0,
                                             placeholder="0–360"),
            pn.widgets.Select.from_param(self.param.model, width=200),
            pn.widgets.IntInput.from_param(self.param.order, width=200,
                                           placeholder=f"{ORDERS[0]}–{ORDERS[1]}"),
            pn.widgets.Button.from_param(self.param.compute, width=120, color="primary"),
            download_button(lambda: self.frame, "response.csv"), width=340)
        return pn.Row(controls, pn.Column(self.summary, self.result))
