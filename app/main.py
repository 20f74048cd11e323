"""Composition root of the dashboard (``chainslit serve`` runs :func:`serve`).

``panel serve app/main.py`` serves :func:`create_app` (``.servable()`` below);
``chainslit serve --port P --address A [--tolerance TOL]`` does the same
through ``pn.serve``; TOL is the initial value of the tolerance control
shared by the views (:mod:`chainslit.app.tolerance`).
Panel, HoloViews and the engine are imported inside the functions, so that
``chainslit --help`` stays fast and works without the ``dashboard`` extra.
Every JavaScript and CSS resource is served by the Panel server itself: the
app needs no internet.
"""
DEFAULT_PORT = 5006
DEFAULT_ADDRESS = "127.0.0.1"

VIEWS = ("Orbit explorer", "Period distribution", "Stress decay", "Confinement summary",
         "Table explorer", "Speed–accuracy", "Calculator", "Brownian chains", "Guide")
"""Tab titles, in order."""

SESSION_LIFETIME_MS = 5000
"""A session whose browser is gone is discarded this long after (checked every second);
its running ensemble is then cancelled (chainslit.app.components.on_close)."""

INTRO = """\
## chainslit: rigid sphere chains in shear between two walls
Chains of N touching spheres of diameter d between walls at x = 0 and x = H; the upper
wall moves with γ̇H along the flow y, z is the vorticity axis. Units: lengths in d, time as
γ̇t, velocities in γ̇d, stresslets over S∞ = 5π/12 ηγ̇d³ (the free sphere);
S1 = S_yy − S_xx, S2 = S_xx − S_zz. Any N = 1–8 and H/d > 1: a missing table is built on
request. Tables that exist ({count}): {systems}. The **Guide** tab explains every view."""


def view_makers(systems):
    """One constructor per tab of :data:`VIEWS` (None for the guide, which is static text)."""
    from chainslit.app import brownian, calculator, ensembles, explore, orbit

    return [lambda: orbit.OrbitExplorer(systems), lambda: ensembles.PeriodDistribution(systems),
            lambda: ensembles.StressDecay(systems),
            lambda: ensembles.ConfinementSummary(systems),
            lambda: explore.TableExplorer(systems), explore.SpeedAccuracy,
            calculator.Calculator, brownian.BrownianView, None]


def create_app(tolerance=None):
    """Build one session's dashboard: a header, the tolerance control and one tab per view.

    Session creation only lays out the tabs: the first view is built right after the page
    has loaded (``pn.state.onload``; its figures are plain Bokeh, about 0.3 s), every other
    one the first time its tab is shown.  (Building a view while the session is created
    left later tab changes unsent with Panel 1.9.4.)

    Parameters
    ----------
    tolerance : float or str, optional
        Initial value of the tolerance control (default off; see chainslit.app.tolerance).

    Returns
    -------
    panel.Column
    """
    import panel as pn

    from chainslit.app import data, guide
    from chainslit.app import tolerance as tol

    pn.extension()
    systems = data.systems()
    names = "; ".join(f"N={n}: H/d " + ", ".join(f"{h:g}" for m, h in systems if m == n)
                      for n in sorted({m for m, _ in systems})) or "none yet"
    header = pn.pane.Markdown(INTRO.format(count=len(systems), systems=names),
                              sizing_mode="stretch_width")
    control = tol.ToleranceControl(tolerance)
    makers = view_makers(systems)
    # Not dynamic=True: with Panel 1.9.4, updating a Markdown pane of a hidden dynamic tab
    # re-patches the document's shared stylesheets to cdn.holoviz.org, which breaks the page
    # offline; a built tab keeps its content.
    slots = [pn.Column(pn.pane.Markdown(guide.GUIDE, width=900) if make is None else
                       pn.pane.Markdown("*loading this view…*")) for make in makers]
    views = [None] * len(makers)
    tabs = pn.Tabs(*zip(VIEWS, slots, strict=False))

    def build(i):
        if makers[i] is None:
            return
        if views[i] is None:
            views[i] = view = makers[i]()
            ln = tol.link(control, view)
            content = view.panel() if ln is None else pn.Column(ln.line, view.panel())
            # attached in a later tick: a layout change made inside the tab's own change
            # event does not reach the browser (Panel 1.9.4)
            slots[i].objects = [content]
        hook = getattr(views[i], "on_show", None)
        if hook is not None:
            hook()

    tabs.param.watch(lambda event: build(event.new), "active")
    pn.state.onload(lambda: build(tabs.active))
    return pn.Column(header, control.panel(), tabs, sizing_mode="stretch_width")


