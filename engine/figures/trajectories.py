"""Paper Figs. 7, 10 and 12: single trajectories over half a period, and their stresslets.

Fig. 7: N = 4 near the wall of H = 6 (x, y', z, θ, φ, ε); Fig. 10: the stresslet of the same
orbits with insets (min / mean / max of S_xy and the peaks of S1, S2 against θ∥); Fig. 12:
N = 4 in the midplane of H = 3.  Quantities constant to round-off are drawn as such and said
so, never amplified.  Units: lengths d, time 1/γ̇, S over S_INF.
"""
import numpy as np

from chainslit.chain.geometry import S_INF
from chainslit.figures import claims
from chainslit.figures import style as st
from chainslit.figures.orbit_figs import source_lines

THETAS = (5.0, 30.0, 60.0, 80.0, 85.0, 89.0, 90.0)
"""Initial angles θ∥ (deg): 5° is the near-vorticity start the paper discusses."""
FLAT = 1e-6
"""A panel varying by less than this (d or deg) shows round-off only: drawn flat, said so."""


def _half(o):
    """Arrays of an orbit over its first half period (to its second p_x = 0 crossing)."""
    half = o.crossings[1] if len(o.crossings) >= 2 else o.t[-1]
    drift = (o.r[-1, 1] - o.r[0, 1]) / (o.t[-1] - o.t[0])
    sel = o.t <= half + 1e-12
    t = o.t[sel]
    s = o.S[sel] / S_INF
    return {"t": t, "x": o.r[sel, 0], "y'": o.r[sel, 1] - o.r[0, 1] - drift * t,
            "z": o.r[sel, 2] - o.r[0, 2], "theta": np.degrees(o.theta[sel]),
            "phi": np.degrees(o.phi[sel]), "eps": o.gap[sel], "sxy": s[:, 0, 1],
            "s1": s[:, 1, 1] - s[:, 0, 0], "s2": s[:, 0, 0] - s[:, 2, 2]}


def _panel(ax, t, v, colour, label, name):
    """Plot v(t); a curve varying by less than FLAT is drawn flat. Returns True if it was."""
    if np.ptp(v) < FLAT and name in ("x", "y'", "z", "theta"):
        ax.plot(t, np.full_like(v, v[0]), color=colour, label=label)
        return True
    ax.plot(t, v, color=colour, label=label)
    return False


def _flat_titles(ax, names, flat):
    """Name the curves drawn flat above their panels (never over the data)."""
    for a, name in zip(ax.ravel(), names, strict=True):
        if flat.get(name):
            a.set_title(rf"flat to {FLAT:g} (round-off): $\theta_\parallel$ = "
                        + ", ".join(f"{t:g}°" for t in flat[name]), loc="right", fontsize=7,
                        color="0.35")


YLAB = {"x": "$x/d$", "y'": "$y'/d$", "z": "$z/d$", "theta": st.LABELS["theta"],
        "phi": st.LABELS["phi"], "eps": st.LABELS["eps"], "sxy": r"$S_{xy}/S_\infty$",
        "s1": r"$S_1/S_\infty$", "s2": r"$S_2/S_\infty$"}


def _trajectory_figure(srcs, out, number, stem, title, n, h, x, names, thetas, paper_text,
                       check=None):
    """One trajectory figure; ``check(runs)`` turns {theta_par: (orbit, half-period arrays)}
    into the caption's claims."""
    fig, ax = st.subplots(2, 3, "double", 4.4, sharex=True)
    rows, paper, flat, runs = [], [], {}, {}
    for th in thetas:
        o = srcs.orbit(n, h, x, th)
        if o is None:
            continue
        d = _half(o)
        runs[th] = (o, d)
        for a, name in zip(ax.ravel(), names, strict=True):
            if _panel(a, d["t"], d[name], st.theta_colour(th), f"{th:g}°", name):
                flat.setdefault(name, []).append(th)
        rows += [(th, *vals) for vals in zip(*(d[k] for k in ["t", *names]), strict=True)]
        paper.append(f"theta_par = {th:g}°: status {o.status}, T = {o.period:.4f}, eps_min "
                     f"{o.eps_min:.3g} at t = {o.t_eps_min:.3f}")
    _flat_titles(ax, names, flat)
    for a, name in zip(ax.ravel(), names, strict=True):
        a.set_ylabel(YLAB[name])
        if name == "eps":
            a.set_yscale("log")
    for a in ax[-1]:
        a.set_xlabel(st.LABELS["t"])
    st.legend_below(fig, ax[0, 0], ncol=len(thetas), title=st.LABELS["theta_par"])
    paper.append(paper_text)
    text = st.caption(number, title, f"Over the first half period (0 < t < T/2, between two "
                      f"crossings of the flow–vorticity plane): {', '.join(names)} of an N = {n} "
                      f"chain starting parallel to the walls (φ = 90°) at x∥ = {x:g}d in "
                      f"H = {h:g}d, one line per θ∥. y' is measured in the frame moving with the "
                      "chain's mean velocity.",
                      [("N", n), ("H/d", h), ("x∥/d", x), ("θ∥", ", ".join(f"{t:g}°" for t in
                                                                              thetas)),
                       ("model", srcs.model_text()), ("integrator", "rtol 1e-8")],
                      source_lines(srcs), paper, claims=check(runs) if check and runs else ())
    return st.save(fig, out, stem, ("theta_par_deg", "t", *names), rows, text)


def _fig07_claims(runs, x=1.2):
    hi = max(runs)
    d = runs[hi][1]
    return claims.fig07({th: o.eps_min for th, (o, _) in runs.items()}, x - 0.5,
                        float(d["phi"][np.argmin(d["eps"])]),
                        {th: float(np.max(dd["x"]) - x) for th, (_, dd) in runs.items()})


