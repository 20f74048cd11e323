"""Fast assembly of the multipole wall blocks: scalar k integrals, then a sparse sum.

The wall part of the Galerkin matrix between target sphere t and source
sphere s (:mod:`chainslit.hydro.multipole`, docs/multipole.md) is

    G_ts[a, b] = sum_k W_k B_n(k) sum_{c, beta} conj(tau_c(k, a)) Omega_{c beta}(k) sigma_beta(k, b),
    W_k = w_k k / (2 pi),   B_n = i^n J_n(k rho_ts) e^{-i n phi_ts},   n = M_a - M_b.

Here sigma_beta (10 "source primitives": E e_x, E q, E t, X e_x, X q for each
wall, E and X the moments of multipole._moments, e_x, q, t the frame
components of the basis vector e_mu) feed the wall solve, Omega (nc x 10,
nc = 10 wall terms for two walls, 5 for one) is that solve, which depends on
k and H only, and tau_c are the target moments the wall terms are projected
on (multipole.wall_source / wall_target written in these primitives).

Every primitive of a basis function of degree l is a height factor times
k^{l + j}, j in {-1, 0, 1} (transformation (ii): (a k)^l / l!, and the x moment
adds degrees l +- 1), times a constant of the basis function.  So

    G_ts[a, b] = sum conj(C^t_{c j}[a]) C^s_{beta j'}[b] I_{c beta}(n, l_a + l_b + j + j'),
    I_{c beta}(n, m) = phase_n sum_k W_k J_n(k rho) k^m p_c(k, x_t) p_beta(k, x_s) Omega_{c beta}(k),

p the factors e^{-k x} (lower wall) or e^{k (x - H)} (upper wall).  The k sums
I are one real matrix product per pair over a few hundred scalar
integrands, and the sum over (a, b) runs over the handful of non-zero
constants of each basis function (compiled).  It is the same sum as the per-k
reference, reordered; tests/hydro/test_wallsum.py checks it to 1e-10.

Units: d = 1 (a = 0.5), eta = 1.  Results are (nb, nb) complex blocks keyed
by the pair (t, s).
"""
import functools
import math

import numpy as np
from numba import njit
from scipy.special import j0, j1, jv

from chainslit.hydro import multipole as mp
from chainslit.hydro.fts import A_RADIUS
from chainslit.hydro.greens import bessel_table

TARGET_TERMS = (("lo", "E", 0), ("lo", "X", 0), ("hi", "E", 0), ("hi", "X", 0),
                ("lo", "E", 1), ("lo", "X", 1), ("hi", "E", 1), ("hi", "X", 1),
                ("lo", "E", 2), ("hi", "E", 2))
"""Wall terms c (two walls): (wall of the height factor, moment, frame component 0 e_x, 1 q, 2 t)."""
TARGET_TERMS_LOWER = (("lo", "E", 0), ("lo", "X", 0), ("lo", "E", 1), ("lo", "X", 1), ("lo", "E", 2))
SMALL_KH = 0.1
"""Below k H = SMALL_KH the two-wall poloidal system is nearly singular (determinant
~ (kH)^4 / 3): the responses to single primitives, summed afterwards, then lose accuracy
(measured at H = 3.5: 8e-12 relative in S with no such nodes, 7e-13 below kH = 0.03,
3e-14 below 0.1, where those nodes use the per-k kernel of the combined moments with a
pivoted solve, as here; a few nodes per call)."""
SOURCE_PRIMS = (("lo", "E", 0), ("lo", "E", 1), ("lo", "E", 2), ("lo", "X", 0), ("lo", "X", 1),
                ("hi", "E", 0), ("hi", "E", 1), ("hi", "E", 2), ("hi", "X", 0), ("hi", "X", 1))
"""Source primitives beta; the lower-wall problem uses the first five."""


