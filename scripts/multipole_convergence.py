#!/usr/bin/env python
"""Convergence of "slit-multipole" in the multipole order L, and its cost per evaluation.

    python scripts/multipole_convergence.py --out /tmp/mpconv           # full run (~2 min)
    python scripts/multipole_convergence.py --out /tmp/mpx --extra 1    # chain references one order higher
    python scripts/multipole_convergence.py --out /tmp/mpq --quick      # L <= 5, N = 2, 5

Three measurements, each written as CSV + PNG (the data beside every figure)
and collected in ``summary.md``:

1. Free-space touching doublet (N = 2, h = inf), L = 2..10, against the exact
   doublet of chainslit.hydro.pairlub.doublet_resistance_exact (Jeffrey & Onishi 1984,
   Jeffrey 1992; axial drag per sphere 0.64514, Stimson & Jeffery 1926):
   the 11 x 11 doublet resistance Pi^T R_L Pi (Pi = chainslit.hydro.pairlub.doublet_map,
   body frame, axis e_x, origin at the contact point), its named entries, the
   largest entry error normalised as |dR_ij| / sqrt(R_ii R_jj), and the free
   doublet's response in shear (chainslit.chain_response with h = inf) against
   the exact resistance rotated to the lab frame.
   -> doublet_convergence.{csv,png}
2. Chains N = 2..5 in the slit at the paper's configurations (H = 6 midplane,
   p = (theta 90, phi 45) and the bench orientation (theta 80, phi 60); plus
   N = 2, H = 4, x = 2 at the bench orientation): U, Omega, S at L = 2..Lmax,
   the error of each L against the highest L (max over components; U in
   gammadot d, Omega in gammadot, S in S_INF), the relative S_xy error, the
   difference of the two highest L (the reference's own uncertainty) and the
   smallest L within 1e-3 of the reference.
   -> chain_convergence.{csv,png}
3. Cost per evaluation (time.perf_counter) against L for N = 1, 2, 5 (the
   cost benchmark of the README; run first, in a fresh process): one warm-up call at each
   L (it fills the L-dependent caches: basis data, quadrature rules,
   free-space pair blocks; its time is kept as "first call"), then REPEATS or
   more calls at slightly shifted heights x + j 1e-3, so that only the
   configuration-independent caches help, as in a sweep or an orbit (min and
   median reported; the min is the robust figure on a shared machine).
   -> cost_vs_L.{csv,png}

The rigid chain gets no sphere–sphere lubrication in this model (paper
Sec. II A), so for touching spheres convergence in L is algebraic, not
exponential: an error against the highest L computed is a lower bound on the
true error, by about the reference's own uncertainty.
"""
import argparse
import math
import os
import time

import numpy as np
from matplotlib.ticker import MaxNLocator

import chainslit
from chainslit.chain.geometry import S_INF, orientation
from chainslit.chain.orient import E_A, OMEGA_A
from chainslit.chain.registry import chain_system
from chainslit.figures.plotting import finish, pyplot, write_csv
from chainslit.hydro.fts import SYM5, from_sym5, to_sym5
from chainslit.hydro.pairlub import (
    doublet_map,
    doublet_resistance_exact,
    frame_rotation,
    rotation_to,
)
from chainslit.hydro.rigid import rigid_projection, strain_drive

MODEL = "slit-multipole"
A = 0.5
TOL = 1e-3
"""Target relative error ("L for 0.1 %")."""
REPEATS = 3
MAX_REPEATS = 7
"""Warm timings: at least REPEATS calls, more (up to MAX_REPEATS) while they total < 2 s."""

P45 = (90.0, 45.0)
PBENCH = (80.0, 60.0)
"""(theta, phi) in degrees: the flow-gradient plane at 45 deg and the bench orientation."""


def p_of(angles):
    return orientation(math.radians(angles[0]), math.radians(angles[1]))


def chain_configs(quick):
    """(label, N, H, x, (theta, phi), Lmax) of measurement 2."""
    ns = (2, 5) if quick else (2, 3, 4, 5)
    out = []
    for n in ns:
        lmax = 5 if quick else (7 if n <= 3 else 6)
        for ang in (P45, PBENCH):
            out.append((f"N={n} H=6 x=3 p={ang[0]:g}/{ang[1]:g}", n, 6.0, 3.0, ang, lmax))
    out.insert(1, ("N=2 H=4 x=2 p=80/60", 2, 4.0, 2.0, PBENCH, 5 if quick else 7))
    return out


