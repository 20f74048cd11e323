"""Two-wall FTS wall parts of many spheres at once, on one shared k rule.

:func:`chainslit.hydro.greens.wall_block` integrates one sphere pair over its own
k rule, solving the 4 x 4 poloidal system once per pair and node.  That solve
depends only on (k, H) and on the SOURCE height, and the field side only on
the FIELD height (docs/walls.md §2), so per wave number the local FTS block of
the pair (i, j) factors exactly as

    X_ij(k) = A_i(k) B_j(k)         (poloidal, rank 4; toroidal, rank 2),

A_i the field operator applied to the basis at x_i, B_j the source operator
applied to the solved wall response to a source at x_j.  Here every sphere's
factors are computed once per k, and each pair costs two small products and
its Bessel weights: the same sums as ``wall_block``, reordered.

The shared k rule is the union of the pairs' own rules (greens.k_nodes): at
every k the panel width is the smallest any pair asks for there, so each pair
is integrated on a rule at least as fine as its own, and each pair's sum stops
at its own k_max = 50/s_min.  tests/hydro/test_slitchain.py compares with
``wall_block`` pair by pair.

Units: d = 1 (a = 0.5), eta = 1; blocks follow chainslit.hydro.fts (11 x 11,
V_i = W_ij P_j).
"""
import math

import numpy as np
from numba import njit

from chainslit.hydro import greens
from chainslit.hydro.fts import A_RADIUS, SYM5

KMAX_DECAYS = 50.0     # k_max = KMAX_DECAYS / s_min, as greens.k_nodes
FLOOR, CAP = 0.05, 6.0  # panel-width floor and cap in units of 1/s_min, as greens.k_nodes


@njit(cache=True)
def _union_edges(s_pair, rho_pair, inv_h, tol_scale):
    """Panel edges on [0, max k_max]: at each k the smallest width any pair still
    integrating there asks for (greens._panel_edges' rule, per pair)."""
    kend = 0.0
    for p in range(s_pair.size):
        kend = max(kend, KMAX_DECAYS / s_pair[p])
    edges = [0.0]
    k = 0.0
    while k < kend:
        w = math.inf
        for p in range(s_pair.size):
            s = s_pair[p]
            if k >= KMAX_DECAYS / s:
                continue
            wp = min(max(k, inv_h, FLOOR / s), CAP / s)
            if rho_pair[p] > 0:
                wp = min(wp, 2.0 * math.pi / rho_pair[p])
            w = min(w, wp)
        k = min(k + w / tol_scale, kend)
        edges.append(k)
    return np.array(edges)


# Which of the 11 local components carry an odd number of l (= q-hat) indices:
# U_l, Omega_n, Omega_t, E5_2 (nl), E5_4 (lt).  Under l -> -l the lateral Fourier
# transform of every coupling is real for an even count and imaginary for an odd
# one, so X_rc(k) = i^(sig_r + sig_c) x_rc(k) with x real.
SIG = np.array([0, 1, 0, 1, 0, 1, 0, 0, 1, 0, 1], dtype=np.int64)
N_EVEN, N_ODD = 36, 25  # compact entries: EVEN x EVEN (poloidal), ODD x ODD (toroidal)


@njit(cache=True)
def _part(v, sig):
    """Real amplitude of v = i^sig x."""
    return v.imag if sig == 1 else v.real


