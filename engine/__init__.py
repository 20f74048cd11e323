"""chainslit: hydrodynamics and rheology of rigid chains of touching spheres in shear flow
between two parallel walls (Bhattacharya, Blawzdziewicz & Wajnryb, J. Rheol. 51, 2007).

Public API (units and meanings: docs/contract.md): S_INF, orientation, angles, models,
chain_response, Response, Direct, Table, open_table, replay, Orbit, startup, Startup,
open_mobility, MobilityTable, brownian, Brownian (docs/brownian.md), and the ambient-flow
module ``flows``.

The package is layered, each layer importing only from those below it
(docs/architecture.md): ``flows`` (ambient flows, numpy only), ``hydro`` (Green's functions,
FTS, lubrication, multipoles), ``chain`` (geometry, model registry, rigid-chain response),
``tables`` (grid, store, build, kernel, check), ``dynamics`` (integrator, orbits, ensembles),
this facade, ``measure`` (scenes, bench, speed-accuracy data, tolerance lookups), ``figures``
(the only matplotlib users), ``cli``; the dashboard ``chainslit.app`` sits beside figures.

This facade is lazy (PEP 562): Python runs it before any ``chainslit.*`` module, so it imports
nothing at load time, and each public name (and ``__version__``) is imported on first access.
``import chainslit.hydro.fts`` therefore loads no chain, tables or dynamics module.
"""

__all__ = [
    "S_INF",
    "Brownian",
    "Direct",
    "MobilityTable",
    "Orbit",
    "Response",
    "Startup",
    "Table",
    "angles",
    "brownian",
    "chain_response",
    "flows",
    "models",
    "open_mobility",
    "open_table",
    "orientation",
    "replay",
    "startup",
]


def _home(name):
    """The module that defines the public ``name``, imported now (plain import statements, so
    tests/test_layers.py sees these edges)."""
    if name in ("S_INF", "angles", "orientation"):
        import chainslit.chain.geometry as home
    elif name in ("models", "chain_response", "Response"):
        import chainslit.chain.registry as home
    elif name == "Direct":
        import chainslit.chain.direct as home
    elif name == "Table":
        import chainslit.tables.table as home
    elif name == "open_table":
        import chainslit.tables.ondemand as home
    elif name in ("open_mobility", "MobilityTable"):
        import chainslit.tables.mobility_tables as home
    elif name in ("replay", "Orbit"):
        import chainslit.dynamics.orbit_replay as home
    elif name in ("startup", "Startup"):
        import chainslit.dynamics.ensembles as home
    elif name in ("brownian", "Brownian"):
        import chainslit.dynamics.brownian_runs as home
    else:
        raise AttributeError(f"module 'chainslit' has no attribute {name!r}")
    return home


def _version():
    from importlib import metadata

    try:
        return metadata.version("chainslit")
    except metadata.PackageNotFoundError:  # running from a source tree that is not installed
        return "unknown"


def __getattr__(name):
    """Import a public name on first access and keep it in the module's namespace."""
    if name == "__version__":
        value = _version()
    elif name == "flows":
        # a submodule: importing it binds chainslit.flows (``from chainslit import flows``
        # lands here too, so no ``from chainslit import ...`` in this module)
        import chainslit.flows as value
    else:
        value = getattr(_home(name), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__) | {"__version__"})
