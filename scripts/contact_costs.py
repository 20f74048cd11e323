"""Cost of wall contact forces: replay and start-up ensembles with and without a contact model.

Usage::

    python scripts/contact_costs.py [--repeat 5]

Times (best of ``--repeat``, warm compiled caches, one run) for the N = 3, H = 4.5 d orbit
of docs/contacts.md (x0 = 0.8, theta = 85, phi = 80 degrees, three periods) without contact,
with HardCore(1e-3) in the compiled kernel and in the Python path, and for start-up
ensembles of 2000 chains (t_max 200) without contact, with HardCore(1e-3) and with
Repulsion(10, 0.01).  Prints a Markdown table.
"""
import argparse
import math
import platform
import time

import chainslit
from chainslit import contacts as ct
from chainslit.dynamics.contact_dynamics import ContactSource


def best(fn, repeat):
    out = None
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return min(times), out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    tab = chainslit.open_table(3, 4.5)
    p0 = chainslit.orientation(math.radians(85), math.radians(80))
    hard = ContactSource(tab, ct.HardCore(1e-3))
    slow = ContactSource(tab, ct.HardCore(1e-3))
    slow.kernel = None
    rows = []
    for name, src, rep in (("replay, no contact", tab, args.repeat),
                           ("replay, HardCore(1e-3), compiled", hard, args.repeat),
                           ("replay, HardCore(1e-3), Python", slow, 1)):
        chainslit.replay(src, 0.8, p0, 200.0, periods=3.0)
        sec, o = best(lambda s=src: chainslit.replay(s, 0.8, p0, 200.0, periods=3.0), rep)
        rows.append((name, sec, f"{o.n_evaluations} evaluations, T = {o.period:.6g}, "
                                f"eps_min = {o.eps_min:.3g}, closure {o.closure_error:.2g}"))
    for name, contact in (("startup 2000, no contact", None),
                          ("startup 2000, HardCore(1e-3)", ct.HardCore(1e-3)),
                          ("startup 2000, Repulsion(10, 0.01)", ct.Repulsion(10.0, 0.01))):
        chainslit.startup(tab, 64, 20.0, seed=1, contact=contact)
        sec, r = best(lambda c=contact: chainslit.startup(tab, 2000, 200.0, seed=1, contact=c),
                      max(1, args.repeat // 2))
        rows.append((name, sec, f"kept {r.kept}, long-time <S_xy> {r.sxy_long[0]:.4f} ± "
                                f"{r.sxy_long[1]:.4f}"))
    base = {"replay": rows[0][1], "startup": rows[3][1]}
    print(f"machine: {platform.machine()}, {platform.python_implementation()} "
          f"{platform.python_version()}; command: python scripts/contact_costs.py\n")
    print("| run | seconds | / no contact | notes |\n|---|---|---|---|")
    for name, sec, note in rows:
        ref = base[name.split(",")[0].split()[0]]
        print(f"| {name} | {sec:.4g} | {sec / ref:.2f} | {note} |")


if __name__ == "__main__":
    main()
