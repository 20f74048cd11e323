#!/usr/bin/env python
"""Reproduce the near-field constants c_f of ``chainslit.hydro.pairlub.NEAR_FIELD``.

For two equal spheres (size ratio lambda = 1) at scaled gap xi = r/a - 2 each
two-sphere resistance function has the near-field form

    f(xi) = p_f / xi + l_f ln(1/xi) + c_f + O(xi ln xi).

The singular coefficients p_f, l_f are closed forms in lambda; the constants
c_f are infinite sums over the twin-multipole (far-field) coefficients f_m,
obtained by matching the far-field series to the near-field form.  This
program implements, from scratch and with numpy only,

1. the recurrence relations for the twin-multipole coefficients
   P_npq, V_npq (axisymmetric "X" problems), P_npq, V_npq, Q_npq ("Y"
   problems, m = 1 harmonics) and P_npq, V_npq, Q_npq (Z^M, m = 2), with the
   initial conditions of each problem;
2. the far-field coefficients f_m of X^A, Y^A, Y^B, Y^C, X^G, Y^G, Y^H, X^M,
   Y^M, Z^M built from them (lambda = 1);
3. the matching sums for the constants, their tail beyond the truncation
   order, and an error estimate;

and prints the 22 constants next to ``chainslit.hydro.pairlub.NEAR_FIELD``
(X^C has a closed form, zeta functions, and is printed for completeness).

Sources
-------
Jeffrey & Onishi, J. Fluid Mech. 139:261 (1984) [J&O]: X^A (3.17),
(3.22)-(3.23), Y^A (4.6)-(4.18), Y^B (5.6), Y^C (7.3)-(7.10).  Jeffrey,
Phys. Fluids A 4:16 (1992) [J]: X^G (19)-(21), Y^G (27)-(29), Y^H (35)-(37),
X^M (48)-(50), Y^M (58), (64)-(66), Z^M (73)-(81).  Ichiki et al. (2013) [I],
as cited by Townsend, for the G, H, M coefficient sequences ((I 94),
(I 104)-(I 105), (I 115), (I 120), (I 125), (I 131)).  All of them in the
corrected, uniformly non-dimensionalised form collected by Townsend,
arXiv:1802.08226 (2018), eqs. (5)-(46) [T]; equation numbers as cited there
and in Townsend's public reference implementation (the code below is an
independent, vectorised formulation).  The formulas follow T and are
checked against J&O's
published far-field polynomials and Townsend's published lambda = 1
partial sums (tests/hydro/test_jo_constants.py).  With
s' = 2 r / (a_1 + a_2) and xi = s' - 2 (= r/a - 2 for lambda = 1) this is the
normalisation of ``chainslit.hydro.pairlub`` (checked by ``closed_form_singular``
against NEAR_FIELD's p_f, l_f).

Recurrences (T (5)-(8), (18), J&O (4.6)-(4.11), (7.3)-(7.5), J (58),
(73)-(76), I (104)); (p, q) != (0, 0), any negative index gives 0, and
B_j(n, s) = binom(n + s, n + j):

  X (j = 0, s >= 1):
    P_npq = sum_s B_0 [ n(2n+1)(2ns-n-s+2) / (2(n+1)(2s-1)(n+s)) P_s(q-s)(p-n+1)
                        - n(2n-1)/(2(n+1)) P_s(q-s)(p-n-1)
                        - n(4n^2-1)/(2(n+1)(2s+1)) V_s(q-s-2)(p-n+1) ]
    V_npq = P_npq - 2n/((n+1)(2n+3)) sum_s B_0 P_s(q-s)(p-n-1)
  Y (j = 1, s >= 1):
    P_npq = sum_s B_1 [ (2n+1)/(2(n+1)) (3(n+s) - (ns+1)(2ns-s-n+2)) / (s(n+s)(2s-1))
                          P_s(q-s)(p-n+1)
                        + n(2n-1)/(2(n+1)) P_s(q-s)(p-n-1)
                        + n(4n^2-1)/(2(n+1)(2s+1)) V_s(q-s-2)(p-n+1)
                        - 2(4n^2-1)/(3(n+1)) Q_s(q-s-1)(p-n+1) ]
    V_npq = P_npq + 2n/((n+1)(2n+3)) sum_s B_1 P_s(q-s)(p-n-1)
    Q_npq = sum_s B_1 [ s/(n+1) Q_s(q-s-1)(p-n) - 3/(2ns(n+1)) P_s(q-s)(p-n) ]
  Z (j = 2, s >= 2):
    P_npq = sum_s B_2 [ -2(2n+1)(2n-1)/(n+1) Q_s(q-s-1)(p-n+1)
                        + n(2n+1)(2n-1)/(2(n+1)(2s+1)) V_s(q-s-2)(p-n+1)
                        + (2n+1)/(n+1) (ns(n+s-2ns-2) - 4(2ns-4s-4n+2)) / (2s(n+s)(2s-1))
                          P_s(q-s)(p-n+1)
                        + n(2n-1)/(2(n+1)) P_s(q-s)(p-n-1) ]
    V_npq = P_npq + 2n/((n+1)(2n+3)) sum_s B_2 P_s(q-s)(p-n-1)
    Q_npq = sum_s B_2 [ s/(n+1) Q_s(q-s-1)(p-n) - 2/(ns(n+1)) P_s(q-s)(p-n) ]

Problems (initial values at p = q = 0; :data:`PROBLEMS`):
X^A (and X^G): X with P = V = delta_n1;  X^M: X with P = V = delta_n2;
Y^A, Y^B (and Y^G): Y with P = V = delta_n1, Q = 0;  Y^C (and Y^H): Y with
P = V = 0, Q = delta_n1;  Y^M: Y with P = V = delta_n2, Q = 0;  Z^M: Z with
P = V = delta_n2, Q = 0.

Far-field coefficients (T (9), (21), (29); I (94), (105), (115), (120),
(125), (131)): f_k(lambda) = c 2^k sum_{q=0}^{k} X_{n (k-q) q} lambda^(q + e k%2)
with (X, n, c, e) = (P, 1, 1, 0) for X^A, Y^A; (Q, 1, 2, 0) Y^B [Y^A problem];
(Q, 1, 1, 1) Y^C; (P, 2, 3/4, 0) X^G [X^A problem], Y^G [Y^A problem];
(P, 2, -3/8, 1) Y^H [Y^C problem]; (P, 2, 1, 1) X^M, Y^M, Z^M.

Matching sums (T (14)-(46), J&O (3.22)-(3.23), (4.17)-(4.18), (5.6),
(7.10), J (21), (29), (37), (50), (66), (81)).  With
t_m = 2^-m (1 + lambda)^-m f_m and

    S_even(h1, h2, h3) = sum_{m = 2, 4, ...} [t_m - h1 - 2 h2/m + 4 h3/(m(m+2))],
    S_odd (h1, h2, h3) = sum_{m = 1, 3, ...} [the same],

the constants at lambda = 1 are (:data:`CONSTANTS`)

    "even": c = sign * (t_0 - h1/4 - h3 + S_even),
    "odd":  c = sign * (h1/4 + 2 h2 ln 2 - 2 h3 + S_odd),

sign = -1 for X^A_12, Y^A_12, Y^B_12, X^G_12, Y^G_12, Z^M_12 (the sign
of the published sums, T (15), (20), (23), (36), (38), (46)), +1 otherwise;
t_0 is 1 for the "11" functions of X^A, Y^A, Y^C, X^M, Y^M, Z^M (the
isolated sphere) and 0 otherwise; the h's are the
g-functions of :func:`g_functions` (h = g1, g2, g3 for the "11"-type sums;
g4, g5, g6 for the X^M, Y^M, Y^H, Y^C "12" sums).  The closed forms at
lambda = 1 for X^C are T (26)-(27): X^C_11 = zeta(3, 1/2)/8 = 7 zeta(3)/8,
X^C_12 = -zeta(3)/8.

Reduction at lambda = 1
-----------------------
Each recurrence maps (n, p, q) -> (s, q - s - d, p - n + e) with a
coefficient that depends on n and s only, and for fixed n, s, d, e the map
(p, q) -> (q - s - d, p - n + e) is a bijection between
{p + q = k, sources with non-negative indices} and {p' + q' = k - n - s - d + e}.
Hence the diagonal sums A_n(k) = sum_{p+q=k} X_npq obey the same recurrences
with X_s(q-s-d)(p-n+e) replaced by A_s(k - n - s - d + e), and at lambda = 1
t_m = c 2^-m A_n(m) exactly: a two-index recurrence, O(K^3) work instead of
O(K^4), which lets the sums be taken to order K ~ 1000-2000 in seconds.
:func:`twin_multipole_exact` implements the full three-index recurrence
(exact rational arithmetic, any lambda) and the tests check the reduction
against it.

Convergence and tail
--------------------
The h3 terms do not change the constants: their contributions cancel
exactly in the infinite sums (sum_{m even >= 2} 4/(m(m+2)) = 1, sum_{m odd}
= 2); h1 and h2 are needed for convergence, h3 only accelerates it.  With
the published g-functions subtracted the summands decay as c3/m^3, overlaid
by a transient, slowly damped oscillation (about m^-3.5 cos(2.6 sqrt m) for
m < 500, still visible at m ~ 1500) that makes partial sums to order
100-300 wander by 1e-6 to 1e-4 (G and M families the most).  Checked by
:func:`implied_h3`: for 19 of the 20 sums the m^-2 part of the summands
reproduces the published h3 (to 1.3e-5 at K = 3000), which also confirms
h1, h2.  The exception is Y^M_12: J (64b) / T (44) give g6(1) = 0.1332,
the recurrence implies 0.12720 +- 0.00003 (= 3 * 848 / (2500 * 8), where
the published polynomial gives 888 in place of 848); the sum then keeps an
m^-2 remainder and converges slowly, so it is accelerated with the implied
value (:data:`H3_ACCELERATION`; the limit is unchanged).

The tail beyond the truncation order K is a least-squares fit of
a/m^3 + b/m^4 to the summands of the last third of the range, summed in
closed form (Hurwitz zeta).  The quoted uncertainty is
2 max(|tail|, |c(K) - c(2K/3)|).  Checked against K = 3000 for
K = 300, 400, 500, 600, 750, 900, 1000, 1200, 1500, 2000 (all 20 sums) it
bounds the actual error in every case (largest error / uncertainty 0.61).
Measured errors (against K = 3000): K = 300: <= 1.5e-4; K = 500: <= 6e-6;
K = 1000: <= 7e-7 (G, M families; <= 1e-7 for the others); K = 1200
(default): <= 5e-7; K = 1500: <= 1e-7; K = 2000: <= 1.4e-8.  The K = 3000
values (uncertainty <= 3e-8) are the reference of tests/hydro/test_jo_constants.py.
Partial sums without tail at K ~ 300 can be off by 1e-4; the tail fit needs
K >~ 500 (below that it chases the oscillation).

Float64 is accurate here: the scaled coefficients stay O(1) (|a_n(k)| < 5)
and a longdouble run differs by < 1e-13 (``--dtype longdouble``).

Runtime: O(K^3); K = 1000 about 5 s, K = 1200 about 8 s, K = 1500 about
15 s, K = 2000 about 40 s, K = 3000 a few minutes, on one idle core
(float64; longdouble about 3x slower).

Usage::

    python scripts/jeffrey_onishi_constants.py [--order 1200] [--dtype longdouble]
        [--townsend-partial] [--diagnostics]
"""
import argparse
import math
import sys
import time
from fractions import Fraction

