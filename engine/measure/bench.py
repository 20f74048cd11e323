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

from chainslit.chain.registry import chain_response
from chainslit.hydro import greens
from chainslit.measure import accuracy
from chainslit.measure.scenes import (
    REFERENCE_L,
    REFERENCE_MODEL,
    difference,
    reference_options,
    scene_error,
    scenes,
    settings,
    timeit,
)


def run_bench(out_dir, quick=True, write_accuracy=None):
    """Measure every model on every scene; write bench.csv and bench.md; return the markdown.

    The same run measures table resolutions, integrator tolerances and ensemble
    sizes (:mod:`chainslit.measure.accuracy`); ``write_accuracy(rows, out_dir)``
    writes those rows and returns their markdown (the CLI passes the chart writer
    of :mod:`chainslit.figures.chart`; default: CSV and markdown only).
    """
    os.makedirs(out_dir, exist_ok=True)
    rows, ref_notes = [], []
    for label, n, h, x, p in scenes(quick):
        print(f"bench: {label}", flush=True)
        ref = chain_response(n, h, x, p, model=REFERENCE_MODEL, **reference_options(n))
        below = chain_response(n, h, x, p, model=REFERENCE_MODEL,
                               **reference_options(n, REFERENCE_L[n] - 1))
        ref_notes.append(f"{label}: L={REFERENCE_L[n]}, change from L={REFERENCE_L[n] - 1} "
                         f"{difference(below, ref, x):.1e}")
        for name, setting, opts in settings(n):
            # B023: timeit calls the lambda at once, within this iteration
            cost = timeit(lambda: chain_response(n, h, x, p, model=name, **opts),  # noqa: B023
                           repeat=2 if quick else 3, min_time=0.2 if n < 5 else 0.0)
            rows.append((label, name, setting, cost * 1e3,
                         scene_error(n, h, x, p, name, ref, opts)))
    xi, xj, h = 0.6, 1.4, 3.0
    t_pair = timeit(lambda: greens.wall_block(xi, xj, 1.0, 0.0, h))
    t_self = timeit(lambda: greens.wall_block(xi, xi, 0.0, 0.0, h))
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
    t0 = time.perf_counter()
    acc_rows = accuracy.measure(out_dir, rows, quick)
    write_accuracy = write_accuracy or accuracy.write_data
    lines += ["", f"Speed against accuracy ({time.perf_counter() - t0:.0f} s; "
                  "speed_accuracy.png / .csv / .md):", "", write_accuracy(acc_rows, out_dir)]
    text = "\n".join(lines)
    with open(os.path.join(out_dir, "bench.md"), "w") as fh:
        fh.write(text + "\n")
    return text


def orbit_rheology_lines(out_dir, quick):
    """Orbit replay and start-up ensemble timings, measured now.

    One period of N = 5, H = 7 (x = 2, theta = 80 deg, rtol 1e-8) from the shipped
    table, with scipy's solve_ivp on the same table right-hand side and (full run)
    from the direct engine; ensembles of N = 5, H = 7 to gammadot t = 1000.
    """
    from chainslit.dynamics.orbit_replay import source_for

    try:
        table = source_for(5, 7.0)
    except FileNotFoundError as exc:
        return [f"Orbit/ensemble benchmarks skipped: {exc}"]
    b = orbit_benchmark(table=table, direct=not quick, repeat=3 if quick else 5)
    out = ["| one period, N=5 H=7, rtol 1e-8 | seconds | ratio to table |", "|---|---:|---:|"]
    for key, label in (("table", "table replay (numba)"), ("scipy", "scipy solve_ivp, same RHS"),
                       ("direct", "direct engine")):
        sec = b.get(f"{key}_seconds")
        if sec is not None and math.isfinite(sec):
            out.append(f"| {label} | {sec:.4g} | {sec / b['table_seconds']:.3g} |")
    out += ["", *ensemble_lines(table, quick)]
    return out


