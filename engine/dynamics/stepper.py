"""Embedded Dormand–Prince 5(4) stepper for single-chain orbits (numba, ``cache=True``).

Equations of motion (paper Eqs. 8a–b): r' = U(x, p), p' = Omega(x, p) x p,
with time in 1/gammadot and lengths in d.  A "point function"

    point(x, px, py, pz, coef, geom, out) -> status

fills ``out`` (OUT_SIZE = 17): U (3, gammadot d, lab frame), Omega (3,
gammadot), S row-major (9, eta gammadot d^3), the chain gap eps (d) and
d ln(eps)/dt (gammadot) of the sphere nearest to a wall (the lower wall for
x <= h/2, else the upper one); status 0 ok, 1 ok but extrapolated, 2 outside
the source's domain, 3 overlap or contact, >= 4 any other failure.  This is
the interface of :func:`chainslit.tables.kernel.table_point` (chainslit.dynamics.orbit_replay has
the analytic free chain and a wrapper of any source with ``response(x, p)``).

State y = (q, y, z, p_x, p_y, p_z) in one of three charts:

* chart 0: q = x, the centre height;
* chart 1 (2): q = ln eps, the gap of the chain to the lower (upper) wall;
  used while the gap is below ``log_gap`` (default 1e-2), so that gaps down
  to the floor (default 1e-10) keep full relative accuracy: dq/dt is the
  point function's d ln(eps)/dt, O(1) near contact (docs/integrator.md).

p is integrated as a vector (p' = Omega x p, renormalised after every step),
so theta = 0 is harmless.  The error norm covers q and p only: y and z never
feed back, so the convective velocity stays out of the step size control
(paper Sec. II B).  Events located on the dense output: crossings of p_x = 0
(the flow–vorticity plane), the gap floor, interior minima of the gap.
Scheme: Dormand & Prince, J. Comput. Appl. Math. 6:19 (1980), dense output of
order 4 (Shampine, Math. Comp. 46:135, 1986), as in Hairer, Nørsett & Wanner,
Solving ODEs I (1993), Secs. II.4–6.  :func:`dp45` has an explicit signature
whose first argument is a first-class function type: it is cached once for
every compiled point function and never goes stale when the table kernel's
module changes.  The same code runs interpreted (:func:`interpreted`) with a
Python point function: that is how the direct engine drives it.  Each piece of a
step is a small compiled helper: the starting step, one trial step (its stages),
the error estimate and step growth, dense output, event location and recording.
"""
import functools
import math
import types as pytypes

import numpy as np
from numba import njit, types

from chainslit.dynamics.rk import (
    MIN_FACTOR,
    SAFETY,
    bisect_q,
    crossing_fraction,
    dense_coefficients,
    dense_state,
    error_norm,
    growth,
    initial_guess,
    initial_step,
    local_error,
    normalise_p,
    px_sign,
    stage_state,
)

OUT_SIZE = 17

# ------------------------------------------------------------------ codes
STOP_T_END, STOP_CROSSINGS, STOP_GAP_FLOOR, STOP_OUTSIDE = 0, 1, 2, 3
STOP_OVERLAP, STOP_NONFINITE, STOP_STEP, STOP_MAX_STEPS, STOP_BUFFER = 4, 5, 6, 7, 8
STOP_NAMES = {
    STOP_T_END: "t_end", STOP_CROSSINGS: "periods", STOP_GAP_FLOOR: "gap_floor",
    STOP_OUTSIDE: "outside_table", STOP_OVERLAP: "overlap", STOP_NONFINITE: "nonfinite",
    STOP_STEP: "step_size", STOP_MAX_STEPS: "max_steps", STOP_BUFFER: "buffer_full",
}
"""Why :func:`dp45` returned (the ``Orbit.status`` strings)."""
POINT_OK, POINT_EXTRAPOLATED, POINT_OUTSIDE, POINT_OVERLAP, POINT_FAILED = 0, 1, 2, 3, 4
_TOO_CLOSE = -1  # internal: an x-chart step that would end too near a wall
DEADBAND_ATOL = 10.0
"""|p_x| below DEADBAND_ATOL * atol counts as in the flow–vorticity plane (below the
tolerance a log-rolling chain's p_x is noise, which must not count as crossings)."""

