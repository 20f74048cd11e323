"""The ``chainslit`` command line (also ``python -m chainslit``).

Each subcommand is one entry of :data:`SUBCOMMANDS`: its name maps to a pair
``(add_arguments, run)``.

* ``add_arguments(parser)`` adds the subcommand's options to its
  :class:`argparse.ArgumentParser`; the first line of its docstring is the
  subcommand's one-line help.
* ``run(args) -> int`` does the work and returns the exit code. It imports the
  heavy parts of the engine lazily, so ``chainslit --help`` stays fast.

Errors (docs/contract.md, section 9): every failure -- a usage error found by argparse,
a ``ValueError`` raised by ``run`` (bad input; the tables' ``TableError`` and
``CorruptTableError`` are ValueErrors), an ``OSError`` (a directory that cannot be
written, a path that is a file, ...) or any other exception -- is reported as one line
``chainslit: error: <message>`` on stderr with exit code 2 and no traceback; a
``KeyboardInterrupt`` or a cancelled run (``chainslit.dynamics.runs.Cancelled``) as one
such line with exit code 130.  The global flag ``--debug`` re-raises instead (a traceback).

Units are those of docs/contract.md: lengths in sphere
diameters d, velocities in gammadot*d, angular velocities in gammadot,
stresslets in eta*gammadot*d**3 (printed over ``S_INF``).
"""
import json
import math
import os
import sys
import time

import numpy as np

from chainslit import flows
from chainslit.chain.geometry import S_INF, orientation, sphere_gaps
from chainslit.cli.brownian import add_brownian_arguments, run_brownian
from chainslit.cli.common import (
    Parser,
    UsageError,
    add_order_argument,
    matrix,
    model_options,
    parse_option_value,
    parse_options,
    vec,
    version,
)
from chainslit.cli.orbit import add_orbit_arguments, run_orbit
from chainslit.cli.rheology import add_rheology_arguments, run_rheology
from chainslit.cli.serve import add_serve_arguments, run_serve
from chainslit.cli.tables import (
    add_table_arguments,
    add_tabulate_arguments,
    run_table,
    run_tabulate,
)

__all__ = [
    "SUBCOMMANDS",
    "UsageError",
    "add_order_argument",
    "build_parser",
    "main",
    "model_options",
    "parse_option_value",
    "parse_options",
]

