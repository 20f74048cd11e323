"""chainslit: hydrodynamics and rheology of rigid chains of touching spheres in shear flow
between two parallel walls (Bhattacharya, Blawzdziewicz & Wajnryb, J. Rheol. 51, 2007).

Public API (units and meanings: docs/contract.md): S_INF, orientation, angles, models,
chain_response, Response, Direct, Table, open_table, replay, Orbit, startup, Startup,
open_mobility, MobilityTable, brownian, Brownian (docs/brownian.md).

The package is layered, each layer importing only from those below it
(docs/architecture.md): ``hydro`` (Green's functions, FTS, lubrication, multipoles),
``chain`` (geometry, model registry, rigid-chain response), ``tables`` (grid, store,
build, kernel, check), ``dynamics`` (integrator, orbits, ensembles), this facade,
``measure`` (scenes, bench, speed-accuracy data, tolerance lookups), ``figures``
(the only matplotlib users), ``cli``; the dashboard ``chainslit.app`` sits beside figures.
"""
from importlib import metadata as _metadata

from chainslit.chain.direct import Direct
from chainslit.chain.geometry import S_INF, angles, orientation
from chainslit.chain.registry import Response, chain_response, models
from chainslit.tables.mobility import MobilityTable, open_mobility
from chainslit.tables.ondemand import open_table
from chainslit.tables.table import Table

__all__ = ["S_INF", "angles", "orientation", "models", "chain_response", "Response", "Direct",
           "Table", "open_table", "replay", "Orbit", "startup", "Startup", "open_mobility",
           "MobilityTable", "brownian", "Brownian"]
try:
    __version__ = _metadata.version("chainslit")
except _metadata.PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "unknown"


def __getattr__(name):
    """replay/Orbit, startup/Startup and brownian/Brownian load on first use (their compiled
    kernels load on import)."""
    if name in ("replay", "Orbit"):
        from chainslit.dynamics import orbits

        return getattr(orbits, name)
    if name in ("startup", "Startup"):
        from chainslit.dynamics import ensembles

        return getattr(ensembles, name)
    if name in ("brownian", "Brownian"):
        from chainslit.dynamics import brownian

        return getattr(brownian, name)
    raise AttributeError(f"module 'chainslit' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))