@njit(cache=True)
def _reflect(k, h, two_walls, inv, p, out):
    """Wall terms of one source from its primitives p (10,) at wave number k (into out).

    inv: the inverse of multipole.wall_source's 4 x 4 poloidal system at this k
    (two walls; unused for one).

    multipole.wall_source with em e_x = p[0], em q = p[1], em t = p[2],
    xm e_x = p[3], xm q = p[4] (lower wall) and p[5:] the same for the upper.
    """
    q4 = 0.25 / k
    un0 = q4 * (p[0] + k * (p[3] + 1j * p[4]))
    ul0 = q4 * (p[1] + k * (-p[4] + 1j * p[3]))
    ut0 = q4 * 2.0 * p[2]
    if not two_walls:
        c_ = -un0
        d_ = c_ + 1j * ul0
        out[0], out[1], out[2], out[3], out[4] = c_, k * d_, 1j * (d_ - c_), -1j * k * d_, -ut0
        return
    b1x, b1q = h * p[5] - p[8], h * p[6] - p[9]
    unh = q4 * (p[5] + k * (b1x - 1j * b1q))
    ulh = q4 * (p[6] + k * (-b1q - 1j * b1x))
    uth = q4 * 2.0 * p[7]
    e = math.exp(-k * h)
    r = (-un0, 1j * ul0, -unh, 1j * ulh)
    a_ = inv[0, 0] * r[0] + inv[0, 1] * r[1] + inv[0, 2] * r[2] + inv[0, 3] * r[3]
    b_ = inv[1, 0] * r[0] + inv[1, 1] * r[1] + inv[1, 2] * r[2] + inv[1, 3] * r[3]
    c_ = inv[2, 0] * r[0] + inv[2, 1] * r[1] + inv[2, 2] * r[2] + inv[2, 3] * r[3]
    d_ = inv[3, 0] * r[0] + inv[3, 1] * r[1] + inv[3, 2] * r[2] + inv[3, 3] * r[3]
    den = 1.0 - e * e
    out[0], out[1], out[2], out[3] = c_, k * d_, a_, k * b_
    out[4], out[5], out[6], out[7] = 1j * (d_ - c_), -1j * k * d_, 1j * (a_ + b_), 1j * k * b_
    out[8], out[9] = -(ut0 - e * uth) / den, -(uth - e * ut0) / den


@njit(cache=True)
def _poloidal_inverse(K, out):
    """Inverse of multipole.wall_source's poloidal matrix at K = kH (into out (4, 4)):
    the closed-form adjugate over the determinant (E^2 - 1 - 2EK)(E^2 - 1 + 2EK), E = e^{-K}
    (no allocation; used for kH >= SMALL_KH, where it is well conditioned)."""
    E = math.exp(-K)
    E2 = E * E
    m1 = math.expm1(-2.0 * K)
    g = m1 + 2.0 * K
    det = (m1 - 2.0 * E * K) * (m1 + 2.0 * E * K)
    out[0, 0], out[0, 1] = E * (m1 - 2.0 * K * K - 2.0 * K), -2.0 * E * K * K
    out[0, 2], out[0, 3] = K * (E2 + 1.0) - m1, K * m1
    out[1, 0], out[1, 1] = -E * (m1 - 2.0 * K), E * g
    out[1, 2], out[1, 3] = -2.0 * E2 * K + m1, -g - 2.0 * K * m1
    out[2, 0], out[2, 1] = -2.0 * E2 * K * K + 2.0 * E2 * K - m1, 2.0 * E2 * K * K
    out[2, 2], out[2, 3] = -E * (K * (E2 + 1.0) - m1), -E * K * m1
    out[3, 0], out[3, 1] = 2.0 * E2 * K - m1, -g - 2.0 * K * m1
    out[3, 2], out[3, 3] = E * (m1 - 2.0 * K), E * g
    for r in range(4):
        for c in range(4):
            out[r, c] /= det


@njit(cache=True)
def wall_response(k, h, two_walls):
    """Omega (nk, nc, 10): the wall solve per k, column beta the response to primitive beta."""
    nc = 10 if two_walls else 5
    npr = 10 if two_walls else 5
    om = np.zeros((k.size, nc, 10), dtype=np.complex128)
    p = np.zeros(10, dtype=np.complex128)
    out = np.zeros(nc, dtype=np.complex128)
    inv = np.zeros((k.size, 4, 4))
    if two_walls:
        for j in range(k.size):
            _poloidal_inverse(k[j] * h, inv[j])
    for j in range(k.size):
        for b in range(npr):
            p[:] = 0.0
            p[b] = 1.0
            _reflect(k[j], h, two_walls, inv[j], p, out)
            om[j, :, b] = out
    return om


