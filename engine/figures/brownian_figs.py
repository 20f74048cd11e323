"""Figures of Brownian chains between the walls (beyond the paper; docs/brownian.md).

* :func:`plot_runs`: one (N, H) at one or several Pe: the start-up transient of <S_xy>
  (hydrodynamic, Brownian, total), the steady height and tilt distributions.
* :func:`pe_sweep`: steady <S_xy>, N1 = <S1> and N2 = <S2> per chain (S_INF) against Pe at
  several H/(Nd) for N = 2-5, with the free-space Smoluchowski (Galerkin) curve.

Every figure is a file set ``<stem>.{png,svg,csv,md}`` (chainslit.figures.style.save).
Units: stresslets per chain over S_INF; times in 1/gammadot (1/D_r0 at Pe = 0); heights
over H.
"""
import math

import numpy as np

from chainslit.dynamics.brownian_runs import default_t_max, relaxation_times
from chainslit.figures import style as st

PE_SWEEP = (1.0, 10.0, 100.0)
"""Péclet numbers of the sweep."""
RATIOS = (1.2, 1.5, 2.0, 3.0)
"""H/(Nd) of the sweep (the shipped mobility tables)."""
T_CAP = 1000.0
"""Longest run of the sweep (1/gammadot)."""
EQUILIBRIUM_NOTE = (" At small Pe the normal-stress differences are dominated by the Brownian "
                    "stress of the confined chains, which is anisotropic already at rest (S1 ≠ 0 "
                    "at Pe = 0, docs/brownian.md §5) and scales with kT = 1/(Pe M_r0) in these "
                    "units; the shear-induced part is what remains after subtracting that "
                    "equilibrium value.")
"""Sentence of the sweep's caption on the equilibrium part of N1 and N2."""
PART_STYLE = {"hydro": ("--", "hydrodynamic"), "brownian": (":", "Brownian"),
              "total": ("-", "total")}


def plot_runs(results, out, stem="brownian"):
    """Transient <S_xy> and steady distributions of ``results`` {pe: Brownian} (one (N, H))."""
    fig, axes = st.subplots(1, 3, "double", 2.5)
    rows = []
    first = next(iter(results.values()))
    n, h = first.info["n"], first.info["h"]
    for k, (pe, r) in enumerate(sorted(results.items())):
        col = st.pe_colour(pe)
        for part, (ls, label) in PART_STYLE.items():
            axes[0].plot(r.t, r.mean[part]["Sxy"], ls, color=col,
                         label=f"Pe = {pe:g}, {label}" if k == 0 or part == "total" else None)
        e, d = r.height
        axes[1].step(0.5 * (e[1:] + e[:-1]), d, where="mid", color=col, label=f"Pe = {pe:g}")
        e, d = r.tilt
        axes[2].step(0.5 * (e[1:] + e[:-1]), d, where="mid", color=col, label=f"Pe = {pe:g}")
        for i, t in enumerate(r.t):
            rows.append((pe, t, *(r.mean[part][q][i] for part in PART_STYLE
                                  for q in ("Sxy", "S1", "S2"))))
    unit = first.info["time_unit"]
    axes[0].set_xlabel(r"$\dot\gamma t$" if unit == "1/gammadot" else r"$D_r^0 t$")
    axes[0].set_ylabel(st.LABELS["sxy"])
    axes[0].legend(fontsize=7)
    axes[1].set_xlabel(r"$x / H$")
    axes[1].set_ylabel("probability density (steady)")
    axes[2].set_xlabel(r"$p_x$ (tilt cosine)")
    axes[2].set_ylabel("probability density (steady)")
    axes[2].legend(fontsize=7)
    fig.suptitle(f"Brownian chains, N = {n}, H = {h:g} d", fontsize=8)
    header = ("Pe", "t", *(f"{part}_{q}" for part in PART_STYLE for q in ("Sxy", "S1", "S2")))
    text = (f"# Brownian chains N = {n}, H = {h:g}\n\nLeft: ensemble mean <S_xy>/S_INF after the "
            f"onset of shear from the equilibrium distribution (hydrodynamic dashed, Brownian "
            f"dotted, total solid). Middle and right: steady height and tilt distributions "
            f"(t >= t_steady). Steady values:\n\n")
    for pe, r in sorted(results.items()):
        text += f"- Pe = {pe:g}: " + ", ".join(
            f"{part} {q} {m:.4f} ± {s:.4f}" for part, q, m, s in r.steady_table()
            if part == "total") + f"; rejected steps {r.rejected}\n"
    return st.save(fig, out, stem, header, rows, text)


