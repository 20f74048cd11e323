"""Beyond the paper: spheres and chains in plane Poiseuille flow (docs/poiseuille.md).

One file set ``poiseuille_channel.{png,svg,csv,md}``, six panels at print size (7 in wide):
(a) a sphere's lag behind the local fluid velocity across the channel, slit-fts and
slit-multipole, with Faxén's free-space value; (b) its angular velocity against the ambient
rotation; (c) chain orbits from several start heights (centre height against time);
(d) the start-up ensembles' first moment <(x - H/2) S_xy>, i.e. the flow-rate change, in time;
(e) Brownian concentration profiles across the channel against Pe; (f) the flow-rate change
per unit volume fraction against Pe, with the non-Brownian ensembles' long-time values.
Units: lengths in d, times in 1/gamma_w (the wall shear rate), velocities in gamma_w d.
"""
import math

import numpy as np

from chainslit.figures import style as st

SYSTEMS = ((2, 3.0), (3, 4.5))
"""(N, H) of the chain panels: H/(Nd) = 1.5 (mobility tables are shipped for both)."""
PES = (1.0, 10.0, 100.0)
SPHERE_H = 4.0


def _tables(systems, table_dir, progress):
    from chainslit import flows
    from chainslit.tables.ondemand import open_table

    pois = flows.PlanePoiseuille(wall_rate=1.0)
    return {(n, h): open_table(n, h, path=table_dir, flow=pois, build="coarse",
                               progress=progress) for n, h in systems}, pois


def _sphere_rows(tiny):
    import chainslit
    from chainslit import flows

    pois = flows.PlanePoiseuille(wall_rate=1.0)
    h = SPHERE_H
    xs = np.linspace(0.52, h / 2, 6 if tiny else 24)
    rows = []
    for model, opts in (("slit-fts", {}), ("slit-multipole", {"L": 4})):
        for x in xs:
            r = chainslit.chain_response(1, h, float(x), [1.0, 0.0, 0.0], model, flow=pois, **opts)
            v = pois.velocity(x, h)[1]
            rows.append((model, float(x), float(v - r.U[1]), float(r.Omega[2]),
                         float(pois.vorticity(x, h)[2])))
    return rows, pois