@njit(cache=True)
def _drives(k, h, two_walls, out):
    """The wall data each primitive beta drives, into out (10, 6): rows beta, columns
    (u_n, u_l, u_t at the lower wall, the same at the upper) of :func:`_reflect`, per unit
    primitive (its linear map written out)."""
    q4 = 0.25 / k
    qk = q4 * k
    out[:, :] = 0.0
    out[0, 0] = q4
    out[1, 1] = q4
    out[2, 2] = 2.0 * q4
    out[3, 0], out[3, 1] = qk, 1j * qk
    out[4, 0], out[4, 1] = 1j * qk, -qk
    if two_walls:
        out[5, 3], out[5, 4] = q4 + qk * h, -1j * qk * h
        out[6, 3], out[6, 4] = -1j * qk * h, q4 - qk * h
        out[7, 5] = 2.0 * q4
        out[8, 3], out[8, 4] = -qk, 1j * qk
        out[9, 3], out[9, 4] = 1j * qk, qk


@njit(cache=True)
def wall_response_columns(k, h, two_walls, rows, cols):
    """The entries (rows[i], cols[i]) of :func:`wall_response` at each k: (nk, len(rows)),
    without the full (nk, nc, 10) array (the couplings a block sum needs).  The same
    linear maps as :func:`_reflect`, applied to all primitives at once per k."""
    nsel = rows.size
    res = np.empty((k.size, nsel), dtype=np.complex128)
    nc = 10 if two_walls else 5
    npr = 10 if two_walls else 5
    full = np.zeros((nc, 10), dtype=np.complex128)
    dr = np.zeros((10, 6), dtype=np.complex128)
    inv = np.zeros((4, 4))
    for j in range(k.size):
        kk = k[j]
        _drives(kk, h, two_walls, dr)
        if two_walls:
            _poloidal_inverse(kk * h, inv)
            e = math.exp(-kk * h)
            den = 1.0 - e * e
        for b in range(npr):
            un0, ul0, ut0 = dr[b, 0], dr[b, 1], dr[b, 2]
            if not two_walls:
                c_ = -un0
                d_ = c_ + 1j * ul0
                full[0, b], full[1, b], full[2, b] = c_, kk * d_, 1j * (d_ - c_)
                full[3, b], full[4, b] = -1j * kk * d_, -ut0
                continue
            unh, ulh, uth = dr[b, 3], dr[b, 4], dr[b, 5]
            r0, r1, r2, r3 = -un0, 1j * ul0, -unh, 1j * ulh
            a_ = inv[0, 0] * r0 + inv[0, 1] * r1 + inv[0, 2] * r2 + inv[0, 3] * r3
            b_ = inv[1, 0] * r0 + inv[1, 1] * r1 + inv[1, 2] * r2 + inv[1, 3] * r3
            c_ = inv[2, 0] * r0 + inv[2, 1] * r1 + inv[2, 2] * r2 + inv[2, 3] * r3
            d_ = inv[3, 0] * r0 + inv[3, 1] * r1 + inv[3, 2] * r2 + inv[3, 3] * r3
            full[0, b], full[1, b], full[2, b], full[3, b] = c_, kk * d_, a_, kk * b_
            full[4, b], full[5, b] = 1j * (d_ - c_), -1j * kk * d_
            full[6, b], full[7, b] = 1j * (a_ + b_), 1j * kk * b_
            full[8, b], full[9, b] = -(ut0 - e * uth) / den, -(uth - e * ut0) / den
        for i in range(nsel):
            res[j, i] = full[rows[i], cols[i]]
    return res


@njit(cache=True)
def _moments_at(k, xc, h, s, lv, fact, c, dp, dm, a):
    """multipole._moments for one k and both kinds: (E (nb,), X (nb,)) of wall side s."""
    nb = lv.size
    e = np.empty(nb, dtype=np.complex128)
    xr = np.empty(nb, dtype=np.complex128)
    pref = math.exp(-k * xc) if s < 0 else math.exp(k * (xc - h))
    ak = a * k
    for b in range(nb):
        lb = lv[b]
        eb = a * a * ak ** lb / fact[lb] * c[b]
        xb = a ** 3 * ak ** (lb + 1) / fact[lb + 1] * dp[b]
        if lb > 0:
            xb += a ** 3 * ak ** (lb - 1) / fact[lb - 1] * dm[b]
        e[b] = pref * eb
        xr[b] = pref * (xc * eb + xb)
    return e, xr