LAG_REPORT_S = 0.25
"""With CHAINSLIT_LOOP_LAG set, the server logs every stall of its event loop longer than
this (s): the time nobody's request could be answered (scripts/dashboard_load.py)."""


def watch_loop_lag(period=0.05):
    """Log (standard error) each time the event loop runs a timer more than
    :data:`LAG_REPORT_S` late: ``loop lag <s> s at <monotonic s>``."""
    import asyncio
    import time

    loop = asyncio.get_event_loop()

    def tick(expected):
        now = time.monotonic()
        if now - expected > LAG_REPORT_S:
            say(f"loop lag {now - expected:.2f} s at {now:.2f}")
        loop.call_later(period, tick, time.monotonic() + period)

    loop.call_later(period, tick, time.monotonic() + period)


def quiet_closed_sockets():
    """Drop the "Task exception was never retrieved" tracebacks of updates queued for a
    browser that has gone (WebSocketClosedError): its session is discarded a few seconds
    later (:data:`SESSION_LIFETIME_MS`) and its runs are cancelled; every other error is
    reported as before."""
    import asyncio

    from tornado.iostream import StreamClosedError
    from tornado.websocket import WebSocketClosedError

    loop = asyncio.get_event_loop()

    def handler(loop, context):
        if isinstance(context.get("exception"), (WebSocketClosedError, StreamClosedError)):
            return
        loop.default_exception_handler(context)

    loop.set_exception_handler(handler)


def say(text):
    """One line of the server's start-up report (standard error, unbuffered)."""
    import sys

    print(text, file=sys.stderr, flush=True)


def warm_first_view(tolerance=None):
    """Build the first view of a session once, outside any session, so that the first
    visitor does not wait for the orbit kernels to load and the first orbit to be drawn."""
    from chainslit.app import data

    systems = data.systems()
    create_app(tolerance)
    if systems:
        view_makers(systems)[0]().panel()


def serve(port=DEFAULT_PORT, address=DEFAULT_ADDRESS, origins=(), show=False, tolerance=None):
    """Serve :func:`create_app` until interrupted (``pn.serve``).

    Parameters
    ----------
    port : int, TCP port (0: any free one).
    address : str, address to listen on.
    origins : iterable of str, extra allowed websocket origins ``host[:port]``.
    show : bool, open a browser tab.
    tolerance : float, optional, initial value of the tolerance control (None: off).
    """
    import os
    import signal
    import sys
    import threading
    import time

    import panel as pn

    from chainslit.app import builds, data, workers

    pn.config.nthreads = None  # callbacks stay on the event loop, in order (docs/dashboard.md)
    started = time.perf_counter()
    say("chainslit serve: finding the tables ...")
    systems = data.systems()
    say(f"  {len(systems)} tables ({time.perf_counter() - started:.1f} s); loading the orbit "
        "kernels and drawing the first view once (the first start on a machine compiles "
        "them, about a minute; later starts read them from the cache) ...")
    warm_first_view(tolerance)
    threading.Thread(target=data.preload_tables, daemon=True).start()
    if systems:              # heavy work goes to niced worker processes, warmed meanwhile
        say(f"  ready ({time.perf_counter() - started:.1f} s); starting "
            f"{sum(workers.POOLS.values())} worker processes in the background (ensembles, "
            "Brownian runs, calculator calls) ...")
        workers.warm(data.table(*systems[0]).path)
    say("  opening every table in the background (the views over many systems use them)")
    say(f"  serving on http://{address}:{port}/ (Ctrl-C stops it)")
    quiet_closed_sockets()
    if os.environ.get("CHAINSLIT_LOOP_LAG"):
        watch_loop_lag()
    signal.signal(signal.SIGTERM, lambda signum, frame: sys.exit(0))  # run the finally below
    hosts = {f"{address}:{port}", f"localhost:{port}", f"127.0.0.1:{port}", *origins}

    def session():
        return create_app(tolerance)

    try:
        pn.serve(session, port=port, address=address, websocket_origin=sorted(hosts),
                 show=show, title="chainslit dashboard",
                 unused_session_lifetime_milliseconds=SESSION_LIFETIME_MS,
                 check_unused_sessions_milliseconds=1000)
    finally:
        builds.stop_all()
        workers.stop()


if __name__.startswith("bokeh"):
    create_app().servable(title="chainslit dashboard")
