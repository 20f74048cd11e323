"""The paper's Sec. V figures (6, 11, 13–19) from compiled start-up ensembles.

:class:`Ensembles` computes each system's :func:`chainslit.startup` once (tables from the
lookup order or built coarse when cheap, :class:`chainslit.figures.orbit_figs.SceneSources`);
``figNN(ens, out, tiny)`` draws one figure and writes its file set.  Stresslets over S_INF,
the confinement normalisation of paper Eqs. 20–22, times in 1/γ̇.
"""
import math

import numpy as np
from tqdm import tqdm

from chainslit.figures import claims
from chainslit.figures import style as st


def confinement_summary(result):
    """:func:`chainslit.dynamics.ensembles.confinement_summary`, imported on first use: its
    compiled kernels load on import, and ``chainslit --help`` imports this module (through
    the figure registry) for the figure names."""
    from chainslit.dynamics.ensembles import confinement_summary as summary

    return summary(result)


RATIOS = (1.2, 1.5, 2.0, 3.0, 4.0)
"""H/(N d) of the shipped tables."""
RATIOS_11 = (1.1, *RATIOS)
"""H/(N d) of Fig. 11: also 1.1 (chains longer than the gap; shipped tables too)."""
SYSTEMS_16 = ((2, 3.0), (3, 4.5), (4, 6.0), (5, 7.0))
"""(N, H/d) of Figs. 16 and 6 (right): "a similar degree of confinement", H/(Nd) = 1.5 for
N = 2-4 and the paper's N = 5 chains in H = 7d (1.4), all with shipped converged tables."""
SAMPLE_GREYS = st.SAMPLE_GREYS
BATCHES = 16
"""Independent sub-ensembles (own seeds) behind the measured spread of Fig. 19."""


class Ensembles:
    """Start-up ensembles per (n, h, eps_cut), computed on first use (h = inf: free space)."""

    def __init__(self, srcs, trajectories=10000, threads=None, t_max=1000.0, seed=0):
        self.srcs, self.trajectories, self.threads = srcs, int(trajectories), threads
        self.t_max, self.seed = float(t_max), int(seed)
        self._cache = {}

    def get(self, n, h, eps_cut=1e-5, t_max=None):
        """The Startup of (n, h) or None when no table is available."""
        from chainslit.dynamics.ensembles import startup
        from chainslit.dynamics.orbit_replay import FreeChain

        key = (n, float(h), eps_cut, t_max)
        src = None if math.isinf(h) else self.srcs.get(n, h)   # marks the table as used
        if key not in self._cache:
            src = FreeChain(n) if math.isinf(h) else src
            self._cache[key] = None if src is None else startup(
                src, self.trajectories, t_max or self.t_max, self.seed, eps_cut=eps_cut,
                threads=self.threads)
        return self._cache[key]

    def sources(self):
        return st_sources(self)


def st_sources(ens):
    from chainslit.figures.orbit_figs import source_lines

    return [*source_lines(ens.srcs), f"{ens.trajectories} trajectories per ensemble (seed "
                                     f"{ens.seed}), compiled startup, rtol 1e-7"]


def _band(ax, t, mean, se, colour, label=None, ls="-"):
    ax.fill_between(t, mean - se, mean + se, color=colour, alpha=0.25, lw=0)
    ax.plot(t, mean, ls, color=colour, label=label)


def _series_rows(tag, r):
    return [(tag, *v) for v in zip(r.t, r.Sxy, r.Sxy_se, r.S1, r.S1_se, r.S2, r.S2_se,
                                   r.Sxz, r.Sxz_se, r.Syz, r.Syz_se, strict=True)]


SERIES = ("system", "t", "Sxy", "Sxy_se", "S1", "S1_se", "S2", "S2_se", "Sxz", "Sxz_se",
          "Syz", "Syz_se")


def _density(values, edges):
    """Probability density of ``values`` on the bins ``edges`` (per unit of the binned
    variable; normalised over all ``values``, also those outside the bins)."""
    counts, _ = np.histogram(values, bins=edges)
    return counts / (max(values.size, 1) * np.diff(edges))


