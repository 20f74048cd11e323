"""Large start-up ensembles: wall time and peak memory of ``chainslit.startup`` at 1e5 and 1e6.

Each size runs in its own process (so that the peak resident set size is that run's own),
N = 5, H = 7 (the shipped table), to gammadot t = 1000 with 2001 output times, on every core.
Usage: python scripts/ensemble_scaling.py [--sizes 100000 1000000] [--out DIR]
Writes DIR/ensemble_scaling.csv and prints a markdown table.
"""
import argparse
import csv
import json
import os
import subprocess
import sys

CHILD = r"""
import json, resource, sys, time
import chainslit
from chainslit.dynamics.ensembles import startup
m = int(sys.argv[1])
table = chainslit.open_table(5, 7.0)
startup(table, 1024, 1000.0, seed=1)          # compile and warm up
base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
t0 = time.perf_counter()
r = startup(table, m, 1000.0, seed=0, progress=True)
wall = time.perf_counter() - t0
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(json.dumps({"trajectories": m, "wall_s": wall, "peak_rss_mb": peak / 1024,
                  "rss_before_mb": base / 1024, "kept": r.kept, "excluded": r.excluded,
                  "sxy_t0": r.sxy_t0, "sxy_long": r.sxy_long, "threads": r.info["threads"],
                  "periods_stored": int(r.periods.size)}))
"""


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[100_000, 1_000_000])
    parser.add_argument("--out", default="bench-out")
    args = parser.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    rows = []
    for m in args.sizes:
        res = subprocess.run([sys.executable, "-c", CHILD, str(m)], check=True,
                             capture_output=True, text=True)
        rows.append(json.loads(res.stdout.strip().splitlines()[-1]))
    with open(os.path.join(args.out, "ensemble_scaling.csv"), "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print("| trajectories | threads | wall s | peak RSS MB (before the run) | kept | "
          "<S_xy>(0)/S_INF | long-time |")
    print("|---:|---:|---:|---:|---:|---|---|")
    for r in rows:
        print(f"| {r['trajectories']} | {r['threads']} | {r['wall_s']:.1f} | "
              f"{r['peak_rss_mb']:.0f} ({r['rss_before_mb']:.0f}) | {r['kept']} | "
              f"{r['sxy_t0'][0]:.4f} ± {r['sxy_t0'][1]:.4f} | "
              f"{r['sxy_long'][0]:.4f} ± {r['sxy_long'][1]:.4f} |")


if __name__ == "__main__":
    main()
