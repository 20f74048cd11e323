"""Limits of chainslit.brownian: bounded memory, refusals up front, early progress, and results
that do not depend on threads, waves or the block layout (docs/brownian.md, "Limits")."""
import math
import tracemalloc

import numpy as np
import pytest

import chainslit
from chainslit.dynamics import brownian_kernel as bk
from chainslit.dynamics import brownian_runs as br
from chainslit.dynamics.ensembles import sample_equilibrium

# N = 3, H = 4.5, Pe = 10: dt = 0.01 over t_max = 0.2 is 20 steps (the fewest accepted)
FAST = {"pe": 10.0, "t_max": 0.2, "dt": 0.01, "seed": 1}


@pytest.fixture(scope="module")
def table():
    return chainslit.open_table(3, 4.5)


def same(a, b):
    """Bit-identical results (every array and number of two Brownian results)."""
    assert a.steady == b.steady
    for part in br.PARTS:
        for q in br.QUANTITIES:
            assert np.array_equal(a.mean[part][q], b.mean[part][q])
            assert np.array_equal(a.se[part][q], b.se[part][q])
    for name in ("p_corr", "msd_x", "msd_z", "mean_x", "batch_height", "batch_tilt"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert np.array_equal(a.height[1], b.height[1]) and np.array_equal(a.tilt[1], b.tilt[1])
    assert np.array_equal(a.orientation[2], b.orientation[2])
    assert (a.rejected, a.stuck, a.left) == (b.rejected, b.stuck, b.left)


def test_blocks_draw_what_sample_equilibrium_draws():
    """Block 0 is today's draw (so runs up to SAMPLE_LIMIT keep their recorded values)."""
    x, p, seeds = br.block_inputs(3, 4.5, 5, 0, 1000)
    x0, p0 = sample_equilibrium(3, 4.5, 1000, np.random.default_rng([5, 7]))
    assert np.array_equal(x, x0) and np.array_equal(p, p0)
    assert np.array_equal(seeds, np.random.default_rng([5, 11]).integers(0, 2**32 - 1, 1000))
    x1, _, s1 = br.block_inputs(3, 4.5, 5, 1, 1000)
    assert not np.array_equal(x1, x) and not np.array_equal(s1, seeds)


def test_results_do_not_depend_on_threads_waves_or_blocks(table, monkeypatch):
    """Threads 1 and 2, one batch per wave, and blocks that waves straddle: bit-identical."""
    monkeypatch.setattr(br, "SAMPLE_LIMIT", 3 * bk.BATCH)       # 4 blocks, the last partial
    k = 10 * bk.BATCH + 5
    a = chainslit.brownian(table, trajectories=k, threads=1, **FAST)
    b = chainslit.brownian(table, trajectories=k, threads=2, **FAST)
    monkeypatch.setattr(br, "WAVE_BATCHES", 1)
    c = chainslit.brownian(table, trajectories=k, threads=1, **FAST)
    same(a, b)
    same(a, c)
    assert a.batch_height.shape == (3, bk.NHIST)                # the bounded sample of rows
    assert a.height[1].sum() > 0 and a.info["batch_rows"] == 3


def test_memory_is_flat_in_the_number_of_chains(table, monkeypatch):
    """Beyond SAMPLE_LIMIT (made small here) 10x more chains take no more traced memory,
    and the estimate is flat too."""
    monkeypatch.setattr(br, "SAMPLE_LIMIT", 16 * bk.BATCH)
    peaks = []
    for k in (2_000, 20_000):
        tracemalloc.start()
        r = chainslit.brownian(table, trajectories=k, threads=1, **FAST)
        peaks.append(tracemalloc.get_traced_memory()[1])
        tracemalloc.stop()
        assert r.batch_height.shape == (16, bk.NHIST)
    assert peaks[1] < 1.3 * peaks[0] + 200_000, peaks
    est = [br.memory_estimate(k, 21, 2) for k in (2_000, 20_000, 10**8)]
    assert est[0] == est[1] == est[2]


def test_memory_estimate_covers_a_run_and_is_flat_beyond_the_limit():
    lo = br.memory_estimate(1000, 201, 2)
    at = br.memory_estimate(br.SAMPLE_LIMIT, 201, 2)
    assert lo < at == br.memory_estimate(10**9, 201, 2) < 64 * 2**20
    assert br.memory_estimate(1000, 201, 2, initial=True) > lo


def test_max_memory_refuses_naming_trajectories(table):
    with pytest.raises(ValueError, match=r"trajectories = 100000 .*estimated .*MiB, more than "
                                         r"max_memory = 1\.0 MiB"):
        chainslit.brownian(table, trajectories=100_000, max_memory=2**20, **FAST)
    with pytest.raises(ValueError, match="records"):     # huge records: the fixed part
        chainslit.brownian(table, 10.0, 64, 2000.0, dt=0.01, records=10**6, max_memory=2**27)
    with pytest.raises(ValueError, match="max_memory"):
        chainslit.brownian(table, trajectories=64, max_memory=-1, **FAST)
    r = chainslit.brownian(table, trajectories=64, max_memory=2**30, **FAST)
    assert 0 < r.info["memory_estimate"] <= r.info["max_memory"] == 2**30


def test_default_limit_is_half_the_available_memory(table):
    avail = br.available_memory()
    assert avail is None or avail > 0
    r = chainslit.brownian(table, trajectories=64, **FAST)
    assert r.info["max_memory"] == (None if avail is None else pytest.approx(0.5 * avail, rel=0.5))


@pytest.mark.parametrize("kwargs,match", [
    ({"dt": 5.0, "t_max": 200.0}, r"dt must be <= 0\.1"),           # 40 steps but dt too large
    ({"dt": 0.05, "t_max": 0.5}, r"dt must give at least 20 steps"),  # 10 steps
    ({"t_max": 1e300}, r"t_max must give at most"),
    ({"t_max": 1e7}, r"t_max must give at most"),                   # 1e9 steps
    ({"t_max": math.inf}, "t_max"),
])
def test_dt_and_t_max_refusals_name_the_argument(table, kwargs, match):
    args = FAST | {"trajectories": 4} | kwargs
    with pytest.raises(ValueError, match=match):
        chainslit.brownian(table, **args)


def test_default_dt_gives_enough_steps(table):
    r = chainslit.brownian(table, 10.0, 4, 0.05, seed=1)
    assert r.info["steps"] >= br.MIN_STEPS
    assert r.info["dt"] <= r.info["dt_limit"] == br.dt_limit(3, 4.5, 10.0)


def test_bad_arguments_are_refused_before_the_progress_bar(table, capsys):
    with pytest.raises(ValueError, match="dt"):
        chainslit.brownian(table, 10.0, 4, 200.0, dt=5.0, progress=True)
    assert "brownian" not in capsys.readouterr().err


def test_progress_moves_after_the_first_batch_per_thread(table):
    calls = []
    chainslit.brownian(table, trajectories=10 * bk.BATCH, threads=1,
                       progress=lambda done, total: calls.append((done, total)), **FAST)
    assert calls[0] == (bk.BATCH, 10 * bk.BATCH)
    assert calls[-1] == (10 * bk.BATCH, 10 * bk.BATCH)
    assert [d for d, _ in calls] == sorted(d for d, _ in calls)


def test_cli_checks_every_argument_before_a_bar(tmp_path, capsys):
    from chainslit.cli import main as cli

    out = tmp_path / "run"
    assert cli.main(["brownian", "--n", "3", "--h", "4.5", "--pe", "10", "--dt", "5",
                     "--t-max", "200", "--trajectories", "64", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "dt must be <=" in err and "Brownian Pe" not in err
    assert cli.main(["brownian", "--n", "3", "--h", "4.5", "--pe", "10", "-1", "--out",
                     str(out)]) == 2
    err = capsys.readouterr().err
    assert "pe must be >= 0" in err and "Brownian Pe" not in err
    assert not out.exists()
    assert cli.main(["brownian", "--n", "3", "--h", "4.5", "--pe", "10", "--trajectories",
                     "100000", "--max-memory", "1e6", "--out", str(out)]) == 2
    assert "trajectories = 100000" in capsys.readouterr().err
