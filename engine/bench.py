"""Cost and accuracy of the engine's models, measured on this machine.

Every number is measured in the run that prints it: wall time per call after
compilation (best of ``repeat`` loops), and the deviation from the reference
in the response normalised by the scale of each quantity (|U'| by gammadot d,
Omega by gammadot, S by S_INF).  The reference is the most accurate model
built: ``slit-multipole`` at a high order L (per scene, :data:`REFERENCE_L`)
with a 2x refined k-quadrature; its own uncertainty (the change from L - 1
to L) is reported with it.  slit-multipole is also measured at every lower
L, which charts cost against L.
"""
import csv
import math
import os
import platform
import time

import numpy as np

from engine import greens
from engine.geometry import S_INF, orientation
from engine.registry import chain_response, models

REFERENCE_MODEL = "slit-multipole"
REFERENCE_L = {1: 12, 2: 8, 5: 6, 8: 5}
"""Multipole order of the reference per chain length (cost grows ~ N^2 L^4)."""


def reference_options(n, order=None):
    """Options of the reference model for an n-sphere scene (order overrides L)."""
    return {"L": order or REFERENCE_L[n], "quad_scale": 2.0}


def settings(n):
    """(model, setting label, options) measured on an n-sphere scene."""
    out = [(name, "defaults", {}) for name in models() if name != REFERENCE_MODEL]
    out += [(REFERENCE_MODEL, f"L={L}", {"L": L}) for L in range(2, REFERENCE_L[n])]
    return out


def _timeit(fun, repeat=3, min_time=0.2):
    fun()  # compile / warm caches
    best = math.inf
    for _ in range(repeat):
        count, t0 = 0, time.perf_counter()
        while True:
            fun()
            count += 1
            el = time.perf_counter() - t0
            if el > min_time:
                break
        best = min(best, el / count)
    return best


def _scene_error(n, h, x, p, model, ref, options=None):
    return _difference(chain_response(n, h, x, p, model=model, **(options or {})), ref, x)


def _difference(r, ref, x):
    """max(|dU'|, |dOmega|, |dS|/S_INF) between two responses."""
    du = np.abs((r.U - x * np.eye(3)[1]) - (ref.U - x * np.eye(3)[1])).max()
    dw = np.abs(r.Omega - ref.Omega).max()
    ds = np.abs(r.S - ref.S).max() / S_INF
    return float(max(du, dw, ds))


def scenes(quick):
    """(label, n, h, x, p) of the benchmarked configurations."""
    p_tilt = orientation(math.radians(80), math.radians(60))
    out = [("sphere H=2.4 x=0.6", 1, 2.4, 0.6, orientation(0.0, 0.0)),
           ("sphere H=10 x=5", 1, 10.0, 5.0, orientation(0.0, 0.0)),
           ("N=2 H=4 centre", 2, 4.0, 2.0, p_tilt),
           ("N=5 H=7 centre", 5, 7.0, 3.5, p_tilt)]
    if not quick:
        out.append(("N=8 H=9 centre", 8, 9.0, 4.5, p_tilt))
    return out


