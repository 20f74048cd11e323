"""Inputs at the edges of the public API (docs/contract.md, section 6): a wall separation
beyond H_MAX, start-up times beyond T_MAX, a path that is not a path, answers extrapolated
below a table's eps_min, and workers < 1."""
import math

import numpy as np
import pytest

import chainslit
from chainslit.chain import geometry
from chainslit.dynamics import ensembles
from chainslit.dynamics.orbit_replay import FreeChain
from chainslit.tables import build as tablebuild
from chainslit.tables import store as tablestore
from chainslit.tables.executors import check_workers, executor
from chainslit.tables.table import find_table

P = [0.0, 1.0, 0.0]


@pytest.mark.parametrize("h", [1e8 * (1 + 1e-15), 1e12, 1e17, 1e20, 1e308, 10**400])
@pytest.mark.parametrize("entry", ["validate_chain", "chain_response", "slit-fts", "Direct",
                                   "open_table", "find_table", "build_table"])
def test_finite_h_beyond_h_max_is_refused_everywhere(entry, h, tmp_path):
    calls = {
        "validate_chain": lambda: geometry.validate_chain(2, h, 3.0, P),
        "chain_response": lambda: chainslit.chain_response(2, h, 3.0, P, model="free"),
        "slit-fts": lambda: chainslit.chain_response(2, h, 3.0, P),
        "Direct": lambda: chainslit.Direct(2, h).response(3.0, P),
        "open_table": lambda: chainslit.open_table(2, h),
        "find_table": lambda: find_table(2, h),
        "build_table": lambda: tablebuild.build_table(2, h, out=tmp_path, scheduler="serial"),
    }
    with pytest.raises(ValueError, match=r"^h must be") as info:
        calls[entry]()
    assert "inf" in str(info.value)


def test_h_max_and_inf_still_answer():
    at_max = chainslit.chain_response(2, geometry.H_MAX, geometry.H_MAX / 2, [0.6, 0.8, 0.0])
    free = chainslit.chain_response(2, math.inf, 0.0, [0.6, 0.8, 0.0])
    assert np.allclose(at_max.S, free.S, atol=1e-8)
    assert np.all(np.isfinite(chainslit.Direct(2, math.inf).response(1.0, P)[2]))


@pytest.mark.parametrize("t_max", [1e9 * (1 + 1e-12), 1e17, 1e308, 10**400])
def test_startup_refuses_t_max_beyond_t_max_limit(t_max):
    with pytest.raises(ValueError, match="t_max must be"):
        chainslit.startup(FreeChain(2), 8, t_max, n_times=3)


def test_startup_at_the_t_max_limit_is_finite():
    res = chainslit.startup(FreeChain(2), 8, ensembles.T_MAX, n_times=3, threads=1)
    assert np.all(np.isfinite(res.Sxy)) and np.all(np.isfinite(res.S1))


@pytest.mark.parametrize("kw, name", [({"trajectories": 10**400}, "trajectories"),
                                      ({"trajectories": 10**10}, "trajectories"),
                                      ({"n_times": 10**9}, "n_times"),
                                      ({"n_times": True}, "n_times")])
def test_startup_refuses_sizes_that_would_exhaust_memory(kw, name):
    args = {"trajectories": 8, "n_times": 3} | kw
    with pytest.raises(ValueError, match=name):
        chainslit.startup(FreeChain(2), args["trajectories"], 1.0, n_times=args["n_times"])


@pytest.mark.parametrize("path", [123, 3.5, b"/tmp", ["tables"], ""])
def test_open_table_path_must_be_a_path(path):
    with pytest.raises(ValueError, match=r"^path must be"):
        chainslit.open_table(2, 3.0, path=path)
    with pytest.raises(ValueError, match=r"^path must be"):
        find_table(2, 3.0, path=path)


def test_open_table_h_none_names_h():
    with pytest.raises(ValueError, match=r"^h must be"):
        chainslit.open_table(2, None)


def test_table_response_reports_extrapolation():
    table = chainslit.open_table(2, 3.0)
    eps_min = table.grid.eps_min
    x = np.array([1.5, 0.5 + 10 * eps_min, 0.5 + 1e-16, 0.5 + eps_min / 100])
    p = np.tile(P, (4, 1))
    _U, _Omega, S, status = table.response(x, p, return_status=True)
    assert status.tolist() == [0, 0, 1, 1]
    assert np.all(np.isfinite(S))
    plain = table.response(x, p)                    # unchanged without the keyword
    assert len(plain) == 3 and np.array_equal(plain[2], S)
    *_, one = table.response(0.5 + 1e-16, P, return_status=True)
    assert one == 1 and isinstance(one, int)
    with pytest.raises(ValueError, match="return_status"):
        table.response(1.5, P, return_status="yes")


@pytest.mark.parametrize("workers", [0, -1, 2.5, True, "2"])
def test_workers_below_one_are_refused(workers, tmp_path):
    with pytest.raises(ValueError, match=r"^workers must be"):
        check_workers(workers)
    with pytest.raises(ValueError, match=r"^workers must be"), executor("serial", workers):
        pass
    with pytest.raises(ValueError, match=r"^workers must be"):
        tablebuild.build_table(2, 3.0, out=tmp_path, scheduler="serial", workers=workers)
    assert not any(tmp_path.iterdir())     # refused before anything was written


def test_chainslit_tables_must_be_a_directory(tmp_path, monkeypatch):
    afile = tmp_path / "afile"
    afile.write_text("x")
    monkeypatch.setenv("CHAINSLIT_TABLES", str(afile))
    with pytest.raises(ValueError, match="CHAINSLIT_TABLES"):
        tablestore.search_dirs()
    with pytest.raises(ValueError, match="CHAINSLIT_TABLES"):
        tablestore.build_dir()


def test_cli_response_from_a_table_notes_extrapolation(capsys):
    from chainslit.cli import main as cli

    base = ["response", "--n", "2", "--h", "3", "--theta", "90", "--phi", "90", "--model",
            "converged table"]
    assert cli.main([*base, "--x", "1.5"]) == 0
    assert "extrapolated" not in capsys.readouterr().out
    assert cli.main([*base, "--x", repr(0.5 + 1e-16)]) == 0
    assert "answer extrapolated in ln(gap)" in capsys.readouterr().out