@njit(cache=True)
def small_k_fields(k, x, h, a, lv, fact, cm, cp, dpm, dpp, dmm, dmp, ex, qc, tc):
    """multipole.wall_source and wall_target (two walls) at a few k nodes, compiled:
    (W (nk, 10, nb), T (nk, nb, 10)) of a sphere at height x.  The poloidal 4 x 4 system
    is solved per k with partial pivoting on the combined moments, as in the reference
    (these are the nodes with kH < SMALL_KH, where it is nearly singular)."""
    nb = lv.size
    w = np.zeros((k.size, 10, nb), dtype=np.complex128)
    t = np.zeros((k.size, nb, 10), dtype=np.complex128)
    mat = np.zeros((4, 4), dtype=np.complex128)
    rhs = np.zeros((4, nb), dtype=np.complex128)
    for j in range(k.size):
        kk = k[j]
        em, xm = _moments_at(kk, x, h, -1, lv, fact, cm, dpm, dmm, a)
        ep, xp = _moments_at(kk, x, h, 1, lv, fact, cp, dpp, dmp, a)
        q4 = 1.0 / (4.0 * kk)
        e = math.exp(-kk * h)
        kh = kk * h
        mat[0, 0], mat[0, 1], mat[0, 2], mat[0, 3] = e, 0.0, 1.0, 0.0
        mat[1, 0], mat[1, 1], mat[1, 2], mat[1, 3] = e, e, -1.0, 1.0
        mat[2, 0], mat[2, 1], mat[2, 2], mat[2, 3] = 1.0, kh, e, kh * e
        mat[3, 0], mat[3, 1], mat[3, 2], mat[3, 3] = 1.0, 1.0 + kh, -e, e * (1.0 - kh)
        for b in range(nb):
            b1 = h * ep[b] - xp[b]
            rhs[0, b] = -q4 * (em[b] * ex[b] + kk * xm[b] * (ex[b] + 1j * qc[b]))
            rhs[1, b] = 1j * q4 * (em[b] * qc[b] + kk * xm[b] * (-qc[b] + 1j * ex[b]))
            rhs[2, b] = -q4 * (ep[b] * ex[b] + kk * b1 * (ex[b] - 1j * qc[b]))
            rhs[3, b] = 1j * q4 * (ep[b] * qc[b] + kk * b1 * (-qc[b] - 1j * ex[b]))
        sol = np.linalg.solve(mat, rhs)
        den = 1.0 - e * e
        for b in range(nb):
            a_, b_, c_, d_ = sol[0, b], sol[1, b], sol[2, b], sol[3, b]
            ut0 = q4 * 2.0 * em[b] * tc[b]
            uth = q4 * 2.0 * ep[b] * tc[b]
            w[j, 0, b], w[j, 1, b], w[j, 2, b], w[j, 3, b] = c_, kk * d_, a_, kk * b_
            w[j, 4, b], w[j, 5, b] = 1j * (d_ - c_), -1j * kk * d_
            w[j, 6, b], w[j, 7, b] = 1j * (a_ + b_), 1j * kk * b_
            w[j, 8, b], w[j, 9, b] = -(ut0 - e * uth) / den, -(uth - e * ut0) / den
            ce, cq, ct = np.conj(ex[b]), np.conj(qc[b]), np.conj(tc[b])
            tm, tx, tp, txp = np.conj(em[b]), np.conj(xm[b]), np.conj(ep[b]), np.conj(xp[b])
            t[j, b, 0], t[j, b, 1], t[j, b, 2], t[j, b, 3] = tm * ce, tx * ce, tp * ce, txp * ce
            t[j, b, 4], t[j, b, 5], t[j, b, 6], t[j, b, 7] = tm * cq, tx * cq, tp * cq, txp * cq
            t[j, b, 8], t[j, b, 9] = tm * ct, tp * ct
    return w, t


def _small_fields(bt, k, x, h, a):
    """(source W, target T) of a sphere at height x on the small-k nodes (compiled)."""
    c = bt["consts"]
    return small_k_fields(np.ascontiguousarray(k), float(x), float(h), float(a), bt["lvals"],
                          c["fact"], c["c-"], c["c+"], c["dp-"], c["dp+"], c["dm-"], c["dm+"],
                          *bt["frame"])


