"""Speed against accuracy: measurements, the chart, and tolerance-driven selection.

``chainslit bench`` measures, in one run on this machine, the cost and the
error of every method/setting the engine offers for a scene:

* models of the registry on sphere and chain scenes, slit-multipole at every
  order L below the reference (engine.bench; error against slit-multipole at
  a high L with a 2x refined k-quadrature);
* table resolutions and interpolation orders (presets tiny / coarse /
  default for N = 2, H = 4, each read with tensor cubic and tensor linear
  interpolation; error against the direct engine on random configurations,
  cost per ``Table.response`` evaluation);
* integrator tolerances (one period of N = 4, H = 6, x = 1.2, theta = 80 deg
  from the shipped table; error of the period and of eps_min against
  rtol = 1e-12);
* ensemble size (start-up on the shipped N = 2, H = 4 table; the standard
  error of <S_xy>(0)/S_INF against the cost).

Each row is (method, setting, scene, cost_s, error) plus the scene's kind and
parameters; :func:`write_outputs` writes them as CSV, a markdown table and a
log-log chart.  ``--tolerance TOL`` on ``response``, ``orbit`` and
``rheology`` is a lookup in such a file (default the committed
``engine/data/speed_accuracy.csv``): the cheapest measured row whose error
meets TOL.  Nothing is extrapolated beyond the measured rows; the errors are
those of the measurement (models against slit-multipole at a high order L,
whose own uncertainty the bench reports).
"""
import csv
import math
import os
import shutil
import time
from pathlib import Path

import numpy as np

DATA_FILE = Path(__file__).resolve().parent / "data" / "speed_accuracy.csv"
"""The committed measurements that ``--tolerance`` reads."""

COLUMNS = ("method", "setting", "scene", "cost_s", "error", "kind", "n", "h", "gap")
"""CSV columns: the five of the chart plus the scene's kind and (n, h, gap) for the lookup."""

RESOLUTIONS = ("tiny", "coarse", "default")
TABLE_ORDERS = (3, 1)
TABLE_METHODS = {3: "table cubic", 1: "table linear"}
"""Method name of the table rows per interpolation order (engine.tables.Table ``order``)."""
RTOLS = (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10)
RTOL_REFERENCE = 1e-12
ENSEMBLES = (100, 300, 1000)
ORBIT_SCENE = (4, 6.0, 1.2, 80.0)
TABLE_SCENE = (2, 4.0)
ORBIT_LABEL = "orbit N=4 H=6 x=1.2 theta=80"
ENSEMBLE_LABEL = "startup N=2 H=4"


def _row(method, setting, scene, cost_s, error, kind, n, h, gap=math.nan):
    """One measurement as a dict with the :data:`COLUMNS` keys."""
    return {"method": method, "setting": setting, "scene": scene, "cost_s": float(cost_s),
            "error": float(error), "kind": kind, "n": int(n), "h": float(h), "gap": float(gap)}


