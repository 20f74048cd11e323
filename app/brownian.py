"""Dashboard view "Brownian chains": Brownian dynamics at a chosen Péclet number.

For the (N, H) that have a mobility table (chainslit.tables.mobility_tables), one run of
:func:`chainslit.brownian` from the equilibrium distribution: the transient ensemble means of
S_xy, S1 and S2 (hydrodynamic, Brownian and total, over S_INF) with one standard error, the
steady height and tilt distributions, and the steady values.  Served, runs go to a niced
worker process (chainslit.app.workers; called directly, to the calling process), report
progress, can be cancelled, and are cached once per process by (N, H, Pe, size, seed, flow).
The flow is the paper's shear or plane Poiseuille flow (Pe and time on its wall shear rate);
a Poiseuille run needs a table holding that drive, built (coarse, slit-fts, both drives, by
chainslit.app.builds) when the run starts and none exists.  In Poiseuille flow the summary adds
the channel's flow-rate change and the chains' mean axial velocity and dispersion.
Times in 1/gammadot (1/D_r0 at Pe = 0).
"""
import asyncio
import functools
import threading

import holoviews as hv
import pandas as pd
import panel as pn
import param

from chainslit.app import data, workers
from chainslit.app.components import HIDDEN, PROGRESS_POLL_S, check_seed, set_shown, show_progress

PE_CHOICES = (0.0, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0)
SIZES = (250, 1000, 2000)
T_CAP = 1000.0
"""Longest run (1/gammadot); the summary gives t_max and where the height distribution may
not have relaxed (chainslit.figures.brownian_figs.relaxation_times)."""
_RUNS = {}
_LOCK = threading.Lock()
PARTS = (("hydro", "hydrodynamic", "#1f77b4"), ("brownian", "Brownian", "#ff7f0e"),
         ("total", "total", "black"))


@functools.lru_cache(maxsize=8)
def brownian_systems(path=None):
    """(n, h) with both a coefficient table and a mobility table, sorted (read once per
    process: session creation stays light)."""
    from chainslit.tables.mobility_tables import mobility_dirs
    from chainslit.tables.store import MOBILITY_KIND, read_attrs

    shear = set(data.systems(path))
    out = set()
    for d in mobility_dirs(path):
        for p in sorted(d.glob("*.zarr")) if d.is_dir() else []:
            try:
                attrs = read_attrs(p, kind=MOBILITY_KIND)
            except (ValueError, FileNotFoundError):
                continue
            key = (int(attrs["n"]), float(attrs["h"]))
            if attrs.get("status") == "complete" and key in shear and \
                    attrs.get("model") != "free":
                out.add(key)
    return tuple(sorted(out))


def run(n, h, pe, size, seed, flow=data.FLOWS[0], progress=None, cancel=None):
    """The Brownian run of (n, h, pe, size, seed) in ``flow`` (a name of
    chainslit.app.data.FLOWS), computed once per process."""
    import chainslit
    from chainslit.dynamics.brownian_runs import default_t_max

    key = (n, h, pe, size, seed, flow)
    with _LOCK:
        if key in _RUNS:
            return _RUNS[key]
    t_max = default_t_max(n, h, pe, cap=T_CAP)
    tab = data.table(n, h, data.drives_of(flow))
    if workers.active():     # the served app: a niced worker process
        res = workers.call("chainslit.app.workers:brownian", str(tab.path), pe, size, t_max,
                           seed, data.flow_of(flow), progress=progress or (lambda d, t: None),
                           cancel=cancel)
    else:
        res = chainslit.brownian(tab, pe, size, t_max, seed=seed, progress=progress,
                                 cancel=cancel, flow=data.flow_of(flow))
    with _LOCK:
        _RUNS[key] = res
    return res


def transient_frame(res):
    """t and, per part and quantity, the mean and standard error (S_INF)."""
    cols = {"t": res.t}
    for part, _, _ in PARTS:
        for q in ("Sxy", "S1", "S2"):
            cols[f"{part}_{q}"] = res.mean[part][q]
            cols[f"{part}_{q}_se"] = res.se[part][q]
    return pd.DataFrame(cols)


def distribution_frame(res):
    """Bin centres and densities of the steady height (x/H) and tilt (p_x) histograms, and
    the mean p_x p_y in each height bin (NaN where no chain went)."""
    (he, hd), (ce, cd) = res.height, res.tilt
    return pd.DataFrame({"x_over_H": 0.5 * (he[1:] + he[:-1]), "height_density": hd,
                         "p_x": 0.5 * (ce[1:] + ce[:-1]), "tilt_density": cd,
                         "pxpy": res.orientation_profile[1]["pxpy"]})