@functools.lru_cache(maxsize=64)
def basis_tables(deg):
    """Sphere-independent constants of the all-sector basis of degree ``deg``:
    labels' sector and degree, frame components (e_x, q, t) at q-angle 0 and
    the wall moments' constants c, d_plus, d_minus of multipole.basis_data."""
    sd = mp.basis_data(deg)
    lv = sd["lvals"].astype(np.int64)
    consts = {"fact": np.array([math.factorial(j) for j in range(int(lv.max()) + 2)], dtype=float)}
    for s, tag in ((-1, "-"), (1, "+")):
        consts["c" + tag] = np.ascontiguousarray(sd["c"][s], dtype=complex)
        consts["dp" + tag] = np.ascontiguousarray(sd["d_plus"][s], dtype=complex)
        consts["dm" + tag] = np.ascontiguousarray(sd["d_minus"][s], dtype=complex)
    return {"sd": sd, "sector": sd["sector"].astype(np.int64), "lvals": lv, "consts": consts,
            "frame": np.stack([np.asarray(v, dtype=complex) for v in mp._frame(sd)])}


def coefficients(bt, x, terms, a=A_RADIUS, scaled=True):
    """C[b, i, j + 1] (nb, len(terms), 3): the primitive ``terms[i]`` of basis function b
    of a sphere at height x is p(k, x) sum_j k^{l_b + j} C[b, i, j + 1].

    ``scaled=False`` leaves out the factors a^l / l! (the unit-sphere constants only,
    all of order one: what decides which entries vanish)."""
    sd, lv, frame = bt["sd"], bt["lvals"], bt["frame"]
    if scaled:
        fact = np.array([math.factorial(j) for j in range(int(lv.max()) + 2)], dtype=float)
        e0 = a ** (2 + lv) / fact[lv]
        ep1 = a ** (4 + lv) / fact[lv + 1]
        em1 = np.where(lv > 0, a ** (2 + lv) / fact[np.maximum(lv - 1, 0)], 0.0)
    else:
        e0, ep1, em1 = np.ones(lv.size), np.ones(lv.size), (lv > 0).astype(float)
    out = np.zeros((len(lv), len(terms), 3), dtype=complex)
    for i, (wall, kind, comp) in enumerate(terms):
        s = -1 if wall == "lo" else 1
        f = frame[comp]
        if kind == "E":
            out[:, i, 1] = e0 * sd["c"][s] * f
        else:
            out[:, i, 1] = x * e0 * sd["c"][s] * f
            out[:, i, 2] = ep1 * sd["d_plus"][s] * f
            out[:, i, 0] = em1 * sd["d_minus"][s] * f
    return out


@functools.lru_cache(maxsize=64)
def _pattern(deg, terms, a):
    """Structural non-zeros of :func:`coefficients` per basis function, in the order
    _assemble expects: (term (nb, width), power (nb, width), count (nb,), v0, slope),
    the entry u < count[b] of basis function b being the constant of primitive
    ``terms[term]`` and power k^(l_b + power - 1); padded with zeros.  The constants
    are affine in the height: v0 + x slope.  Zeros are decided on the unit-sphere
    constants (order one; quadrature zeros ~1e-16), not on the scaled ones, which
    fall like a^l / l! with the degree."""
    bt = basis_tables(deg)
    nb = len(bt["lvals"])
    c0, c1 = (coefficients(bt, xv, terms, a).reshape(nb, -1) for xv in (0.0, 1.0))
    nz = np.abs(coefficients(bt, 1.0, terms, a, scaled=False).reshape(nb, -1)) > 1e-12
    width = max(1, int(nz.sum(1).max()))
    idx = np.zeros((nb, width), dtype=np.int64)
    count = nz.sum(1).astype(np.int64)
    for b in range(nb):
        idx[b, :count[b]] = np.flatnonzero(nz[b])
    pad = np.arange(width)[None, :] >= count[:, None]
    v0 = np.where(pad, 0.0, np.take_along_axis(c0, idx, 1))
    v1 = np.where(pad, 0.0, np.take_along_axis(c1, idx, 1))
    return idx // 3, idx % 3, count, v0, v1 - v0


def _sparse(deg, x, terms, a):
    """(term, power, count, value (nb, width)) of the non-zero constants at height x
    (:func:`_pattern`)."""
    term, power, count, v0, slope = _pattern(deg, terms, a)
    return term, power, count, v0 + x * slope