import numpy as np
from scipy.special import zeta

DEFAULT_ORDER = 1200
"""Truncation order K of the matching sums (about 8 s; errors <= 5e-7)."""

# ---------------------------------------------------------------------------
# Recurrence relations
# ---------------------------------------------------------------------------
# A term (target, source, d, e, coeff): target_npq += B_j(n, s) coeff(n, s)
# source_{s, q-s-d, p-n+e}, summed over s >= s_min.  The V relation is kept
# separately: V_npq = P_npq + sum_s B_j(n, s) vcoeff(n, s) P_{s, q-s, p-n-1}.
# coeff(n, s) is written with + - * / only, so it evaluates on Fractions
# (exact) and on numpy arrays (vectorised) alike.


def _x_p1(n, s):
    return n * (2 * n + 1) * (2 * n * s - n - s + 2) / (2 * (n + 1) * (2 * s - 1) * (n + s))


def _y_p1(n, s):
    return ((2 * n + 1) / (2 * (n + 1)) * (3 * (n + s) - (n * s + 1) * (2 * n * s - s - n + 2))
            / (s * (n + s) * (2 * s - 1)))


def _z_p1(n, s):
    return ((2 * n + 1) / (n + 1) * (n * s * (n + s - 2 * n * s - 2) - 4 * (2 * n * s - 4 * s - 4 * n + 2))
            / (2 * s * (n + s) * (2 * s - 1)))


