"""The chainslit dashboard: Panel + HoloViews (and plain Bokeh) views over the tables.

Layers (see "How the pieces fit" in the README and docs/dashboard.md):

* :mod:`chainslit.app.data` finds the table of any (N, H), replays orbits, runs and caches
  start-up ensembles, and builds the DataFrame behind every plot (offered as CSV);
* :mod:`chainslit.app.builds` builds missing tables in niced child processes (coarse first,
  then the default resolution); :mod:`chainslit.app.workers` runs the served app's ensembles
  in niced worker processes;
* :mod:`chainslit.app.plots` holds pure functions from frames to HoloViews objects;
  :mod:`chainslit.app.orbitplots` the orbit explorer's plain-Bokeh figures;
* :mod:`chainslit.app.components` holds the pieces the views share (a view over one (N, H),
  the ensemble runner with its Cancel button, live panes); the views are in
  :mod:`chainslit.app.orbit`, :mod:`chainslit.app.ensembles`, :mod:`chainslit.app.explore`,
  :mod:`chainslit.app.calculator` and :mod:`chainslit.app.brownian`;
  :mod:`chainslit.app.guide` is the text of the Guide tab;
* :mod:`chainslit.app.tolerance` is the tolerance control shared by the views;
* :mod:`chainslit.app.main` composes them (``create_app``, ``.servable()`` for
  ``panel serve app/main.py``) and implements ``chainslit serve``.

Serve it with ``chainslit serve --port P --address A [--tolerance TOL]`` (default
127.0.0.1:5006, tolerance off) or ``make serve``; every resource comes from the local server.
"""
