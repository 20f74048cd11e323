"""Dashboard views over start-up ensembles (paper Secs. IV–V): period distributions,
stress decay, and the stress against confinement H/(N d) over a sweep of slits.

Ensembles run in a worker thread (:class:`chainslit.app.components.EnsembleRunner`), can
be cancelled, and are cached once per server process by (N, H, size, seed, table).
Times in 1/gammadot, stresslets over S_INF (or N <S_sphere^H> in the confinement view).
"""
import asyncio
import math

import numpy as np
import panel as pn
import param

from chainslit.app import builds, data, plots
from chainslit.app.components import (
    AsyncRefresh,
    EnsembleRunner,
    LivePanes,
    SystemView,
    batched,
    check_seed,
    download_button,
)
from chainslit.app.confinementplots import ConfinementFigures


class SeedMixin(param.Parameterized):
    """A seed typed as text and validated (a bad one is named, not ignored)."""

    seed_text = param.String("0", label="seed (integer ≥ 0)")

    def seed_or_error(self):
        """(seed, None) or (None, message)."""
        try:
            return check_seed(self.seed_text), None
        except ValueError as exc:
            return None, str(exc)


# 1. period distribution
class PeriodDistribution(SeedMixin, AsyncRefresh):
    """Period distributions p(T) of one or several systems overlaid (paper Fig. 6)."""

    chosen = param.ListSelector(default=[], objects=[], label="systems (tables that exist)")
    size = param.Selector(objects=list(data.ENSEMBLE_SIZES), default=2000,
                          label="trajectories per system")
    relative = param.Boolean(False, label="histogram log10 γ̇(T − T∞)")

    def __init__(self, systems, **params):
        super().__init__(**params)
        self.labels = {data.system_label(n, h): (n, h) for n, h in systems}
        self.param.chosen.objects = list(self.labels)
        fig6 = [data.system_label(2, h) for h in (2.5, 4.0, 7.0)]
        self.chosen = [s for s in fig6 if s in self.labels] or list(self.labels)[:1]
        self.runner = EnsembleRunner()
        self.frame = None
        self.plot = pn.pane.HoloViews(plots.period_plot(data.period_frame({})), linked_axes=False)
        self.param.watch(self.request, ["chosen", "size", "seed_text", "relative"])
        self.request()

    async def _refresh(self):
        seed, error = self.seed_or_error()
        if error:
            self.runner.status.object = f"**{error}**"
            self.frame, self.plot.visible = None, False
            return
        keys = [(*self.labels[s], self.size, seed) for s in self.chosen]
        results = await self.runner.run(keys)
        if self.runner.closed:
            return
        if self.runner.cancelled:
            self.runner.status.object = "cancelled: the plot shows the finished systems only"
        self._show({k: r for k, r in results.items() if r is not None})

    @batched
    def _show(self, results):
        self.plot.visible = True
        self.frame = data.period_frame({k[:2]: r for k, r in results.items()},
                                       relative=self.relative)
        self.plot.object = plots.period_plot(self.frame, relative=self.relative)
        counts = ", ".join(f"{data.system_label(*k[:2])}: {r.kept} closed orbits of "
                           f"{k[2]} started" for k, r in results.items())
        if counts:    # every count explained where it is shown
            counts += (" (the histogram counts the orbits that close; the others run into a "
                       "wall or do not close within the run and are left out)")
        if not self.runner.cancelled:
            self.runner.status.object = counts or "choose at least one system"

    def panel(self):
        """Layout of the view."""
        controls = pn.Column(
            pn.widgets.MultiChoice.from_param(self.param.chosen, width=320),
            pn.widgets.Select.from_param(self.param.size, width=200),
            pn.widgets.TextInput.from_param(self.param.seed_text, width=200),
            pn.widgets.Checkbox.from_param(self.param.relative),
            *self.runner.widgets(),
            download_button(lambda: self.frame, "periods.csv"), width=340)
        return pn.Row(controls, self.plot)