FAMILIES = {
    # name: (binomial offset j, s_min, terms, V coefficient)
    "X": (0, 1, (
        ("P", "P", 0, +1, _x_p1),
        ("P", "P", 0, -1, lambda n, s: -n * (2 * n - 1) / (2 * (n + 1)) + 0 * s),
        ("P", "V", 2, +1, lambda n, s: -n * (4 * n * n - 1) / (2 * (n + 1) * (2 * s + 1))),
    ), lambda n, s: -2 * n / ((n + 1) * (2 * n + 3)) + 0 * s),
    "Y": (1, 1, (
        ("P", "P", 0, +1, _y_p1),
        ("P", "P", 0, -1, lambda n, s: n * (2 * n - 1) / (2 * (n + 1)) + 0 * s),
        ("P", "V", 2, +1, lambda n, s: n * (4 * n * n - 1) / (2 * (n + 1) * (2 * s + 1))),
        ("P", "Q", 1, +1, lambda n, s: -2 * (4 * n * n - 1) / (3 * (n + 1)) + 0 * s),
        ("Q", "Q", 1, 0, lambda n, s: s / (n + 1) + 0 * n),
        ("Q", "P", 0, 0, lambda n, s: -3 / (2 * n * s * (n + 1))),
    ), lambda n, s: 2 * n / ((n + 1) * (2 * n + 3)) + 0 * s),
    "Z": (2, 2, (
        ("P", "Q", 1, +1, lambda n, s: -2 * (2 * n + 1) * (2 * n - 1) / (n + 1) + 0 * s),
        ("P", "V", 2, +1, lambda n, s: n * (2 * n + 1) * (2 * n - 1) / (2 * (n + 1) * (2 * s + 1))),
        ("P", "P", 0, +1, _z_p1),
        ("P", "P", 0, -1, lambda n, s: n * (2 * n - 1) / (2 * (n + 1)) + 0 * s),
        ("Q", "Q", 1, 0, lambda n, s: s / (n + 1) + 0 * n),
        ("Q", "P", 0, 0, lambda n, s: -2 / (n * s * (n + 1))),
    ), lambda n, s: 2 * n / ((n + 1) * (2 * n + 3)) + 0 * s),
}
"""Recurrence relations of the three twin-multipole problem types."""

PROBLEMS = {
    # name: (family, {array: n of the delta initial value})
    "XA": ("X", {"P": 1, "V": 1}),
    "XM": ("X", {"P": 2, "V": 2}),
    "YA": ("Y", {"P": 1, "V": 1}),
    "YC": ("Y", {"Q": 1}),
    "YM": ("Y", {"P": 2, "V": 2}),
    "ZM": ("Z", {"P": 2, "V": 2}),
}
"""The six twin-multipole problems and their initial values."""