def transient_plot(frame, quantity, time_label):
    label = {"Sxy": "⟨S_xy⟩/S∞", "S1": "⟨S1⟩/S∞", "S2": "⟨S2⟩/S∞"}[quantity]
    layers = []
    for part, name, colour in PARTS:
        col = f"{part}_{quantity}"
        layers.append(hv.Spread(frame, hv.Dimension("t", label=time_label),
                                [hv.Dimension(col, label=label), f"{col}_se"])
                      .opts(color=colour, alpha=0.25, line_alpha=0))
        layers.append(hv.Curve(frame, hv.Dimension("t", label=time_label),
                               hv.Dimension(col, label=label), label=name)
                      .opts(color=colour, line_width=1.2))
    return hv.Overlay(layers).opts(width=330, height=250, show_grid=True, show_legend=False,
                                   title=label)


def colour_key():
    """The line colours of the transient plots, as HTML (a key above them, so that no
    legend sits on the data)."""
    return "  ".join(f'<span style="color:{colour}">━━</span> {name}'
                     for _, name, colour in PARTS)


def transient_layout(frame, time_label):
    """⟨S_xy⟩, ⟨S1⟩, ⟨S2⟩ side by side, one toolbar."""
    return hv.Layout([transient_plot(frame, q, time_label) for q in ("Sxy", "S1", "S2")]) \
        .cols(3).opts(shared_axes=False)


def distribution_layout(dist):
    """The steady height and tilt distributions and the orientation against height side by
    side, one toolbar."""
    return hv.Layout([distribution_plot(dist, w) for w in ("height", "tilt", "orientation")]) \
        .cols(3).opts(shared_axes=False)


def distribution_plot(frame, which):
    size = {"width": 250, "height": 250}
    if which == "height":
        return hv.Histogram((frame["x_over_H"], frame["height_density"]),
                            kdims=[hv.Dimension("x/H", label="x/H")],
                            vdims=[hv.Dimension("density", label="probability density")]) \
            .opts(**size, title="steady height distribution", alpha=0.6)
    if which == "orientation":
        return hv.Curve((frame["x_over_H"], frame["pxpy"]),
                        kdims=[hv.Dimension("x/H", label="x/H")],
                        vdims=[hv.Dimension("pxpy", label="⟨p_x p_y⟩")]) \
            .opts(**size, title="⟨p_x p_y⟩ against height", show_grid=True,
                  color="black", line_width=1.2)
    return hv.Histogram((frame["p_x"], frame["tilt_density"]),
                        kdims=[hv.Dimension("p_x", label="p_x (tilt cosine)")],
                        vdims=[hv.Dimension("density", label="probability density")]) \
        .opts(**size, title="steady tilt distribution", alpha=0.6)


