"""The paper's confinement figures 18 and 19 from compiled start-up ensembles.

Short- and long-time shear stress and the initial normal-stress amplitudes per sphere,
normalised by the mean sphere stresslet of the same slit (paper Eqs. 20–22), against the
confinement H/(Nd), with the free-space limits; the ensembles are those of
:class:`chainslit.figures.startup_figs.Ensembles`.
"""
import math

import numpy as np

from chainslit.figures import claims
from chainslit.figures import style as st
from chainslit.figures.startup_figs import BATCHES, RATIOS, _by_n, _confinement, confinement_summary


def fig18(ens, out, tiny=False):
    """Fig. 18: short (dashed) and long-time (solid) shear stress vs H/(N d); dotted: N = 5 with
    eps_min < 1e-3 excluded; inset: the free-space limits against N."""
    fig, axd = st.mosaic([["M", "M", "I"]], "double", 2.8)
    ax, ins = axd["M"], axd["I"]
    rows, paper, curves = [], [], {}
    data = _confinement(ens, tiny)
    for n, runs in _by_n(data):
        pts = []
        for q, r in runs:
            c = confinement_summary(r)
            pts.append((q, *c["short"], *c["long"]))
        q, s, ss, lo, ls = (np.array(v) for v in zip(*pts, strict=True))
        ax.errorbar(q, s, ss, fmt="o--", ms=3, capsize=2, color=st.colour(n))
        ax.errorbar(q, lo, ls, fmt="s-", ms=3, capsize=2, color=st.colour(n), label=f"N = {n}")
        rows += [(n, "all", a, b, c, d, e) for a, b, c, d, e in zip(q, s, ss, lo, ls, strict=True)]
        curves[n] = list(zip(q, s, lo, strict=True))
        paper.append(f"N={n}: short " + ", ".join(f"{a:g}: {b:.3f}" for a, b in zip(q, s, strict=True))
                     + "; long " + ", ".join(f"{a:g}: {b:.3f}" for a, b in zip(q, lo, strict=True)))
    nmax = max({d[0] for d in data})
    dots = []
    for q in (RATIOS[:2] if tiny else RATIOS):
        r = ens.get(nmax, round(q * nmax, 6), eps_cut=1e-3)
        if r is not None:
            c = confinement_summary(r)
            dots.append((q, *c["long"]))
    if dots:
        q, lo, ls = (np.array(v) for v in zip(*dots, strict=True))
        ax.plot(q, lo, ":", color=st.colour(nmax), lw=1.6,
                label=rf"N = {nmax}, $\epsilon_{{\min}} < 10^{{-3}}$ excluded")
        rows += [(nmax, "eps_min>=1e-3", a, np.nan, np.nan, b, c) for a, b, c in dots]
        paper.append(f"N={nmax}, long-time without eps_min < 1e-3: " + ", ".join(
            f"{a:g}: {b:.3f}" for a, b in zip(q, lo, strict=True)) + " (paper: nearly on the solid line)")
    free = []
    for n in ((1, 2) if tiny else (1, 2, 3, 4, 5)):
        r = ens.get(n, math.inf, t_max=150.0)
        c = confinement_summary(r)
        free.append((n, c["short"][0], c["long"][0]))
    fn, fs, fl = (np.array(v) for v in zip(*free, strict=True))
    ins.plot(fn, fs, "o--", ms=2.5, color="0.3", lw=0.8)
    ins.plot(fn, fl, "s-", ms=2.5, color="0.3", lw=0.8)
    ins.set_xlabel("N")
    ins.set_ylabel(r"$\langle S_{xy}\rangle / (N \langle S^H_{sphere}\rangle)$")
    ins.set_title(r"free space, $H/(Nd) \to \infty$", loc="left")
    rows += [(n, "free", math.inf, a, np.nan, b, np.nan) for n, a, b in free]
    ax.set_xlabel(st.LABELS["confinement"])
    ax.set_ylabel(r"$\langle S_{xy}\rangle / (N \langle S^H_{sphere}\rangle)$")
    st.legend_below(fig, ax, ncol=5, title="dashed: t = 0, solid: long time")
    paper.append("free-space limits (inset, N = 1…): short " + ", ".join(f"{v:.3f}" for v in fs)
                 + "; long " + ", ".join(f"{v:.3f}" for v in fl))
    paper.append("Paper: the initial response grows as the channel narrows; the long-time "
                 "response grows for dumbbells but falls for longer chains.")
    text = st.caption(18, "shear stress against confinement", "Short-time (t = 0, dashed) and "
                      "long-time (solid) ⟨S_xy⟩ per sphere, normalised by the mean sphere "
                      "stresslet in the same slit (paper Eq. 20), against H/(Nd); dotted: the "
                      "longest chain's long-time value without the trajectories with "
                      "ε_min < 1e-3; right (the paper's inset): the limits H/(Nd) → ∞ (free "
                      "space) against N. "
                      "Error bars: one standard error.",
                      [("H/(Nd)", ", ".join(f"{q:g}" for q in (RATIOS[:2] if tiny else RATIOS))),
                       ("exclusion", "ε_min ≤ 1e-5 (all), ε_min < 1e-3 (dotted)")],
                      ens.sources(), paper, claims=_fig18_claims(ens, curves, dots, nmax))
    return st.save(fig, out, "fig18_shear_stress_confinement",
                   ("N", "set", "H_over_Nd", "short", "short_se", "long", "long_se"), rows, text)


