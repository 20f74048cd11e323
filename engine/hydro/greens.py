"""Wall part of the Stokes Green's function between two parallel walls, FTS level.

Fourier–Bessel method (docs/walls.md; Liron & Mochon,
J. Eng. Math. 10:287, 1976; Bhattacharya, Blawzdziewicz & Wajnryb, Physica A
356:294, 2005).  Walls at x = 0 and x = H, viscosity 1, lengths in sphere
diameters.  For a lateral wave vector q (k = |q|) and the local frame
(n = e_x, l = q/k, t = n x l) the free-space Stokeslet is

    G0(s) = exp(-k|s|)/(4k) [(1+k|s|) nn + (1-k|s|) ll + 2 tt - i k s (nl + ln)],

s = x - x'.  The wall part W = G - G0 is the homogeneous Stokes flow with
W = -G0 on both walls: toroidal  w_t = -[g_t(0) sinh k(H-x) + g_t(H) sinh kx]/sinh kH,
poloidal w_n = (A + Bx) e^{k(x-H)} + (C + Dx) e^{-kx},  w_l = (i/k) dw_n/dx.

All x and x' derivatives are exact (basis functions are exponentials times
polynomials), so the Faxén-corrected FTS couplings

    field:   U = (1 + a^2 lap/6) u,   Omega = curl u / 2,   E = (1 + a^2 lap/10) sym grad u
    source:  the same operators acting on the source point (symmetric grand mobility)

are assembled per k in the local frame, integrated against J_n(k rho) (n = 0..4)
and rotated to the lab frame (Durlofsky, Brady & Bossis, JFM 180:21, 1987;
Swan & Brady, Phys. Fluids 19:113306, 2007 for the operator forms).

Output blocks follow chainslit.hydro.fts: 11x11 real, V = (U, Omega, -E5) per unit
(F, T, S5) exerted on the fluid.
"""
import functools
import math

import numpy as np
from numba import njit
from scipy.special import j0, j1, roots_laguerre

from chainslit.hydro.fts import A_RADIUS, SYM5

N_PHI = 16  # angular samples: exact for the degree <= 4 trigonometric content
MAX_HARMONIC = 4
LEVI = np.zeros((3, 3, 3))
for _i, _j, _k in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
    LEVI[_i, _j, _k] = 1.0
    LEVI[_i, _k, _j] = -1.0

MODE_SLIT, MODE_LOWER = 0, 1  # two walls; a single wall at x = 0
MIRROR11 = np.array([-1, 1, 1, 1, -1, -1, 1, 1, -1, -1, 1], dtype=float)


@njit(cache=True)
def _dpoly_exp(m, sigma, alpha, beta, xv):
    """m-th derivative of (alpha + beta x) exp(sigma x) divided by exp(sigma x)."""
    val = sigma ** m * (alpha + beta * xv)
    if m > 0:
        val += m * sigma ** (m - 1) * beta
    return val


@njit(cache=True)
def solve_pivoted(m, rhs):
    """m^-1 rhs by Gaussian elimination with partial pivoting: m (n, n) complex, several
    right-hand sides (for the small systems where a LAPACK call costs more than the work)."""
    a = m.copy()
    b = rhs.copy()
    n = a.shape[0]
    for col in range(n):
        piv = col
        best = abs(a[col, col])
        for r in range(col + 1, n):
            if abs(a[r, col]) > best:
                best = abs(a[r, col])
                piv = r
        if piv != col:
            for c in range(n):
                a[col, c], a[piv, c] = a[piv, c], a[col, c]
            for c in range(b.shape[1]):
                b[col, c], b[piv, c] = b[piv, c], b[col, c]
        inv = 1.0 / a[col, col]
        for r in range(col + 1, n):
            f = a[r, col] * inv
            if f != 0:
                for c in range(col, n):
                    a[r, c] -= f * a[col, c]
                for c in range(b.shape[1]):
                    b[r, c] -= f * b[col, c]
    for col in range(n - 1, -1, -1):
        inv = 1.0 / a[col, col]
        for c in range(b.shape[1]):
            acc = b[col, c]
            for q in range(col + 1, n):
                acc -= a[col, q] * b[q, c]
            b[col, c] = acc * inv
    return b


