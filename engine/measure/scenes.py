"""The benchmarked scenes and the reference they are measured against.

A scene is one configuration (label, n, h, x, p). The reference for an n-sphere
scene is ``slit-multipole`` at a high order L (:data:`REFERENCE_L`) with a 2x refined
k-quadrature; :func:`difference` is the error measure of every model row:
max(|dU'|, |dOmega|, |dS|/S_INF) in gammadot d, gammadot and S_INF units.
"""
import math
import time

import numpy as np

from chainslit import flows
from chainslit.chain.geometry import S_INF, orientation
from chainslit.chain.registry import chain_response, models

REFERENCE_MODEL = "slit-multipole"
REFERENCE_L = {1: 12, 2: 8, 5: 6, 8: 5}
"""Multipole order of the reference per chain length (cost grows ~ N^2 L^4)."""


def reference_options(n, order=None):
    """Options of the reference model for an n-sphere scene (order overrides L)."""
    return {"L": order or REFERENCE_L[n], "quad_scale": 2.0}


def settings(n):
    """(model, setting label, options) measured on an n-sphere scene."""
    out = [(name, "defaults", {}) for name in models() if name != REFERENCE_MODEL]
    out += [(REFERENCE_MODEL, f"L={L}", {"L": L}) for L in range(2, REFERENCE_L[n])]
    return out


def scenes(quick):
    """(label, n, h, x, p) of the benchmarked configurations."""
    p_tilt = orientation(math.radians(80), math.radians(60))
    out = [("sphere H=2.4 x=0.6", 1, 2.4, 0.6, orientation(0.0, 0.0)),
           ("sphere H=10 x=5", 1, 10.0, 5.0, orientation(0.0, 0.0)),
           ("N=2 H=4 centre", 2, 4.0, 2.0, p_tilt),
           ("N=5 H=7 centre", 5, 7.0, 3.5, p_tilt)]
    if not quick:
        out.append(("N=8 H=9 centre", 8, 9.0, 4.5, p_tilt))
    return out


def difference(r, ref, x):
    """max(|dU'|, |dOmega|, |dS|/S_INF) between two responses."""
    v = flows.DEFAULT.velocity(x, math.inf)
    du = np.abs((r.U - v) - (ref.U - v)).max()
    dw = np.abs(r.Omega - ref.Omega).max()
    ds = np.abs(r.S - ref.S).max() / S_INF
    return float(max(du, dw, ds))


def scene_error(n, h, x, p, model, ref, options=None):
    return difference(chain_response(n, h, x, p, model=model, **(options or {})), ref, x)


def timeit(fun, repeat=3, min_time=0.2):
    """Best seconds per call of ``fun`` over ``repeat`` loops of at least ``min_time`` s each."""
    fun()  # compile / warm caches
    best = math.inf
    for _ in range(repeat):
        count, t0 = 0, time.perf_counter()
        while True:
            fun()
            count += 1
            el = time.perf_counter() - t0
            if el > min_time:
                break
        best = min(best, el / count)
    return best