class BrownianView(param.Parameterized):
    """Brownian chains at a Péclet number: transient and steady stresses, distributions."""

    system = param.Selector(objects=[], label="N, H/d (with a mobility table)")
    pe = param.Selector(objects=list(PE_CHOICES), default=10.0, label="Pe = γ̇/D_r⁰")
    chains = param.Selector(objects=list(SIZES), default=1000, label="chains")
    # no bounds: a bounded Bokeh spinner turns a negative entry into the old seed unseen;
    # check_seed refuses it with a message instead
    seed = param.Integer(0, allow_None=True, label="seed (integer ≥ 0)")
    flow = param.Selector(objects=list(data.FLOWS), default=data.FLOWS[0],
                          label="ambient flow (Poiseuille: Pe and time on the wall rate)")

    def __init__(self, **params):
        super().__init__(**params)
        self.systems = []
        self.root = pn.Column(pn.pane.Markdown("Loading the systems with mobility tables…"))
        self.result = None
        self.cancel_event = threading.Event()
        self.progress = pn.indicators.Progress(value=0, max=1000, width=220, styles=HIDDEN)
        self.status = pn.pane.Markdown("Choose a system and Pe, then **Run**.", width=330)
        self.summary = pn.pane.Markdown("", width=330)
        self.run_button = pn.widgets.Button(label="Run", width=100)
        self.cancel_button = pn.widgets.Button(label="Cancel", width=100,
                                               disabled=True)
        self.run_button.on_click(lambda event: pn.state.execute(self._run))
        self.cancel_button.on_click(lambda event: self.cancel_event.set())
        self.panes = [pn.pane.HoloViews(None, linked_axes=False) for _ in range(2)]
        self.key = pn.pane.HTML("", margin=(0, 10))
        self.param.watch(self._stale, ["system", "pe", "chains", "seed", "flow"])

    def _seed_error(self):
        """The message refusing the seed, or "" when it is valid."""
        try:
            check_seed(self.seed)
        except ValueError as exc:
            return str(exc)
        return ""

    def _stale(self, *events):
        error = self._seed_error()
        previous = " (the plots show the previous run)" if self.result is not None else ""
        if error:
            self.status.object = f"**Not run: {error}**{previous}"
        elif self.result is not None:
            self.status.object = ("*The plots show the previous run; press **Run** for the "
                                  "new settings.*")
        else:
            self.status.object = "Choose a system and Pe, then **Run**."

    def frame(self):
        return None if self.result is None else transient_frame(self.result)

    async def _run(self):
        from chainslit.dynamics.ensembles import Cancelled

        if not self.systems:
            return
        error = self._seed_error()
        if error:
            self._stale()
            return
        n, h = self.system
        key = (n, h, float(self.pe), int(self.chains), check_seed(self.seed), self.flow)
        self.cancel_event.clear()
        counter = {"done": 0, "total": 1}

        def report(done, total):
            counter.update(done=done, total=total)

        self.run_button.disabled, self.cancel_button.disabled = True, False
        self.progress.value = 0
        set_shown((self.progress,), True)
        loop = asyncio.get_running_loop()
        try:
            if not await self._table_ready(n, h, self.flow):
                return
            fut = loop.run_in_executor(None, functools.partial(run, *key, progress=report,
                                                               cancel=self.cancel_event))
            started = loop.time()
            while not fut.done():
                frac = min(1.0, counter["done"] / max(counter["total"], 1))
                # chains finish in batches of 64 per core: the share moves once a batch is
                # done, the seconds always
                show_progress(self.progress, self.status, int(1000 * frac),
                              f"running N = {n}, H = {h:g}, Pe = {key[2]:g}: "
                              f"{100 * frac:.0f} % of the chains done, "
                              f"{loop.time() - started:.0f} s")
                await asyncio.wait([fut], timeout=PROGRESS_POLL_S)
            res = fut.result()
        except Cancelled:
            self.status.object = "cancelled (the plots show the previous run, if any)"
            return
        finally:
            set_shown((self.progress,), False)
            self.run_button.disabled, self.cancel_button.disabled = False, True
        self._show(key, res)

    async def _table_ready(self, n, h, flow):
        """Whether a table of (n, h) holding ``flow``'s drives exists; if none does, build
        the app's coarse two-drive table first (progress here; Cancel stops it)."""
        from chainslit.app import builds

        if data.find_table(n, h, data.drives_of(flow)) is not None:
            return True
        build = builds.start(n, h, "coarse")
        while build.state == "running":
            if self.cancel_event.is_set():
                build.cancel()
                break
            show_progress(self.progress, self.status, int(1000 * build.fraction()),
                          f"{build.describe()} (the Poiseuille drive; then the run starts)")
            await asyncio.sleep(PROGRESS_POLL_S)
        if data.find_table(n, h, data.drives_of(flow)) is not None:
            return True
        self.status.object = (f"**Not run**: {build.describe()}" if build.state != "done" else
                              f"**Not run**: no table holding the Poiseuille drive for "
                              f"{data.system_label(n, h)} after its build")
        return False

    @staticmethod
    def _channel_lines(res, flow):
        """In plane Poiseuille flow: flow-rate change, mean axial velocity and dispersion."""
        if flow == data.FLOWS[0]:
            return ""
        import math

        from chainslit.dynamics.channel import flow_rate_change

        ch = flow_rate_change(res)
        phi = res.info["n"] * math.pi / 6
        k = len(res.t) // 2
        span = float(res.t[-1] - res.t[k])
        speed = (res.mean_y[-1] - res.mean_y[k]) / span
        disp = (res.var_y[-1] - res.var_y[k]) / (2 * span)
        return (f"  \n**plane Poiseuille** (wall shear rate 1): **flow-rate change** (ΔQ/Q₀)/φ "
                f"= {ch['per_density_long'][0] / phi:.4f} ± {ch['per_density_long'][1] / phi:.4f}"
                f" (total stress; first moment of the traction only)  \n**mean axial "
                f"velocity** {speed:.4f} γ̇_w d, **axial dispersion** {disp:.4g} γ̇_w d² (slopes "
                f"over the second half of the run)")

    def _show(self, key, res):
        self.result = res
        unit = "D_r⁰t" if res.info["time_unit"] != "1/gammadot" else \
            "γ̇t" if key[5] == data.FLOWS[0] else "γ̇_w t"
        frame = transient_frame(res)
        dist = distribution_frame(res)
        with pn.io.hold():
            self.key.object = colour_key() + "  (bands: ± one standard error)"
            self.panes[0].object = transient_layout(frame, unit)
            self.panes[1].object = distribution_layout(dist)
            rows = "\n".join(f"| {q} | {res.steady[f'hydro.{q}'][0]:+.4f} | "
                             f"{res.steady[f'brownian.{q}'][0]:+.4f} | "
                             f"{res.steady[f'total.{q}'][0]:+.4f} ± "
                             f"{res.steady[f'total.{q}'][1]:.4f} |" for q in ("Sxy", "S1", "S2"))
            info = res.info
            from chainslit.dynamics.brownian_runs import relaxation_times

            t_max = float(res.t[-1])
            tau_t = relaxation_times(key[0], key[1], key[2])[1]
            note = (f"  \n*t_max = {t_max:.4g} < 5 × the time to diffuse across the slit "
                    f"({5 * tau_t:.4g}): the height distribution may not have relaxed.*"
                    if t_max < 5 * tau_t else "")
            self.summary.object = (
                f"**N = {key[0]}, H = {key[1]:g}, Pe = {key[2]:g}**, {key[3]} chains, seed "
                f"{key[4]}  \nsteady (t ≥ {info['t_steady']:.4g}), per chain over S∞:\n\n"
                f"| | hydro | Brownian | total |\n|---|---|---|---|\n{rows}\n\n"
                f"dt = {info['dt']:.3g}, {info['steps']} steps, "
                f"{info['steps_per_second'] / 1e6:.2f} M steps/s; rejected wall steps "
                f"{res.rejected}  \nmobility: {info['mobility']['model']} "
                f"{info['mobility']['options']}; "
                f"{data.table_label(data.table(*key[:2], data.drives_of(key[5])))}"
                + self._channel_lines(res, key[5]) + note)
            self.status.object = f"done in {info['seconds']:.1f} s"

    def load(self):
        """Find the systems and fill the tab (once: the first time it is shown, so that a
        session's creation does not read the mobility stores)."""
        if self.systems:
            return
        self.systems = list(brownian_systems())
        self.param.system.objects = {f"N = {n}, H = {h:g}": (n, h) for n, h in self.systems}
        if self.systems:
            self.system = (3, 4.5) if (3, 4.5) in self.systems else self.systems[0]
        self.root.objects = [self._layout()]

    def on_show(self):
        self.load()

    def panel(self):
        """The tab: a placeholder until :meth:`on_show` loads it."""
        return self.root

    def _download(self):
        import io

        def callback():
            frame = self.frame()
            buf = io.StringIO()
            (frame if frame is not None else pd.DataFrame()).to_csv(buf, index=False)
            buf.seek(0)
            return buf

        return pn.widgets.FileDownload(callback=callback, filename="brownian.csv",
                                       label="Download CSV", width=220)

    def _layout(self):
        if not self.systems:
            return pn.pane.Markdown("No mobility tables found: build one with `chainslit "
                                    "tabulate --mobility --n N --h H`.")
        controls = pn.Column(
            pn.widgets.Select.from_param(self.param.system, width=220),
            pn.widgets.Select.from_param(self.param.pe, width=220),
            pn.widgets.Select.from_param(self.param.chains, width=220),
            pn.widgets.IntInput.from_param(self.param.seed, width=220),
            pn.widgets.Select.from_param(self.param.flow, width=300),
            pn.Row(self.run_button, self.cancel_button), self.progress, self.status,
            self.summary, self._download(), width=350)
        guide = pn.pane.Markdown(
            "Brownian chains (beyond the paper): Pe = γ̇/D_r⁰ with D_r⁰ the free chain's "
            "rotational diffusivity; the chains start from equilibrium when the shear starts. "
            "Hydrodynamic stress: the chains' stresslet in the flow; Brownian: the mean "
            "stresslet of the thermal forces. Pe = 0: no shear, time in 1/D_r⁰. In plane "
            "Poiseuille flow Pe is γ̇_w/D_r⁰ on the wall shear rate γ̇_w (the chains near the "
            "centre barely feel the shear); a run there first builds a coarse table holding "
            "that drive when none exists.",
            width=760)
        return pn.Row(controls, pn.Column(guide, self.key, *self.panes))