def _galerkin_free(n, pes, tiny):
    from chainslit.dynamics import smoluchowski as sm

    particle = sm.free_particle(n)
    out = []
    for pe in pes:
        sol = sm.solve(particle, pe, L=16 if tiny else (24 if pe <= 10 else 40))
        out.append(sol.stresses)
    return out


def pe_sweep(out, trajectories=1000, threads=None, tiny=False, table_dir=None, progress=True):
    """Steady <S_xy>, N1, N2 per chain against Pe at several H/(Nd) (N = 2-5) with the
    free-space Galerkin solution; returns the file names written."""
    from tqdm.auto import tqdm

    from chainslit.dynamics.brownian_runs import brownian
    from chainslit.tables.ondemand import open_table

    ns = (2,) if tiny else (2, 3, 4, 5)
    ratios = RATIOS[1:2] if tiny else RATIOS
    pes = PE_SWEEP[:2] if tiny else PE_SWEEP
    fig, axes = st.subplots(len(ns), 3, "double", 1.9 * len(ns) + 0.6, squeeze=False)
    rows = []
    lines = []
    jobs = [(n, q, pe) for n in ns for q in ratios for pe in pes]
    bar = tqdm(total=len(jobs), desc="Brownian sweep", unit="run", disable=not progress)
    for i, n in enumerate(ns):
        gal = _galerkin_free(n, pes, tiny)
        for j, q in enumerate(("Sxy", "S1", "S2")):
            axes[i, j].plot(pes, [g[f"total.{q}"] for g in gal], "k-", lw=0.8,
                            label="free space (Smoluchowski)")
        rows += [(n, "inf", pe, q, g[f"total.{q}"], 0.0, "galerkin") for pe, g in zip(pes, gal, strict=True)
                 for q in ("Sxy", "S1", "S2")]
        for ratio in ratios:
            h = round(ratio * n, 1)
            src = open_table(n, h, path=table_dir)
            vals = {q: [] for q in ("Sxy", "S1", "S2")}
            unrelaxed = []
            for pe in pes:
                t_max = default_t_max(n, h, pe, cap=T_CAP) * (0.05 if tiny else 1.0)
                r = brownian(src, pe, max(64, trajectories // (8 if tiny else 1)), t_max,
                             seed=17, threads=threads)
                tau_t = relaxation_times(n, h, pe)[1]
                unrelaxed.append(t_max < 5 * tau_t)
                for q in vals:
                    m, s = r.steady[f"total.{q}"]
                    vals[q].append((m, s))
                    rows.append((n, h, pe, q, m, s, "brownian dynamics"))
                lines.append(f"N={n} H={h:g} Pe={pe:g}: Sxy {vals['Sxy'][-1][0]:.4f} ± "
                             f"{vals['Sxy'][-1][1]:.4f}, t_max {t_max:.0f}, dt "
                             f"{r.info['dt']:.2g}, {r.info['trajectories']} chains, "
                             f"{r.info['seconds']:.1f} s"
                             + (f"; t_max < 5 tau_t = {5 * tau_t:.0f}: the height distribution "
                                f"has not relaxed" if t_max < 5 * tau_t else ""))
                bar.update()
            for j, q in enumerate(("Sxy", "S1", "S2")):
                m, s = np.array(vals[q]).T
                col = st.confinement_colour(ratio)
                axes[i, j].errorbar(pes, m, s, fmt="-", capsize=2, color=col,
                                    label=f"H/(Nd) = {ratio:g}")
                ok = np.array([not u for u in unrelaxed])
                axes[i, j].plot(np.array(pes)[ok], m[ok], "o", ms=3, color=col)
                axes[i, j].plot(np.array(pes)[~ok], m[~ok], "o", ms=3, color=col, mfc="white")
        axes[i, 0].set_ylabel(f"N = {n}\n" + r"$\langle S_{xy}\rangle / S_\infty$")
        axes[i, 1].set_ylabel(r"$N_1 = \langle S_1\rangle / S_\infty$")
        axes[i, 2].set_ylabel(r"$N_2 = \langle S_2\rangle / S_\infty$")
    bar.close()
    for ax in axes.ravel():
        ax.set_xscale("log")
        ax.set_xlabel(r"Pe $= \dot\gamma / D_r^0$")
    axes[0, 2].plot([], [], "o", ms=3, color="0.35", mfc="white",
                    label="open: height distribution not relaxed ($t_{max} < 5\\tau_t$)")
    st.legend_below(fig, axes[0, 2], ncol=3)
    header = ("N", "H", "Pe", "quantity", "mean", "se", "method")
    text = ("# Brownian chains: steady shear rheology against Pe\n\nSteady ⟨S_xy⟩, N1 = ⟨S_yy - "
            "S_xx⟩ and N2 = ⟨S_xx - S_zz⟩ per chain over S_INF (hydrodynamic plus Brownian "
            "stress), against Pe = γ̇/D_r0, for H/(Nd) = " + ", ".join(f"{q:g}" for q in ratios)
            + " (coloured, one standard error; open markers: runs shorter than five "
            "translational relaxation times, whose height distribution has not relaxed, listed "
            "below) and in free space (black: the Galerkin solution "
            "of the Smoluchowski equation, chainslit.dynamics.smoluchowski)." + EQUILIBRIUM_NOTE
            + "\n\n")
    text = st.with_runs(text, "chainslit figures brownian --out DIR", lines)
    return st.save(fig, out, "brownian_pe_sweep", header, rows, text)


def startup_damping(out, n=2, h=3.0, pes=(10.0, 100.0, 1000.0), trajectories=2000, t_max=150.0,
                    threads=None, tiny=False, table_dir=None):
    """<S_xy>(t) and <S1>(t) after the onset of shear from rho_eq at several Pe, against the
    paper's non-Brownian start-up (chainslit.startup) of the same (N, H): thermal motion damps
    the oscillations and moves the long-time plateau.  Returns the file names written."""
    import chainslit
    from chainslit.tables.ondemand import open_table

    src = open_table(n, h, path=table_dir)
    if tiny:
        pes, trajectories, t_max = pes[:1], 128, 10.0
    det = chainslit.startup(src, max(trajectories, 2), t_max, seed=3, threads=threads)
    fig, axes = st.subplots(1, 2, "double", 2.6)
    rows = [(math.inf, t, a, b) for t, a, b in zip(det.t, det.Sxy, det.S1, strict=True)]
    axes[0].plot(det.t, det.Sxy, color="black", lw=1.0, label="non-Brownian (paper)")
    axes[1].plot(det.t, det.S1, color="black", lw=1.0, label="non-Brownian (paper)")
    lines = [f"non-Brownian: {det.kept} kept of {trajectories}"]
    for pe in pes:
        r = chainslit.brownian(src, pe, trajectories, t_max, seed=3, threads=threads,
                               records=400 if not tiny else 50, t_steady=0.75 * t_max)
        col = st.pe_colour(pe)
        for ax, q in zip(axes, ("Sxy", "S1"), strict=True):
            m, e = r.mean["total"][q], r.se["total"][q]
            ax.fill_between(r.t, m - e, m + e, color=col, alpha=0.25, lw=0)
            ax.plot(r.t, m, color=col, label=f"Pe = {pe:g}")
        rows += [(pe, t, a, b) for t, a, b in zip(r.t, r.mean["total"]["Sxy"],
                                                  r.mean["total"]["S1"], strict=True)]
        m, s = r.steady["total.Sxy"]
        lines.append(f"Pe = {pe:g}: <S_xy> over the last quarter {m:.4f} ± {s:.4f}; "
                     f"rejected steps {r.rejected}")
    for ax, key in zip(axes, ("sxy", "s1"), strict=True):
        ax.set_xlabel(st.LABELS["t"])
        ax.set_ylabel(st.LABELS[key])
    axes[1].legend(fontsize=7)
    fig.suptitle(f"start-up with Brownian motion, N = {n}, H = {h:g} d", fontsize=8)
    text = (f"# Start-up with Brownian motion, N = {n}, H = {h:g}\n\nEnsemble means of the total "
            f"stresslet (hydrodynamic plus Brownian, over S_INF) after the onset of shear from "
            f"rho_eq, at Pe = {', '.join(f'{q:g}' for q in pes)} (bands: one standard error), "
            f"and the paper's non-Brownian start-up of the same system (black). {trajectories} "
            "chains each.\n\n")
    text = st.with_runs(text, "chainslit figures brownian --out DIR", lines)
    return st.save(fig, out, "brownian_startup", ("Pe", "t", "Sxy", "S1"), rows, text)
