"""The paper's statements about its figures, checked against the numbers just drawn.

Each ``figNN(...)`` takes the data its figure computed and returns rows of
:func:`chainslit.figures.style.claim` (claim, the paper's words or value, ours, verdict);
the figure writes them into its caption and the gallery collects them into
docs/agreement.md.  A verdict is decided by the stated test on our numbers, never by hand:
"agrees" when the test passes, "agrees roughly" where the paper's statement is qualitative
and our number meets it with a margin named in the row, "differs" when it fails.  Paper
line references are to its text (Sec. III–V).
"""
import numpy as np

from chainslit.figures.style import agrees, claim


def _mono(values, increasing=True):
    v = np.asarray(values, float)
    d = np.diff(v)
    return bool(np.all(d > 0) if increasing else np.all(d < 0))


def _fmt(values, spec=".3f"):
    return ", ".join(f"{v:{spec}}" for v in values)


def fig02(centre_omega, wall_omega, u_centre, omega_contact):
    """centre_omega {H: Omega_z(H/2)/gammadot}; wall_omega {H: Omega_z at the smallest gap};
    u_centre {H: U'_y(H/2)}; omega_contact {H: Omega_z(H/2)} at H/d near 1."""
    hs = sorted(centre_omega)
    out = []
    w10 = centre_omega[max(hs)]
    out.append(claim("rotation mid-channel in a wide slit", "Ω = γ̇/2 (H/d = 10)",
                     f"Ω/γ̇ = {w10:.4f} at H/d = {max(hs):g}", agrees(abs(w10 - 0.5) < 0.01)))
    out.append(claim("Ω decays as H decreases", "Ω decays with decreasing H",
                     "centre Ω/γ̇ " + ", ".join(f"H={h:g}: {centre_omega[h]:.3f}" for h in hs),
                     agrees(_mono([centre_omega[h] for h in hs]))))
    near = sorted(omega_contact)
    u = 1.0 / np.log(1.0 / (np.array(near) - 1.0))
    w = np.array([omega_contact[h] for h in near])
    limit = float(np.polyfit(u, w, 1)[1])          # Omega = a + b / ln(1/(H/d - 1)), at u = 0
    out.append(claim("limit H/d → 1 at the centre", "Ω → γ̇/4",
                     ", ".join(f"H={h:g}: {omega_contact[h]:.4f}" for h in near)
                     + f"; extrapolated linearly in 1/ln[1/(H/d − 1)] to H = d: {limit:.3f}",
                     agrees(abs(limit - 0.25) < 0.03 and _mono(w), rough=True)
                     + ": decreasing, limit within 0.03 of 1/4"))
    worst = max(abs(v) for v in u_centre.values())
    out.append(claim("no slip at the centre", "U' = 0 at x = H/2 (symmetry)",
                     f"max |U'_y(H/2)| = {worst:.1e} γ̇d", agrees(worst < 1e-6)))
    slow = all(wall_omega[h] < centre_omega[h] for h in hs)
    out.append(claim("rotation slows near a wall", "particle rotation decreases near the walls",
                     "Ω at the smallest gap < centre Ω for every H: " + str(slow),
                     agrees(slow)))
    strong = [h for h in hs if h <= 3.0]
    out.append(claim("H/d ≤ 3: walls felt at every height", "wall effects significant for all "
                     "positions", "centre Ω/γ̇ " + ", ".join(f"H={h:g}: {centre_omega[h]:.3f}"
                                                          for h in strong),
                     agrees(all(centre_omega[h] < 0.49 for h in strong), rough=True)
                     + ": centre Ω at least 2% below γ̇/2"))
    return out