# --------------------------------------------------------------------------
# response
# --------------------------------------------------------------------------
def add_response_arguments(parser):
    """Velocity, angular velocity and stresslet of one chain configuration."""
    parser.add_argument("--n", type=int, required=True, help="number of spheres in the chain")
    parser.add_argument("--h", type=float, required=True,
                        help="wall separation H/d (> 1; 'inf' removes the upper wall)")
    parser.add_argument("--x", type=float, required=True,
                        help="height of the chain centre above the lower wall, x/d")
    parser.add_argument("--theta", type=float, required=True,
                        help="angle of p from the vorticity axis z, degrees")
    parser.add_argument("--phi", type=float, required=True,
                        help="azimuth of p in the x-y plane from the wall normal x, degrees")
    parser.add_argument("--model", default=None,
                        help="hydrodynamic model (see 'chainslit models'); default slit-fts")
    parser.add_argument("--option", action="append", metavar="KEY=VALUE", default=[],
                        help="model option, repeatable; ints and floats are converted "
                             "(e.g. --option lubrication=false)")
    add_order_argument(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of text")
    parser.add_argument("--tolerance", type=float, default=None, metavar="TOL",
                        help="pick the cheapest model whose measured error (engine/measure/data/"
                             "speed_accuracy.csv, nearest measured scene) is <= TOL")


def run_response(args):
    """Compute and print the response of one chain (see :func:`add_response_arguments`)."""
    import chainslit

    options = model_options(args)
    theta = math.radians(args.theta)
    phi = math.radians(args.phi)
    p = orientation(theta, phi)
    selection = None
    if args.tolerance is not None:
        from chainslit.chain.geometry import validate_chain
        from chainslit.measure.lookup import pick_model

        if args.model is not None or options:
            raise ValueError("--tolerance picks the model (at default options); "
                             "do not give --model or --option with it")
        validate_chain(args.n, args.h, args.x, p)
        pick = pick_model(args.tolerance, args.n, args.h, args.x, p)
        args.model = pick["method"]
        options = dict(pick["options"])
        shown = "".join(f" {k}={v}" for k, v in options.items())
        selection = f"picked model {pick['method']}{shown}: {pick['reason']}"
    args.model = args.model or "slit-fts"
    start = time.perf_counter()
    extrapolated = None
    if args.model == "converged table":
        table = chainslit.open_table(args.n, args.h)
        U, Omega, S, status = table.response(args.x, p, return_status=True)
        args.model = f"converged table {table.path.name}"
        if status == 1:     # below the table's eps_min: say so (docs/contract.md, section 6)
            extrapolated = (f"chain gap below the table's eps_min = {table.grid.eps_min:g}: "
                            f"answer extrapolated in ln(gap)")
    else:
        resp = chainslit.chain_response(args.n, args.h, args.x, p, model=args.model, **options)
        U, Omega, S = resp.U, resp.Omega, resp.S
    seconds = time.perf_counter() - start

    U = np.asarray(U, dtype=float)
    Omega = np.asarray(Omega, dtype=float)
    S = np.asarray(S, dtype=float)
    U_rel = U - flows.DEFAULT.velocity(args.x, args.h)
    S_norm = S / S_INF
    sxy = S_norm[0, 1]
    s1 = S_norm[1, 1] - S_norm[0, 0]
    s2 = S_norm[0, 0] - S_norm[2, 2]
    lower, upper = sphere_gaps(args.n, args.h, args.x, p)
    gap = float(min(lower.min(), upper.min()))

    if args.json:
        record = {
            "n": args.n, "h": args.h, "x": args.x,
            "theta_deg": args.theta, "phi_deg": args.phi, "p": p,
            "model": args.model, "options": options,
            "U": U, "U_rel": U_rel, "Omega": Omega, "S": S, "S_over_S_INF": S_norm,
            "Sxy_over_S_INF": sxy, "S1_over_S_INF": s1, "S2_over_S_INF": s2,
            "gaps_lower": lower, "gaps_upper": upper, "chain_gap": gap,
            "seconds": seconds, "selection": selection, "extrapolated": extrapolated,
            "units": {"length": "d", "U": "gammadot*d", "Omega": "gammadot",
                      "S": "eta*gammadot*d**3", "S_INF": S_INF},
        }
        from chainslit.tables.store import jsonable

        print(json.dumps(jsonable(record), indent=2))
        return 0

    opts = ", ".join(f"{k}={v!r}" for k, v in options.items()) or "(defaults)"
    rows = [
        ("chain", f"n = {args.n}, h = {args.h:g}, x = {args.x:g}, "
                  f"theta = {args.theta:g} deg, phi = {args.phi:g} deg"),
        ("p", vec(p)),
        ("model", f"{args.model}; options {opts}"),
        ("U", f"{vec(U)}   [gammadot d]"),
        ("U' = U - x ey", f"{vec(U_rel)}   [gammadot d]"),
        ("Omega", f"{vec(Omega)}   [gammadot]"),
        ("S/S_INF", "(S_INF = 5 pi/12 eta gammadot d^3)"),
    ]
    lines = [f"{label:<15}{text}" for label, text in rows]
    if selection:
        lines.insert(0, f"{'tolerance':<15}{selection}")
    if extrapolated:
        lines.append(f"{'note':<15}{extrapolated}")
    lines.append(matrix(S_norm))
    rows = [
        ("S_xy/S_INF", f"{sxy:.4g}"),
        ("S1/S_INF", f"{s1:.4g}   (S1 = S_yy - S_xx)"),
        ("S2/S_INF", f"{s2:.4g}   (S2 = S_xx - S_zz)"),
        ("gaps [d]", "sphere   lower wall   upper wall"),
    ]
    lines += [f"{label:<15}{text}" for label, text in rows]
    lines += [f"{'':<15}{k:>6}   {lo:>10.6g}   {up:>10.6g}"
              for k, (lo, up) in enumerate(zip(lower, upper, strict=True), start=1)]
    lines.append(f"{'chain gap':<15}{gap:.6g}   [d]")
    lines.append(f"{'time':<15}{seconds:.4g} s")
    print("\n".join(lines))
    return 0


# --------------------------------------------------------------------------
# models
# --------------------------------------------------------------------------
def add_models_arguments(parser):
    """List the hydrodynamic models that are available."""
    parser.add_argument("--json", action="store_true", help="print a JSON object name -> description")


def run_models(args):
    """Print ``chainslit.models()`` (see :func:`add_models_arguments`)."""
    import chainslit

    registry = dict(chainslit.models())
    if args.json:
        print(json.dumps(registry, indent=2))
        return 0
    width = max((len(name) for name in registry), default=0)
    for name, description in registry.items():
        print(f"{name:<{width}}  {description}")
    return 0


# --------------------------------------------------------------------------
# figures
# --------------------------------------------------------------------------
def add_figures_arguments(parser):
    """Reproduce the paper's scenes as PNG figures with CSV data beside them."""
    from chainslit.figures.paper import FIGURES

    parser.add_argument("name", choices=sorted(FIGURES),
                        help="; ".join(f"{k}: {v}" for k, v in FIGURES.items()))
    parser.add_argument("--out", default=None,
                        help="output directory (default: figures-out/ for figures; "
                             "table1 writes table1.csv only when given)")
    parser.add_argument("--trajectories", type=int, default=10000,
                        help="rheology: trajectories per ensemble (default %(default)s, as in "
                             "the paper)")
    parser.add_argument("--threads", type=int, default=None,
                        help="rheology: threads of the ensemble kernel (default: every core)")
    parser.add_argument("--gallery", default=None, metavar="DIR",
                        help="also write small PNGs to DIR/figures and the gallery DIR/figures.md "
                             "(e.g. docs)")
    parser.add_argument("--tiny", action="store_true",
                        help="shrink every scene (a fast check that each figure runs)")


def run_figures(args):
    """Run one figure set (see :func:`add_figures_arguments`)."""
    from chainslit.figures.paper import run_figure

    if args.trajectories < 2:
        raise ValueError(f"--trajectories must be >= 2, got {args.trajectories}")
    out = args.out
    if out is None and args.name not in ("table1", "freechains"):
        out = "figures-out"
    print(run_figure(args.name, out, trajectories=args.trajectories, threads=args.threads,
                     tiny=args.tiny, gallery=args.gallery))
    return 0


# --------------------------------------------------------------------------
# bench
# --------------------------------------------------------------------------
def add_bench_arguments(parser):
    """Measure cost and accuracy of every model on representative scenes."""
    parser.add_argument("--quick", action="store_true",
                        help="fewer scenes and repeats (about a minute)")
    parser.add_argument("--out", default="bench-out",
                        help="output directory for bench.csv and bench.md (default bench-out)")
    parser.add_argument("--commit-data", action="store_true",
                        help="also copy speed_accuracy.csv to engine/measure/data/ (read by --tolerance)")


def run_bench(args):
    """Run the benchmark (see :func:`add_bench_arguments`) and print its markdown table."""
    from chainslit.figures.chart import write_outputs
    from chainslit.measure.bench import run_bench as _run

    print(_run(args.out, quick=args.quick,
               write_accuracy=lambda rows, out: write_outputs(rows, out, args.commit_data)))
    return 0


# --------------------------------------------------------------------------
# registry and entry point
# --------------------------------------------------------------------------
SUBCOMMANDS = {
    "response": (add_response_arguments, run_response),
    "models": (add_models_arguments, run_models),
    "figures": (add_figures_arguments, run_figures),
    "bench": (add_bench_arguments, run_bench),
    "tabulate": (add_tabulate_arguments, run_tabulate),
    "table": (add_table_arguments, run_table),
    "orbit": (add_orbit_arguments, run_orbit),
    "rheology": (add_rheology_arguments, run_rheology),
    "brownian": (add_brownian_arguments, run_brownian),
    "serve": (add_serve_arguments, run_serve),
}
"""Subcommand name -> ``(add_arguments(parser), run(args) -> int)``; add new ones here."""


def _first_line(func):
    """First line of a function's docstring (the subcommand help)."""
    doc = (func.__doc__ or "").strip()
    return doc.splitlines()[0] if doc else ""


def build_parser():
    """Build the ``chainslit`` argument parser from :data:`SUBCOMMANDS`.

    Returns
    -------
    argparse.ArgumentParser
    """
    parser = Parser(
        prog="chainslit",
        description="Rigid chains of touching spheres in shear flow between two parallel walls. "
                    "Units: lengths in sphere diameters d, time in 1/gammadot, viscosity eta.",
    )
    parser.add_argument("--version", action="version", version=f"chainslit {version()}")
    parser.add_argument("--debug", action="store_true",
                        help="on an error, show the Python traceback instead of one line "
                             "(also accepted after the subcommand)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (add_arguments, run) in SUBCOMMANDS.items():
        help_text = _first_line(add_arguments)
        sp = sub.add_parser(name, help=help_text, description=help_text)
        add_arguments(sp)
        sp.set_defaults(_run=run)
    return parser


def _error(message, code=2):
    """Print ``chainslit: error: <message>`` as one line on stderr; return ``code``."""
    print(f"chainslit: error: {' '.join(str(message).split())}", file=sys.stderr)
    return code


def _os_message(exc):
    """One line for an OSError: what failed and on which path (no errno noise)."""
    if exc.strerror is None:     # raised with its own message (e.g. TableNotFoundError)
        return str(exc)
    what = exc.strerror
    paths = [str(f) for f in (exc.filename, exc.filename2) if f is not None]
    hint = ""
    if isinstance(exc, PermissionError):
        hint = " (choose a writable directory: --out, $CHAINSLIT_TABLES or $XDG_DATA_HOME)"
    elif isinstance(exc, (NotADirectoryError, FileExistsError)):
        hint = " (a directory is needed there: check --out, --path, $CHAINSLIT_TABLES, $XDG_DATA_HOME)"
    return f"{what}: {' -> '.join(paths)}{hint}" if paths else f"{what}{hint}: {exc}"


def main(argv=None):
    """Run the ``chainslit`` command line.

    Parameters
    ----------
    argv : list of str, optional
        Arguments without the program name; default ``sys.argv[1:]``.

    Returns
    -------
    int
        Exit code: 0 on success (``--help``, ``--version`` included), 2 for any error
        (one ``chainslit: error: ...`` line on stderr), 130 if interrupted or cancelled.
        With ``--debug`` an error is re-raised (its traceback shown) instead.
    """
    parser = build_parser()
    argv = sys.argv[1:] if argv is None else list(argv)
    debug = "--debug" in argv       # accepted anywhere, before or after the subcommand
    argv = [a for a in argv if a != "--debug"]
    try:
        args = parser.parse_args(argv)
    except UsageError as exc:
        return _error(exc)
    except SystemExit as exc:  # --help / --version
        return exc.code if isinstance(exc.code, int) else 0
    if args.command is None:
        parser.print_help(sys.stderr)
        return 2
    args.debug = debug
    try:
        return int(args._run(args))
    except BrokenPipeError:  # output piped into e.g. head, which closed early
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141
    except KeyboardInterrupt:
        if args.debug:
            raise
        return _error("interrupted", 130)
    except ValueError as exc:
        if args.debug:
            raise
        return _error(exc)
    except OSError as exc:
        if args.debug:
            raise
        return _error(_os_message(exc))
    except Exception as exc:  # a bug: still one line, the traceback behind --debug
        if args.debug:
            raise
        from chainslit.dynamics.runs import Cancelled  # (lazy: tqdm)

        if isinstance(exc, Cancelled):
            return _error(f"cancelled: {exc}" if str(exc) else "cancelled", 130)
        return _error(f"internal error ({type(exc).__name__}: {exc}); rerun with --debug "
                      f"for the traceback")
