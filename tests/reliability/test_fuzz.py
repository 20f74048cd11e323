"""Fuzz of the public API and the command line with fixed seeds (docs/contract.md, sections 6
and 9).

API: ~300 random calls of chain_response, Direct.response, open_table, Table.response, replay
and startup with random, mostly bad, arguments.  Each call either returns finite numbers (a
table's extrapolated answers carry their status) or raises ValueError -- or a documented
subclass: TableError / CorruptTableError (chainslit.tables.store) or TableNotFoundError (a
FileNotFoundError) for a missing table -- with a message that names an argument; never another
exception type, never NaN.

CLI: ~50 bad invocations of ``chainslit.cli.main.main(argv)`` in-process: exit code 2, stderr
one line starting ``chainslit: error:``, no traceback.  argparse's own usage errors are one
line too (chainslit.cli.common.Parser turns them into ``chainslit: error: ... (see
'chainslit ... --help')``).
"""
import math
import random
import re
import warnings

import numpy as np
import pytest

import chainslit
from chainslit.cli import main as cli
from chainslit.dynamics.orbit_replay import FreeChain
from chainslit.tables import store as tablestore
from chainslit.tables.table import TableNotFoundError

SEED = 20240611
BIG_INT = 10**400

N_POOL = [2, 2, 3, 1, 0, -1, 65, 2.5, True, "2", None, np.int64(2), BIG_INT]
H_POOL = [3.0, 3.0, 8.0, math.inf, 1.0, 0.5, 1.0 + 1e-15, math.nan, -math.inf, 1e8, 1e9, 1e20,
          1e308, "3", None, BIG_INT, [3.0], np.float64(3.0)]
X_POOL = [1.5, 1.5, 1.0, 0.5, 0.5 + 1e-12, 2.5, -1.0, math.nan, math.inf, 1e308, -1e308, 1e-300,
          "x", None, BIG_INT, [1.5], np.float32(1.5)]
P_POOL = [[0.0, 1.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.6, 0.8, 0.0], [0.0, 0.0, 1.0],
          [0.0, 0.0, 0.0], [math.nan, 0.0, 0.0], [1.0, 1.0, 1.0], [1e308, 0.0, 0.0],
          [1e-308, 0.0, 0.0], [0.0, 1.0], [[0.0, 1.0, 0.0]], "abc", None, 3.0,
          [BIG_INT, 0, 0], [math.inf, 0.0, 0.0]]
MODEL_POOL = ["free", "free", "slit-fts", "superposition", "nope", None, 3, ""]
TIME_POOL = [1.0, 5.0, 0.0, -1.0, math.nan, math.inf, 1e9, 1e17, 1e308, "1", None, BIG_INT,
             True, 1e-300]
COUNT_POOL = [2, 4, 8, 1, 0, -3, 2.5, True, "4", None, BIG_INT]

ACCEPTED = (ValueError, TableNotFoundError)


def pick(rng, pool):
    """The pool's first (good) value 3 times in 4, else any value of the pool."""
    return pool[0] if rng.random() < 0.75 else pool[rng.randrange(len(pool))]


def finite(values):
    """Whether every array in ``values`` (nested tuples of arrays / numbers) is finite."""
    for v in values:
        a = np.asarray(v, dtype=float)
        if not np.all(np.isfinite(a)):
            return False
    return True


def names_an_argument(msg, names):
    """Whether ``msg`` names one of ``names`` as a word (``h``, ``t_max``, ``--workers``...)."""
    return any(re.search(rf"(?<![A-Za-z_]){re.escape(n)}(?![A-Za-z_])", msg) for n in names)


class Failures(list):
    """Failures of one fuzz test, and how many calls returned (``returned``) or were refused."""

    returned = refused = 0


def call(failures, what, func, names):
    """Run ``func()``; record a failure unless it returns finite numbers or raises an accepted
    error naming one of ``names``."""
    failures.refused += 1
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")      # a warning is an error (as in pytest's config)
            out = func()
    except ACCEPTED as exc:
        msg = str(exc)
        if "\n" in msg or not names_an_argument(msg, names):
            failures.append(f"{what}: {type(exc).__name__} not naming {names}: {msg[:200]}")
        return None
    except Exception as exc:
        failures.append(f"{what}: {type(exc).__name__}: {str(exc)[:200]}")
        return None
    failures.refused -= 1
    failures.returned += 1
    if out is None:
        return None
    if not finite(out if isinstance(out, tuple) else (out,)):
        failures.append(f"{what}: returned non-finite numbers")
    return out


@pytest.fixture(scope="module")
def table():
    return chainslit.open_table(2, 3.0)


@pytest.fixture(scope="module")
def free2():
    return FreeChain(2)