C_T_END, C_RTOL, C_ATOL, C_FLOOR, C_LOG_GAP, C_N, C_H = 0, 1, 2, 3, 4, 5, 6
C_MAX_STEPS, C_STOP_CROSSINGS, C_FIRST_STEP, C_MAX_STEP = 7, 8, 9, 10
CTRL_SIZE = 11  # ctrl slots above
# istate slots: chart, sign of p_x at the last point, crossings so far, steps so far, fresh start
I_CHART, I_SIGN, I_NCROSS, I_STEPS, I_FRESH = 0, 1, 2, 3, 4
# info slots (per call)
N_REC, N_CROSS, N_EVAL, N_ACCEPT, N_REJECT, EPS_MIN, T_EPS_MIN = 0, 1, 2, 3, 4, 5, 6
INFO_SIZE = 7

_f8, _i8 = types.float64, types.int64
_A1 = types.Array(types.float64, 1, "C")
_A2 = types.Array(types.float64, 2, "C")
_A3 = types.Array(types.float64, 3, "C")
_I1 = types.Array(types.int64, 1, "C")
POINT_SIG = _i8(_f8, _f8, _f8, _f8, _A3, _A1, _A1)
"""Signature of a compiled point function (x, px, py, pz, coef, geom, out) -> status."""
POINT_TYPE = types.FunctionType(POINT_SIG)
DP45_SIG = _i8(POINT_TYPE, _A3, _A1, _A1, _A1, _A1, _I1,
               _A1, _A2, _I1, _A1, _A1, _A2, _I1, _A1, _A3, _A1, _I1, _A1)


# ------------------------------------------------------------------ small pure kernels
@njit(cache=True)
def chart_x(chart, q, px, n, h):
    """Centre height x (d) of a state with first coordinate q in ``chart``; px = p_x of unit p."""
    if chart == 0:
        return q
    e = 0.5 + 0.5 * (n - 1.0) * abs(px) + math.exp(q)
    if chart == 1:
        return e
    return h - e


@njit(cache=True)
def wall_gaps(chart, q, x, px, n, h):
    """(lower, upper) gaps (d) of the chain; the chart's own gap is exp(q), to full accuracy."""
    if not math.isfinite(h):
        return math.inf, math.inf  # no walls (h = inf, docs/contract.md)
    ext = 0.5 + 0.5 * (n - 1.0) * abs(px)
    lo = x - ext
    up = h - x - ext
    if chart == 1:
        lo = math.exp(q)
    elif chart == 2:
        up = math.exp(q)
    return lo, up


@njit(cache=True)
def derivative(status, chart, n, h, x, yv, pn, o, k):
    """Fill the time derivative k (6,) from a point output o; returns the status (>= 2: failure).

    yv: the state (q, y, z, p) with unnormalised p; pn: |p|.  dq/dt is U_x in chart 0 and
    d ln(eps)/dt of the chart's wall otherwise: the point function's value when
    its nearest wall is the chart's, else (U_x -/+ (n-1)/2 sgn(p_x) p_x')/eps.
    """
    if status >= 2:
        return status
    for i in range(6):
        if not math.isfinite(o[i]):
            return POINT_FAILED
    k[1] = o[1]
    k[2] = o[2]
    k[3] = o[4] * yv[5] - o[5] * yv[4]
    k[4] = o[5] * yv[3] - o[3] * yv[5]
    k[5] = o[3] * yv[4] - o[4] * yv[3]
    if chart == 0:
        k[0] = o[0]
        return status
    lower = chart == 1
    if lower == (not x > 0.5 * h) and math.isfinite(o[16]):
        k[0] = o[16]
    else:
        sg = 1.0 if yv[3] >= 0.0 else -1.0
        dpx = k[3] / pn
        v = o[0] if lower else -o[0]
        k[0] = (v - 0.5 * (n - 1.0) * sg * dpx) / math.exp(yv[0])
    if not math.isfinite(k[0]):
        return POINT_FAILED
    return status


@njit(cache=True)
def chain_gap_of(chart, y, n, h):
    """Chain gap (d, smallest over both walls) of a state y (6,) in ``chart``."""
    pn = math.sqrt(y[3] * y[3] + y[4] * y[4] + y[5] * y[5])
    px = y[3] / pn
    x = chart_x(chart, y[0], px, n, h)
    lo, up = wall_gaps(chart, y[0], x, px, n, h)
    return min(lo, up)


