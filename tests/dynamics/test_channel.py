"""Ensembles in plane Poiseuille flow and the channel's flow-rate change.

- simple shear: the first moment <(x - h/2) S_xy> vanishes by the midplane symmetry;
- Poiseuille flow: chains near either wall resist the local shear, so the moment is negative
  and the flow rate at fixed pressure gradient drops;
- the flow's amplitude only rescales time: a Poiseuille flow of twice the wall rate, run for
  half the time, gives the same flow-rate change per unit density.
"""
import math

import numpy as np
import pytest

import chainslit
from chainslit import flows
from chainslit.dynamics.channel import flow_rate_change
from chainslit.dynamics.orbit_replay import FreeChain
from chainslit.tables.build import build_table
from chainslit.tables.table import Table


@pytest.fixture(scope="module")
def pois_table(tmp_path_factory):
    out = tmp_path_factory.mktemp("chan")
    rep = build_table(2, 3.0, "slit-fts", resolution="coarse", out=out, scheduler="serial",
                      check_samples=0, progress=False, drives=("shear", "poiseuille"))
    return Table(rep["path"])


def test_first_moment_vanishes_in_simple_shear():
    res = chainslit.startup(chainslit.open_table(3, 4.5), 1024, 30.0, seed=2, n_times=31)
    mean, se = res.mxy_long
    assert abs(mean) < 4 * se + 1e-4
    assert flow_rate_change(res)["scale"] == 1.0


def test_poiseuille_ensemble_slows_the_channel(pois_table):
    p1 = flows.PlanePoiseuille(wall_rate=1.0)
    a = chainslit.startup(pois_table, 768, 40.0, seed=1, n_times=41, flow=p1, t_limit=300.0)
    ra = flow_rate_change(a)
    assert ra["per_density_t0"][0] < -3 * ra["per_density_t0"][1]
    assert ra["per_density_long"][0] < -3 * ra["per_density_long"][1]
    assert a.info["flow"]["flow"] == "PlanePoiseuille"
    # twice the wall rate, half the time (and half the time limit per orbit): the same
    # dimensionless answer
    p2 = flows.PlanePoiseuille(wall_rate=2.0)
    b = chainslit.startup(pois_table, 768, 20.0, seed=1, n_times=41, flow=p2, t_limit=150.0)
    rb = flow_rate_change(b)
    assert b.kept == a.kept
    assert math.isclose(rb["per_density_long"][0], ra["per_density_long"][0], rel_tol=1e-4)
    assert math.isclose(rb["per_density_t0"][0], ra["per_density_t0"][0], rel_tol=1e-12)
    assert np.allclose(b.Mxy / 2.0, a.Mxy, rtol=1e-3, atol=1e-6)


def test_flow_rate_change_needs_walls():
    res = chainslit.startup(FreeChain(2), 16, 5.0, n_times=6)
    with pytest.raises(ValueError, match="result: a flow rate needs two walls"):
        flow_rate_change(res)


def test_brownian_in_poiseuille_flow(pois_table):
    """Pe = 0: the flow does not enter (the same run as in shear, to the bit); Pe = 10: the
    height distribution stays symmetric about the midplane (the flow is even), the chains
    drift downstream at about the profile's mean over their heights, and the total stress's
    first moment is negative (the flow rate drops)."""
    p = flows.PlanePoiseuille(wall_rate=1.0)
    a = chainslit.brownian(pois_table, 0.0, 128, 2.0, seed=3, flow=p)
    b = chainslit.brownian(pois_table, 0.0, 128, 2.0, seed=3)
    assert np.array_equal(a.height[1], b.height[1]) and np.array_equal(a.mean_x, b.mean_x)
    r = chainslit.brownian(pois_table, 10.0, 1024, 6.0, seed=4, flow=p)
    dens = r.height[1]
    assert np.allclose(dens, dens[::-1], atol=0.25 * dens.max())
    edges = r.height[0] * 3.0
    mid = 0.5 * (edges[1:] + edges[:-1])
    v_mean = np.sum(p.velocity(mid, 3.0)[:, 1] * dens) / np.sum(dens)
    k = len(r.t) // 2
    speed = (r.mean_y[-1] - r.mean_y[k]) / (r.t[-1] - r.t[k])
    assert 0.8 * v_mean < speed < 1.02 * v_mean
    ch = flow_rate_change(r)
    assert ch["per_density_long"][0] < -3 * ch["per_density_long"][1]
    assert r.info["flow"]["flow"] == "PlanePoiseuille"