def r(v):
    text = repr(v)
    return text if len(text) < 40 else text[:37] + "..."


def test_fuzz_chain_response_and_direct():
    rng = random.Random(SEED)
    failures = Failures()
    for _ in range(90):
        n, h, x, p, model = (pick(rng, N_POOL), pick(rng, H_POOL), pick(rng, X_POOL),
                             pick(rng, P_POOL), pick(rng, MODEL_POOL))
        if model == "slit-fts" and rng.random() < 0.5:
            model = "free"                       # keep it fast
        what = f"chain_response({r(n)}, {r(h)}, {r(x)}, {r(p)}, model={model!r})"
        call(failures, what, lambda n=n, h=h, x=x, p=p, m=model:
             (lambda resp: (resp.U, resp.Omega, resp.S))(chainslit.chain_response(n, h, x, p, model=m)),
             ["n", "h", "x", "p", "model"])
    for _ in range(40):
        n, h, model = pick(rng, N_POOL), pick(rng, H_POOL), pick(rng, ["free", "free", "nope", 7])
        m = rng.choice([1, 2, 3])
        xs = [pick(rng, X_POOL) for _ in range(m)]
        ps = [pick(rng, P_POOL) for _ in range(m)] if rng.random() < 0.8 else pick(rng, P_POOL)
        what = f"Direct({r(n)}, {r(h)}, {model!r}).response({r(xs)}, {r(ps)})"
        call(failures, what, lambda n=n, h=h, model=model, xs=xs, ps=ps:
             chainslit.Direct(n, h, model=model).response(xs, ps), ["n", "h", "x", "p", "model"])
    assert not failures, "\n".join(failures)
    assert failures.returned >= 5 and failures.refused >= 20, (failures.returned, failures.refused)


def test_fuzz_tables(table, tmp_path):
    rng = random.Random(SEED + 1)
    failures = Failures()
    afile = tmp_path / "afile"
    afile.write_text("not a table")
    paths = [None, None, 123, b"bytes", "", str(tmp_path / "missing"), str(afile), str(tmp_path),
             table.path, str(table.path), 3.5, ["x"]]
    for _ in range(50):
        n, h = pick(rng, N_POOL), pick(rng, [*H_POOL, 2.2, 100.0])
        path = pick(rng, paths)
        model = pick(rng, [None, None, "slit-fts", "free", "nope", 3])
        order = pick(rng, [3, 3, 1, 2, "3", None])
        what = f"open_table({r(n)}, {r(h)}, path={r(path)}, model={model!r}, order={order!r})"
        call(failures, what, lambda n=n, h=h, path=path, model=model, order=order:
             (chainslit.open_table(n, h, path=path, model=model, order=order), None)[1],
             ["n", "h", "path", "model", "order", "table"])
    for _ in range(60):
        m = rng.choice([1, 2, 4])
        scalar = rng.random() < 0.4
        xs = pick(rng, X_POOL) if scalar else [pick(rng, X_POOL) for _ in range(m)]
        ps = pick(rng, P_POOL) if scalar else [pick(rng, P_POOL) for _ in range(m)]
        what = f"Table.response({r(xs)}, {r(ps)}, return_status=True)"
        out = call(failures, what, lambda xs=xs, ps=ps: table.response(xs, ps, return_status=True),
                   ["x", "p", "tilt"])
        if out is not None:
            status = np.atleast_1d(out[3])
            if not set(status.tolist()) <= {0, 1}:
                failures.append(f"{what}: status {status} (only 0 and 1 may be returned)")
    assert not failures, "\n".join(failures)
    assert failures.returned >= 5 and failures.refused >= 20, (failures.returned, failures.refused)


def test_fuzz_replay_and_startup(table, free2):
    rng = random.Random(SEED + 2)
    failures = Failures()
    sources = [free2, table, table]
    for _ in range(30):
        src = pick(rng, sources)
        x0 = pick(rng, X_POOL)
        p0 = pick(rng, P_POOL)
        t_end = pick(rng, TIME_POOL)
        rtol = pick(rng, [1e-6, 1e-6, 0.0, 2.0, math.nan, "1e-6", None])
        max_steps = pick(rng, [2000, 2000, 0, -1, 2.5, None, BIG_INT])
        what = f"replay({src!r:.20}, {r(x0)}, {r(p0)}, {r(t_end)}, rtol={r(rtol)}, max_steps={r(max_steps)})"
        call(failures, what, lambda src=src, x0=x0, p0=p0, t=t_end, rt=rtol, ms=max_steps:
             (lambda o: (o.t, o.r, o.p))(chainslit.replay(src, x0, p0, t, rtol=rt, max_steps=ms)),
             ["x0", "p0", "t_end", "rtol", "max_steps", "x", "p", "h"])
    for _ in range(30):
        src = pick(rng, [*sources, "table", None])
        trajectories = pick(rng, COUNT_POOL)
        t_max = pick(rng, TIME_POOL)
        n_times = pick(rng, [3, 3, 1, 0, 2.5, None, BIG_INT])
        seed = pick(rng, [0, 0, 1, -1, 1.5, None, BIG_INT])
        what = (f"startup({src!r:.20}, {r(trajectories)}, {r(t_max)}, seed={r(seed)}, "
                f"n_times={r(n_times)})")
        call(failures, what, lambda src=src, tr=trajectories, t=t_max, s=seed, nt=n_times:
             (lambda res: (res.t, res.Sxy[np.isfinite(res.Sxy)]))(
                 chainslit.startup(src, tr, t, seed=s, n_times=nt, threads=1)),
             ["source", "trajectories", "t_max", "seed", "n_times"])
    assert not failures, "\n".join(failures)
    assert failures.returned >= 5 and failures.refused >= 20, (failures.returned, failures.refused)


