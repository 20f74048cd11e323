"""Beyond the paper: how much the rheology depends on the near-contact model (docs/contacts.md).

One file set ``contact_study.{png,svg,csv,md}`` at print size (7 in wide), start-up ensembles
of N = 2-5 at H/(Nd) = 1.2, 1.5, 2 and 3 (the systems with shipped mobility tables), each
run contact-free with the paper's drop rule (trajectories whose gap falls below 1e-5 d are
left out) and with a hard core of delta = 1e-6 ... 1e-2 d (no trajectory left out):

(a) the relative change of the long-time <S_xy> against delta at H/(Nd) = 1.2, per N;
(b) the same against H/(Nd) at the smallest delta (the trajectories the drop rule leaves out,
    kept) and the largest, per N;
(c) the near-contact fraction: the share of the contact-free trajectories whose smallest
    gap falls below delta, against delta, at H/(Nd) = 1.2 (the drop rule's share at 1e-5);
(d) the relative change of the first N1 oscillation amplitude against delta at 1.2.

Errors: the two ensembles share their starts (same seed), so the difference of their means
has a smaller error than either; the bars give the conservative sqrt(se_a^2 + se_b^2).
Units: stresses over S_INF, times in 1/gammadot, delta in d.
"""
import math

from chainslit.figures import style as st

RATIOS = (1.2, 1.5, 2.0, 3.0)
"""H/(Nd) of the study (mobility tables are shipped for N = 2-5 there)."""
NS = (2, 3, 4, 5)
DELTAS = (1e-6, 1e-5, 1e-4, 1e-3, 1e-2)
T_MAX = 300.0


def _runs(n, h, trajectories, deltas, threads, progress, table_dir=None):
    """{None or delta: Startup} of one system."""
    import chainslit
    from chainslit import contacts as ct

    tab = chainslit.open_table(n, h, path=table_dir)
    out = {None: chainslit.startup(tab, trajectories, T_MAX, seed=3, n_times=301,
                                   threads=threads, progress=progress)}
    for d in deltas:
        out[d] = chainslit.startup(tab, trajectories, T_MAX, seed=3, n_times=301,
                                   threads=threads, progress=progress,
                                   contact=ct.HardCore(d), eps_cut=min(1e-5, 0.5 * d))
    return out


def _change(a, b):
    """(b - a)/a of two (mean, se) and its conservative error."""
    rel = (b[0] - a[0]) / a[0]
    return rel, math.hypot(a[1], b[1]) / abs(a[0])


def _near_fraction(res, delta):
    """Share of the trajectories whose smallest gap fell below delta (from eps_hist)."""
    edges, counts = res.eps_hist
    total = counts.sum()
    if total == 0:
        return math.nan
    below = counts[edges[1:] <= delta].sum()
    return float(below / total)