def _common_bins(samples, width, lead=3):
    """Bins of ``width`` shared by every sample of a panel, starting ``lead`` bins below the
    smallest value (so the onset shows as a rise from zero, not as a step at the first bin)
    and ending at the largest 99.5th percentile."""
    lo = min(float(v.min()) for v in samples) - lead * width
    hi = max(float(np.quantile(v, 0.995)) for v in samples) + width
    return lo + width * np.arange(math.ceil((hi - lo) / width) + 1)


def fig06(ens, out, tiny=False):
    """Fig. 6: period distributions as probability densities on common bins per panel (left:
    dumbbells against log10(T - T_inf) for several H; right: N = 2..5 at H/(N d) = 1.4-1.5,
    the Fig. 16 systems)."""
    from chainslit.chain.freechains import bretherton_constant, jeffery_from_b

    left = ((2, 4.0),) if tiny else ((2, 2.5), (2, 4.0), (2, 7.0))
    right = ((2, 3.0),) if tiny else SYSTEMS_16
    fig, ax = st.subplots(1, 2, "double", 2.6)
    rows, paper = [], []
    t_inf = jeffery_from_b(bretherton_constant(2, "free"))[1]
    right_data, first_bin = {}, {}
    got = [(n, h, r) for n, h in left for r in [ens.get(n, h)] if r is not None and r.periods.size]
    left_data = {h: r.periods for _, h, r in got}
    logs = [np.log10(np.maximum(r.periods - t_inf, 1e-6)) for _, _, r in got]
    if got:
        edges = _common_bins(logs, 0.25 if tiny else 0.02)
        mid = 0.5 * (edges[1:] + edges[:-1])
        for (n, h, r), d in zip(got, logs, strict=True):
            dens = _density(d, edges)
            ax[0].plot(mid, dens, drawstyle="steps-mid", color=st.confinement_colour(h / n),
                       label=f"$H/d = {h:g}$")
            rows += [("left", n, h, m, v) for m, v in zip(mid, dens, strict=True)]
            q10, q50, q90 = np.quantile(r.periods - t_inf, (0.1, 0.5, 0.9))
            paper.append(f"N=2, H={h:g}: T − T∞ from {np.min(r.periods) - t_inf:.3g} (shortest) "
                         f"with median {q50:.3g}; 10–90% range {q10:.3g}–{q90:.3g}: "
                         f"{q90 - q10:.2f} γ̇⁻¹ wide in T, {np.log10(q90 / q10):.2f} decades "
                         "in T − T∞")
        ax[0].set_xlim(edges[0], edges[-1])
    got = [(n, h, r) for n, h in right for r in [ens.get(n, h)] if r is not None and r.periods.size]
    if got:
        edges = _common_bins([r.periods for _, _, r in got], 1.0 if tiny else 0.1)
        mid = 0.5 * (edges[1:] + edges[:-1])
        for n, h, r in got:
            dens = _density(r.periods, edges)
            ax[1].plot(mid, dens, drawstyle="steps-mid", color=st.colour(n),
                       label=f"N = {n}, $H/d = {h:g}$")
            rows += [("right", n, h, m, v) for m, v in zip(mid, dens, strict=True)]
            width = edges[1] - edges[0]
            orbit = ens.srcs.orbit(n, h, 0.5 * h, 90.0)
            t_mid = orbit.period if orbit is not None else math.nan
            right_data[(n, h)] = (r.periods, mid[np.argmax(dens)], t_mid, width)
            first_bin[(n, h)] = float(dens[np.nonzero(dens)[0][0]] / dens.max())
            rise = mid[np.argmax(dens)] - r.periods.min()
            q10, q90 = np.quantile(r.periods, (0.1, 0.9))
            paper.append(f"N={n}, H={h:g}: T from {r.periods.min():.2f}, mode "
                         f"{mid[np.argmax(dens)]:.2f} ({rise:.2f}, "
                         f"{rise / (edges[1] - edges[0]):.0f} bins above the shortest period), "
                         f"10–90% range {q10:.2f}–{q90:.2f} "
                         f"({q90 - q10:.2f}), 99th percentile {np.quantile(r.periods, 0.99):.1f}")
        ax[1].set_xlim(edges[0], edges[-1])
    ax[0].set_xlabel(r"$\log_{10}[\dot\gamma (T - T^\infty)]$")
    ax[0].set_ylabel(r"probability density per decade")
    ax[1].set_xlabel(st.LABELS["T"])
    ax[1].set_ylabel(r"$p(T)$, density per unit $\dot\gamma T$")
    for a in ax:
        a.legend(loc="upper right")
        a.set_ylim(bottom=0)
    paper.append(f"T∞ = {t_inf:.4f} (free dumbbell). Paper: a sharp peak just above the "
                 "shortest period, not discontinuous, with a long tail; narrower and closer "
                 "to T∞ in the wider slit; longer chains have longer periods with similar "
                 "widths. The paper normalises by the peak value; here the densities are "
                 "normalised to one (the peak heights compare the sharpness). 'Narrower in "
                 "the wider slit' holds for the width in T (γ̇⁻¹, above); on the left panel's "
                 "logarithmic axis the wider slit's distribution spans more decades because "
                 "its T − T∞ is smaller.")
    text = st.caption(6, "period distributions", "Probability densities of the orbit periods "
                      "of chains with the equilibrium initial distribution ρ_eq, on bins "
                      "common to each panel that start below the shortest period: dumbbells "
                      "at several H per decade of T − T∞ (left), chains of several N at "
                      "H/(Nd) ≈ 1.5 (the Fig. 16 systems) per unit γ̇T (right). Axes end at "
                      "the largest 99.5th percentile.",
                      [("systems", ", ".join(f"N={n} H={h:g}" for n, h in left + right)),
                       ("bins", "0.02 decades (left), 0.1 γ̇⁻¹ (right), common per panel")],
                      ens.sources(), paper, claims=claims.fig06(left_data, right_data, t_inf,
                                                                first_bin)
                      if left_data and right_data else ())
    return st.save(fig, out, "fig06_period_distributions",
                   ("panel", "N", "H", "bin_centre", "density"), rows, text)


