"""Speed against accuracy: the measurements of ``chainslit bench`` and their CSV and markdown.

``chainslit bench`` measures, in one run on this machine, the cost and the
error of every method/setting the engine offers for a scene:

* models of the registry on sphere and chain scenes, slit-multipole at every
  order L below the reference (chainslit.measure.bench; error against slit-multipole at
  a high L with a 2x refined k-quadrature);
* table resolutions and interpolation orders (presets tiny / coarse /
  default for N = 2, H = 4, each read with tensor cubic and tensor linear
  interpolation; error against the direct engine on random configurations,
  cost per ``Table.response`` evaluation);
* integrator tolerances (one period of N = 4, H = 6, x = 1.2, theta = 80 deg
  from the shipped table; error of the period and of eps_min against
  rtol = 1e-12);
* ensemble size (start-up on the shipped N = 2, H = 4 table; the standard
  error of <S_xy>(0)/S_INF against the cost);
* converged tables (:func:`certified_rows`: the cost of one lookup and the certified
  error against slit-multipole at L_ref).

Each row (:func:`chainslit.measure.speeddata.row`) is (method, setting, scene, cost_s,
error) plus the scene's kind and (n, h, gap); :func:`write_data` writes them as CSV and a
markdown table, and :func:`chainslit.figures.chart.write_outputs` adds the log-log chart.
``--tolerance TOL`` on ``response``, ``orbit`` and ``rheology`` is a lookup in such a file
(:mod:`chainslit.measure.lookup`; default the committed
``engine/measure/data/speed_accuracy.csv``): the cheapest measured row whose error
meets TOL.  Nothing is extrapolated beyond the measured rows; the errors are
those of the measurement (models against slit-multipole at a high order L,
whose own uncertainty the bench reports).
"""
import math
import os
import time
from pathlib import Path

from chainslit.measure.speeddata import markdown, row, write_speed_csv

RESOLUTIONS = ("tiny", "coarse", "default")
TABLE_ORDERS = (3, 1)
TABLE_METHODS = {3: "table cubic", 1: "table linear"}
"""Method name of the table rows per interpolation order (chainslit.tables.table.Table ``order``)."""
RTOLS = (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10)
RTOL_REFERENCE = 1e-12
ENSEMBLES = (100, 300, 1000)
ORBIT_SCENE = (4, 6.0, 1.2, 80.0)
TABLE_SCENE = (2, 4.0)
ORBIT_LABEL = "orbit N=4 H=6 x=1.2 theta=80"
ENSEMBLE_LABEL = "startup N=2 H=4"


def model_rows(bench_rows, quick):
    """Rows of the model benchmark (chainslit.measure.bench): (label, model, setting, ms, error) -> rows."""
    from chainslit.chain.geometry import sphere_gaps
    from chainslit.measure.scenes import scenes

    where = {}
    for label, n, h, x, p in scenes(quick):
        lo, up = sphere_gaps(n, h, x, p)
        where[label] = (n, h, float(min(lo.min(), up.min())))
    return [row(model, setting, label, ms * 1e-3, err, "model", *where[label])
            for label, model, setting, ms, err in bench_rows]


def _best_time(fun, repeat=3):
    """Best wall time of ``repeat`` calls after one warm-up call (seconds)."""
    fun()
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fun()
        best = min(best, time.perf_counter() - t0)
    return best


def table_rows(out_dir, resolutions=RESOLUTIONS, samples=200, seed=1, scene=TABLE_SCENE,
               orders=TABLE_ORDERS):
    """Table resolutions x interpolation orders: error vs Direct and cost per evaluation.

    The ``default`` preset is the shipped table's grid; it is reused from the
    shipped tables/ when the grids agree, every other preset is built (or
    reused) serially under ``out_dir/tables/<preset>``.  Each store is read
    once per order in ``orders`` (3: tensor cubic B-spline, 1: tensor linear;
    method :data:`TABLE_METHODS`) and measured on the same ``samples`` random
    configurations: the error is the largest normalised error
    (chainslit.tables.check) over the in-domain gap bands, the cost the best time
    of one vectorised ``Table.response`` call per point (s).

    Returns
    -------
    list of dict rows (kind ``table``), resolution-major.
    """
    from chainslit.tables.build import build_table, make_grid
    from chainslit.tables.check import measure_errors, sample_configurations
    from chainslit.tables.table import Table, find_table

    n, h = scene
    rows = []
    for res in resolutions:
        path = None
        if res == "default":
            try:
                shipped = find_table(n, h, model="slit-fts")
                want = make_grid(n, h, res, shipped.lubricated)
                if (shipped.grid.n_gap, shipped.grid.n_tilt) == (want.n_gap, want.n_tilt):
                    path = shipped.path
            except (FileNotFoundError, ValueError):
                path = None
        if path is None:
            path = build_table(n, h, resolution=res, out=Path(out_dir) / "tables" / res,
                               scheduler="serial", check_samples=0, progress=False,
                               manifest=False)["path"]
        for order in orders:
            table = Table(path, order=order)
            errs = measure_errors(table, count=samples, seed=seed)
            err = max(b["max"] for label, b in errs["bands"].items()
                      if "extrapolated" not in label and b.get("max") is not None)
            x, p, _ = sample_configurations(n, h, samples, seed, table.grid.eps_min,
                                            table.grid.c_end)
            cost = _best_time(lambda: table.response(x, p)) / len(x)  # noqa: B023 (called at once)
            setting = f"{res} {table.grid.n_gap}x{table.grid.n_tilt}"
            rows.append(row(TABLE_METHODS[order], setting, f"table N={n} H={h:g}", cost, err,
                             "table", n, h))
    return rows