def test_traction_moments():
    """The second moment of the traction: zero for one force-free sphere at force-torque-
    stresslet level (no force, no offset); the first moment is (x - h/2) S_xy of the engine;
    both are unchanged by the midplane reflection in Poiseuille flow (an even flow: xi^2 and
    f_y keep their signs; x - h/2 and S_xy both change sign); and for a chain in a narrow
    channel the second moment is not small (it is why the ensembles' value is labelled the
    first moment only)."""
    from chainslit.dynamics.channel import traction_moments

    p = flows.PlanePoiseuille(wall_rate=1.0)
    first, second = traction_moments(1, 3.0, 1.1, [0.3, 0.4, math.sqrt(0.75)], flow=p)
    r = chainslit.chain_response(1, 3.0, 1.1, [0.3, 0.4, math.sqrt(0.75)], flow=p)
    assert abs(second) < 1e-15 and math.isclose(first, (1.1 - 1.5) * r.S[0, 1], rel_tol=1e-12)
    q = np.array([0.5, 0.6, math.sqrt(1 - 0.61)])
    a = traction_moments(2, 3.0, 1.2, q, flow=p)
    b = traction_moments(2, 3.0, 1.8, q * [-1, 1, 1], flow=p)
    assert np.allclose(a, b, rtol=1e-10)
    assert abs(a[1]) > 0.05 * abs(a[0])


def test_brownian_orientation_against_height_is_the_local_smoluchowski_solution(tmp_path):
    """A free trimer in a wide channel (H = 15 d, Pe = 10 on the wall shear rate): more than a
    chain length from either wall, the steady orientation moments in each 1.5 d band equal the
    free Smoluchowski solution (Galerkin, converged) at the band's local Péclet number
    Pe |1 - 2x/H|, within 4 standard errors (from the scatter over 32 independent batches);
    p_x p_y changes sign across the centreline.  The same data against the wall's Péclet
    number everywhere (a wrong local rate) misses by many errors: the check can fail."""
    from chainslit.dynamics.channel import local_orientation, orientation_profile
    from chainslit.tables.mobility_tables import open_mobility

    n, h, pe = 3, 15.0, 10.0
    p = flows.PlanePoiseuille(wall_rate=1.0)
    tab = chainslit.open_table(n, h, model="free", build="coarse", path=tmp_path,
                               progress=False, flow=p)
    mob = open_mobility(n, h, model="free", build="coarse", path=tmp_path)
    r = chainslit.brownian(tab, pe, 2048, 150.0, seed=5, mobility=mob, flow=p, progress=False)
    prof = orientation_profile(r, merge=4)
    e = prof["edges"]
    inner = [k for k in range(len(prof["x"])) if e[k] >= n and e[k + 1] <= h - n]
    assert len(inner) == 6
    wrong = 0.0
    for k in inner:
        sub = e[k] + (np.arange(8) + 0.5) * (e[k + 1] - e[k]) / 8
        pred = local_orientation(n, h, pe, sub, p)
        for name in ("pxpx", "pxpy", "pypy"):
            mean, se = prof[name][0][k], prof[name][1][k]
            assert abs(mean - pred[name].mean()) < 4 * se, (name, prof["x"][k])
        flat = local_orientation(n, h, pe, [0.0], p)["pxpy"][0] * math.copysign(
            1.0, h / 2 - prof["x"][k])
        wrong = max(wrong, abs(prof["pxpy"][0][k] - flat) / prof["pxpy"][1][k])
    pxpy = prof["pxpy"][0]
    assert pxpy[inner[0]] > 0.05 and pxpy[inner[-1]] < -0.05
    assert wrong > 10


def test_orientation_profile_bad_merge(pois_table):
    from chainslit.dynamics.channel import orientation_profile

    r = chainslit.brownian(pois_table, 1.0, 64, 0.5, seed=1, progress=False)
    with pytest.raises(ValueError, match="merge must be a divisor of 40"):
        orientation_profile(r, merge=3)
    prof = orientation_profile(r, merge=8)
    assert len(prof["x"]) == 5 and prof["count"].sum() == r.batch_height.sum()
