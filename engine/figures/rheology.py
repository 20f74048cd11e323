"""``chainslit rheology`` and the paper's Sec. V scenes (Figs. 6, 11, 14–19): PNG + CSV."""
import csv
import json
import math
import os

import numpy as np
from tqdm import tqdm

from chainslit.dynamics.orbits import source_for
from chainslit.figures.plotting import pyplot as _plt
from chainslit.figures.plotting import write_csv as _csv

RATIOS = (1.2, 1.5, 2.0, 3.0, 4.0)  # H/(N d) of the shipped tables (docs/tables.md)






def write_startup(result, out_dir, stem):
    """Time series, distributions and summary of one ensemble: CSV + JSON."""
    os.makedirs(out_dir, exist_ok=True)
    _csv(os.path.join(out_dir, f"{stem}_series.csv"),
         ("t", "Sxy", "Sxy_se", "S1", "S1_se", "S2", "S2_se"),
         zip(result.t, result.Sxy, result.Sxy_se, result.S1, result.S1_se, result.S2,
             result.S2_se))
    _csv(os.path.join(out_dir, f"{stem}_periods.csv"), ("period",),
         ((p,) for p in result.periods))
    _csv(os.path.join(out_dir, f"{stem}_eps_min.csv"), ("eps_min",),
         ((e,) for e in result.eps_min))
    summary = {"kept": result.kept, "excluded": result.excluded,
               "Sxy_t0": result.sxy_t0, "Sxy_long": result.sxy_long,
               "S1_amplitude": result.s1_amplitude, "S2_amplitude": result.s2_amplitude,
               "near_contact_fraction_1e-3": result.near_contact_fraction(),
               "time_average_residual": result.time_average_residual, "info": result.info}
    with open(os.path.join(out_dir, f"{stem}_summary.json"), "w") as fh:
        json.dump(summary, fh, indent=1, default=float)
    return summary