SEQUENCES = {
    # function: (problem, array, n, factor, lambda exponent parity flag e)
    "XA": ("XA", "P", 1, Fraction(1), 0),
    "YA": ("YA", "P", 1, Fraction(1), 0),
    "YB": ("YA", "Q", 1, Fraction(2), 0),
    "YC": ("YC", "Q", 1, Fraction(1), 1),
    "XG": ("XA", "P", 2, Fraction(3, 4), 0),
    "YG": ("YA", "P", 2, Fraction(3, 4), 0),
    "YH": ("YC", "P", 2, Fraction(-3, 8), 1),
    "XM": ("XM", "P", 2, Fraction(1), 1),
    "YM": ("YM", "P", 2, Fraction(1), 1),
    "ZM": ("ZM", "P", 2, Fraction(1), 1),
}
"""f_k(lambda) = factor 2^k sum_q X_{n,k-q,q} lambda^(q + e (k mod 2))."""


# ---------------------------------------------------------------------------
# Full three-index recurrence, exact (reference; small orders)
# ---------------------------------------------------------------------------
def twin_multipole_exact(problem, order):
    """Exact twin-multipole coefficients X_npq of one problem, p + q <= order.

    Parameters
    ----------
    problem : str, key of :data:`PROBLEMS`.
    order : int, largest p + q.

    Returns
    -------
    dict array name ("P", "V", "Q") -> dict (n, p, q) -> Fraction (zero
    entries omitted).  Pure Python; order <= 20 takes about a second.
    """
    fam, init = PROBLEMS[problem]
    j, s_min, terms, vcoef = FAMILIES[fam]
    names = ("P", "V", "Q")
    x = {a: {} for a in names}
    for a, n0 in init.items():
        x[a][(n0, 0, 0)] = Fraction(1)
    coef = {}

    def c(fn, n, s):
        key = (id(fn), n, s)
        if key not in coef:
            coef[key] = Fraction(math.comb(n + s, n + j)) * fn(Fraction(n), Fraction(s))
        return coef[key]

    for k in range(1, order + 1):          # p + q = k: sources have p + q < k
        for n in range(1, k + 3):          # X_npq = 0 for n > p + 1 (k >= 1)
            for q in range(k + 1):
                p = k - q
                acc = {a: Fraction(0) for a in names}
                for tgt, src, d, e, fn in terms:
                    for s in range(s_min, q - d + 1):
                        v = x[src].get((s, q - s - d, p - n + e))
                        if v:
                            acc[tgt] += c(fn, n, s) * v
                vsum = Fraction(0)
                for s in range(s_min, q + 1):
                    v = x["P"].get((s, q - s, p - n - 1))
                    if v:
                        vsum += c(vcoef, n, s) * v
                acc["V"] = acc["P"] + vsum
                for a in names:
                    if acc[a]:
                        x[a][(n, p, q)] = acc[a]
    return x


def far_field_exact(function, order, lam=Fraction(1)):
    """Exact far-field coefficients f_0 .. f_order of one function at size ratio lam.

    ``function`` is a key of :data:`SEQUENCES`; f_k as defined there (T (9)).
    """
    problem, arr, n, factor, e = SEQUENCES[function]
    x = twin_multipole_exact(problem, order)[arr]
    lam = Fraction(lam)
    return [factor * 2**k * sum(x.get((n, k - q, q), 0) * lam ** (q + e * (k % 2))
                                for q in range(k + 1))
            for k in range(order + 1)]


# ---------------------------------------------------------------------------
# lambda = 1: two-index recurrence for the diagonal sums, vectorised
# ---------------------------------------------------------------------------
_PAD = 4