@njit(cache=True)
def _pair_harmonics(knodes, weight, nmax, ncut, xs, pi, pj, h, two, a, sym5, levi, even, odd,
                    pol_cols, tor_cols, sig):
    """Harmonics sum_k weight[p, n, k] x_p(k) of every pair's real local block (compact,
    N_EVEN + N_ODD entries): (npair, nmax + 1 <= 5, 61).

    Per k: one 4 x 4 solve for all source spheres, each sphere's field factors
    (6x4 poloidal, 5x2 toroidal) and source factors (4x6, 2x5), then one product
    per pair (greens.wall_harmonics' local block, reordered); orders n > nmax[p]
    are skipped (a pair at rho = 0 has only n = 0)."""
    nk, nsph, npair = knodes.size, xs.size, pi.size
    harm = np.zeros((npair, 5, N_EVEN + N_ODD))
    xl = np.empty(N_EVEN + N_ODD)
    fa = np.empty((nsph, 6, 4))
    fb = np.empty((nsph, 4, 6))
    ta = np.empty((nsph, 5, 2))
    tb = np.empty((nsph, 2, 5))
    data = np.zeros((4, 4, 2), dtype=np.complex128)
    tdat = np.zeros((nsph, 4, 2), dtype=np.complex128)
    phi = np.zeros((5, 4), dtype=np.complex128)
    rhs = np.empty((4, 8 * nsph), dtype=np.complex128)
    tor = np.empty((4, 2))
    ose = np.empty((6, 8), dtype=np.complex128)
    ofe = np.empty((6, 8), dtype=np.complex128)
    oso = np.empty((5, 4), dtype=np.complex128)
    ofo = np.empty((5, 4), dtype=np.complex128)
    cacc = np.empty((4, 6), dtype=np.complex128)
    facc = np.empty(4, dtype=np.complex128)
    for j in range(nk):
        k = knodes[j]
        ik = 1j / k
        opf = greens.fts_operator(k, a, 1.0, sym5, levi)
        ops = greens.fts_operator(k, a, -1.0, sym5, levi)
        for s in range(nsph):
            greens.source_data(k, xs[s], h, 2 if two else 1, data, tdat[s])
            for nd in range(4):
                rhs[:, 8 * s + 2 * nd:8 * s + 2 * nd + 2] = data[nd]
        if two:
            coef = greens.solve_pivoted(greens.slit_matrix(k, h), rhs)  # (4 basis, 8 nsph)
        else:
            # one wall: w_n = (C + D x) e^{-kx}, C = w_n(0), D = (k/i) w_l(0) + k C
            # (greens.wall_jet); the upper-wall basis functions are absent
            coef = np.zeros((4, 8 * nsph), dtype=np.complex128)
            coef[2] = rhs[0]
            coef[3] = rhs[1] / ik + k * rhs[0]
        # the operators on the compact rows/columns (most entries vanish structurally)
        for r in range(6):
            for q in range(8):
                ose[r, q] = ops[even[r], pol_cols[q]]
            for m in range(4):
                ofe[r, 2 * m] = opf[even[r], pol_cols[2 * m]]
                ofe[r, 2 * m + 1] = opf[even[r], pol_cols[2 * m + 1]] * ik   # w_l rows
        for r in range(5):
            for q in range(4):
                oso[r, q] = ops[odd[r], tor_cols[q]]
                ofo[r, q] = opf[odd[r], tor_cols[q]]
        for s in range(nsph):
            cacc[:, :] = 0j
            for r in range(6):
                for q in range(8):
                    v = ose[r, q]
                    if v != 0:
                        for c in range(4):
                            cacc[c, r] += coef[c, 8 * s + q] * v
            for c in range(4):
                for r in range(6):
                    fb[s, c, r] = _part(cacc[c, r], sig[even[r]])
            for w in range(2):
                for r in range(5):
                    acc = 0j
                    for q in range(4):
                        acc += tdat[s, q, w] * oso[r, q]
                    tb[s, w, r] = _part(acc, sig[odd[r]])
            greens.slit_basis(k, xs[s], h, phi)
            # poloidal jet row t: w_n^(m) (t = 2m) or w_l^(m) = (i/k) w_n^(m+1) (t = 2m + 1)
            for r in range(6):
                facc[:] = 0j
                for t in range(8):
                    v = ofe[r, t]
                    if v != 0:
                        row = t // 2 + t % 2
                        for c in range(4):
                            facc[c] += v * phi[row, c]
                for c in range(4):
                    fa[s, r, c] = _part(facc[c], sig[even[r]])
            greens.slit_toroidal(k, xs[s], h, tor)
            for r in range(5):
                a0 = 0j
                a1 = 0j
                for m in range(4):
                    a0 += ofo[r, m] * tor[m, 0]
                    a1 += ofo[r, m] * tor[m, 1]
                ta[s, r, 0] = _part(a0, sig[odd[r]])
                ta[s, r, 1] = _part(a1, sig[odd[r]])
        for p in range(npair):
            if j >= ncut[p]:                   # beyond the pair's own k_max
                continue
            ua, vb, uta, vtb = fa[pi[p]], fb[pj[p]], ta[pi[p]], tb[pj[p]]
            for r in range(6):
                a0, a1, a2, a3 = ua[r, 0], ua[r, 1], ua[r, 2], ua[r, 3]
                for c in range(6):
                    xl[6 * r + c] = a0 * vb[0, c] + a1 * vb[1, c] + a2 * vb[2, c] + a3 * vb[3, c]
            for r in range(5):
                a0, a1 = uta[r, 0], uta[r, 1]
                for c in range(5):
                    xl[N_EVEN + 5 * r + c] = a0 * vtb[0, c] + a1 * vtb[1, c]
            for n in range(nmax[p] + 1):
                f = weight[p, n, j]
                hp = harm[p, n]
                for e in range(N_EVEN + N_ODD):
                    hp[e] += f * xl[e]
    return harm