def _confinement(ens, tiny, ratios=RATIOS):
    ns = (2,) if tiny else (2, 3, 4, 5)
    ratios = ratios[:2] if tiny else ratios
    out = []
    for n in ns:
        for q in ratios:
            r = ens.get(n, round(q * n, 6))
            if r is not None:
                out.append((n, q, r))
    return out


def _by_n(data):
    """(n, [(q, result), ...]) per chain length of a :func:`_confinement` list, N ascending."""
    return [(n, [(q, r) for m, q, r in data if m == n]) for n in sorted({d[0] for d in data})]


def fig11(ens, out, tiny=False):
    """Fig. 11: percentage of trajectories with eps_min < 1e-3 against H/(N d)."""
    fig, ax = st.subplots(1, 1, "single", 2.9)
    rows, paper, either, lower = [], [], {}, {}
    data = _confinement(ens, tiny, RATIOS if tiny else RATIOS_11)   # tiny: no table builds
    for n in sorted({d[0] for d in data}):
        pts = [(q, 100 * r.near_contact_fraction(1e-3), r.eps_min.size) for m, q, r in data
               if m == n]
        q, f, k = (np.array(v) for v in zip(*pts, strict=True))
        err = 100 * np.sqrt(np.maximum(f / 100 * (1 - f / 100), 1e-12) / k)
        ax.errorbar(q, f, err, fmt="o-", ms=3, capsize=2, color=st.colour(n), label=f"N = {n}")
        # the paper's gap is the lower wall's (Sec. IV B): by the midplane symmetry S4 half of
        # the trajectories that come near a wall come near the lower one (no orbit comes
        # within 1e-3 d of both: scripts/near_contact_definition.py, 0 of 4000 per system)
        ax.errorbar(q, f / 2, err / 2, fmt="o--", ms=3, capsize=2, color=st.colour(n),
                    mfc="white", lw=0.8)
        rows += list(zip([n] * len(q), q, f, err, f / 2, err / 2, strict=True))
        either[n] = list(zip(q, f, strict=True))
        lower[n] = list(zip(q, f / 2, strict=True))
        paper.append(f"N={n}: " + ", ".join(f"{a:g}: {b:.2f}% (lower wall only {b / 2:.2f}%)"
                                            for a, b in zip(q, f, strict=True)))
    ax.set_xlabel(st.LABELS["confinement"])
    ax.set_ylabel(r"trajectories with $\epsilon_{\min} < 10^{-3}$ (%)")
    ax.plot([], [], "o-", ms=3, color="0.35", label="gap to either wall")
    ax.plot([], [], "o--", ms=3, color="0.35", mfc="white", lw=0.8,
            label="gap to the lower wall\n(the paper's $\\epsilon$)")
    ax.legend(ncol=2, loc="upper right", fontsize=7)
    ax.set_ylim(0, None)
    paper.append("Paper: a few percent at strong confinement, falling with H/(Nd), larger for "
                 "longer chains, at most 3 % for H/d >= N and N <= 5. The paper's gap eps is "
                 "the lower wall's (Sec. IV B); counting either wall (filled) doubles the "
                 "count, since by the midplane symmetry half of the near approaches are to "
                 "the upper wall: the lower-wall fractions (open, dashed) are below the 3 % "
                 "bound everywhere, the either-wall ones are not (python "
                 "scripts/near_contact_definition.py counts both directly from replayed "
                 "orbits and finds no orbit within 1e-3 d of both walls). H/(Nd) = 1.1 uses "
                 "the shipped tables of those slits (see Sources). Error bars: binomial "
                 "standard error.")
    text = st.caption(11, "near-contact fraction", "Percentage of closed trajectories whose "
                      "smallest gap falls below 1e-3 d, against the confinement H/(Nd), one "
                      "colour per N: filled, the gap to either wall; open and dashed, the gap "
                      "to the lower wall, the paper's definition.",
                      [("H/(Nd)", ", ".join(f"{q:g}" for q in (RATIOS[:2] if tiny
                                                                else RATIOS_11))),
                       ("N", "2, 3, 4, 5" if not tiny else "2")], ens.sources(), paper,
                      claims=claims.fig11(lower, either) if lower else ())
    return st.save(fig, out, "fig11_near_contact_fraction",
                   ("N", "H_over_Nd", "percent_eps_min_lt_1e-3", "binomial_se",
                    "percent_lower_wall", "binomial_se_lower_wall"), rows, text)


