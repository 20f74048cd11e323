"""chainslit engine: hydrodynamics of rigid sphere chains in shear between two walls.

Public API (../shared/design/conventions.md): S_INF, orientation, angles,
models, chain_response, Response, Direct,
Table, open_table, replay, Orbit, startup, Startup.
"""
from chainslit.chain.direct import Direct
from chainslit.chain.geometry import S_INF, angles, orientation
from chainslit.chain.registry import Response, chain_response, models
from chainslit.tables.table import Table, open_table

__all__ = ["S_INF", "angles", "orientation", "models", "chain_response", "Response", "Direct",
           "Table", "open_table", "replay", "Orbit", "startup", "Startup"]
__version__ = "0.1.0"


def __getattr__(name):
    """replay/Orbit and startup/Startup load on first use (the stepper compiles on import)."""
    if name in ("replay", "Orbit"):
        from chainslit.dynamics import orbits

        return getattr(orbits, name)
    if name in ("startup", "Startup"):
        from chainslit.dynamics import ensembles as rheology

        return getattr(rheology, name)
    raise AttributeError(f"module 'engine' has no attribute {name!r}")
