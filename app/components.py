"""Pieces shared by the dashboard's views.

* :func:`batched` runs a view method as one document update;
* :func:`download_button` offers a plotted frame as CSV;
* :class:`LivePanes` updates a grid of HoloViews figures in place (one toolbar);
* :class:`EnsembleRunner` computes start-up ensembles in a worker thread with a progress
  bar and a Cancel button, and stops when its session closes;
* :class:`AsyncRefresh` coalesces refresh requests;
* :class:`SystemView` is a view over one (N, H): any N = 1…8 and any H/d > 1, the table
  it uses named, and a missing table built on request (chainslit.app.builds).
"""
import asyncio
import contextlib
import functools
import io
import math
import threading

import holoviews as hv
import pandas as pd
import panel as pn
import param

from chainslit.app import builds, data

DEFAULT_SYSTEM = (2, 4.0)
"""System first shown by the views."""

POLL_MS = 500
"""How often a view looks at a running table build (ms)."""


_VIEW_LOCKS = threading.Lock()


def view_lock(view):
    """The re-entrant lock of one view (created on first use)."""
    with _VIEW_LOCKS:
        lock = view.__dict__.get("_view_lock")
        if lock is None:
            lock = view.__dict__["_view_lock"] = threading.RLock()
        return lock


def batched(method):
    """Run a view method as one document update (``pn.io.hold(freeze=True)``), one at a time
    per view: widget callbacks run on a thread pool, and two updates of one view running at
    once could leave the outputs of older inputs on screen."""
    @functools.wraps(method)
    def wrapper(self, *args, **kwargs):
        with view_lock(self), pn.io.hold(freeze=True):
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
                                   color="primary", width=220)


def on_close(callback):
    """Call ``callback()`` when the current session closes (no-op outside a server)."""
    if pn.state.curdoc is None:
        return
    with contextlib.suppress(AttributeError, RuntimeError):
        pn.state.on_session_destroyed(lambda context: callback())


def check_seed(value):
    """A seed as an int >= 0, or a ValueError naming the seed."""
    try:
        seed = int(str(value).strip())
    except ValueError:
        raise ValueError(f"seed must be an integer >= 0, got {value!r}") from None
    if seed < 0:
        raise ValueError(f"seed must be an integer >= 0, got {value!r}")
    return seed


class LivePanes:
    """A grid of HoloViews DynamicMaps fed by one Pipe, in one pane with one toolbar: new
    data updates the figures in place.

    Rebuilding Bokeh figures costs about a second per view; sending data to existing ones
    a tenth of that.  ``show(payload, makers, key)`` builds one DynamicMap per figure
    (``maker(payload)`` draws it; ``overlay`` is laid over each), laid out ``cols`` to a row,
    the first time and whenever ``key`` changes, else sends ``payload``.
    """

    def __init__(self, count, cols=3):
        self.count, self.cols = int(count), int(cols)
        self.pane = pn.pane.HoloViews(None, linked_axes=False)
        self.pipe = self.key = None

    def show(self, payload, makers, key=None, overlay=None):
        """Draw ``payload`` with one maker per figure (see the class docstring)."""
        if self.pipe is not None and key == self.key:
            self.pipe.send(payload)
            return
        self.key, self.pipe = key, hv.streams.Pipe(data=payload)
        maps = []
        for make in list(makers)[:self.count]:
            dmap = hv.DynamicMap(lambda data, make=make: make(data), streams=[self.pipe])
            maps.append(dmap if overlay is None else dmap * overlay)
        self.pane.object = hv.Layout(maps).cols(self.cols).opts(shared_axes=False,
                                                                merge_tools=True)


PROGRESS_POLL_S = 0.25
"""Seconds between looks at a running job's progress."""


HIDDEN = {"visibility": "hidden"}
SHOWN = {"visibility": "visible"}


def set_shown(widgets, shown):
    """Show or hide progress widgets by their CSS visibility, keeping their place: toggling
    a Panel component's ``visible`` changes the page's layout, and BokehJS then lays out the
    whole document again (every built tab: about 8 s on the 2-core test machine once most
    tabs were open, while a sweep of ensembles started); a style change does not."""
    for w in widgets:
        style = SHOWN if shown else HIDDEN
        if w.styles != style:
            w.styles = style