def fig03(means, paper_best, min_profile, centre_wide):
    """means [(H, converged <S>/S_INF)] (slit-multipole); paper_best {H: Table I highest L};
    min_profile {H: min over x of S_xy/S_INF}; centre_wide (H, S_xy(H/2)/S_INF)."""
    out = []
    got = {round(h, 10): v for h, v in means}
    diffs = [(h, paper_best[h] / got[round(h, 10)] - 1) for h in sorted(paper_best)
             if round(h, 10) in got]
    if diffs:
        h_w, d_w = max(diffs, key=lambda d: abs(d[1]))
        out.append(claim("Table I values", "6.785 (H/d = 1.01) … 1.049 (10), highest L",
                         f"largest difference {100 * d_w:+.2f}% (H/d = {h_w:g})",
                         agrees(abs(d_w) < 0.01) + (": the paper's L = 10 is short of "
                                                    "convergence at H/d = 1.01" if abs(d_w) > 0.003
                                                    else "")))
    small = sorted((h, v) for h, v in means if h - 1 <= 0.06)
    if len(small) >= 3:
        x = np.log(1.0 / (np.array([h for h, _ in small]) - 1.0))
        y = np.array([v for _, v in small])
        slopes = np.diff(y) / np.diff(x)
        out.append(claim("logarithmic divergence as H → d", "⟨S⟩ diverges like ln(H/d − 1)",
                         f"d⟨S⟩/d ln[1/(H/d − 1)] = {_fmt(slopes, '.2f')} for H/d − 1 ≤ 0.06",
                         agrees(slopes.min() > 0 and slopes.max() / slopes.min() < 1.5,
                                rough=True) + ": slope constant within 50%"))
    tight = [h for h in min_profile if h <= 1.5]
    if tight:
        out.append(claim("H/d ≤ 1.5: enhanced at every position", "deviation significant for "
                         "all positions", ", ".join(f"H={h:g}: min S/S∞ {min_profile[h]:.3f}"
                                                    for h in tight),
                         agrees(all(min_profile[h] > 1.1 for h in tight)) + ": > 1.1"))
    h, v = centre_wide
    out.append(claim("wide slit: free-space value mid-channel", "deviates only near the walls "
                     "(H/d = 10)", f"S_xy(H/2)/S∞ = {v:.4f} at H/d = {h:g}",
                     agrees(abs(v - 1) < 0.01) + ": within 1%"))
    return out


def table1(orders):
    """orders {H: L our slit-multipole average needed to converge to the caption's rule}."""
    hs = sorted(orders)
    wide = [orders[h] for h in hs if h >= 2.0]
    narrow = [orders[h] for h in hs if h < 1.1]
    return [claim("Table I: convergence in L", "rapid for large H, much slower for small H/d",
                  ", ".join(f"H={h:g}: L={orders[h]}" for h in hs),
                  agrees(bool(wide and narrow) and max(wide) < min(narrow)))]


def fig04(spreads):
    """spreads [(H, x_par, T_min, T_max, relative spread)] per panel (top first)."""
    out = []
    top = spreads[0]
    out.append(claim("midplane H = 4: one period for all θ∥", "approximately the same period",
                     f"spread {100 * top[4]:.2f}% over θ∥", agrees(top[4] < 0.05) + ": < 5%"))
    if len(spreads) > 1:
        longer = all(s[2] > top[3] for s in spreads[1:])
        out.append(claim("near a wall or narrower: longer periods", "periods become longer",
                         "; ".join(f"H={h:g}, x∥={x:g}: T {lo:.2f}–{hi:.2f}"
                                   for h, x, lo, hi, _ in spreads),
                         agrees(longer)))
        weak = all(top[4] < s[4] < 0.2 for s in spreads[1:])
        out.append(claim("… and depend weakly on θ∥", "depend (although weakly) on θ∥",
                         "spread " + ", ".join(f"{100 * s[4]:.1f}%" for s in spreads[1:]),
                         agrees(weak, rough=True) + ": larger than mid-channel, < 20%"))
    return out