@njit(cache=True)
def source_data(k, xp, h, nwall, data, tdat):
    """Wall data -G0(wall; x') and its x' derivatives, per wall (into data, tdat).

    ``data[nd, row, b]``: rows (w_n, w_l) at x = 0, then at x = h (two walls),
    columns b = n, l of the unit force; ``tdat[nd, wall]`` the toroidal data.
    nd = 0..3 is the order of the x' derivative.  The data are (alpha + beta s)
    exp(-k s), s the distance to the wall (docs/walls.md §1).
    """
    ew0 = math.exp(-k * xp)
    al_nn = 0.25 / k
    al_tt = 0.5 / k
    for nd in range(4):
        # wall 0 (s = x', d/dx' = d/ds): -i k s (x_w - x') = +i k x'
        f_nn = _dpoly_exp(nd, -k, al_nn, 0.25, xp) * ew0
        f_ll = _dpoly_exp(nd, -k, al_nn, -0.25, xp) * ew0
        f_nl = _dpoly_exp(nd, -k, 0.0, 1.0, xp) * ew0 * 0.25j
        f_tt = _dpoly_exp(nd, -k, al_tt, 0.0, xp) * ew0
        data[nd, 0, 0] = -f_nn
        data[nd, 0, 1] = -f_nl
        data[nd, 1, 0] = -f_nl
        data[nd, 1, 1] = -f_ll
        tdat[nd, 0] = -f_tt
        if nwall == 2:
            # wall h (s = h - x', d/dx' = -d/ds): -i k (h - x')
            y = h - xp
            ewh = math.exp(-k * y)
            sg = (-1.0) ** nd
            g_nn = sg * _dpoly_exp(nd, -k, al_nn, 0.25, y) * ewh
            g_ll = sg * _dpoly_exp(nd, -k, al_nn, -0.25, y) * ewh
            g_nl = sg * _dpoly_exp(nd, -k, 0.0, 1.0, y) * ewh * -0.25j
            g_tt = sg * _dpoly_exp(nd, -k, al_tt, 0.0, y) * ewh
            data[nd, 2, 0] = -g_nn
            data[nd, 2, 1] = -g_nl
            data[nd, 3, 0] = -g_nl
            data[nd, 3, 1] = -g_ll
            tdat[nd, 1] = -g_tt


@njit(cache=True)
def slit_matrix(k, h):
    """The 4 x 4 poloidal system: rows (w_n, w_l) at x = 0 and x = h, columns (A, B, C, D)."""
    ik = 1j / k
    ekh = math.exp(-k * h)
    bm = np.zeros((4, 4), dtype=np.complex128)
    bm[0, 0] = ekh
    bm[0, 2] = 1.0
    bm[1, 0] = 1j * ekh
    bm[1, 1] = ik * ekh
    bm[1, 2] = -1j
    bm[1, 3] = ik
    bm[2, 0] = 1.0
    bm[2, 1] = h
    bm[2, 2] = ekh
    bm[2, 3] = h * ekh
    bm[3, 0] = 1j
    bm[3, 1] = 1j * (h + 1.0 / k)
    bm[3, 2] = -1j * ekh
    bm[3, 3] = ik * (1.0 - k * h) * ekh
    return bm


@njit(cache=True)
def slit_basis(k, x, h, phi):
    """x derivatives 0..4 of the poloidal basis (e^{k(x-h)}, x e^{k(x-h)}, e^{-kx}, x e^{-kx})."""
    e1 = math.exp(k * (x - h))
    e2 = math.exp(-k * x)
    for m in range(5):
        phi[m, 0] = _dpoly_exp(m, k, 1.0, 0.0, x) * e1
        phi[m, 1] = _dpoly_exp(m, k, 0.0, 1.0, x) * e1
        phi[m, 2] = _dpoly_exp(m, -k, 1.0, 0.0, x) * e2
        phi[m, 3] = _dpoly_exp(m, -k, 0.0, 1.0, x) * e2


