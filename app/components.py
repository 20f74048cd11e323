"""Views of the dashboard: one ``param`` class per view, each with ``panel()`` -> a layout.

Every view draws frames of :mod:`chainslit.app.data` with :mod:`chainslit.app.plots` and offers
each plotted frame as CSV (``pn.widgets.FileDownload``).  Start-up ensembles
are computed off the event loop, one after another, with a progress bar
(:class:`EnsembleRunner`); finished ones are cached per (N, H, size, seed)
for the whole server process.
"""
import asyncio
import functools
import io
import math

import holoviews as hv
import numpy as np
import pandas as pd
import panel as pn
import param

from chainslit.app import data, plots

DEFAULT_SYSTEM = (2, 4.0)
"""System first shown by the views (if shipped)."""


def batched(method):
    """Run a view method as one document update: ``pn.io.hold(freeze=True)``.

    All tabs are rendered (see chainslit.app.main), so the session document is large
    and every changed model would otherwise recompute its whole model graph.
    """
    @functools.wraps(method)
    def wrapper(self, *args, **kwargs):
        with pn.io.hold(freeze=True):
            return method(self, *args, **kwargs)

    return wrapper


def download_button(frame_of, filename, label="Download CSV"):
    """A FileDownload button writing ``frame_of()`` (a DataFrame or None) as CSV."""
    def callback():
        frame = frame_of()
        buf = io.StringIO()
        (frame if frame is not None else pd.DataFrame()).to_csv(buf, index=False)
        buf.seek(0)
        return buf

    return pn.widgets.FileDownload(callback=callback, filename=filename, label=label,
                                   button_type="primary", width=220)


class SystemView(param.Parameterized):
    """A view over one shipped system: N and H chosen among the tables that exist.

    Parameters
    ----------
    systems : list of (n, h), the shipped tables (``chainslit.app.data.systems()``).
    """

    n = param.Selector(objects=[2], label="N (spheres in the chain)")
    h = param.Selector(objects=[4.0], label="H/d (wall separation)")

    def __init__(self, systems, **params):
        super().__init__(**params)
        self.systems = list(systems)
        if not self.systems:
            raise ValueError("systems: no shipped tables found (see tables/README.md)")
        n0, h0 = DEFAULT_SYSTEM if DEFAULT_SYSTEM in self.systems else self.systems[0]
        self.param.n.objects = sorted({m for m, _ in self.systems})
        self.n = n0
        self.param.h.objects = self._h_options(n0)
        self.h = h0
        self.param.watch(self._n_changed, "n")

    def _h_options(self, n):
        return {f"{h:g}": h for m, h in self.systems if m == n}

    def _n_changed(self, event):
        opts = self._h_options(event.new)
        self.param.h.objects = opts
        if self.h not in opts.values():
            self.h = min(opts.values(), key=lambda v: abs(v - self.h))

    def valid(self):
        """Whether (n, h) is a shipped system (false for a moment while N changes)."""
        return (self.n, self.h) in self.systems

    def system_widgets(self):
        """Select widgets of N and H."""
        return [pn.widgets.Select.from_param(self.param.n, width=200),
                pn.widgets.Select.from_param(self.param.h, width=200)]

    def as_dict(self):
        """The view's parameters as plain values."""
        return {k: v for k, v in self.param.values().items() if k != "name"}


class LivePanes:
    """HoloViews panes showing DynamicMaps fed by one Pipe: new data updates them in place.

    Rebuilding Bokeh figures costs about a second per view; sending data to
    existing ones a tenth of that.  ``show(payload, makers, key)`` builds one
    DynamicMap per pane (``maker(payload)`` draws it; ``overlay`` is laid over
    each) the first time and whenever ``key`` changes, else sends ``payload``.
    """

    def __init__(self, count):
        self.panes = [pn.pane.HoloViews(None, linked_axes=False) for _ in range(count)]
        self.pipe = self.key = None

    def show(self, payload, makers, key=None, overlay=None):
        """Draw ``payload`` with one maker per pane (see the class docstring)."""
        if self.pipe is not None and key == self.key:
            self.pipe.send(payload)
            return
        self.key, self.pipe = key, hv.streams.Pipe(data=payload)
        for pane, make in zip(self.panes, makers):
            dmap = hv.DynamicMap(lambda data, make=make: make(data), streams=[self.pipe])
            pane.object = dmap if overlay is None else dmap * overlay


