"""Brownian dynamics of chains between walls against independent truth.

Equilibrium (Pe = 0: the uniform distribution over allowed centres and orientations),
free rotational diffusion (<p(t).p(0)> = exp(-2 D_r t)), a sphere's short-time normal
diffusion near a wall (Brenner), and free-space shear at finite Pe against the spherical-
harmonic Galerkin solution of the Smoluchowski equation (itself checked against its
small-Pe expansion and its convergence in the degree).
"""
import math
from itertools import pairwise

import numpy as np
import pytest
from dynamics_oracles import small_pe

import chainslit
from chainslit.dynamics import smoluchowski as sm
from chainslit.dynamics.brownian_runs import brownian
from chainslit.hydro.lubrication import xa_brenner
from chainslit.tables.mobility_tables import open_mobility


def expected_height(edges, n, h, m=2000):
    """Bin probabilities of x/h under rho_eq: at height x the allowed |p_x| <= (room)/half."""
    half = 0.5 * (n - 1)
    out = []
    for a, b in zip(edges[:-1] * h, edges[1:] * h, strict=True):
        x = a + (np.arange(m) + 0.5) * (b - a) / m
        room = np.minimum(x, h - x) - 0.5
        out.append(np.clip(room / half, 0, 1).mean() * (b - a))
    out = np.array(out)
    return out / out.sum()


def expected_tilt(edges, n, h, m=2000):
    """Bin probabilities of p_x under rho_eq: the allowed range of centres h - 1 - (n-1)|p_x|."""
    out = []
    for a, b in pairwise(edges):
        c = a + (np.arange(m) + 0.5) * (b - a) / m
        out.append(np.clip(h - 1 - (n - 1) * np.abs(c), 0, None).mean() * (b - a))
    out = np.array(out)
    return out / out.sum()


def z_scores(batch, expected):
    """(observed - expected)/standard error per bin, the error from the scatter of the
    independent batches; bins with no expected weight are dropped."""
    frac = batch / batch.sum(axis=1, keepdims=True)
    mean = frac.mean(axis=0)
    se = frac.std(axis=0, ddof=1) / math.sqrt(len(frac))
    keep = expected > 0
    return (mean[keep] - expected[keep]) / se[keep]


@pytest.fixture(scope="module")
def dimer_slit():
    return chainslit.open_table(2, 2.4)


def test_equilibrium_is_uniform_including_the_wall_bins(dimer_slit):
    """Pe = 0, N = 2 between walls 2.4 d apart: the height and tilt histograms stay the
    uniform rho_eq, bins next to the walls included; without the thermal drift they do not
    (the check can fail)."""
    r = brownian(dimer_slit, 0.0, 1024, 0.5, seed=4)
    for batch, edges, fn in ((r.batch_height, r.height[0], expected_height),
                             (r.batch_tilt, r.tilt[0], expected_tilt)):
        z = z_scores(batch, fn(edges, 2, 2.4))
        assert np.abs(z).max() < 4.5
        assert np.mean(z ** 2) < 2.0
        assert abs(z[0]) < 4.5 and abs(z[-1]) < 4.5           # the bins at the walls
    assert r.rejected < 1e-3 * r.info["steps"] * r.info["trajectories"]
    bad = brownian(dimer_slit, 0.0, 512, 0.5, seed=4, drift=False)
    exp = expected_height(bad.height[0], 2, 2.4)
    frac = bad.batch_height.sum(axis=0) / bad.batch_height.sum()
    keep = exp > 0
    ratio = frac[keep] / exp[keep]
    assert ratio[0] > 2 and ratio[-1] > 2       # chains pile up at the walls without it
    assert abs(z_scores(bad.batch_height, exp)).max() > 5


def test_free_rotational_diffusion():
    """<p(t).p(0)> = exp(-2 D_r t): Pe = 0, time in 1/D_r0 (so exp(-2t)), a free dimer in a
    wide slit (the walls only exclude)."""
    mob = open_mobility(2, 100.0, model="free")
    src = chainslit.open_table(2, 100.0)
    r = brownian(src, 0.0, 2000, 1.0, seed=2, mobility=mob, dt=2e-3)
    sel = (r.t > 0) & (r.t <= 1.0)
    pred = np.exp(-2 * r.t[sel])
    # standard error of a mean of p.p0 over 2000 chains is at most sqrt(1/3 / 2000) ~ 0.013
    assert np.abs(r.p_corr[sel] - pred).max() < 0.04
    assert np.abs(np.mean(r.p_corr[sel] - pred)) < 0.01


def test_sphere_normal_diffusion_near_a_wall_is_brenner():
    """Short-time normal MSD of a sphere at height 2a above a wall (the other 100 d away):
    slope 2 D_perp with D_perp = kT / (6 pi eta a X^A) (Brenner 1961), within the 3%
    statistical error of 4000 chains."""
    src = chainslit.open_table(1, 100.0)
    mob = open_mobility(1, 100.0)
    x0 = 1.0
    k = 4000
    init = (np.full(k, x0), np.tile([0.0, 0.0, 1.0], (k, 1)))
    r = brownian(src, 0.0, k, 0.01, seed=3, mobility=mob, initial=init, dt=1e-4, records=10)
    kt = r.info["kT"]
    d_perp = kt / (6 * math.pi * 0.5 * xa_brenner(1.0))
    t, msd = r.t[1:], r.msd_x[1:]
    slope = np.sum(msd * t) / np.sum(t * t)
    assert slope == pytest.approx(2 * d_perp, rel=0.06)