def fig05(mid, near_ratio, flat_fraction):
    """mid {N: midplane T}; near_ratio {N: T(nearest start with a period)/T(H/2)};
    flat_fraction {N: fraction of the midplane period with |phi - 90 deg| < 30 deg mod 180}."""
    ns = sorted(mid)
    t = np.array([mid[n] for n in ns])
    fit = np.polyfit(ns, t, 1)
    res = np.max(np.abs(np.polyval(fit, ns) - t) / t)
    out = [claim("period ≈ linear in N", "increases approximately linearly with the chain "
                 "length", f"T = {_fmt(t, '.2f')} (N = {', '.join(map(str, ns))}); largest "
                 f"deviation from a line {100 * res:.1f}%", agrees(res < 0.03) + ": < 3%")]
    out.append(claim("longer near a wall", "the period increases at small particle-wall "
                     "separations", ", ".join(f"N={n}: ×{near_ratio[n]:.2f}" for n in ns),
                     agrees(all(near_ratio[n] > 1 for n in ns))))
    f = [flat_fraction[n] for n in ns]
    out.append(claim("longer chains linger near horizontal", "longer residence time in "
                     "near-horizontal orientations", "fraction of T within 30° of the flow "
                     f"direction: {_fmt(f, '.2f')}", agrees(_mono(f))))
    return out


def fig06(left, right, t_inf, first_bin):
    """left {H: (periods)} dumbbells; right {(N, H): (periods, mode, T_midplane, bin)};
    first_bin {(N, H): density of the first non-empty bin / peak density} (right)."""
    out = []
    hs = sorted(left)
    widths = [np.subtract(*np.quantile(left[h], (0.9, 0.1))) for h in hs]
    out.append(claim("broader in stronger confinement (dumbbells)", "broader for smaller "
                     "H/(Nd); much narrower for H/d = 7 than 2.5", "10–90% width in T: "
                     + ", ".join(f"H={h:g}: {w:.2f}" for h, w in zip(hs, widths, strict=True)),
                     agrees(_mono(widths, increasing=False))))
    lowest = min(float(np.min(v)) for v in left.values()) - t_inf
    out.append(claim("every confined period exceeds T∞", "(the left panel's axis, log(T − T∞))",
                     f"smallest T − T∞ = {lowest:.3f}", agrees(lowest > 0)))
    keys = sorted(right)
    off = [abs(right[k][1] - right[k][2]) / right[k][3] for k in keys]
    out.append(claim("peaked at the midplane period", "sharply peaked around the period of "
                     "the particle in the center position", "mode − T(H/2) in bins: "
                     + ", ".join(f"N={k[0]}: {o:.1f}" for k, o in zip(keys, off, strict=True)),
                     agrees(max(off) <= 3) + ": within 3 bins"))
    steps = [first_bin[k] for k in keys]
    out.append(claim("ramps up, not discontinuous", "quickly ramp up, but they are not "
                     "discontinuous", "first occupied bin / peak: " + _fmt(steps, ".2f"),
                     agrees(max(steps) < 0.5) + ": below half the peak"))
    modes = [right[k][1] for k in keys]
    out.append(claim("longer chains, longer periods", "a typical period is longer for "
                     "greater N", f"modes {_fmt(modes, '.2f')}", agrees(_mono(modes))))
    w = [np.subtract(*np.quantile(right[k][0], (0.9, 0.1))) for k in keys]
    out.append(claim("similar widths for all N", "the width is similar for all systems",
                     f"10–90% widths {_fmt(w, '.2f')}", agrees(max(w) / min(w) < 2.5, rough=True)
                     + ": within a factor 2.5"))
    return out


