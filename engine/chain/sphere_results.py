"""One sphere in shear between two walls: the paper's Sec. III scene.

By symmetry a sphere does not migrate (U_x = 0), translates along the flow
(U = U e_y), rotates about the vorticity axis (Omega = Omega e_z), and only
S_xy = S_sphere^H is non-zero (paper Sec. III B).  Units: d = gammadot = eta = 1.
"""
import math

import numpy as np

from chainslit import flows
from chainslit.chain.geometry import S_INF, orientation
from chainslit.chain.registry import chain_response

# The paper's Table I: <S_sphere^H>/S_INF by multipole order L (columns 2..10).
TABLE1_L = (2, 3, 4, 5, 6, 8, 10)
TABLE1 = {
    1.01: (7.224, 6.556, 6.996, 6.602, 6.887, 6.828, 6.785),
    1.05: (4.595, 4.060, 4.362, 4.115, 4.265, 4.221, 4.200),
    1.2: (2.717, 2.456, 2.543, 2.492, 2.510, 2.505, 2.504),
    1.6: (1.718, 1.657, 1.661, 1.658, 1.659),
    2.4: (1.322, 1.308, 1.306),
    3.5: (1.182, 1.175, 1.174),
    7.0: (1.076, 1.074, 1.073),
    10.0: (1.051, 1.049),
}

_P_FLOW = orientation(math.pi / 2, math.pi / 2)  # any p: a sphere is isotropic


def sphere_state(h, x, model="slit-fts", **options):
    """(U'_y, Omega_z, S_xy/S_INF) of a free sphere at height x in a slit of width h."""
    r = chain_response(1, h, x, _P_FLOW, model=model, **options)
    return r.U[1] - flows.DEFAULT.velocity(x, h)[1], r.Omega[2], r.S[0, 1] / S_INF


def gap_quadrature(h, panels=6, order=8, gap_min=1e-10):
    """Nodes/weights for int_0^{(h-1)/2} f(gap) d gap, graded toward the wall.

    Gauss–Legendre in u = ln(gap) on ``panels`` equal panels between ln gap_min
    and ln((h-1)/2); the piece below gap_min is < gap_min * max|f|.
    """
    g_hi = 0.5 * (h - 1.0)
    edges = np.linspace(math.log(gap_min), math.log(g_hi), panels + 1)
    gx, gw = np.polynomial.legendre.leggauss(order)
    lo, hi = edges[:-1, None], edges[1:, None]
    u = (0.5 * (hi - lo) * gx + 0.5 * (hi + lo)).ravel()
    w = (0.5 * (hi - lo) * gw).ravel()
    g = np.exp(u)
    return g, w * g


def mean_stresslet(h, model="slit-fts", panels=6, order=8, **options):
    """<S_sphere^H>/S_INF for centres uniform across the channel (paper Fig. 3, Table I).

    Uses the symmetry S(x) = S(h - x) (S4 of docs/reduction.md): average over the lower half.
    """
    g, w = gap_quadrature(h, panels, order)
    vals = np.array([sphere_state(h, 0.5 + gi, model, **options)[2] for gi in g])
    return float(np.sum(w * vals) / (0.5 * (h - 1.0)))
