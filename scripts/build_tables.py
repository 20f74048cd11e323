"""Build the shipped coefficient tables (docs/tables.md) into tables/ and rewrite its manifest.

    python scripts/build_tables.py --list            # the shipped (n, h) set and its commands
    python scripts/build_tables.py                   # build / resume all of them (LocalCluster)
    python scripts/build_tables.py --only 2:4 5:6    # a subset
    python scripts/build_tables.py --demo            # only the small demonstration table
    python scripts/build_tables.py --benchmark 5:6   # one table serially and on a LocalCluster
    python scripts/build_tables.py --converged       # also the converged (certified) tables

Every table is one ``chainslit tabulate --n N --h H`` with the default model
(slit-fts with its default options) and the default resolution (finer where
RESOLUTION says so); this script
holds no physics, only the list.  Builds resume: rerunning computes only the
tiles that are missing.  One LocalCluster is shared by all tables.  With
``--converged`` each slit-fts table is followed by its converged table
(chainslit.tables.converged: the multipole correction and the certificate),
which resumes too (coarse tiles and reference answers are kept in the user
table directory's work/ folder).
"""
import argparse
import sys
import tempfile
import time
from pathlib import Path

from chainslit.tables import build as tablebuild
from chainslit.tables import converged, executors
from chainslit.tables import store as tablestore

TABLE1_H = (1.01, 1.05, 1.2, 1.6, 2.4, 3.5, 7.0, 10.0)
"""Wall separations of the paper's Table I (chainslit.chain.sphere_results.TABLE1)."""

DEMO = (1, 2.4)
"""The demonstration table kept in the repository (seconds to build)."""

SIZE_BUDGET_MB = 60.0

RESOLUTION = {(2, 100.0): "72x88"}
"""Tables that need more than the default resolution to meet the 1e-4 target (docs/tables.md)
(N = 2, H = 100 at the default 56x72: 1.2e-4 for gap >= 1e-3; at 72x88: 7.3e-5)."""


def _ratio_h(n, ratio):
    """h = ratio * n rounded to 0.1 (H/N ~ ratio)."""
    return round(ratio * n, 1)


def shipped():
    """The shipped (n, h) list, without duplicates, in build order."""
    items = [(1, h) for h in TABLE1_H]
    items += [(2, 2.5), (2, 4.0), (2, 7.0), (4, 3.0), (4, 6.0)]
    items += [(n, 6.0) for n in range(2, 6)]
    items += [(n, _ratio_h(n, r)) for r in (1.2, 1.5, 2.0, 3.0, 4.0) for n in range(2, 6)]
    items += [(n, 100.0) for n in range(1, 6)]
    items += [(5, 7.0)]  # the paper's N = 5, H = 7 scenes (Figs. 16-17) and benchmarks
    items += [(n, _ratio_h(n, 1.1)) for n in range(2, 6)]  # jammed slits of Fig. 11
    out = []
    for n, h in items:
        if (n, h) not in out:
            out.append((n, h))
    return out


def command(n, h):
    """The chainslit command that (re)builds one shipped table."""
    res = RESOLUTION.get((n, float(h)))
    extra = f" --resolution {res}" if res else ""
    return f"chainslit tabulate --n {n} --h {h:g}{extra} --out tables"


def _parse_pairs(items):
    pairs = []
    for item in items:
        try:
            n, h = item.split(":")
            pairs.append((int(n), float(h)))
        except ValueError:
            raise SystemExit(f"build_tables: expected N:H, got {item!r}") from None
    return pairs


def benchmark(n, h, workers, check_samples):
    """Build one table serially and on a LocalCluster (fresh temporary stores); print times."""
    times = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, sched in (("serial", "serial"), (f"LocalCluster({workers})", None)):
            start = time.perf_counter()
            rep = tablebuild.build_table(n, h, out=Path(tmp) / name, scheduler=sched,
                                         workers=workers, check_samples=check_samples,
                                         progress=False, manifest=False)
            times[name] = time.perf_counter() - start
            print(f"n={n} h={h:g} {name:<16} {times[name]:7.1f} s  ({rep['tiles']} tiles, "
                  f"{check_samples} check samples)")
    serial, cluster = times["serial"], times[f"LocalCluster({workers})"]
    print(f"speed-up {serial / cluster:.2f} on {workers} workers")
    return times


def main(argv=None):
    """Command-line entry point; returns the exit code."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default=str(tablestore.shipped_dir()), help="tables directory")
    parser.add_argument("--only", nargs="*", default=None, metavar="N:H", help="subset to build")
    parser.add_argument("--demo", action="store_true", help="only the demonstration table")
    parser.add_argument("--list", action="store_true", help="print the shipped set and exit")
    parser.add_argument("--benchmark", default=None, metavar="N:H",
                        help="time one table serially and on a LocalCluster")
    parser.add_argument("--workers", type=int, default=None, help="LocalCluster workers")
    parser.add_argument("--check-samples", type=int, default=1000)
    parser.add_argument("--converged", action="store_true",
                        help="after each slit-fts table, build and certify its converged table")
    args = parser.parse_args(argv)
    if args.list:
        for n, h in shipped():
            print(command(n, h))
        return 0
    if args.benchmark:
        (n, h), = _parse_pairs([args.benchmark])
        benchmark(n, h, args.workers or 2, args.check_samples)
        return 0
    todo = [DEMO] if args.demo else (_parse_pairs(args.only) if args.only else shipped())
    out = Path(args.out)
    total = time.perf_counter()
    with executors.local_client(args.workers) as client:
        for n, h in todo:
            start = time.perf_counter()
            rep = tablebuild.build_table(n, h, out=out, scheduler=client,
                                         resolution=RESOLUTION.get((n, float(h))),
                                         check_samples=args.check_samples, progress=True,
                                         command=f"scripts/build_tables.py, i.e. {command(n, h)}",
                                         manifest=False)
            summary = (rep["errors"] or {}).get("summary", {})
            print(f"n={n} h={h:g}: {len(rep['computed'])}/{rep['tiles']} tiles in "
                  f"{time.perf_counter() - start:.1f} s; max error {summary}", flush=True)
            if args.converged:
                start = time.perf_counter()
                rep = converged.build_converged(n, h, base=rep["path"], out=out, scheduler=client,
                                                progress=False)
                cert = rep["certificate"]
                print(f"n={n} h={h:g} converged: {time.perf_counter() - start:.1f} s; "
                      f"certificate {cert['errors']} (L_ref {cert['reference']['L']}, its change "
                      f"{cert['reference']['change_from_L_minus_1']}), met {cert['met']}",
                      flush=True)
    manifest = tablestore.write_manifest(out)
    size = manifest["total_bytes"] / 1e6
    print(f"{len(manifest['tables'])} tables, {size:.1f} MB (budget {SIZE_BUDGET_MB:g} MB), "
          f"{time.perf_counter() - total:.0f} s")
    return 0 if size <= SIZE_BUDGET_MB else 1


if __name__ == "__main__":
    sys.exit(main())