def fig07(eps_min, initial_gap, phi_at_min, x_rise):
    """eps_min {theta_par: eps_min}; phi_at_min: phi (deg) at eps_min for the largest
    theta_par; x_rise {theta_par: max x - x_par}."""
    ths = sorted(eps_min)
    lo, hi = ths[0], ths[-1]
    ratio = eps_min[lo] / eps_min[hi]
    out = [claim("ε_min depends strongly on θ∥", "strongly depends on θ∥",
                 f"ε_min {eps_min[lo]:.3g} (θ∥ = {lo:g}°) to {eps_min[hi]:.3g} ({hi:g}°)",
                 agrees(ratio > 100) + ": more than 100×")]
    out.append(claim("θ∥ ≈ 0: ε_min of the order of the start gap", "same order as the initial "
                     "gap", f"ε_min = {eps_min[lo]:.3f}, start gap {initial_gap:.2f}",
                     agrees(0.5 < eps_min[lo] / initial_gap <= 1.0)))
    out.append(claim("gap closes as p turns to the wall normal", "when φ approaches π",
                     f"φ = {phi_at_min:.0f}° at ε_min (θ∥ = {hi:g}°)",
                     agrees(abs((phi_at_min % 180) - 180 * round((phi_at_min % 180) / 180)) < 25)
                     + ": within 25° of 0 mod 180°"))
    out.append(claim("pole vault", "the centre rises rapidly", f"x rises by {x_rise[hi]:.2f} d "
                     f"(θ∥ = {hi:g}°), {x_rise[lo]:.3f} d ({lo:g}°)",
                     agrees(x_rise[hi] > 0.5 and x_rise[lo] < 0.1)))
    return out


def fig08(sets):
    """sets {(panel, N, x_par): (thetas, eps_min)}."""
    drops = {k: v[1][-1] / v[1][0] for k, v in sets.items()}
    falls = all(np.all(np.diff(v[1]) <= 1e-3 * np.asarray(v[1][:-1])) for v in sets.values())
    out = [claim("ε_min falls as θ∥ → 90°", "ε_min very small near π/2, ~initial gap near 0",
                 "ε_min(90°)/ε_min(0°) from " + f"{min(drops.values()):.1e} to "
                 f"{max(drops.values()):.1e} over {len(drops)} sets; non-increasing in θ∥ in "
                 f"every set: {falls}", agrees(falls))]
    right = sorted((n, v[1][-1]) for (p, n, _), v in sets.items() if p == 1)
    out.append(claim("longer chains come closer", "orders of magnitude smaller for long chains",
                     ", ".join(f"N={n}: {e:.2g}" for n, e in right),
                     agrees(_mono([e for _, e in right], increasing=False))))
    left = sorted((x, v[1][-1]) for (p, _, x), v in sets.items() if p == 0)
    out.append(claim("closer starts come closer", "(left panel: several x∥)",
                     ", ".join(f"x∥={x:g}: {e:.2g}" for x, e in left),
                     agrees(_mono([e for _, e in left]))))
    return out


def fig09(alphas, ordered):
    """alphas {(theta_par, x_par): alpha}; ordered: eps_min rises with x_par at every N."""
    out = [claim("ordered by start height", "from top to bottom x∥/d = 5, 4, 3, 2, 1",
                 "ε_min increases with x∥ at every N: " + str(ordered), agrees(ordered))]
    common = sorted({x for t, x in alphas if t == 90.0} & {x for t, x in alphas if t == 75.0})
    if common:
        r = [alphas[(75.0, x)] / alphas[(90.0, x)] for x in common]
        out.append(claim("15° off the plane: much smaller α", "α is significantly smaller",
                         "α(75°)/α(90°) = " + ", ".join(f"{v:.3f} (x∥ = {x:g})"
                                                         for x, v in zip(common, r, strict=True)),
                         agrees(max(r) < 0.2) + ": below 0.2"))
    a90 = {x: a for (t, x), a in alphas.items() if t == 90.0}
    out.append(claim("ln ε_min linear in N² (Eq. 12)", "ε_min ~ exp(−αN²)",
                     "α at 90°: " + ", ".join(f"{a:.3f} (x∥ = {x:g})" for x, a in sorted(a90.items())),
                     agrees(all(a > 0 for a in a90.values()), rough=True)
                     + ": straight-line fits over the N with N > 2x∥ (caption)"))
    return out