def orbit_rows(rtols=RTOLS, direct=False, repeat=3, scene=ORBIT_SCENE):
    """Integrator tolerances: one period from the shipped table against rtol = 1e-12.

    error = max(|T - T_ref| / T_ref, |eps_min - eps_ref| / eps_ref); cost =
    best wall time of one period.  With ``direct`` the direct engine replays the
    same period at rtol = 1e-8 (one timed run): a ``table interpolation`` row
    holds the deviation of the rtol = 1e-12 table orbit from it (the table's own
    error on the period), and a ``direct replay`` row its cost, with the
    integration error measured for the same stepper at rtol = 1e-8 on the table
    (the direct engine has no interpolation error).

    Returns
    -------
    list of dict rows (kind ``orbit``).
    """
    from chainslit.chain.direct import Direct
    from chainslit.dynamics.orbit_replay import replay, start_state
    from chainslit.tables.table import find_table

    n, h, x, theta = scene
    table = find_table(n, h, model="slit-fts")
    p0 = start_state(theta)

    def run(src, rtol):
        return replay(src, x, p0, 5000.0, periods=1, rtol=rtol, atol=min(1e-10, 1e-2 * rtol))

    ref = run(table, RTOL_REFERENCE)
    if not math.isfinite(ref.period):
        raise RuntimeError(f"reference orbit did not close: {ref.status}")

    def error(o):
        return max(abs(o.period - ref.period) / ref.period,
                   abs(o.eps_min - ref.eps_min) / ref.eps_min)

    rows = []
    for rtol in rtols:
        o = run(table, rtol)
        cost = _best_time(lambda: run(table, rtol), repeat)  # noqa: B023 (called at once)
        rows.append(row("table replay", f"rtol={rtol:.0e}", ORBIT_LABEL, cost, error(o),
                         "orbit", n, h, ref.eps_min))
    if direct:
        t0 = time.perf_counter()
        d = run(Direct(n, h), 1e-8)
        cost = time.perf_counter() - t0
        interp = max(abs(ref.period - d.period) / d.period,
                     abs(ref.eps_min - d.eps_min) / d.eps_min)
        rows.append(row("table interpolation", "vs direct rtol=1e-08", ORBIT_LABEL,
                         rows[-1]["cost_s"], interp, "orbit", n, h, ref.eps_min))
        at8 = next((r["error"] for r in rows if r["setting"] == "rtol=1e-08"), math.nan)
        rows.append(row("direct replay", "rtol=1e-08", ORBIT_LABEL, cost, at8, "orbit", n, h,
                         ref.eps_min))
    return rows


def ensemble_rows(sizes=ENSEMBLES, t_max=50.0, scene=TABLE_SCENE):
    """Ensemble size: standard error of <S_xy>(0)/S_INF against wall time (shipped table)."""
    from chainslit.dynamics.ensembles import startup
    from chainslit.tables.table import find_table

    n, h = scene
    table = find_table(n, h, model="slit-fts")
    startup(table, 2, 1.0)  # compile
    rows = []
    for m in sizes:
        t0 = time.perf_counter()
        res = startup(table, int(m), t_max, seed=0, n_times=101)
        cost = time.perf_counter() - t0
        rows.append(row("ensemble", f"n={m}", ENSEMBLE_LABEL, cost, res.sxy_t0[1], "ensemble",
                         n, h))
    return rows


def certified_rows(path=None, repeat=200):
    """One row per converged table in the lookup order (or ``path``): the cost of one lookup
    (Table.response of one configuration, best of ``repeat``) and the certified total error
    in the models' measure: the largest of its U' (gammadot d), Omega (gammadot) and S errors,
    S in units of S_INF (the certificate's S error times its max |S_xy| / S_INF), against
    slit-multipole at L_ref over the whole domain (chainslit.tables.converged)."""
    import numpy as np

    from chainslit.chain.geometry import S_INF
    from chainslit.tables.table import Table, available_tables

    rows = []
    for entry in available_tables(path):
        if not entry["converged"] or entry["status"] != "complete":
            continue
        table = Table(entry["path"])
        cert = table.meta.get("certificate")
        if not cert:
            continue
        n, h = table.n, table.h
        p = np.array([0.3, 0.6, np.sqrt(1.0 - 0.45)]) if n > 1 else np.array([0.0, 1.0, 0.0])
        if (n - 1) * p[0] + 1.0 >= h:
            p = np.array([0.0, 0.6, 0.8])
        x = 0.5 * h
        cost = _best_time(lambda: table.response(x, p), repeat)  # noqa: B023 (called at once)
        e = cert["errors"]
        err = max(e["U'"], e["Omega"], e["S"] * cert["scale"]["max_abs_Sxy"] / S_INF)
        rows.append(row("converged table", f"L={table.options.get('L')} vs L={cert['reference']['L']}",
                        f"table N={n} H={h:g}", cost, err, "certified", n, h))
    return rows


def measure(out_dir, bench_rows, quick=True):
    """All rows of one bench run: models, table resolutions, tolerances, ensembles and the
    converged tables' certificates."""
    rows = model_rows(bench_rows, quick)
    rows += table_rows(out_dir, samples=100 if quick else 200)
    rows += orbit_rows(rtols=RTOLS if not quick else RTOLS[::2], direct=not quick,
                       repeat=2 if quick else 3)
    rows += ensemble_rows()
    rows += certified_rows()
    return rows


def write_data(rows, out_dir):
    """Write speed_accuracy.csv and speed_accuracy.md into ``out_dir``; return the markdown."""
    os.makedirs(out_dir, exist_ok=True)
    write_speed_csv(rows, os.path.join(out_dir, "speed_accuracy.csv"))
    text = markdown(rows)
    with open(os.path.join(out_dir, "speed_accuracy.md"), "w") as fh:
        fh.write(text + "\n")
    return text