class EnsembleRunner:
    """Computes start-up ensembles off the event loop, one after another, with progress.

    ``progress`` (a bar) and ``status`` (a line of text) are the indicators to
    put in a layout; :meth:`run` must be awaited on the server's event loop.
    ``seconds`` maps each ensemble computed by the last run to its wall time.
    """

    def __init__(self):
        self.progress = pn.indicators.Progress(value=0, max=1000, width=220, visible=False,
                                               bar_color="info")
        self.status = pn.pane.Markdown("", margin=(0, 10))
        self.seconds = {}

    async def run(self, keys, wanted=None):
        """Make sure the ensembles of ``keys`` (n, h, size, seed) exist; return them by key.

        ``wanted()`` (optional) is asked before each new ensemble; when it
        returns False the rest is skipped (their entries are None).
        """
        missing = [k for k in keys if data.cached_ensemble(*k) is None]
        loop = asyncio.get_running_loop()
        self.seconds = {}
        if missing:
            self.progress.value = 0
            self.progress.visible = True
        try:
            for i, key in enumerate(missing):
                if wanted is not None and not wanted():
                    break
                counter = {"done": 0, "total": 1}

                def report(done, total, counter=counter):
                    counter.update(done=done, total=total)

                fut = loop.run_in_executor(None, functools.partial(data.ensemble, *key,
                                                                   progress=report))
                label = f"{data.system_label(key[0], key[1])}, {key[2]} trajectories"
                while not fut.done():
                    frac = (i + counter["done"] / counter["total"]) / len(missing)
                    self.progress.value = int(1000 * frac)
                    self.status.object = (f"computing {label} ({i + 1} of {len(missing)}): "
                                          f"{100 * frac:.0f} %")
                    await asyncio.wait([fut], timeout=0.15)
                self.seconds[key] = fut.result()[1]
        finally:
            self.progress.visible = False
            if missing:
                self.status.object = ""
        return {k: data.cached_ensemble(*k) for k in keys}


class AsyncRefresh:
    """Mixin: ``request()`` from any watcher runs ``async _refresh()`` once at a time.

    A request that arrives while a refresh runs makes it run again with the
    latest parameters when it ends.
    """

    _running = False
    _stale = False

    def still_wanted(self):
        """False once a newer request is waiting (long runs stop early)."""
        return not self._stale

    def request(self, *events):
        """Schedule a refresh (coalescing requests made while one runs)."""
        if self._running:
            self._stale = True
            return
        pn.state.execute(self._loop)

    async def _loop(self):
        self._running = True
        try:
            while True:
                self._stale = False
                await self._refresh()
                if not self._stale:
                    break
        finally:
            self._running = False