def _compact_index():
    """(rows, cols) of the compact entries in the 11 x 11 local block."""
    ev, od = greens.EVEN, greens.ODD
    rows = np.concatenate([np.repeat(ev, 6), np.repeat(od, 5)])
    cols = np.concatenate([np.tile(ev, 6), np.tile(od, 5)])
    return rows, cols


def _angular_map():
    """Real matrix (5 * 61, 121): harmonics x_n of the compact entries -> the lab block
    of a pair whose lateral separation points along +y.

    It is greens._angular_sum written as one linear map: the 16-sample angular
    sum is exact (trigonometric degree <= 8 < 16), so a separation at angle
    phi_rho only rotates the result, lab = Rot(phi_rho) Z Rot(phi_rho)^T."""
    rows, cols = _compact_index()
    ph = 1j ** (SIG[rows] + SIG[cols])                       # X = i^(sig_r + sig_c) x
    m = np.zeros((greens.MAX_HARMONIC + 1, rows.size, 11, 11), dtype=complex)
    rots = greens._ROTS
    for t, n in enumerate(greens._HARM):
        sign = -1.0 if n < 0 and (-n) % 2 == 1 else 1.0      # I_{-n} = (-1)^n I_n
        c = sign * greens._HARM_PHASE[:, t]                  # (N_PHI,)
        # sum_j c_j Rot_j[:, r] Rot_j[:, c]^T for each compact entry (r, c)
        m[abs(n)] += np.einsum("j,jar,jbc->rcab", c, rots, rots)[rows, cols] * ph[:, None, None]
    return (m / len(rots)).real.reshape(-1, 121)


ANGULAR = _angular_map()
ROWS, COLS = _compact_index()


def _rot11_batch(phi):
    """Rotations about e_x by phi (m,) acting on the 11 FTS components, (m, 11, 11)."""
    c, s = np.cos(phi), np.sin(phi)
    r3 = np.zeros((phi.size, 3, 3))
    r3[:, 0, 0] = 1.0
    r3[:, 1, 1], r3[:, 1, 2], r3[:, 2, 1], r3[:, 2, 2] = c, -s, s, c
    out = np.zeros((phi.size, 11, 11))
    out[:, :3, :3] = r3
    out[:, 3:6, 3:6] = r3
    # SYM5 components rotate as B_i -> sum_j (B_i : R B_j R^T) B_j
    rr = (r3[:, :, None, :, None] * r3[:, None, :, None, :]).reshape(-1, 9, 9)
    b9 = SYM5.reshape(5, 9)
    out[:, 6:, 6:] = b9 @ rr @ b9.T
    return out


