"""How far the multipole order must go for one sphere in a nearly closed slit.

    python scripts/narrow_sphere_orders.py [--h 1.01] [--orders 10 14 18 22 26 30] [--out DIR]

One sphere at three heights (2%, 20% and 100% of the way from a wall gap to the
midplane, x = 1/2 + f (H - 1)/2) in the slit H, slit-multipole at each order L:
S_xy (eta gammadot d^3), Omega_z (gammadot), U_y - x (gammadot d), and the change of
S_xy between successive orders relative to the largest |S_xy|.  How far the last
order still is from the converged value: where consecutive orders alternate about
it (odd below even) with shrinking steps, the last step; otherwise the last two
changes continued as a power law in L (change ~ L^-q; tail = sum of the continued
changes).  Both are estimates from the observed pattern, not bounds.  Writes
DIR/narrow_sphere_H{h}.md.
"""
import argparse
import math
import time
from pathlib import Path

from chainslit.chain.registry import chain_response

FRACTIONS = (0.02, 0.2, 1.0)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--h", type=float, default=1.01)
    parser.add_argument("--orders", type=int, nargs="+", default=[10, 14, 18, 22, 26, 30])
    parser.add_argument("--out", default=None)
    args = parser.parse_args(argv)
    h = args.h
    xs = [0.5 + 0.5 * (h - 1.0) * f for f in FRACTIONS]
    rows = []
    for L in args.orders:
        res, secs = [], []
        for x in xs:
            start = time.perf_counter()
            res.append(chain_response(1, h, x, (0.0, 0.0, 1.0), "slit-multipole", L=L))
            secs.append(time.perf_counter() - start)
        sec = (secs[0], sum(secs[1:]) / (len(secs) - 1))
        rows.append((L, sec, [r.S[0, 1] for r in res], [r.Omega[2] for r in res],
                     [r.U[1] - x for r, x in zip(res, xs, strict=True)]))
        print(f"L={L}: first call {sec[0]:.2f} s, later {sec[1]:.2f} s each, S_xy {rows[-1][2]}",
              flush=True)
    scale = max(abs(v) for v in rows[-1][2])
    lines = [f"# One sphere at H = {h:g}: slit-multipole against the order L", "",
             f"`python scripts/narrow_sphere_orders.py --h {h:g} --orders "
             + " ".join(map(str, args.orders)) + "`", "",
             "Heights x = " + ", ".join(f"{x:.5f}" for x in xs) + " (d); S_xy in η γ̇ d³, "
             "Ω_z in γ̇, U_y − x in γ̇d; ΔS = largest change of S_xy from the previous order "
             "over the three heights, relative to max |S_xy|.  The first call of an order includes "
             "that order's one-time set-up in the process (its basis data and sum "
             "patterns); the later calls are what a table build pays per configuration.", "",
             "| L | first call (s) | later calls (s each) | S_xy | Ω_z | U_y − x | ΔS |",
             "|---|---|---|---|---|---|---|"]
    changes = []
    for i, (L, sec, s, om, u) in enumerate(rows):
        d = "" if i == 0 else max(abs(a - b) for a, b in zip(s, rows[i - 1][2], strict=True)) / scale
        if d != "":
            changes.append((L, d))
        lines.append(f"| {L} | {sec[0]:.2f} | {sec[1]:.2f} | " + ", ".join(f"{v:.5f}" for v in s) + " | "
                     + ", ".join(f"{v:.5f}" for v in om) + " | "
                     + ", ".join(f"{v:.5f}" for v in u) + " | "
                     + ("" if d == "" else f"{d:.1e}") + " |")
    lines += ["", tail_estimate(rows, changes, scale)]
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out:
        Path(args.out).mkdir(parents=True, exist_ok=True)
        dest = Path(args.out) / f"narrow_sphere_H{h:g}.md"
        dest.write_text(text)
        print(f"written {dest}")
    return 0


def tail_estimate(rows, changes, scale):
    """How far the last order is from the converged value, as a sentence.

    Consecutive orders whose S_xy changes alternate in sign at every height (odd and
    even L on opposite sides) bracket the limit if each parity converges monotonically;
    the last order is then within its change from the one before.  Otherwise the last
    two changes are continued as a power law in L.
    """
    if len(changes) < 2:
        return ""
    steps = [[b - a for a, b in zip(rows[i - 1][2], rows[i][2], strict=True)] for i in range(1, len(rows))]
    alternating = len(steps) >= 3 and all(
        steps[i][k] * steps[i + 1][k] < 0 for i in range(len(steps) - 1) for k in range(len(steps[0])))
    monotone = all(
        all(abs(steps[i + 1][k]) < abs(steps[i][k]) for i in range(len(steps) - 1))
        for k in range(len(steps[0])))
    (l1, d1), (l2, d2) = changes[-2], changes[-1]
    if alternating and monotone and l2 - l1 == 1:
        return (f"Successive orders alternate at every height (odd L below even L) with shrinking "
                f"steps, so the limit lies between L = {l1} and L = {l2} if each parity keeps "
                f"converging monotonically, as it does over these orders: L = {l2} is then within "
                f"{d2:.1e} of max |S_xy| of it, and the mean of the last two orders within "
                f"{d2 / 2:.1e} (an observed pattern, not a bound).")
    q = math.log(d1 / d2) / math.log(l2 / l1)
    if q <= 1.0:
        return (f"The last changes fall like L^-{q:.2f}: too slowly for the sum of further "
                f"changes to be estimated.")
    step = l2 - l1
    tail = sum(d2 * (l2 / (l2 + step * j)) ** q for j in range(1, 100000))
    return (f"The last changes fall like L^-{q:.2f}; continued at that rate, the sum of all "
            f"further changes beyond L = {l2} is {tail:.1e} of max |S_xy| (a power-law "
            f"estimate, not a bound).")


if __name__ == "__main__":
    raise SystemExit(main())
