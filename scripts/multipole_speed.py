"""Cost per call of slit-multipole (fast wall sums) against its per-k reference and slit-fts.

    python scripts/multipole_speed.py [--configs 20] [--rounds 1] [--out DIR] [--old-tree DIR]

All in one run on this machine: for each scene, ``--configs`` random configurations (seed 1,
centre uniform between the walls, p uniform), each model warmed up once and then timed over all
configurations (ms per call, every call a new configuration, so no per-configuration cache
helps, and the caches keyed by a sphere's height are emptied before each timing). "per-k
reference" is the same model with the wall blocks of
chainslit.hydro.multichain.reference_wall_blocks and the per-sector single-wall resistance
(the engine before the fast sums). ``--old-tree DIR`` also times a checkout of an earlier
commit (its engine/ folder imported as chainslit in a subprocess, same configurations), e.g.
``git worktree add /tmp/old COMMIT``. ``--rounds R`` repeats the whole measurement R times,
round r on new configurations (seed 1000 s + r for scene s: no scene reuses another's
configurations, so the per-height caches of the sphere–wall terms cannot carry over), this
tree and the other one in turn, and reports the
smallest time of each column over the rounds (on a noisy machine the least disturbed); the
per-round values are in the CSV. Writes DIR/multipole_speed.md and .csv with --out.
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from chainslit.chain.registry import chain_response
from chainslit.hydro import multichain as mc
from chainslit.hydro import multipole as mp

SCENES = ((5, 7.0, 4), (1, 7.0, 4), (2, 4.0, 6), (5, 7.0, 6))
"""(N, H, L) measured."""
REFERENCE_CONFIGS = 5
"""The per-k reference is timed on the first five configurations only (seconds per call)."""


def configs(n, h, m, seed=1):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < m:
        p = rng.normal(size=3)
        p /= np.linalg.norm(p)
        half = 0.5 + 0.5 * (n - 1) * abs(p[0])
        if h - 2 * half <= 2e-3:
            continue
        out.append((rng.uniform(half + 1e-3, h - half - 1e-3), p))
    return out


HEIGHT_CACHES = (("bispherical", "strain_scalars"), ("grand_mobility", "single_wall_fts_resistance"),
                 ("multipole", "single_wall_resistance"), ("multichain", "single_wall_resistance"))
"""Caches keyed by a sphere's height or gap: emptied before each timing, so no model or
round is timed on values another one left behind."""


def clear_height_caches():
    import importlib

    for mod, name in HEIGHT_CACHES:
        fn = getattr(importlib.import_module(f"chainslit.hydro.{mod}"), name, None)
        if fn is not None and hasattr(fn, "cache_clear"):
            fn.cache_clear()


def per_call(n, h, cs, model, **opts):
    chain_response(n, h, cs[0][0], cs[0][1], model, **opts)          # warm-up (compilation)
    clear_height_caches()
    start = time.perf_counter()
    for x, p in cs:
        chain_response(n, h, x, p, model, **opts)
    return (time.perf_counter() - start) / len(cs)


def reference_per_call(n, h, cs, L):
    saved = (mc.wall_blocks, mc.single_wall_resistances)
    mc.wall_blocks = mc.reference_wall_blocks
    mc.single_wall_resistances = lambda L_, hs, t=1.0, a=0.5: [
        mp.single_wall_resistance.__wrapped__(L_, float(v), t, a) for v in hs]
    try:
        return per_call(n, h, cs, "slit-multipole", L=L)
    finally:
        mc.wall_blocks, mc.single_wall_resistances = saved


def old_tree_per_call(tree, n, h, L, m, seed=1):
    """ms per call (slit-fts, slit-multipole L) in the checkout ``tree`` (subprocess, same
    configs)."""
    with tempfile.TemporaryDirectory() as tmp:
        os.symlink(Path(tree).resolve() / "engine", Path(tmp) / "chainslit")
        env = dict(os.environ, PYTHONPATH=tmp)
        out = subprocess.run([sys.executable, __file__, "--one", str(n), str(h), str(L), str(m),
                              str(seed)],
                             env=env, capture_output=True, text=True, check=True)
        return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--configs", type=int, default=20)
    parser.add_argument("--rounds", type=int, default=1)
    parser.add_argument("--out", default=None)
    parser.add_argument("--old-tree", default=None, help="checkout of an earlier commit to time")
    parser.add_argument("--one", nargs=5, default=None, metavar=("N", "H", "L", "M", "SEED"),
                        help="print the ms per call of slit-fts and slit-multipole L on M "
                             "configurations (as JSON; what --old-tree runs in the other checkout)")
    args = parser.parse_args(argv)
    if args.one:
        n, h, L, m = int(args.one[0]), float(args.one[1]), int(args.one[2]), int(args.one[3])
        cs = configs(n, h, m, int(args.one[4]))
        print(json.dumps([1e3 * per_call(n, h, cs, "slit-fts"),
                          1e3 * per_call(n, h, cs, "slit-multipole", L=L)]))
        return 0
    if args.rounds < 1 or args.configs < 1:
        raise ValueError(f"--rounds and --configs must be >= 1, got {args.rounds}, {args.configs}")
    rows, per_round = [], []
    for scene, (n, h, L) in enumerate(SCENES):
        got = []
        for r in range(1, args.rounds + 1):
            seed = 1000 * scene + r       # new configurations per scene: no cache carries over
            cs = configs(n, h, args.configs, seed=seed)
            fts = per_call(n, h, cs, "slit-fts")
            fast = per_call(n, h, cs, "slit-multipole", L=L)
            ref = reference_per_call(n, h, cs[:REFERENCE_CONFIGS], L) if r == 1 else None
            old = (old_tree_per_call(args.old_tree, n, h, L, args.configs, seed)
                   if args.old_tree else (None, None))
            got.append((fts, fast, ref, old))
            per_round.append((n, h, L, r, fts * 1e3, fast * 1e3, *old))
        fts = min(g[0] for g in got)
        fast = min(g[1] for g in got)
        ref = got[0][2]
        old_fts, old = ((min(g[3][0] for g in got), min(g[3][1] for g in got))
                        if args.old_tree else (None, None))
        rows.append((n, h, L, fts * 1e3, fast * 1e3, ref * 1e3, old_fts, old))
        print(f"N={n} H={h:g} L={L}: slit-fts {fts * 1e3:.2f} ms, slit-multipole {fast * 1e3:.2f} "
              f"ms ({fast / fts:.2f}x slit-fts), per-k reference {ref * 1e3:.1f} ms, earlier "
              f"engine {old if old is None else f'{old_fts:.2f} / {old:.1f} ms'}", flush=True)

    def earlier(value, now):
        return "– | –" if value is None else f"{value:.2f} | {value / now:.1f}×"

    lines = ["| N | H/d | L | slit-fts (ms) | slit-multipole (ms) | ÷ slit-fts | per-k reference "
             "(ms) | earlier slit-fts (ms) | speed-up | earlier slit-multipole (ms) | speed-up |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    lines += [f"| {n} | {h:g} | {L} | {a:.2f} | {b:.2f} | {b / a:.2f} | {c:.1f} | "
              f"{earlier(e, a)} | {earlier(d, b)} |"
              for n, h, L, a, b, c, e, d in rows]
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "multipole_speed.md").write_text(text)
        with open(out / "multipole_speed.csv", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["n", "h", "L", "round", "slit_fts_ms", "slit_multipole_ms",
                        "earlier_slit_fts_ms", "earlier_slit_multipole_ms"])
            w.writerows(per_round)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
