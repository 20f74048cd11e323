"""Per-call cost of the main entry points of the chainslit that is importable (JSON on stdout).

Used to compare two trees on one machine: run it alternately with each tree first on the path
(e.g. ``PYTHONPATH=<other tree's package dir> python scripts/call_costs.py``) and compare the
medians; alternating the runs spreads the machine's load over both.  Every timing is the best
of ``--repeat`` after one warm-up call (numba compilation and caches excluded).

    python scripts/call_costs.py [--repeat 7]
"""
import argparse
import json
import math
import time

import numpy as np


def best(fn, repeat):
    fn()
    out = math.inf
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        out = min(out, time.perf_counter() - t)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    import chainslit

    p = chainslit.orientation(math.radians(70), math.radians(90))
    table = chainslit.open_table(3, 4.5)
    rng = np.random.default_rng(0)
    ps = rng.normal(size=(10_000, 3))
    ps /= np.linalg.norm(ps, axis=1)[:, None]
    xs = 2.25 + rng.uniform(-0.4, 0.4, len(ps))
    costs = {
        "chain_response slit-fts N=3 H=4 (s)":
            best(lambda: chainslit.chain_response(3, 4.0, 1.3, p), args.repeat),
        "chain_response slit-multipole N=2 H=4 L=3 (s)":
            best(lambda: chainslit.chain_response(2, 4.0, 1.3, p, "slit-multipole", L=3),
                 args.repeat),
        "Table.response 1e4 points (s)": best(lambda: table.response(xs, ps), args.repeat),
        "replay N=3 H=4.5 t=200 (s)": best(lambda: chainslit.replay(table, 1.4, p, 200.0),
                                           args.repeat),
        "startup N=3 H=4.5 2000 chains t=100 (s)":
            best(lambda: chainslit.startup(table, 2000, 100.0, n_times=201, threads=1),
                 max(1, args.repeat // 2)),
    }
    print(json.dumps({"chainslit": chainslit.__file__, "costs": costs}))


if __name__ == "__main__":
    main()