def fig13(ens, out, tiny=False):
    """Fig. 13: S_xz, S_yz of three trajectories (broken) and the ensemble means (solid)."""
    n, h = (2, 4.0) if tiny else (5, 7.0)
    r = ens.get(n, h)
    fig, ax = st.subplots(1, 2, "double", 2.6, sharex=True)
    rows, paper = _series_rows(f"N={n} H={h:g}", r) if r is not None else [], []
    if r is not None:
        sel = r.t <= 100.0
        zmax = peak = 0.0
        for k, (name, col) in enumerate((("Sxz", 3), ("Syz", 4))):
            for j, (lab, s) in enumerate(r.samples.items()):
                ax[k].plot(r.t[sel], s[sel, col], "--", lw=0.9, color=SAMPLE_GREYS[j % 3],
                           label=lab)
            _band(ax[k], r.t[sel], getattr(r, name)[sel], getattr(r, name + "_se")[sel],
                  "black", "ensemble mean")
            ax[k].set_ylabel(rf"$S_{{{name[1:]}}} / S_\infty$")
            ax[k].set_xlabel(st.LABELS["t"])
            z = np.abs(getattr(r, name)) / np.maximum(getattr(r, name + "_se"), 1e-300)
            zmax = max(zmax, float(z.max()))
            peak = max([peak] + [float(np.abs(v[:, col]).max()) for v in r.samples.values()])
            paper.append(f"<{name}>/S_INF: |mean| ≤ {np.abs(getattr(r, name)).max():.3g}, "
                         f"largest |mean|/s.e. {z.max():.2f} over {len(r.t)} times (zero "
                         "within statistics)")
        st.legend_below(fig, ax[0], ncol=4)
        paper.append(f"single-trajectory time averages of S1, S2, S_xz, S_yz vanish to "
                     f"{r.time_average_residual:.1e} (symmetry S3; spline error only)")
    paper.append("Paper: individual S_xz, S_yz are non-zero; their ensemble averages and each "
                 "trajectory's time average vanish by symmetry.")
    text = st.caption(13, "off-diagonal stresslets", "S_xz and S_yz (over S_INF) of three "
                      "individual trajectories (broken) and their ensemble means ± one standard "
                      "error (solid, band), first 100 γ̇⁻¹.",
                      [("N", n), ("H/d", h)], ens.sources(), paper,
                      claims=claims.fig13(peak, zmax, r.time_average_residual)
                      if r is not None else ())
    return st.save(fig, out, "fig13_off_diagonal_stresslets", SERIES, rows, text)


