"""The shared-k-rule assembly of the two-wall FTS wall parts against the per-pair blocks.

chainslit.hydro.slitchain reorders greens.wall_block's sums (each sphere's factors once per
k, one product per pair, the angular sum as a fixed linear map and a rotation) and
integrates every pair on a k rule at least as fine as the pair's own.  Both rules are
converged to ~1e-12 relative (tests/hydro/test_greens.py), so the two must agree to that.
"""
import math
from itertools import pairwise

import numpy as np
import pytest

from chainslit.chain import geometry
from chainslit.hydro import greens, slitchain
from chainslit.hydro.fts import rpy_pair_block, self_block
from chainslit.hydro.grand_mobility import grand_mobility

QUAD_TOL = 1e-12  # the k rules' own accuracy, relative to the largest block entry


def _chain(n, h, gap, rng):
    """Centres of an N-chain at a random orientation, its lowest sphere at ``gap``."""
    p = rng.normal(size=3)
    p /= np.linalg.norm(p)
    offs = geometry.sphere_offsets(n)[:, None] * p[None, :]
    x = 0.5 + gap - offs[:, 0].min()
    if x + offs[:, 0].max() > h - 0.5:            # too tall for this gap: centre it
        x = 0.5 * h
    return offs + np.array([x, rng.uniform(-2, 2), rng.uniform(-2, 2)])


def _per_pair(centres, h, **kw):
    n = len(centres)
    out = np.zeros((n, n, 11, 11))
    for i in range(n):
        for j in range(n):
            r = centres[i] - centres[j]
            out[i, j] = greens.wall_block(centres[i, 0], centres[j, 0], r[1], r[2], h, **kw)[0]
    return out


@pytest.mark.parametrize("n, h, gap", [(1, 1.2, 0.05), (2, 4.0, 1e-3), (3, 100.0, 0.3),
                                       (5, 7.0, 0.02), (5, 5.05, 1e-4), (8, 20.0, 2.0)])
def test_matches_per_pair_blocks(n, h, gap):
    rng = np.random.default_rng(n * 1000 + int(h))
    centres = _chain(n, h, gap, rng)
    got = slitchain.slit_wall_blocks(centres, h)
    ref = _per_pair(centres, h)
    assert np.abs(got - ref).max() <= QUAD_TOL * np.abs(ref).max()


def test_scattered_spheres_and_refined_rule():
    """Spheres not on a line (every pair its own lateral angle) and quad_scale > 1."""
    rng = np.random.default_rng(7)
    h = 3.0
    centres = np.column_stack([rng.uniform(0.52, h - 0.52, 4), rng.uniform(-3, 3, 4),
                               rng.uniform(-3, 3, 4)])
    got = slitchain.slit_wall_blocks(centres, h, tol_scale=2.0)
    ref = _per_pair(centres, h, tol_scale=2.0)
    assert np.abs(got - ref).max() <= QUAD_TOL * np.abs(ref).max()


def test_union_rule_is_finer_than_each_pair_rule():
    """At every k below a pair's k_max, the shared panels are no wider than the pair asks."""
    s = np.array([1.02, 4.0, 9.0])
    rho = np.array([0.0, 2.5, 0.7])
    h = 12.0
    edges = slitchain._union_edges(s, rho, 0.5 / h, 1.0)
    assert edges[-1] == pytest.approx(slitchain.KMAX_DECAYS / s.min())
    for lo, hi in pairwise(edges):
        for sp, rp in zip(s, rho, strict=True):
            if lo >= slitchain.KMAX_DECAYS / sp:
                continue
            w = min(max(lo, 0.5 / h, slitchain.FLOOR / sp), slitchain.CAP / sp)
            if rp > 0:
                w = min(w, 2 * math.pi / rp)
            assert hi - lo <= w * (1 + 1e-12)


def test_batched_rpy_blocks_equal_single_evaluations():
    rng = np.random.default_rng(3)
    r = rng.normal(size=(6, 3)) * 3
    r[0] = [1.0, 0.0, 0.0]                                  # touching pair along the normal
    stack = rpy_pair_block(r)
    for i in range(len(r)):
        one = rpy_pair_block(r[i])
        assert stack.shape == (6, 11, 11)
        assert np.abs(stack[i] - one).max() <= 1e-15 * np.abs(one).max()   # rounding only


def test_grand_mobility_assembly():
    """grand_mobility("slit") = self + RPY pair blocks + per-pair wall blocks, and symmetric."""
    rng = np.random.default_rng(11)
    h = 6.0
    centres = _chain(4, h, 0.1, rng)
    m = grand_mobility(centres, h, "slit")
    ref = np.zeros_like(m)
    wall = _per_pair(centres, h)
    for i in range(4):
        for j in range(4):
            free = self_block() if i == j else rpy_pair_block(centres[i] - centres[j])
            ref[11 * i:11 * i + 11, 11 * j:11 * j + 11] = free + wall[i, j]
    assert np.abs(m - ref).max() <= QUAD_TOL * np.abs(ref).max()
    assert np.abs(m - m.T).max() <= 1e-15 * np.abs(m).max()


@pytest.mark.parametrize("x", [0.5 + 1e-6, 0.52, 0.9, 3.0, 40.0])
def test_lower_wall_self_block(x):
    """The factored single-wall self block against greens.wall_block (both exact rules)."""
    ref = greens.wall_block(x, x, 0.0, 0.0, math.inf, greens.MODE_LOWER)[0]
    got = slitchain.lower_wall_self_block(x)
    assert np.abs(got - ref).max() <= QUAD_TOL * np.abs(ref).max()
