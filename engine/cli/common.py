"""Shared pieces of the ``chainslit`` subcommands: the parser class, option parsing, formatting.

Units in what the subcommands print: lengths in sphere diameters d, velocities in
gammadot d, angular velocities in gammadot, stresslets in eta gammadot d^3 (printed
over S_INF) -- docs/contract.md.
"""
import argparse
from importlib import metadata

import numpy as np

_RESERVED_OPTIONS = {"n", "h", "x", "p", "model"}


class UsageError(Exception):
    """A command-line usage error found by argparse (reported as one line)."""


class Parser(argparse.ArgumentParser):
    """ArgumentParser whose errors raise :class:`UsageError` instead of exiting."""

    def error(self, message):
        """Raise :class:`UsageError` with a hint pointing at ``--help``."""
        raise UsageError(f"{message} (see '{self.prog} --help')")


def version():
    """Installed version of the ``chainslit`` distribution."""
    try:
        return metadata.version("chainslit")
    except metadata.PackageNotFoundError:
        return "unknown (not installed; run 'make setup')"


# --------------------------------------------------------------------------
# formatting helpers
# --------------------------------------------------------------------------
def vec(v, digits=6):
    """Format a vector as ``(a, b, c)`` with ``digits`` significant digits."""
    return "(" + ", ".join(f"{float(c):.{digits}g}" for c in v) + ")"


def matrix(m, digits=4, indent="    "):
    """Format a 3x3 matrix on three lines with ``digits`` significant digits."""
    rows = []
    for row in np.asarray(m, dtype=float):
        rows.append(indent + "[" + " ".join(f"{c:>11.{digits}g}" for c in row) + " ]")
    return "\n".join(rows)


def parse_option_value(text):
    """Convert the VALUE of ``--option KEY=VALUE``.

    Parameters
    ----------
    text : str
        The raw value.

    Returns
    -------
    int, float, bool or str
        An int if ``int(text)`` works, else a float if ``float(text)`` works
        (``inf`` and ``1e-8`` included), else True/False for ``true``/``false``
        (any case), else the string unchanged.
    """
    for convert in (int, float):
        try:
            return convert(text)
        except ValueError:
            pass
    if text.lower() in ("true", "false"):
        return text.lower() == "true"
    return text


FLOWS = ("shear", "poiseuille", "couette-poiseuille")
"""The ambient flows the CLI names (chainslit.flows): the paper's shear, plane Poiseuille flow
and their sum."""


def add_flow_arguments(parser):
    """``--flow`` (shear, poiseuille, couette-poiseuille), ``--wall-rate`` and ``--shear-rate``."""
    parser.add_argument("--flow", choices=FLOWS, default="shear",
                        help="ambient flow: the paper's simple shear (default), plane Poiseuille "
                             "flow (walls at rest; its wall shear rate is the unit of time), or "
                             "their sum")
    parser.add_argument("--wall-rate", type=float, default=1.0,
                        help="Poiseuille flow's wall shear rate (default 1): v = 4 v_max x (H - x)"
                             "/H^2 with v_max = wall-rate H / 4")
    parser.add_argument("--shear-rate", type=float, default=1.0,
                        help="couette-poiseuille: the rate of the simple shear added (default 1)")


def flow_from_args(args):
    """The chainslit.flows flow of ``--flow`` / ``--wall-rate`` / ``--shear-rate``."""
    from chainslit import flows

    name = getattr(args, "flow", "shear")
    for key in ("wall_rate", "shear_rate"):
        val = getattr(args, key, 1.0)
        if not (isinstance(val, float) and val == val and abs(val) != float("inf")):
            raise ValueError(f"--{key.replace('_', '-')} must be a finite number, got {val!r}")
    if name == "shear":
        return flows.SimpleShear()
    pois = flows.PlanePoiseuille(wall_rate=args.wall_rate)
    if name == "poiseuille":
        return pois
    return pois + args.shear_rate * flows.SimpleShear()


def add_contact_argument(parser):
    """``--contact``: a wall contact model (chainslit.contacts)."""
    parser.add_argument("--contact", default="none",
                        help="wall contact model: none (default, hydrodynamics only), "
                             "hardcore:delta=D (no sphere-wall gap below D, in d) or "
                             "repulsion:strength=A,debye_length=L (force A exp(-gap/L) per "
                             "sphere, A in eta gammadot d^2, L in d); needs the chain's "
                             "mobility table (chainslit tabulate --mobility)")


def contact_from_args(args):
    """The chainslit.contacts model of ``--contact``."""
    from chainslit import contacts

    return contacts.parse(getattr(args, "contact", "none"))


def add_order_argument(parser):
    """``--L``: the multipole order of model slit-multipole (shorthand for --option L=...)."""
    parser.add_argument("--L", type=int, default=None, metavar="L",
                        help="multipole order of model slit-multipole (2..30; same as "
                             "--option L=L)")


def model_options(args):
    """Model options from ``--option KEY=VALUE`` items plus ``--L`` (see :func:`parse_options`)."""
    options = parse_options(args.option)
    if getattr(args, "L", None) is not None:
        if "L" in options:
            raise ValueError("give the multipole order once: --L or --option L=...")
        options["L"] = args.L
    return options


def parse_options(items):
    """Turn repeated ``KEY=VALUE`` strings into a dict of model options.

    Parameters
    ----------
    items : list of str or None
        Values given to ``--option``.

    Returns
    -------
    dict
        ``{KEY: parse_option_value(VALUE)}``.

    Raises
    ------
    ValueError
        For an item without ``=``, a key that is not an identifier, a repeated
        key, or a key that clashes with a chain argument (n, h, x, p, model).
    """
    options = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        key = key.strip()
        if not sep or not key.isidentifier():
            raise ValueError(f"--option must be KEY=VALUE with KEY a name, got {item!r}")
        if key in _RESERVED_OPTIONS:
            raise ValueError(f"--option {key}=... is not a model option; use --{key}")
        if key in options:
            raise ValueError(f"--option {key} given more than once")
        options[key] = parse_option_value(value.strip())
    return options