def orbit_benchmark(n=5, h=7.0, x=2.0, theta=80.0, rtol=1e-8, atol=1e-10, table=None,
                    direct=True, repeat=5):
    """Time one period of an orbit from a table, from the direct engine and with scipy.

    Parameters
    ----------
    n, h, x, theta : chain, slit (d) and start (d, degrees; phi = 90 deg).
    rtol, atol : tolerances for all three integrations.
    table : a Table (default: ``find_table(n, h)``).
    direct : also replay with the direct engine (about a minute for N = 5).
    repeat : best of this many runs for the table and scipy timings.

    Returns
    -------
    dict of seconds, periods and ratios (direct/table, scipy/table) measured in this run.
    """
    from scipy.integrate import solve_ivp

    from chainslit.chain.direct import Direct
    from chainslit.dynamics.orbit_replay import replay, start_state
    from chainslit.tables.kernel import OUT_SIZE, table_point
    from chainslit.tables.table import find_table

    if table is None:
        table = find_table(n, h, model="slit-fts")
    p0 = start_state(theta)
    replay(table, x, p0, 5000.0, periods=1, rtol=rtol, atol=atol)  # warm-up
    best, orbit = math.inf, None
    for _ in range(repeat):
        start = time.perf_counter()
        orbit = replay(table, x, p0, 5000.0, periods=1, rtol=rtol, atol=atol)
        best = min(best, time.perf_counter() - start)
    k = table.kernel
    buf = np.empty(OUT_SIZE)

    def rhs(t, y):
        p = y[3:] / np.linalg.norm(y[3:])
        table_point(y[0], p[0], p[1], p[2], k.coef, k.geom, buf)
        om = buf[3:6]
        return np.concatenate([buf[0:3], np.cross(om, y[3:])])

    def crossing(t, y):
        return y[3]

    crossing.terminal = 3  # the start (p_x = 0) may or may not register as the first one
    y0 = np.array([x, 0.0, 0.0, 0.0, *p0[1:]])
    tols = np.array([atol, 1e30, 1e30, atol, atol, atol])
    sp_best, sol = math.inf, None
    for _ in range(max(1, repeat // 2)):
        start = time.perf_counter()
        sol = solve_ivp(rhs, (0.0, 5000.0), y0, method="RK45", rtol=rtol, atol=tols,
                        events=crossing)
        sp_best = min(sp_best, time.perf_counter() - start)
    tev = sol.t_events[0]
    sp_period = float(tev[2] - tev[0]) if len(tev) >= 3 else math.nan
    res = {"n": n, "h": h, "x": x, "theta": theta, "rtol": rtol,
           "table_seconds": best, "table_period": orbit.period, "table_steps": orbit.n_steps,
           "scipy_seconds": sp_best, "scipy_period": sp_period, "scipy_steps": int(sol.t.size),
           "scipy_over_table": sp_best / best}
    if direct:
        src = Direct(n, h)
        start = time.perf_counter()
        od = replay(src, x, p0, 5000.0, periods=1, rtol=rtol, atol=atol)
        secs = time.perf_counter() - start
        res.update(direct_seconds=secs, direct_period=od.period, direct_steps=od.n_steps,
                   direct_evaluations=od.n_evaluations, direct_over_table=secs / best,
                   direct_eps_min=od.eps_min)
    res["table_eps_min"] = orbit.eps_min
    return res


def integration_seconds(source, trajectories, seed=0, threads=None, t_limit=None, rtol=1e-7):
    """Wall time of integrating the trajectories of ``startup(source, trajectories, seed=seed)``
    alone (same kernel, same batches, no spline or sums): the baseline of the ensemble cost."""
    from chainslit.dynamics.ensemble_kernel import BATCH
    from chainslit.dynamics.ensembles import EnsemblePlan, run_ensemble_batches
    from chainslit.dynamics.orbit_replay import source_parts
    from chainslit.dynamics.runs import batch_range, check_threads

    parts = source_parts(source)
    n, h = int(source.n), float(source.h)
    plan = EnsemblePlan.make(n, h, trajectories, seed, np.zeros(1), 1e-5, rtol, t_limit or None)
    threads = check_threads(threads)
    t0 = time.perf_counter()
    wave = 2 * threads * BATCH       # startup's waves
    for lo in range(0, int(trajectories), wave):
        batches = list(batch_range(lo, min(lo + wave, int(trajectories)), BATCH))
        run_ensemble_batches(parts, plan, batches, threads, integrate_only=True)
    return time.perf_counter() - t0


def ensemble_lines(table, quick):
    """Start-up ensembles of N = 5, H = 7 to gammadot t = 1000 (2001 output times), measured now:
    the compiled kernel on every core and on one, and the same trajectories integrated alone."""
    import os as _os

    from chainslit.dynamics.ensembles import startup

    cores = _os.cpu_count() or 1
    startup(table, 2 * 256 * cores, 1000.0, seed=1)           # compile and warm up
    sizes = (10_000,) if quick else (10_000, 100_000)
    out = ["| ensemble N=5 H=7 to t=1000, 2001 times | trajectories | threads | wall s | "
           "ms per trajectory | integration alone, s | ratio |", "|---|---:|---:|---:|---:|---:|---:|"]
    for m in sizes:
        for threads in ((cores, 1) if m == 10_000 else (cores,)):
            t0 = time.perf_counter()
            startup(table, m, 1000.0, seed=0, threads=threads)
            wall = time.perf_counter() - t0
            alone = integration_seconds(table, m, seed=0, threads=threads)
            out.append(f"| compiled kernel | {m} | {threads} | {wall:.2f} | {1e3 * wall / m:.3f} | "
                       f"{alone:.2f} | {wall / alone:.2f} |")
    return out
