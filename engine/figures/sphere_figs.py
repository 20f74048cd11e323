"""Paper Figs. 2 and 3: one sphere between two walls, every model of the ladder.

Fig. 2: U'_y and Ω_z against the scaled gap (x − d/2)/(H − d); Fig. 3: S_xy against the
scaled gap (left) and the channel average ⟨S_xy⟩ against H/d − 1 (right), with the paper's
Table I.  Colour: the wall separation H; line style: the model (legend).  Units: velocities
γ̇d, angular velocities γ̇, stresslets S_INF.
"""
import functools
import os

import numpy as np
from tqdm import tqdm

from chainslit.figures import style as st

FIG_H = (1.2, 1.6, 2.4, 3.5, 10.0)
SPHERE_MODELS = ("free", "superposition", "slit-fts", "slit-multipole")
STYLES = {"free": ":", "superposition": "--", "slit-fts": "-", "slit-multipole": "-."}
PROFILE_L = 10
"""Multipole order of the slit-multipole profiles (the paper's highest order)."""
MEAN_TOL = 1e-3
"""Fig. 3 (right): the slit-multipole channel average is raised in order L = 6, 8, ... until
two successive orders differ by less than this (relative), at most :data:`MAX_L`."""
MAX_L = 30


@functools.lru_cache(maxsize=4)
def sphere_profiles(models=SPHERE_MODELS, heights=FIG_H, points=41):
    """Rows (model, H, x, scaled gap, U'_y, Omega_z, S_xy/S_INF) across the channel.

    Cached: Figs. 2 and 3 draw the same profiles (``models``, ``heights`` tuples)."""
    from chainslit.chain.sphere_results import sphere_state

    rows = []
    jobs = [(m, h) for m in models for h in heights]
    for m, h in tqdm(jobs, desc="sphere profiles", unit="curve", leave=False):
        g = (h - 1.0) / 2 * np.concatenate(([0.0], np.geomspace(1e-5, 1.0, points - 1)))
        g[0] = 1e-8
        xs = np.concatenate((0.5 + g, (h - 0.5 - g[::-1])[1:]))  # both walls, graded
        for x in xs:
            u, om, s = sphere_state(h, x, m, **({"L": PROFILE_L} if m == "slit-multipole"
                                                 else {}))
            rows.append((m, h, x, (x - 0.5) / (h - 1.0), u, om, s))
    return rows


def converged_mean(h, tol=MEAN_TOL, first=6, most=MAX_L):
    """(<S>/S_INF, L, relative change from L - 2) of slit-multipole, raising L by 2 from
    ``first`` until the change is below ``tol`` or L reaches ``most``."""
    from chainslit.chain.sphere_results import mean_stresslet

    prev = mean_stresslet(h, "slit-multipole", L=first - 2)
    for order in range(first, most + 1, 2):
        val = mean_stresslet(h, "slit-multipole", L=order)
        change = abs(val / prev - 1.0)
        if change < tol:
            break
        prev = val
    return val, order, change


def _cached_converged_mean(h, cache):
    """:func:`converged_mean` of ``h``, kept in the JSON file ``cache`` (None: no cache)
    under the rule's parameters, so a second ``chainslit figures`` run into the same
    directory does not redo the high orders."""
    import json
    import os

    key = f"H={h:.12g} tol={MEAN_TOL:g} L<={MAX_L}"
    store = {}
    if cache and os.path.isfile(cache):
        with open(cache) as fh:
            store = json.load(fh)
    if key not in store:
        store[key] = list(converged_mean(h))
        if cache:
            os.makedirs(os.path.dirname(cache), exist_ok=True)
            with open(f"{cache}.tmp", "w") as fh:
                json.dump(store, fh)
            os.replace(f"{cache}.tmp", cache)
    val, order, change = store[key]
    return val, int(order), change


def mean_stress_curve(models=SPHERE_MODELS, h_minus_1=None, cache=None):
    """Rows (model, H, <S>/S_INF, L, change) for paper Fig. 3 (right): slit-multipole
    converged in L (:func:`converged_mean`; L and the last relative change; kept in the
    JSON file ``cache`` if given), the other models at their defaults (nan)."""
    from chainslit.chain.sphere_results import mean_stresslet

    if h_minus_1 is None:
        h_minus_1 = np.geomspace(0.01, 10.0, 13)
    jobs = [(m, 1.0 + e) for m in models for e in h_minus_1]
    return [(m, h, *(_cached_converged_mean(h, cache) if m == "slit-multipole"
                     else (mean_stresslet(h, m), np.nan, np.nan)))
            for m, h in tqdm(jobs, desc="<S>(H)", unit="H", leave=False)]


def _colours(heights):
    return {h: st.confinement_colour(h) for h in heights}   # a sphere: H/(Nd) = H/d