def fig14(ens, out, tiny=False):
    """Fig. 14: <S_xy>/S_INF after onset in free space, N = 1..5 (exactly periodic)."""
    ns = (1, 2) if tiny else (1, 2, 3, 4, 5)
    fig, ax = st.subplots(1, 1, "double", 2.4)
    rows, paper, checks = [], [], []
    for n in ns:
        r = ens.get(n, math.inf, t_max=150.0)
        _band(ax, r.t, r.Sxy, r.Sxy_se, st.colour(n), f"N = {n}")
        rows += _series_rows(f"N={n} free", r)
        half = 0.5 * r.periods[0]
        first = np.ptp(r.Sxy[r.t <= half])
        last = np.ptp(r.Sxy[r.t >= r.t[-1] - half])
        checks.append((n, r.periods[0], r.sxy_long[0], first, last))
        paper.append(f"N={n}: T = {r.periods[0]:.3f}, time average {r.sxy_long[0]:.3f}, t = 0 "
                     f"{r.sxy_t0[0]:.3f}")
    ax.set_xlabel(st.LABELS["t"])
    ax.set_ylabel(st.LABELS["sxy"])
    st.legend_outside(ax)
    paper.append("Paper: undamped oscillations with period T/2 (the Jeffery half period), "
                 "'dimpled', larger in amplitude, mean and period for longer chains.")
    text = st.caption(14, "start-up in free space", "⟨S_xy⟩/S_INF after the onset of shear "
                      "in an unbounded suspension (no walls), one curve per N; bands: one "
                      "standard error.", [("N", ", ".join(map(str, ns))), ("γ̇t", "0–150")],
                      ens.sources(), paper, claims=claims.fig14(checks))
    return st.save(fig, out, "fig14_startup_free_space", SERIES, rows, text)


def _zoom(ins, r, colour, window, samples=False):
    """A companion panel ``ins``: <S_xy> over ``window`` (and the single-trajectory samples)."""
    sel = (r.t >= window[0]) & (r.t <= window[1])
    if samples:
        for j, s in enumerate(r.samples.values()):
            ins.plot(r.t[sel], s[sel, 0], "--", lw=0.7, color=SAMPLE_GREYS[j % 3])
    ins.plot(r.t[sel], r.Sxy[sel], color=colour, lw=1)
    ins.set_xlabel(st.LABELS["t"])
    return ins


def _swing(r, late=100.0):
    """(amplitude of the <S_xy> oscillation over the first two median periods, over the last
    ``late`` 1/gammadot, the noise floor of that last window): :func:`claims.oscillation`."""
    period = float(np.median(r.periods)) if r.periods.size else r.t[-1]
    early = claims.oscillation(r.t, r.Sxy, period, (0.0, 2.0 * period))[0]
    last, floor = claims.oscillation(r.t, r.Sxy, period, (r.t[-1] - late, r.t[-1]))
    return early, last, floor