@njit(cache=True)
def _min_gap(chart, y0, hs, dq, hi, n, h, tmp):
    """Golden-section minimum of the chain gap over fractions [0, hi]: (fraction, gap)."""
    g = 0.6180339887498949
    a, b = 0.0, hi
    c = b - g * (b - a)
    d = a + g * (b - a)
    dense_state(y0, hs, dq, c, tmp)
    fc = chain_gap_of(chart, tmp, n, h)
    dense_state(y0, hs, dq, d, tmp)
    fd = chain_gap_of(chart, tmp, n, h)
    for _ in range(80):
        if fc < fd:
            b, d, fd = d, c, fc
            c = b - g * (b - a)
            dense_state(y0, hs, dq, c, tmp)
            fc = chain_gap_of(chart, tmp, n, h)
        else:
            a, c, fc = c, d, fd
            d = a + g * (b - a)
            dense_state(y0, hs, dq, d, tmp)
            fd = chain_gap_of(chart, tmp, n, h)
    if fc < fd:
        return c, fc
    return d, fd


@njit(cache=True)
def _stop_code(fail):
    """Stop code for a point failure status."""
    if fail == POINT_OUTSIDE:
        return STOP_OUTSIDE
    if fail == POINT_OVERLAP:
        return STOP_OVERLAP
    return STOP_NONFINITE


@njit(cache=True, inline="always")
def chart_from_x(lo, up, log_gap, y):
    """Chart for a state now in the x chart with wall gaps (lo, up): the log chart of the nearer
    wall when its gap is below log_gap (y[0] becomes ln gap), else 0 (y unchanged)."""
    if min(lo, up) < log_gap:
        if lo <= up:
            y[0] = math.log(lo)
            return 1
        y[0] = math.log(up)
        return 2
    return 0


@njit(cache=True)
def _switch_chart(chart, y, x, n, h, log_gap):
    """Chart for the next step; updates y[0].

    Log charts below log_gap, back to x above 2 log_gap; the other wall's log
    chart once its gap is below half this wall's (hysteresis: no flip-flop).
    """
    px = y[3]
    lo, up = wall_gaps(chart, y[0], x, px, n, h)
    if chart == 0:
        return chart_from_x(lo, up, log_gap, y)
    own, other = (lo, up) if chart == 1 else (up, lo)
    if other < 0.5 * own:
        y[0] = math.log(other)
        return 3 - chart
    if own > 2.0 * log_gap:
        y[0] = x
        return 0
    return chart


# ------------------------------------------------------------------ pieces of one step
@njit(cache=True, inline="always")
def _record(r, t, y, chart, x, gap, out, status, T, YC, CH, X, GAP, OUT, PST, HS):
    """Write record r: time, state in its chart, centre height, chain gap, point output, status."""
    T[r] = t
    YC[r, :] = y
    CH[r] = chart
    X[r] = x
    GAP[r] = gap
    OUT[r, :] = out
    PST[r] = status
    HS[r] = 0.0


@njit(cache=True, inline="always")
def _finish(y, t, hstep, chart, last_sign, ncross, steps, state, fstate, istate):
    """Hand the final state, time, next step and counters back to the caller's arrays."""
    for i in range(6):
        state[i] = y[i]
    fstate[0] = t
    fstate[1] = hstep
    istate[I_CHART] = chart
    istate[I_SIGN] = last_sign
    istate[I_NCROSS] = ncross
    istate[I_STEPS] = steps
    istate[I_FRESH] = 0


