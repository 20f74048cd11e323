"""Orbit plots and the paper's orbit scenes (Figs. 4, 5, 7, 8, 9, 12).

:func:`plot_orbit` draws one replay (``chainslit orbit``); ``chainslit figures orbits`` writes the
paper's orbit scenes (PNG + CSV) and ``orbits_note.md``, which compares
them with the paper's statements using the numbers just computed.  Tables
are looked up in ``--table-dir``, the shipped tables/ and ``OUT/tables``; a
missing one is built there (coarse grid, serial) when its estimated cost is
below ``CHAINSLIT_BUILD_BUDGET`` seconds (default 120), else the scene is
skipped with a message.  Units: lengths d, time 1/gammadot, S over S_INF.
"""
import math
import os
import time

import numpy as np

from chainslit.figures.plotting import pyplot as _plt
from chainslit.figures.plotting import write_csv as _write_csv

BUILD_RESOLUTION = "coarse"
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
        self._cache = {}

    def get(self, n, h):
        """Table of (n, h) or None (with a note saying why)."""
        from chainslit.tables.table import TableNotFoundError, open_table

        key = (n, float(h))
        if key in self._cache:
            return self._cache[key]
        for d in self.dirs:
            if d is not None and not os.path.isdir(d):
                continue
            try:
                table = open_table(n, h, path=d)
            except (TableNotFoundError, FileNotFoundError, ValueError):
                continue
            g = table.grid
            self.notes.append(f"used N={n}, H={h:g}: {table.path} ({g.n_gap}x{g.n_tilt}, "
                              f"eps_min {g.eps_min:g})")
            self._cache[key] = table
            return table
        self._cache[key] = self._build(n, h)
        return self._cache[key]

    def _build(self, n, h):
        from chainslit.chain.orient import body_functions
        from chainslit.tables.build import build_table, make_grid
        from chainslit.tables.table import open_table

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
        table = open_table(n, h, path=res["path"])
        self.notes.append(f"built N={n}, H={h:g} ({self.resolution}, {table.grid.n_gap}x"
                          f"{table.grid.n_tilt}) in {res['seconds']:.1f} s into {self.cache}")
        return table




def _replay(src, x, theta, periods=1.0, phi=90.0, t_end=5000.0):
    from chainslit.dynamics.orbits import replay, start_state

    return replay(src, x, start_state(theta, phi), t_end, periods=periods)


# --------------------------------------------------------------------------
# scenes
# --------------------------------------------------------------------------
def scene_fig4(srcs, out):
    """Fig. 4: dumbbells (N = 2), phi(t) and theta(t) for several theta_par."""
    panels = [(4.0, 2.0), (4.0, 1.0), (2.5, 1.25)]
    thetas = (15.0, 30.0, 45.0, 60.0, 75.0, 89.0)
    rows, notes, done = [], [], []
    plt = _plt()
    fig, ax = plt.subplots(len(panels), 2, figsize=(10, 8), squeeze=False)
    for k, (h, x) in enumerate(panels):
        src = srcs.get(2, h)
        if src is None:
            continue
        periods = []
        for th in thetas:
            o = _replay(src, x, th)
            periods.append(o.period)
            rows += [(h, x, th, t, math.degrees(a), math.degrees(b))
                     for t, a, b in zip(o.t, o.phi, o.theta)]
            ax[k, 0].plot(o.t, np.degrees(o.phi), label=f"{th:g}")
            ax[k, 1].plot(o.t, np.degrees(o.theta))
        ax[k, 0].set_ylabel(f"phi (deg)  H={h:g}, x_par={x:g}")
        ax[k, 1].set_ylabel("theta (deg)")
        spread = (max(periods) - min(periods)) / min(periods)
        done.append((h, x, min(periods), max(periods), spread))
    ax[0, 0].legend(title="theta_par", fontsize=7)
    for a in ax[-1]:
        a.set_xlabel("gammadot t")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig4_dumbbell_angles.png"), dpi=110)
    plt.close(fig)
    _write_csv(os.path.join(out, "fig4_dumbbell_angles.csv"),
               ("H", "x_par", "theta_par_deg", "t", "phi_deg", "theta_deg"), rows)
    for h, x, lo, hi, spread in done:
        notes.append(f"Fig. 4, N=2, H={h:g}, x_par={x:g}: T from {lo:.4f} to {hi:.4f} over "
                     f"theta_par {thetas[0]:g}-{thetas[-1]:g} deg (spread {100 * spread:.2f}%).")
    if len(done) >= 2:
        notes.append("Paper: at the centre of H=4 all periods are about equal; near a wall or "
                     "in a narrower slit they are longer and depend weakly on theta_par. Ours: "
                     + ("agrees" if done[0][4] < done[1][4] and done[1][2] > done[0][2]
                        else "does not agree") + " (compare the spreads and periods above).")
    return notes


