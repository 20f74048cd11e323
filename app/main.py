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

THREADS = 4
"""Panel's callback threads (``pn.config.nthreads``): widget callbacks and the first view's
construction run off the server's event loop."""

INTRO = """\
## chainslit: rigid sphere chains in shear between two walls
Chains of N touching spheres of diameter d between walls at x = 0 and x = H; the upper
wall moves with γ̇H along the flow y, z is the vorticity axis. Units: lengths in d, time as
γ̇t, velocities in γ̇d, stresslets over S_INF = 5π/12 ηγ̇d³ (the free sphere);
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

    Session creation builds the first view only (its figures are plain Bokeh, about 0.3 s);
    every other view is built the first time its tab is shown.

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
    tabs = pn.Tabs(*zip(VIEWS, slots))

    def build(i):
        if makers[i] is None:
            return
        if views[i] is None:
            views[i] = view = makers[i]()
            ln = tol.link(control, view)
            slots[i].objects = [view.panel() if ln is None else pn.Column(ln.line, view.panel())]
        hook = getattr(views[i], "on_show", None)
        if hook is not None:
            hook()

    tabs.param.watch(lambda event: build(event.new), "active")
    build(tabs.active)      # the first view: about 0.3 s, the rest when their tabs are shown
    return pn.Column(header, control.panel(), tabs, sizing_mode="stretch_width")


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
    import panel as pn

    from chainslit.app import builds, data

    pn.config.nthreads = THREADS
    create_app(tolerance)  # warm every cache the first view uses (tables, orbit stepper)
    hosts = {f"{address}:{port}", f"localhost:{port}", f"127.0.0.1:{port}", *origins}

    def session():
        return create_app(tolerance)

    try:
        pn.serve(session, port=port, address=address, websocket_origin=sorted(hosts),
                 show=show, title="chainslit dashboard")
    finally:
        builds.stop_all()


if __name__.startswith("bokeh"):
    create_app().servable(title="chainslit dashboard")