@njit(cache=True)
def slit_toroidal(k, x, h, tor):
    """x derivatives m = 0..3 of sinh k(h-x)/sinh kh and sinh kx/sinh kh: tor[m] = (t1, t2).

    For kh >= 30 written with decaying exponentials only (no overflow).
    """
    u = k * h
    if u < 30.0:
        sh = math.sinh(u)
        even1, even2 = math.sinh(k * (h - x)) / sh, math.sinh(k * x) / sh
        odd1, odd2 = math.cosh(k * (h - x)) / sh, math.cosh(k * x) / sh
    else:
        den = 1.0 - math.exp(-2.0 * u)
        ep = math.exp(-k * x)
        em = math.exp(k * (x - 2.0 * h))
        fp = math.exp(k * (x - h))
        fm = math.exp(-k * (x + h))
        even1, even2 = (ep - em) / den, (fp - fm) / den
        odd1, odd2 = (ep + em) / den, (fp + fm) / den
    km = 1.0
    for m in range(4):
        if m % 2 == 0:
            tor[m, 0], tor[m, 1] = even1 * km, even2 * km
        else:
            tor[m, 0], tor[m, 1] = -odd1 * km, odd2 * km
        km *= k


@njit(cache=True)
def wall_jet(k, x, xp, h, mode):
    """Derivatives d^m/dx^m d^n/dx'^n of the wall part W(k; x, x'), m, n = 0..3.

    Parameters
    ----------
    k : float, lateral wavenumber (1/d), > 0.
    x, xp : float, field and source heights (d).
    h : float, wall separation (d); ignored for ``mode == MODE_LOWER``.
    mode : int, MODE_SLIT (walls at 0 and h) or MODE_LOWER (one wall at 0).

    Returns
    -------
    jet : complex (4, 4, 3, 3), jet[m, n, a, b] in the local frame (n, l, t),
        units 1/(eta k) * k^(m+n) -- the Fourier amplitude of W per unit force.
    """
    jet = np.zeros((4, 4, 3, 3), dtype=np.complex128)
    ik = 1j / k
    nwall = 1 if mode == MODE_LOWER else 2
    data = np.zeros((4, 4, 2), dtype=np.complex128)  # [n_deriv, row, col b]
    tdat = np.zeros((4, 2), dtype=np.complex128)     # toroidal data per wall
    source_data(k, xp, h, nwall, data, tdat)
    if nwall == 2:
        phi = np.zeros((5, 4), dtype=np.complex128)
        slit_basis(k, x, h, phi)
        rhs = np.empty((4, 8), dtype=np.complex128)
        for nd in range(4):
            rhs[:, 2 * nd:2 * nd + 2] = data[nd]
        coef = solve_pivoted(slit_matrix(k, h), rhs)  # (4, 8): columns (nd, b)
        for nd in range(4):
            for m in range(4):
                for b in range(2):
                    wn = 0j
                    wl = 0j
                    for i in range(4):
                        wn += phi[m, i] * coef[i, 2 * nd + b]
                        wl += phi[m + 1, i] * coef[i, 2 * nd + b]
                    jet[m, nd, 0, b] = wn
                    jet[m, nd, 1, b] = ik * wl
        tor = np.empty((4, 2))
        slit_toroidal(k, x, h, tor)
        for m in range(4):
            for nd in range(4):
                jet[m, nd, 2, 2] = tdat[nd, 0] * tor[m, 0] + tdat[nd, 1] * tor[m, 1]
    else:
        e2 = math.exp(-k * x)
        # single wall at 0: w_n = (C + D x) e^{-kx}; rows w_n(0), w_l(0)
        for nd in range(4):
            for b in range(2):
                cc = data[nd, 0, b]
                # w_l(0) = (i/k)(-k C + D) -> D = (k/i) w_l(0) + k C
                dd = data[nd, 1, b] / ik + k * cc
                for m in range(4):
                    wn = (_dpoly_exp(m, -k, 1.0, 0.0, x) * cc
                          + _dpoly_exp(m, -k, 0.0, 1.0, x) * dd) * e2
                    wl = (_dpoly_exp(m + 1, -k, 1.0, 0.0, x) * cc
                          + _dpoly_exp(m + 1, -k, 0.0, 1.0, x) * dd) * e2
                    jet[m, nd, 0, b] = wn
                    jet[m, nd, 1, b] = ik * wl
            for m in range(4):
                jet[m, nd, 2, 2] = tdat[nd, 0] * (-k) ** m * e2
    return jet