@njit(cache=True, inline="always")
def _locate_events(y, ynew, hstep, dq, chart, log_floor, t, last_sign, deadband, stop_cross,
                   ncross, n_cr, TC, DC, tmp):
    """Events inside an accepted step, located on its dense output.

    The gap floor (log charts: q falls below ln floor) and crossings of p_x = 0 outside
    the dead band; a crossing is recorded in TC/DC (time, new sign). Returns (th_stop,
    kind, last_sign, ncross, n_cr): the fraction of the step where the orbit stops
    (2 if it goes on) and why (STOP_GAP_FLOOR, STOP_CROSSINGS, or -1).
    """
    th_stop = 2.0
    kind = -1
    if chart != 0 and ynew[0] < log_floor:
        th_stop = bisect_q(y, hstep, dq, log_floor, 1.0, tmp)
        kind = STOP_GAP_FLOOR
    s_new = px_sign(ynew[3], deadband)
    if last_sign != 0 and s_new != 0 and s_new != last_sign:
        th = crossing_fraction(y, ynew, hstep, dq, tmp)
        if th < th_stop:
            TC[n_cr] = t + th * hstep
            DC[n_cr] = s_new
            n_cr += 1
            ncross += 1
            if stop_cross > 0 and ncross >= stop_cross:
                th_stop = th
                kind = STOP_CROSSINGS
        last_sign = s_new
    elif last_sign == 0 and s_new != 0:
        last_sign = s_new
    return th_stop, kind, last_sign, ncross, n_cr


@njit(cache=True, inline="always")
def _first_crossing(px, dpx, t, deadband, last_sign, TC, DC):
    """On a fresh start: (sign of p_x, crossings recorded). A start inside the dead band that
    leaves it counts as a crossing at t (recorded in TC[0], DC[0]); one that stays keeps
    ``last_sign``."""
    if abs(px) <= deadband:
        if abs(dpx) > deadband:
            sign = 1 if dpx > 0.0 else -1
            TC[0] = t
            DC[0] = sign
            return sign, 1
        return last_sign, 0
    return (1 if px > 0.0 else -1), 0


# ------------------------------------------------------------------ calls of the point function
@njit(cache=True, inline="always")
def _evaluate(point, coef, geom, chart, n, h, y, out, k):
    """Point function at state y (unnormalised p) and the time derivative k (6,); returns its status."""
    pn = math.sqrt(y[3] * y[3] + y[4] * y[4] + y[5] * y[5])
    x = chart_x(chart, y[0], y[3] / pn, n, h)
    s = point(x, y[3] / pn, y[4] / pn, y[5] / pn, coef, geom, out)
    return derivative(s, chart, n, h, x, y, pn, out, k)


@njit(cache=True, inline="always")
def _trial_step(point, coef, geom, chart, n, h, y, K, outs, st, hstep, ytmp):
    """Stages 1..6 of one trial step of size hstep from y (K[0] = f(y) given).

    Fills K, outs and st per stage and leaves the 5th-order solution in ytmp.
    Returns (failure status of the first failing stage or 0, point evaluations).
    """
    for s in range(1, 7):
        stage_state(y, K, s, hstep, ytmp)
        st[s] = _evaluate(point, coef, geom, chart, n, h, ytmp, outs[s], K[s])
        if st[s] >= 2:
            return st[s], s
    return 0, 6


@njit(cache=True, inline="always")
def _starting_step(point, coef, geom, chart, n, h, y, K, outs, ytmp, ctrl):
    """The first step size: ctrl's C_FIRST_STEP if > 0, else Hairer, Norsett & Wanner's
    estimate (one extra point evaluation). Returns (step, evaluations)."""
    if ctrl[C_FIRST_STEP] > 0.0:
        return ctrl[C_FIRST_STEP], 0
    h0, d1 = initial_guess(y, K[0], ctrl[C_RTOL], ctrl[C_ATOL], ctrl[C_MAX_STEP])
    for i in range(6):
        ytmp[i] = y[i] + h0 * K[0, i]
    s1 = _evaluate(point, coef, geom, chart, n, h, ytmp, outs[1], K[1])
    if s1 >= 2:
        return 1e-3 * h0, 1
    return initial_step(y, K[0], K[1], h0, d1, ctrl[C_RTOL], ctrl[C_ATOL]), 1