def cost_configs(quick):
    """(N, H, x, (theta, phi), Lmax) of measurement 3 (the benchmark configurations)."""
    if quick:
        return [(1, 4.0, 2.0, PBENCH, 5), (2, 4.0, 2.0, PBENCH, 5), (5, 7.0, 3.5, PBENCH, 5)]
    return [(1, 4.0, 2.0, PBENCH, 10), (2, 4.0, 2.0, PBENCH, 7), (5, 7.0, 3.5, PBENCH, 6)]


# ---------------------------------------------------------------- doublet

def lab_doublet_resistance(res, p):
    """11 x 11 resistance about the contact point, lab frame, of the two spheres of ``res``
    (22 x 22, spheres at -a p and +a p)."""
    offs = np.array([-A * p, A * p])
    pi = np.hstack([rigid_projection(offs), strain_drive(offs, -SYM5)])
    return pi.T @ res @ pi


def doublet_shear(r11):
    """Free doublet (centre at the origin) in the shear v = x e_y from its 11 x 11 resistance.

    (U', Omega') = Y solves R[:6, :6] Y = R[:6, 6:] E5 (force- and torque-free,
    V = (Y, -E5)); S = -from_sym5(R[6:, :6] Y - R[6:, 6:] E5) as in
    chainslit.hydro.rigid.solve_rigid.  Returns (Omega (3,), S (3, 3)).
    """
    e5 = to_sym5(E_A)
    y = np.linalg.solve(r11[:6, :6], r11[:6, 6:] @ e5)
    s5 = r11[6:, :6] @ y - r11[6:, 6:] @ e5
    return y[3:] + OMEGA_A, -from_sym5(s5)


def entry_error(r, ref):
    """max_ij |r_ij - ref_ij| / sqrt(ref_ii ref_jj) (scale-free over the F/T/S blocks)."""
    d = np.sqrt(np.abs(np.diag(ref)))
    return float(np.max(np.abs(r - ref) / np.outer(d, d)))


def doublet_named(r):
    """Named doublet quantities (body frame) from an 11 x 11 resistance."""
    return {
        "axial_drag": r[0, 0] / (2 * 6 * math.pi * A),
        "transverse_drag": r[1, 1] / (2 * 6 * math.pi * A),
        "axial_rotation": r[3, 3] / (2 * 8 * math.pi * A ** 3),
        "broadside_rotation": r[5, 5] / (math.pi * A ** 3),
        "bretherton_B": math.sqrt(2.0) * r[5, 8] / r[5, 5],
    }


DOUBLET_KEYS = ("axial_drag", "transverse_drag", "axial_rotation", "broadside_rotation",
                "bretherton_B")