def slit_wall_blocks(centres, h, a=A_RADIUS, tol_scale=1.0):
    """Two-wall FTS wall parts of all sphere pairs, (n, n, 11, 11) real.

    Parameters
    ----------
    centres : (n, 3) sphere centres (d), walls at x = 0 and x = h.
    h : float, wall separation (d), finite.
    a : sphere radius (d); tol_scale >= 1 refines every panel as in greens.k_nodes.

    Returns W with W[i, j] = greens.wall_block(x_i, x_j, y_i - y_j, z_i - z_j, h)
    (V_i = W[i, j] P_j) and W[j, i] = W[i, j]^T (reciprocity).
    """
    centres = np.asarray(centres, dtype=float)
    n = len(centres)
    xs = np.ascontiguousarray(centres[:, 0])
    pi, pj = np.triu_indices(n)
    d = centres[pi] - centres[pj]
    rho = np.hypot(d[:, 1], d[:, 2])
    s_pair = np.minimum(xs[pi] + xs[pj], 2 * h - xs[pi] - xs[pj])
    edges = _union_edges(s_pair, rho, 0.5 / h, float(tol_scale))
    gx, gw = greens._GL12
    lo, hi = edges[:-1, None], edges[1:, None]
    nodes = (0.5 * (hi - lo) * gx + 0.5 * (hi + lo)).ravel()
    wk = (0.5 * (hi - lo) * gw).ravel() * nodes / (2.0 * math.pi)
    # k-sum weights per pair and harmonic: W_k J_n(k rho), cut at the pair's own k_max
    far = rho > 0
    weight = np.zeros((len(pi), greens.MAX_HARMONIC + 1, nodes.size))
    weight[~far, 0] = wk
    if far.any():
        # pairs at one lateral distance (a rigid chain has n - 1 of them, equal to
        # rounding) share their Bessel values; a group spans <= 1e-14 relative
        order = np.argsort(rho[far])
        rs = rho[far][order]
        first = np.concatenate([[True], np.diff(rs) > 1e-14 * rs[1:]])
        group = np.empty(rs.size, dtype=np.int64)
        group[order] = np.cumsum(first) - 1
        z = (rs[first][:, None] * nodes[None, :]).ravel()
        bes = greens.bessel_0_to_4(z).reshape(5, -1, nodes.size)
        weight[far] = bes.transpose(1, 0, 2)[group] * wk
    ncut = np.searchsorted(nodes, KMAX_DECAYS / s_pair, side="right").astype(np.int64)
    nmax = np.where(far, greens.MAX_HARMONIC, 0).astype(np.int64)
    harm = _pair_harmonics(nodes, weight, nmax, ncut, xs, pi.astype(np.int64), pj.astype(np.int64),
                           float(h), True, float(a), SYM5, greens.LEVI, greens.EVEN, greens.ODD,
                           greens.POL_COLS, greens.TOR_COLS, SIG)           # (npair, 5, 61)
    z = (harm.reshape(len(pi), -1) @ ANGULAR).reshape(-1, 11, 11)
    rot = _rot11_batch(np.where(far, np.arctan2(d[:, 2], d[:, 1]), 0.0))
    blk = rot @ z @ np.swapaxes(rot, 1, 2)
    out = np.empty((n, n, 11, 11))
    out[pi, pj] = blk
    out[pj, pi] = np.swapaxes(blk, 1, 2)
    return out


_ONE = np.zeros(1, dtype=np.int64)
LAGUERRE_SELF = 12
"""Gauss–Laguerre points of the single-wall self block: at rho = 0 the integrand is a
polynomial in k times exp(-2 k x); 6 points already reproduce the 24 of greens.wall_block
to rounding at every height (so its degree is <= 11), and 12 are exact to degree 23."""
_LAG12 = tuple(np.asarray(v) for v in greens.roots_laguerre(LAGUERRE_SELF))


def lower_wall_self_block(x, a=A_RADIUS):
    """Single-wall (wall at x = 0) FTS wall part of one sphere at height x, (11, 11) real:
    greens.wall_block(x, x, 0, 0, inf, MODE_LOWER) by the factored sums.

    Only the harmonic n = 0 enters at rho = 0, and the angular average is the first
    block of the fixed map (no rotation)."""
    s = 2.0 * float(x)
    t, w = _LAG12
    nodes = t / s
    weight = np.zeros((1, greens.MAX_HARMONIC + 1, nodes.size))
    weight[0, 0] = w * np.exp(t) / s * nodes / (2.0 * math.pi)
    harm = _pair_harmonics(nodes, weight, _ONE, np.array([nodes.size]), np.array([float(x)]),
                           _ONE, _ONE, math.inf, False, float(a), SYM5, greens.LEVI,
                           greens.EVEN, greens.ODD, greens.POL_COLS, greens.TOR_COLS, SIG)
    return (harm[0, 0] @ ANGULAR[:N_EVEN + N_ODD]).reshape(11, 11)
