"""Build the shipped mobility tables (docs/brownian.md) into tables/mobility/ and its manifest.

    python scripts/build_mobility.py --list          # the shipped set
    python scripts/build_mobility.py                 # build / resume all of them
    python scripts/build_mobility.py --only 2:3 free:2:100
    python scripts/build_mobility.py --workers 1     # LocalCluster size (default: CPU count)
    python scripts/build_mobility.py --certify       # then certify the slit-multipole tables

Converged hydrodynamics (slit-multipole at chainslit.tables.mobility_tables.DEFAULT_ORDER) for the
spheres and for N = 2-5 at H/(Nd) = 1.2, 1.5, 2, 3 (the coefficient tables of the same
(N, H) are shipped); the free model in a wide slit (H = 100) for the free-space checks.
Every build resumes tile by tile; this script holds only the list.
"""
import argparse
import sys
import time
from pathlib import Path

from chainslit.tables import executors
from chainslit.tables import mobility_tables as tablemobility

RATIOS = (1.2, 1.5, 2.0, 3.0)
RESOLUTION = {1: "default"}
"""Grid per chain length (default: chainslit.tables.mobility_tables.DEFAULT_RESOLUTION, 'coarse'):
a sphere's table has 4 tilt nodes, so its finer gap axis costs seconds."""


def shipped():
    """[(model, n, h)] in build order."""
    items = [("free", n, 100.0) for n in range(1, 6)]
    items += [(None, 1, h) for h in (2.4, 3.5, 7.0, 100.0)]
    items += [(None, n, round(r * n, 1)) for r in RATIOS for n in range(2, 6)]
    return items


def _parse(item):
    parts = item.split(":")
    model = parts.pop(0) if len(parts) == 3 else None
    return model, int(parts[0]), float(parts[1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--list", action="store_true")
    ap.add_argument("--only", nargs="*", help="[model:]N:H items")
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--out", default=str(Path(__file__).resolve().parents[1] / "tables"))
    ap.add_argument("--certify", action="store_true",
                    help="after the builds, certify every slit-multipole table against a higher "
                         "order (chainslit.tables.mobility_tables.certify)")
    args = ap.parse_args(argv)
    items = [_parse(i) for i in args.only] if args.only else shipped()
    if args.list:
        for model, n, h in items:
            print(f"{model or tablemobility.DEFAULT_MODEL:15s} N={n} H={h:g}")
        return 0
    with executors.executor(None, args.workers) as ex:
        for model, n, h in items:
            start = time.perf_counter()
            res = tablemobility.build_mobility(n, h, model=model, out=args.out, scheduler=ex,
                                               progress=False,
                                               resolution=RESOLUTION.get(
                                                   n, tablemobility.DEFAULT_RESOLUTION),
                                               command=f"python scripts/build_mobility.py "
                                                       f"--only {model + ':' if model else ''}"
                                                       f"{n}:{h:g}")
            err = res["errors"] or {}
            print(f"N={n} H={h:g} {model or 'default'}: {time.perf_counter() - start:.0f} s, "
                  f"M {err.get('mobility_max', float('nan')):.2e}, drift "
                  f"{err.get('drift_translation_max', float('nan')):.2e}/"
                  f"{err.get('drift_rotation_max', float('nan')):.2e}, B "
                  f"{err.get('brownian_stress_max', float('nan')):.2e}", flush=True)
            if args.certify and (model or tablemobility.DEFAULT_MODEL) == "slit-multipole":
                cert = tablemobility.certify(res["path"], scheduler=ex)
                print(f"    certificate vs L = {cert['reference']['L']}: M "
                      f"{cert['errors']['M']:.2e} (near contact "
                      f"{cert['errors_near_contact']['M']:.2e}), normal mobility "
                      f"{cert['errors']['normal_mobility']:.2e}; reference change "
                      f"{cert['reference']['change_from_L_minus_1']['M']:.2e}; met "
                      f"{cert['met']} ({cert['seconds']:.0f} s)", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