@njit(cache=True)
def fts_operator(k, a, sgn, sym5, levi):
    """FTS operator rows on the jet (d^m u_c, m = 0..3, c = n,l,t) in the local frame.

    Row order (U[3], Omega[3], E5[5]); column index 3 m + c.  ``sgn`` = +1 for
    the field point (d/dl = +ik), -1 for the source point (d/dl' = -ik).
    Faxén forms: U = (1 + a^2 lap/6) u, Omega = eps:grad u / 2,
    E = (1 + a^2 lap/10) sym grad u, lap = d_x^2 - k^2 (DBB 1987).
    """
    op = np.zeros((11, 12), dtype=np.complex128)
    ikl = sgn * 1j * k
    c6 = a * a / 6.0
    c10 = a * a / 10.0
    for c in range(3):
        op[c, c] += 1.0 - c6 * k * k
        op[c, 6 + c] += c6
    for d in range(3):
        for al in range(3):
            # gamma = n (x derivative) and gamma = l (ik)
            op[3 + d, 3 + al] += 0.5 * levi[d, 0, al]
            op[3 + d, al] += 0.5 * levi[d, 1, al] * ikl
    for cc in range(5):
        for al in range(3):
            bn = sym5[cc, al, 0]
            bl = sym5[cc, al, 1]
            # d_x (1 + c10 (d_x^2 - k^2)) u_al
            op[6 + cc, 3 + al] += bn * (1.0 - c10 * k * k)
            op[6 + cc, 9 + al] += bn * c10
            # ik (1 + c10 (d_x^2 - k^2)) u_al
            op[6 + cc, al] += bl * ikl * (1.0 - c10 * k * k)
            op[6 + cc, 6 + al] += bl * ikl * c10
    return op


# Mirror parity t -> -t of the local frame splits every local block: rows/cols
# even under it (U_n, U_l, Omega_t, E5_0..2) couple only to the poloidal jet,
# odd ones (U_t, Omega_n, Omega_l, E5_3..4) only to the toroidal jet.
EVEN = np.array([0, 1, 5, 6, 7, 8])
ODD = np.array([2, 3, 4, 9, 10])
POL_COLS = np.array([3 * m + a for m in range(4) for a in range(2)])
TOR_COLS = np.array([3 * m + 2 for m in range(4)])