def fig15(ens, out, tiny=False):
    """Fig. 15: dumbbells in H = 2.5 and H = 7, insets at the onset and at long times."""
    systems = ((2, 4.0),) if tiny else ((2, 2.5), (2, 7.0))
    mosaic = [[f"M{k}", f"M{k}"] for k in range(len(systems))]
    mosaic = [[name for row in mosaic for name in row],
              [name for k in range(len(systems)) for name in (f"o{k}", f"l{k}")]]
    fig, ax = st.mosaic(mosaic, "double" if len(systems) > 1 else "single", 4.0,
                        height_ratios=[2, 1])
    rows, paper, swings = [], [], {}
    for k, (n, h) in enumerate(systems):
        r = ens.get(n, h)
        a = ax[f"M{k}"]
        _band(a, r.t, r.Sxy, r.Sxy_se, st.colour(n))
        a.set_title(f"N = {n}, $H/d = {h:g}$", loc="left")
        a.set_xlabel(st.LABELS["t"])
        a.set_ylabel(st.LABELS["sxy"])
        _zoom(ax[f"o{k}"], r, st.colour(n), (0, 30)).set_title("onset", loc="left")
        _zoom(ax[f"l{k}"], r, st.colour(n), (r.t[-1] - 100, r.t[-1])).set_title("late",
                                                                                loc="left")
        ax[f"o{k}"].set_ylabel(st.LABELS["sxy"])
        ax[f"l{k}"].set_ylabel(st.LABELS["sxy"])
        late = r.t > r.t[-1] - 100
        swings[h] = _swing(r)
        rows += _series_rows(f"N={n} H={h:g}", r)
        paper.append(f"H={h:g}: <S_xy>(0) = {r.sxy_t0[0]:.3f} ± {r.sxy_t0[1]:.3f}, long-time "
                     f"{r.sxy_long[0]:.3f} ± {r.sxy_long[1]:.3f}; peak-to-peak over the last 100 "
                     f"γ̇⁻¹ {np.ptp(r.Sxy[late]):.3f} (s.e. {r.Sxy_se[late].mean():.3f})")
    paper.append("Paper: the oscillations decay by dephasing, much more slowly in the wider "
                 "slit (still visible at γ̇t ≈ 10³ for H = 7, only noise for H = 2.5).")
    text = st.caption(15, "start-up of dumbbell suspensions", "⟨S_xy⟩/S_INF after the onset "
                      "of shear (band: one standard error); below (the paper's insets): the "
                      "onset (γ̇t < 30) and the last 100 γ̇⁻¹.", [("systems", ", ".join(f"N={n} H={h:g}"
                                                                   for n, h in systems))],
                      ens.sources(), paper, claims=claims.fig15(swings) if len(swings) > 1
                      else ())
    return st.save(fig, out, "fig15_startup_dumbbells", SERIES, rows, text)


def fig16(ens, out, tiny=False):
    """Fig. 16: chains N = 2..5 at H/(N d) = 1.4 (N = 5: H = 7); inset N = 5 onset + samples."""
    systems = ((2, 4.0),) if tiny else SYSTEMS_16
    fig, axd = st.mosaic([["M", "M", "I"]], "double", 2.7)
    ax = axd["M"]
    rows, paper, last, kept = [], [], None, {}
    for n, h in systems:
        r = ens.get(n, h)
        if r is None:
            continue
        _band(ax, r.t, r.Sxy, r.Sxy_se, st.colour(n), f"N = {n}, $H/d = {h:g}$")
        rows += _series_rows(f"N={n} H={h:g}", r)
        paper.append(f"N={n}, H={h:g}: <S_xy>(0) = {r.sxy_t0[0]:.3f}, long-time "
                     f"{r.sxy_long[0]:.3f} ± {r.sxy_long[1]:.3f}, median T "
                     f"{np.median(r.periods):.2f}")
        last = (n, r)
        early, late, _ = _swing(r)
        kept[n] = late / early
    if last is not None:
        _zoom(axd["I"], last[1], st.colour(last[0]), (0, 40), samples=True).set_title(
            f"onset, N = {last[0]}: mean, 3 trajectories", loc="left")
        axd["I"].set_ylabel(st.LABELS["sxy"])
    ax.set_xlabel(st.LABELS["t"])
    ax.set_ylabel(st.LABELS["sxy"])
    st.legend_below(fig, ax, ncol=4)
    paper.append("Paper: at similar confinement, longer chains start higher and oscillate with "
                 "longer periods; the decay is slower for longer chains.")
    text = st.caption(16, "start-up of chains at similar confinement", "⟨S_xy⟩/S_INF for "
                      "N = 2 … 5 at a similar confinement, H/(Nd) = 1.5 for N = 2–4 and the "
                      "paper's N = 5 chains in H = 7d (1.4); right "
                      "(the paper's inset): "
                      "the onset for the longest chain with three individual trajectories "
                      "(broken).", [("systems", ", ".join(f"N={n} H={h:g}" for n, h in systems)),
                                    ("H/(Nd)", "1.5, 1.5, 1.5, 1.4: every system has a shipped "
                                               "converged table (one model in the panel)")],
                      ens.sources(), paper, claims=claims.fig16(kept) if len(kept) > 1 else ())
    return st.save(fig, out, "fig16_startup_chains", SERIES, rows, text)


