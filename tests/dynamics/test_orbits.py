"""Orbit replay (chainslit.dynamics.stepper, .orbits): free-space truth, table vs direct, edge cases.

Truths used: Jeffery's closed form with the chain's own Bretherton constant
(free space), the direct engine (same orbit replayed without a table),
scipy's solve_ivp on the same table right-hand side, and the S3 time
reversal of docs/reduction.md.  Tables are built small, once per session.
"""
import math

import numpy as np
import pytest
from dynamics_oracles import jeffery_constant, jeffery_orientation

import chainslit
from chainslit.dynamics import stepper as integrate
from chainslit.dynamics.orbit_replay import (
    FreeChain,
    make_ctrl,
    python_point,
    replay,
    run_stepper,
    source_parts,
    start_state,
)
from chainslit.tables.kernel import OUT_SIZE

STATUSES = set(integrate.STOP_NAMES.values()) - {"buffer_full"}


def _finite(orbit):
    arrays = (orbit.t, orbit.r, orbit.p, orbit.theta, orbit.phi, orbit.U, orbit.Omega, orbit.S)
    return all(np.all(np.isfinite(a)) for a in arrays) and np.all(orbit.gap > 0)


@pytest.fixture(scope="session")
def tables(tmp_path_factory):
    """Small tables: N=2, H=4 (32x24, a few seconds) and N=3, H=2.5 (H < N, tiny grid)."""
    from chainslit.tables.build import build_table
    from chainslit.tables.table import find_table

    out = tmp_path_factory.mktemp("orbit-tables")
    for n, h, res in ((2, 4.0, "32x24"), (3, 2.5, "tiny")):
        build_table(n, h, resolution=res, out=out, scheduler="serial", check_samples=0,
                    progress=False, manifest=False)
    return {"dir": out, (2, 4.0): find_table(2, 4.0, path=out),
            (3, 2.5): find_table(3, 2.5, path=out)}


# --------------------------------------------------------------------------
# free space
# --------------------------------------------------------------------------
@pytest.fixture(scope="module")
def free3():
    return FreeChain(3)


def test_free_chain_is_the_engine_free_model(free3):
    """The analytic source reproduces chain_response(model='free') (Bretherton + stresslet fit)."""
    direct = chainslit.Direct(3, math.inf, model="free")
    rng = np.random.default_rng(3)
    assert free3.fit_residual < 1e-12
    for _ in range(4):
        p = rng.normal(size=3)
        p /= np.linalg.norm(p)
        x = rng.uniform(-2, 2)
        for a, b in zip(free3.response(x, p), direct.response(x, p), strict=True):
            np.testing.assert_allclose(a, b, atol=1e-12)


@pytest.mark.parametrize("n", [2, 5])
def test_free_space_orbit_is_jeffery(n):
    """10 periods equal Jeffery's closed form (own B_N) to 1e-8; T independent of theta_par;
    Jeffery's constant C conserved."""
    src = FreeChain(n)
    re = math.sqrt((1 + src.b) / (1 - src.b))
    period = 2 * math.pi * (re + 1 / re)
    found = []
    for theta in (5.0, 30.0, 60.0, 85.0, 90.0):
        o = replay(src, 0.7, start_state(theta, 90.0), 12 * period, periods=10, rtol=1e-11,
                   atol=1e-13)
        assert o.status == "periods" and o.t[-1] == pytest.approx(10 * period, rel=1e-9)
        pj = jeffery_orientation(src.b, o.p[0], o.t)
        assert np.abs(o.p - pj).max() < 1e-8
        tt = np.linspace(0, o.t[-1], 777)  # dense output between the steps
        assert np.abs(o.at(tt)["p"] - jeffery_orientation(src.b, o.p[0], tt)).max() < 1e-8
        np.testing.assert_allclose(o.r[:, 0], 0.7, atol=1e-14)
        np.testing.assert_allclose(o.r[:, 1], 0.7 * o.t, rtol=1e-12)
        if theta < 90:
            c = jeffery_constant(src.b, o.p)
            assert np.ptp(c) / c[0] < 1e-8
        found.append(o.period)
        assert o.period_from_half == pytest.approx(period, rel=1e-9)
        assert o.symmetry_error < 1e-8 and o.closure_error < 1e-8
    np.testing.assert_allclose(found, period, rtol=1e-9)