def run_doublet(out_dir, quick):
    lmax = 6 if quick else 10
    ex_body = doublet_resistance_exact(A)
    ex_named = doublet_named(ex_body)
    shear_p = {f"{a[0]:g}/{a[1]:g}": p_of(a) for a in (P45, PBENCH)}
    shear_ref = {}
    for key, p in shear_p.items():
        t = frame_rotation(rotation_to(p))
        shear_ref[key] = doublet_shear(t @ ex_body @ t.T)
    ex_axis = np.array([1.0, 0.0, 0.0])
    rows, results = [], []
    for L in range(2, lmax + 1):
        t0 = time.perf_counter()
        res, _, _offs, _, _ = chain_system(2, math.inf, 0.0, ex_axis, model=MODEL, L=L)
        r_body = doublet_map(A).T @ res @ doublet_map(A)
        r_body = 0.5 * (r_body + r_body.T)
        t_res = time.perf_counter() - t0
        named = doublet_named(r_body)
        rel = {k: abs(named[k] / ex_named[k] - 1.0) for k in DOUBLET_KEYS}
        e_entry = entry_error(r_body, ex_body)
        shear_err, shear_check = {}, 0.0
        for key, p in shear_p.items():
            resp = chainslit.chain_response(2, math.inf, 0.0, p, model=MODEL, L=L)
            om_ref, s_ref = shear_ref[key]
            shear_err[key] = max(np.max(np.abs(resp.Omega - om_ref)),
                                 np.max(np.abs(resp.S - s_ref)) / S_INF)
            # consistency of this script's lab-frame solve with chainslit.chain_response
            sys_l = chain_system(2, math.inf, 0.0, p, model=MODEL, L=L)
            om_l, s_l = doublet_shear(lab_doublet_resistance(sys_l[0], p))
            shear_check = max(shear_check, np.max(np.abs(om_l - resp.Omega)),
                              np.max(np.abs(s_l - resp.S)) / S_INF)
        row = ([L] + [named[k] for k in DOUBLET_KEYS] + [rel[k] for k in DOUBLET_KEYS]
               + [e_entry] + [shear_err[k] for k in shear_p] + [shear_check, t_res])
        rows.append(row)
        results.append((L, named, rel, e_entry, shear_err, t_res))
        print(f"  doublet L={L:2d}: axial {named['axial_drag']:.6f} transverse "
              f"{named['transverse_drag']:.6f} B {named['bretherton_B']:.5f} "
              f"max entry err {e_entry:.2e} shear err "
              + " ".join(f"{v:.1e}" for v in shear_err.values())
              + f" (self-check {shear_check:.0e}; resistance {t_res:.2f} s)", flush=True)
    header = (["L"] + list(DOUBLET_KEYS) + [f"relerr_{k}" for k in DOUBLET_KEYS]
              + ["max_entry_err"] + [f"shear_err_p{k}" for k in shear_p]
              + ["selfcheck_vs_chain_response", "resistance_seconds"])
    rows.insert(0, ["exact"] + [ex_named[k] for k in DOUBLET_KEYS] + [""] * (len(header) - 6))
    write_csv(os.path.join(out_dir, "doublet_convergence.csv"), header, rows)

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    ls = [r[0] for r in results]
    for k in DOUBLET_KEYS:
        ax.semilogy(ls, [max(r[2][k], 1e-12) for r in results], "o-", label=k, ms=4)
    ax.semilogy(ls, [r[3] for r in results], "ks-", label="max entry |dR_ij|/sqrt(R_ii R_jj)")
    for key in shear_p:
        ax.semilogy(ls, [r[4][key] for r in results], "--", label=f"shear response p={key}")
    ax.axhline(TOL, color="grey", lw=0.8, ls=":")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    finish(fig, ax, os.path.join(out_dir, "doublet_convergence.png"), "multipole order L",
           "relative error vs exact doublet",
           "free touching doublet, slit-multipole vs exact (Jeffrey & Onishi)")
    return ex_named, results, list(shear_p)


# ---------------------------------------------------------------- chains

def flat(resp):
    """U (3), Omega (3), S/S_INF (6 independent components) as one vector."""
    s = resp.S / S_INF
    iu = np.triu_indices(3)
    return np.concatenate([resp.U, resp.Omega, s[iu]])