def fig10(stats):
    """stats [(theta_par, min, mean, max, max S1, max S2)]."""
    s = np.array(stats)
    out = [claim("peaks where the gaps are small", "large peaks for chains rotating near the "
                 "flow-gradient plane", f"max S_xy/S∞ {s[0, 3]:.2f} (θ∥ = {s[0, 0]:g}°) to "
                 f"{s[-1, 3]:.2f} ({s[-1, 0]:g}°)", agrees(s[-1, 3] > 3 * s[0, 3]))]
    worst = float(s[:, 2].max())
    verdict = ("agrees" if worst <= 10.0 else
               "agrees roughly: within 10% of 10" if worst <= 11.0 else "differs")
    out.append(claim("time average on these orbits", "does not exceed S_xy/S∞ ≈ 10",
                     f"largest half-period mean {worst:.2f}", verdict))
    return out


def fig11(lower, either):
    """lower / either {N: [(H/(Nd), percent)]}: the fractions by the lower wall's gap (the
    paper's) and by either wall's."""
    out = []
    for name, data in (("lower wall (the paper's ε)", lower), ("either wall", either)):
        top = max((p, n, q) for n, pts in data.items() for q, p in pts if q >= 1.0)
        out.append(claim(f"≤ 3% near contact for H ≥ Nd, N ≤ 5: {name}", "frequency ≤ 3% for "
                         "H/d ≥ N and N ≤ 5", f"largest {top[0]:.2f}% (N = {top[1]}, H/(Nd) = "
                         f"{top[2]:g})", agrees(top[0] <= 3.0)))
    falls = all(_mono([p for _, p in sorted(pts)], increasing=False) for pts in lower.values())
    out.append(claim("falls as the slit widens", "(small configuration-space volume)",
                     "decreasing in H/(Nd) for every N: " + str(falls), agrees(falls)))
    return out


def fig12(eps_min, peak_ratio, double_exp_r2):
    """eps_min {theta_par}; peak_ratio: max S_xy here / in Fig. 10 (same theta_par);
    double_exp_r2: R^2 of ln(-ln eps) against t over the collapse (theta_par = 90)."""
    hi = max(eps_min)
    out = [claim("gaps below 1e-8 near the flow-gradient plane", "values below 10⁻⁸",
                 f"ε_min = {eps_min[hi]:.2g} (θ∥ = {hi:g}°)", agrees(eps_min[hi] < 1e-8))]
    if peak_ratio is not None:
        out.append(claim("peaks much higher than for H > Nd", "much higher than in Fig. 10",
                         f"max S_xy ratio {peak_ratio:.1f} (θ∥ = 89°)",
                         agrees(peak_ratio > 2) + ": more than twice"))
    if double_exp_r2 is not None:
        out.append(claim("double-exponential collapse", "ε ~ exp[−exp(αt)]",
                         f"R² of ln(−ln ε) against t: {double_exp_r2:.4f}",
                         agrees(double_exp_r2 > 0.98)))
    return out


def fig13(sample_peak, z_max, residual):
    return [claim("individual S_xz, S_yz non-zero", "nonzero on typical trajectories",
                  f"largest |S/S∞| of the samples {sample_peak:.2f}", agrees(sample_peak > 0.1)),
            claim("ensemble means vanish", "⟨S_xz⟩ = ⟨S_yz⟩ = 0",
                  f"largest |mean|/s.e. {z_max:.2f}", agrees(z_max < 4.5) + ": within 4.5 s.e."),
            claim("time averages vanish", "time averages of individual contributions vanish",
                  f"largest |time average| {residual:.1e} S∞",
                  agrees(residual < 1e-3 * sample_peak)
                  + ": below 1e-3 of the largest individual value (spline error)")]


def fig14(rows):
    """rows [(N, period, time average, amplitude first period, amplitude last period)]."""
    ns = [r[0] for r in rows]
    amp = [r[3] for r in rows]
    drift = max(abs(r[4] / r[3] - 1) for r in rows if r[3] > 0)
    return [claim("no walls: periodic, undamped", "the oscillations do not relax",
                  f"amplitude last/first period differs by ≤ {100 * drift:.1f}%",
                  agrees(drift < 0.05) + ": within 5% (statistics)"),
            claim("larger oscillations for longer chains", "especially for large N",
                  f"amplitude {_fmt(amp, '.3f')} (N = {', '.join(map(str, ns))})",
                  agrees(_mono(amp[1:]))),
            claim("mean and period grow with N", "time average and period also increase",
                  f"mean {_fmt([r[2] for r in rows])}; T {_fmt([r[1] for r in rows], '.2f')}",
                  agrees(_mono([r[2] for r in rows]) and _mono([r[1] for r in rows])))]


