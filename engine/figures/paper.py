"""Paper scenes as figures (PNG) with their data beside them (CSV).

``sphere``: paper Figs. 2 and 3 (one sphere between walls), one curve per model.
``table1``: paper Table I side by side with our models.
"""
import os

import numpy as np
from tqdm import tqdm

from chainslit.figures.plotting import pyplot as _plt
from chainslit.figures.plotting import write_csv as _write_csv

FIG_H = (1.2, 1.6, 2.4, 3.5, 10.0)
SPHERE_MODELS = ("free", "superposition", "slit-fts", "slit-multipole")






def sphere_profiles(models=SPHERE_MODELS, heights=FIG_H, points=41):
    """Rows (model, H, x, scaled gap, U'_y, Omega_z, S_xy/S_INF) across the channel."""
    from chainslit.chain.sphere import sphere_state

    rows = []
    jobs = [(m, h) for m in models for h in heights]
    for m, h in tqdm(jobs, desc="sphere profiles", unit="curve", leave=False):
        # log-graded gaps toward the wall, up to the midplane
        g = (h - 1.0) / 2 * np.concatenate(([0.0], np.geomspace(1e-5, 1.0, points - 1)))
        g[0] = 1e-8
        xs = np.concatenate((0.5 + g, (h - 0.5 - g[::-1])[1:]))  # both walls, graded
        for x in xs:
            u, om, s = sphere_state(h, x, m)
            rows.append((m, h, x, (x - 0.5) / (h - 1.0), u, om, s))
    return rows


def mean_stress_curve(models=SPHERE_MODELS, h_minus_1=None):
    """Rows (model, H, <S>/S_INF) for paper Fig. 3 (right)."""
    from chainslit.chain.sphere import mean_stresslet

    if h_minus_1 is None:
        h_minus_1 = np.geomspace(0.01, 10.0, 13)
    rows = []
    jobs = [(m, 1.0 + e) for m in models for e in h_minus_1]
    for m, h in tqdm(jobs, desc="<S>(H)", unit="H", leave=False):
        rows.append((m, h, mean_stresslet(h, m)))
    return rows


def figure_sphere(out_dir, models=SPHERE_MODELS, points=41):
    """Write fig2_sphere_velocities.png, fig3_sphere_stresslet.png and their CSVs."""
    from chainslit.chain.sphere import TABLE1

    os.makedirs(out_dir, exist_ok=True)
    prof = sphere_profiles(models, FIG_H, points)
    means = mean_stress_curve(models)
    _write_csv(os.path.join(out_dir, "fig2_fig3_profiles.csv"),
               ("model", "H", "x", "gap_over_H_minus_1", "Uprime_y", "Omega_z", "Sxy_over_SINF"),
               prof)
    _write_csv(os.path.join(out_dir, "fig3_mean_stresslet.csv"),
               ("model", "H", "mean_Sxy_over_SINF"), means)
    plt = _plt()
    styles = {"free": ":", "superposition": "--", "slit-fts": "-", "slit-multipole": "-."}
    colours = dict(zip(FIG_H, plt.cm.viridis(np.linspace(0, 0.9, len(FIG_H)))))
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for m in models:
        for h in FIG_H:
            sel = [r for r in prof if r[0] == m and r[1] == h]
            gx = [r[3] for r in sel]
            ax[0].plot(gx, [r[4] for r in sel], styles.get(m, "-"),
                       color=colours[h], label=f"H={h:g} {m}" if m == models[-1] else None)
            ax[1].plot(gx, [r[5] for r in sel], styles.get(m, "-"), color=colours[h])
    ax[0].set_xlabel("(x - d/2)/(H - d)")
    ax[0].set_ylabel("U'_y / (gammadot d),  U' = U - gammadot x")
    ax[1].set_xlabel("(x - d/2)/(H - d)")
    ax[1].set_ylabel("Omega / gammadot")
    ax[0].legend(fontsize=7)
    ax[1].set_title("line style: " + ", ".join(f"{m} {styles.get(m, '-')}" for m in models),
                    fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "fig2_sphere_velocities.png"), dpi=120)
    plt.close(fig)
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for m in models:
        for h in FIG_H:
            sel = [r for r in prof if r[0] == m and r[1] == h]
            ax[0].plot([r[3] for r in sel], [r[6] for r in sel], styles.get(m, "-"),
                       color=colours[h], label=f"H={h:g}" if m == models[-1] else None)
        sel = [r for r in means if r[0] == m]
        ax[1].loglog([r[1] - 1 for r in sel], [r[2] for r in sel], styles.get(m, "-"),
                     marker="o", ms=3, label=m)
    for h, vals in TABLE1.items():
        ax[1].plot([h - 1], [vals[-1]], "k*", ms=7,
                   label="paper Table I, highest L" if h == 1.01 else None)
    ax[0].set_xlabel("(x - d/2)/(H - d)")
    ax[0].set_ylabel("S_xy / S_INF")
    ax[0].legend(fontsize=7)
    ax[1].set_xlabel("H/d - 1")
    ax[1].set_ylabel("<S_xy> / S_INF (uniform centres)")
    ax[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "fig3_sphere_stresslet.png"), dpi=120)
    plt.close(fig)
    return sorted(os.listdir(out_dir))