@njit(cache=True)
def _assemble(integrals, cb_index, phase, n0, sec, lv, t_term, t_pow, t_count, t_val,
              s_term, s_pow, s_count, s_val, nsrc, out):
    """out[a, b] += phase[n - n0] sum conj(Ct) Cs I[|n|, m, (c, beta)] over the non-zero
    constants, n = M_a - M_b, m = l_a + l_b + j_t + j_s (powers j - 1 in -1, 0, 1).

    integrals (n_orders, n_m, n_cb) for the orders |n| = 0, 1, ... (J_{-n} = (-1)^n J_n:
    the sign is in phase), phase for the orders n0, n0 + 1, ... (outside them the Bessel
    factor vanishes); (c, beta) -> cb_index[c nsrc + beta] (-1: no coupling)."""
    nb = sec.size
    nterm = cb_index.size // nsrc
    col = np.empty((nterm, nb, s_term.shape[1]), dtype=np.int64)   # column of (c, beta_bv)
    for c in range(nterm):
        for b in range(nb):
            for v in range(s_count[b]):
                col[c, b, v] = cb_index[c * nsrc + s_term[b, v]]
    for a in range(nb):
        for u in range(t_count[a]):
            tv = np.conj(t_val[a, u])
            cu = t_term[a, u]
            ma = lv[a] + t_pow[a, u] - 2
            for b in range(nb):
                o = sec[a] - sec[b]
                if o - n0 < 0 or o - n0 >= phase.size:
                    continue
                n = abs(o)
                mb = ma + lv[b]
                inner = 0.0 + 0.0j
                for v in range(s_count[b]):
                    cc = col[cu, b, v]
                    if cc >= 0:
                        inner += s_val[b, v] * integrals[n, mb + s_pow[b, v], cc]
                out[a, b] += phase[o - n0] * (tv * inner)


@functools.lru_cache(maxsize=2)
def _couplings(two):
    """(cb, cb_index): the flat (c, beta) entries of wall_response that are not identically
    zero (read off at generic k and H, where no entry vanishes by accident; an entry
    kept that vanishes at some k only costs a zero) and their column index (-1: none)."""
    nsrc = len(SOURCE_PRIMS) if two else 5
    om = wall_response(np.array([0.37, 1.3, 4.1]), 2.7 if two else 0.0, two)[:, :, :nsrc]
    cb = np.flatnonzero(np.abs(om).max(0).ravel() > 0)
    cb_index = np.full(om.shape[1] * om.shape[2], -1, dtype=np.int64)
    cb_index[cb] = np.arange(cb.size)
    return cb, cb_index