def channel_figure(out, trajectories=2000, threads=None, tiny=False, table_dir=None,
                   progress=True):
    """The six panels (module docstring); returns the file names written."""
    import chainslit
    from chainslit.dynamics.channel import flow_rate_change

    systems = SYSTEMS[:1] if tiny else SYSTEMS
    pes = PES[:2] if tiny else PES
    tabs, pois = _tables(systems, table_dir, progress)
    fig, axes = st.subplots(2, 3, "double", 4.6)
    (ax_slip, ax_rot, ax_orb), (ax_ens, ax_prof, ax_q) = axes
    rows = []
    lines = []
    # (a), (b): one sphere across the channel
    srows, _ = _sphere_rows(tiny)
    a = 0.5
    lap = abs(2.0 * pois.curvature(SPHERE_H)[0])
    for k, model in enumerate(("slit-fts", "slit-multipole")):
        sel = [r for r in srows if r[0] == model]
        x = np.array([r[1] for r in sel])
        ax_slip.plot(x / SPHERE_H, [r[2] for r in sel], "-" if k == 0 else "o", ms=2.5,
                     color=st.MODEL_GREYS[model], label=model + (" L = 4" if k else ""))
        ax_rot.plot(x / SPHERE_H, [r[3] for r in sel], "-" if k == 0 else "o", ms=2.5,
                    color=st.MODEL_GREYS[model], label=model + (" L = 4" if k else ""))
        rows += [("sphere", model, SPHERE_H, r[1], "slip", r[2]) for r in sel]
        rows += [("sphere", model, SPHERE_H, r[1], "Omega_z", r[3]) for r in sel]
    xx = np.linspace(0.5, SPHERE_H / 2, 50)
    ax_slip.axhline(a * a / 6.0 * lap, color="k", lw=0.8, ls="--", label="Faxén, free space")
    ax_rot.plot(xx / SPHERE_H, [pois.vorticity(v, SPHERE_H)[2] for v in xx], "k--", lw=0.8,
                label=r"ambient $\frac{1}{2}\,dv/dx$")
    ax_slip.set_xlabel(r"$x/H$ (sphere, $H = 4d$)")
    ax_slip.set_ylabel(r"$(v(x) - U_y)/(\dot\gamma_w d)$")
    ax_rot.set_xlabel(r"$x/H$ (sphere, $H = 4d$)")
    ax_rot.set_ylabel(r"$\Omega_z/\dot\gamma_w$")
    ax_slip.legend(fontsize=7)
    ax_rot.legend(handles=ax_rot.get_lines()[-1:], fontsize=7, loc="upper right")  # models: (a)
    # (c): orbits of the first system from several heights
    n0, h0 = systems[0]
    t0 = tabs[(n0, h0)]
    p0 = chainslit.orientation(math.radians(60), math.radians(30))
    starts = (0.9, 1.2, 1.45) if not tiny else (0.9, 1.45)
    t_end = 60.0 if tiny else 200.0
    for x0 in starts:
        o = chainslit.replay(t0, x0, p0, t_end)
        ax_orb.plot(o.t, o.r[:, 0], color=st.x_colour(x0), lw=0.9,
                    label=rf"$x_0 = {x0:g}d$: drift {o.r[-1, 1] / o.t[-1]:.3f}")
        rows += [("orbit", f"N={n0} H={h0:g} x0={x0:g}", h0, float(t), "x", float(xv))
                 for t, xv in zip(o.t[::4], o.r[::4, 0], strict=True)]
        lines.append(f"orbit N={n0}, H={h0:g}, x0 = {x0:g}: period {o.period:.4g}, mean axial "
                     f"velocity {o.r[-1, 1] / o.t[-1]:.4f} gamma_w d, eps_min {o.eps_min:.3g}")
    ax_orb.axhline(h0 / 2, color="0.6", lw=0.6, ls=":")
    ax_orb.set_xlabel(r"$\dot\gamma_w t$")
    ax_orb.set_ylabel(rf"centre height $x/d$ (N = {n0}, H = {h0:g}d)")
    lo, hi = ax_orb.get_ylim()
    ax_orb.set_ylim(lo, hi + 0.45 * (hi - lo))          # room for the legend above the curves
    ax_orb.legend(fontsize=7, loc="upper left", ncol=1)
    # (d): ensembles' first moment -> flow-rate change in time; (f) their long-time values
    ens = {}
    for (n, h), tab in tabs.items():
        res = chainslit.startup(tab, trajectories, 40.0 if tiny else 200.0, seed=1,
                                n_times=81 if tiny else 401, threads=threads)
        ch = flow_rate_change(res)
        phi = n * math.pi / 6.0
        k = 6.0 * chainslit.S_INF / h / phi
        ax_ens.plot(res.t, k * res.Mxy, color=st.colour(n), label=f"N = {n}, H = {h:g}d")
        ax_ens.fill_between(res.t, k * (res.Mxy - res.Mxy_se), k * (res.Mxy + res.Mxy_se),
                            color=st.colour(n), alpha=0.25, lw=0)
        ens[(n, h)] = ch
        rows += [("ensemble", f"N={n} H={h:g}", h, float(t), "dQ/Q0 per phi", float(k * m))
                 for t, m in zip(res.t[::5], res.Mxy[::5], strict=True)]
        lines.append(f"start-up N={n}, H={h:g}: {res.kept} of {trajectories} orbits closed "
                     f"(excluded {res.excluded}); long-time dQ/Q0 per unit volume fraction "
                     f"{ch['per_volume_fraction_long'][0]:.3f} ± "
                     f"{ch['per_volume_fraction_long'][1]:.3f} over the closed orbits, "
                     f"{ch['per_density_long_all'][0] / phi:.3f} if the others add nothing")
    ax_ens.set_xlabel(r"$\dot\gamma_w t$")
    ax_ens.set_ylabel(r"$(\Delta Q/Q_0)/\phi$ (no Brownian motion)")
    ax_ens.legend(fontsize=7)
    # (e), (f): Brownian chains
    from chainslit.dynamics.brownian_runs import default_t_max

    for (n, h), tab in tabs.items():
        qs = []
        for pe in pes:
            t_max = default_t_max(n, h, pe, cap=300.0) * (0.1 if tiny else 1.0)
            r = chainslit.brownian(tab, pe, max(64, trajectories // (8 if tiny else 2)), t_max,
                                   seed=5, threads=threads)
            ch = flow_rate_change(r)
            phi = n * math.pi / 6.0
            qs.append((ch["per_density_long"][0] / phi, ch["per_density_long"][1] / phi))
            edges, dens = r.height
            mid = 0.5 * (edges[1:] + edges[:-1])
            if (n, h) == systems[0]:
                ax_prof.plot(mid, dens, color=st.pe_colour(pe), lw=1.0, label=f"Pe = {pe:g}")
            rows += [("brownian profile", f"N={n} H={h:g} Pe={pe:g}", h, float(m_), "density",
                      float(d_)) for m_, d_ in zip(mid, dens, strict=True)]
            rows.append(("brownian", f"N={n} H={h:g}", h, pe, "dQ/Q0 per phi", qs[-1][0]))
            k = len(r.t) // 2
            drift = (r.mean_y[-1] - r.mean_y[k]) / (r.t[-1] - r.t[k])
            lines.append(f"Brownian N={n}, H={h:g}, Pe={pe:g}: {r.info['trajectories']} chains, "
                         f"t_max {t_max:.0f}, drift {drift:.4f} gamma_w d, dQ/Q0 per phi "
                         f"{qs[-1][0]:.3f} ± {qs[-1][1]:.3f}")
        m, s = np.array(qs).T
        ax_q.errorbar(pes, m, s, fmt="o-", ms=3, capsize=2, color=st.colour(n),
                      label=f"N = {n}, H = {h:g}d")
        ax_q.axhline(ens[(n, h)]["per_volume_fraction_long"][0], color=st.colour(n), lw=0.8,
                     ls="--")
    ax_prof.axhline(1.0, color="0.6", lw=0.6, ls=":")
    ax_prof.set_xlabel(rf"$x/H$ (N = {n0}, H = {h0:g}d)")
    ax_prof.set_ylabel("concentration / mean over the gap")
    ax_prof.legend(fontsize=7)
    ax_q.set_xscale("log")
    ax_q.set_xlabel(r"Pe $= \dot\gamma_w / D_r^0$")
    ax_q.set_ylabel(r"$(\Delta Q/Q_0)/\phi$")
    ax_q.legend(fontsize=7)
    for ax, tag in zip(axes.ravel(), "abcdef", strict=True):
        ax.set_title(f"({tag})", loc="left", fontsize=8)
    header = ("panel", "series", "H", "x_or_t_or_pe", "quantity", "value")
    text = ("# Spheres and chains in plane Poiseuille flow\n\n"
            "v = 4 v_max x (H - x)/H^2 e_y, walls at rest; the unit of time is the wall shear "
            "rate gamma_w = 4 v_max / H (docs/poiseuille.md). (a) A force- and torque-free "
            "sphere's lag behind the fluid, v(x) - U_y, across the channel (H = 4 d): slit-fts "
            "(line) and slit-multipole L = 4 (dots), with Faxén's free-space value (d^2/24)"
            "|lap v| (dashed); the walls add to it. (b) Its angular velocity and the ambient "
            "rotation (1/2) dv/dx. (c) Centre height of a chain (N = 2, H = 3 d, start theta = "
            "60 deg, phi = 30 deg) from three start heights, from a coarse slit-fts table "
            "holding both drives; the legend gives the mean axial velocity. (d) The start-up "
            "ensembles' flow-rate change per unit volume fraction, (Delta Q/Q_0)/phi = (6/H) "
            "<(x - H/2) S_xy>/(eta gamma_w d^3 phi/c), band one standard error (first moment of "
            "the traction only: the second, left out, adds about a third at H/(Nd) = 1.5, "
            "docs/poiseuille.md; orbits that do not close within their time limit are left "
            "out, see the runs below). (e) Brownian concentration profiles across the channel "
            "at three Pe = gamma_w / D_r0. (f) The Brownian flow-rate change per unit volume "
            "fraction against Pe (total stress, hydrodynamic plus Brownian) with the "
            "non-Brownian ensembles' long-time values (dashed).\n\n")
    text = st.with_runs(text, "chainslit figures poiseuille --out DIR", lines, not_shown=(
        "published values for a sphere between two walls in Poiseuille flow (Ganatos et al. "
        "1982; Staben et al. 2003): not available to this project; docs/poiseuille.md states "
        "the checks used instead."))
    return st.save(fig, out, "poiseuille_channel", header, rows, text)


ORIENT_SYSTEM = (3, 15.0)
"""(N, H) of the orientation figure: a free trimer in a channel five chain lengths wide."""


def orientation_figure(out, trajectories=2048, threads=None, tiny=False, table_dir=None,
                       progress=True):
    """Mean orientation against height of free Brownian trimers in a wide channel at three
    Pe, beside the local-equilibrium Smoluchowski curves (docs/poiseuille.md); returns the
    file names written (``poiseuille_orientation.*``)."""
    import chainslit
    from chainslit import flows
    from chainslit.dynamics.channel import local_orientation, orientation_profile
    from chainslit.tables.mobility_tables import open_mobility
    from chainslit.tables.ondemand import open_table

    n, h = ORIENT_SYSTEM
    pois = flows.PlanePoiseuille(wall_rate=1.0)
    tab = open_table(n, h, path=table_dir, flow=pois, build="coarse", model="free",
                     progress=progress)
    mob = open_mobility(n, h, path=table_dir, model="free", build="coarse")
    fig, axes = st.subplots(1, 2, "double", 2.6)
    xs = np.linspace(0.5 * n, h - 0.5 * n, 61)
    rows, lines = [], []
    for pe in PES[:2] if tiny else PES:
        t_max = max(8.0 * pe, 150.0) * (0.2 if tiny else 1.0)
        r = chainslit.brownian(tab, pe, max(256, trajectories // (8 if tiny else 1)), t_max,
                               seed=11, mobility=mob, flow=pois, threads=threads,
                               progress=progress)
        prof = orientation_profile(r, merge=2)
        pred = local_orientation(n, h, pe, xs, pois)
        for ax, name in zip(axes, ("pxpy", "pxpx"), strict=True):
            mean, se = prof[name]
            ax.errorbar(prof["x"], mean, se, fmt="o", ms=2.5, capsize=1.5, color=st.pe_colour(pe),
                        label=f"Pe = {pe:g}")
            inside = (xs >= n) & (xs <= h - n)
            ax.plot(np.where(inside, xs, np.nan), pred[name], color=st.pe_colour(pe), lw=0.9)
            for side in (xs <= n, xs >= h - n):
                ax.plot(xs[side], pred[name][side], color=st.pe_colour(pe), lw=0.6, ls="--")
            rows += [("brownian", f"Pe={pe:g}", name, float(x), float(m_), float(s_))
                     for x, m_, s_ in zip(prof["x"], mean, se, strict=True)]
            rows += [("smoluchowski", f"Pe={pe:g}", name, float(x), float(v), "")
                     for x, v in zip(xs, pred[name], strict=True)]
        lines.append(f"Pe = {pe:g}: {r.info['trajectories']} chains, t_max {t_max:.0f} "
                     f"(steady from {r.info['t_steady']:.0f}), dt {r.info['dt']:g}")
    for ax, label in zip(axes, (r"$\langle p_x p_y\rangle$", r"$\langle p_x^2\rangle$"),
                         strict=True):
        for edge in (n, h - n):
            ax.axvline(edge, color="0.6", lw=0.6, ls=":")
        ax.set_xlabel(r"centre height $x/d$")
        ax.set_ylabel(label)
        ax.set_xlim(0.0, h)
    axes[0].axhline(0.0, color="0.6", lw=0.6)
    axes[1].axhline(1.0 / 3.0, color="0.6", lw=0.6, ls="--")
    axes[0].legend(fontsize=7, loc="upper right")
    for ax, tag in zip(axes, "ab", strict=True):
        ax.set_title(f"({tag})", loc="left", fontsize=8)
    header = ("source", "series", "quantity", "x", "value", "se")
    text = ("# Orientation across the channel: Brownian chains against local equilibrium\n\n"
            f"Free trimers (model \"free\": no wall hydrodynamics, steric walls; N = {n}, "
            f"H = {h:g} d) in plane Poiseuille flow, Pe = gamma_w / D_r0 on the wall shear "
            "rate. Dots: the steady mean (a) p_x p_y and (b) p_x^2 of the chains in 0.75 d "
            "height bins, bars one standard error (scatter over independent batches of 64). "
            "Lines: the free Smoluchowski solution (Galerkin) of simple shear at the local "
            "Péclet number Pe |1 - 2x/H|, the local-equilibrium limit of a channel wide "
            "against the chain. Dotted: one chain length from each wall, inside which the "
            "walls restrict the orientations and the curves (dashed there) do not apply; the "
            "test suite checks the agreement between them at Pe = 10 within four standard "
            "errors. At Pe = 100 the bins next to the centre average the sharp peak of the "
            "curve (a bin is 0.75 d wide).\n\n")
    text = st.with_runs(text, "chainslit figures poiseuille --out DIR", lines)
    return st.save(fig, out, "poiseuille_orientation", header, rows, text)
