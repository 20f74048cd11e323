"""The chainslit dashboard: Panel + HoloViews views over the shipped coefficient tables.

Layers (see "How the pieces fit" in the README):

* :mod:`chainslit.app.data` loads tables (``pn.cache``), replays orbits, runs and caches
  start-up ensembles per (N, H, size, seed), and builds the DataFrame behind
  every plot (the same frame is offered as CSV);
* :mod:`chainslit.app.plots` holds pure functions from those frames to HoloViews objects;
* :mod:`chainslit.app.components` holds one ``param`` class per view: orbit explorer,
  period distribution, stress decay, confinement summary, table explorer and
  speed–accuracy chart;
* :mod:`chainslit.app.tolerance` is the tolerance control shared by the views: the
  orbit explorer's rtol and the ensemble views' size are the cheapest
  measured ones meeting it (chainslit.measure.accuracy lookups), with a line saying why;
* :mod:`chainslit.app.main` composes them (``create_app``, ``.servable()`` for
  ``panel serve app/main.py``) and implements ``chainslit serve``.

Serve it with ``chainslit serve --port P --address A [--tolerance TOL]`` (default
127.0.0.1:5006, tolerance off) or ``make serve``; every resource comes from the
local server.
"""