def run_bench(out_dir, quick=True, commit_data=False):
    """Measure every model on every scene; write bench.csv and bench.md; return the markdown.

    The same run measures table resolutions, integrator tolerances and ensemble
    sizes and writes the speed-accuracy chart, CSV and markdown
    (engine.accuracy); ``commit_data`` copies the CSV to
    ``engine/data/speed_accuracy.csv``, the data ``--tolerance`` reads.
    """
    os.makedirs(out_dir, exist_ok=True)
    rows, ref_notes = [], []
    for label, n, h, x, p in scenes(quick):
        print(f"bench: {label}", flush=True)
        ref = chain_response(n, h, x, p, model=REFERENCE_MODEL, **reference_options(n))
        below = chain_response(n, h, x, p, model=REFERENCE_MODEL,
                               **reference_options(n, REFERENCE_L[n] - 1))
        ref_notes.append(f"{label}: L={REFERENCE_L[n]}, change from L={REFERENCE_L[n] - 1} "
                         f"{_difference(below, ref, x):.1e}")
        for name, setting, opts in settings(n):
            cost = _timeit(lambda: chain_response(n, h, x, p, model=name, **opts),
                           repeat=2 if quick else 3, min_time=0.2 if n < 5 else 0.0)
            rows.append((label, name, setting, cost * 1e3,
                         _scene_error(n, h, x, p, name, ref, opts)))
    xi, xj, h = 0.6, 1.4, 3.0
    t_pair = _timeit(lambda: greens.wall_block(xi, xj, 1.0, 0.0, h))
    t_self = _timeit(lambda: greens.wall_block(xi, xi, 0.0, 0.0, h))
    with open(os.path.join(out_dir, "bench.csv"), "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(("scene", "model", "setting", "ms_per_call", "max_error_vs_reference"))
        w.writerows(rows)
    lines = [f"Machine: {platform.machine()}, {os.cpu_count()} cores, Python "
             f"{platform.python_version()}; reference: {REFERENCE_MODEL} at order L with "
             "quad_scale=2 (" + "; ".join(ref_notes) + ").",
             "", "| scene | model | setting | ms / call | max error vs reference |",
             "|---|---|---|---:|---:|"]
    lines += [f"| {s} | {m} | {st} | {c:.2f} | {e:.1e} |" for s, m, st, c, e in rows]
    lines += ["", f"Two-wall wall part, one sphere pair (rho = 1): {t_pair * 1e3:.2f} ms; "
                  f"self term: {t_self * 1e3:.2f} ms."]
    lines += ["", *orbit_rheology_lines(out_dir, quick)]
    from engine import accuracy

    t0 = time.perf_counter()
    acc_rows = accuracy.measure(out_dir, rows, quick)
    lines += ["", f"Speed against accuracy ({time.perf_counter() - t0:.0f} s; "
                  "speed_accuracy.png / .csv / .md):", "",
              accuracy.write_outputs(acc_rows, out_dir, commit_data)]
    text = "\n".join(lines)
    with open(os.path.join(out_dir, "bench.md"), "w") as fh:
        fh.write(text + "\n")
    return text


def orbit_rheology_lines(out_dir, quick):
    """Orbit replay (issue 5) and start-up ensemble (issue 6) timings, measured now.

    One period of N = 5, H = 7 (x = 2, theta = 80 deg, rtol 1e-8) from the shipped
    table, with scipy's solve_ivp on the same table right-hand side and (full run)
    from the direct engine; ensembles of N = 5, H = 7 to gammadot t = 1000.
    """
    from engine.orbitfigs import benchmark
    from engine.rheofigs import source_for
    from engine.rheology import startup

    try:
        table = source_for(5, 7.0)
    except FileNotFoundError as exc:
        return [f"Orbit/ensemble benchmarks skipped: {exc}"]
    b = benchmark(table=table, out_dir=out_dir, direct=not quick, repeat=3 if quick else 5)
    out = ["| one period, N=5 H=7, rtol 1e-8 | seconds | ratio to table |", "|---|---:|---:|"]
    for key, label in (("table", "table replay (numba)"), ("scipy", "scipy solve_ivp, same RHS"),
                       ("direct", "direct engine")):
        sec = b.get(f"{key}_seconds")
        if sec is not None and math.isfinite(sec):
            out.append(f"| {label} | {sec:.4g} | {sec / b['table_seconds']:.3g} |")
    sizes = (1000,) if quick else (1000, 10000)
    out += ["", "| ensemble N=5 H=7 to t=1000 | trajectories | wall s | ms per trajectory |",
            "|---|---:|---:|---:|"]
    per = None
    for m in sizes:
        t0 = time.perf_counter()
        startup(table, m, 1000.0, seed=0, chunks=max(1, m // 250))
        wall = time.perf_counter() - t0
        per = wall / m
        out.append(f"| serial, one process | {m} | {wall:.2f} | {1e3 * per:.3f} |")
    out.append(f"\nLinear scaling from the largest run: 1e5 trajectories ~ {1e5 * per:.0f} s "
               "on one core (trajectories are independent; `chainslit rheology --workers` or "
               "`--scheduler` splits them over Dask processes).")
    return out