def run_chains(out_dir, quick, extra=0):
    rows, summary = [], []
    plt = pyplot()
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.5))
    for label, n, h, x, ang, lmax in chain_configs(quick):
        lmax += extra
        p = p_of(ang)
        data = {}
        for L in range(2, lmax + 1):
            t0 = time.perf_counter()
            resp = chainslit.chain_response(n, h, x, p, model=MODEL, L=L)
            dt = time.perf_counter() - t0
            data[L] = (resp, dt)
            print(f"  {label} L={L}: S_xy/S_INF {resp.S[0, 1] / S_INF:.6f} "
                  f"Omega_z {resp.Omega[2]:.6f} ({dt:.2f} s)", flush=True)
        ref = flat(data[lmax][0])
        sxy_ref = data[lmax][0].S[0, 1]
        errs, sxy_errs = {}, {}
        for L in range(2, lmax + 1):
            resp, dt = data[L]
            errs[L] = float(np.max(np.abs(flat(resp) - ref)))
            sxy_errs[L] = abs(resp.S[0, 1] - sxy_ref) / abs(sxy_ref)
            rows.append([label, n, h, x, ang[0], ang[1], L, *resp.U, *resp.Omega,
                         resp.S[0, 0] / S_INF, resp.S[0, 1] / S_INF, resp.S[0, 2] / S_INF,
                         resp.S[1, 1] / S_INF, resp.S[1, 2] / S_INF, resp.S[2, 2] / S_INF,
                         errs[L] if L < lmax else "", sxy_errs[L] if L < lmax else "", dt])
        unc = errs[lmax - 1]
        unc_sxy = sxy_errs[lmax - 1]
        thr_all = TOL * abs(sxy_ref) / S_INF

        def first(err, unc_, thr, lmax=lmax):  # called within this iteration only
            return next((L for L in range(2, lmax) if err[L] + unc_ < thr), None)

        summary.append({"label": label, "lmax": lmax, "sxy": sxy_ref / S_INF, "errs": errs,
                        "sxy_errs": sxy_errs, "unc": unc, "unc_sxy": unc_sxy,
                        "l_sxy": first(sxy_errs, 0.0, TOL),
                        "l_sxy_c": first(sxy_errs, unc_sxy, TOL),
                        "l_all": first(errs, 0.0, thr_all), "l_all_c": first(errs, unc, thr_all)})
        ls = list(range(2, lmax))
        line, = ax[0].semilogy(ls, [errs[L] for L in ls], "o-", ms=4, label=label)
        ax[1].semilogy(ls, [max(sxy_errs[L], 1e-12) for L in ls], "o-", ms=4,
                       color=line.get_color(), label=label)
    header = ["config", "N", "H", "x", "theta_deg", "phi_deg", "L", "Ux", "Uy", "Uz",
              "Omx", "Omy", "Omz", "Sxx/S_INF", "Sxy/S_INF", "Sxz/S_INF", "Syy/S_INF",
              "Syz/S_INF", "Szz/S_INF", "maxerr_vs_Lmax", "relerr_Sxy_vs_Lmax", "seconds"]
    write_csv(os.path.join(out_dir, "chain_convergence.csv"), header, rows)
    ax[0].set_ylabel("max |X_L - X_Lmax|  (U, Omega; S / S_INF)")
    ax[1].set_ylabel("|S_xy(L) - S_xy(Lmax)| / |S_xy(Lmax)|")
    ax[1].axhline(TOL, color="grey", lw=0.8, ls=":")
    for a in ax:
        a.xaxis.set_major_locator(MaxNLocator(integer=True))
        a.set_xlabel("multipole order L")
        a.legend(fontsize=6)
    fig.suptitle("rigid chains in the slit, slit-multipole: error against the highest L")
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "chain_convergence.png"), dpi=120)
    plt.close(fig)
    return summary


# ---------------------------------------------------------------- cost

def run_cost(out_dir, quick):
    rows, series = [], {}
    # one-time process costs (lazy imports, lubrication data) stay out of the first L = 2 call
    chainslit.chain_response(1, 3.0, 1.5, p_of(PBENCH), model=MODEL, L=2)
    for n, h, x, ang, lmax in cost_configs(quick):
        p = p_of(ang)
        for L in range(2, lmax + 1):
            t0 = time.perf_counter()
            chainslit.chain_response(n, h, x, p, model=MODEL, L=L)
            cold = time.perf_counter() - t0
            times, j = [], 0
            while len(times) < REPEATS or (len(times) < MAX_REPEATS and sum(times) < 2.0):
                j += 1
                t0 = time.perf_counter()
                chainslit.chain_response(n, h, x + 1e-3 * j, p, model=MODEL, L=L)
                times.append(time.perf_counter() - t0)
            med, best = float(np.median(times)), min(times)
            rows.append([n, h, x, ang[0], ang[1], L, cold, best, med, max(times), len(times)])
            series.setdefault(n, []).append((L, cold, med, best))
            print(f"  cost N={n} H={h:g} L={L:2d}: first {cold:.3f} s, warm min {best:.3f} s "
                  f"median {med:.3f} s ({len(times)} calls)", flush=True)
    write_csv(os.path.join(out_dir, "cost_vs_L.csv"),
              ["N", "H", "x", "theta_deg", "phi_deg", "L", "first_call_s", "warm_min_s",
               "warm_median_s", "warm_max_s", "warm_calls"], rows)
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 4.2))
    for n, pts in series.items():
        line, = ax.semilogy([q[0] for q in pts], [q[3] for q in pts], "o-",
                            label=f"N={n} warm (min)")
        ax.semilogy([q[0] for q in pts], [q[1] for q in pts], "x:", color=line.get_color(),
                    label=f"N={n} first call")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    finish(fig, ax, os.path.join(out_dir, "cost_vs_L.png"), "multipole order L",
           "seconds per chain_response", "slit-multipole cost per evaluation")
    return series