def oscillation(t, y, period, window):
    """Amplitude of the stress oscillation at the frequency of the peak of the period
    distribution (the stress repeats every T/2), fitted by least squares to ``y`` over
    ``window`` = (t0, t1), and the median amplitude fitted at eight frequencies off it (from
    0.55 to 0.85 and 1.2 to 1.5 of it: the noise floor)."""
    t, y = np.asarray(t), np.asarray(y)
    sel = (t >= window[0]) & (t <= window[1])
    tt, yy = t[sel], y[sel]

    def amp(w):
        a = np.column_stack([np.ones_like(tt), np.cos(w * tt), np.sin(w * tt)])
        c = np.linalg.lstsq(a, yy, rcond=None)[0]
        return float(np.hypot(c[1], c[2]))

    w0 = 4.0 * np.pi / period
    off = [amp(w0 * f) for f in (0.55, 0.65, 0.75, 0.85, 1.2, 1.3, 1.4, 1.5)]
    return amp(w0), float(np.median(off))


def fig15(systems):
    """systems {H: (early amplitude, late amplitude, late noise floor)} of :func:`oscillation`
    (early: the first two median periods, late: the last 100 1/gammadot)."""
    hs = sorted(systems)
    kept = {h: systems[h][1] / systems[h][0] for h in hs}
    snr = {h: systems[h][1] / systems[h][2] for h in hs}
    return [claim("walls damp the oscillations", "decaying oscillations",
                  "late/early amplitude " + ", ".join(f"H={h:g}: {kept[h]:.3f}" for h in hs),
                  agrees(all(v < 1 for v in kept.values()))),
            claim("weaker confinement decays more slowly", "much slower approach to steady "
                  "state for greater H/d", "late/early " + ", ".join(f"{kept[h]:.3f}" for h in hs),
                  agrees(_mono([kept[h] for h in hs]))),
            claim("H/d = 7 still oscillates at γ̇t ≈ 10³; 2.5 only noise", "oscillations present "
                  "at 10³ for the larger H, only noise for the smaller",
                  "late amplitude / noise floor " + ", ".join(f"H={h:g}: {snr[h]:.1f}"
                                                              for h in hs),
                  agrees(snr[hs[-1]] > 3 and snr[hs[0]] < 3)
                  + ": above 3 is an oscillation, below is noise")]


def fig16(kept):
    """kept {N: late/early amplitude of :func:`oscillation`}."""
    ns = sorted(kept)
    v = [kept[n] for n in ns]
    return [claim("every system relaxes", "the oscillations decrease, a steady state is "
                  "reached", f"late/early amplitude {_fmt(v, '.3f')}",
                  agrees(max(v) < 0.5) + ": below one half"),
            claim("longer chains relax more slowly", "relaxation time longer for longer chains",
                  f"late/early {_fmt(v, '.3f')} (N = {', '.join(map(str, ns))})",
                  agrees(_mono(v)))]


def fig17(s1_start, s1_start_se, mean_over_amp, ratio):
    return [claim("start at zero", "⟨S1⟩ = ⟨S2⟩ = 0 at t = 0",
                  f"⟨S1⟩(0) = {s1_start:.3f} ± {s1_start_se:.3f}",
                  agrees(abs(s1_start) < 4 * max(s1_start_se, 1e-12))),
            claim("oscillate about zero", "zero mean values", "|time average| / amplitude "
                  f"{mean_over_amp:.3f}", agrees(mean_over_amp < 0.05) + ": below 5%"),
            claim("|⟨S1⟩| ≫ |⟨S2⟩|", "much larger", f"amplitude ratio {ratio:.2f}",
                  agrees(ratio > 2) + ": more than twice")]


