"""Benchmarks and checks of Brownian chains (docs/brownian.md); writes docs/benchmarks/brownian.md.

    python scripts/brownian_bench.py [--out docs/benchmarks/brownian.md] [--quick]

1. Throughput: 10^4 chains x 10^4 steps (N = 5, H = 7.5, Pe = 10) on all threads and on one.
2. Steady <S_xy> at Pe = 10, H/(Nd) = 1.5, N = 2-5: time to a standard error <= 1 %.
3. Free space against the Smoluchowski (Galerkin) solution at Pe = 1, 10, 100 (N = 2).
4. Pe -> infinity: the Galerkin solution at Pe = 10^2, 10^3, 3 x 10^3 against the deterministic
   average over Jeffery orbits from an isotropic start (N = 2 and 5).
"""
import argparse
import math
import os
import platform
import tempfile
import time

import numpy as np

import chainslit
from chainslit.dynamics import smoluchowski as sm
from chainslit.dynamics.brownian_runs import default_t_max
from chainslit.tables.mobility_tables import open_mobility


def deterministic_average(particle, count=20000, times=400, seed=0):
    """Time averages over Jeffery orbits from isotropic starts: <p_z^2>, <S_xy>/S_INF."""
    b = particle.B
    re, w = math.sqrt((1 + b) / (1 - b)), math.sqrt(1 - b * b) / 2
    rng = np.random.default_rng(seed)
    p0 = rng.normal(size=(count, 3))
    p0 /= np.linalg.norm(p0, axis=1)[:, None]
    pz, sxy = 0.0, 0.0
    for t in np.linspace(0, 2 * math.pi / w, times, endpoint=False):
        c, s = math.cos(w * t), math.sin(w * t)
        q = np.stack([p0[:, 0] * c - p0[:, 1] * s / re, p0[:, 1] * c + re * p0[:, 0] * s,
                      p0[:, 2]], axis=1)
        p = q / np.linalg.norm(q, axis=1)[:, None]
        pz += (p[:, 2] ** 2).mean()
        sxy += particle.stresslet(p)[:, 0, 1].mean()
    return pz / times, sxy / times / chainslit.S_INF


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="docs/benchmarks/brownian.md")
    ap.add_argument("--quick", action="store_true", help="smaller runs (a smoke test)")
    args = ap.parse_args(argv)
    q = 0.05 if args.quick else 1.0
    lines = ["# Brownian chains: benchmarks and checks", "",
             f"Machine: {platform.machine()}, {os.cpu_count()} cores, Python "
             f"{platform.python_version()}. Command: `python scripts/brownian_bench.py`.", ""]

    # 1. throughput
    src = chainslit.open_table(5, 7.5)
    chainslit.brownian(src, 10.0, 64, 0.05, seed=0)                 # compile
    dt = 0.005
    lines += ["## 1. Throughput (N = 5, H = 7.5, Pe = 10, dt = 0.005)", "",
              "| chains | steps | threads | seconds | steps/s |", "|---|---|---|---|---|"]
    for threads in (None, 1):
        m, steps = int(10000 * q), 10000
        r = chainslit.brownian(src, 10.0, m, steps * dt, seed=1, dt=dt, threads=threads)
        lines.append(f"| {m} | {r.info['steps']} | {r.info['threads']} | "
                     f"{r.info['seconds']:.1f} | {r.info['steps_per_second'] / 1e6:.2f} M |")
        print(lines[-1], flush=True)

    # 2. steady state at Pe = 10, H/(Nd) = 1.5
    lines += ["", "## 2. Steady <S_xy> at Pe = 10, H/(Nd) = 1.5 (1000 chains, default t_max "
              "and dt, steady window the second half)", "",
              "| N | H | t_max | dt | seconds | <S_xy>/S_INF (total) | SE | SE / mean | "
              "hydro | Brownian |", "|---|---|---|---|---|---|---|---|---|---|"]
    for n in (2, 3, 4, 5):
        h = 1.5 * n
        src = chainslit.open_table(n, h)
        t_max = default_t_max(n, h, 10.0) * (0.2 if args.quick else 1.0)
        r = chainslit.brownian(src, 10.0, int(1000 * max(q, 0.25)), t_max, seed=2)
        m, se = r.steady["total.Sxy"]
        lines.append(f"| {n} | {h:g} | {t_max:.0f} | {r.info['dt']:.3g} | {r.info['seconds']:.1f} | "
                     f"{m:.4f} | {se:.4f} | {se / m:.2%} | {r.steady['hydro.Sxy'][0]:.4f} | "
                     f"{r.steady['brownian.Sxy'][0]:.4f} |")
        print(lines[-1], flush=True)

    # 3. free space vs Smoluchowski
    tab = chainslit.open_table(2, 100.0, model="free", build="coarse", path=tempfile.mkdtemp(),
                               progress=False)
    mob = open_mobility(2, 100.0, model="free")
    particle = sm.free_particle(2)
    lines += ["", "## 3. Free dimer: Brownian dynamics against the Galerkin solution", "",
              "| Pe | quantity | BD | SE | Galerkin | (BD - G)/SE |", "|---|---|---|---|---|---|"]
    for pe, t_max in ((1.0, 10.0), (10.0, 80.0), (100.0, 600.0)):
        g = sm.solve(particle, pe, L=24 if pe <= 10 else 40)
        r = chainslit.brownian(tab, pe, int(2048 * max(q, 0.25)), t_max * (0.2 if args.quick else 1),
                               seed=3, mobility=mob)
        for key in ("total.Sxy", "brownian.Sxy", "total.S1", "pxpy", "pzpz"):
            m, se = r.steady[key]
            lines.append(f"| {pe:g} | {key} | {m:.5f} | {se:.5f} | {g.stresses[key]:.5f} | "
                         f"{(m - g.stresses[key]) / se:+.2f} |")
        print("\n".join(lines[-5:]), flush=True)

    # 4. Pe -> infinity
    lines += ["", "## 4. Pe -> infinity: weak Brownian motion against the isotropic-start "
              "average over Jeffery orbits", "",
              "| N | Pe | L | <p_z^2> | <S_xy>/S_INF (hydro) |", "|---|---|---|---|---|"]
    for n in (2, 5):
        particle = sm.free_particle(n)
        for pe, L in ((100.0, 32), (1000.0, 48), (3000.0, 56)):
            if args.quick and pe > 100:
                continue
            t0 = time.perf_counter()
            g = sm.solve(particle, pe, L=L)
            lines.append(f"| {n} | {pe:g} | {L} | {g.stresses['pzpz']:.5f} | "
                         f"{g.stresses['hydro.Sxy']:.5f} |")
            print(lines[-1], f"({time.perf_counter() - t0:.0f} s)", flush=True)
        pz, sxy = deterministic_average(particle)
        lines.append(f"| {n} | deterministic, isotropic start | - | {pz:.5f} | {sxy:.5f} |")
        print(lines[-1], flush=True)
    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    with open(args.out, "w") as fh:
        fh.write("\n".join(lines) + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
