"""Dormand–Prince 5(4): the tableau and the pure pieces of one step (numba, ``cache=True``).

State vectors are (q, y, z, p_x, p_y, p_z) (see :mod:`chainslit.dynamics.stepper`);
the error norm covers q and p only.  Scheme: Dormand & Prince, J. Comput. Appl. Math.
6:19 (1980); dense output of order 4 (Shampine, Math. Comp. 46:135, 1986); starting
step and step control as in Hairer, Nørsett & Wanner, Solving ODEs I (1993), Secs. II.4–6.
None of these functions sees the point function, so all stay compiled when the
stepper itself runs interpreted.
"""
import math

import numpy as np
from numba import njit

# ------------------------------------------------------------------ tableau
DP_A = np.array([
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [1 / 5, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3 / 40, 9 / 40, 0.0, 0.0, 0.0, 0.0],
    [44 / 45, -56 / 15, 32 / 9, 0.0, 0.0, 0.0],
    [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0.0, 0.0],
    [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656, 0.0],
    [35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84],
])
"""Stage coefficients; row 6 is the 5th-order solution (FSAL: stage 7 is f(y_new))."""
DP_E = np.array([-71 / 57600, 0.0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40])
"""Error weights: (5th - 4th order solution) / h."""
DP_P = np.array([
    [1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
    [0.0, 0.0, 0.0, 0.0],
    [0.0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799],
    [0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
    [0.0, 127303824393 / 49829197408, -318862633887 / 49829197408,
     701980252875 / 199316789632],
    [0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
    [0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423],
])
"""Dense output: y(t + th h) = y + h sum_s K_s sum_k P[s, k] th^(k+1)."""
SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 10.0


@njit(cache=True, inline="always")
def dense_state(y0, hs, dq, theta, out):
    """Dense output at fraction theta of a step: out = y0 + hs * dq @ (th, th^2, th^3, th^4)."""
    for i in range(6):
        acc = 0.0
        pw = theta
        for k in range(4):
            acc += dq[i, k] * pw
            pw *= theta
        out[i] = y0[i] + hs * acc


@njit(cache=True, inline="always")
def error_norm(y, ynew, err, rtol, atol):
    """RMS of err/(atol + rtol max(|y|, |ynew|)) over q and p (y, z excluded)."""
    acc = 0.0
    for i in (0, 3, 4, 5):
        sc = atol + rtol * max(abs(y[i]), abs(ynew[i]))
        acc += (err[i] / sc) ** 2
    return math.sqrt(acc / 4.0)


@njit(cache=True, inline="always")
def bisect_px(y0, hs, dq, lo, hi, tmp):
    """Fraction in [lo, hi] where the dense p_x changes sign (bisection, 60 halvings)."""
    dense_state(y0, hs, dq, lo, tmp)
    s_lo = tmp[3] > 0.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        dense_state(y0, hs, dq, mid, tmp)
        if (tmp[3] > 0.0) == s_lo:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


@njit(cache=True, inline="always")
def bisect_q(y0, hs, dq, level, hi, tmp):
    """Fraction in [0, hi] where the dense q falls to ``level`` (q(0) > level >= q(hi))."""
    lo = 0.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        dense_state(y0, hs, dq, mid, tmp)
        if tmp[0] > level:
            lo = mid
        else:
            hi = mid
    return hi


@njit(cache=True, inline="always")
def initial_guess(y, k0, rtol, atol, max_step):
    """First trial step h0 and the scaled derivative norm d1 (Hairer, Norsett & Wanner 1993, II.4)."""
    d0 = 0.0
    d1 = 0.0
    for i in (0, 3, 4, 5):
        sc = atol + rtol * abs(y[i])
        d0 += (y[i] / sc) ** 2
        d1 += (k0[i] / sc) ** 2
    d0 = math.sqrt(d0 / 4.0)
    d1 = math.sqrt(d1 / 4.0)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    return min(h0, max_step), d1


@njit(cache=True, inline="always")
def initial_step(y, k0, k1, h0, d1, rtol, atol):
    """Initial step from the derivatives k0 at y and k1 at y + h0 k0 (ibid.): min(100 h0, h1)."""
    d2 = 0.0
    for i in (0, 3, 4, 5):
        sc = atol + rtol * abs(y[i])
        d2 += ((k1[i] - k0[i]) / sc) ** 2
    d2 = math.sqrt(d2 / 4.0) / h0
    h1 = max(1e-6, 1e-3 * h0) if max(d1, d2) <= 1e-15 else (0.01 / max(d1, d2)) ** 0.2
    return min(100.0 * h0, h1)


@njit(cache=True, inline="always")
def stage_state(y, K, s, hstep, out):
    """State of stage s: out = y + hstep sum_{j<s} DP_A[s, j] K[j]."""
    for i in range(6):
        acc = 0.0
        for j in range(s):
            acc += DP_A[s, j] * K[j, i]
        out[i] = y[i] + hstep * acc


@njit(cache=True, inline="always")
def local_error(K, hstep, err):
    """Embedded error estimate err = hstep sum_s DP_E[s] K[s] (5th minus 4th order)."""
    for i in range(6):
        acc = 0.0
        for s in range(7):
            acc += DP_E[s] * K[s, i]
        err[i] = hstep * acc


@njit(cache=True, inline="always")
def growth(en, rejected):
    """Step growth factor after an accepted step of error norm en (no growth right after a rejection)."""
    factor = MAX_FACTOR if en == 0.0 else min(MAX_FACTOR, SAFETY * en ** -0.2)
    return min(1.0, factor) if rejected else factor


@njit(cache=True, inline="always")
def dense_coefficients(K, dq):
    """Dense-output coefficients dq (6, 4) of the accepted step: dq = K^T DP_P."""
    for i in range(6):
        for k in range(4):
            acc = 0.0
            for s in range(7):
                acc += K[s, i] * DP_P[s, k]
            dq[i, k] = acc


@njit(cache=True, inline="always")
def px_sign(px, deadband):
    """Sign of p_x outside the dead band |p_x| <= deadband, else 0."""
    if px > deadband:
        return 1
    if px < -deadband:
        return -1
    return 0


@njit(cache=True, inline="always")
def crossing_fraction(y, ynew, hstep, dq, tmp):
    """Fraction of the step where p_x changes sign (0 when it changed inside the dead band)."""
    if (y[3] > 0.0) != (ynew[3] > 0.0):
        return bisect_px(y, hstep, dq, 0.0, 1.0, tmp)
    return 0.0


@njit(cache=True, inline="always")
def normalise_p(y, k):
    """Renormalise p = y[3:6] to unit length, and its derivative k[3:6] with it."""
    pn = math.sqrt(y[3] * y[3] + y[4] * y[4] + y[5] * y[5])
    for i in range(3, 6):
        y[i] /= pn
        k[i] /= pn