# ---------------------------------------------------------------------------------------------
# command line
# ---------------------------------------------------------------------------------------------
BAD_ARGS = {
    "--n": ["0", "-1", "65", "2.5", "x", ""],
    "--h": ["1", "0.5", "nan", "-inf", "1e20", "1e400", "x"],
    "--x": ["0.5", "-1", "nan", "inf", "1e400", "x"],
    "--theta": ["nan", "inf", "x"],
    "--phi": ["nan", "inf", "x"],
}
GOOD = {"--n": "2", "--h": "3", "--x": "1.5", "--theta": "90", "--phi": "90"}


def bad_invocations():
    rng = random.Random(SEED + 3)
    cases = []
    for _ in range(25):
        args = dict(GOOD)
        for key in rng.sample(sorted(BAD_ARGS), rng.choice([1, 1, 2])):
            args[key] = rng.choice(BAD_ARGS[key])
        argv = ["response"]
        for k, v in args.items():
            argv += [f"{k}={v}"]
        if rng.random() < 0.3:
            argv += ["--model", rng.choice(["nope", "free", "converged table"])]
        if rng.random() < 0.2:
            argv += ["--option", rng.choice(["x", "n=2", "quad_scale=-1", "L=3", "bogus=1"])]
        cases.append(argv)
    fixed = [
        [], ["nope"], ["response"], ["response", "--n"], ["--bogus"],
        ["response", "--n", "2", "--h", "3", "--x", "1.5", "--theta", "0", "--phi", "0",
         "--tolerance", "-1"],
        ["tabulate", "--n", "2", "--h", "3", "--workers", "0"],
        ["tabulate", "--n", "2", "--h", "3", "--workers", "-2"],
        ["tabulate", "--n", "2", "--h", "3", "--check-samples", "-1"],
        ["tabulate", "--n", "2", "--h", "3", "--model", "free", "--converged"],
        ["tabulate", "--n", "2", "--h", "3", "--option", "lubrication=false", "--converged"],
        ["tabulate", "--n", "2", "--h", "inf", "--scheduler", "serial"],
        ["tabulate", "--n", "2", "--h", "1e20", "--scheduler", "serial"],
        ["tabulate", "--n", "2", "--h", "3", "--resolution", "bogus", "--scheduler", "serial"],
        ["table", "info"], ["table", "info", "/nonexistent/store.zarr"],
        ["table", "info", "--n", "2", "--h", "3.1234"],
        ["table", "info", "--n", "2", "--h", "3", "--path", "/nonexistent"],
        ["table", "check", "--n", "2", "--h", "3", "--samples", "1"],
        ["table", "export", "--n", "2", "--h", "3"],
        ["table", "bogus"],
        ["orbit", "--n", "0"], ["rheology", "--n", "2", "--h", "3", "--trajectories", "1"],
        ["models", "--bogus"], ["figures", "nope"],
    ]
    return cases + fixed


@pytest.mark.parametrize("argv", bad_invocations(), ids=lambda a: " ".join(a)[:60] or "(none)")
def test_fuzz_cli_bad_invocations(argv, capsys, monkeypatch, tmp_path):
    monkeypatch.setenv("CHAINSLIT_TABLES", str(tmp_path / "tables"))
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "xdg"))
    code = cli.main(argv)
    out = capsys.readouterr()
    assert code == 2, (code, out.err[-500:])
    assert "Traceback" not in out.err + out.out
    if argv:        # a bare 'chainslit' prints the help on stderr (exit 2)
        lines = out.err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("chainslit: error: "), out.err[-500:]


def test_store_check_path_names_the_argument():
    with pytest.raises(ValueError, match="out must"):
        tablestore.check_path(7, "out")