# 2. stress decay
class StressDecay(SeedMixin, AsyncRefresh, SystemView):
    """Ensemble stress after the onset of shear, with early and late zooms (Figs. 15–17)."""

    size = param.Selector(objects=list(data.ENSEMBLE_SIZES), default=2000, label="trajectories")
    flow = param.Selector(objects=list(data.FLOWS), default=data.FLOWS[0],
                          label="ambient flow (Poiseuille: time in 1/γ̇ of the wall rate)")

    def __init__(self, systems, **params):
        super().__init__(systems, **params)
        self.runner = EnsembleRunner()
        self.result = None
        self.summary = pn.pane.Markdown("", width=330)
        self._live = LivePanes(9, cols=3)
        self.plot = pn.Column(self._live.pane)
        self.param.watch(self.request, ["n", "h", "size", "seed_text", "flow"])
        self.request()

    def frame(self):
        """Frame of the shown ensemble (None when none is shown)."""
        return None if self.result is None else data.stress_frame(self.result)

    def mark_stale(self, reason):
        """Hide the plots and say why."""
        self.result = None
        self.plot.visible = False         # through the layout (see chainslit.app.orbitplots)
        self.runner.status.object = ""    # "from the cache" / "computed in" was the hidden one's
        self.summary.object = "**No ensemble shown**" + (f": {reason}" if reason else
                                                         ": no table for this system yet.")

    def table_changed(self):
        self.request()

    async def _refresh(self):
        seed, error = self.seed_or_error()
        if not self.show_table_state() or error:
            self.mark_stale(error or self.system_error)
            return
        key = (self.n, self.h, self.size, seed, self.flow)
        res = (await self.runner.run([key]))[key]
        if self.runner.closed:
            return
        if res is None:
            self.mark_stale("cancelled")
            return
        if (self.n, self.h, self.size, self.seed_or_error()[0], self.flow) == key:
            self._show(key, res)

    @batched
    def _show(self, key, res):
        self.result = res
        self.plot.visible = True
        median = float(np.median(res.periods)) if res.periods.size else math.nan
        # the rows travel with the data: the panes keep their functions and take new data
        rows = plots.STRESS_ROWS if key[4] == data.FLOWS[0] else plots.CHANNEL_ROWS
        self._live.show((data.stress_frame(res), median, data.system_label(*key[:2]), rows),
                        [lambda d, i=i: plots.stress_panel(d[0], i // 3, i % 3, d[1], d[2],
                                                           rows=d[3])
                         for i in range(9)])
        secs = self.runner.seconds.get(key)
        took = f"computed in {secs:.2f} s" if secs else "from the cache"
        excl = ", ".join(f"{v} {k}" for k, v in res.excluded.items()) or "none"
        self.runner.status.object = took
        self.summary.object = (
            f"**{data.system_label(*key[:2])}**, seed {key[3]}  \n"
            f"**kept** {res.kept} of {key[2]} (excluded: {excl})  \n"
            f"**⟨S_xy⟩/S∞ at t = 0**: {res.sxy_t0[0]:.4f} ± {res.sxy_t0[1]:.4f}  \n"
            f"**long time**: {res.sxy_long[0]:.4f} ± {res.sxy_long[1]:.4f}  \n"
            f"**⟨S1⟩, ⟨S2⟩ oscillation amplitudes / S∞** (max − min over the first two "
            f"median periods, as the paper's Fig. 19): {res.s1_amplitude:.4f}, "
            f"{res.s2_amplitude:.4f}  \n**median period** γ̇T = {median:.4g}  \n"
            f"{self._channel_line(res, key[4])}"
            f"{data.table_label(data.table(*key[:2], data.drives_of(key[4])))}")

    @staticmethod
    def _channel_line(res, flow):
        """In plane Poiseuille flow: the channel's flow-rate change (first moment only)."""
        if flow == data.FLOWS[0]:
            return ""
        from chainslit.dynamics.channel import flow_rate_change

        ch = flow_rate_change(res)
        m, se = ch["per_volume_fraction_long"]
        return (f"**flow** plane Poiseuille (wall shear rate 1): **flow-rate change** "
                f"(ΔQ/Q₀)/φ = {m:.4f} ± {se:.4f} over the closed orbits, "
                f"{ch['per_density_long_all'][0] / (res.info['n'] * math.pi / 6):.4f} if the "
                f"{100 * (1 - ch['kept_fraction']):.1f} % not closed add nothing (first "
                f"moment of the traction: the second adds about a third at H/(Nd) = 1.5)  \n")

    def panel(self):
        """Layout of the view."""
        controls = pn.Column(
            *self.system_widgets(),
            pn.widgets.Select.from_param(self.param.size, width=200),
            pn.widgets.TextInput.from_param(self.param.seed_text, width=200),
            pn.widgets.Select.from_param(self.param.flow, width=300),
            *self.runner.widgets(), self.summary,
            download_button(self.frame, "stress.csv"), width=340)
        return pn.Row(controls, self.plot)


