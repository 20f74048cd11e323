"""Paper quantities on the slit-fts tables against the converged tables, same seeds.

    python scripts/compare_converged.py --out docs/converged_vs_fts   # about ten minutes

Writes ``OUT.csv`` (one row per quantity and system: fts, converged, their
difference, the statistical error of each where there is one) and ``OUT.md``
(the table the README shows).  Quantities:

* Fig. 5: the period of a chain started in the midplane, aligned with the flow
  (theta = phi = 90 deg), H = 6, N = 2..5 (replay, rtol 1e-8: no statistics);
* Fig. 8: eps_min of the chain started at x_par = 1.2, theta_par = 90 deg, H = 6;
* Fig. 11: the percentage of closed trajectories with eps_min < 1e-3 at
  H/(Nd) = 1.1, 1.2, 1.5 (start-up ensembles; binomial standard error);
* Fig. 18: <S_xy>(t = 0) and the long-time <S_xy> over S_INF per chain at
  H/(Nd) = 1.2, 1.5, 2, 3, 4 (ensemble standard errors; the two ensembles use
  the same seed, so the same starting configurations);
* Table I: the channel-averaged sphere stresslet <S_sphere^H>/S_INF from the
  N = 1 tables (gap quadrature of chainslit.chain.sphere_results).
"""
import argparse
import csv
import math
import time
from pathlib import Path

import numpy as np

import chainslit
from chainslit.chain.geometry import S_INF
from chainslit.chain.sphere_results import TABLE1, gap_quadrature
from chainslit.dynamics.orbit_replay import replay, start_state

RATIOS_11 = (1.1, 1.2, 1.5)
RATIOS_18 = (1.2, 1.5, 2.0, 3.0, 4.0)


def _h(n, q):
    return round(q * n, 1)


def tables(n, h):
    """(slit-fts table, converged table) of (n, h)."""
    fts = chainslit.open_table(n, h, model="slit-fts")
    conv = chainslit.open_table(n, h)
    if not conv.meta.get("construction"):
        raise SystemExit(f"no converged table for n={n}, h={h:g}")
    return fts, conv


def orbit_rows():
    rows = []
    for n in (2, 3, 4, 5):
        fts, conv = tables(n, 6.0)
        for what, x, theta, key in (("Fig. 5 midplane period T", 3.0, 90.0, "period"),
                                    ("Fig. 8 eps_min at theta_par = 90, x_par = 1.2", 1.2, 90.0,
                                     "eps_min")):
            vals = [getattr(replay(t, x, start_state(theta), 5000.0, periods=1, rtol=1e-8,
                                   atol=1e-10), key) for t in (fts, conv)]
            rows.append((what, n, 6.0, vals[0], math.nan, vals[1], math.nan))
    return rows


def ensemble_rows(trajectories, threads):
    rows = []
    for n in (2, 3, 4, 5):
        for q in sorted(set(RATIOS_11) | set(RATIOS_18)):
            h = _h(n, q)
            res = [chainslit.startup(t, trajectories, 1000.0, seed=0, threads=threads)
                   for t in tables(n, h)]
            if q in RATIOS_11:
                f = [100 * r.near_contact_fraction(1e-3) for r in res]
                se = [100 * math.sqrt(max(v / 100 * (1 - v / 100), 1e-12) / r.eps_min.size)
                      for v, r in zip(f, res, strict=True)]
                rows.append(("Fig. 11 % with eps_min < 1e-3", n, h, f[0], se[0], f[1], se[1]))
            if q in RATIOS_18:
                for label, attr in (("Fig. 18 <S_xy>(0)/S_INF", "sxy_t0"),
                                    ("Fig. 18 long-time <S_xy>/S_INF", "sxy_long")):
                    v = [getattr(r, attr) for r in res]
                    rows.append((label, n, h, v[0][0], v[0][1], v[1][0], v[1][1]))
    return rows


def table1_rows():
    rows = []
    for h in sorted(TABLE1):
        g, w = gap_quadrature(h)
        vals = []
        for t in tables(1, h):
            _, _, s = t.response(0.5 + g, np.tile([0.0, 1.0, 0.0], (len(g), 1)))
            vals.append(float(np.sum(w * s[:, 0, 1] / S_INF) / (0.5 * (h - 1.0))))
        rows.append(("Table I <S_sphere^H>/S_INF", 1, h, vals[0], math.nan, vals[1], math.nan))
    return rows


def _fmt(v, se):
    if not math.isfinite(v):
        return "–"
    return f"{v:.4g}" if not math.isfinite(se) else f"{v:.4g} ± {se:.2g}"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default="docs/converged_vs_fts")
    parser.add_argument("--trajectories", type=int, default=10000)
    parser.add_argument("--threads", type=int, default=None)
    args = parser.parse_args(argv)
    start = time.perf_counter()
    rows = table1_rows() + orbit_rows() + ensemble_rows(args.trajectories, args.threads)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with open(out.with_suffix(".csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["quantity", "N", "H", "fts", "fts_se", "converged", "converged_se",
                    "difference", "difference_se"])
        for q, n, h, a, sa, b, sb in rows:
            se = math.hypot(sa, sb) if math.isfinite(sa) and math.isfinite(sb) else math.nan
            w.writerow([q, n, h, a, sa, b, sb, b - a, se])
    lines = ["| quantity | N | H/d | slit-fts tables | converged tables | converged − fts |",
             "|---|---|---|---|---|---|"]
    for q, n, h, a, sa, b, sb in rows:
        se = math.hypot(sa, sb) if math.isfinite(sa) and math.isfinite(sb) else math.nan
        lines.append(f"| {q} | {n} | {h:g} | {_fmt(a, sa)} | {_fmt(b, sb)} | {_fmt(b - a, se)} |")
    out.with_suffix(".md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    print(f"{time.perf_counter() - start:.0f} s; {args.trajectories} trajectories per ensemble, "
          f"seed 0")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
