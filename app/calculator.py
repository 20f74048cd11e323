"""Dashboard view "Calculator": the response of one configuration, any model.

U, U' = U − x e_y (the velocity relative to the undisturbed flow), Ω, the stresslet S
and S1 = S_yy − S_xx, S2 = S_xx − S_zz of a force- and torque-free chain at height x with
orientation p (paper Eqs. 3–5), from the direct engine (``chainslit.chain_response``), with
the call's cost timed here and the model's error measured by ``chainslit bench`` in the
benchmark scene nearest to the configuration.  Velocities in gammadot d, Ω in gammadot,
stresslets over S_INF.  The call runs in a worker thread.
"""
import asyncio
import math
import time

import numpy as np
import pandas as pd
import panel as pn
import param

from chainslit.app import data
from chainslit.app.components import batched, download_button

MODELS = ("free", "superposition", "slit-fts", "slit-multipole")
"""The ladder of models, cheapest first (chainslit.chain.registry)."""


def response_frame(n, h, x, theta_deg, phi_deg, model, order=None):
    """One configuration's response as rows (quantity, value, unit), and the call's seconds.

    Raises ValueError naming the argument for a configuration that overlaps a wall or a
    bad model option.
    """
    import chainslit
    from chainslit.chain.geometry import S_INF, orientation

    p = orientation(math.radians(theta_deg), math.radians(phi_deg))
    lo, hi = data.height_range(n, h, p)
    if not lo <= x <= hi:
        raise ValueError(f"x: the chain's centre must lie in [{lo:.4g}, {hi:.4g}] d at this "
                         f"orientation (it would overlap a wall), got {x:g}")
    options = {"L": int(order)} if model == "slit-multipole" else {}
    start = time.perf_counter()
    res = chainslit.chain_response(int(n), float(h), float(x), p, model=model, **options)
    seconds = time.perf_counter() - start
    u, w, s = np.asarray(res.U), np.asarray(res.Omega), np.asarray(res.S) / S_INF
    rows = [(f"U_{c}", u[i], "γ̇d") for i, c in enumerate("xyz")]
    rows += [(f"U'_{c}", (u - np.array([0.0, x, 0.0]))[i], "γ̇d") for i, c in enumerate("xyz")]
    rows += [(f"Ω_{c}", w[i], "γ̇") for i, c in enumerate("xyz")]
    rows += [(f"S_{a}{b}", s[i, j], "S_INF") for i, a in enumerate("xyz")
             for j, b in enumerate("xyz") if j >= i]
    rows += [("S1 = S_yy − S_xx", s[1, 1] - s[0, 0], "S_INF"),
             ("S2 = S_xx − S_zz", s[0, 0] - s[2, 2], "S_INF")]
    frame = pd.DataFrame(rows, columns=["quantity", "value", "unit"])
    return frame, seconds


def measured_error(n, h, model, order=None):
    """The benchmark row of ``model`` (and L) in the scene nearest to (n, h), or None.

    Returns a dict scene, error (largest deviation of U', Ω, S from the reference, in
    gammadot d, gammadot and S_INF), cost_s.
    """
    from chainslit.measure.speeddata import DATA_FILE

    raw = pd.read_csv(DATA_FILE)
    rows = raw[(raw["kind"] == "model") & (raw["method"] == model)]
    if model == "slit-multipole":
        rows = rows[rows["setting"] == f"L={int(order)}"]
    if rows.empty:
        return None
    dist = (rows["n"].astype(float) - n).abs() * 10 + (np.log(rows["h"].astype(float) / h)).abs()
    best = rows.loc[dist.idxmin()]
    return {"scene": best["scene"], "error": float(best["error"]),
            "cost_s": float(best["cost_s"])}


class Calculator(param.Parameterized):
    """U, U', Ω, S, S1, S2 of one configuration from any model, with cost and error."""

    n = param.Selector(objects=list(range(1, data.MAX_N + 1)), default=2,
                       label="N (spheres in the chain)")
    h_text = param.String("4", label="H/d (wall separation)")
    x = param.Number(2.0, label="x/d (centre height)")
    theta = param.Number(80.0, bounds=(0.0, 180.0), label="θ [deg] (from vorticity z)")
    phi = param.Number(90.0, bounds=(0.0, 360.0), label="φ [deg] (in x–y from x)")
    model = param.Selector(objects=list(MODELS), default="slit-fts", label="model")
    order = param.Integer(4, bounds=(1, 12), label="L (multipole order, slit-multipole)")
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
        name = f"{self.model} L={self.order}" if self.model == "slit-multipole" else self.model
        what = f"next: {name} at x/d = {self.x:g}, θ = {self.theta:g}°, φ = {self.phi:g}°"
        self.summary.object = (f"*The table shows the previous configuration; {what}: press "
                               "**Compute**.*" if self.frame is not None else
                               f"*{what}: press **Compute**.*")

    def _inputs(self):
        n, h = data.check_system(self.n, self.h_text)
        return n, h, float(self.x), float(self.theta), float(self.phi), self.model, self.order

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
        measured = ("no benchmark row for this model/order" if err is None else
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
            pn.widgets.FloatInput.from_param(self.param.theta, width=200, step=1.0),
            pn.widgets.FloatInput.from_param(self.param.phi, width=200, step=1.0),
            pn.widgets.Select.from_param(self.param.model, width=200),
            pn.widgets.IntInput.from_param(self.param.order, width=200),
            pn.widgets.Button.from_param(self.param.compute, width=120, color="primary"),
            download_button(lambda: self.frame, "response.csv"), width=340)
        return pn.Row(controls, pn.Column(self.summary, self.result))
