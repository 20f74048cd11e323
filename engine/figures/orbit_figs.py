"""Orbit plots and the paper's orbit figures 4, 5, 8 and 9 (7, 10, 12: :mod:`.trajectories`).

:func:`plot_orbit` draws one replay (``chainslit orbit``).  Each ``figNN(srcs, out, tiny)``
writes one paper figure as a file set (:func:`chainslit.figures.style.save`) whose caption
compares it with the paper's statements using the numbers just computed; ``tiny`` shrinks
the scene for tests.  Tables are looked up in ``--table-dir``, the lookup order and
``OUT/tables``; a missing one is built there (coarse grid, serial) when its estimated cost
is below ``CHAINSLIT_BUILD_BUDGET`` seconds (default 120), else the figure says it skipped
it.  Units: lengths d, time 1/gammadot, S over S_INF.
"""
import itertools
import math
import os
import time

import numpy as np

from chainslit.figures import claims
from chainslit.figures import style as st
from chainslit.figures.plotting import pyplot as _plt

BUILD_RESOLUTION = "coarse"
FIG09_MODEL = "slit-fts"
"""Fig. 9's one model: N = 6-8 have no converged tables, so every N uses slit-fts (the
caption measures the difference from the converged tables where they exist)."""
THETAS = (30.0, 60.0, 80.0, 85.0, 89.0, 90.0)