def plot_startup(result, path):
    """<S_xy>, <S1>, <S2> over S_INF with early and late zooms (paper Figs. 15–17)."""
    plt = _plt()
    fig, ax = plt.subplots(2, 3, figsize=(12, 6))
    t = result.t
    tm = np.median(result.periods) if result.periods.size else 20.0
    for row, (vals, se, name) in enumerate(((result.Sxy, result.Sxy_se, "<S_xy>/S_INF"),
                                            (result.S1, result.S1_se, "<S_1>/S_INF"))):
        for col, sel in enumerate((t >= 0, t <= 3 * tm, t >= t[-1] - 3 * tm)):
            a = ax[row, col]
            a.plot(t[sel], vals[sel], "k-", lw=1)
            a.fill_between(t[sel], (vals - se)[sel], (vals + se)[sel], color="0.8")
            a.set_xlabel("gammadot t")
            a.set_ylabel(name)
    ax[1, 0].plot(t, result.S2, "b-", lw=0.8, label="<S_2>/S_INF")
    ax[1, 0].legend(fontsize=7)
    ax[0, 0].set_title(f"N={result.info['n']}, H/d={result.info['h']:g}, kept {result.kept}")
    ax[0, 1].set_title("onset")
    ax[0, 2].set_title("late times")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def figure_rheology(out_dir, trajectories=10000, t_max=1000.0, table_dir=None, threads=None):
    """Paper Figs. 6, 11, 14–19 from the shipped tables (ensembles of ``trajectories``)."""
    from chainslit.dynamics.ensembles import confinement_summary, startup

    os.makedirs(out_dir, exist_ok=True)
    plt = _plt()
    systems = {(2, 2.5), (2, 4.0), (2, 7.0), (5, 7.0)}
    systems |= {(n, round(r * n, 6)) for n in (2, 3, 4, 5) for r in RATIOS}
    results = {}
    for n, h in tqdm(sorted(systems), desc="ensembles", unit="system"):
        results[(n, h)] = startup(source_for(n, h, table_dir), trajectories, t_max, seed=0,
                                  threads=threads)
    free = {n: startup(source_for(n, math.inf), trajectories, 150.0, seed=0, threads=threads)
            for n in range(1, 6)}
    rows = []
    for (n, h), r in sorted(results.items()):
        c = confinement_summary(r)
        rows.append((n, h, h / n, r.kept, json.dumps(r.excluded), r.near_contact_fraction(),
                     r.sxy_t0[0], r.sxy_t0[1], r.sxy_long[0], r.sxy_long[1], c["short"][0],
                     c["long"][0], c["N1_amplitude"], c["N2_amplitude"], np.median(r.periods)))
    _csv(os.path.join(out_dir, "rheology_systems.csv"),
         ("N", "H", "H_over_N", "kept", "excluded", "frac_eps_min_lt_1e-3", "Sxy_t0", "Sxy_t0_se",
          "Sxy_long", "Sxy_long_se", "eq20_short", "eq20_long", "eq21_N1_amp", "eq21_N2_amp",
          "median_period"), rows)
    # Fig. 6: period distributions
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for h in (2.5, 4.0, 7.0):
        r = results[(2, h)]
        t_inf = free[2].periods[0]
        d = np.log10(np.maximum(r.periods - t_inf, 1e-6))
        hist, edges = np.histogram(d, bins=40)
        ax[0].plot(0.5 * (edges[1:] + edges[:-1]), hist / hist.max(), label=f"H/d={h:g}")
    ax[0].set_xlabel("log10(gammadot (T - T_inf))")
    ax[0].set_ylabel("p(T)/p_max")
    for n in (2, 3, 4, 5):
        r = results[(n, round(1.5 * n, 6))]
        hist, edges = np.histogram(r.periods, bins=40)
        ax[1].plot(0.5 * (edges[1:] + edges[:-1]), hist / hist.max(), label=f"N={n}")
    ax[1].set_xlabel("gammadot T  (H/(N d) = 1.5)")
    for a in ax:
        a.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "fig6_periods.png"), dpi=110)
    plt.close(fig)
    # Figs. 11, 18, 19 against H/(N d)
    fig, ax = plt.subplots(1, 4, figsize=(16, 4))
    for n in (2, 3, 4, 5):
        sel = [r for r in rows if r[0] == n]
        ratio = [r[2] for r in sel]
        ax[0].plot(ratio, [100 * r[5] for r in sel], "o-", label=f"N={n}")
        ax[1].plot(ratio, [r[10] for r in sel], "o-", label=f"N={n} t=0")
        ax[1].plot(ratio, [r[11] for r in sel], "s--", label=f"N={n} long")
        ax[2].plot(ratio, [r[12] for r in sel], "o-", label=f"N={n}")
        ax[3].plot(ratio, [r[13] for r in sel], "o-", label=f"N={n}")
    titles = ("Fig. 11: % with eps_min < 1e-3", "Fig. 18: <S_xy>/(N <S_sphere^H>)",
              "Fig. 19: N1 amplitude /(N <S_sphere^H>)", "Fig. 19: N2 amplitude /(N <S_sphere^H>)")
    for a, title in zip(ax, titles):
        a.set_xlabel("H/(N d)")
        a.set_title(title, fontsize=9)
        a.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "fig11_fig18_fig19_confinement.png"), dpi=110)
    plt.close(fig)
    # Figs. 14-17: time series
    fig, ax = plt.subplots(2, 2, figsize=(11, 7))
    for n, r in free.items():
        ax[0, 0].plot(r.t, r.Sxy, label=f"N={n}")
    ax[0, 0].set_title("Fig. 14: unbounded (free model)", fontsize=9)
    for h in (2.5, 7.0):
        r = results[(2, h)]
        ax[0, 1].plot(r.t, r.Sxy, lw=0.7, label=f"N=2, H/d={h:g}")
    ax[0, 1].set_title("Fig. 15: dumbbells", fontsize=9)
    for n in (2, 3, 4, 5):
        r = results[(n, round(1.5 * n, 6))]
        ax[1, 0].plot(r.t, r.Sxy, lw=0.7, label=f"N={n}, H/(Nd)=1.5")
    ax[1, 0].set_title("Fig. 16", fontsize=9)
    r = results[(5, 7.0)]
    ax[1, 1].plot(r.t, r.S1, lw=0.7, label="<S_1>")
    ax[1, 1].plot(r.t, r.S2, lw=0.7, label="<S_2>")
    ax[1, 1].set_title("Fig. 17: N=5, H/d=7", fontsize=9)
    for a in ax.ravel():
        a.set_xlabel("gammadot t")
        a.set_ylabel("/ S_INF")
        a.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "fig14_to_fig17_series.png"), dpi=110)
    plt.close(fig)
    series = [("free", n, math.inf, r) for n, r in free.items()]
    series += [("table", n, h, results[(n, h)]) for n, h in sorted(results)]
    with open(os.path.join(out_dir, "rheology_series.csv"), "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(("source", "N", "H", "t", "Sxy", "Sxy_se", "S1", "S2"))
        for kind, n, h, r in series:
            for i in range(0, len(r.t), 4):
                w.writerow((kind, n, h, r.t[i], r.Sxy[i], r.Sxy_se[i], r.S1[i], r.S2[i]))
    return sorted(os.listdir(out_dir))
