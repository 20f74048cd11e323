"""``chainslit brownian``: Brownian chains between the walls at one or several Péclet numbers.

Writes brownian.csv (the transient means and standard errors), steady.csv (steady-state
stresses per chain over S_INF, hydrodynamic, Brownian and total), distributions.csv, a
JSON summary and a figure (PNG + SVG).  Times in 1/gammadot (1/D_r0 at Pe = 0).
"""
import json
import os

from chainslit.cli.common import (
    add_contact_argument,
    add_flow_arguments,
    contact_from_args,
    flow_from_args,
)


def add_brownian_arguments(parser):
    """Brownian chains in shear between the walls: steady rheology against Pe."""
    parser.add_argument("--n", type=int, required=True, help="spheres per chain")
    parser.add_argument("--h", type=float, required=True, help="wall separation H/d")
    parser.add_argument("--pe", type=float, nargs="+", required=True,
                        help="Péclet number(s) gammadot/D_r0 (>= 0; 0: no shear)")
    parser.add_argument("--trajectories", type=int, default=1000, help="chains per run")
    parser.add_argument("--t-max", type=float, default=None,
                        help="last time (default: ten rotational and translational relaxation "
                             "times plus three Jeffery periods, chainslit.figures.brownian_figs)")
    parser.add_argument("--t-steady", type=float, default=None,
                        help="start of the steady-state window (default t_max/2)")
    parser.add_argument("--dt", type=float, default=None, help="time step (default: automatic)")
    parser.add_argument("--seed", type=int, default=0, help="seed")
    parser.add_argument("--max-memory", type=float, default=None,
                        help="bytes a run may use beyond its tables (default: half the memory "
                             "available; larger requests are refused up front)")
    parser.add_argument("--threads", type=int, default=None, help="threads (default: all)")
    parser.add_argument("--table-dir", default=None, help="directory of the tables")
    parser.add_argument("--out", default="brownian-out", help="output directory")
    add_flow_arguments(parser)
    add_contact_argument(parser)


def run_brownian(args):
    """Run :func:`chainslit.brownian` for each --pe (see :func:`add_brownian_arguments`)."""
    from tqdm.auto import tqdm

    import chainslit
    from chainslit.dynamics.brownian_runs import default_t_max, plan_brownian
    from chainslit.figures import style
    from chainslit.figures.brownian_figs import plot_runs
    from chainslit.figures.plotting import write_csv
    from chainslit.tables.store import jsonable

    flow = flow_from_args(args)
    source = chainslit.open_table(args.n, args.h, path=args.table_dir,
                                  flow=flow if len(flow.table_drives(args.h)) > 1 else None)
    runs = {}
    for pe in args.pe:     # every argument checked before any run or progress bar
        t_max = args.t_max if args.t_max is not None else default_t_max(args.n, args.h, pe)
        kwargs = {"seed": args.seed, "dt": args.dt, "threads": args.threads,
                  "t_steady": args.t_steady, "max_memory": getattr(args, "max_memory", None),
                  "flow": flow, "contact": contact_from_args(args)}
        plan_brownian(source, pe, args.trajectories, t_max, **kwargs)
        runs[pe] = (t_max, kwargs)
    results = {}
    for pe, (t_max, kwargs) in runs.items():
        bar = None

        def report(done, total, pe=pe):
            nonlocal bar
            if bar is None:
                bar = tqdm(total=total, desc=f"Brownian Pe={pe:g}", unit="chain", leave=False)
            bar.update(done - bar.n)

        try:
            results[pe] = chainslit.brownian(source, pe, args.trajectories, t_max,
                                             progress=report, **kwargs)
        finally:
            if bar is not None:
                bar.close()
    os.makedirs(args.out, exist_ok=True)
    write_csv(os.path.join(args.out, "steady.csv"), ("pe", "part", "quantity", "mean", "se"),
              [(pe, *row) for pe, r in results.items() for row in r.steady_table()])
    trows = []
    for pe, r in results.items():
        for i, t in enumerate(r.t):
            trows.append((pe, t, *(v for part in ("hydro", "brownian", "total")
                                   for q in ("Sxy", "S1", "S2")
                                   for v in (r.mean[part][q][i], r.se[part][q][i]))))
    header = ("pe", "t", *(f"{part}_{q}_{k}" for part in ("hydro", "brownian", "total")
                           for q in ("Sxy", "S1", "S2") for k in ("mean", "se")))
    write_csv(os.path.join(args.out, "brownian.csv"), header, trows)
    drows = []
    for pe, r in results.items():
        for name, (edges, dens) in (("x/H", r.height), ("p_x", r.tilt)):
            drows += [(pe, name, a, b, d) for a, b, d in zip(edges[:-1], edges[1:], dens, strict=True)]
    write_csv(os.path.join(args.out, "distributions.csv"),
              ("pe", "variable", "low", "high", "density"), drows)
    summary = {str(pe): {"info": r.info, "steady": r.steady, "rejected": r.rejected,
                         "stuck": r.stuck, "axial": _axial(r)} for pe, r in results.items()}
    if flow != chainslit.flows.DEFAULT:
        from chainslit.dynamics.channel import flow_rate_change

        for pe, r in results.items():
            if pe > 0:
                ch = flow_rate_change(r)
                summary[str(pe)]["flow_rate_change"] = ch
                ax = summary[str(pe)]["axial"]
                print(f"Pe = {pe:g}: drift {ax['velocity']:.4f} d per time, axial dispersion "
                      f"{ax['dispersion']:.4g} d^2 per time, flow-rate change dQ/Q0 = "
                      f"{ch['per_density_long'][0]:.4f} +- {ch['per_density_long'][1]:.4f} per "
                      f"unit c d^3 (first moment of the traction only, docs/poiseuille.md)")
    with open(os.path.join(args.out, "brownian.json"), "w") as fh:
        json.dump(jsonable(summary), fh, indent=1)
    with style.style_context():
        files = plot_runs(results, args.out, stem="brownian_run")
    lines = [f"N = {args.n}, H = {args.h:g}, source {source.path.name} and mobility "
             f"{os.path.basename(next(iter(results.values())).info['mobility']['path'])}"]
    for pe, r in results.items():
        lines.append(f"Pe = {pe:g}: {r.info['trajectories']} chains x {r.info['steps']} steps "
                     f"(dt {r.info['dt']:.3g}) in {r.info['seconds']:.1f} s "
                     f"({r.info['steps_per_second'] / 1e6:.2f} M steps/s), rejected {r.rejected}")
        for part, q, m, s in r.steady_table():
            lines.append(f"    {part:9s} {q:4s} {m:+.5f} ± {s:.5f}")
    lines.append(f"wrote {args.out}/: steady.csv, brownian.csv, distributions.csv, brownian.json, "
                 + ", ".join(files))
    print("\n".join(lines))
    return 0


def _axial(r):
    """Mean axial velocity and dispersion coefficient from the second half of the run: the
    slopes of <y - y0> and of half its variance (d per time, d^2 per time)."""
    import numpy as np

    k = len(r.t) // 2
    span = float(r.t[-1] - r.t[k])
    if span <= 0:
        return {"velocity": float("nan"), "dispersion": float("nan")}
    return {"velocity": float((r.mean_y[-1] - r.mean_y[k]) / span),
            "dispersion": float(0.5 * (r.var_y[-1] - r.var_y[k]) / span),
            "window": [float(r.t[k]), float(np.asarray(r.t)[-1])]}