def plot_orbit(orbit, path, title=""):
    """Six panels against t: x, gap (log), theta, phi, S_xy/S_INF, S1 and S2 over S_INF."""
    from chainslit.chain.geometry import S_INF

    plt = _plt()
    s = orbit.S / S_INF
    fig, ax = plt.subplots(2, 3, figsize=(12, 6), sharex=True)
    ax[0, 0].plot(orbit.t, orbit.r[:, 0])
    ax[0, 0].set_ylabel("x / d")
    if np.isfinite(orbit.gap).any():
        ax[0, 1].semilogy(orbit.t, orbit.gap)
    else:
        ax[0, 1].text(0.5, 0.5, "no walls", ha="center", transform=ax[0, 1].transAxes)
    ax[0, 1].set_ylabel("chain gap eps / d")
    ax[0, 2].plot(orbit.t, np.degrees(orbit.theta), label="theta")
    ax[0, 2].plot(orbit.t, np.degrees(orbit.phi), label="phi")
    ax[0, 2].set_ylabel("angle / deg")
    ax[0, 2].legend(fontsize=8)
    ax[1, 0].plot(orbit.t, s[:, 0, 1])
    ax[1, 0].set_ylabel("S_xy / S_INF")
    ax[1, 1].plot(orbit.t, s[:, 1, 1] - s[:, 0, 0], label="S1")
    ax[1, 1].plot(orbit.t, s[:, 0, 0] - s[:, 2, 2], label="S2")
    ax[1, 1].set_ylabel("normal stresslets / S_INF")
    ax[1, 1].legend(fontsize=8)
    ax[1, 2].plot(orbit.t, orbit.r[:, 2])
    ax[1, 2].set_ylabel("z / d")
    for a in ax.ravel():
        for tc in orbit.crossings:
            a.axvline(tc, color="0.8", lw=0.6)
    for a in ax[1]:
        a.set_xlabel("gammadot t")
    fig.suptitle(f"{title}\n{orbit.summary()}", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


# --------------------------------------------------------------------------
# sources for the scenes
# --------------------------------------------------------------------------
class SceneSources:
    """Tables for the scenes: found in the given directories or built when cheap."""

    def __init__(self, out_dir, table_dir=None, budget_s=None, resolution=BUILD_RESOLUTION):
        self.cache = os.path.join(out_dir, "tables")
        self.dirs = ([] if table_dir is None else [table_dir]) + [None, self.cache]
        env = os.environ.get("CHAINSLIT_BUILD_BUDGET")
        self.budget = float(env) if budget_s is None and env else (budget_s or 120.0)
        self.resolution = resolution
        self.notes = []
        self.touched = {}
        self._cache = {}
        self._what = {}
        self._model = {}

    def begin(self):
        """Start a new figure: :meth:`used` lists only the tables it asks for from now on."""
        self.touched = {}

    def used(self):
        """One line per table the current figure used (or could not get)."""
        return list(self.touched.values())

    def model_text(self):
        """The models of the tables the current figure used, for its caption."""
        names = sorted({self._model[k] for k in self.touched if k in self._model})
        return "; ".join(names) or "no tables"

    def orbit(self, n, h, x, theta, periods=1.0):
        """The replay of (n, h) from x_par, theta_par (phi = 90 deg), computed once; or None."""
        key = ("orbit", n, float(h), float(x), float(theta), float(periods))
        src = self.get(n, h)
        if key not in self._cache:
            self._cache[key] = None if src is None else _replay(src, x, theta, periods)
        return self._cache[key]

    def get(self, n, h, model=None):
        """Table of (n, h) or None (with a note saying why); ``model``: only tables of that
        model (default: the best there is, the converged one where it exists)."""
        from chainslit.tables.table import TableNotFoundError, find_table

        key = (n, float(h)) if model is None else (n, float(h), model)
        if key in self._cache:
            self.touched[key] = self._what[key]
            return self._cache[key]
        for d in self.dirs:
            if d is not None and not os.path.isdir(d):
                continue
            try:
                table = find_table(n, h, path=d, model=model)
            except (TableNotFoundError, FileNotFoundError, ValueError):
                continue
            g = table.grid
            where = "built earlier into OUT/tables" if d == self.cache else "lookup order"
            self._what[key] = (f"N={n}, H={h:g}: table {table.path.name} ({where}; "
                               f"{g.n_gap}x{g.n_tilt} nodes, eps_min {g.eps_min:g})")
            self.notes.append(self._what[key])
            self._cache[key] = table
            self._model[key] = _model_name(table)
            self.touched[key] = self._what[key]
            return table
        self._cache[key] = self._build(n, h, key)
        self._what[key] = self.notes[-1]
        self.touched[key] = self._what[key]
        return self._cache[key]

    def _build(self, n, h, key):
        from chainslit.chain.orient import body_functions
        from chainslit.tables.build import build_table, make_grid
        from chainslit.tables.table import find_table

        grid = make_grid(n, h, self.resolution, lubricated=True)  # slit-fts defaults
        x = min(0.5 * h, 1.0 + 0.5 * (n - 1) * 0.3)
        body_functions(n, h, x, 0.3)
        per_node = math.inf
        for _ in range(3):
            start = time.perf_counter()
            body_functions(n, h, x, 0.3)
            per_node = min(per_node, time.perf_counter() - start)
        estimate = per_node * grid.n_gap * grid.n_tilt * 1.1
        if estimate > self.budget:
            self.notes.append(f"skipped N={n}, H={h:g}: no table found and building one "
                              f"({self.resolution}, {grid.n_gap}x{grid.n_tilt}) would take about "
                              f"{estimate:.0f} s > budget {self.budget:.0f} s "
                              f"(set CHAINSLIT_BUILD_BUDGET or pass a table directory)")
            return None
        os.makedirs(self.cache, exist_ok=True)
        res = build_table(n, h, resolution=self.resolution, out=self.cache, scheduler="serial",
                          check_samples=64, progress=False)
        table = find_table(n, h, path=res["path"])
        self._model[key] = _model_name(table)
        self.notes.append(f"N={n}, H={h:g}: table {table.path.name} built ({self.resolution}, "
                          f"{table.grid.n_gap}x{table.grid.n_tilt} nodes, interpolation error "
                          f"measured on 64 samples) in {res['seconds']:.1f} s into OUT/tables")
        return table




def _model_name(table):
    """'slit-multipole L=6 tables (converged, certified)' or 'slit-fts tables'."""
    if table.meta.get("construction"):
        cert = table.meta.get("certificate") or {}
        return (f"slit-multipole L={table.options.get('L')} tables (converged"
                f"{', certified' if cert.get('met') else ''})")
    return f"{table.model} tables"


def _replay(src, x, theta, periods=1.0, phi=90.0, t_end=5000.0):
    from chainslit.dynamics.orbit_replay import replay, start_state

    return replay(src, x, start_state(theta, phi), t_end, periods=periods)


# --------------------------------------------------------------------------
# figures
# --------------------------------------------------------------------------
def source_lines(srcs):
    """The caption lines naming the tables the current figure used (and any skipped)."""
    return srcs.used() or ["no tables"]


def fig04(srcs, out, tiny=False):
    """Fig. 4: dumbbells (N = 2), phi(t) and theta(t) for several theta_par (phi_par = 90 deg)."""
    panels = [(4.0, 2.0), (4.0, 1.0), (2.5, 1.25)][: 1 if tiny else 3]
    thetas = (30.0, 75.0) if tiny else (15.0, 30.0, 45.0, 60.0, 75.0, 89.0)
    rows, done = [], []
    fig, ax = st.subplots(len(panels), 2, "double", 1.75 * len(panels) + 0.8, squeeze=False,
                          sharex="row")
    for k, (h, x) in enumerate(panels):
        src = srcs.get(2, h)
        if src is None:
            continue
        periods = []
        for th in thetas:
            o = _replay(src, x, th)
            periods.append(o.period)
            rows += [(h, x, th, t, math.degrees(a), math.degrees(b))
                     for t, a, b in zip(o.t, o.phi, o.theta, strict=True)]
            ax[k, 0].plot(o.t, np.degrees(o.phi), color=st.theta_colour(th), label=f"{th:g}°")
            ax[k, 1].plot(o.t, np.degrees(o.theta), color=st.theta_colour(th))
        ax[k, 0].set_ylabel(st.LABELS["phi"])
        ax[k, 1].set_ylabel(st.LABELS["theta"])
        ax[k, 0].set_title(f"$H/d = {h:g}$, $x_\\parallel/d = {x:g}$", loc="left")
        done.append((h, x, min(periods), max(periods), (max(periods) - min(periods))
                     / min(periods)))
    for a in ax.ravel():
        a.set_xlabel(st.LABELS["t"])
    st.legend_below(fig, ax[0, 0], ncol=len(thetas), title=st.LABELS["theta_par"])
    paper = [f"N=2, H={h:g}, x_par={x:g}: T from {lo:.3f} to {hi:.3f} over theta_par "
             f"{thetas[0]:g}–{thetas[-1]:g}° (spread {100 * s:.2f}%)" for h, x, lo, hi, s in done]
    paper.append("Paper: in the middle of the H = 4 channel the periods hardly depend on "
                 "theta_par; near a wall and in the narrower slit they are longer and vary more.")
    text = st.caption(4, "dumbbell orientation angles", "φ(t) (left) and θ(t) (right) of "
                      "dumbbells starting in the flow–vorticity plane (φ = 90°), one line per "
                      "initial θ∥, one row per (H, x∥), over one period.",
                      [("N", 2), ("(H/d, x∥/d)", ", ".join(f"({h:g}, {x:g})" for h, x in panels)),
                       ("θ∥", ", ".join(f"{t:g}°" for t in thetas)), ("model", srcs.model_text()),
                       ("integrator", "rtol 1e-8")], source_lines(srcs), paper,
                      claims=claims.fig04(done) if done else ())
    return st.save(fig, out, "fig04_dumbbell_angles",
                   ("H", "x_par", "theta_par_deg", "t", "phi_deg", "theta_deg"), rows, text)


def fig05(srcs, out, tiny=False):
    """Fig. 5: period vs x_par for N = 2..5 at H = 6 (aligned with the flow, theta = 90 deg)."""
    h = 6.0
    xs = (0.6, 1.5, 3.0) if tiny else (0.55, 0.6, 0.7, 0.8, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0)
    ns = (2, 3) if tiny else (2, 3, 4, 5)
    rows, mid, paper, missing, flat = [], {}, [], [], {}
    fig, ax = st.subplots(1, 2, "double", 2.6)
    for n in ns:
        src = srcs.get(n, h)
        if src is None:
            continue
        ts = []
        for x in xs:
            if x - 0.5 <= 1e-9:
                continue
            o = _replay(src, x, 90.0)
            ts.append((x, o.period))
            rows.append((n, x, o.period, o.eps_min, o.status))
            if x == xs[-1]:
                mid[n] = o.period
                flat[n] = claims.period_fraction_near(np.degrees(o.phi), o.t)
                ax[1].plot(o.t, np.degrees(o.phi), color=st.colour(n), label=f"N = {n}")
        ax[0].plot(*zip(*ts, strict=True), "o-", ms=3, color=st.colour(n), label=f"N = {n}")
        lost = [x for x, t in ts if not np.isfinite(t)]
        if lost:   # gap at the integration floor: no period (not data), marked at the foot
            ax[0].plot(lost, [0.04] * len(lost), "v", mfc="none", color=st.colour(n),
                       transform=ax[0].get_xaxis_transform(), clip_on=False)
            missing.append((n, lost))
    ax[0].set_xlabel(st.LABELS["x_par"])
    ax[0].set_ylabel(st.LABELS["T"])
    ax[1].set_xlabel(st.LABELS["t"] + r"  ($x_\parallel = H/2$)")
    ax[1].set_ylabel(st.LABELS["phi"])
    st.legend_outside(ax[1])
    if missing:
        ax[0].plot([], [], "v", mfc="none", color="0.35", label="gap reached $10^{-10}d$:\nno period")
        ax[0].legend(handles=ax[0].get_lines()[-1:], loc="upper right")
        paper.append("Open triangles at the foot of the left panel: starts whose gap fell to "
                     "the integration floor 1e-10 d before the chain flipped, so the orbit and "
                     "its period are not defined there (hydrodynamics alone; a contact model "
                     "decides, see `chainslit figures contact`): " + "; ".join(
                         f"N={n} at x∥ = {', '.join(f'{x:g}' for x in xx)}" for n, xx in missing))
    if len(mid) >= 2:
        nn = np.array(sorted(mid))
        tt = np.array([mid[k] for k in nn])
        fit = np.polyfit(nn, tt, 1)
        paper.append(f"midplane T(N) = {', '.join(f'{v:.2f}' for v in tt)} for N = "
                     f"{', '.join(map(str, nn))}: about linear, slope {fit[0]:.2f} per sphere "
                     "(paper: T grows roughly linearly with N).")
        near = {r[0]: r[2] for r in rows if r[1] == xs[0]}
        paper.append(f"T(x_par = {xs[0]:g})/T(H/2): " + ", ".join(
            f"N={k}: {near[k] / mid[k]:.2f}" for k in nn if k in near)
            + " (paper: the period grows as the chain starts closer to a wall).")
    text = st.caption(5, "period against start height", "Left: period γ̇T against the start "
                      "height x∥ of chains aligned with the flow (θ = 90°, φ = 90°); right: φ(t) "
                      "of the chains started in the midplane.",
                      [("H/d", h), ("N", ", ".join(map(str, ns))),
                       ("x∥/d", ", ".join(f"{x:g}" for x in xs)), ("model", srcs.model_text())],
                      source_lines(srcs), paper, claims=_fig05_claims(rows, mid, flat))
    return st.save(fig, out, "fig05_period_vs_position",
                   ("N", "x_par", "period", "eps_min", "status"), rows, text)


def _fig05_claims(rows, mid, flat):
    if len(mid) < 2:
        return ()
    near = {}
    for n in mid:
        first = min((r for r in rows if r[0] == n and np.isfinite(r[2])), key=lambda r: r[1])
        near[n] = first[2] / mid[n]
    return claims.fig05(mid, near, flat)


def fig08(srcs, out, tiny=False):
    """Fig. 8: eps_min vs theta_par at H = 6 (N = 4, several x_par; x_par = 1.2, N = 2..5)."""
    thetas = np.array((10.0, 60.0, 89.0)) if tiny else np.sort(np.concatenate(
        [np.arange(0.0, 90.0, 10.0), [85.0, 88.0, 89.0, 90.0]]))
    left = (1.2,) if tiny else (1.0, 1.2, 1.5, 2.0, 3.0)
    right = (2, 4) if tiny else (2, 3, 4, 5)
    rows, paper, at90, found = [], [], [], {}
    fig, ax = st.subplots(1, 2, "double", 2.6, sharey=True)
    sets = [(0, 4, x) for x in left] + [(1, n, 1.2) for n in right]
    for (panel, n, x) in sets:
        src = srcs.get(n, 6.0)
        if src is None:
            continue
        em = [_replay(src, x, th, periods=0.5).eps_min for th in thetas]
        rows += [(panel, n, x, th, e) for th, e in zip(thetas, em, strict=True)]
        found[(panel, n, x)] = (thetas, em)
        col = st.x_colour(x) if panel == 0 else st.colour(n)
        lab = f"$x_\\parallel/d = {x:g}$" if panel == 0 else f"N = {n}"
        ax[panel].semilogy(thetas, em, "o-", ms=3, color=col, label=lab)
        if panel == 1:
            at90.append((n, em[-1], em[0]))
    ax[0].set_title("N = 4", loc="left")
    ax[1].set_title(r"$x_\parallel/d = 1.2$", loc="left")
    for a in ax:
        a.set_xlabel(st.LABELS["theta_par"])
        a.legend(loc="lower left")
    ax[0].set_ylabel(st.LABELS["eps_min"])
    if at90:
        paper.append(f"x_par = 1.2: eps_min at theta_par = {thetas[-1]:g}° " + ", ".join(
            f"N={n}: {e:.2g}" for n, e, _ in at90) + f"; at {thetas[0]:g}°: " + ", ".join(
            f"{e0:.2g}" for _, _, e0 in at90) + " (paper: of the order of the initial gap "
            "for small theta_par, very small near 90°, smaller for longer chains).")
    text = st.caption(8, "smallest gap against initial orientation", "ε_min over half a "
                      "period (log scale) against θ∥ for chains starting parallel to the walls "
                      "(φ = 90°) in H = 6d: N = 4 at several heights (left), several N at "
                      "x∥ = 1.2d (right).",
                      [("H/d", 6), ("θ∥", ", ".join(f"{t:g}°" for t in thetas)),
                       ("model", srcs.model_text())], source_lines(srcs), paper,
                      claims=claims.fig08(found) if found else ())
    return st.save(fig, out, "fig08_eps_min_vs_theta",
                   ("panel", "N", "x_par", "theta_par_deg", "eps_min"), rows, text)


def _ordered_by_height(rows):
    """Whether eps_min rises with x_par at every (theta_par, N) of the Fig. 9 rows (orbits at
    the integration floor left out)."""
    groups = {}
    for th, x, n, _, e, status in rows:
        if status != "gap_floor":
            groups.setdefault((th, n), []).append((x, e))
    return all(all(b[1] > a[1] for a, b in itertools.pairwise(v))
               for v in (sorted(g) for g in groups.values()))


def fig09(srcs, out, tiny=False, h=100.0):
    """Fig. 9: eps_min vs N^2 at H = 100 for x_par = 1..5, aligned and 15 deg off."""
    ns = (2, 3, 4) if tiny else (2, 3, 4, 5, 6, 7, 8)
    xs = (1.0, 2.0) if tiny else (5.0, 4.0, 3.0, 2.0, 1.0)
    rows, paper, check, alphas = [], [], [], {}
    fig, ax = st.subplots(1, 2, "double", 2.6, sharey=True)
    floor = 1e-10
    for panel, th in enumerate((90.0, 75.0)):
        for x in xs:
            pts = []
            for n in ns:
                src = srcs.get(n, h, model=FIG09_MODEL)
                if src is None:
                    continue
                o = _replay(src, x, th, periods=0.5)
                pts.append((n, o.eps_min, o.status))
                rows.append((th, x, n, n * n, o.eps_min, o.status))
                best = srcs.get(n, h) if not tiny and n <= 5 else None
                if best is not None and o.status != "gap_floor":
                    ob = _replay(best, x, th, periods=0.5)
                    if ob.status != "gap_floor":
                        check.append(abs(math.log(ob.eps_min / o.eps_min)))
            if not pts:
                continue
            nn = np.array([q[0] for q in pts])
            em = np.array([q[1] for q in pts])
            at_floor = np.array([q[2] == "gap_floor" for q in pts])
            ax[panel].semilogy(nn[~at_floor] ** 2, em[~at_floor], "o-", ms=3, color=st.x_colour(x),
                               label=f"$x_\\parallel/d = {x:g}$")
            if at_floor.any():
                ax[panel].semilogy(nn[at_floor] ** 2, np.full(at_floor.sum(), floor), "v",
                                   mfc="none", color=st.x_colour(x))
            ok = (~at_floor) & (nn > 2 * x)
            if ok.sum() >= 2:
                alpha = -np.polyfit(nn[ok] ** 2, np.log(em[ok]), 1)[0]
                alphas[(th, x)] = alpha
                paper.append(f"theta_par = {th:g}°, x_par = {x:g}: ln eps_min falls by alpha = "
                             f"{alpha:.3f} per unit N² (fit over N = {', '.join(map(str, nn[ok]))})")
        ax[panel].set_title(f"$\\theta_\\parallel = {th:g}°$", loc="left")
        ax[panel].set_xlabel("$N^2$")
    ax[0].set_ylabel(st.LABELS["eps_min"])
    if any(r[5] == "gap_floor" for r in rows):
        ax[1].plot([], [], "v", mfc="none", color="0.35", label="gap reached\n$10^{-10}d$ (no data)")
    st.legend_outside(ax[1])
    paper.append("Paper (Eq. 12): ln eps_min decreases linearly in N² for long chains, with a "
                 "sharp maximum of the slope alpha at theta_par = 90° and a much smaller slope "
                 "15° off; open triangles mark orbits that reached the integration floor "
                 "eps = 1e-10 (not data).")
    if check:
        paper.append(f"One model for all N: {FIG09_MODEL} (no converged tables for N = 6–8). "
                     f"Against the converged tables of N = 2–5, eps_min differs by a factor "
                     f"of at most {math.exp(max(check)):.3f} (median "
                     f"{math.exp(float(np.median(check))):.3f}) over {len(check)} orbits.")
    text = st.caption(9, "smallest gap against chain length", "ε_min over half a period "
                      "against N² in a wide channel (H = 100d) for chains starting at heights "
                      "x∥ (top to bottom 5 … 1 d), aligned with the flow (left) and 15° out of "
                      "the flow–gradient plane (right).",
                      [("H/d", h), ("N", ", ".join(map(str, ns))),
                       ("model", f"{FIG09_MODEL} for every N (the tables found, or built "
                                 "coarse when missing)")], source_lines(srcs), paper,
                      claims=claims.fig09(alphas, _ordered_by_height(rows)))
    return st.save(fig, out, "fig09_eps_min_vs_n2",
                   ("theta_par_deg", "x_par", "N", "N2", "eps_min", "status"), rows, text)