# 1. orbit explorer
class OrbitExplorer(SystemView):
    """One orbit from an initial condition: angles, gap and stresslet in time, and the chain."""

    x0 = param.Number(2.0, bounds=(0.5, 3.5), step=0.01, label="x0/d (start height of the centre)")
    theta0 = param.Number(80.0, bounds=(0.0, 180.0), step=1.0, label="θ0 [deg] (from vorticity z)")
    phi0 = param.Number(90.0, bounds=(0.0, 360.0), step=1.0, label="φ0 [deg] (in x–y from x)")
    periods = param.Selector(objects=[0.5, 1.0, 2.0, 3.0], default=1.0, label="periods")
    t_now = param.Number(0.0, bounds=(0.0, 1.0), label="γ̇t of the chain drawing")
    rtol = param.Number(1e-8, bounds=(1e-14, 1e-2), precedence=-1, doc="set by chainslit.app.tolerance")

    def __init__(self, systems, **params):
        super().__init__(systems, **params)
        self._set_x_bounds()
        self.x0 = 0.5 * self.h
        self.orbit = None
        self.x_used = None
        self._shown = None
        self._time = hv.streams.Stream.define("Time", t=0.0)()
        self._marker = plots.time_marker(self._time)
        self.summary = pn.pane.Markdown("", width=330)
        self.alert = pn.pane.Alert("", alert_type="warning", visible=False, width=330)
        self._curves, self._views = LivePanes(6), LivePanes(2)
        self.param.watch(self._h_changed, "h")
        self.param.watch(self.update, ["n", "h", "x0", "theta0", "phi0", "periods", "rtol"])
        self.param.watch(self._draw_chain, "t_now")
        self.update()

    def _set_x_bounds(self):
        self.param.x0.bounds = (0.5, float(self.h) - 0.5)

    def _h_changed(self, event):
        frac = (self.x0 - 0.5) / max(event.old - 1.0, 1e-9)
        self._set_x_bounds()
        self.x0 = round(0.5 + frac * (float(event.new) - 1.0), 3)

    def orbit_frame(self):
        """Frame of the current orbit (None before the first one)."""
        return None if self.orbit is None else data.orbit_frame(self.orbit)

    def chain_frame(self):
        """Sphere centres of the chain at ``t_now``."""
        if self.orbit is None:
            return None
        x, p = data.orbit_state(self.orbit, self.t_now)
        return data.chain_frame(self.n, x, p)

    @batched
    def update(self, *events):
        """Replay the orbit of the current parameters and redraw."""
        key = (self.n, self.h, self.x0, self.theta0, self.phi0, self.periods, self.rtol)
        if not self.valid() or key == self._shown:
            return
        self._shown = key
        try:
            orb, x_used = data.orbit(*key)  # (n, h, x0, theta0, phi0, periods, rtol)
        except ValueError as exc:
            self.alert.object = str(exc)
            self.alert.visible = True
            return
        self.alert.visible = False
        self.orbit, self.x_used = orb, x_used
        frame = data.orbit_frame(orb)
        title = f"{data.system_label(self.n, self.h)}"
        self._curves.show((frame, title), [
            lambda d, i=i: plots.orbit_panel(d[0], i, d[1] if i == 0 else "") for i in range(6)],
            overlay=self._marker)
        t_end = float(orb.t[-1])
        self.param.t_now.bounds = (0.0, t_end)
        self.t_now = min(self.t_now, t_end)
        self._draw_chain()
        period = orb.period
        per = (f"γ̇T = {period:.6g} (p returns to itself; the configuration repeats after "
               f"T/2 = {0.5 * period:.6g})" if math.isfinite(period) else "not closed")
        clamp = "" if abs(x_used - self.x0) < 1e-9 else f" (clamped from {self.x0:g})"
        self.summary.object = (f"**{data.system_label(self.n, self.h)}**  \n**period** {per}  \n"
                               f"**ε_min** = {orb.eps_min:.3g} d  \n"
                               f"**x0** = {x_used:.4g} d{clamp}  \n**status**: {orb.message}  \n"
                               f"{len(orb.t)} steps in {1e3 * orb.seconds:.1f} ms, "
                               f"rtol {self.rtol:g}  \n"
                               f"{data.table_label(data.table(self.n, self.h))}")

    @batched
    def _draw_chain(self, *events):
        frame = self.chain_frame()
        if frame is None:
            return
        self._time.event(t=float(self.t_now))
        self._views.show((frame, self.h, f"γ̇t = {self.t_now:.2f}:"),  # size depends on N, H
                         [lambda d, v=v: plots.chain_view(d[0], d[1], v, d[2]) for v in "yz"],
                         key=(self.n, self.h))

    def panel(self):
        """Layout of the view."""
        controls = pn.Column(
            *self.system_widgets(),
            pn.widgets.FloatSlider.from_param(self.param.x0, width=300),
            pn.widgets.FloatSlider.from_param(self.param.theta0, width=300),
            pn.widgets.FloatSlider.from_param(self.param.phi0, width=300),
            pn.widgets.Select.from_param(self.param.periods, width=200),
            self.alert, self.summary,
            download_button(self.orbit_frame, "orbit.csv", "Download orbit CSV"),
            download_button(self.chain_frame, "chain.csv", "Download chain CSV"), width=340)
        scrub = pn.widgets.FloatSlider.from_param(self.param.t_now, width=600, step=0.05)
        curves = self._curves.panes
        return pn.Column(pn.Row(controls, pn.Column(pn.Row(*self._views.panes), scrub)),
                         pn.Row(*curves[:3]), pn.Row(*curves[3:]))