def diagonal_sums(problem, order, dtype=np.float64):
    """Scaled diagonal sums a_n(k) = 2^-k sum_{p+q=k} X_npq, lambda = 1.

    Parameters
    ----------
    problem : str, key of :data:`PROBLEMS`.
    order : int, K: k = 0 .. K.
    dtype : numpy floating type (float64 or longdouble).

    Returns
    -------
    dict "P", "V", "Q" -> (N + 1, K + 1) arrays, row n (n <= N ~ K/2 + 4; the
    rows needed for k <= K; row 0 unused).  Entries of a row beyond what can
    feed a coefficient of order <= K are left zero.

    Notes
    -----
    The recurrence for A_n(k) (module notes) with the scaling 2^-k reads
    a_n(k) = sum_s B_j(n, s) 2^-(n+s+d-e) coeff(n, s) a_s(k - n - s - d + e).
    B_j(n, s) 2^-(n+s) <= 1 is built by a product formula, so nothing
    overflows.  a_s(k') is stored in row s + k' (+ padding), column s, of a
    store: the sources of a_n(k) then lie in one row (k - n - d + e), and
    those of all n in a reversed block of rows, so each order k is a few
    contiguous multiply-adds: O(K^3 / 24) in all per term.
    """
    fam, init = PROBLEMS[problem]
    j, s_min, terms, vcoef = FAMILIES[fam]
    kk = int(order)
    big_n = kk // 2 + 4
    n = np.arange(1, big_n + 1, dtype=dtype)[:, None]
    s = np.arange(s_min, big_n + 1, dtype=dtype)[None, :]
    # B[n, s] = binom(n + s, n + j) 2^-(n + s), s >= s_min (columns offset by s_min)
    b = np.zeros((big_n, big_n + 1 - s_min), dtype)
    for i in range(big_n):
        nn = i + 1
        x = dtype(0.5) ** (nn + j)            # s = j: binom(n + j, n + j) 2^-(n + j)
        for ss in range(j, big_n + 1):
            if ss > j:
                x = x * dtype(nn + ss) / dtype(2 * (ss - j))
            if ss >= s_min:
                b[i, ss - s_min] = x

    def weight(fn, d, e):
        with np.errstate(divide="ignore", invalid="ignore"):
            w = fn(n, s) * b * dtype(2.0) ** (e - d)
        return np.asarray(w, dtype=dtype)

    p_terms = [(src, d, e, weight(fn, d, e)) for tgt, src, d, e, fn in terms if tgt == "P"]
    q_terms = [(src, d, e, weight(fn, d, e)) for tgt, src, d, e, fn in terms if tgt == "Q"]
    v_terms = [("P", 0, -1, weight(vcoef, 0, -1))]
    width = _PAD + big_n + kk + 2
    store = {a: np.zeros((width, big_n + 1), dtype) for a in ("P", "V", "Q")}   # [column, s]
    out = {a: np.zeros((big_n + 1, kk + 1), dtype) for a in ("P", "V", "Q")}
    for a, n0 in init.items():
        store[a][_PAD + n0, n0] = 1
        out[a][n0, 0] = 1

    def accumulate(term_list, k, nmax):
        tot = np.zeros(nmax, dtype)
        for src, d, e, w in term_list:
            c0 = _PAD + k - d + e               # column of a_s(k - n - s - d + e) is c0 - n
            block = store[src][c0 - nmax:c0, s_min:][::-1]   # row i <-> n = i + 1
            tot += np.einsum("ns,ns->n", w[:nmax], block)
        return tot

    for k in range(1, kk + 1):
        # a_n(k) is non-zero only for n <= k + 1 and feeds orders >= k + n only.
        nmax = min(k + 2, kk - k + 3, big_n)
        rows = np.arange(1, nmax + 1)
        new = {}
        if q_terms:
            new["Q"] = accumulate(q_terms, k, nmax)
        new["P"] = accumulate(p_terms, k, nmax)
        new["V"] = new["P"] + accumulate(v_terms, k, nmax)
        for a, val in new.items():
            store[a][_PAD + rows + k, rows] = val
            out[a][1:nmax + 1, k] = val
    return out


def summand_sequences(order, dtype=np.float64, functions=None):
    """t_m = 2^-m (1 + lambda)^-m f_m at lambda = 1, m = 0 .. order.

    Returns dict function name (:data:`SEQUENCES`) -> float64 array.
    """
    functions = list(SEQUENCES) if functions is None else list(functions)
    problems = {SEQUENCES[f][0] for f in functions}
    sums = {p: diagonal_sums(p, order, dtype) for p in sorted(problems)}
    out = {}
    for f in functions:
        problem, arr, n, factor, _ = SEQUENCES[f]
        out[f] = (float(factor) * sums[problem][arr][n]).astype(np.float64)
    return out


# ---------------------------------------------------------------------------
# Closed forms and matching sums
# ---------------------------------------------------------------------------
def g_functions(lam=Fraction(1)):
    """The g-functions (singular and xi ln xi coefficients) at size ratio lam.

    J&O (3.17), (4.16), (5.6), (7.10); J (19b), (27b), (35b), (48b), (64b),
    (79b); T (10)-(12), (30).  Exact (Fractions) for rational lam.
    Returns dict function -> dict "g1".."g6" (missing keys are zero).
    """
    L = Fraction(lam)
    u = 1 + L
    return {
        "XA": {"g1": 2 * L**2 / u**3, "g2": L * (1 + 7 * L + L**2) / (5 * u**3),
               "g3": (1 + 18 * L - 29 * L**2 + 18 * L**3 + L**4) / (42 * u**3)},
        "YA": {"g2": 4 * L * (2 + L + 2 * L**2) / (15 * u**3),
               "g3": 2 * (16 - 45 * L + 58 * L**2 - 45 * L**3 + 16 * L**4) / (375 * u**3)},
        "YB": {"g2": -L * (4 + L) / (5 * u**2),
               "g3": -(32 - 33 * L + 83 * L**2 + 43 * L**3) / (250 * u**2)},
        "YC": {"g2": 2 * L / (5 * u), "g3": (8 + 6 * L + 33 * L**2) / (125 * u),
               "g4": L**2 / (10 * u), "g5": L * (43 - 24 * L + 43 * L**2) / (500 * u)},
        "XG": {"g1": 3 * L**2 / u**3, "g2": 3 * (L + 12 * L**2 - 4 * L**3) / (10 * u**3),
               "g3": (5 + 181 * L - 453 * L**2 + 566 * L**3 - 65 * L**4) / (140 * u**3)},
        "YG": {"g2": (4 * L - L**2 + 7 * L**3) / (10 * u**3),
               "g3": (32 - 179 * L + 532 * L**2 - 356 * L**3 + 221 * L**4) / (500 * u**3)},
        "YH": {"g2": (2 * L - L**2) / (10 * u**2),
               "g3": (16 - 61 * L + 180 * L**2 + 2 * L**3) / (500 * u**2),
               "g5": (L**2 + 7 * L**3) / (20 * u**2),
               "g6": (43 * L + 147 * L**2 - 185 * L**3 + 221 * L**4) / (1000 * u**2)},
        "XM": {"g1": 6 * L**2 / (5 * u**3), "g2": 3 * (L + 17 * L**2 - 9 * L**3) / (25 * u**3),
               "g3": (5 + 272 * L - 831 * L**2 + 1322 * L**3 - 415 * L**4) / (350 * u**3),
               "g4": 6 * L**3 / (5 * u**3), "g5": 3 * (-4 * L**2 + 17 * L**3 - 4 * L**4) / (25 * u**3),
               "g6": (-65 * L + 832 * L**2 - 1041 * L**3 + 832 * L**4 - 65 * L**5) / (350 * u**3)},
        "YM": {"g2": 6 * (L - L**2 + 4 * L**3) / (25 * u**3),
               "g3": (24 - 201 * L + 882 * L**2 - 1182 * L**3 + 591 * L**4) / (625 * u**3),
               "g5": 3 * (7 * L**2 - 10 * L**3 + 7 * L**4) / (50 * u**3),
               "g6": 3 * L * (221 - 728 * L + 1902 * L**2 - 728 * L**3 + 221 * L**4) / (2500 * u**3)},
        "ZM": {"g3": -3 * (L**2 + L**4) / (10 * u**3)},
    }