def _fig18_claims(ens, curves, dots, nmax):
    solid = {q: lo for q, _, lo in curves.get(nmax, [])}
    gap = max((abs(lo / solid[q] - 1) for q, lo, _ in dots if q in solid), default=None)
    r = ens.get(4, 6.0) if 4 in curves else None
    n4 = (r.sxy_t0[0], r.sxy_long[0]) if r is not None else None
    return claims.fig18(curves, n4, gap)


def _amplitude_se(r, comp):
    """Standard error of max - min of a mean curve over the first two median periods."""
    mean, se = getattr(r, comp), getattr(r, comp + "_se")
    window = r.t <= 2 * np.median(r.periods) if r.periods.size else r.t < 0
    if not window.any():
        return math.nan
    m, s = mean[window], se[window]
    return float(math.hypot(s[np.argmax(m)], s[np.argmin(m)]))


def _batch_spread(ens, n, h, batches):
    """Standard deviation of the normalised N1 and N2 amplitudes of one ensemble of
    ``ens.trajectories`` chains, measured from ``batches`` independent sub-ensembles (own
    seeds, ``ens.trajectories // batches`` chains each): SD over the batches / sqrt(batches)."""
    from chainslit.dynamics.ensembles import startup

    src = ens.srcs.get(n, h)
    size = max(ens.trajectories // batches, 2)
    amps = []
    for k in range(batches):
        r = startup(src, size, ens.t_max, ens.seed + 1 + k, threads=ens.threads)
        c = confinement_summary(r)
        amps.append((c["N1_amplitude"], c["N2_amplitude"]))
    return np.std(np.array(amps), axis=0, ddof=1) / math.sqrt(batches)


def fig19(ens, out, tiny=False):
    """Fig. 19: initial oscillation amplitudes of N1 and N2 against H/(N d); error bars one
    standard deviation of the amplitude (the paper's convention), measured from independent
    sub-ensembles."""
    fig, ax = st.subplots(1, 2, "double", 2.6)
    rows, paper = [], []
    data = _confinement(ens, tiny)
    batches = 4 if tiny else BATCHES
    ratio1, ratio2, free, amps = [], [], {}, {}
    for n, runs in _by_n(data):
        pts = []
        for q, r in runs:
            c = confinement_summary(r)
            scale = c["N1_amplitude"] / r.s1_amplitude if r.s1_amplitude else math.nan
            sd1, sd2 = _batch_spread(ens, n, round(q * n, 6), batches)
            pts.append((q, c["N1_amplitude"], sd1, _amplitude_se(r, "S1") * scale,
                        c["N2_amplitude"], sd2, _amplitude_se(r, "S2") * scale))
        q, a1, d1, e1, a2, d2, e2 = (np.array(v) for v in zip(*pts, strict=True))
        ax[0].errorbar(q, a1, d1, fmt="o-", ms=3, capsize=2, color=st.colour(n), label=f"N = {n}")
        ax[1].errorbar(q, a2, d2, fmt="o-", ms=3, capsize=2, color=st.colour(n))
        rows += list(zip([n] * len(q), q, a1, d1, e1, a2, d2, e2, strict=True))
        amps[n] = list(zip(q, a1, d1, a2, d2, strict=True))
        paper.append(f"N={n}: ΔN1 " + ", ".join(f"{a:g}: {b:.3f}±{c:.3f}" for a, b, c in
                                                zip(q, a1, d1, strict=True))
                     + "; ΔN2 " + ", ".join(f"{b:.3f}±{c:.3f}" for b, c in zip(a2, d2, strict=True)))
        paper.append(f"N={n}: measured SD / propagated standard error, ΔN1 "
                     + ", ".join(f"{a / b:.2f}" for a, b in zip(d1, e1, strict=True)) + "; ΔN2 "
                     + ", ".join(f"{a / b:.2f}" for a, b in zip(d2, e2, strict=True)))
        ratio1.extend(d1 / e1)
        ratio2.extend(d2 / e2)
        c = confinement_summary(ens.get(n, math.inf, t_max=150.0))
        free[n] = (c["N1_amplitude"], c["N2_amplitude"])
        for a, v in zip(ax, free[n], strict=True):
            a.axhline(v, color=st.colour(n), ls=":", lw=0.8)
        rows.append((n, math.inf, *free[n][:1], np.nan, np.nan, free[n][1], np.nan, np.nan))
    for a, lab in zip(ax, (r"$\Delta N_1$", r"$\Delta N_2$"), strict=True):
        a.set_xlabel(st.LABELS["confinement"])
        a.set_ylabel(lab + r" $/ (N \langle S^H_{sphere}\rangle)$")
    ax[0].plot([], [], ":", color="0.35", lw=0.8, label="free space")
    st.legend_below(fig, ax[0], ncol=5)
    paper.append("free space (dotted, H/(Nd) → ∞; N ⟨S^H_sphere⟩ → N S_INF): " + ", ".join(
        f"N={n}: ΔN1 {a:.3f}, ΔN2 {b:.3f}" for n, (a, b) in free.items()))
    if 2 in free:
        lo = min(data, key=lambda d: d[1] if d[0] == 2 else math.inf)
        c = confinement_summary(lo[2])
        paper.append(
            f"N = 2, ΔN1 ≈ ΔN2 and ΔN2 rising with confinement: the near-equality is already "
            f"there in free space ({free[2][0]:.3f} and {free[2][1]:.3f}), so it is a property "
            "of the dumbbell's own stresslet, not of the walls: the part of the stresslet "
            "linear in pp (pp·E + E·pp) has S_xx = S_yy and adds to N2 only, the quartic part "
            "pp(pp:E) gives N1; for a short, nearly isotropic particle the two are comparable, "
            "for longer chains the quartic part wins (ΔN1/ΔN2 = " + ", ".join(
                f"{a / b:.2f}" for n, (a, b) in free.items()) + " for N = " + ", ".join(
                map(str, free)) + " in free space). The walls then raise ΔN2 of "
            f"dumbbells to {c['N2_amplitude']:.3f} at H/(Nd) = {lo[1]:g} "
            f"({100 * (c['N2_amplitude'] / free[2][1] - 1):+.0f}% on free space) while they "
            "lower it for N ≥ 3.")
    paper.append("Paper: both amplitudes are reduced by confinement; error bars (one standard "
                 "deviation) matter for N2 only. The paper's 'one standard deviation' is taken "
                 "here as that of the amplitude estimate over repeated ensembles, measured from "
                 f"{batches} independent sub-ensembles (its own uncertainty about "
                 f"{100 / math.sqrt(2 * (batches - 1)):.0f}%). Against the standard error "
                 "propagated from the ensemble's standard errors at the two extremes "
                 "(hypot of the two), the measured SD is "
                 f"{min(ratio2):.2f}–{max(ratio2):.2f} times it for ΔN2 and "
                 f"{min(ratio1):.2f}–{max(ratio1):.2f} times it for ΔN1: the propagation treats "
                 "the errors at the maximum and the minimum as independent, and for N1 they "
                 "are likely anticorrelated (the same chains make the peak and the trough), "
                 "so it underestimates. The CSV has both. The other convention, the spread of "
                 "single chains' contributions, is sqrt(trajectories) times larger and says "
                 "nothing about the accuracy of the mean.")
    text = st.caption(19, "normal-stress amplitudes against confinement", "Initial oscillation "
                      "amplitudes (max − min over the first two median periods) of the first "
                      "and second normal stress differences, per sphere and normalised as in "
                      "paper Eq. 21, against H/(Nd); error bars: one standard deviation of the "
                      f"amplitude, from {batches} independent sub-ensembles.",
                      [("H/(Nd)", ", ".join(f"{q:g}" for q in (RATIOS[:2] if tiny else RATIOS))),
                       ("error bars", f"SD over {batches} sub-ensembles of "
                                      f"{ens.trajectories // batches} chains / sqrt({batches})")],
                      ens.sources(), paper, claims=claims.fig19(amps, free) if amps else ())
    return st.save(fig, out, "fig19_normal_stress_amplitudes",
                   ("N", "H_over_Nd", "N1_amplitude", "N1_sd", "N1_se", "N2_amplitude", "N2_sd",
                    "N2_se"), rows, text)