# 2. period distribution
class PeriodDistribution(AsyncRefresh, param.Parameterized):
    """Period distributions p(T) of one or several systems overlaid (paper Fig. 6)."""

    chosen = param.ListSelector(default=[], objects=[], label="systems")
    size = param.Selector(objects=list(data.ENSEMBLE_SIZES), default=2000,
                          label="trajectories per system")
    seed = param.Integer(0, bounds=(0, None), label="seed")
    relative = param.Boolean(False, label="histogram log10 γ̇(T − T_∞)")

    def __init__(self, systems, **params):
        super().__init__(**params)
        self.labels = {data.system_label(n, h): (n, h) for n, h in systems}
        self.param.chosen.objects = list(self.labels)
        fig6 = [data.system_label(2, h) for h in (2.5, 4.0, 7.0)]
        self.chosen = [s for s in fig6 if s in self.labels] or list(self.labels)[:1]
        self.runner = EnsembleRunner()
        self.frame = None
        self.plot = pn.pane.HoloViews(plots.period_plot(data.period_frame({})), linked_axes=False)
        self.param.watch(self.request, ["chosen", "size", "seed", "relative"])
        pn.state.onload(self.request)

    async def _refresh(self):
        keys = [(*self.labels[s], self.size, self.seed) for s in self.chosen]
        results = await self.runner.run(keys)
        self._show(results)

    @batched
    def _show(self, results):
        self.frame = data.period_frame({k[:2]: r for k, r in results.items()},
                                       relative=self.relative)
        self.plot.object = plots.period_plot(self.frame, relative=self.relative)
        counts = ", ".join(f"{data.system_label(*k[:2])}: {r.kept} closed orbits"
                           for k, r in results.items())
        self.runner.status.object = counts or "choose at least one system"

    def panel(self):
        """Layout of the view."""
        controls = pn.Column(
            pn.widgets.MultiChoice.from_param(self.param.chosen, width=320),
            pn.widgets.Select.from_param(self.param.size, width=200),
            pn.widgets.IntInput.from_param(self.param.seed, width=200),
            pn.widgets.Checkbox.from_param(self.param.relative),
            self.runner.progress, self.runner.status,
            download_button(lambda: self.frame, "periods.csv"), width=340)
        return pn.Row(controls, self.plot)