@pytest.fixture(scope="module")
def free_dimer(tmp_path_factory):
    """A free dimer's shear table (model "free", coarse, built here) and mobility table."""
    path = tmp_path_factory.mktemp("free-tables")
    tab = chainslit.open_table(2, 100.0, model="free", build="coarse", path=path, progress=False)
    return tab, open_mobility(2, 100.0, model="free"), sm.free_particle(2)


@pytest.mark.parametrize("pe,t_max", [(1.0, 8.0), (10.0, 40.0)])
def test_free_shear_agrees_with_smoluchowski(free_dimer, pe, t_max):
    """Steady <S_xy>, S1 (hydrodynamic, Brownian, total) and <p_x p_y> of Brownian dynamics
    against the converged Galerkin solution, within 4 standard errors."""
    tab, mob, particle = free_dimer
    gal = sm.solve(particle, pe, L=24)
    r = brownian(tab, pe, 1024, t_max, seed=5, mobility=mob)
    for key in ("hydro.Sxy", "brownian.Sxy", "total.Sxy", "total.S1", "pxpy", "pxpx"):
        mean, se = r.steady[key]
        assert abs(mean - gal.stresses[key]) < 4 * se + 1e-3 * abs(gal.stresses[key]), key


def test_galerkin_small_pe_limit_and_convergence():
    particle = sm.free_particle(3)
    small = small_pe(particle, 1e-3)
    gal = sm.solve(particle, 1e-3, L=8)
    assert gal.stresses["pxpy"] == pytest.approx(small["pxpy"], rel=1e-5)
    for key in ("hydro.Sxy", "brownian.Sxy", "total.Sxy"):
        assert gal.stresses[key] == pytest.approx(small[key], rel=1e-5)
    a, b = sm.solve(particle, 30.0, L=20), sm.solve(particle, 30.0, L=28)
    for key in ("total.Sxy", "total.S1", "total.S2", "pxpy"):
        assert a.stresses[key] == pytest.approx(b.stresses[key], rel=1e-5, abs=1e-7)


def test_results_do_not_depend_on_threads(dimer_slit):
    a = brownian(dimer_slit, 5.0, 130, 0.5, seed=8, threads=1)
    b = brownian(dimer_slit, 5.0, 130, 0.5, seed=8, threads=2)
    assert np.array_equal(a.mean["total"]["Sxy"], b.mean["total"]["Sxy"])
    assert a.steady == b.steady and a.rejected == b.rejected


@pytest.mark.parametrize("kwargs,match", [
    ({"pe": -1.0}, "pe"), ({"pe": math.nan}, "pe"), ({"dt": 0.0}, "dt"), ({"dt": -1e-3}, "dt"),
    ({"trajectories": 0}, "trajectories"), ({"t_max": 0.0}, "t_max"), ({"seed": -2}, "seed"),
    ({"t_steady": 5.0}, "t_steady")])
def test_bad_input_names_the_argument(dimer_slit, kwargs, match):
    args = {"pe": 1.0, "trajectories": 4, "t_max": 1.0} | kwargs
    with pytest.raises(ValueError, match=match):
        brownian(dimer_slit, **args)


def test_source_without_mobility_data_is_named(tmp_path):
    tab = chainslit.open_table(2, 2.5)
    with pytest.raises(ValueError, match="source: no mobility data"):
        brownian(tab, 1.0, 4, 1.0)
    with pytest.raises(ValueError, match="source must be a Table"):
        brownian(object(), 1.0, 4, 1.0)


def test_cli_and_figure_write_their_files(tmp_path, capsys):
    """``chainslit brownian`` writes the steady table, transients, distributions and a
    figure; the figure set ``brownian`` (tiny) writes PNG, SVG, CSV and caption with the
    free-space Galerkin curve."""
    from chainslit.cli import main as cli
    from chainslit.figures.paper import run_figure

    out = tmp_path / "run"
    assert cli.main(["brownian", "--n", "2", "--h", "3", "--pe", "0", "5", "--trajectories",
                     "64", "--t-max", "0.4", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "total     Sxy" in text
    for name in ("steady.csv", "brownian.csv", "distributions.csv", "brownian.json",
                 "brownian_run.png", "brownian_run.svg"):
        assert (out / name).stat().st_size > 0
    assert cli.main(["brownian", "--n", "2", "--h", "3", "--pe", "-1", "--out", str(out)]) == 2
    assert "pe must be >= 0" in capsys.readouterr().err
    fig = tmp_path / "fig"
    text = run_figure("brownian", str(fig), trajectories=64, tiny=True)
    assert "layout" not in text, text     # the print rules hold (chainslit.figures.layout)
    for ext in ("png", "svg", "csv", "md"):
        assert (fig / f"brownian_pe_sweep.{ext}").stat().st_size > 0
    assert "galerkin" in (fig / "brownian_pe_sweep.csv").read_text()
    assert (fig / "brownian_startup.png").stat().st_size > 0