def model_rows(bench_rows, quick):
    """Rows of the model benchmark (engine.bench): (label, model, setting, ms, error) -> rows."""
    from engine.bench import scenes
    from engine.geometry import sphere_gaps

    where = {}
    for label, n, h, x, p in scenes(quick):
        lo, up = sphere_gaps(n, h, x, p)
        where[label] = (n, h, float(min(lo.min(), up.min())))
    return [_row(model, setting, label, ms * 1e-3, err, "model", *where[label])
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
    (engine.tablecheck) over the in-domain gap bands, the cost the best time
    of one vectorised ``Table.response`` call per point (s).

    Returns
    -------
    list of dict rows (kind ``table``), resolution-major.
    """
    from engine.tablebuild import build_table, make_grid
    from engine.tablecheck import measure_errors, sample_configurations
    from engine.tables import Table, open_table

    n, h = scene
    rows = []
    for res in resolutions:
        path = None
        if res == "default":
            try:
                shipped = open_table(n, h)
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
            cost = _best_time(lambda: table.response(x, p)) / len(x)
            setting = f"{res} {table.grid.n_gap}x{table.grid.n_tilt}"
            rows.append(_row(TABLE_METHODS[order], setting, f"table N={n} H={h:g}", cost, err,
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
    from engine.direct import Direct
    from engine.orbits import replay, start_state
    from engine.tables import open_table

    n, h, x, theta = scene
    table = open_table(n, h)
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
        cost = _best_time(lambda: run(table, rtol), repeat)
        rows.append(_row("table replay", f"rtol={rtol:.0e}", ORBIT_LABEL, cost, error(o),
                         "orbit", n, h, ref.eps_min))
    if direct:
        t0 = time.perf_counter()
        d = run(Direct(n, h), 1e-8)
        cost = time.perf_counter() - t0
        interp = max(abs(ref.period - d.period) / d.period,
                     abs(ref.eps_min - d.eps_min) / d.eps_min)
        rows.append(_row("table interpolation", "vs direct rtol=1e-08", ORBIT_LABEL,
                         rows[-1]["cost_s"], interp, "orbit", n, h, ref.eps_min))
        at8 = next((r["error"] for r in rows if r["setting"] == "rtol=1e-08"), math.nan)
        rows.append(_row("direct replay", "rtol=1e-08", ORBIT_LABEL, cost, at8, "orbit", n, h,
                         ref.eps_min))
    return rows


def ensemble_rows(sizes=ENSEMBLES, t_max=50.0, scene=TABLE_SCENE):
    """Ensemble size: standard error of <S_xy>(0)/S_INF against wall time (shipped table)."""
    from engine.rheology import startup
    from engine.tables import open_table

    n, h = scene
    table = open_table(n, h)
    startup(table, 2, 1.0)  # compile
    rows = []
    for m in sizes:
        t0 = time.perf_counter()
        res = startup(table, int(m), t_max, seed=0, n_times=101)
        cost = time.perf_counter() - t0
        rows.append(_row("ensemble", f"n={m}", ENSEMBLE_LABEL, cost, res.sxy_t0[1], "ensemble",
                         n, h))
    return rows


def measure(out_dir, bench_rows, quick=True):
    """All rows of one bench run: models, table resolutions, tolerances, ensembles."""
    rows = model_rows(bench_rows, quick)
    rows += table_rows(out_dir, samples=100 if quick else 200)
    rows += orbit_rows(rtols=RTOLS if not quick else RTOLS[::2], direct=not quick,
                       repeat=2 if quick else 3)
    rows += ensemble_rows()
    return rows


# --------------------------------------------------------------------------
# outputs
# --------------------------------------------------------------------------
def write_csv(rows, path):
    """Write rows (dicts with :data:`COLUMNS`) to ``path``, atomically (temp file + rename)."""
    tmp = f"{path}.tmp"
    with open(tmp, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=COLUMNS)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{r[k]:.6g}" if isinstance(r[k], float) else r[k]) for k in COLUMNS})
    os.replace(tmp, path)


def read_csv(path=None):
    """Read a speed-accuracy CSV (default :data:`DATA_FILE`) into rows.

    Raises
    ------
    FileNotFoundError
        When the file is missing (with the command that writes it).
    ValueError
        When a column is missing or a number does not parse.
    """
    path = Path(path) if path is not None else DATA_FILE
    if not path.is_file():
        raise FileNotFoundError(f"no speed-accuracy data at {path}; write it with "
                                "'chainslit bench --out DIR --commit-data'")
    rows = []
    with open(path, newline="") as fh:
        for i, r in enumerate(csv.DictReader(fh), start=2):
            try:
                rows.append(_row(r["method"], r["setting"], r["scene"], float(r["cost_s"]),
                                 float(r["error"]), r["kind"], int(r["n"]), float(r["h"]),
                                 float(r["gap"])))
            except (KeyError, TypeError, ValueError) as exc:
                raise ValueError(f"{path}: line {i} is not a speed-accuracy row ({exc})") from None
    return rows


def markdown(rows):
    """The rows as a markdown table (cost in ms, error in two significant digits)."""
    out = ["| scene | method | setting | ms | error |", "|---|---|---|---:|---:|"]
    out += [f"| {r['scene']} | {r['method']} | {r['setting']} | {1e3 * r['cost_s']:.4g} | "
            f"{r['error']:.1e} |" for r in rows]
    return "\n".join(out)


def plot(rows, path):
    """Log-log chart of cost against error, one labelled marker per method/setting."""
    from engine.plotting import pyplot

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(10, 7))
    markers = {"model": "o", "table": "s", "orbit": "^", "ensemble": "D"}
    floor = 1e-17  # an error of exactly 0 is drawn at the floor
    for label, group in _groups(rows):
        kind = group[0]["kind"]
        cost = np.array([r["cost_s"] for r in group])
        err = np.maximum([r["error"] for r in group], floor)
        ax.scatter(err, cost, marker=markers.get(kind, "x"), label=label, s=36)
        if kind == "model":                      # one line per scene through a model's orders
            for scene in dict.fromkeys(r["scene"] for r in group):
                idx = [i for i, r in enumerate(group) if r["scene"] == scene]
                if len(idx) > 1:
                    ax.plot(err[idx], cost[idx], "-", lw=0.6, color="0.6", zorder=0)
        for r, e, c in zip(group, err, cost):
            if kind == "model" and r["setting"] != "defaults":
                first = r is next(q for q in group if q["scene"] == r["scene"])
                text = f"{r['setting']} ({r['scene']})" if first else r["setting"]
            elif kind == "model":
                text = r["scene"]
            elif kind == "table" or r["method"] in ("table replay", "ensemble"):
                text = r["setting"]
            else:
                text = f"{r['method']} {r['setting']}"
            ax.annotate(text, (e, c), fontsize=6, xytext=(3, 2), textcoords="offset points")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("error (models: max |d U'|, |d Omega|, |d S|/S_INF; tables: normalised; "
                  "orbits: relative T / eps_min; ensemble: s.e. of <S_xy>(0)/S_INF)", fontsize=7)
    ax.set_ylabel("cost per call / period / ensemble (s)")
    ax.set_title("chainslit: speed against accuracy (measured on this machine)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _series(row):
    """Chart series of a row: its kind, except tables (one per interpolation order) and
    models (one per model)."""
    if row["kind"] == "model":
        return f"model {row['method']}"
    return row["method"] if row["kind"] == "table" else row["kind"]


def _groups(rows):
    """(series label, rows) in order of first appearance (:func:`_series`)."""
    labels = list(dict.fromkeys(_series(r) for r in rows))
    return [(k, [r for r in rows if _series(r) == k]) for k in labels]


def write_outputs(rows, out_dir, commit_data=False):
    """Write speed_accuracy.{csv,md,png} into ``out_dir``; optionally copy the CSV to DATA_FILE
    and the chart beside it (engine/data/speed_accuracy.png).

    Returns
    -------
    str : the markdown table.
    """
    os.makedirs(out_dir, exist_ok=True)
    csv_path = os.path.join(out_dir, "speed_accuracy.csv")
    write_csv(rows, csv_path)
    text = markdown(rows)
    with open(os.path.join(out_dir, "speed_accuracy.md"), "w") as fh:
        fh.write(text + "\n")
    plot(rows, os.path.join(out_dir, "speed_accuracy.png"))
    if commit_data:
        for src, dst in ((csv_path, DATA_FILE),
                         (os.path.join(out_dir, "speed_accuracy.png"), DATA_FILE.with_suffix(".png"))):
            tmp = f"{dst}.tmp"
            shutil.copyfile(src, tmp)
            os.replace(tmp, dst)
    return text


# --------------------------------------------------------------------------
# selection: a lookup in the measured rows
# --------------------------------------------------------------------------
class Choice(dict):
    """The picked row plus ``reason`` (one line saying what was measured)."""


def check_tolerance(tol):
    """``tol`` as a float, or ValueError naming --tolerance."""
    try:
        val = float(tol)
    except (TypeError, ValueError):
        raise ValueError(f"--tolerance must be a number > 0, got {tol!r}") from None
    if not (math.isfinite(val) and val > 0):
        raise ValueError(f"--tolerance must be a finite number > 0, got {tol!r}")
    return val


def _cheapest(rows, tol, what):
    """The cheapest row with error <= tol, or ValueError listing the best measured."""
    ok = [r for r in rows if math.isfinite(r["error"]) and r["error"] <= tol]
    if not ok:
        best = min(rows, key=lambda r: r["error"])
        raise ValueError(f"no measured {what} meets --tolerance {tol:g}: the smallest measured "
                         f"error is {best['error']:.2g} ({best['method']} {best['setting']}, "
                         f"{best['scene']})")
    pick = Choice(min(ok, key=lambda r: r["cost_s"]))
    pick["reason"] = (f"cheapest measured {what} with error <= {tol:g}: measured error "
                      f"{pick['error']:.2g} at {_cost_text(pick['cost_s'])} on "
                      f"'{pick['scene']}'")
    return pick


def _cost_text(seconds):
    """Cost in ms or s."""
    return f"{1e3 * seconds:.3g} ms" if seconds < 1 else f"{seconds:.3g} s"


def nearest_scene(rows, n, h, gap):
    """The measured model scene nearest to (n, h, gap) in log distance, same sphere/chain class."""
    scenes = {}
    for r in rows:
        if r["kind"] == "model" and (r["n"] == 1) == (n == 1):
            scenes[r["scene"]] = (r["n"], r["h"], r["gap"])
    if not scenes:
        raise ValueError(f"no measured model scene for {'a sphere' if n == 1 else 'a chain'}")

    def dist(v):
        vn, vh, vg = v
        hh = h if math.isfinite(h) else 1e6
        gg = gap if math.isfinite(gap) else 1e6
        return (abs(math.log(n / vn)) + abs(math.log(hh / vh))
                + 0.5 * abs(math.log(max(gg, 1e-12) / max(vg, 1e-12))))

    return min(scenes, key=lambda s: dist(scenes[s]))


def pick_model(tol, n, h, x, p, path=None):
    """Cheapest registry model whose measured error on the nearest scene meets ``tol``.

    Returns
    -------
    Choice with ``method`` (the model name), ``options`` (its model options, e.g.
    {"L": 3} for a measured multipole order), ``error``, ``cost_s``, ``scene``,
    ``reason``.
    """
    from engine.geometry import sphere_gaps

    tol = check_tolerance(tol)
    rows = read_csv(path)
    if math.isfinite(h):
        lo, up = sphere_gaps(n, h, x, p)
        gap = float(min(lo.min(), up.min()))
    else:
        gap = math.inf
    scene = nearest_scene(rows, n, h, gap)
    pick = _cheapest([r for r in rows if r["kind"] == "model" and r["scene"] == scene], tol,
                     f"model for the scene class of '{scene}'")
    pick["options"] = ({"L": int(pick["setting"].split("=", 1)[1])}
                       if pick["setting"].startswith("L=") else {})
    pick["reason"] += "; errors are against slit-multipole at a high order L (engine.bench)"
    return pick


def pick_orbit(tol, path=None):
    """Cheapest measured (source, rtol) whose error on the period meets ``tol``.

    A table replay's error is its integration error against rtol = 1e-12 plus,
    when the data holds it, the table's interpolation error measured against
    the direct engine.

    Returns
    -------
    Choice with ``source`` ('table' or 'direct') and ``rtol`` added.
    """
    tol = check_tolerance(tol)
    rows = [dict(r) for r in read_csv(path) if r["kind"] == "orbit"]
    if not rows:
        raise ValueError("the speed-accuracy data holds no orbit measurements")
    interp = next((r["error"] for r in rows if r["method"] == "table interpolation"), 0.0)
    cand = []
    for r in rows:
        if r["method"] == "table replay":
            r["error"] = r["error"] + interp
            r["source"] = "table"
        elif r["method"] == "direct replay":
            r["source"] = "direct"
        else:
            continue
        r["rtol"] = float(r["setting"].split("=", 1)[1])
        cand.append(r)
    pick = _cheapest(cand, tol, "orbit source/tolerance")
    pick["reason"] += (" (integration error vs rtol=1e-12" +
                       (f" + table interpolation error {interp:.2g} vs direct)" if interp else ")"))
    return pick


def pick_ensemble(tol, path=None):
    """Smallest measured ensemble whose standard error of <S_xy>(0)/S_INF meets ``tol``.

    Returns
    -------
    Choice with ``trajectories`` added.
    """
    tol = check_tolerance(tol)
    rows = [r for r in read_csv(path) if r["kind"] == "ensemble"]
    if not rows:
        raise ValueError("the speed-accuracy data holds no ensemble measurements")
    pick = _cheapest(rows, tol, "ensemble size")
    pick["trajectories"] = int(pick["setting"].split("=", 1)[1])
    pick["reason"] += " (standard error of <S_xy>(0)/S_INF)"
    return pick