CONSTANTS = {
    # NEAR_FIELD name: (sequence, parity, (h1, h2, h3) g-names, sign,
    #                   (pole, log) as (sign, g-name) of the near-field form)
    "XA11": ("XA", "even", ("g1", "g2", "g3"), +1, ((+1, "g1"), (+1, "g2"))),   # T (14), (16)
    "XA12": ("XA", "odd", ("g1", "g2", "g3"), -1, ((-1, "g1"), (-1, "g2"))),    # T (15), (17)
    "YA11": ("YA", "even", (None, "g2", "g3"), +1, (None, (+1, "g2"))),         # J&O (4.17), T (19)
    "YA12": ("YA", "odd", (None, "g2", "g3"), -1, (None, (-1, "g2"))),          # J&O (4.18), T (20)
    "YB11": ("YB", "odd", (None, "g2", "g3"), +1, (None, (+1, "g2"))),          # T (22), (24)
    "YB12": ("YB", "even", (None, "g2", "g3"), -1, (None, (-1, "g2"))),         # T (23), (25)
    "YC11": ("YC", "even", (None, "g2", "g3"), +1, (None, (+1, "g2"))),         # T (31), (33)
    "YC12": ("YC", "odd", (None, "g4", "g5"), +1, (None, (+1, "g4"))),          # T (32), (34a)
    "XG11": ("XG", "odd", ("g1", "g2", "g3"), +1, ((+1, "g1"), (+1, "g2"))),    # J (21), T (35)
    "XG12": ("XG", "even", ("g1", "g2", "g3"), -1, ((-1, "g1"), (-1, "g2"))),   # J (21), T (36)
    "YG11": ("YG", "odd", (None, "g2", "g3"), +1, (None, (+1, "g2"))),          # J (29), T (37)
    "YG12": ("YG", "even", (None, "g2", "g3"), -1, (None, (-1, "g2"))),         # J (29), T (38)
    "YH11": ("YH", "even", (None, "g2", "g3"), +1, (None, (+1, "g2"))),         # J (37), T (39)
    "YH12": ("YH", "odd", (None, "g5", "g6"), +1, (None, (+1, "g5"))),          # J (37), T (40)
    "XM11": ("XM", "even", ("g1", "g2", "g3"), +1, ((+1, "g1"), (+1, "g2"))),   # J (50), T (41)
    "XM12": ("XM", "odd", ("g4", "g5", "g6"), +1, ((+1, "g4"), (+1, "g5"))),    # J (50), T (42)
    "YM11": ("YM", "even", (None, "g2", "g3"), +1, (None, (+1, "g2"))),         # J (66), T (43)
    "YM12": ("YM", "odd", (None, "g5", "g6"), +1, (None, (+1, "g5"))),          # J (66), T (44)
    "ZM11": ("ZM", "even", (None, None, "g3"), +1, (None, None)),               # J (81), T (45)
    "ZM12": ("ZM", "odd", (None, None, "g3"), -1, (None, None)),                # J (81), T (46)
}
"""Matching-sum definitions of the 20 non-closed-form constants (module notes)."""

H3_ACCELERATION = {"YM12": 0.1272}
"""h3 used in place of the published g-function to accelerate a sum.

The constants do not depend on h3 (module notes): it only decides how fast
the summands decay.  For Y^M_12, J (64b)'s g6(1) = 0.1332 leaves an m^-2
part in the summands; the recurrence implies 0.12720 +- 0.00003
(:func:`implied_h3`), and with that value they decay as m^-3 like the
others."""

CLOSED_FORM = {
    "XC11": 7 * float(zeta(3.0)) / 8,     # T (26): zeta(3, 1/2) / 8
    "XC12": -float(zeta(3.0)) / 8,        # T (27)
}
"""X^C constants at lambda = 1 (no sum)."""