def _height_legend(cols):
    """Legend handles: one solid line per wall separation in its colour."""
    from matplotlib.lines import Line2D

    return [Line2D([], [], color=c, label=f"$H/d = {h:g}$") for h, c in cols.items()]


def _style_legend(ax, models):
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], color="0.3", ls=STYLES.get(m, "-"), label=m) for m in models]
    return handles


def fig02(out, tiny=False):
    """Fig. 2: sphere velocities U'_y and Omega_z across the channel."""
    models = ("free", "slit-fts") if tiny else SPHERE_MODELS
    heights = FIG_H[:2] if tiny else FIG_H
    prof = sphere_profiles(models, heights, 9 if tiny else 41)
    cols = _colours(heights)
    fig, ax = st.subplots(1, 2, "double", 2.7)
    for m in models:
        for h in heights:
            sel = [r for r in prof if r[0] == m and r[1] == h]
            gx = [r[3] for r in sel]
            ax[0].plot(gx, [r[4] for r in sel], STYLES[m], color=cols[h],
                       label=f"$H/d = {h:g}$" if m == models[-1] else None)
            ax[1].plot(gx, [r[5] for r in sel], STYLES[m], color=cols[h])
    for a in ax:
        a.set_xlabel(r"$(x - d/2)/(H - d)$")
    ax[0].set_ylabel(r"$U'_y / \dot\gamma d$,  $U' = U - \dot\gamma x$")
    ax[1].set_ylabel(r"$\Omega_z / \dot\gamma$")
    st.legend_below(fig, handles=_height_legend(cols) + _style_legend(ax[1], models),
                    ncol=5, title="colour: wall separation; line: model")
    mid = {h: r[4] for r in prof if r[0] == "slit-fts" for h in [r[1]] if abs(r[3] - 0.5) < 1e-9}
    paper = ["slit-fts, midplane U'_y/(gammadot d): " + ", ".join(
        f"H={h:g}: {v:.4f}" for h, v in sorted(mid.items())) + " (paper: zero by symmetry in "
        "the midplane; the sphere lags the fluid near a wall and U' → −x γ̇ at contact)."]
    text = st.caption(2, "sphere velocities between two walls", "Left: the sphere's velocity "
                      "relative to the fluid at its centre, U'_y; right: its angular velocity Ω_z; "
                      "against the scaled gap, for several H (colour) and every model "
                      "(line style).",
                      [("H/d", ", ".join(f"{h:g}" for h in heights)), ("models", ", ".join(models)),
                       ("points per curve", 9 if tiny else 41)], ["direct engine (no tables)"],
                      paper, claims=_fig02_claims(prof, models[-1], heights))
    return st.save(fig, out, "fig02_sphere_velocities",
                   ("model", "H", "x", "gap_over_H_minus_1", "Uprime_y", "Omega_z",
                    "Sxy_over_SINF"), prof, text)


def _fig02_claims(prof, model, heights):
    """The paper's statements on Fig. 2 checked on ``model``'s profiles (the best drawn)."""
    from chainslit.chain.sphere_results import sphere_state
    from chainslit.figures import claims

    opts = {"L": PROFILE_L} if model == "slit-multipole" else {}
    rows = {h: [r for r in prof if r[0] == model and r[1] == h] for h in heights}
    centre = {h: next(r for r in rows[h] if abs(r[3] - 0.5) < 1e-9) for h in heights}
    contact = {h: sphere_state(h, 0.5 * h, model, **opts)[1] for h in (1.01, 1.02, 1.05)}
    return claims.fig02({h: c[5] for h, c in centre.items()},
                        {h: rows[h][0][5] for h in heights},
                        {h: c[4] for h, c in centre.items()}, contact)


def _fig03_claims(prof, means, model, heights):
    from chainslit.chain.sphere_results import TABLE1
    from chainslit.figures import claims

    best = [(r[1], r[2]) for r in means if r[0] == model]
    rows = {h: [r for r in prof if r[0] == model and r[1] == h] for h in heights}
    low = {h: min(r[6] for r in rows[h]) for h in heights}
    wide = max(heights)
    centre = next(r[6] for r in rows[wide] if abs(r[3] - 0.5) < 1e-9)
    out = claims.fig03(best, {h: v[-1] for h, v in TABLE1.items()}, low, (wide, centre))
    orders = {r[1]: int(r[3]) for r in means if r[0] == "slit-multipole"
              and any(abs(r[1] - h) < 1e-9 for h in TABLE1)}
    return out + (claims.table1(orders) if orders else [])


