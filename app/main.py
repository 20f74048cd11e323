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
         "Table explorer", "Speed–accuracy", "Brownian chains")
"""Tab titles, in order."""

INTRO = """\
## chainslit: rigid sphere chains in shear between two walls
Chains of N touching spheres of diameter d between walls at x = 0 and x = H; the upper
wall moves with γ̇H along the flow y, z is the vorticity axis. Units: lengths in d, time as
γ̇t, velocities in γ̇d, stresslets over S_INF = 5π/12 ηγ̇d³ (the free sphere);
S1 = S_yy − S_xx, S2 = S_xx − S_zz. Shipped tables ({count}): {systems}."""


def create_app(tolerance=None):
    """Build one session's dashboard: a header, the tolerance control and one tab per view.

    Parameters
    ----------
    tolerance : float or str, optional
        Initial value of the tolerance control (default off; see chainslit.app.tolerance).

    Returns
    -------
    panel.Column
    """
    import panel as pn

    from chainslit.app import brownian, components, data
    from chainslit.app import tolerance as tol

    pn.extension()
    systems = data.systems()
    if not systems:
        return pn.Column(pn.pane.Markdown("## chainslit\nNo complete tables in tables/ yet: "
                                          "build them with `chainslit tabulate` "
                                          "(see tables/README.md)."))
    names = "; ".join(f"N={n}: H/d " + ", ".join(f"{h:g}" for m, h in systems if m == n)
                      for n in sorted({m for m, _ in systems}))
    header = pn.pane.Markdown(INTRO.format(count=len(systems), systems=names),
                              sizing_mode="stretch_width")
    views = (components.OrbitExplorer(systems), components.PeriodDistribution(systems),
             components.StressDecay(systems), components.ConfinementSummary(systems),
             components.TableExplorer(systems), components.SpeedAccuracy(),
             brownian.BrownianView())
    control = tol.ToleranceControl(tolerance)
    links = [tol.link(control, view) for view in views]
    # Not dynamic=True: with Panel 1.9.4, updating a Markdown pane of a hidden dynamic tab
    # (e.g. an ensemble's progress text) re-patches the document's shared stylesheets to
    # cdn.holoviz.org, which breaks the page offline; rendering every tab keeps them local.
    tabs = pn.Tabs(*[(title, view.panel() if ln is None else pn.Column(ln.line, view.panel()))
                     for title, view, ln in zip(VIEWS, views, links)])

    def shown(event):
        hook = getattr(views[event.new], "on_show", None)
        if hook is not None:
            hook()

    tabs.param.watch(shown, "active")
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

    from chainslit.app import data

    systems = data.systems()
    if systems:  # open the first table and load the compiled orbit stepper once
        from chainslit.dynamics.orbits import replay

        replay(data.table(*systems[0]), 0.5 * systems[0][1], (0.0, 1.0, 0.0), 1.0)
    hosts = {f"{address}:{port}", f"localhost:{port}", f"127.0.0.1:{port}", *origins}

    def session():
        return create_app(tolerance)

    pn.serve(session, port=port, address=address, websocket_origin=sorted(hosts),
             show=show, title="chainslit dashboard")


if __name__.startswith("bokeh"):
    create_app().servable(title="chainslit dashboard")