def _fig12_claims(srcs, runs):
    peak = None
    if 89.0 in runs:
        near = srcs.orbit(4, 6.0, 1.2, 89.0)
        if near is not None:
            peak = float(np.max(runs[89.0][1]["sxy"]) / np.max(_half(near)["sxy"]))
    r2 = None
    if 90.0 in runs:
        d = runs[90.0][1]
        r2 = claims.double_exponential_r2(d["t"], d["eps"])
    return claims.fig12({th: o.eps_min for th, (o, _) in runs.items()}, peak, r2)


def fig07(srcs, out, tiny=False):
    """Fig. 7: N = 4 near the wall of H = 6 (x_par = 1.2) over half a period."""
    thetas = (60.0, 89.0) if tiny else THETAS
    return _trajectory_figure(
        srcs, out, 7, "fig07_trajectories_near_wall", "trajectories near a wall", 4, 6.0, 1.2,
        ("x", "y'", "z", "theta", "phi", "eps"), thetas,
        "Paper: starting near the wall, chains close to the flow–vorticity plane (theta_par "
        "near 90°) pole-vault: the gap closes to very small values while the chain flips, "
        "then it moves away from the wall.", _fig07_claims)


def fig12(srcs, out, tiny=False):
    """Fig. 12: N = 4 in the midplane of H = 3 over half a period."""
    thetas = (60.0, 89.0) if tiny else THETAS
    return _trajectory_figure(
        srcs, out, 12, "fig12_trajectories_midplane", "trajectories in a narrow channel", 4,
        3.0, 1.5, ("phi", "theta", "eps", "sxy", "s1", "s2"), thetas,
        "Paper: in the midplane the chain's centre does not move (x, y', z constant: not "
        "drawn); the chain turns slowly while nearly in the flow–vorticity plane and its "
        "stresslet is smallest there.", lambda runs: _fig12_claims(srcs, runs))


def fig10(srcs, out, tiny=False):
    """Fig. 10: S_xy, S1, S2 of the Fig. 7 orbits over half a period, with insets."""
    thetas = (60.0, 89.0) if tiny else THETAS
    fig, axd = st.mosaic([["sxy", "m"], ["s1", "n"], ["s2", "."]], "double", 5.4,
                         width_ratios=[2, 1], sharex=False)
    ax = [axd["sxy"], axd["s1"], axd["s2"]]
    rows, stats = [], []
    for th in thetas:
        o = srcs.orbit(4, 6.0, 1.2, th)
        if o is None:
            continue
        d = _half(o)
        for a, name in zip(ax, ("sxy", "s1", "s2"), strict=True):
            a.plot(d["t"], d[name], color=st.theta_colour(th), label=f"{th:g}°")
        rows += [(th, *vals) for vals in zip(d["t"], d["sxy"], d["s1"], d["s2"], strict=True)]
        mean = np.trapezoid(d["sxy"], d["t"]) / (d["t"][-1] - d["t"][0])
        stats.append((th, d["sxy"].min(), mean, d["sxy"].max(), d["s1"].max(), d["s2"].max()))
    for a, name in zip(ax, ("sxy", "s1", "s2"), strict=True):
        a.set_ylabel(YLAB[name])
    for a in ax:
        a.set_xlabel(st.LABELS["t"])
    st.legend_below(fig, ax[0], ncol=len(thetas), title=st.LABELS["theta_par"])
    if stats:
        s = np.array(stats)
        ins = axd["m"]
        for k, (lab, mk) in enumerate((("min", "v"), ("mean", "o"), ("max", "^"))):
            ins.plot(s[:, 0], s[:, 1 + k], mk + "-", ms=3, lw=0.8, color="0.25", label=lab)
        ins.set_xlabel(st.LABELS["theta_par"])
        ins.set_ylabel(r"$S_{xy}/S_\infty$ over T/2")
        ins.legend()
        ins2 = axd["n"]
        ins2.plot(s[:, 0], s[:, 4], "o-", ms=3, lw=0.8, color="0.25", label=r"max $S_1$")
        ins2.plot(s[:, 0], s[:, 5], "s-", ms=3, lw=0.8, color="0.6", label=r"max $S_2$")
        ins2.set_xlabel(st.LABELS["theta_par"])
        ins2.set_ylabel(r"peak $/S_\infty$")
        ins2.legend()
    paper = [f"theta_par = {t:g}°: S_xy/S_INF min {a:.3f}, half-period mean {b:.3f}, max "
             f"{c:.3f}; max S1 {d:.3f}, max S2 {e:.3f}" for t, a, b, c, d, e in stats]
    paper.append("Paper: S_xy has its maxima near phi = 45° and 135° and a deep minimum in the "
                 "flow–vorticity plane (phi = 90°), the 'dimpled' shape; chains that stay near "
                 "that plane (theta_par near 90°) contribute least.")
    text = st.caption(10, "stresslet over half a period", "S_xy, S1 = S_yy − S_xx and "
                      "S2 = S_xx − S_zz (over S_INF) of the Fig. 7 orbits over half a period; "
                      "right (the paper's insets): min, half-period mean and max of S_xy, and "
                      "the maxima of S1, S2, "
                      "against θ∥.",
                      [("N", 4), ("H/d", 6), ("x∥/d", 1.2),
                       ("θ∥", ", ".join(f"{t:g}°" for t in thetas)), ("model", srcs.model_text())],
                      source_lines(srcs), paper, claims=claims.fig10(stats) if stats else ())
    return st.save(fig, out, "fig10_stresslet_half_period",
                   ("theta_par_deg", "t", "Sxy/S_INF", "S1/S_INF", "S2/S_INF"), rows, text)