def fig03(out, tiny=False):
    """Fig. 3: sphere stresslet across the channel and its channel average against H."""
    from chainslit.chain.sphere_results import TABLE1, TABLE1_L

    models = ("free", "slit-fts") if tiny else SPHERE_MODELS
    heights = FIG_H[:2] if tiny else FIG_H
    prof = sphere_profiles(models, heights, 9 if tiny else 41)
    grid = np.geomspace(0.05, 10.0, 4) if tiny else np.unique(np.round(np.concatenate(
        (np.geomspace(0.01, 10.0, 13), [h - 1.0 for h in TABLE1])), 10))
    means = mean_stress_curve(models, grid, os.path.join(out, "cache", "fig03_means.json"))
    cols = _colours(heights)
    fig, ax = st.subplots(1, 2, "double", 2.7)
    for m in models:
        for h in heights:
            sel = [r for r in prof if r[0] == m and r[1] == h]
            ax[0].plot([r[3] for r in sel], [r[6] for r in sel], STYLES[m], color=cols[h],
                       label=f"$H/d = {h:g}$" if m == models[-1] else None)
        sel = [r for r in means if r[0] == m]
        ax[1].loglog([r[1] - 1 for r in sel], [r[2] for r in sel], STYLES[m], marker="o",
                     ms=2.5, color="0.3", label=m)
    ax[1].plot([h - 1 for h in TABLE1], [v[-1] for v in TABLE1.values()], "k*", ms=6,
               label="paper, Table I")
    ax[0].set_xlabel(r"$(x - d/2)/(H - d)$")
    ax[0].set_ylabel(r"$S_{xy} / S_\infty$")
    ax[0].legend(handles=_height_legend(cols), loc="upper center")
    from matplotlib.ticker import FormatStrFormatter, LogLocator

    ax[1].yaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
    ax[1].yaxis.set_major_formatter(FormatStrFormatter("%g"))
    ax[1].yaxis.set_minor_formatter(FormatStrFormatter(""))
    ax[1].set_xlabel(r"$H/d - 1$")
    ax[1].set_ylabel(r"$\langle S^H_{sphere}\rangle / S_\infty$")
    st.legend_outside(ax[1])
    paper = []
    for h, vals in sorted(TABLE1.items()):
        fts = [r[2] for r in means if r[0] == "slit-fts" and abs(r[1] - h) < 1e-9]
        mp = [r for r in means if r[0] == "slit-multipole" and abs(r[1] - h) < 1e-9]
        if fts or mp:
            line = f"H={h:g}: paper (L = {TABLE1_L[len(vals) - 1]}) {vals[-1]:.4f}"
            if mp:
                v, order, change = mp[0][2:]
                line += (f", slit-multipole converged {v:.4f} (L = {order:d}, last change "
                         f"{100 * change:.2f}%; {100 * (vals[-1] / v - 1):+.2f}% paper vs ours)")
            if fts:
                line += f", slit-fts {fts[0]:.4f}"
            paper.append(line)
    paper.append("Paper: the stresslet grows without bound as the gap closes (lubrication) and "
                 "the channel average rises steeply as H → d; Table I (stars) lists the "
                 "average at its highest order; `chainslit figures table1` compares every "
                 "cell.")
    diffs = [(h, vals[-1] / r[2] - 1.0) for h, vals in TABLE1.items() for r in means
             if r[0] == "slit-multipole" and abs(r[1] - h) < 1e-9]
    if diffs:
        worst = max(diffs, key=lambda d: abs(d[1]))
        paper.append(f"Table I against converged slit-multipole: largest difference "
                     f"{100 * worst[1]:+.2f}% at H/d = {worst[0]:g}; "
                     + ", ".join(f"{h:g}: {100 * d:+.2f}%" for h, d in sorted(diffs)))
    rows = [("profile", *r, np.nan, np.nan) for r in prof] + [
        ("mean", m, h, np.nan, np.nan, np.nan, np.nan, s, order, change)
        for m, h, s, order, change in means]
    text = st.caption(3, "sphere stresslet", "Left: S_xy of a sphere against the scaled gap "
                      "for several H (colour) and models (line style); right: its average over "
                      "uniformly distributed centres against H/d − 1 (log–log), with the "
                      "paper's Table I (highest L). slit-multipole: the profiles at "
                      f"L = {PROFILE_L}, the averages raised in L until two successive orders "
                      f"agree to {MEAN_TOL:g} (relative; L and the last change in the CSV).",
                      [("H/d", ", ".join(f"{h:g}" for h in heights)),
                       ("models", ", ".join(models))], ["direct engine (no tables)"], paper,
                      claims=_fig03_claims(prof, means, models[-1], heights))
    return st.save(fig, out, "fig03_sphere_stresslet",
                   ("kind", "model", "H", "x", "gap_over_H_minus_1", "Uprime_y", "Omega_z",
                    "Sxy_over_SINF", "L", "last_relative_change"), rows, text)
