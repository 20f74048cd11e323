"""Which converged table is cheaper at the same certified error: direct or corrected?

    python scripts/direct_vs_correction.py [--n 2] [--h 4] [--out docs/benchmarks]

Builds, serially in this process and into a scratch directory, the two ways to a
slit-multipole(L) table of (N, H) on the default grid (L as the shipped tables,
chainslit.tables.converged.TABLE_ORDER):

* corrected: the fine slit-fts table, then slit-multipole(L) - slit-fts on the
  coarse correction grid, interpolated (chainslit.tables.converged, as shipped);
* direct: slit-multipole(L) at every node of the fine grid.

Both are certified on the same samples against the same reference answers
(slit-multipole at L_ref, computed once).  Cost is the CPU time of this process
(time.process_time: the builds are serial, so it is their whole cost, and it is
less disturbed than wall time when the machine is shared) and the number of
engine evaluations.  Writes DIR/direct_vs_correction_N{n}_H{h}.md.
"""
import argparse
import shutil
import tempfile
import time
from pathlib import Path

from chainslit.tables import build as tablebuild
from chainslit.tables import converged
from chainslit.tables import store as tablestore
from chainslit.tables.table import Table


def timed(func, *args, **kw):
    """(result, wall seconds, CPU seconds of this process)."""
    w, c = time.perf_counter(), time.process_time()
    out = func(*args, **kw)
    return out, time.perf_counter() - w, time.process_time() - c


def nodes(path):
    g = Table(path).grid
    return g.n_gap * g.n_tilt


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--n", type=int, default=2)
    parser.add_argument("--h", type=float, default=4.0)
    parser.add_argument("--out", default=None, help="directory of the markdown report")
    args = parser.parse_args(argv)
    n, h = args.n, args.h
    if n not in converged.TABLE_ORDER:
        raise ValueError(f"--n must be one of {sorted(converged.TABLE_ORDER)}, got {n}")
    L = converged.TABLE_ORDER[n]
    tablestore.build_dir().mkdir(parents=True, exist_ok=True)
    scratch = Path(tempfile.mkdtemp(prefix="direct_vs_correction_", dir=tablestore.build_dir()))
    try:
        # the two stores have the same name (model and L): one folder each
        corr_dir, direct_dir = scratch / "corrected", scratch / "direct"
        kw = {"scheduler": "serial", "check_samples": 0, "progress": True, "manifest": False}
        fts, w_fts, c_fts = timed(tablebuild.build_table, n, h, out=corr_dir, **kw)
        conv, w_conv, c_conv = timed(converged.build_converged, n, h, base=fts["path"],
                                     out=corr_dir, scheduler="serial", certify_table=False,
                                     check_samples=0, progress=True)
        direct, w_dir, c_dir = timed(tablebuild.build_table, n, h, "slit-multipole", {"L": L},
                                     out=direct_dir, **kw)
        certs = {}
        for label, path in (("corrected", conv["path"]), ("direct", direct["path"])):
            certs[label], w_c, _ = timed(converged.certify, path, scheduler="serial",
                                         progress=True, write=False)
            print(f"{label}: certificate {certs[label]['errors']} ({w_c:.0f} s)", flush=True)
            if label == "corrected":        # the same reference answers serve the direct table
                dest = converged.work_dir(n, h, direct_dir)
                dest.mkdir(parents=True, exist_ok=True)
                for f in converged.work_dir(n, h, corr_dir).glob("reference_*.npz"):
                    shutil.copy(f, dest / f.name)
        fine = nodes(fts["path"])
        coarse = converged.correction_grid(Table(fts["path"]).grid)
        small = coarse.n_gap * coarse.n_tilt
        ref = certs["direct"]["reference"]
        rows = [("corrected (fine slit-fts + coarse correction)", c_fts + c_conv, w_fts + w_conv,
                 f"{fine} slit-fts + {small} slit-fts + {small} slit-multipole",
                 certs["corrected"]["errors"]),
                ("direct (slit-multipole at every node)", c_dir, w_dir,
                 f"{fine} slit-multipole", certs["direct"]["errors"])]
        lines = [f"# Direct against corrected converged table, N = {n}, H = {h:g}, L = {L}", "",
                 f"`python scripts/direct_vs_correction.py --n {n} --h {h:g}`, serial builds in "
                 f"one process, {tablestore.now_iso()}.", "",
                 f"Both certified on the same {certs['direct']['samples']['count']} + "
                 f"{certs['direct']['samples']['near_contact']} samples against slit-multipole "
                 f"L_ref = {ref['L']} (its own change from L_ref - 1: "
                 + ", ".join(f"{k} {v:.1e}" for k, v in ref["change_from_L_minus_1"].items())
                 + ").", "",
                 "| construction | CPU s | wall s | evaluations | U' (γ̇d) | Ω (γ̇) | S (of max S_xy) |",
                 "|---|---|---|---|---|---|---|"]
        for label, cpu, wall, evals, err in rows:
            u = err["U'"]
            lines.append(f"| {label} | {cpu:.0f} | {wall:.0f} | {evals} | {u:.1e} | "
                         f"{err['Omega']:.1e} | {err['S']:.1e} |")
        lines += ["", f"CPU ratio direct / corrected: {c_dir / (c_fts + c_conv):.1f}."]
        text = "\n".join(lines) + "\n"
        print(text)
        if args.out:
            dest = Path(args.out) / f"direct_vs_correction_N{n}_H{h:g}.md"
            dest.write_text(text)
            print(f"written {dest}")
    finally:
        for folder in (scratch / "corrected", scratch / "direct"):
            shutil.rmtree(converged.work_dir(n, h, folder), ignore_errors=True)
        shutil.rmtree(scratch, ignore_errors=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
