"""Grand mobility and resistance of N spheres between walls (FTS level).

Assembly only; the physics lives in chainslit.hydro.fts (free-space RPY blocks),
chainslit.hydro.greens (exact wall part) and chainslit.hydro.walllub (sphere–wall near field).
Every matrix follows the chainslit.hydro.fts convention (11 dof per sphere).

Wall treatments
---------------
``"none"``          free space: M = M_RPY.
``"slit"``          M = M_RPY + W_slit, W_slit the exact two-wall wall part.
``"superposition"`` M = M_RPY + W_lower + W_upper, the single-wall (Blake-type)
                    wall parts of each wall added independently (the cheap
                    baseline; misses the Hele-Shaw far field, docs/walls.md).
"""
import functools
import math

import numpy as np

from chainslit.hydro import greens
from chainslit.hydro.fts import A_RADIUS, rpy_pair_block, self_block
from chainslit.hydro.slitchain import lower_wall_self_block, slit_wall_blocks

WALLS = ("none", "slit", "superposition")


def _superposed_wall(xi, xj, dy, dz, h, quad_scale):
    """Both single-wall parts added independently (h = inf: the lower wall only)."""
    low = greens.wall_block(xi, xj, dy, dz, math.inf, greens.MODE_LOWER,
                            tol_scale=quad_scale)[0]
    if not math.isfinite(h):
        return low
    return low + greens.wall_block_upper(xi, xj, dy, dz, h, tol_scale=quad_scale)[0]


def grand_mobility(centres, h, walls="slit", quad_scale=1.0, a=A_RADIUS):
    """Grand mobility (11n, 11n) of spheres at ``centres`` (n, 3), lengths in d.

    ``h`` is the wall separation (ignored for ``walls="none"``; math.inf with
    ``"superposition"`` keeps only the lower wall).  Wall parts are exact to the
    k-quadrature accuracy (~1e-12 relative); ``quad_scale`` > 1 refines it.
    Two walls: all pairs on one shared k rule (chainslit.hydro.slitchain); one sphere
    alone by its per-pair block (greens.wall_block), which is as cheap there.
    """
    if walls not in WALLS:
        raise ValueError(f"walls must be one of {WALLS}, got {walls!r}")
    centres = np.asarray(centres, dtype=float)
    n = len(centres)
    m = np.zeros((n, 11, n, 11))
    idx = np.arange(n)
    m[idx, :, idx, :] = self_block(a)
    if n > 1:
        pi, pj = np.triu_indices(n, 1)
        blk = rpy_pair_block(centres[pi] - centres[pj], a)
        m[pi, :, pj, :] = blk
        m[pj, :, pi, :] = np.swapaxes(blk, 1, 2)   # reciprocity, W(r, r') = W(r', r)^T
    if walls == "slit" and math.isfinite(h) and n == 1:     # no pairs to share factors
        x = centres[0, 0]
        m[0, :, 0, :] += greens.wall_block(x, x, 0.0, 0.0, h, greens.MODE_SLIT, a,
                                           quad_scale)[0]
    elif walls == "slit" and math.isfinite(h):
        m += slit_wall_blocks(centres, h, a, quad_scale).transpose(0, 2, 1, 3)
    elif walls == "superposition":
        for i in range(n):
            for j in range(i, n):
                r = centres[i] - centres[j]
                blk = _superposed_wall(centres[i, 0], centres[j, 0], r[1], r[2], h, quad_scale)
                m[i, :, j, :] += blk
                if j > i:
                    m[j, :, i, :] += blk.T
    return m.reshape(11 * n, 11 * n)


@functools.lru_cache(maxsize=4096)
def single_wall_fts_resistance(height, quad_scale=1.0, a=A_RADIUS):
    """FTS resistance (11, 11) of one sphere at ``height`` above one wall at x = 0.

    Inverse of (free self block + exact single-wall wall part): the far-field
    part of the sphere–wall resistance that pair-superposition lubrication
    subtracts before adding the exact near field (Durlofsky et al. 1987;
    Cichocki et al., J. Chem. Phys. 112:2548, 2000).
    """
    if quad_scale == 1.0:      # the exact Gauss–Laguerre rule, factored sums
        wall = lower_wall_self_block(height, a)
    else:
        wall = greens.wall_block(height, height, 0.0, 0.0, math.inf, greens.MODE_LOWER,
                                 tol_scale=quad_scale)[0]
    return np.linalg.inv(self_block(a) + wall)