@njit(cache=True)
def wall_harmonics(knodes, kweights, bess, x, xp, h, mode, a, sym5, levi,
                   even, odd, pol_cols, tor_cols):
    """I_n = (1/2pi) int k dk J_n(k rho) X(k), n = 0..4, X the local 11x11 block.

    ``bess[n, j] = J_n(k_j rho)``.  Returns complex (5, 11, 11); only the
    parity-allowed entries (EVEN x EVEN, ODD x ODD) are non-zero.
    """
    out = np.zeros((5, 11, 11), dtype=np.complex128)
    acc_e = np.zeros((5, 6, 6), dtype=np.complex128)
    acc_o = np.zeros((5, 5, 5), dtype=np.complex128)
    jp = np.zeros((8, 8), dtype=np.complex128)
    jt = np.zeros((4, 4), dtype=np.complex128)
    tmp_e = np.zeros((8, 6), dtype=np.complex128)
    tmp_o = np.zeros((4, 5), dtype=np.complex128)
    xe = np.zeros((6, 6), dtype=np.complex128)
    xo = np.zeros((5, 5), dtype=np.complex128)
    nmax = 0
    for n in range(5):
        for j in range(knodes.size):
            if bess[n, j] != 0.0:
                nmax = n
                break
    for j in range(knodes.size):
        k = knodes[j]
        jet = wall_jet(k, x, xp, h, mode)
        for m in range(4):
            for nd in range(4):
                for aa in range(2):
                    for bb in range(2):
                        jp[2 * m + aa, 2 * nd + bb] = jet[m, nd, aa, bb]
                jt[m, nd] = jet[m, nd, 2, 2]
        opf = fts_operator(k, a, 1.0, sym5, levi)
        ops = fts_operator(k, a, -1.0, sym5, levi)
        # xe = fe jp se^T with fe, se the EVEN x POL_COLS slices; xo likewise
        for r in range(6):
            for c in range(8):
                acc = 0j
                for q in range(8):
                    acc += jp[c, q] * ops[even[r], pol_cols[q]]
                tmp_e[c, r] = acc
        for r in range(6):
            for c in range(6):
                acc = 0j
                for q in range(8):
                    acc += opf[even[r], pol_cols[q]] * tmp_e[q, c]
                xe[r, c] = acc
        for r in range(5):
            for c in range(4):
                acc = 0j
                for q in range(4):
                    acc += jt[c, q] * ops[odd[r], tor_cols[q]]
                tmp_o[c, r] = acc
        for r in range(5):
            for c in range(5):
                acc = 0j
                for q in range(4):
                    acc += opf[odd[r], tor_cols[q]] * tmp_o[q, c]
                xo[r, c] = acc
        wk = kweights[j] * k / (2.0 * math.pi)
        for n in range(nmax + 1):
            f = wk * bess[n, j]
            for r in range(6):
                for c in range(6):
                    acc_e[n, r, c] += f * xe[r, c]
            for r in range(5):
                for c in range(5):
                    acc_o[n, r, c] += f * xo[r, c]
    for n in range(5):
        for r in range(6):
            for c in range(6):
                out[n, even[r], even[c]] = acc_e[n, r, c]
        for r in range(5):
            for c in range(5):
                out[n, odd[r], odd[c]] = acc_o[n, r, c]
    return out


def _rot3(phi):
    c, s = math.cos(phi), math.sin(phi)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _rot11(phi):
    r3 = _rot3(phi)
    r5 = np.einsum("iab,ac,bd,jcd->ij", SYM5, r3, r3, SYM5)
    out = np.zeros((11, 11))
    out[:3, :3] = r3
    out[3:6, 3:6] = r3
    out[6:, 6:] = r5
    return out


_GL12 = np.polynomial.legendre.leggauss(12)
_LAG_T, _LAG_W = roots_laguerre(24)
_LAG_W = _LAG_W * np.exp(_LAG_T)  # weights for the full integrand (exponential included)
_PHIS = 2 * np.pi * np.arange(N_PHI) / N_PHI
_ROTS = np.array([_rot11(p) for p in _PHIS])
_HARM = np.arange(-MAX_HARMONIC, MAX_HARMONIC + 1)
# i^n e^{-i n phi_j}: the phase of harmonic n at angular sample j (times e^{i n phi_rho})
_HARM_PHASE = (1j ** _HARM)[None, :] * np.exp(-1j * _HARM[None, :] * _PHIS[:, None])
_HARM_PHASE0 = np.where(_HARM[None, :] == 0, 1.0 + 0j, 0j) * np.ones((N_PHI, 1))