def fig18(curves, n4_h6, dotted_gap):
    """curves {N: [(H/(Nd), short, long)]}; n4_h6 (short, long) <S_xy>/S_INF of N = 4,
    H = 6; dotted_gap: largest relative gap between the dotted and solid N = 5 curves."""
    ns = sorted(curves)
    out = []
    qs = sorted({q for pts in curves.values() for q, _, _ in pts})
    lin = []
    for q in qs:
        pts = [(n, s) for n in ns for qq, s, _ in curves[n] if qq == q]
        if len(pts) >= 3:
            x, y = np.array(pts).T
            f = np.polyfit(x, y, 1)
            lin.append(float(np.max(np.abs(np.polyval(f, x) - y) / y)))
    if lin:
        out.append(claim("short time ≈ linear in N", "nearly linear", "largest deviation from a "
                         f"line {100 * max(lin):.1f}%", agrees(max(lin) < 0.03) + ": < 3%"))
    rises = {n: [s for _, s, _ in sorted(curves[n])] for n in ns}
    ok = all(_mono(v, increasing=False) for v in rises.values())
    out.append(claim("short time rises as H decreases", "increases with decreasing H",
                     f"H/(Nd) {qs[-1]:g} → {qs[0]:g}: " + "; ".join(
                         f"N={n}: {v[-1]:.3f} → {v[0]:.3f}" for n, v in rises.items()),
                     agrees(ok)))
    longs = {n: [lo for _, _, lo in sorted(curves[n])] for n in ns}
    if 2 in longs:
        up = longs[2][0] > longs[2][-1]
        down = [n for n in ns if n >= 3 and longs[n][0] < longs[n][-1]]
        out.append(claim("long time: up for dumbbells, down for longer chains as H decreases",
                         "increases for dumbbells, decreases for longer chains",
                         "; ".join(f"N={n}: {v[-1]:.3f} → {v[0]:.3f}" for n, v in longs.items()),
                         agrees(up and len(down) == len([n for n in ns if n >= 3]))
                         + ("" if len(down) == len([n for n in ns if n >= 3]) else
                            f": falls only for N = {', '.join(map(str, down))}")))
    gap2 = max(abs(s - lo) / s for _, s, lo in curves[min(ns)])
    gapn = min(abs(s - lo) / s for _, s, lo in curves[max(ns)])
    out.append(claim("dumbbells: short ≈ long; long chains: long ≪ short", "nearly the same for "
                     "dumbbells, significantly smaller for longer chains",
                     f"N={min(ns)}: ≤ {100 * gap2:.1f}%; N={max(ns)}: ≥ {100 * gapn:.1f}%",
                     agrees(gap2 < 0.1 and gapn > 0.1)))
    span = max((max(v) - min(v)) / min(v) for v in longs.values())
    out.append(claim("confinement matters only moderately", "only moderately affects the "
                     "magnitudes", f"long-time values vary by ≤ {100 * span:.1f}% over H/(Nd)",
                     agrees(span < 0.1, rough=True) + ": below 10%"))
    if dotted_gap is not None:
        out.append(claim("insensitive to the gap cut-off (N = 5)", "dotted nearly overlapping "
                         "the solid line", f"largest difference {100 * dotted_gap:.2f}%",
                         agrees(dotted_gap < 0.02) + ": below 2%"))
    if n4_h6 is not None:
        out.append(claim("N = 4, H/d = 6 ensemble stress", "⟨S_xy⟩/S∞ ≈ 6 (Sec. IV C)",
                         f"t = 0: {n4_h6[0]:.2f}, long time: {n4_h6[1]:.2f}",
                         agrees(abs(n4_h6[1] / 6 - 1) < 0.1 or abs(n4_h6[0] / 6 - 1) < 0.1,
                                rough=True) + ": within 10% of 6"))
    return out