# ------------------------------------------------------------------ the stepper
@njit(DP45_SIG, cache=True)
def dp45(point, coef, geom, ctrl, state, fstate, istate,
         T, YC, CH, X, GAP, OUT, PST, HS, DQ, TC, DC, info):
    """Integrate one orbit from ``state`` (chart istate[0]) at time fstate[0] until a stop.

    point, coef, geom: the point function and its arrays.  ctrl (CTRL_SIZE,):
    t_end, rtol, atol, gap floor (d), log_gap (d), n, h (d; inf: no walls),
    max_steps, stop after this many crossings of p_x = 0 (0: never), first
    and max step (1/gammadot; first 0: automatic).  In/out: state (6,) in
    chart istate[0]; fstate (time, next step); istate (chart, sign of p_x at
    the last point or 0, crossings and steps so far, 1 on a fresh start).
    Record buffers (cap,): T time, YC state in its chart CH, X centre
    height, GAP chain gap, OUT point output (cap, 17), PST point status; HS,
    DQ (cap, 6, 4): step and dense coefficients of the segment starting at a
    record (HS 0: none).  TC, DC: crossing times and directions (sign p_x
    takes).  info (INFO_SIZE,): records, crossings, evaluations, accepted
    and rejected steps, smallest gap and its time.  Returns a STOP_* code;
    STOP_BUFFER: buffers full, call again with the updated state.
    """
    t_end = ctrl[C_T_END]
    rtol = ctrl[C_RTOL]
    atol = ctrl[C_ATOL]
    floor = ctrl[C_FLOOR]
    log_gap = ctrl[C_LOG_GAP]
    n = ctrl[C_N]
    hw = ctrl[C_H]
    max_steps = int(ctrl[C_MAX_STEPS])
    stop_cross = int(ctrl[C_STOP_CROSSINGS])
    max_step = ctrl[C_MAX_STEP]
    walls = math.isfinite(hw)
    log_floor = math.log(floor)
    deadband = DEADBAND_ATOL * atol
    cap = T.shape[0]
    capc = TC.shape[0]
    t = fstate[0]
    hstep = fstate[1]
    chart = istate[I_CHART]
    last_sign = istate[I_SIGN]
    ncross = istate[I_NCROSS]
    steps = istate[I_STEPS]
    y = state.copy()
    K = np.zeros((7, 6))
    outs = np.zeros((7, OUT_SIZE))
    st = np.zeros(7, dtype=np.int64)
    ytmp = np.empty(6)
    ynew = np.empty(6)
    err = np.empty(6)
    tmp = np.empty(6)
    dq = np.empty((6, 4))
    n_acc = n_rej = n_cr = 0
    status = -1

    st[0] = _evaluate(point, coef, geom, chart, n, hw, y, outs[0], K[0])
    n_eval = 1
    pn = math.sqrt(y[3] * y[3] + y[4] * y[4] + y[5] * y[5])
    x = chart_x(chart, y[0], y[3] / pn, n, hw)
    lo, up = wall_gaps(chart, y[0], x, y[3] / pn, n, hw)
    _record(0, t, y, chart, x, min(lo, up), outs[0], st[0], T, YC, CH, X, GAP, OUT, PST, HS)
    n_rec = 1
    eps_min = GAP[0]
    t_eps_min = t
    if st[0] >= 2:
        status = _stop_code(st[0])
    elif walls and GAP[0] <= floor:
        status = STOP_GAP_FLOOR
    elif istate[I_FRESH] == 1:
        last_sign, n_cr = _first_crossing(y[3] / pn, K[0, 3], t, deadband, last_sign, TC, DC)
        ncross += n_cr
        if n_cr and stop_cross > 0 and ncross >= stop_cross:
            status = STOP_CROSSINGS
    if status < 0 and hstep <= 0.0:
        hstep, evals = _starting_step(point, coef, geom, chart, n, hw, y, K, outs, ytmp, ctrl)
        n_eval += evals

    while status < 0:
        if t >= t_end:
            status = STOP_T_END
            break
        if steps >= max_steps:
            status = STOP_MAX_STEPS
            break
        if n_rec >= cap or n_cr + 2 > capc:
            status = STOP_BUFFER
            break
        h_min = 1e-12 * max(1.0, abs(t))
        hstep = max(min(hstep, max_step), h_min)
        last = False
        if t + hstep >= t_end:
            hstep = t_end - t
            last = True
        rejected = False
        factor = 1.0
        while True:  # trial steps until one is accepted
            fail, evals = _trial_step(point, coef, geom, chart, n, hw, y, K, outs, st, hstep, ytmp)
            n_eval += evals
            if fail == 0:
                for i in range(6):
                    ynew[i] = ytmp[i]
                if walls and chart == 0 and chain_gap_of(0, ynew, n, hw) < 0.25 * log_gap:
                    fail = _TOO_CLOSE
            if fail != 0:
                n_rej += 1
                if hstep <= h_min:
                    status = _stop_code(fail) if fail > 0 else STOP_STEP
                    break
                hstep = max(h_min, hstep * (0.5 if fail == _TOO_CLOSE else 0.25))
                last = False
                rejected = True
                continue
            local_error(K, hstep, err)
            en = error_norm(y, ynew, err, rtol, atol)
            if en <= 1.0:
                factor = growth(en, rejected)
                break
            n_rej += 1
            if hstep <= h_min:
                status = STOP_STEP
                break
            hstep = max(h_min, hstep * max(MIN_FACTOR, SAFETY * en ** -0.2))
            last = False
            rejected = True
        if status >= 0:
            break

        # accepted step [t, t + hstep]
        n_acc += 1
        steps += 1
        t_new = t_end if last else t + hstep
        dense_coefficients(K, dq)
        th_stop, kind, last_sign, ncross, n_cr = _locate_events(
            y, ynew, hstep, dq, chart, log_floor, t, last_sign, deadband, stop_cross, ncross, n_cr,
            TC, DC, tmp)
        if walls and outs[0, 16] < 0.0 and (outs[6, 16] > 0.0 or kind >= 0):
            th, g = _min_gap(chart, y, hstep, dq, min(th_stop, 1.0), n, hw, tmp)
            g = max(g, floor) if kind == STOP_GAP_FLOOR else g  # bisection round-off
            if g < eps_min:
                eps_min = g
                t_eps_min = t + th * hstep
        if kind >= 0:  # stop inside the step: state and point output at the event
            dense_state(y, hstep, dq, th_stop, ynew)
            if kind == STOP_GAP_FLOOR:
                ynew[0] = log_floor
            t_new = t + th_stop * hstep
            st[6] = _evaluate(point, coef, geom, chart, n, hw, ynew, outs[6], K[6])
            n_eval += 1
        normalise_p(ynew, K[6])
        xnew = chart_x(chart, ynew[0], ynew[3], n, hw)
        lo, up = wall_gaps(chart, ynew[0], xnew, ynew[3], n, hw)
        g = min(lo, up)
        HS[n_rec - 1] = hstep
        DQ[n_rec - 1, :, :] = dq
        if kind < 0:
            new_chart = _switch_chart(chart, ynew, xnew, n, hw, log_gap) if walls else 0
            if new_chart != chart:
                chart = new_chart
                st[6] = derivative(st[6], chart, n, hw, xnew, ynew, 1.0, outs[6], K[6])
        _record(n_rec, t_new, ynew, chart, xnew, g, outs[6], st[6], T, YC, CH, X, GAP, OUT, PST, HS)
        n_rec += 1
        if g < eps_min:
            eps_min = g
            t_eps_min = t_new
        t = t_new
        for i in range(6):
            y[i] = ynew[i]
            K[0, i] = K[6, i]
        for i in range(OUT_SIZE):
            outs[0, i] = outs[6, i]
        st[0] = st[6]
        if kind >= 0:
            status = kind
            break
        if st[6] >= 2:
            status = _stop_code(st[6])
            break
        if walls and g <= floor:
            status = STOP_GAP_FLOOR
            break
        if not last:
            hstep *= factor

    _finish(y, t, hstep, chart, last_sign, ncross, steps, state, fstate, istate)
    info[N_REC] = n_rec
    info[N_CROSS] = n_cr
    info[N_EVAL] = n_eval
    info[N_ACCEPT] = n_acc
    info[N_REJECT] = n_rej
    info[EPS_MIN] = eps_min
    info[T_EPS_MIN] = t_eps_min
    return status


_POINT_CALLERS = ("_evaluate", "_trial_step", "_starting_step", "dp45")
"""The functions that call the point function (the rest never see it)."""


@functools.cache
def interpreted():
    """:func:`dp45` run by the Python interpreter, for a point function that is plain Python.

    The functions of :data:`_POINT_CALLERS` are rebuilt from their Python source
    (``py_func``) around one shared namespace, so that each calls the others'
    interpreted twins; every helper that never sees the point function stays compiled.
    This is how the direct engine drives the same stepper.
    """
    namespace = dict(globals())
    for name in _POINT_CALLERS:
        f = globals()[name].py_func
        namespace[name] = pytypes.FunctionType(f.__code__, namespace, name, f.__defaults__,
                                               f.__closure__)
    return namespace["dp45"]
