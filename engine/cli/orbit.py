"""``chainslit orbit``: replay one chain orbit from a table or the direct engine; CSV + PNG.

Units: lengths d, time 1/gammadot, angles in degrees on the command line.
"""
import os

import numpy as np

from chainslit.cli.common import (
    add_contact_argument,
    add_flow_arguments,
    add_order_argument,
    contact_from_args,
    flow_from_args,
    model_options,
)


def add_orbit_arguments(parser):
    """Replay one chain orbit from a table or the direct engine; write CSV and PNG."""
    parser.add_argument("--n", type=int, required=True, help="number of spheres in the chain")
    parser.add_argument("--h", type=float, required=True, help="wall separation H/d")
    parser.add_argument("--x", type=float, required=True, help="start height of the centre, x/d")
    parser.add_argument("--theta", type=float, required=True,
                        help="start angle of p from the vorticity axis z, degrees")
    parser.add_argument("--phi", type=float, default=90.0,
                        help="start azimuth in the x-y plane from x, degrees (default 90: "
                             "the flow-vorticity plane, so the start is a crossing)")
    parser.add_argument("--source", choices=("table", "direct"), default="table",
                        help="coefficient table (default) or the direct engine (slow)")
    parser.add_argument("--table-dir", default=None,
                        help="directory of tables (default: the shipped tables/)")
    parser.add_argument("--model", default=None,
                        help="hydrodynamic model (default: with --source table the best table "
                             "there is, converged where one exists, else slit-fts; with "
                             "--source direct slit-fts)")
    parser.add_argument("--option", action="append", metavar="KEY=VALUE", default=[],
                        help="model option, repeatable")
    add_order_argument(parser)
    parser.add_argument("--periods", type=float, default=1.0,
                        help="stop after this many periods (default 1; 0: run to --t-end)")
    parser.add_argument("--t-end", type=float, default=2000.0,
                        help="time limit, gammadot t (default %(default)s)")
    parser.add_argument("--rtol", type=float, default=1e-8,
                        help="relative tolerance (default 1e-8)")
    parser.add_argument("--atol", type=float, default=1e-10,
                        help="absolute tolerance (default 1e-10)")
    parser.add_argument("--gap-floor", type=float, default=1e-10,
                        help="stop when the chain gap falls to this value, d (default 1e-10)")
    parser.add_argument("--out", default="orbit-out", help="output directory (default %(default)s)")
    add_flow_arguments(parser)
    add_contact_argument(parser)
    parser.add_argument("--tolerance", type=float, default=None, metavar="TOL",
                        help="pick the cheapest measured source and rtol whose error on the "
                             "period (engine/measure/data/speed_accuracy.csv) is <= TOL; replaces "
                             "--source and --rtol")


def run_orbit(args):
    """Run one replay (see :func:`add_orbit_arguments`), print the summary, write the files.

    ``--tolerance`` first picks the source and rtol (a lookup,
    :func:`chainslit.measure.lookup.pick_orbit`).
    """
    from chainslit.chain.direct import Direct
    from chainslit.dynamics.orbit_replay import replay, start_state
    from chainslit.figures.orbit_figs import plot_orbit
    from chainslit.tables.table import find_table

    if args.tolerance is not None:
        from chainslit.measure.lookup import pick_orbit

        pick = pick_orbit(args.tolerance)
        args.source, args.rtol = pick["source"], pick["rtol"]
        args.atol = min(args.atol, 1e-2 * args.rtol)
        print(f"tolerance       picked source {args.source}, rtol {args.rtol:g}: {pick['reason']}")
    options = model_options(args)
    flow = flow_from_args(args)
    if args.source == "table":
        source = find_table(args.n, args.h, path=args.table_dir, model=args.model,
                            drives=flow.table_drives(args.h), **options).with_flow(flow)
    else:
        source = Direct(args.n, args.h, model=args.model or "slit-fts", flow=flow, **options)
    p0 = start_state(args.theta, args.phi)
    contact = contact_from_args(args)
    if contact.active:
        from chainslit.dynamics.contact_dynamics import ContactSource

        source = ContactSource(source, contact)
    orbit = replay(source, args.x, p0, args.t_end, periods=args.periods or None, rtol=args.rtol,
                   atol=args.atol, gap_floor=args.gap_floor)
    os.makedirs(args.out, exist_ok=True)
    csv_path = os.path.join(args.out, "orbit.csv")
    png_path = os.path.join(args.out, "orbit.png")
    orbit.to_csv(csv_path)
    title = (f"N={args.n}, H={args.h:g}, x={args.x:g}, theta={args.theta:g}, phi={args.phi:g} deg, "
             f"{args.source}" + ("" if args.flow == "shear" else f", {args.flow} flow"))
    plot_orbit(orbit, png_path, title)
    lines = [f"source          {args.source}: {source!r}",
             f"period T        {orbit.period:.10g}   [1/gammadot]  (2 x half period: "
             f"{orbit.period_from_half:.10g})",
             f"eps_min         {orbit.eps_min:.6g}   [d] at t = {orbit.t_eps_min:.6g}",
             f"status          {orbit.status}: {orbit.message}",
             f"S3 symmetry     {orbit.symmetry_error:.2e}   closure {orbit.closure_error:.2e}",
             f"steps           {orbit.n_steps} accepted, {orbit.n_rejected} rejected, "
             f"{orbit.n_evaluations} evaluations, {orbit.seconds:.4g} s"
             + ("; table extrapolated below its eps_min" if orbit.extrapolated else ""),
             f"drift           {_drift(orbit):.6g}   [gammadot d] mean axial velocity "
             f"(y(t_end) - y(0))/t_end; time with gap < 0.1 d: {_near_wall(orbit):.4f} of it",
             f"wrote           {csv_path}, {png_path}"]
    if contact.active:
        from chainslit.dynamics.contact_dynamics import contact_statistics

        st = contact_statistics(orbit, source)
        lines.insert(-1, f"contact         {contact.describe()}: in contact {st['time_in_contact']:.4g} "
                         f"[1/gammadot] ({100 * st['fraction']:.2f} % of the time), largest force "
                         f"{st['max_force']:.4g}, mean {st['mean_force']:.4g} [eta gammadot d^2], "
                         f"smallest gap {st['min_gap']:.4g} [d]")
    print("\n".join(lines))
    return 0


def _drift(orbit):
    """Mean axial (flow-direction) velocity over the orbit, d per unit time."""
    span = float(orbit.t[-1] - orbit.t[0])
    return float(orbit.r[-1, 1] - orbit.r[0, 1]) / span if span > 0 else float("nan")


def _near_wall(orbit, gap=0.1):
    """Fraction of the orbit's time with the chain gap below ``gap`` (d)."""
    t, g = np.asarray(orbit.t), np.asarray(orbit.gap)
    if t.size < 2 or not np.isfinite(g).any():
        return 0.0
    near = (g[:-1] < gap) & (g[1:] < gap)
    return float(np.sum(np.diff(t)[near]) / (t[-1] - t[0]))