def contact_figure(out, trajectories=4000, threads=None, tiny=False, table_dir=None,
                   progress=False):
    """The four panels (module docstring); returns the file names written."""
    ns = NS[:2] if tiny else NS
    ratios = RATIOS[:2] if tiny else RATIOS
    deltas = (1e-4, 1e-2) if tiny else DELTAS
    size = max(64, trajectories // 16) if tiny else trajectories
    data, rows, lines = {}, [], []
    for n in ns:
        for r in ratios:
            h = round(r * n, 6)
            data[(n, r)] = runs = _runs(n, h, size, deltas, threads, progress, table_dir)
            base = runs[None]
            lines.append(f"N={n}, H={h:g} (H/(Nd) = {r:g}): contact-free kept {base.kept} of "
                         f"{size} (dropped {sum(base.excluded.values())}), long-time <S_xy> "
                         f"{base.sxy_long[0]:.4f} ± {base.sxy_long[1]:.4f}")
            for d in deltas:
                res = runs[d]
                rel, err = _change(base.sxy_long, res.sxy_long)
                n1 = (res.s1_amplitude - base.s1_amplitude) / base.s1_amplitude
                rows.append((n, h, r, d, res.kept, float(res.sxy_long[0]),
                             float(res.sxy_long[1]), rel, err, float(res.s1_amplitude),
                             n1, _near_fraction(base, d)))
    header = ("N", "H", "H_over_Nd", "delta", "kept", "Sxy_long", "Sxy_long_se",
              "rel_change_Sxy_long", "rel_change_se", "N1_amplitude", "rel_change_N1",
              "near_contact_fraction")
    fig, axes = st.subplots(2, 2, "double", 5.0)
    ax_a, ax_b, ax_c, ax_d = axes.ravel()
    r0 = ratios[0]
    small, large = deltas[0], deltas[-1]
    for n in ns:
        mine = [row for row in rows if row[0] == n and row[2] == r0]
        ds = [row[3] for row in mine]
        col = st.colour(n)
        ax_a.errorbar(ds, [100 * row[7] for row in mine], [100 * row[8] for row in mine],
                      fmt="o-", ms=3, capsize=2, color=col, label=f"N = {n}")
        share = [(row[3], row[11]) for row in mine if row[11] > 0]
        if share:
            ax_c.plot(*zip(*share, strict=True), "o-", ms=3, color=col)
        ax_d.plot(ds, [100 * row[10] for row in mine], "o-", ms=3, color=col)
        for d, style in ((small, "o-"), (large, "s--")):
            at = [row for row in rows if row[0] == n and row[3] == d]
            ax_b.errorbar([row[2] for row in at], [100 * row[7] for row in at],
                          [100 * row[8] for row in at], fmt=style, ms=3, capsize=2, color=col,
                          mfc="white" if d == large else col)
    for ax in (ax_a, ax_c, ax_d):
        ax.set_xscale("log")
        ax.set_xlabel(r"hard-core gap $\delta/d$")
    ax_c.set_yscale("log")
    for ax in (ax_a, ax_b, ax_d):
        ax.axhline(0.0, color="0.6", lw=0.6)
    ax_a.set_ylabel(r"change of long-time $\langle S_{xy}\rangle$ (%)")
    ax_a.set_title(rf"$H/(Nd)$ = {r0:g}", fontsize=8)
    ax_b.set_xlabel(r"$H/(Nd)$")
    ax_b.set_ylabel(r"change of long-time $\langle S_{xy}\rangle$ (%)")
    ax_b.set_title(rf"$\delta$ = {small:.0e} $d$ (filled), {large:.0e} $d$ (open)", fontsize=8)
    ax_c.set_ylabel(r"share with $\varepsilon_{min} < \delta$ without contact")
    ax_c.set_title(rf"$H/(Nd)$ = {r0:g}", fontsize=8)
    ax_d.set_ylabel(r"change of the first $N_1$ amplitude (%)")
    ax_d.set_title(rf"$H/(Nd)$ = {r0:g} (no error estimate)", fontsize=8)
    ax_a.legend(fontsize=7)
    for ax, tag in zip(axes.ravel(), "abcd", strict=True):
        ax.set_title(f"({tag})", loc="left", fontsize=8)
    text = ("# Near-contact forces: how much the rheology depends on them\n\n"
            "Start-up ensembles (paper Sec. V) of chains of N spheres, seed 3, "
            f"{size} trajectories per run, t_max = {T_MAX:g}/gammadot, coefficient tables "
            "as `chainslit.open_table` finds them (converged slit-multipole where shipped) "
            "and the shipped mobility tables. Each system runs contact-free with the paper's "
            "drop rule (trajectories whose gap falls below 1e-5 d are left out) and with a "
            "hard core of delta (no sphere-wall gap below delta, docs/contacts.md; none left "
            "out). (a) Relative change of the long-time <S_xy> against delta at the most "
            "confined ratio; (b) the same against H/(Nd) at the smallest delta (filled: in "
            "effect the drop rule's bias, since a hard core that small keeps the trajectories "
            "the rule leaves out) and the largest (open); (c) the share of the "
            "contact-free trajectories whose smallest gap falls below delta (the ones the "
            "hard core touches); (d) relative change of the first N1 oscillation amplitude "
            "(max - min over the first two median periods). Bars: one conservative standard "
            "error, sqrt(se_a^2 + se_b^2) (the runs share their starts, so the true error of "
            "the difference is smaller).\n\n")
    text = st.with_runs(text, "chainslit figures contact --out DIR", lines, not_shown=(
        "H < Nd (jamming): the mobility tables do not cover slits narrower than the chain "
        "yet."))
    return st.save(fig, out, "contact_study", header, rows, text)
