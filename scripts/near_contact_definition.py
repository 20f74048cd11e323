"""Which gap does the paper's near-contact fraction (Fig. 11) count: either wall, or the lower?

The paper defines the gap eps as the distance of the chain to the *lower* wall (Sec. IV B);
the project's Fig. 11 counts a trajectory when its smallest gap to *either* wall falls below
1e-3 d.  This script replays closed orbits from the equilibrium start distribution (paper
Sec. II C) over one period each with the shipped tables, and counts both ways:

* ``either``: min over the orbit of the chain gap to the nearer wall < threshold;
* ``lower``: min over the orbit of the gap of the lowest sphere to the lower wall < threshold.

By the midplane symmetry S4 the starts are as likely near either wall, so for orbits that
approach one wall only, ``lower`` is half of ``either``.  Usage::

    python scripts/near_contact_definition.py [--orbits 4000] [--threshold 1e-3]

Prints a Markdown table (fractions in %, binomial standard errors).
"""
import argparse
import math

import numpy as np

import chainslit
from chainslit.dynamics.ensembles import sample_equilibrium

SYSTEMS = ((3, 3.3), (4, 4.4), (5, 5.5), (4, 4.8), (5, 6.0))
"""(N, H) with shipped tables: H/(Nd) = 1.1 and 1.2."""


def minima(orbit, n, h):
    """(lower, upper): the smallest gap to the lower and to the upper wall (d) over the
    orbit's samples (they include the integrator's located gap minima)."""
    x, px = orbit.r[:, 0], np.abs(orbit.p[:, 0])
    lower = x - 0.5 - 0.5 * (n - 1) * px
    upper = h - x - 0.5 - 0.5 * (n - 1) * px
    return float(lower.min()), float(upper.min())


def pct(k, total):
    """k of total as a percentage with its binomial standard error."""
    f = k / max(total, 1)
    return f"{100 * f:.2f} ± {100 * math.sqrt(f * (1 - f) / max(total, 1)):.2f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--orbits", type=int, default=4000)
    ap.add_argument("--threshold", type=float, default=1e-3)
    args = ap.parse_args()
    print(f"orbits per system: {args.orbits}, threshold {args.threshold:g} d, one period each "
          f"(closed orbits only); command: python scripts/near_contact_definition.py\n")
    print("| N | H/d | H/(Nd) | closed | either wall (%) | lower wall (%) | both walls (%) |")
    print("|---|---|---|---|---|---|---|")
    for n, h in SYSTEMS:
        tab = chainslit.open_table(n, h)
        xs, ps = sample_equilibrium(n, h, args.orbits, np.random.default_rng([n, 11]))
        either = lower = both = closed = 0
        for x0, p0 in zip(xs, ps, strict=True):
            try:
                o = chainslit.replay(tab, float(x0), p0, 2000.0, periods=1.0, rtol=1e-8,
                                     gap_floor=1e-12)
            except ValueError:
                continue
            if o.status != "periods":
                continue
            closed += 1
            lo, up = minima(o, n, h)
            either += min(lo, up) < args.threshold
            lower += lo < args.threshold
            both += max(lo, up) < args.threshold
        print(f"| {n} | {h:g} | {h / n:.2f} | {closed} | {pct(either, closed)} | "
              f"{pct(lower, closed)} | {pct(both, closed)} |", flush=True)


if __name__ == "__main__":
    main()
