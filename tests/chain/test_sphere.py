"""One sphere between walls: classical limits, the paper's Table I, bad input."""
import math

import numpy as np
import pytest

import chainslit
from chainslit.chain.registry import get_model, resolve_options, sphere_resistance
from chainslit.chain.sphere_results import TABLE1, mean_stresslet, sphere_state

A = 0.5
P = chainslit.orientation(math.pi / 2, math.pi / 2)
# Brenner (1961) exact normal drag / (6 pi eta a) at h/a (docs/lubrication.md)
BRENNER = {1.1: 11.459, 1.5: 3.2054, 2.0: 2.1255, 3.0: 1.5692}


def normal_resistance(h_over_a, h, model="slit-fts", **options):
    opts = resolve_options(model, options)
    res, squeeze = sphere_resistance(get_model(model), np.array([[A * h_over_a, 0, 0]]), h, opts)
    r = res + sum(k * np.outer(g, g) for k, g, _ in squeeze)
    return r[0, 0] / (6 * np.pi * A)


@pytest.mark.parametrize("h_over_a", sorted(BRENNER))
def test_brenner_normal_drag_one_wall(h_over_a):
    """Sphere near the lower wall of a very wide slit: Brenner within 1%."""
    assert normal_resistance(h_over_a, 2000.0) == pytest.approx(BRENNER[h_over_a], rel=1e-2)


@pytest.mark.parametrize("h_over_a", [2.0, 3.0])
def test_far_field_alone_matches_brenner_beyond_one_radius(h_over_a):
    """Without lubrication the exact FTS far field is within 1% of Brenner for gaps >= a."""
    val = normal_resistance(h_over_a, 2000.0, lubrication=False)
    assert val == pytest.approx(BRENNER[h_over_a], rel=1e-2)


def test_midplane_rotation_limits():
    """Omega(H/2) -> 1/2 for wide slits and falls toward 1/4 as H -> d (paper Sec. III A)."""
    assert sphere_state(200.0, 100.0)[1] == pytest.approx(0.5, abs=1e-5)
    vals = [sphere_state(h, h / 2)[1] for h in (3.0, 1.5, 1.1, 1.01, 1.001, 1 + 1e-5, 1 + 1e-8)]
    assert np.all(np.diff(vals) < 0)
    assert 0.25 < vals[-1] < 0.27


@pytest.mark.parametrize("h", [h for h in sorted(TABLE1) if h >= 1.2])
def test_table1_mean_stresslet(h):
    """<S_sphere^H>/S_INF within 2% of the paper's highest-L value for H >= 2.4, 10% below.

    slit-fts is an FTS (~L = 2) truncation with pair-superposition lubrication;
    the paper's own L = 2 column is 8.5% high at H = 1.2 and 1.2% at H = 2.4."""
    tol = 0.02 if h >= 2.4 else 0.10
    assert mean_stresslet(h) == pytest.approx(TABLE1[h][-1], rel=tol)


@pytest.mark.parametrize("h", [1.01, 1.05])
def test_table1_narrowest_slits_within_paper_l_spread(h):
    """For H -> d two lubrication layers interact and the paper's own columns scatter by
    ~10% with L (Table I); the FTS value lies inside that spread."""
    val = mean_stresslet(h)
    assert min(TABLE1[h]) < val < max(TABLE1[h])


@pytest.mark.parametrize("kwargs, match", [
    ({"h": 1.0}, r"^h must be > 1"),
    ({"h": 0.5}, r"^h must be > 1"),
    ({"x": 0.4}, r"overlaps the lower wall"),
    ({"x": 1.7}, r"overlaps the upper wall"),
    ({"n": 0}, r"^n must be"),
    ({"x": math.nan}, r"^x must be a finite number"),
    ({"x": math.inf}, r"^x must be a finite number"),
    ({"model": "nope"}, r"unknown model 'nope'"),
])
def test_bad_input_names_the_argument(kwargs, match):
    args = {"n": 1, "h": 2.0, "x": 1.0, "p": P, "model": "slit-fts"} | kwargs
    with pytest.raises(ValueError, match=match):
        chainslit.chain_response(**args)


def test_unknown_option_is_rejected():
    with pytest.raises(ValueError, match="option 'L' is not known"):
        chainslit.chain_response(1, 2.0, 1.0, P, model="slit-fts", L=3)
    with pytest.raises(ValueError, match="quad_scale must be"):
        chainslit.chain_response(1, 2.0, 1.0, P, quad_scale=0.5)


def test_smooth_and_finite_down_to_tiny_gaps():
    """Gaps 1e-10 .. midplane: finite answers, monotone S_xy toward the wall at H = 3."""
    gaps = np.geomspace(1e-10, 1.0, 21)
    vals = np.array([sphere_state(3.0, 0.5 + g) for g in gaps])
    assert np.all(np.isfinite(vals))
    assert np.all(np.diff(vals[:, 2]) < 0)  # stresslet falls away from the wall
    assert np.all(np.diff(vals[:, 1]) > 0)  # rotation recovers away from the wall