def _h(gs, names):
    return [float(gs.get(g, 0)) if g else 0.0 for g in names]


def closed_form_singular(lam=Fraction(1)):
    """(p_f, l_f) of the near-field form of each NEAR_FIELD function (exact at lam).

    The pole and log coefficients in the normalisation of T (16)-(46), i.e.
    that of ``chainslit.hydro.pairlub`` at lambda = 1 (X^C, Z^M: none).
    """
    g = g_functions(lam)
    out = {}
    for name, (fn, _, _, _, (pole, log)) in CONSTANTS.items():
        pv = pole[0] * g[fn][pole[1]] if pole else Fraction(0)
        lv = log[0] * g[fn][log[1]] if log else Fraction(0)
        out[name] = (pv, lv)
    out["XC11"] = out["XC12"] = (Fraction(0), Fraction(0))
    return out


def summands(t, h1, h2, h3):
    """r_m = t_m - h1 - 2 h2/m + 4 h3/(m(m+2)) for m >= 1 (r_0 = 0)."""
    m = np.arange(len(t), dtype=float)
    r = np.zeros(len(t))
    r[1:] = t[1:] - h1 - 2 * h2 / m[1:] + 4 * h3 / (m[1:] * (m[1:] + 2))
    return r


def _tail(r, parity, order, fit_from):
    """Least-squares tail of sum_{m > order, parity} r_m.

    Model r_m = a/m^3 + b/m^4, fitted to the summands of that parity with
    fit_from <= m <= order and summed in closed form (Hurwitz zeta).
    """
    m0 = 2 if parity == "even" else 1
    m = np.arange(m0, order + 1, 2)
    mm = m[m >= fit_from].astype(float)
    # fit r m^3 = a + b/m (well conditioned)
    basis = np.vstack([np.ones_like(mm), 1 / mm]).T
    (a, b), *_ = np.linalg.lstsq(basis, r[mm.astype(int)] * mm**3, rcond=None)
    first = m[-1] + 2
    # sum over m = first, first + 2, ... of m^-p = 2^-p zeta(p, first / 2)
    return float(a * 2.0**-3 * zeta(3, first / 2) + b * 2.0**-4 * zeta(4, first / 2))