@functools.lru_cache(maxsize=2)
def _combo(two):
    """2 sigma_t + sigma_s for each coupling (c, beta) present: which walls' height factors
    (0 lower, 1 upper) multiply it (:func:`_pair_columns`)."""
    tterms, sprims = (TARGET_TERMS, SOURCE_PRIMS) if two else (TARGET_TERMS_LOWER,
                                                              SOURCE_PRIMS[:5])
    cb, _ = _couplings(two)
    wall_t = np.array([w == "hi" for w, _, _ in tterms], dtype=np.int64)
    wall_s = np.array([w == "hi" for w, _, _ in sprims], dtype=np.int64)
    return 2 * wall_t[cb // len(sprims)] + wall_s[cb % len(sprims)]


@njit(cache=True)
def _pair_columns(k, xt, xs, h, combo, omega, q):
    """q[j, g n_cb + i] = p_t p_s Omega_i(k_j) for pair g (heights xt[g], xs[g]): the
    wall response of each coupling times the height factors p(k, x) of its target and
    source walls, e^{-k x} (lower) or e^{k (x - h)} (upper; 0 for one wall, h = inf)."""
    ncb = combo.size
    prod = np.empty(4)
    for g in range(xt.size):
        for j in range(k.size):
            kk = k[j]
            lt, ut = math.exp(-kk * xt[g]), math.exp(kk * (xt[g] - h))
            ls, us = math.exp(-kk * xs[g]), math.exp(kk * (xs[g] - h))
            prod[0], prod[1], prod[2], prod[3] = lt * ls, lt * us, ut * ls, ut * us
            for i in range(ncb):
                q[j, g * ncb + i] = prod[combo[i]] * omega[j, i]


def bessel_weighted_sum(sd, k, wk, kern, rv):
    """sum_k w_k k/(2 pi) B_n(k) kern[k, a, b], n = M_a - M_b: the per-k reference sum of one
    pair with lateral offset rv (y, z) (J_n(0) = delta_n0 for rv = 0): (nb, nb)."""
    wt = wk * k / (2.0 * math.pi)
    n = sd["sector"][:, None] - sd["sector"][None, :]
    rho = float(np.hypot(*rv))
    if rho == 0.0:
        return np.einsum("k,kab->ab", wt, kern) * (n == 0)
    orders = np.arange(int(n.min()), int(n.max()) + 1)
    fac = (1j ** orders) * np.exp(-1j * orders * math.atan2(rv[1], rv[0]))
    bes = jv(orders[None, :], k[:, None] * rho) * fac[None, :] * wt[:, None]
    return np.einsum("kab,kab->ab", bes[:, n - orders[0]], kern)


@njit(cache=True)
def _direct_sum(tf, sf, wt, bes, phase, n0, sec, out):
    """out[a, b] += sum_k wt_k B_n(k) sum_c T[k, a, c] W[k, c, b], n = M_a - M_b, with
    B_n = phase[n - n0] bes[|n|, k] (J_{-n} = (-1)^n J_n is in phase): the per-k reference
    sum of bessel_weighted_sum on the nodes of one pair; zero field entries (the e_mu
    components that vanish) are skipped."""
    nb = sec.size
    nord = phase.size
    f = np.empty(nord, dtype=np.complex128)
    for j in range(wt.size):
        for o in range(nord):
            f[o] = wt[j] * bes[abs(o + n0), j] * phase[o]
        for a in range(nb):
            for c in range(tf.shape[2]):
                tv = tf[j, a, c]
                if tv == 0:
                    continue
                for b in range(nb):
                    o = sec[a] - sec[b] - n0
                    if 0 <= o < nord:
                        out[a, b] += f[o] * tv * sf[j, c, b]


def _direct_part(sd, k, wk, fields, group, centres):
    """Blocks from the k nodes with kH < SMALL_KH by the per-k reference kernel
    (multipole.wall_source / wall_target, Bessel weight per entry): {(t, s): (nb, nb)}.
    fields[i] = (source, target) of sphere i on these nodes."""
    nb = len(sd["labels"])
    out = {pair: np.zeros((nb, nb), dtype=complex) for pair in group}
    if k.size == 0:
        return out
    sec = sd["sector"].astype(np.int64)
    nmax = int(sec.max() - sec.min())
    wt = wk * k / (2.0 * math.pi)
    for t, s in group:
        rv = centres[t, 1:] - centres[s, 1:]
        rho = float(np.hypot(*rv))
        if rho == 0.0:                                   # J_n(0) = delta_n0
            orders, bes = np.zeros(1, dtype=np.int64), np.ones((1, k.size))
        else:
            orders = np.arange(-nmax, nmax + 1)
            z = np.ascontiguousarray(k * rho)
            bes = bessel_table(nmax, z, j0(z), j1(z))
        phase = ((1j ** orders) * np.exp(-1j * orders * math.atan2(rv[1], rv[0]))
                 * np.where(orders < 0, (-1.0) ** np.abs(orders), 1.0))
        _direct_sum(fields[t][1], fields[s][0], wt, bes, phase, int(orders[0]), sec,
                    out[(t, s)])
    return out


def _pair_groups(centres, h, pairs):
    """Pairs grouped by lateral distance (rounded to 1e-12): {rho: ([pairs], s_min)}, s_min
    the group's slowest wall-term decay length (the k rule of the group)."""
    groups = {}
    for t, s in pairs:
        rv = centres[t, 1:] - centres[s, 1:]
        rho = round(float(np.hypot(*rv)), 12)
        xs = centres[t, 0] + centres[s, 0]
        # slowest decay of the pair's wall terms: e^{-k(x_t + x_s)}, e^{-k(2h - x_t - x_s)}
        # and the cross terms e^{-k(h -+ (x_t - x_s))}
        img = min(xs, 2.0 * h - xs, h - abs(centres[t, 0] - centres[s, 0])) \
            if math.isfinite(h) else xs
        pr, smin = groups.get(rho, ([], math.inf))
        groups[rho] = ([*pr, (t, s)], min(smin, img))
    return groups


def wall_blocks(deg, centres, h, pairs, a=A_RADIUS, tol_scale=1.0):
    """Wall-reflection Galerkin blocks {(t, s): (nb, nb)} for sphere pairs of one chain.

    The per-k reference is multipole.wall_kernel summed with the Bessel
    angular factor over multipole.k_rule.  Here each group of pairs at one
    lateral distance rho gets its own k rule (multipole.k_rule with the group's
    smallest image distance and rho), which is how the k integrand of those
    pairs decays and oscillates.  h finite: two walls at 0 and h; h = inf:
    the lower wall only.
    """
    bt = basis_tables(deg)
    sec, lv = bt["sector"], bt["lvals"]
    centres = np.asarray(centres, dtype=float)
    x = centres[:, 0]
    two = math.isfinite(h)
    tterms = TARGET_TERMS if two else TARGET_TERMS_LOWER
    sprims = SOURCE_PRIMS if two else SOURCE_PRIMS[:5]
    nmax = int(sec.max() - sec.min())
    mpow = np.arange(0, 2 * deg + 3)        # m = l_a + l_b + j + j' >= 0 (j = -1 needs l >= 1)
    used = sorted({i for pair in pairs for i in pair})
    consts = {i: (_sparse(deg, x[i], tterms, a), _sparse(deg, x[i], sprims, a)) for i in used}
    sd = bt["sd"]
    rules = {}
    for rho, (group, s_min) in _pair_groups(centres, h, pairs).items():
        k, wk = mp.k_rule(s_min, h, deg, rho, tol_scale)
        small = k * h < SMALL_KH if two else np.zeros(k.size, dtype=bool)
        rules[rho] = (group, k, wk, small)
    # the few small-k nodes of all groups: each sphere's per-k fields once, on their union
    k_small = np.concatenate([r[1][r[3]] for r in rules.values()])
    fields = {i: _small_fields(bt, k_small, x[i], h, a) for i in used} if k_small.size else {}
    out, lo = {}, 0
    for rho, (group, k, wk, small) in rules.items():
        m_small = int(small.sum())
        part = {i: (f[0][lo:lo + m_small], f[1][lo:lo + m_small]) for i, f in fields.items()}
        near = _direct_part(sd, k[small], wk[small], part, group, centres)
        lo += m_small
        k, wk = k[~small], wk[~small]
        if k.size == 0:
            out.update(near)
            continue
        kpow = np.empty((mpow.size, k.size))                       # W_k k^m, (n_m, nk)
        kpow[0] = wk * k / (2.0 * math.pi)
        for m in range(1, mpow.size):
            np.multiply(kpow[m - 1], k, out=kpow[m])
        cb, cb_index = _couplings(two)                               # couplings (c, beta) present
        omega = wall_response_columns(k, float(h) if two else 0.0, two, cb // len(sprims),
                                      cb % len(sprims))
        if rho == 0.0:                                   # J_n(0) = delta_n0
            orders = np.zeros(1, dtype=np.int64)
            bes = np.ones((1, len(k)))
        else:                          # the k sums for n >= 0; n < 0 by J_{-n} = (-1)^n J_n
            orders = np.arange(-nmax, nmax + 1)
            z = k * rho
            bes = bessel_table(nmax, z, j0(z), j1(z))
        v = (bes[:, None, :] * kpow[None, :, :]).reshape(-1, len(k))          # (n n_m, nk)
        nsrc = len(sprims)
        # height factors: which wall each term's factor belongs to, 2 sigma_t + sigma_s per (c, beta)
        combo = _combo(two)
        q = np.empty((len(k), len(group) * cb.size), dtype=complex)
        gt = np.array([x[t] for t, _ in group])
        gs = np.array([x[s] for _, s in group])
        _pair_columns(k, gt, gs, float(h) if two else math.inf, combo, omega, q)
        # one real product for real and imaginary parts (columns interleaved by the view)
        ints = (v @ q.view(np.float64)).view(complex).reshape(
            len(bes), len(mpow), len(group), cb.size)
        for g, (t, s) in enumerate(group):
            tc = consts[t][0]
            sc = consts[s][1]
            if rho == 0.0:
                phase = np.ones(1, dtype=complex)
            else:
                rv = centres[t, 1:] - centres[s, 1:]
                phase = (1j ** orders) * np.exp(-1j * orders * math.atan2(rv[1], rv[0])) \
                    * np.where(orders < 0, (-1.0) ** np.abs(orders), 1.0)
            blk = near[(t, s)]
            _assemble(np.ascontiguousarray(ints[:, :, g]), cb_index, phase, int(orders[0]), sec,
                      lv, *tc, *sc, nsrc, blk)
            out[(t, s)] = blk
    return out
