"""``chainslit rheology``: one start-up ensemble (paper Sec. V) with its CSV, JSON and PNG.

Stresslets are reported over S_INF (paper Eqs. 18-22), times in 1/gammadot.
"""
import os
import time

import numpy as np

from chainslit.cli.common import (
    add_contact_argument,
    add_flow_arguments,
    contact_from_args,
    flow_from_args,
)


def add_rheology_arguments(parser):
    """Start-up rheology of a dilute suspension from a shipped table (paper Sec. V)."""
    parser.add_argument("--n", type=int, required=True, help="spheres per chain")
    parser.add_argument("--h", type=float, required=True,
                        help="wall separation H/d ('inf': unbounded, analytic free chain)")
    parser.add_argument("--trajectories", type=int, default=10000, help="ensemble size")
    parser.add_argument("--t-max", type=float, default=1000.0, help="last time (1/gammadot)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the initial ensemble")
    parser.add_argument("--table-dir", default=None, help="tables directory (default tables/)")
    parser.add_argument("--out", default="rheology-out", help="output directory")
    parser.add_argument("--threads", type=int, default=None,
                        help="threads of the compiled ensemble kernel on this machine "
                             "(default: every core); the result does not depend on it")
    parser.add_argument("--workers", type=int, default=1,
                        help="local Dask worker processes, one thread each (default 1: "
                             "in-process, threaded)")
    parser.add_argument("--scheduler", default=None, help="address of a running Dask scheduler")
    add_flow_arguments(parser)
    add_contact_argument(parser)
    parser.add_argument("--tolerance", type=float, default=None, metavar="TOL",
                        help="use the smallest measured ensemble whose standard error of "
                             "<S_xy>(0)/S_INF (engine/measure/data/speed_accuracy.csv) is <= TOL; "
                             "replaces --trajectories")


def run_rheology(args):
    """Run one start-up ensemble (see :func:`add_rheology_arguments`)."""
    if args.tolerance is not None:
        from chainslit.measure.lookup import pick_ensemble

        pick = pick_ensemble(args.tolerance)
        args.trajectories = pick["trajectories"]
        note = "" if (args.n, args.h) == (pick["n"], pick["h"]) else (
            f"; measured for N={pick['n']}, H={pick['h']:g}, not N={args.n}, H={args.h:g}")
        print(f"tolerance: picked {args.trajectories} trajectories: {pick['reason']}{note}")
    if args.trajectories < 2:
        raise ValueError(f"--trajectories must be >= 2, got {args.trajectories}")
    if args.workers < 1:
        raise ValueError(f"--workers must be >= 1, got {args.workers}")
    try:
        text = run_ensemble(args.n, args.h, args.trajectories, args.t_max, args.out, args.seed,
                            args.table_dir, workers=args.workers, scheduler=args.scheduler,
                            threads=args.threads, flow=flow_from_args(args),
                            contact=contact_from_args(args))
    except OSError as exc:  # distributed raises OSError / TimeoutError for a dead address
        if not args.scheduler or isinstance(exc, FileNotFoundError):
            raise
        raise ValueError(f"scheduler: cannot reach a Dask scheduler at {args.scheduler!r} "
                         f"({type(exc).__name__}: {exc})") from None
    print(text)
    return 0


def run_ensemble(n, h, trajectories, t_max, out_dir, seed=0, table_dir=None, progress=True,
                 workers=1, scheduler=None, threads=None, flow=None, contact=None):
    """One ensemble: compute, then write CSV/JSON/PNG; return the summary text.

    Locally the compiled kernel runs on ``threads`` threads with a progress bar;
    ``workers`` > 1 spreads the batches over a local Dask cluster (processes),
    ``scheduler`` over a running one (address).  Files are written only after the
    ensemble is complete, so an interrupted run leaves none behind.
    """
    from chainslit import flows
    from chainslit.dynamics.ensembles import confinement_summary, startup
    from chainslit.dynamics.orbit_replay import source_for
    from chainslit.figures.rheology import plot_startup, write_startup

    flow = flows.check_flow(flow)
    src = source_for(n, h, table_dir, flow.table_drives(h)).with_flow(flow)
    if contact is not None and contact.active:
        from chainslit.dynamics.contact_dynamics import ContactSource

        src = ContactSource(src, contact)
    chunks = max(1, min(40, trajectories // 250))
    t0 = time.perf_counter()
    if workers > 1 or scheduler:
        from distributed import Client, LocalCluster

        if scheduler:
            with Client(scheduler, timeout="10s") as client:
                res = startup(src, trajectories, t_max, seed, chunks=chunks, client=client)
        else:
            with LocalCluster(n_workers=workers, threads_per_worker=1, dashboard_address=None,
                              processes=True) as cl, Client(cl) as client:
                res = startup(src, trajectories, t_max, seed, chunks=chunks, client=client)
    else:
        res = startup(src, trajectories, t_max, seed, progress=progress, threads=threads)
    wall = time.perf_counter() - t0
    where = (f"{res.info['threads']} thread(s)" if workers == 1 and not scheduler else
             "a Dask cluster" if scheduler else f"{workers} Dask workers")
    stem = f"rheology_N{n}_H{h:g}"
    summ = write_startup(res, out_dir, stem)
    plot_startup(res, os.path.join(out_dir, f"{stem}.png"))
    conf = confinement_summary(res) if flow == flows.DEFAULT else None
    lines = [f"N = {n}, H/d = {h:g}: {res.kept} trajectories kept, excluded {res.excluded}",
             f"<S_xy>/S_INF at t = 0: {res.sxy_t0[0]:.4f} +- {res.sxy_t0[1]:.4f}; long time: "
             f"{res.sxy_long[0]:.4f} +- {res.sxy_long[1]:.4f}",
             f"N1, N2 initial oscillation amplitudes (/S_INF): {res.s1_amplitude:.4f}, "
             f"{res.s2_amplitude:.4f}",
             (f"Eqs. 20-22 (/(N <S_sphere^H>), <S_sphere^H> = {conf['sphere_mean']:.4f}): short "
              f"{conf['short'][0]:.4f}, long {conf['long'][0]:.4f}" if conf else
              "Eqs. 20-22: simple shear only"),
             f"median period {np.median(res.periods):.4f}; fraction eps_min < 1e-3: "
             f"{summ['near_contact_fraction_1e-3']:.4f}",
             f"wall time {wall:.2f} s ({1e3 * wall / trajectories:.3f} ms per trajectory, "
             f"{where})",
             f"wrote {out_dir}/{stem}_*.csv, {stem}_summary.json, {stem}.png"]
    if flow != flows.DEFAULT:
        from chainslit.dynamics.channel import flow_rate_change

        ch = flow_rate_change(res)
        m, se = ch["per_density_long"]
        lines.insert(-1, f"flow {flow.describe()}: <(x - H/2) S_xy>/S_INF long time "
                         f"{res.mxy_long[0]:.4f} +- {res.mxy_long[1]:.4f} d; flow-rate change "
                         f"dQ/Q0 = {m:.4f} +- {se:.4f} per unit c d^3 "
                         f"({ch['per_volume_fraction_long'][0]:.4f} per unit volume fraction) "
                         f"over the {100 * ch['kept_fraction']:.1f} % of closed orbits; "
                         f"{ch['per_density_long_all'][0]:.4f} if the others add nothing "
                         f"(first moment of the traction only: the second adds about a third "
                         f"at H/(Nd) = 1.5, 3 % at 4; docs/poiseuille.md)")
    return "\n".join(lines)