def show_progress(bar, line, value, text):
    """Set a progress bar's value and its status line, each only when it changed: every
    change is a document patch sent to the browser (a Markdown pane re-renders), and a
    status rewritten every poll cost the server about 10 % of a core per run."""
    if bar.value != value:
        bar.value = value
    if line.object != text:
        line.object = text


class EnsembleRunner:
    """Computes start-up ensembles in a worker thread, one after another, with progress.

    ``progress`` (a bar), ``cancel_button`` and ``status`` (a line) go in a layout;
    :meth:`run` must be awaited on the server's event loop.  ``seconds`` maps each
    ensemble computed by the last run to its wall time.  Cancel (the button, or the
    session closing) stops the running ensemble within one wave of batches.
    """

    def __init__(self):
        self.progress = pn.indicators.Progress(value=0, max=1000, width=220, bar_color="info",
                                               styles=HIDDEN)
        self.status = pn.pane.Markdown("", margin=(0, 10))
        self.cancel_button = pn.widgets.Button(label="Cancel", width=100, color="warning",
                                               styles=HIDDEN)
        self.cancel_event = threading.Event()
        self.cancel_button.on_click(lambda event: self.cancel_event.set())
        self.closed = False
        self.cancelled = False
        self.seconds = {}
        on_close(self.close)

    def close(self):
        """The session closed: stop the running ensemble and show nothing more."""
        self.closed = True
        self.cancel_event.set()

    def widgets(self):
        """Progress bar, Cancel button and status line."""
        return [pn.Row(self.progress, self.cancel_button), self.status]

    async def run(self, keys, wanted=None):
        """Make sure the ensembles of ``keys`` (n, h, size, seed) exist; return them by key.

        ``wanted()`` (optional) is asked before each new ensemble; when it returns False
        the rest is skipped (their entries are None).  After a cancel the rest is
        skipped too and ``cancelled`` is True.
        """
        from chainslit.dynamics.ensembles import Cancelled

        missing = [k for k in keys if data.cached_ensemble(*k) is None]
        loop = asyncio.get_running_loop()
        self.seconds, self.cancelled = {}, False
        self.cancel_event.clear()
        if missing:
            self.progress.value = 0
            set_shown((self.progress, self.cancel_button), True)
        try:
            for i, key in enumerate(missing):
                if (wanted is not None and not wanted()) or self.closed:
                    break
                counter = {"done": 0, "total": 1}

                def report(done, total, counter=counter):
                    counter.update(done=done, total=total)

                fut = loop.run_in_executor(None, functools.partial(
                    data.ensemble, *key, progress=report, cancel=self.cancel_event))
                label = (f"{data.system_label(key[0], key[1])}, {key[2]} trajectories, "
                         f"seed {key[3]}")
                while not fut.done():
                    share = min(1.0, counter["done"] / max(counter["total"], 1))
                    frac = (i + share) / len(missing)
                    if not self.closed:
                        show_progress(self.progress, self.status, int(1000 * frac),
                                      f"computing {label} ({i + 1} of {len(missing)}): "
                                      f"{100 * frac:.0f} %")
                    await asyncio.wait([fut], timeout=PROGRESS_POLL_S)
                try:
                    self.seconds[key] = fut.result()[1]
                except Cancelled:
                    self.cancelled = True
                    break
        finally:
            if not self.closed:
                set_shown((self.progress, self.cancel_button), False)
                if missing:
                    self.status.object = "cancelled" if self.cancelled else ""
        return {k: data.cached_ensemble(*k) for k in keys}