# 3. stress decay
class StressDecay(AsyncRefresh, SystemView):
    """Ensemble stress after the onset of shear, with early and late zooms (Figs. 15–17)."""

    size = param.Selector(objects=list(data.ENSEMBLE_SIZES), default=2000, label="trajectories")
    seed = param.Integer(0, bounds=(0, None), label="seed")

    def __init__(self, systems, **params):
        super().__init__(systems, **params)
        self.runner = EnsembleRunner()
        self.result = None
        self.summary = pn.pane.Markdown("", width=330)
        self._live = LivePanes(9)
        self.plot = pn.Column(*[pn.Row(*self._live.panes[i:i + 3]) for i in (0, 3, 6)])
        self.param.watch(self.request, ["n", "h", "size", "seed"])
        pn.state.onload(self.request)

    def frame(self):
        """Frame of the shown ensemble (None before the first one)."""
        return None if self.result is None else data.stress_frame(self.result)

    async def _refresh(self):
        if not self.valid():
            return
        key = (self.n, self.h, self.size, self.seed)
        res = (await self.runner.run([key]))[key]
        if (self.n, self.h, self.size, self.seed) != key:
            return
        self._show(key, res)

    @batched
    def _show(self, key, res):
        self.result = res
        median = float(np.median(res.periods)) if res.periods.size else math.nan
        self._live.show((data.stress_frame(res), median, data.system_label(*key[:2])),
                        [lambda d, i=i: plots.stress_panel(d[0], i // 3, i % 3, *d[1:])
                         for i in range(9)])
        secs = self.runner.seconds.get(key)
        took = f"computed in {secs:.2f} s" if secs else "from the cache"
        excl = ", ".join(f"{v} {k}" for k, v in res.excluded.items()) or "none"
        self.runner.status.object = took
        self.summary.object = (
            f"**{data.system_label(*key[:2])}**, seed {key[3]}  \n"
            f"**kept** {res.kept} of {key[2]} (excluded: {excl})  \n"
            f"**⟨S_xy⟩/S_INF at t = 0**: {res.sxy_t0[0]:.4f} ± {res.sxy_t0[1]:.4f}  \n"
            f"**long time**: {res.sxy_long[0]:.4f} ± {res.sxy_long[1]:.4f}  \n"
            f"**S1, S2 oscillation amplitudes /S_INF**: {res.s1_amplitude:.4f}, "
            f"{res.s2_amplitude:.4f}  \n**median period** γ̇T = {median:.4g}  \n"
            f"{data.table_label(data.table(*key[:2]))}")

    def panel(self):
        """Layout of the view."""
        controls = pn.Column(
            *self.system_widgets(),
            pn.widgets.Select.from_param(self.param.size, width=200),
            pn.widgets.IntInput.from_param(self.param.seed, width=200),
            self.runner.progress, self.runner.status, self.summary,
            download_button(self.frame, "stress.csv"), width=340)
        return pn.Row(controls, self.plot)


# 4. confinement summary
class ConfinementSummary(AsyncRefresh, param.Parameterized):
    """Stress against confinement H/(N d) over all shipped chains (paper Figs. 18–19).

    The ensembles of every chain system (N >= 2) are computed when the view
    is first shown (:meth:`on_show`) and whenever size or seed change; the
    plot grows as they finish.
    """

    size = param.Selector(objects=list(data.ENSEMBLE_SIZES), default=2000,
                          label="trajectories per system")
    seed = param.Integer(0, bounds=(0, None), label="seed")

    def __init__(self, systems, **params):
        super().__init__(**params)
        self.chains = [(n, h) for n, h in systems if n >= 2]
        self.runner = EnsembleRunner()
        self.frame = None
        self.plot = pn.pane.HoloViews(None, linked_axes=False)
        self.count = pn.pane.Markdown("", width=320)
        self._shown = False
        self.param.watch(self._changed, ["size", "seed"])
        self._redraw()

    def on_show(self):
        """Called when the view's tab is selected: compute what is missing."""
        self._shown = True
        self.request()

    def _changed(self, *events):
        self._redraw()
        if self._shown:
            self.request()

    @batched
    def _redraw(self, *events):
        frame = data.confinement_frame(self.size, self.seed)
        keep = np.array([(n, h) in self.chains for n, h in zip(frame["N"], frame["H"])],
                        dtype=bool)
        self.frame = frame.loc[keep].reset_index(drop=True)
        self.plot.object = plots.confinement_plot(self.frame)
        self.count.object = (f"{len(self.frame)} of {len(self.chains)} systems computed "
                             f"({self.size} trajectories, seed {self.seed})")

    async def _refresh(self):
        keys = [(n, h, self.size, self.seed) for n, h in self.chains]
        for i in range(0, len(keys), 4):  # redraw as groups of systems finish
            await self.runner.run(keys[i:i + 4], wanted=self.still_wanted)
            if not self.still_wanted():
                return
            self._redraw()

    def panel(self):
        """Layout of the view."""
        controls = pn.Column(
            pn.widgets.Select.from_param(self.param.size, width=200),
            pn.widgets.IntInput.from_param(self.param.seed, width=200),
            self.count, self.runner.progress, self.runner.status,
            pn.pane.Markdown("Normalised by N ⟨S_sphere^H⟩, the mean stresslet of N free "
                             "spheres in the same slit (paper Eqs. 20–22).", width=320),
            download_button(lambda: self.frame, "confinement.csv"), width=340)
        return pn.Row(controls, self.plot)


# 5. table explorer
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
        self._h_changed()
        self.param.watch(self._h_changed, ["n", "h"])
        self.param.watch(self.update_angles, ["n", "h", "quantity", "x"])
        self.param.watch(self.update_functions, ["n", "h", "function", "log_gap"])
        self.update_angles()
        self.update_functions()

    def _h_changed(self, *events):
        if not self.valid():
            return
        self.param.x.bounds = (0.501, float(self.h) - 0.501)
        self.x = round(0.5 * float(self.h), 3)
        names = data.stored_functions(data.table(self.n, self.h))
        self.param.function.objects = names
        if self.function not in names:
            self.function = "s12" if "s12" in names else names[0]

    def angle_frame(self):
        """Frame of the (theta, phi) map."""
        return data.angle_frame(data.table(self.n, self.h), self.x, self.quantity)

    def function_frame(self):
        """Frame of the (x, c) map."""
        return data.function_frame(data.table(self.n, self.h), self.function)

    @batched
    def update_angles(self, *events):
        """Redraw the (theta, phi) map."""
        key = (self.n, self.h, self.quantity, self.x)
        if self.valid() and key != self._shown.get("angles"):
            self._shown["angles"] = key
            label = data.QUANTITIES[self.quantity][0]
            self.angles.object = plots.angle_map(
                self.angle_frame(), label,
                title=f"{data.system_label(self.n, self.h)}, x/d = {self.x:g}")

    @batched
    def update_functions(self, *events):
        """Redraw the (x, c) map."""
        key = (self.n, self.h, self.function, self.log_gap)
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
            pn.widgets.Select.from_param(self.param.function, width=200),
            pn.widgets.Checkbox.from_param(self.param.log_gap),
            download_button(self.function_frame, "functions.csv", "Download (x, c) CSV"),
            pn.pane.Markdown("Stored functions (chainslit.chain.orient): the body-frame responses to "
                             "the strains E_A (u1, u2, w3, s11, s12, s22) and E_B (u3, w1, w2, "
                             "s13, s23) at tilt cosine c = p_x; x ≤ H/2 and c ≥ 0 give the "
                             "rest by symmetry.", width=320), width=340)
        return pn.Row(left, pn.Column(self.angles, self.functions))


# 6. speed–accuracy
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