# 3. confinement summary
def sweep_systems(ns, lo, hi, points):
    """(n, H) of a sweep: ``points`` values of H/(N d) from ``lo`` to ``hi``, log-spaced.

    H is rounded to 3 decimals; H/d must stay above 1 (ValueError naming the range).
    """
    if not ns:
        raise ValueError("N: choose at least one chain length")
    if not (math.isfinite(lo) and math.isfinite(hi)) or lo <= 0 or hi < lo:
        raise ValueError(f"H/(N d) range: need 0 < from ≤ to, got {lo:g} … {hi:g}")
    if not 1 <= int(points) <= 12:
        raise ValueError(f"points must be 1–12, got {points}")
    ratios = np.geomspace(lo, hi, int(points)) if points > 1 else np.array([lo])
    out = []
    for n in sorted(ns):
        for r in ratios:
            h = round(float(r) * n, 3)
            if h <= 1.0:
                raise ValueError(f"H/(N d) range: H/(N d) = {r:.3g} gives H/d = {h:g} ≤ 1 "
                                 f"for N = {n}")
            out.append((int(n), h))
    return sorted(set(out))


class ConfinementSummary(SeedMixin, AsyncRefresh):
    """Stress against confinement H/(N d) (paper Figs. 18–19), over the existing chain
    tables or over a sweep of slits chosen here, whose missing tables are built first (in
    parallel, coarse)."""

    size = param.Selector(objects=list(data.ENSEMBLE_SIZES), default=2000,
                          label="trajectories per system")
    mode = param.Selector(objects=["tables that exist", "sweep"], default="tables that exist",
                          label="systems")
    sweep_n = param.ListSelector(default=[2, 3], objects=list(range(2, data.MAX_N + 1)),
                                 label="sweep: N")
    ratio_from = param.Number(1.1, bounds=(0.2, 100.0), label="sweep: H/(N d) from")
    ratio_to = param.Number(4.0, bounds=(0.2, 100.0), label="sweep: H/(N d) to")
    points = param.Integer(5, bounds=(1, 12), label="sweep: points per N")
    run_sweep = param.Event(label="Run sweep")

    def __init__(self, systems, **params):
        super().__init__(**params)
        self.existing = [(n, h) for n, h in systems if n >= 2]
        self.chains = list(self.existing)
        self.runner = EnsembleRunner()
        self.builds = []
        self.frame = None
        self.figures = ConfinementFigures()
        self.plot = pn.Column(pn.pane.Bokeh(self.figures.root))
        self.count = pn.pane.Markdown("", width=320)
        self._shown = False
        self.param.watch(self._changed, ["size", "seed_text", "mode"])
        self.param.watch(self._sweep, "run_sweep")
        self.runner.cancel_button.on_click(self._cancel_builds)
        self._redraw()

    def on_show(self):
        """Called when the view's tab is selected: compute what is missing."""
        self._shown = True
        self.request()

    def _changed(self, *events):
        if self.mode == "tables that exist":
            self.chains = list(self.existing)
        self._redraw()
        if self._shown:
            self.request()

    def _sweep(self, *events):
        try:
            self.chains = sweep_systems(self.sweep_n, self.ratio_from, self.ratio_to,
                                        self.points)
        except ValueError as exc:
            self.count.object = f"**{exc}**"
            return
        self.mode = "sweep"
        self._redraw()
        self.request()

    def _cancel_builds(self, *events):
        for b in self.builds:
            b.cancel()

    @batched
    def _redraw(self, *events):
        seed, error = self.seed_or_error()
        if error:
            self.count.object = f"**{error}**"
            self.frame, self.plot.visible = None, False
            return
        self.plot.visible = True
        self.frame = data.confinement_frame(self.size, seed, chains=self.chains)
        self.figures.update(self.frame, list(self.chains))    # sends data only
        self.count.object = (f"{len(self.frame)} of {len(self.chains)} systems computed "
                             f"({self.size} trajectories, seed {seed})")

    async def _tables(self):
        """Build the sweep's missing tables, ``builds.MAX_PARALLEL`` at a time."""
        need = [s for s in self.chains if data.table_path(*s) is None]
        self.builds = []
        while need and not self.runner.closed and self.still_wanted():
            for s in need:
                b = builds.current(*s)
                if (b is None or b.state in ("cancelled", "failed")) and \
                        len(builds.running()) < builds.MAX_PARALLEL and \
                        not self.runner.cancel_event.is_set():
                    self.builds.append(builds.start(*s, "coarse"))
            if self.runner.cancel_event.is_set():
                return False
            self.runner.status.object = "building tables: " + "; ".join(
                b.describe() for b in self.builds if b.state == "running")
            await asyncio.sleep(0.5)
            need = [s for s in self.chains if data.table_path(*s) is None]
        return True

    async def _refresh(self):
        seed, error = self.seed_or_error()
        if error:
            self._redraw()
            return
        self.runner.cancel_event.clear()
        if not await self._tables():
            self.runner.status.object = "cancelled while building tables"
            return
        chains = [s for s in self.chains if data.table_path(*s) is not None]
        keys = [(n, h, self.size, seed) for n, h in chains]
        for i in range(0, len(keys), 4):  # redraw as groups of systems finish
            await self.runner.run(keys[i:i + 4], wanted=self.still_wanted)
            if not self.still_wanted() or self.runner.closed or self.runner.cancelled:
                return
            self._redraw()

    def panel(self):
        """Layout of the view."""
        controls = pn.Column(
            pn.widgets.Select.from_param(self.param.size, width=200),
            pn.widgets.TextInput.from_param(self.param.seed_text, width=200),
            pn.widgets.RadioButtonGroup.from_param(self.param.mode, width=300),
            pn.widgets.MultiChoice.from_param(self.param.sweep_n, width=300),
            pn.widgets.FloatInput.from_param(self.param.ratio_from, width=200, step=0.1),
            pn.widgets.FloatInput.from_param(self.param.ratio_to, width=200, step=0.1),
            pn.widgets.IntInput.from_param(self.param.points, width=200),
            pn.widgets.Button.from_param(self.param.run_sweep, width=150,
                                         color="primary"),
            self.count, *self.runner.widgets(),
            pn.pane.Markdown("Normalised by N ⟨S_sphere⟩, the mean stresslet of N free "
                             "spheres in the same slit (paper Eqs. 20–22). A sweep builds "
                             "the coarse tables it lacks first, in parallel.", width=320),
            download_button(lambda: self.frame, "confinement.csv"), width=340)
        return pn.Row(controls, self.plot)
