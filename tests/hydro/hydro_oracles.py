"""Check values for the hydrodynamics tests (imported as ``hydro_oracles`` by tests in tests/hydro).

Test-only helpers that used to live in the package: they compute what a test compares
against and nothing in the engine, CLI, app or scripts calls them.
"""
from chainslit.hydro.fts import A_RADIUS
from chainslit.hydro.pairlub import NEAR_FIELD, doublet_map, pair_resistance


def singular_parts(a=A_RADIUS):
    """(Pi^T R_pole Pi, Pi^T R_log Pi, R_pole, R_log): the singular parts of the touching pair.

    R_pole and R_log are the 1/xi and ln(1/xi) parts of chainslit.hydro.pairlub.NEAR_FIELD
    assembled by pair_resistance, Pi the doublet's rigid map (doublet_map).  The first two
    vanish (to rounding) when the singular coefficients are consistent: a rigid doublet has
    no squeeze flow.
    """
    pi = doublet_map(a)
    r_pole = pair_resistance({k: v[0] for k, v in NEAR_FIELD.items()}, a)
    r_log = pair_resistance({k: v[1] for k, v in NEAR_FIELD.items()}, a)
    return pi.T @ r_pole @ pi, pi.T @ r_log @ pi, r_pole, r_log
