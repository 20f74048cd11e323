"""Measure the interpolation error of the converged tables against their own model.

    python scripts/interpolation_errors.py [--path tables] [--samples 1000] [--workers 2]
                                           [--only N:H ...] [--force]

Each converged store (slit-multipole(L) = fine slit-fts + multipole correction)
gets the attribute ``interpolation_error``: the table's lookups against the
direct slit-multipole engine at the table's own L, at the same random
configurations and with the same bands as every other table's check
(chainslit.tables.converged.interpolation_error).  Its certificate, against a
higher order, is left as it is.  Stores that already carry the measurement are
skipped unless --force, so an interrupted run resumes; the manifest is rewritten
after each store.
"""
import argparse
import sys
import time
from pathlib import Path

from chainslit.tables import converged, executors
from chainslit.tables import store as tablestore


def pending(directory, only=None, force=False):
    """Paths of the converged stores of ``directory`` still to be measured."""
    out = []
    for e in tablestore.read_manifest(directory).get("tables", []):
        if e.get("construction") != converged.METHOD:
            continue
        if only and (int(e["n"]), float(e["h"])) not in only:
            continue
        if e.get("max_error") and not force:
            continue
        out.append(Path(directory) / e["name"])
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--path", default=str(tablestore.shipped_dir()), help="tables directory")
    parser.add_argument("--samples", type=int, default=1000)
    parser.add_argument("--workers", type=int, default=None, help="LocalCluster workers")
    parser.add_argument("--only", nargs="*", default=None, metavar="N:H")
    parser.add_argument("--force", action="store_true", help="measure stores that have it too")
    args = parser.parse_args(argv)
    if args.samples < 10:
        raise ValueError(f"--samples must be >= 10, got {args.samples}")
    only = None
    if args.only:
        try:
            only = {(int(a.split(":")[0]), float(a.split(":")[1])) for a in args.only}
        except (ValueError, IndexError):
            raise ValueError(f"--only takes N:H pairs such as 2:4, got {args.only}") from None
    todo = pending(args.path, only, args.force)
    print(f"{len(todo)} converged stores to measure", flush=True)
    with executors.local_client(args.workers) as client:
        for path in todo:
            start = time.perf_counter()
            errors = converged.interpolation_error(path, args.samples, scheduler=client,
                                                   progress=False)
            print(f"{path.name}: {time.perf_counter() - start:.0f} s, {errors['summary']}, "
                  f"pass {errors['pass']}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
