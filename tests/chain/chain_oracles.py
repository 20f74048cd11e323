"""Check values for the chain tests (imported as ``chain_oracles`` by tests in tests/chain).

Test-only helpers that used to live in the package: they compute what a test compares
against and nothing in the engine, CLI, app or scripts calls them.
"""
import numpy as np

from chainslit.chain import orient
from chainslit.chain import rigid_mobility as mb


def body_residual(n, h, x, c, model="slit-fts", **options):
    """Largest mirror-odd entry of M and S_F at p0 = (c, sqrt(1 - c^2), 0) (zero by symmetry).

    The mirror z -> -z of the plane (e_x, p0) decouples the even generalized components
    (chainslit.chain.rigid_mobility.EVEN) from the odd ones (ODD) in M, and the even stresslet
    components from the odd forces (and conversely) in S_F; this is the largest of the
    entries that the mirror forces to zero.
    """
    mob, sf = mb.mobility(n, h, x, mb.body_frame(c), model, **options)
    cross = mob[np.ix_(mb.EVEN, mb.ODD)]
    odd_s = [sf[i, k, g] for i, k in mb._SF_EVEN for g in mb.ODD]
    odd_s += [sf[i, k, g] for i, k in mb._SF_ODD for g in mb.EVEN]
    return float(max(np.abs(cross).max(), np.abs(odd_s).max()))


def body_residuals(n, h, x, c, model="slit-fts", **options):
    """Components that the mirror symmetry forces to zero in the 11-function solve: max |.|."""
    y, s = orient.body_solve(n, h, x, c, model, options)
    zero_a = [y[2, 0], y[3, 0], y[4, 0], s[0][0, 2], s[0][1, 2]]
    zero_b = [y[0, 1], y[1, 1], y[5, 1], s[1][0, 0], s[1][0, 1], s[1][1, 1], s[1][2, 2]]
    return float(np.max(np.abs(zero_a + zero_b)))