def table1_rows(models=SPHERE_MODELS):
    """Rows (H, L=2, highest-L value, highest L, {model: <S>/S_INF})."""
    from chainslit.chain.sphere import TABLE1, TABLE1_L, mean_stresslet

    rows = []
    for h in tqdm(sorted(TABLE1), desc="Table I", unit="H", leave=False):
        vals = TABLE1[h]
        ours = {m: mean_stresslet(h, m) for m in models}
        rows.append((h, vals[0], vals[-1], TABLE1_L[len(vals) - 1], ours))
    return rows


def format_table1(rows, models=SPHERE_MODELS):
    """Plain-text Table I comparison (relative deviation from the highest-L column)."""
    head = f"{'H/d':>6} {'L=2':>7} {'best L':>12} " + " ".join(
        f"{m:>22}" for m in models)
    lines = [head, "-" * len(head)]
    for h, l2, best, lbest, ours in rows:
        cells = " ".join(f"{ours[m]:9.4f} ({(ours[m] / best - 1) * 100:+6.2f}%)"
                         for m in models)
        lines.append(f"{h:6.2f} {l2:7.3f} {best:7.3f} L={lbest:<2d} {cells}")
    return "\n".join(lines)


def write_table1(rows, path, models=SPHERE_MODELS):
    """CSV of the Table I comparison."""
    _write_csv(path, ("H", "paper_L2", "paper_best", "best_L") + tuple(models),
               [(h, l2, b, lb) + tuple(o[m] for m in models) for h, l2, b, lb, o in rows])


def table1_multipole_rows():
    """Rows (H, L, paper value, slit-multipole value at that L): Table I column by column."""
    from chainslit.chain.sphere import TABLE1, TABLE1_L, mean_stresslet

    cells = [(h, L, ref) for h in sorted(TABLE1) for L, ref in zip(TABLE1_L, TABLE1[h])]
    return [(h, L, ref, mean_stresslet(h, "slit-multipole", L=L))
            for h, L, ref in tqdm(cells, desc="Table I, slit-multipole", unit="cell",
                                  leave=False)]


def format_table1_multipole(rows):
    """Plain-text Table I with slit-multipole at the paper's orders (deviation in %)."""
    orders = sorted({r[1] for r in rows})
    head = f"{'H/d':>6} " + " ".join(f"{'L=' + str(L):>18}" for L in orders)
    lines = ["slit-multipole at the paper's orders L (paper value in brackets):", head,
             "-" * len(head)]
    for h in sorted({r[0] for r in rows}):
        got = {r[1]: r for r in rows if r[0] == h}
        cells = [f"{got[L][3]:7.4f}({got[L][2]:5.3f})" + f"{(got[L][3] / got[L][2] - 1) * 100:+5.2f}%"
                 if L in got else " " * 18 for L in orders]
        lines.append(f"{h:6.2f} " + " ".join(c.rjust(18) for c in cells))
    return "\n".join(lines)


FIGURES = {"sphere": "paper Figs. 2-3: sphere velocities and stresslet vs gap, <S> vs H",
           "table1": "paper Table I: <S_sphere^H>/S_INF, ours vs the paper, column by column "
                     "for slit-multipole",
           "freechains": "free-space chains N=1..8: Bretherton B_N, r_e, Jeffery period",
           "orbits": "paper Figs. 4, 5, 7, 8, 9, 12: chain orbits from tables (built if cheap)",
           "rheology": "paper Figs. 6, 11, 14-19: start-up ensembles (--trajectories each, "
                       "default 10^4)"}


def run_figure(name, out_dir, trajectories=10000, threads=None):
    """Produce one named figure set; returns the text to print.

    ``trajectories`` and ``threads`` are those of the rheology ensembles.
    """
    if name == "orbits":
        from chainslit.figures.orbits import figure_orbits

        return figure_orbits(out_dir)
    if name == "sphere":
        files = figure_sphere(out_dir)
        return "wrote " + ", ".join(os.path.join(out_dir, f) for f in files)
    if name == "table1":
        rows = table1_rows()
        mrows = table1_multipole_rows()
        text = format_table1(rows) + "\n\n" + format_table1_multipole(mrows)
        if out_dir:
            os.makedirs(out_dir, exist_ok=True)
            write_table1(rows, os.path.join(out_dir, "table1.csv"))
            _write_csv(os.path.join(out_dir, "table1_multipole.csv"),
                       ("H", "L", "paper", "slit_multipole"), mrows)
            text += (f"\nwrote {os.path.join(out_dir, 'table1.csv')}, "
                     f"{os.path.join(out_dir, 'table1_multipole.csv')}")
        return text
    if name == "freechains":
        from chainslit.chain.freechains import format_rows, freechain_evidence

        rows, evidence = freechain_evidence()
        text = format_rows(rows) + "\n" + evidence
        if out_dir:
            os.makedirs(out_dir, exist_ok=True)
            _write_csv(os.path.join(out_dir, "freechains.csv"),
                       ("N", "B_N", "r_e", "T_jeffery", "B_spread_over_orientations",
                        "max_abs_Uprime"), rows)
            text += f"\nwrote {os.path.join(out_dir, 'freechains.csv')}"
        return text
    if name == "rheology":
        from chainslit.figures.rheology import figure_rheology

        files = figure_rheology(out_dir, trajectories=trajectories, threads=threads)
        return "wrote " + ", ".join(os.path.join(out_dir, f) for f in files)
    raise ValueError(f"unknown figure {name!r}; available: {', '.join(FIGURES)}")


