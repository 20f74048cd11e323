"""Dashboard view "Orbit explorer": one orbit from an initial condition, and up to five
kept for comparison.

Angles, p, the chain gap (log), the centre height x (the drift across the slit) and the
stresslet against gammadot t, and the chain drawn to scale at a chosen time.  Lengths in
d, time in 1/gammadot, stresslets over S_INF.
"""
import math

import numpy as np
import panel as pn
import param

from chainslit.app import data
from chainslit.app.components import SystemView, batched, download_button
from chainslit.app.orbitplots import MAX_KEPT, ChainFigures, OrbitFigures
from chainslit.app.tolerance import fmt


class OrbitExplorer(SystemView):
    """One orbit from an initial condition: angles, gap, height and stresslet in time."""

    x0 = param.Number(2.0, bounds=(0.5, 3.5), step=0.01, label="x0/d (start height of the centre)")
    theta0 = param.Number(80.0, bounds=(0.0, 180.0), step=1.0, label="θ0 [deg] (from vorticity z)")
    phi0 = param.Number(90.0, bounds=(0.0, 360.0), step=1.0, label="φ0 [deg] (in x–y from x)")
    periods = param.Selector(objects=[0.5, 1.0, 2.0, 3.0], default=1.0, label="periods")
    t_now = param.Number(0.0, bounds=(0.0, 1.0), label="γ̇t of the chain drawing")
    rtol = param.Number(1e-8, bounds=(1e-14, 1e-2), precedence=-1, doc="set by chainslit.app.tolerance")
    flow = param.Selector(objects=list(data.FLOWS), default=data.FLOWS[0],
                          label="ambient flow (Poiseuille: time in 1/γ̇ of the wall rate)")
    contact = param.Selector(objects=list(data.CONTACTS), default=data.CONTACTS[0],
                             label="wall contact model (needs a mobility table)")

    def __init__(self, systems, **params):
        super().__init__(systems, **params)
        self._set_x_bounds()
        self.x0 = 0.5 * self.h
        self.orbit = self.x_used = self._shown = None
        self.kept = []
        self.summary = pn.pane.Markdown("", width=330)
        self.alert = pn.pane.Alert("", alert_type="warning", visible=False, width=330)
        self._curves, self._views = OrbitFigures(), ChainFigures()
        self.keep_button = pn.widgets.Button(label="Keep for comparison", width=160)
        self.clear_button = pn.widgets.Button(label="Clear kept", width=110, disabled=True)
        self.keep_button.on_click(self._keep)
        self.clear_button.on_click(self._clear)
        self.downloads = [download_button(self.orbit_frame, "orbit.csv", "Download orbit CSV"),
                          download_button(self.chain_frame, "chain.csv", "Download chain CSV")]
        self.scrub = pn.widgets.FloatSlider.from_param(self.param.t_now, width=600, step=0.05)
        self.param.watch(self._h_changed, "h")
        self.param.watch(self.update, ["n", "h", "x0", "theta0", "phi0", "periods", "rtol",
                                       "contact"])
        self.param.watch(self._flow_changed, "flow")
        self.param.watch(self._draw_chain, "t_now")
        self.update()

    def _flow_changed(self, *events):
        self._shown = None
        self.update()

    def _set_x_bounds(self):
        self.param.x0.bounds = (0.5, float(self.h) - 0.5)

    def _h_changed(self, event):
        frac = (self.x0 - 0.5) / max(event.old - 1.0, 1e-9)
        self._set_x_bounds()
        self.x0 = round(0.5 + frac * (float(event.new) - 1.0), 3)

    def orbit_frame(self):
        """Frame of the current orbit (None when there is none)."""
        return None if self.orbit is None else data.orbit_frame(self.orbit)

    def chain_frame(self):
        """Sphere centres of the chain at ``t_now``."""
        if self.orbit is None:
            return None
        x, p = data.orbit_state(self.orbit, self.t_now)
        return data.chain_frame(self.n, x, p)

    def mark_stale(self, reason):
        """No orbit for these inputs: clear the plots, drawing, summary and downloads."""
        self.orbit = None
        self._shown = None
        self._curves.hide()
        self._views.hide()
        self.scrub.visible = False
        self.keep_button.disabled = True
        for button in self.downloads:
            button.disabled = True
        self.summary.object = "**No orbit shown**" + (f": {reason}" if reason else
                                                       ": no table for this system yet.")

    def table_changed(self):
        self._shown = None
        self.update()

    def _label(self):
        return (f"{data.system_label(self.n, self.h)}, x0={self.x_used:.3g}, "
                f"θ0={self.theta0:g}, φ0={self.phi0:g}")

    def _keep(self, *events):
        if self.orbit is None:
            return
        self.kept = [*self.kept, (self._label(), data.orbit_frame(self.orbit))][-MAX_KEPT:]
        self.clear_button.disabled = False
        self._shown = None
        self.update()

    def _clear(self, *events):
        self.kept = []
        self.clear_button.disabled = True
        self._shown = None
        self.update()

    @batched
    def update(self, *events):
        """Replay the orbit of the current parameters and redraw."""
        if not self.show_table_state():
            self.alert.visible = False      # a warning of the previous inputs is stale now
            self.mark_stale(self.system_error)
            return
        tab = self.current_table()
        key = (self.n, self.h, self.x0, self.theta0, self.phi0, self.periods, self.rtol,
               self.flow, self.contact, str(tab.path))
        if key == self._shown:
            return
        try:
            orb, x_used = data.orbit(*key[:9])
        except ValueError as exc:
            self.alert.object = str(exc)
            self.alert.visible = True
            self.mark_stale(str(exc))
            return
        self._shown = key
        self.alert.visible = False
        self.orbit, self.x_used = orb, x_used
        self.scrub.visible = True
        self.keep_button.disabled = False
        for button in self.downloads:
            button.disabled = False
        frame = data.orbit_frame(orb)
        self._curves.update(frame, data.system_label(self.n, self.h), list(self.kept))
        t_end = float(orb.t[-1])
        self.param.t_now.bounds = (0.0, t_end)
        self.t_now = min(self.t_now, t_end)
        self._draw_chain()
        self.summary.object = self._summary(orb, x_used, tab, frame.attrs["log_rolling"])

    def _summary(self, orb, x_used, tab, rolling):
        period = orb.period
        if rolling:
            per = ("none: **log-rolling** — p stays along the vorticity axis z, a fixed point "
                   "of the orientation; φ is undefined (not drawn) and the stresslet is "
                   "constant at its symmetric value")
        elif math.isfinite(period):
            per = (f"γ̇T = {period:.6g} (p returns to itself; the configuration repeats after "
                   f"T/2 = {0.5 * period:.6g}); S3 check: 2 × first half period "
                   f"{orb.period_from_half:.6g}, time-reversal error {orb.symmetry_error:.1e}")
        else:
            per = "not closed"
        clamp = ("" if abs(x_used - self.x0) < data.CLAMP_TOLERANCE else
                 f" (clamped from {self.x0:g}: the tilted chain reaches the wall)")
        kept = f"  \n{len(self.kept)} orbit(s) kept for comparison" if self.kept else ""
        return (f"**{data.system_label(self.n, self.h)}**  \n**period** {per}  \n"
                f"**ε_min** = {orb.eps_min:.3g} d  \n"
                f"**x0** = {x_used:.4g} d{clamp}; x drifts over "
                f"[{orb.r[:, 0].min():.4g}, {orb.r[:, 0].max():.4g}] d  \n"
                f"**status**: {orb.message}  \n"
                f"{len(orb.t)} steps in {1e3 * orb.seconds:.1f} ms, rtol {fmt(self.rtol)}  \n"
                f"{self._flow_line(orb)}{self._contact_line(orb)}{data.table_label(tab)}{kept}")

    def _contact_line(self, orb):
        """With a contact model: where and how hard it acts (red dots on the gap panel)."""
        if self.contact == data.CONTACTS[0] or orb.contact_force is None:
            return ""
        from chainslit.dynamics.contact_dynamics import summarise

        st = summarise(orb.t, orb.contact_force, np.asarray(orb.gap))
        if st["max_force"] == 0.0:
            return (f"**contact** {self.contact}: never acts on this orbit (its smallest gap "
                    f"stays above the model's reach)  \n")
        return (f"**contact** {self.contact}: acts {100 * st['fraction']:.2f} % of the time "
                f"(red dots on the gap panel), largest force {st['max_force']:.3g} ηγ̇d²; the "
                f"orbit no longer closes exactly (closure error {orb.closure_error:.1e})  \n")

    def _flow_line(self, orb):
        """The flow, and in Poiseuille flow the chain's mean axial velocity."""
        if self.flow == data.FLOWS[0]:
            return ""
        span = float(orb.t[-1] - orb.t[0])
        drift = (orb.r[-1, 1] - orb.r[0, 1]) / span if span > 0 else float("nan")
        v_max = float(self.h) / 4.0
        return (f"**flow** plane Poiseuille, wall shear rate 1 (v_max = {v_max:.3g} γ̇d); "
                f"mean axial velocity {drift:.4g} γ̇d  \n")

    @batched
    def _draw_chain(self, *events):
        frame = self.chain_frame()
        if frame is None:
            return
        self._curves.set_time(self.t_now)
        self._views.update(frame, self.h, f"γ̇t = {self.t_now:.2f}:")

    def panel(self):
        """Layout of the view."""
        controls = pn.Column(
            *self.system_widgets(),
            pn.widgets.FloatSlider.from_param(self.param.x0, width=300),
            pn.widgets.FloatSlider.from_param(self.param.theta0, width=300),
            pn.widgets.FloatSlider.from_param(self.param.phi0, width=300),
            pn.widgets.Select.from_param(self.param.periods, width=200),
            pn.widgets.Select.from_param(self.param.flow, width=300),
            pn.widgets.Select.from_param(self.param.contact, width=300),
            self.alert, self.summary, pn.Row(self.keep_button, self.clear_button),
            *self.downloads, width=340)
        c = self._curves.panes
        return pn.Column(pn.Row(controls, pn.Column(pn.Row(*self._views.panes), self.scrub)),
                         *c)