def constant_from_sequence(name, t, order=None, tail=True, accelerate=True):
    """Constant c_f of ``name`` (:data:`CONSTANTS`) from the summands t_m, m <= order.

    tail: add the fitted tail beyond ``order``; accelerate: use
    :data:`H3_ACCELERATION` (same limit, faster decay).
    Returns (value, tail estimate added).
    """
    fn, parity, hn, sign, _ = CONSTANTS[name]
    order = len(t) - 1 if order is None else int(order)
    h1, h2, h3 = _h(g_functions()[fn], hn)
    h3 = H3_ACCELERATION.get(name, h3) if accelerate else h3
    r = summands(t[:order + 1], h1, h2, h3)
    m0 = 2 if parity == "even" else 1
    partial = float(np.sum(r[m0:order + 1:2]))
    tl = _tail(r, parity, order, 2 * order // 3) if tail else 0.0
    base = (t[0] - h1 / 4 - h3) if parity == "even" else (h1 / 4 + 2 * h2 * math.log(2) - 2 * h3)
    return float(sign * (base + partial + tl)), float(sign * tl)


def near_field_constants(order=DEFAULT_ORDER, dtype=np.float64, sequences=None):
    """All 22 constants c_f at lambda = 1 with error estimates.

    Parameters
    ----------
    order : int, truncation order K of the sums (and of the recurrences).
    dtype : float type of the recurrence (float64 or longdouble).
    sequences : optional output of :func:`summand_sequences` (reused).

    Returns
    -------
    dict name -> (value, uncertainty, tail).  The uncertainty is
    2 max(|tail|, |c(K) - c(2K/3)|) (module notes); closed forms have 0.
    """
    seq = summand_sequences(order, dtype) if sequences is None else sequences
    out = {}
    for name in CONSTANTS:
        t = seq[CONSTANTS[name][0]]
        val, tl = constant_from_sequence(name, t, order)
        val_lo, _ = constant_from_sequence(name, t, (2 * order) // 3)
        out[name] = (val, 2 * max(abs(tl), abs(val - val_lo)), tl)
    for name, v in CLOSED_FORM.items():
        out[name] = (v, 0.0, 0.0)
    return {k: out[k] for k in _ORDER_OF_NAMES}


_ORDER_OF_NAMES = ("XA11", "XA12", "YA11", "YA12", "YB11", "YB12", "XC11", "XC12",
                   "YC11", "YC12", "XG11", "XG12", "YG11", "YG12", "YH11", "YH12",
                   "XM11", "XM12", "YM11", "YM12", "ZM11", "ZM12")


def implied_h3(name, t, fit_from=None):
    """The xi ln xi coefficient h3 implied by the summands t_m (m <= K).

    If the subtracted terms are right, t_m - h1 - 2 h2/m = -4 h3/(m(m+2))
    + O(m^-3); the estimate -(t_m - h1 - 2 h2/m) m(m+2)/4 = h3 + a/m + ... is
    fitted with (1, 1/m) over the summands of the sum's parity with
    fit_from <= m <= K (default K/2).  A wrong h1 or h2 would make the
    estimate grow like m or m^2.  With the published g-functions the fit
    reproduces h3 to the noise of the transient oscillation (<= 5e-4 at
    K >= 1500) for 19 of the 20 sums; Y^M_12 gives 0.1272, not J (64b)'s
    0.1332 (:data:`H3_ACCELERATION`).
    """
    fn, parity, hn, _, _ = CONSTANTS[name]
    h1, h2, _ = _h(g_functions()[fn], hn)
    k = len(t) - 1
    fit_from = k // 2 if fit_from is None else fit_from
    m = np.arange(2 if parity == "even" else 1, k + 1, 2)
    m = m[m >= fit_from].astype(float)
    est = -(t[m.astype(int)] - h1 - 2 * h2 / m) * m * (m + 2) / 4
    coef, *_ = np.linalg.lstsq(np.vstack([np.ones_like(m), 1 / m]).T, est, rcond=None)
    return float(coef[0])


def townsend_partial_sums(sequences):
    """The truncated sums of Townsend's reference implementation (2018/2023).

    Sums to m <= 100 (Y^M: 130; Z^M_11: 150, Z^M_12: 200) with the
    truncation convention of T (14a) (X^A_11, Y^A_11: minus 4 g3/(M(M+2));
    Y^A_12: minus 4 g3/((M-1)(M+1))).  Useful to compare with published
    six-digit lambda = 1 values, which are these partial sums.
    """
    limits = {"YM11": 130, "YM12": 130, "ZM11": 150, "ZM12": 200}
    out = {}
    for name, (fn, parity, hn, sign, _) in CONSTANTS.items():
        big_m = limits.get(name, 100)
        top = big_m if parity == "even" else big_m - 1
        val, _ = constant_from_sequence(name, sequences[fn], top, tail=False, accelerate=False)
        h3 = _h(g_functions()[fn], hn)[2]
        if name in ("XA11", "YA11"):
            val -= sign * 4 * h3 / (big_m * (big_m + 2))
        elif name == "YA12":
            val -= sign * 4 * h3 / ((big_m - 1) * (big_m + 1))
        out[name] = val
    return out


# ---------------------------------------------------------------------------
# Command line
# ---------------------------------------------------------------------------
def _near_field_table():
    from chainslit.hydro.pairlub import (
        NEAR_FIELD,  # the package is installed (make setup)
    )

    return NEAR_FIELD


def main(argv=None):
    """Print the constants next to chainslit.hydro.pairlub.NEAR_FIELD; return 0."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--order", type=int, default=DEFAULT_ORDER,
                    help=f"truncation order K of the sums (default {DEFAULT_ORDER}; >= 30)")
    ap.add_argument("--dtype", choices=("float64", "longdouble"), default="float64",
                    help="floating type of the recurrence")
    ap.add_argument("--townsend-partial", action="store_true",
                    help="also print the partial sums of Townsend's truncation (order >= 200)")
    ap.add_argument("--diagnostics", action="store_true",
                    help="also print the xi ln xi coefficients h3 implied by the summands")
    args = ap.parse_args(argv)
    if args.order < 30:
        ap.error("--order must be at least 30")
    dtype = np.float64 if args.dtype == "float64" else np.longdouble
    t0 = time.perf_counter()
    seq = summand_sequences(args.order, dtype)
    res = near_field_constants(args.order, dtype, sequences=seq)
    elapsed = time.perf_counter() - t0
    nf = _near_field_table()
    sing = closed_form_singular()
    partial = townsend_partial_sums(seq) if args.townsend_partial and args.order >= 200 else None
    print(f"Jeffrey-Onishi / Jeffrey near-field constants at lambda = 1, order K = {args.order} "
          f"({args.dtype}, {elapsed:.1f} s)")
    head = f"{'name':5} {'c_f (this script)':>18} {'uncert.':>8} {'tail':>9} {'NEAR_FIELD':>11} {'diff':>10}"
    if partial:
        head += f" {'Townsend-trunc.':>15}"
    print(head + "  p,l closed form")
    worst = 0.0
    for name, (val, err, tl) in res.items():
        p, lg, c = nf[name]
        ps, ls = sing[name]
        ok = "ok" if (abs(p - float(ps)) < 1e-15 and abs(lg - float(ls)) < 1e-15) else "MISMATCH"
        line = f"{name:5} {val:18.10f} {err:8.1e} {tl:9.1e} {c:11.6f} {c - val:+10.2e}"
        if partial:
            line += f" {partial[name]:15.8f}" if name in partial else f" {'':15}"
        print(line + f"  {ok}")
        worst = max(worst, abs(c - val))
    print(f"max |NEAR_FIELD - computed| = {worst:.2e}")
    if args.diagnostics:
        print("xi ln xi coefficient h3: published g-function vs implied by the summands "
              "(fit over K/2 <= m <= K)")
        for name, (fn, _, hn, _, _) in CONSTANTS.items():
            h3 = _h(g_functions()[fn], hn)[2]
            imp = implied_h3(name, seq[fn])
            print(f"{name:5} {h3:+.6f} {imp:+.6f} {imp - h3:+.1e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