def fig17(ens, out, tiny=False):
    """Fig. 17: <S1>, <S2> for N = 5, H = 7, insets: onset with three trajectories."""
    n, h = (2, 4.0) if tiny else (5, 7.0)
    r = ens.get(n, h)
    fig, axd = st.mosaic([["S1", "S2"], ["i1", "i2"]], "double", 4.0, height_ratios=[2, 1])
    paper = []
    for k, (name, col, lab) in enumerate((("S1", 1, "s1"), ("S2", 2, "s2"))):
        a = axd[name]
        _band(a, r.t, getattr(r, name), getattr(r, name + "_se"), st.colour(n))
        a.set_ylabel(st.LABELS[lab])
        a.set_xlabel(st.LABELS["t"])
        ins = axd[f"i{k + 1}"]
        ins.set_title("onset: mean and 3 trajectories (broken)", loc="left")
        ins.set_xlabel(st.LABELS["t"])
        ins.set_ylabel(st.LABELS[lab].replace(r"\langle ", "").replace(r"\rangle", ""))
        sel = r.t <= 40
        for j, s in enumerate(r.samples.values()):
            ins.plot(r.t[sel], s[sel, col], "--", lw=0.7, color=SAMPLE_GREYS[j % 3])
        ins.plot(r.t[sel], getattr(r, name)[sel], color=st.colour(n), lw=1)
    paper.append(f"N1 and N2 amplitudes (max − min over the first two median periods): "
                 f"{r.s1_amplitude:.3f}, {r.s2_amplitude:.3f}; both start at zero "
                 f"(<S1>(0) = {r.S1[0]:.3f} ± {r.S1_se[0]:.3f}) and decay to zero")
    paper.append("Paper: the normal stress differences oscillate about zero and decay like the "
                 "shear stress; the first is much larger than the second.")
    text = st.caption(17, "normal stress differences after the onset", "⟨S1⟩/S_INF (left) and "
                      "⟨S2⟩/S_INF (right) with one-standard-error bands; below (the paper's "
                      "insets): the onset with "
                      "three individual trajectories (broken).", [("N", n), ("H/d", h)],
                      ens.sources(), paper, claims=claims.fig17(
                          r.S1[0], r.S1_se[0],
                          abs(np.trapezoid(r.S1, r.t) / (r.t[-1] - r.t[0])) / r.s1_amplitude,
                          r.s1_amplitude / r.s2_amplitude))
    return st.save(fig, out, "fig17_startup_normal_stress", SERIES, _series_rows(
        f"N={n} H={h:g}", r), text)


def warm(ens, tiny=False):
    """Compute every ensemble the figures need, with one progress bar."""
    keys = [(n, round(q * n, 6)) for n in ((2,) if tiny else (2, 3, 4, 5))
            for q in (RATIOS[:2] if tiny else RATIOS)]
    for n, h in tqdm(keys, desc="ensembles", unit="system", leave=False):
        ens.get(n, h)