def test_compiled_and_interpreted_stepper_agree(free3):
    """dp45 compiled over the numba point function equals dp45.py_func over a Python callback."""
    ctrl = make_ctrl(40.0, 3, math.inf, rtol=1e-7, atol=1e-9)
    state = np.array([0.4, 0.0, 0.0, *start_state(70.0, 20.0)])
    parts = source_parts(free3)
    assert parts.compiled
    a = run_stepper(parts, ctrl, state, 0)
    b = run_stepper(parts._replace(point=python_point(free3), compiled=False), ctrl, state, 0)
    # identical arithmetic up to round-off; the error estimate (a small difference) turns
    # round-off into step-size jitter, so the trajectories agree far below the tolerance
    assert a["n_accept"] == b["n_accept"] and a["status"] == b["status"] == integrate.STOP_T_END
    np.testing.assert_allclose(a["yc"], b["yc"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(a["crossings"], b["crossings"], rtol=1e-10)


def test_buffer_growth_is_seamless(free3):
    """A run in 16-record chunks equals one in a single chunk (resume keeps state, h and signs)."""
    ctrl = make_ctrl(60.0, 3, math.inf, rtol=1e-9, atol=1e-11)
    state = np.array([0.0, 0.0, 0.0, *start_state(50.0, 90.0)])
    parts = source_parts(free3)
    a = run_stepper(parts, ctrl, state, 0, capacity=16)
    b = run_stepper(parts, ctrl, state, 0, capacity=100000)
    assert abs(len(a["t"]) - len(b["t"])) <= 2 and len(a["t"]) > 16
    np.testing.assert_allclose(a["yc"][-1], b["yc"][-1], rtol=0, atol=1e-8)
    np.testing.assert_allclose(a["crossings"], b["crossings"], rtol=1e-9)
    np.testing.assert_array_equal(a["directions"], b["directions"])


def test_direct_free_engine_period():
    """The direct engine (interpreted stepper, model 'free') gives the Jeffery period."""
    src = chainslit.Direct(2, math.inf, model="free")
    b = FreeChain(2).b
    re = math.sqrt((1 + b) / (1 - b))
    o = replay(src, 1.0, start_state(45.0), 100.0, periods=1, rtol=1e-7)
    assert o.status == "periods"
    assert o.period == pytest.approx(2 * math.pi * (re + 1 / re), rel=1e-6)
    assert o.eps_min == math.inf and np.all(o.gap == math.inf)  # h = inf: no walls


# --------------------------------------------------------------------------
# tables against the direct engine and scipy
# --------------------------------------------------------------------------
def _random_starts(rng, count, n, h):
    out = []
    for _ in range(count):
        theta = rng.uniform(10.0, 89.0)
        x = rng.uniform(0.5 + 0.05, h / 2)
        out.append((round(x, 4), round(theta, 3)))
    return out


@pytest.mark.parametrize("x, theta", [(2.0, 60.0), (1.0, 85.0),
                                      *_random_starts(np.random.default_rng(7), 1, 2, 4.0)])
def test_table_replay_matches_direct(tables, x, theta):
    """Paper Fig. 4 configurations (N=2, H=4, centred and near a wall) and a random one."""
    tab = tables[(2, 4.0)]
    o = replay(tab, x, start_state(theta), 500.0, periods=1)
    od = replay(chainslit.Direct(2, 4.0), x, start_state(theta), 500.0, periods=1, rtol=1e-7)
    assert o.status == od.status == "periods"
    assert abs(o.period / od.period - 1) < 1e-4
    assert abs(o.eps_min / od.eps_min - 1) < 1e-2
    assert o.symmetry_error < 1e-5 and o.closure_error < 1e-5
    assert abs(o.period_from_half / o.period - 1) < 1e-7


def test_table_replay_matches_scipy(tables):
    """Our DP5(4) over the table equals scipy's RK45 on the same right-hand side (benchmark)."""
    from chainslit.measure.bench import orbit_benchmark as benchmark

    res = benchmark(n=2, h=4.0, x=1.0, theta=75.0, table=tables[(2, 4.0)], direct=False, repeat=1)
    assert res["table_period"] == pytest.approx(res["scipy_period"], rel=1e-6)
    assert res["scipy_over_table"] > 1.0


def test_table_gap_rate_is_consistent(tables):
    """The kernel's d ln(eps)/dt equals (U_x - (n-1)/2 sgn(p_x) dp_x/dt)/eps from its U, Omega."""
    tab = tables[(2, 4.0)]
    rng = np.random.default_rng(11)
    out = np.empty(OUT_SIZE)
    for _ in range(20):
        p = rng.normal(size=3)
        p /= np.linalg.norm(p)
        x = 0.5 + 0.5 * abs(p[0]) + 10 ** rng.uniform(-4, 0)
        if rng.random() < 0.5:
            x, p = 4.0 - x, np.array([-p[0], -p[1], p[2]])
        tab.kernel.point(x, p[0], p[1], p[2], tab.kernel.coef, tab.kernel.geom, out)
        u, om = out[0:3], out[3:6]
        dpx = om[1] * p[2] - om[2] * p[1]
        upper = x > 2.0
        gap = (4.0 - x if upper else x) - 0.5 - 0.5 * abs(p[0])
        rate = ((-u[0] if upper else u[0]) - 0.5 * np.sign(p[0]) * dpx) / gap
        assert out[15] == pytest.approx(gap, rel=1e-9)
        assert out[16] == pytest.approx(rate, rel=1e-6, abs=1e-9)


def test_log_gap_resolves_small_gaps(tables):
    """A near-wall orbit (eps_min ~ 6e-5) gives the same eps_min with and without the log chart
    and converges under tolerance refinement."""
    tab = tables[(2, 4.0)]
    p0 = start_state(90.0)
    a = replay(tab, 0.52, p0, 500.0, periods=0.5)
    b = replay(tab, 0.52, p0, 500.0, periods=0.5, rtol=1e-11, atol=1e-13)
    c = replay(tab, 0.52, p0, 500.0, periods=0.5, log_gap=1e-7, gap_floor=1e-12)
    assert 1e-6 < a.eps_min < 1e-3
    assert abs(a.eps_min / b.eps_min - 1) < 1e-6
    assert abs(a.eps_min / c.eps_min - 1) < 1e-4
    assert abs(a.period_from_half / b.period_from_half - 1) < 1e-7


# --------------------------------------------------------------------------
# edge cases: defined status, no NaN, no hang
# --------------------------------------------------------------------------
def test_p_along_vorticity(tables):
    """Log-rolling: p stays on the vorticity axis to within the tolerance (the axis is
    neutrally stable, so tolerance-level noise may close tiny orbits around it)."""
    o = replay(tables[(2, 4.0)], 1.2, np.array([0.0, 0.0, 1.0]), 300.0, periods=1)
    assert o.status in {"t_end", "periods"} and _finite(o) and o.n_steps < 10000
    assert np.abs(o.p[:, :2]).max() < 1e-6
    f = replay(FreeChain(2), 0.0, np.array([0.0, 0.0, 1.0]), 300.0, periods=1)
    assert f.status == "t_end" and math.isnan(f.period) and len(f.crossings) == 0


@pytest.mark.parametrize("gap, c", [(1e-9, 0.0), (1e-6, 0.3), (1e-3, 0.9)])
def test_near_contact_starts(tables, gap, c):
    p = np.array([c, math.sqrt(1 - c * c), 0.0])
    x = 0.5 + 0.5 * c + gap
    o = replay(tables[(2, 4.0)], x, p, 200.0, periods=1)
    assert o.status in {"periods", "gap_floor"} and _finite(o)
    assert o.eps_min >= 1e-10 * (1 - 1e-9) and o.gap[0] == pytest.approx(gap, rel=1e-9)


def test_start_below_gap_floor_stops_at_once(tables):
    o = replay(tables[(2, 4.0)], 0.5 + 1e-11, start_state(90.0), 10.0)
    assert o.status == "gap_floor" and len(o.t) == 1 and o.eps_min == pytest.approx(1e-11, rel=1e-4)


@pytest.mark.parametrize("theta", [90.0, 85.0, 60.0])
def test_chain_longer_than_slit(tables, theta):
    """H < N (both ends near the walls): a defined status, finite arrays."""
    o = replay(tables[(3, 2.5)], 1.25, start_state(theta), 200.0, periods=1, max_steps=200000)
    assert o.status in {"periods", "gap_floor", "outside_table"} and _finite(o)
    assert o.status != "periods" or o.period > 0


class _Drift:
    """A source draining the gap of a flat chain exponentially: U = (-(x - 1/2), x, 0), Omega = 0.

    From x0 = 2 the gap is eps = 1.5 exp(-t) (exact), the lubrication-like
    approach the log-gap chart is made for; ``stop_below`` makes response
    raise ValueError (as a source does for an overlap) below that height.
    """

    n, h = 2, 4.0

    def __init__(self, stop_below=-math.inf):
        self.stop_below = stop_below

    def response(self, x, p):
        if x < self.stop_below:
            raise ValueError("x: below the source's domain")
        return np.array([0.5 - x, x, 0.0]), np.zeros(3), np.zeros((3, 3))


def test_gap_floor_event_on_an_exact_approach():
    """ln(gap) keeps the gap's relative accuracy to the floor; without it (x integrated down to
    5e-10) the absolute tolerance swamps gaps of 1e-9."""
    o = replay(_Drift(), 2.0, np.array([0.0, 1.0, 0.0]), 100.0)
    t_floor = math.log(1.5 / 1e-10)
    assert o.status == "gap_floor" and o.t[-1] == pytest.approx(t_floor, abs=1e-6)
    assert o.gap[-1] == pytest.approx(1e-10, rel=1e-9)
    assert o.eps_min == pytest.approx(1e-10, rel=1e-9)
    np.testing.assert_allclose(o.gap, 1.5 * np.exp(-o.t), rtol=1e-6)
    tt = np.linspace(10.0, t_floor, 50)
    np.testing.assert_allclose(o.at(tt)["gap"], 1.5 * np.exp(-tt), rtol=1e-6)
    assert np.all(o.chart[o.gap < 1e-3] == 1)
    plain = replay(_Drift(), 2.0, np.array([0.0, 1.0, 0.0]), 100.0, log_gap=5e-10)
    sel = (plain.gap < 2e-9) & (plain.gap > 5e-10)
    assert np.abs(plain.gap[sel] / (1.5 * np.exp(-plain.t[sel])) - 1).max() > 1e-3


def test_source_error_stops_with_overlap_status():
    o = replay(_Drift(stop_below=1.2), 2.0, np.array([0.0, 1.0, 0.0]), 10.0)
    assert o.status == "overlap" and _finite(o)
    assert o.t[-1] == pytest.approx(math.log(1.5 / 0.7), abs=1e-7)
    assert o.r[-1, 0] == pytest.approx(1.2, abs=1e-7) and o.r[-1, 0] >= 1.2


def test_outside_table_status(tables):
    tab = tables[(3, 2.5)]
    c = 0.5 * (tab.grid.c_end + 1.5 / 2)  # beyond c_end: both ends within eps_min of the walls
    p = np.array([c, math.sqrt(1 - c * c), 0.0])
    o = replay(tab, 1.25, p, 10.0)
    assert o.status == "outside_table" and len(o.t) == 1


def test_replay_validates_inputs(free3, tables):
    tab = tables[(2, 4.0)]
    p = start_state(60.0)
    with pytest.raises(ValueError, match="overlaps"):
        replay(tab, 0.4, p, 10.0)
    with pytest.raises(ValueError, match="p"):
        replay(tab, 2.0, 2 * p, 10.0)
    with pytest.raises(ValueError, match="t_end"):
        replay(tab, 2.0, p, -1.0)
    with pytest.raises(ValueError, match="gap_floor"):
        replay(tab, 2.0, p, 10.0, gap_floor=1e-2)
    with pytest.raises(ValueError, match="rtol"):
        replay(free3, 0.0, p, 10.0, rtol=0.0)
    with pytest.raises(ValueError, match="source"):
        replay(object(), 2.0, p, 10.0)


def test_cli_orbit(tables, tmp_path, capsys):
    from chainslit.cli import main as cli

    rc = cli.main(["orbit", "--n", "2", "--h", "4", "--x", "1.2", "--theta", "80",
                   "--table-dir", str(tables["dir"]), "--out", str(tmp_path)])
    text = capsys.readouterr().out
    assert rc == 0 and "period T" in text and "eps_min" in text
    assert (tmp_path / "orbit.csv").stat().st_size > 0 and (tmp_path / "orbit.png").is_file()
    rows = np.loadtxt(tmp_path / "orbit.csv", delimiter=",", skiprows=2)
    assert rows.shape[1] == 24 and np.all(np.isfinite(rows))


# --------------------------------------------------------------------------
# heavier checks
# --------------------------------------------------------------------------
@pytest.fixture(scope="module")
def table_n4_h6(tmp_path_factory):
    """The coarse N=4, H=6 table (about 15 s to build)."""
    from chainslit.tables.build import build_table
    from chainslit.tables.table import find_table

    out = tmp_path_factory.mktemp("fig7-table")
    build_table(4, 6.0, resolution="coarse", out=out, scheduler="serial", check_samples=0,
                progress=False, manifest=False)
    return find_table(4, 6.0, path=out)


@pytest.mark.slow
@pytest.mark.parametrize("theta", [80.0, 90.0, 41.3])
def test_paper_fig7_table_vs_direct(table_n4_h6, theta):
    """N=4, H=6, x_par=1.2 (paper Fig. 7; 41.3 deg: an arbitrary one): table vs direct replay."""
    tab = table_n4_h6
    o = replay(tab, 1.2, start_state(theta), 500.0, periods=1)
    od = replay(chainslit.Direct(4, 6.0), 1.2, start_state(theta), 500.0, periods=1, rtol=1e-6)
    assert abs(o.period / od.period - 1) < 1e-4
    assert abs(o.eps_min / od.eps_min - 1) < 1e-2


@pytest.mark.slow
def test_direct_chain_longer_than_slit_reaches_floor():
    """Direct engine, N=3, H=2.5 centred in the flow-gradient plane: ends at the gap floor."""
    o = replay(chainslit.Direct(3, 2.5), 1.25, start_state(90.0), 100.0, periods=1, rtol=1e-6)
    assert o.status == "gap_floor" and _finite(o)