# ---------------------------------------------------------------- summary

def _fmt(v):
    return "—" if v is None else f"{v:.1e}"


def write_summary(out_dir, doublet, chains, cost, flags, elapsed):
    ex_named, results, shear_keys = doublet
    lines = ["# slit-multipole: convergence in L and cost", "",
             f"Generated by scripts/multipole_convergence.py{flags} "
             f"in {elapsed:.0f} s. Threshold for \"L for 0.1 %\": relative error < {TOL:g}.", "",
             "## 1. Free touching doublet (N = 2, h = inf) vs exact", "",
             "Exact (chainslit.hydro.pairlub.doublet_resistance_exact; axial = Stimson & Jeffery "
             "0.64514): " + ", ".join(f"{k} {ex_named[k]:.5f}" for k in DOUBLET_KEYS) + ".", "",
             "Relative errors (max entry = max |dR_ij| / sqrt(R_ii R_jj) over the 11 x 11 "
             "body-frame resistance; shear = max over Omega and S/S_INF of the free doublet "
             "in shear at p = theta/phi deg):", "",
             "| L | axial | transverse | axial rot. | broadside rot. | B | max entry | "
             + " | ".join(f"shear {k}" for k in shear_keys) + " |",
             "|---" * (7 + len(shear_keys)) + "|"]
    for L, _named, rel, e_entry, shear_err, _ in results:
        lines.append(f"| {L} | " + " | ".join(_fmt(rel[k]) for k in DOUBLET_KEYS)
                     + f" | {_fmt(e_entry)} | "
                     + " | ".join(_fmt(shear_err[k]) for k in shear_keys) + " |")
    first = {k: next((r[0] for r in results if r[2][k] < TOL), None) for k in DOUBLET_KEYS}
    first["max entry"] = next((r[0] for r in results if r[3] < TOL), None)
    for key in shear_keys:
        first[f"shear {key}"] = next((r[0] for r in results if r[4][key] < TOL), None)
    lines += ["", "Smallest L with relative error < 1e-3: "
              + ", ".join(f"{k} L={v}" for k, v in first.items()) + ".",
              "The exact values themselves carry <= 1e-5 (A, C) to <= 1e-4 (G, M) relative "
              "uncertainty (chainslit.hydro.pairlub), which sets the floor at high L.", "",
              "## 2. Chains in the slit: error against the highest L", "",
              "err = max over U, Omega (gammadot units) and S/S_INF of |X_L - X_Lmax|; "
              "rel S_xy = |dS_xy| / |S_xy(Lmax)|.  Reference uncertainty = the same "
              "measure between Lmax - 1 and Lmax.  L(0.1 %) S_xy: rel S_xy < 1e-3; "
              "L(0.1 %) all: err < 1e-3 |S_xy|/S_INF (every component, relative to |S_xy|).",
              ""]
    lmax_all = max(c["lmax"] for c in chains)
    lines.append("| config | S_xy/S_INF (Lmax) | Lmax | "
                 + " | ".join(f"err L={L}" for L in range(2, lmax_all)) + " | ref unc (err) | "
                 "ref unc (rel S_xy) | L(0.1 %) S_xy | L(0.1 %) all |")
    lines.append("|---" * (7 + lmax_all - 2) + "|")
    notes = []
    for c in chains:
        cells = [_fmt(c["errs"][L]) + f" ({c['sxy_errs'][L]:.1e})" if L < c["lmax"] else ""
                 for L in range(2, lmax_all)]

        def judged(lval, lcons, c=c):  # called within this iteration only
            if lval is None:
                return f"> {c['lmax'] - 1}"
            if lcons == lval:
                return str(lval)
            return f"{lval}* (conservative {'> ' + str(c['lmax'] - 1) if lcons is None else lcons})"

        l_sxy = judged(c["l_sxy"], c["l_sxy_c"])
        l_all = judged(c["l_all"], c["l_all_c"])
        if "*" in l_sxy + l_all or ">" in l_sxy + l_all:
            notes.append(c["label"])
        lines.append(f"| {c['label']} | {c['sxy']:.5f} | {c['lmax']} | " + " | ".join(cells)
                     + f" | {c['unc']:.1e} | {c['unc_sxy']:.1e} | {l_sxy} | {l_all} |")
    lines += ["", "Cells: err (rel S_xy).  L(0.1 %) = smallest L < Lmax whose error against "
              "Lmax is below the threshold; * = limited by the reference uncertainty: with "
              "the reference's own error taken as at most its uncertainty (the increments "
              "shrink by ~0.3-0.5 per order here, so the tail beyond Lmax is about 0.5-1 "
              "times the last increment), error + uncertainty does not stay below the "
              "threshold at that L, and the conservative L is the smallest where it does; "
              "'> n' = not reached below Lmax.  Convergence is algebraic (touching spheres, "
              "no sphere–sphere lubrication), so errors against Lmax are lower bounds."
              + (f" Reference-limited: {', '.join(notes)}." if notes else ""), "",
              "## 3. Cost per evaluation (chainslit.chain_response, seconds)", "",
              "Run first, in a fresh process.  first = the first call at that L (fills the "
              "L-dependent caches: basis data, quadrature rules, free-space pair blocks; for "
              "N = 5 the spacing-1 pair block is already cached by N = 2); warm = min "
              "(median) over repeated calls at x + j 1e-3 after it (configuration-dependent "
              "parts recomputed, as in a sweep).  2 CPU cores shared with other work, so "
              "medians are noisy; min is the better cost estimate.  N = 1, 2: H = 4, x = 2; "
              "N = 5: H = 7, x = 3.5; p = theta 80, phi 60.", ""]
    ls_all = sorted({q[0] for pts in cost.values() for q in pts})
    lines.append("| N | " + " | ".join(f"L={L}" for L in ls_all) + " |")
    lines.append("|---" * (1 + len(ls_all)) + "|")
    for n, pts in cost.items():
        by = {q[0]: q for q in pts}
        lines.append(f"| {n} | " + " | ".join(
            f"{by[L][3]:.3f} ({by[L][2]:.3f})" if L in by else "" for L in ls_all) + " |")
    lines.append("| first call | " + " | ".join("" for _ in ls_all) + " |")
    for n, pts in cost.items():
        by = {q[0]: q for q in pts}
        lines.append(f"| {n} | " + " | ".join(
            f"{by[L][1]:.3f}" if L in by else "" for L in ls_all) + " |")
    lines += ["", "Cells: warm min (median); below, the first call.", "",
              "Files: doublet_convergence.{csv,png}, chain_convergence.{csv,png}, "
              "cost_vs_L.{csv,png}."]
    with open(os.path.join(out_dir, "summary.md"), "w") as fh:
        fh.write("\n".join(lines) + "\n")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default="mpconv", help="output directory (created)")
    parser.add_argument("--quick", action="store_true",
                        help="L up to 5 (doublet 6), chains N = 2, 5 only")
    parser.add_argument("--extra", type=int, default=0, metavar="K",
                        help="raise every chain reference order Lmax by K (a better "
                        "reference; default 0: Lmax 7 for N <= 3, 6 for N = 4, 5)")
    args = parser.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    start = time.perf_counter()
    # the cost benchmark runs first, so that its first calls at each L meet cold caches
    print("3. cost per evaluation", flush=True)
    cost = run_cost(args.out, args.quick)
    print("1. free touching doublet", flush=True)
    doublet = run_doublet(args.out, args.quick)
    print("2. chains in the slit", flush=True)
    chains = run_chains(args.out, args.quick, args.extra)
    elapsed = time.perf_counter() - start
    flags = (" --quick" if args.quick else "") + (f" --extra {args.extra}" if args.extra else "")
    write_summary(args.out, doublet, chains, cost, flags, elapsed)
    print(f"wrote {args.out}/summary.md and CSV/PNG in {elapsed:.0f} s", flush=True)


if __name__ == "__main__":
    main()
