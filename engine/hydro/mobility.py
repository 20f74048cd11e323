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

WALLS = ("none", "slit", "superposition")


def _wall_part(xi, xj, dy, dz, h, walls, quad_scale):
    if walls == "slit":
        return greens.wall_block(xi, xj, dy, dz, h, greens.MODE_SLIT,
                                 tol_scale=quad_scale)[0]
    if walls == "superposition":
        low = greens.wall_block(xi, xj, dy, dz, math.inf, greens.MODE_LOWER,
                                tol_scale=quad_scale)[0]
        if not math.isfinite(h):
            return low
        return low + greens.wall_block_upper(xi, xj, dy, dz, h, tol_scale=quad_scale)[0]
    raise ValueError(f"walls must be one of {WALLS}, got {walls!r}")


def grand_mobility(centres, h, walls="slit", quad_scale=1.0, a=A_RADIUS):
    """Grand mobility (11n, 11n) of spheres at ``centres`` (n, 3), lengths in d.

    ``h`` is the wall separation (ignored for ``walls="none"``; math.inf with
    ``"superposition"`` keeps only the lower wall).  Wall parts are exact to the
    k-quadrature accuracy (~1e-12 relative); ``quad_scale`` > 1 refines it.
    """
    centres = np.asarray(centres, dtype=float)
    n = len(centres)
    m = np.zeros((11 * n, 11 * n))
    use_walls = walls != "none" and not (walls == "slit" and not math.isfinite(h))
    if walls not in WALLS:
        raise ValueError(f"walls must be one of {WALLS}, got {walls!r}")
    for i in range(n):
        si = slice(11 * i, 11 * i + 11)
        m[si, si] = self_block(a)
        if use_walls:
            xi = centres[i, 0]
            m[si, si] += _wall_part(xi, xi, 0.0, 0.0, h, walls, quad_scale)
        for j in range(i + 1, n):
            sj = slice(11 * j, 11 * j + 11)
            r = centres[i] - centres[j]
            blk = rpy_pair_block(r, a)
            if use_walls:
                blk = blk + _wall_part(centres[i, 0], centres[j, 0], r[1], r[2],
                                       h, walls, quad_scale)
            m[si, sj] = blk
            m[sj, si] = blk.T  # reciprocity, W(r, r') = W(r', r)^T
    return m


@functools.lru_cache(maxsize=4096)
def single_wall_fts_resistance(height, quad_scale=1.0, a=A_RADIUS):
    """FTS resistance (11, 11) of one sphere at ``height`` above one wall at x = 0.

    Inverse of (free self block + exact single-wall wall part): the far-field
    part of the sphere–wall resistance that pair-superposition lubrication
    subtracts before adding the exact near field (Durlofsky et al. 1987;
    Cichocki et al., J. Chem. Phys. 112:2548, 2000).
    """
    mob = self_block(a) + greens.wall_block(height, height, 0.0, 0.0, math.inf,
                                            greens.MODE_LOWER, tol_scale=quad_scale)[0]
    return np.linalg.inv(mob)