def scene_fig5(srcs, out):
    """Fig. 5: period vs x_par for N = 2..5 at H = 6 (chains aligned with the flow, theta = 90)."""
    h = 6.0
    xs = (0.55, 0.6, 0.7, 0.8, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0)
    rows, notes, mid = [], [], {}
    plt = _plt()
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for n in (2, 3, 4, 5):
        src = srcs.get(n, h)
        if src is None:
            continue
        ts = []
        for x in xs:
            o = _replay(src, x, 90.0)
            ts.append(o.period)
            rows.append((n, x, o.period, o.eps_min, o.status))
            if x == 3.0:
                mid[n] = o.period
                ax[1].plot(o.t, np.degrees(o.phi), label=f"N={n}")
        ax[0].plot(xs, ts, "o-", ms=3, label=f"N={n}")
    ax[0].set_xlabel("x_par / d")
    ax[0].set_ylabel("gammadot T")
    ax[0].legend(fontsize=8)
    ax[1].set_xlabel("gammadot t (x_par = H/2)")
    ax[1].set_ylabel("phi (deg)")
    ax[1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig5_period_vs_position.png"), dpi=110)
    plt.close(fig)
    _write_csv(os.path.join(out, "fig5_period_vs_position.csv"),
               ("N", "x_par", "period", "eps_min", "status"), rows)
    if len(mid) >= 2:
        ns = np.array(sorted(mid))
        ts = np.array([mid[k] for k in ns])
        fit = np.polyfit(ns, ts, 1)
        dev = np.abs(np.polyval(fit, ns) - ts).max() / ts.max()
        notes.append(f"Fig. 5, H=6, midplane: T(N) = {', '.join(f'{t:.2f}' for t in ts)} for "
                     f"N = {', '.join(str(k) for k in ns)}; linear fit slope {fit[0]:.2f} per "
                     f"sphere, largest deviation {100 * dev:.1f}% (paper: T grows about linearly "
                     f"with N).")
        near = {r[0]: r[2] for r in rows if r[1] == xs[0]}
        ratio = ", ".join(f"N={k}: {near[k] / mid[k]:.2f}" for k in ns if k in near)
        notes.append(f"Fig. 5: T(x_par={xs[0]})/T(H/2) = {ratio} (paper: the period grows near "
                     f"a wall).")
        floor = [(r[0], r[1]) for r in rows if r[4] == "gap_floor"]
        if floor:
            notes.append("Fig. 5: no period where the gap reached the floor 1e-10 (N, x_par): "
                         + ", ".join(f"({k}, {v:g})" for k, v in floor) + ".")
    return notes


def scene_fig7_12(srcs, out, n, h, x, name, label):
    """Figs. 7 and 12: x, y', z, theta, phi, gap and stresslets over half a period."""
    from chainslit.chain.geometry import S_INF

    src = srcs.get(n, h)
    if src is None:
        return []
    rows, notes = [], []
    plt = _plt()
    fig, ax = plt.subplots(3, 3, figsize=(12, 8))
    for th in THETAS:
        o = _replay(src, x, th)
        half = o.crossings[1] if len(o.crossings) >= 2 else o.t[-1]
        drift = (o.r[-1, 1] - o.r[0, 1]) / (o.t[-1] - o.t[0])  # mean velocity (over T if closed)
        sel = o.t <= half + 1e-12
        t = o.t[sel]
        yp = o.r[sel, 1] - o.r[0, 1] - drift * t
        s = o.S[sel] / S_INF
        cols = (o.r[sel, 0], yp, o.r[sel, 2], np.degrees(o.theta[sel]), np.degrees(o.phi[sel]),
                o.gap[sel], s[:, 0, 1], s[:, 1, 1] - s[:, 0, 0], s[:, 0, 0] - s[:, 2, 2])
        for a, c in zip(ax.ravel(), cols):
            a.plot(t, c, label=f"{th:g}")
        rows += [(th, *vals) for vals in zip(t, *cols)]
        below = np.flatnonzero(o.gap < 1e-8)
        tiny = (f"; gap < 1e-8 from t={o.t[below[0]]:.3f} (phi {math.degrees(o.phi[below[0]]):.1f}"
                f" deg)" if below.size else "")
        sxy = o.S[:, 0, 1] / S_INF
        mean = (f", <S_xy>/S_INF over T {np.trapezoid(sxy, o.t) / (o.t[-1] - o.t[0]):.2f}"
                if o.status == "periods" else "")
        notes.append(f"{label}, theta_par={th:g}: status {o.status}, eps_min {o.eps_min:.3g} at "
                     f"t={o.t_eps_min:.3f}, phi there {_phi_at(o, o.t_eps_min):.1f} deg, "
                     f"T={o.period:.4f}{mean}{tiny}")
    names = ("x/d", "y'/d", "z/d", "theta (deg)", "phi (deg)", "gap eps/d", "S_xy/S_INF",
             "S1/S_INF", "S2/S_INF")
    for a, lab in zip(ax.ravel(), names):
        a.set_ylabel(lab)
        a.set_xlabel("gammadot t")
    ax[1, 2].set_yscale("log")
    ax[0, 0].legend(title="theta_par", fontsize=7)
    fig.suptitle(f"{label}: N={n}, H={h:g}, x_par={x:g}, half period (ends at the gap floor "
                 f"when the gap closes)", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(out, f"{name}.png"), dpi=110)
    plt.close(fig)
    _write_csv(os.path.join(out, f"{name}.csv"),
               ("theta_par_deg", "t", "x", "y_prime", "z", "theta_deg", "phi_deg", "gap",
                "Sxy/S_INF", "S1/S_INF", "S2/S_INF"), rows)
    return notes


def _phi_at(orbit, t):
    i = int(np.argmin(np.abs(orbit.t - t)))
    return math.degrees(orbit.phi[i])


def scene_fig8(srcs, out):
    """Fig. 8: eps_min vs theta_par at H = 6 (N = 4, several x_par; x_par = 1.2, N = 2..5)."""
    thetas = np.concatenate([np.arange(0.0, 90.0, 10.0), [85.0, 88.0, 89.0, 90.0]])
    thetas.sort()
    rows, notes = [], []
    plt = _plt()
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    sets = [(0, 4, x) for x in (1.0, 1.2, 1.5, 2.0, 3.0)] + [(1, n, 1.2) for n in (2, 3, 4, 5)]
    at90 = []
    for panel, n, x in sets:
        src = srcs.get(n, 6.0)
        if src is None:
            continue
        em = [_replay(src, x, th, periods=0.5).eps_min for th in thetas]
        rows += [(panel, n, x, th, e) for th, e in zip(thetas, em)]
        ax[panel].semilogy(thetas, em, "o-", ms=3, label=f"N={n}, x_par={x:g}")
        if panel == 1 and n == 4:
            notes.append(f"Fig. 8, N=4, x_par=1.2: eps_min {em[0]:.3g} at theta_par=0, "
                         f"{em[-1]:.3g} at 90 deg (paper: of the order of the initial gap "
                         f"({1.2 - 0.5:.2g}) near 0, very small near 90 deg).")
        if panel == 1:
            at90.append((n, em[-1]))
    for a in ax:
        a.set_xlabel("theta_par (deg)")
        a.set_ylabel("eps_min / d")
        a.legend(fontsize=7)
    fig.tight_layout()
    if at90:
        notes.append("Fig. 8, x_par=1.2, theta_par=90: eps_min " + ", ".join(
            f"N={n}: {e:.3g}" for n, e in at90) + " (paper: smaller for longer chains).")
    fig.savefig(os.path.join(out, "fig8_eps_min_vs_theta.png"), dpi=110)
    plt.close(fig)
    _write_csv(os.path.join(out, "fig8_eps_min_vs_theta.csv"),
               ("panel", "N", "x_par", "theta_par_deg", "eps_min"), rows)
    return notes


def scene_fig9(srcs, out, h=100.0, ns=(2, 3, 4, 5, 6, 7, 8)):
    """Fig. 9: eps_min vs N^2 at H = 100 for x_par = 1..5, aligned and 15 deg off."""
    rows, notes = [], []
    plt = _plt()
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for panel, th in enumerate((90.0, 75.0)):
        for x in (1.0, 2.0, 3.0, 4.0, 5.0):
            pts = []
            for n in ns:
                src = srcs.get(n, h)
                if src is None:
                    continue
                o = _replay(src, x, th, periods=0.5)
                pts.append((n, o.eps_min, o.status))
                rows.append((th, x, n, n * n, o.eps_min, o.status))
            if not pts:
                continue
            nn = np.array([p[0] for p in pts])
            em = np.array([p[1] for p in pts])
            ax[panel].semilogy(nn ** 2, em, "o-", ms=3, label=f"x_par={x:g}")
            # asymptotic regime: chains long enough to reach the wall (N > 2 x_par), closed orbits
            ok = np.array([p[2] == "periods" for p in pts]) & (nn > 2 * x)
            if ok.sum() >= 2:
                n2, le = nn[ok] ** 2, np.log(em[ok])
                alpha = -np.polyfit(n2, le, 1)[0]
                local = -np.diff(le) / np.diff(n2)
                notes.append(f"Fig. 9, theta_par={th:g}, x_par={x:g}: alpha = {alpha:.3f} "
                             f"(fit of -ln eps_min vs N^2 over N = {', '.join(map(str, nn[ok]))}; "
                             f"local slopes {', '.join(f'{v:.3f}' for v in local)})")
        ax[panel].set_title(f"theta_par = {th:g} deg", fontsize=9)
        ax[panel].set_xlabel("N^2")
        ax[panel].set_ylabel("eps_min / d")
        ax[panel].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig9_eps_min_vs_N2.png"), dpi=110)
    plt.close(fig)
    _write_csv(os.path.join(out, "fig9_eps_min_vs_N2.csv"),
               ("theta_par_deg", "x_par", "N", "N2", "eps_min", "status"), rows)
    return notes


def figure_orbits(out_dir, table_dir=None, budget_s=None):
    """Write every orbit scene into out_dir (PNG, CSV, orbits_note.md); returns the note text."""
    os.makedirs(out_dir, exist_ok=True)
    srcs = SceneSources(out_dir, table_dir, budget_s)
    start = time.perf_counter()
    notes = []
    notes += scene_fig4(srcs, out_dir)
    notes += scene_fig5(srcs, out_dir)
    notes += scene_fig7_12(srcs, out_dir, 4, 6.0, 1.2, "fig7_near_wall_N4_H6", "Fig. 7")
    notes += scene_fig8(srcs, out_dir)
    notes += scene_fig9(srcs, out_dir)
    notes += scene_fig7_12(srcs, out_dir, 4, 3.0, 1.5, "fig12_confined_N4_H3", "Fig. 12")
    text = "\n".join(["# Orbit scenes (generated by `chainslit figures orbits`)", "",
                      "Tables:"] + [f"- {s}" for s in srcs.notes] + ["", "Results:"]
                     + [f"- {s}" for s in notes]
                     + ["", f"Total {time.perf_counter() - start:.0f} s."])
    with open(os.path.join(out_dir, "orbits_note.md"), "w") as fh:
        fh.write(text + "\n")
    return text