class AsyncRefresh:
    """Mixin: ``request()`` from any watcher runs ``async _refresh()`` once at a time.

    A request that arrives while a refresh runs makes it run again with the latest
    parameters when it ends.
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


def format_h(h):
    """H/d as the text of the H/d box: short (``%g``) unless that would change its value."""
    short = f"{float(h):g}"
    return short if float(short) == float(h) else repr(float(h))


class SystemView(param.Parameterized):
    """A view over one (N, H): N = 1…8, any H/d > 1 typed or picked, or no walls.

    ``h`` is the validated wall separation; :meth:`ready` says whether a table exists
    for (n, h).  When none exists the view shows what a coarse build costs and a
    **Build** button; the coarse table is used as soon as it is complete, and the
    default-resolution table is then built in the background and replaces it.
    Subclasses implement :meth:`table_changed` (redraw on the table now in use) and
    :meth:`mark_stale` (hide outputs that no longer match the inputs).
    """

    n = param.Selector(objects=list(range(1, data.MAX_N + 1)), default=2,
                       label="N (spheres in the chain)")
    h_text = param.String("4", label="H/d (wall separation)")
    no_walls = param.Boolean(False, label=f"no walls (H/d = {data.NO_WALLS_H:g})")
    h = param.Number(4.0, precedence=-1, doc="validated H/d (set from h_text / no_walls)")

    def __init__(self, systems, **params):
        super().__init__(**params)
        self.systems = list(systems)
        n0, h0 = DEFAULT_SYSTEM if DEFAULT_SYSTEM in self.systems or not self.systems else \
            self.systems[0]
        self.n, self.h, self.h_text = n0, float(h0), f"{h0:g}"
        self.system_error = ""
        self.table_note = pn.pane.Markdown("", width=330)
        self.build_button = pn.widgets.Button(label="Build coarse table", width=160,
                                              color="primary", visible=False)
        self.build_cancel = pn.widgets.Button(label="Cancel build", width=120, visible=False,
                                              color="warning")
        self.build_progress = pn.indicators.Progress(value=0, max=1000, width=300,
                                                     visible=False)
        self.build_button.on_click(self._build)
        self.build_cancel.on_click(self._cancel_build)
        self._h_input = pn.widgets.AutocompleteInput.from_param(
            self.param.h_text, options=self._h_options(n0), restrict=False, min_characters=0,
            case_sensitive=False, width=200)
        self._poll = None
        self._table_path = None
        self.param.watch(self._system_changed, ["n", "h_text", "no_walls"])

    def _h_options(self, n, text=None):
        """Completions of the H/d box: the H/d tabulated for N, else ``text`` (default: the
        H/d typed).  Never empty: Panel 1.9.4 empties an AutocompleteInput whose options
        become empty, and the box with it (N = 8 then blamed the user for an H/d of '')."""
        return [f"{h:g}" for m, h in self.systems if m == n] or \
            [self.h_text if text is None else text]

    def _h_for_n(self):
        """The H/d text to keep when N changes: the one typed if it is valid, else the
        tabulated H/d of the new N nearest to the last valid one, else that one itself
        (any H/d > 1 is allowed for every N)."""
        try:
            data.check_system(self.n, self.h_text)
            return self.h_text
        except ValueError:
            pass
        tabulated = [h for m, h in self.systems if m == self.n]
        if not tabulated:
            return format_h(self.h)
        return format_h(min(tabulated, key=lambda h: abs(math.log(h / float(self.h)))))

    @batched
    def _system_changed(self, *events):
        if not self.no_walls and any(e.name == "n" for e in events):
            text = self._h_for_n()
            if text != self.h_text:
                self._h_input.options = self._h_options(self.n, text)
                self.h_text = text          # runs this method again, with a valid H/d
                return
        self._h_input.options = self._h_options(self.n)
        try:
            text = f"{data.NO_WALLS_H:g}" if self.no_walls else self.h_text
            _, h = data.check_system(self.n, text)
        except ValueError as exc:
            self.system_error = str(exc)
            self.show_table_state()
            self.mark_stale(self.system_error)
            return
        was_invalid, self.system_error = bool(self.system_error), ""
        if h != self.h:
            self.h = h          # the views watch h
        elif was_invalid:       # back to the H/d of before the bad input: redraw what it hid
            self.show_table_state()
            self.table_changed()
        else:
            self.show_table_state()

    def drives(self):
        """The table drives this view's flow needs (a view with a ``flow`` choice: both for
        plane Poiseuille flow)."""
        return data.drives_of(getattr(self, "flow", None))

    def valid(self):
        """Whether the inputs name a system that has a table."""
        return not self.system_error and data.find_table(self.n, self.h,
                                                         self.drives()) is not None

    ready = valid

    def system_widgets(self):
        """N, H and no-walls inputs, the table line and the build controls."""
        return [pn.widgets.Select.from_param(self.param.n, width=200), self._h_input,
                pn.widgets.Checkbox.from_param(self.param.no_walls), self.table_note,
                pn.Row(self.build_button, self.build_cancel), self.build_progress]

    # ---------------------------------------------------------------- table state
    def show_table_state(self):
        """Update the table line and build controls; returns whether a table is ready."""
        build = None if self.system_error else builds.current(self.n, self.h)
        running = build is not None and build.state == "running"
        self.build_cancel.visible = self.build_progress.visible = running
        if running:
            self.build_progress.value = int(1000 * build.fraction())
            self._watch_build()
        if self.system_error:
            self.table_note.object = f"**{self.system_error}**"
            self.build_button.visible = False
            return False
        tab = data.find_table(self.n, self.h, self.drives())
        if tab is None:
            if running:
                self.table_note.object = f"No table yet: {build.describe()}."
                self.build_button.visible = False
            else:
                seconds = builds.known_estimate(self.n, self.h, "coarse",
                                                then=self._later(self.show_table_state))
                took = ("timing its calls for an estimate" if seconds is None else
                        f"about {seconds:.0f} s on this server")
                last = f" ({build.describe()})" if build is not None else ""
                what = ("holding the Poiseuille drive " if "poiseuille" in self.drives()
                        else "")
                self.table_note.object = (
                    f"**No table {what}for {data.system_label(self.n, self.h)}**{last}. "
                    f"Build a coarse slit-fts table of both drives ({took}), used as "
                    "soon as it is complete; the default-resolution table then follows in "
                    "the background.")
                self.build_button.visible = True
            return False
        self.build_button.visible = False
        if data.is_coarse_build(tab) and builds.current(self.n, self.h, "default") is None:
            build = builds.start(self.n, self.h, "default")      # refine in the background
            running = True
            self.build_cancel.visible = self.build_progress.visible = True
            self._watch_build()
        note = data.table_label(tab)
        if running:
            note += f"  \n*{build.describe()}; the views switch to it when it is done.*"
        self.table_note.object = note
        return True

    @staticmethod
    def _later(fn):
        """``fn`` to be run on this session's event loop when called from another thread
        (its document's next tick), or at once outside a server."""
        doc = pn.state.curdoc

        def call():
            if doc is not None and doc.session_context is not None:
                doc.add_next_tick_callback(fn)
            else:
                fn()

        return call

    def _build(self, *events):
        if self.system_error:
            return
        builds.start(self.n, self.h, "coarse")
        self.show_table_state()

    def _cancel_build(self, *events):
        build = builds.current(self.n, self.h)
        if build is not None:
            build.cancel()
        self.show_table_state()

    def _watch_build(self):
        if self._poll is None and pn.state.curdoc is not None:
            self._poll = pn.state.add_periodic_callback(self._tick, period=POLL_MS)

    def _tick(self):
        ready = self.show_table_state()
        build = builds.current(self.n, self.h) if not self.system_error else None
        if ready:
            tab = data.find_table(self.n, self.h, self.drives())
            if str(tab.path) != self._table_path:
                self._table_path = str(tab.path)
                self.table_changed()
        if (build is None or build.state != "running") and self._poll is not None:
            self._poll.stop()
            self._poll = None

    def current_table(self):
        """The table in use (None when there is none); remembers its path."""
        tab = None if self.system_error else data.find_table(self.n, self.h, self.drives())
        self._table_path = None if tab is None else str(tab.path)
        return tab

    def table_changed(self):
        """A (better) table became available for the current system: redraw."""

    def mark_stale(self, reason):
        """The inputs have no valid output: hide or mark what is shown."""