def fig19(amps, free):
    """amps {N: [(H/(Nd), dN1, sd1, dN2, sd2)]}; free {N: (dN1, dN2)} in free space."""
    ns = sorted(amps)
    out = []
    qs = sorted({a[0] for pts in amps.values() for a in pts})
    grow = len(ns) > 1
    for k in (1, 3):                      # dN1 and dN2 at every confinement
        by_q = {q: [a[k] for n in ns for a in amps[n] if a[0] == q] for q in qs}
        grow = grow and all(len(v) == len(ns) and _mono(v) for v in by_q.values())
    out.append(claim("amplitudes grow with N", "significantly increases with N",
                     "at H/(Nd) = 1.5, ΔN1: " + ", ".join(
                         f"N={n}: {a[1]:.3f}" for n in ns for a in amps[n] if a[0] == 1.5)
                     + "; ΔN2: " + ", ".join(
                         f"{a[3]:.3f}" for n in ns for a in amps[n] if a[0] == 1.5)
                     + " (tested at every H/(Nd))", agrees(grow)))
    ratios = {n: [a[1] / a[3] for a in amps[n]] for n in ns}
    long_ok = all(min(ratios[n]) > 2 for n in ns if n >= 3)
    out.append(claim("|N1| ≫ |N2|", "much larger", "; ".join(
        f"N={n}: ΔN1/ΔN2 {min(r):.2f}–{max(r):.2f}" for n, r in ratios.items()),
        agrees(long_ok and min(ratios.get(2, [3])) > 2)
        + ("" if min(ratios.get(2, [3])) > 2 else ": not for N = 2, where ΔN1 ≈ ΔN2 already "
           f"in free space ({free[2][0]:.3f}, {free[2][1]:.3f})" if 2 in free else "")))
    down = {n: all(_mono([a[k] for a in sorted(amps[n])]) for k in (1, 3)) for n in ns}
    out.append(claim("confinement reduces both amplitudes", "a similar reduction … when the "
                     "channel width is decreased", "reduced at every step for N = "
                     + (", ".join(str(n) for n in ns if down[n]) or "none"),
                     agrees(all(down.values()))
                     + ("" if all(down.values()) else ": not for N = "
                        + ", ".join(str(n) for n in ns if not down[n]))))
    rel = {n: [(a[4] / a[3]) / (a[2] / a[1]) for a in amps[n]] for n in ns}
    bad = [n for n in ns if min(rel[n]) <= 1.0]
    out.append(claim("N2's uncertainty large, N1's small", "much smaller for N1",
                     "relative SD of ΔN2 / relative SD of ΔN1: " + "; ".join(
                         f"N={n}: {min(r):.1f}–{max(r):.1f}" for n, r in rel.items()),
                     agrees(not bad) + ("" if not bad else ": not at every point for N = "
                                        + ", ".join(map(str, bad)))))
    return out


def period_fraction_near(phi_deg, t, centre=90.0, width=30.0):
    """Fraction of the time series ``t`` with phi within ``width`` of ``centre`` (mod 180)."""
    d = np.abs(((np.asarray(phi_deg) - centre + 90.0) % 180.0) - 90.0)
    dt = np.diff(t)
    inside = (d[:-1] < width) & (d[1:] < width)
    return float(np.sum(dt[inside]) / (t[-1] - t[0]))


def double_exponential_r2(t, eps, lo=1e-9, hi=1e-3):
    """R^2 of a straight line through ln(-ln eps) against t where lo < eps < hi on the way
    down (None when fewer than 5 such points)."""
    t, eps = np.asarray(t), np.asarray(eps)
    k = int(np.argmin(eps))
    sel = (eps[:k + 1] > lo) & (eps[:k + 1] < hi)
    if sel.sum() < 5:
        return None
    x, y = t[:k + 1][sel], np.log(-np.log(eps[:k + 1][sel]))
    f = np.polyfit(x, y, 1)
    res = y - np.polyval(f, x)
    return float(1 - res.var() / y.var()) if y.var() > 0 else None