@njit(cache=True)
def bessel_table(nmax, z, j0z, j1z):
    """J_0..J_nmax at z >= 0: (nmax + 1, nz).  Forward recurrence from J_0, J_1 (given)
    where z > nmax (stable there), Miller's backward recurrence normalised by
    J_0 + 2 sum J_2k = 1 below (Abramowitz & Stegun 9.1.27, 9.1.46)."""
    out = np.zeros((nmax + 1, z.size))
    start = 2 * ((nmax + 12 + int(math.sqrt(40.0 * (nmax + 1)))) // 2)
    for i in range(z.size):
        zi = z[i]
        if zi == 0.0:
            out[0, i] = 1.0
            continue
        if zi > nmax:
            out[0, i] = j0z[i]
            if nmax >= 1:
                out[1, i] = j1z[i]
            for n in range(1, nmax):
                out[n + 1, i] = (2.0 * n / zi) * out[n, i] - out[n - 1, i]
            continue
        fp, f = 0.0, 1e-280
        norm = 0.0
        for n in range(start, 0, -1):
            fm = (2.0 * n / zi) * f - fp
            fp, f = f, fm
            if n - 1 <= nmax:
                out[n - 1, i] = f
            if (n - 1) % 2 == 0:
                norm += 2.0 * f if n - 1 > 0 else f
            if abs(f) > 1e250:
                f *= 1e-250
                fp *= 1e-250
                norm *= 1e-250
                for m in range(n - 1, nmax + 1):
                    out[m, i] *= 1e-250
        for n in range(nmax + 1):
            out[n, i] /= norm
    return out


def bessel_0_to_4(z):
    """J_0..J_4 at z >= 0, shape (5, len(z)): :func:`bessel_table` on scipy's j0, j1 (Cephes)."""
    z = np.ascontiguousarray(z, dtype=float).ravel()
    return bessel_table(MAX_HARMONIC, z, j0(z), j1(z))


def k_nodes(s_min, rho, h, order=12, tol_scale=1.0):
    """Gauss–Legendre panels on [0, k_max] for the wall integrals.

    Panel width min(max(k, 0.5/H, 0.05/s_min), 6/s_min, 2 pi/rho) / tol_scale:
    geometric grading from k ~ 1/H (Hele-Shaw structure) up, at most six image
    decay lengths and one Bessel oscillation per 12-point panel; k_max =
    50/s_min covers the decay exp(-k s_min) times the k^10 growth of the Faxén
    terms.  Measured: <= 1e-11 relative against tol_scale = 2.5 (tests/hydro/test_greens.py).
    """
    return graded_panels(50.0 / s_min, s_min, rho, h, order, tol_scale, 0.05, 6.0)


@functools.lru_cache(maxsize=16)
def _gauss_legendre(order):
    return np.polynomial.legendre.leggauss(order)


@njit(cache=True)
def _panel_edges(kmax, s_min, rho, inv_h, tol_scale, floor, cap):
    """Edges of :func:`graded_panels` (the grading loop, compiled)."""
    count = 1
    k = 0.0
    while k < kmax:                      # count first, then fill (no list growth)
        w = min(max(k, inv_h, floor / s_min), cap / s_min)
        if rho > 0:
            w = min(w, 2.0 * math.pi / rho)
        k = min(k + w / tol_scale, kmax)
        count += 1
    edges = np.empty(count)
    edges[0] = 0.0
    k = 0.0
    for i in range(1, count):
        w = min(max(k, inv_h, floor / s_min), cap / s_min)
        if rho > 0:
            w = min(w, 2.0 * math.pi / rho)
        k = min(k + w / tol_scale, kmax)
        edges[i] = k
    return edges


def graded_panels(kmax, s_min, rho, h, order, tol_scale, floor, cap):
    """Gauss–Legendre panels on [0, kmax] of width min(max(k, 0.5/H, floor/s_min),
    cap/s_min, 2 pi/rho) / tol_scale: (nodes, weights)."""
    inv_h = 0.5 / h if np.isfinite(h) else 0.0
    edges = _panel_edges(float(kmax), float(s_min), float(rho), inv_h, float(tol_scale),
                         float(floor), float(cap))
    gx, gw = _GL12 if order == 12 else _gauss_legendre(order)
    lo, hi = edges[:-1, None], edges[1:, None]
    nodes = (0.5 * (hi - lo) * gx + 0.5 * (hi + lo)).ravel()
    weights = (0.5 * (hi - lo) * gw).ravel()
    return nodes, weights


def wall_block(xi, xj, dy, dz, h, mode=MODE_SLIT, a=A_RADIUS, tol_scale=1.0):
    """Wall-part grand-mobility block between sphere i (field) and j (source).

    Parameters
    ----------
    xi, xj : float, heights of the sphere centres (d).
    dy, dz : float, lateral separation r_i - r_j (d).
    h : float, wall separation (d).
    mode : MODE_SLIT (both walls) or MODE_LOWER (only the wall at x = 0).

    Returns
    -------
    (11, 11) real array, V_i = block @ P_j in the chainslit.hydro.fts convention,
    units of the free-space blocks (eta = 1, d = 1).
    """
    rho = math.hypot(dy, dz)
    phr = math.atan2(dz, dy) if rho > 0 else 0.0
    s_min = min(xi + xj, 2 * h - xi - xj) if mode == MODE_SLIT else xi + xj
    if mode == MODE_LOWER and rho == 0.0 and tol_scale == 1.0:
        # single wall, rho = 0: the integrand is a polynomial in k times
        # exp(-k (x + x')), so 24-point Gauss–Laguerre is exact (degree <= 47)
        nodes, weights = _LAG_T / s_min, _LAG_W / s_min
    else:
        nodes, weights = k_nodes(s_min, rho, h if mode == MODE_SLIT else math.inf,
                                 tol_scale=tol_scale)
    if rho > 0:
        bess = bessel_0_to_4(nodes * rho)
    else:
        bess = np.zeros((5, nodes.size))
        bess[0] = 1.0
    harm = wall_harmonics(nodes, weights, bess, float(xi), float(xj), float(h),
                          int(mode), float(a), SYM5, LEVI, EVEN, ODD, POL_COLS, TOR_COLS)
    # Y_j = sum_n i^n e^{i n phr} e^{-i n phi_j} I_n,   I_{-n} = (-1)^n I_n
    coef = _HARM_PHASE * np.exp(1j * _HARM[None, :] * phr) if rho > 0 else _HARM_PHASE0
    res = _angular_sum(harm, coef, _ROTS)
    return res.real, float(np.abs(res.imag).max())


@njit(cache=True)
def _angular_sum(harm, coef, rots):
    """(1/M) sum_j Rot_j [sum_n coef[j, n] I_n] Rot_j^T, I_{-n} = (-1)^n I_n."""
    nphi = rots.shape[0]
    out = np.zeros((11, 11), dtype=np.complex128)
    nh = (coef.shape[1] - 1) // 2
    for j in range(nphi):
        y = np.zeros((11, 11), dtype=np.complex128)
        for t in range(coef.shape[1]):
            n = t - nh
            c = coef[j, t]
            if c == 0:
                continue
            if n < 0 and (-n) % 2 == 1:
                c = -c
            y += c * harm[abs(n)]
        r = rots[j].astype(np.complex128)
        out += r @ y @ r.T
    return out / nphi


def wall_block_upper(xi, xj, dy, dz, h, a=A_RADIUS, tol_scale=1.0):
    """Single-wall block for the wall at x = h (mirror image of MODE_LOWER)."""
    blk, im = wall_block(h - xi, h - xj, dy, dz, math.inf, MODE_LOWER, a, tol_scale)
    return MIRROR11[:, None] * blk * MIRROR11[None, :], im
