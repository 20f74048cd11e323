"""Single-chain orbits: ``chainslit.replay(source, x0, p0, t_end) -> Orbit``.

A source is a :class:`chainslit.tables.table.Table` (compiled stepper over the table
kernel), :class:`FreeChain` (analytic free space, compiled), or anything
with ``response(x, p)``, ``n`` and ``h`` such as :class:`chainslit.Direct`
(the same stepper, interpreted, calling back).  The protocol a source follows
(what it must have, what each entry point needs) is docs/sources.md; :func:`source_parts`
checks it.  Units: lengths in d, time in 1/gammadot, U in gammadot d, Omega in gammadot,
S in eta gammadot d^3.

Periods come from crossings of p_x = 0 (p in the flow–vorticity plane,
phi = pi/2 mod pi): successive same-direction crossings are one period T
apart.  By the symmetry S3 of docs/reduction.md (rotation by pi about the
wall normal plus flow reversal) an orbit is time-symmetric about every
crossing t_c: x(t_c + s) = x(t_c - s), p_x(t_c + s) = -p_x(t_c - s),
p_y, p_z even; so consecutive crossings are exactly T/2 apart.  Both serve
as checks (:attr:`Orbit.symmetry_error`, :attr:`Orbit.period_from_half`).
"""
import copy
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from numba import njit
from numba.extending import is_jitted
from numpy.typing import ArrayLike

from chainslit import flows
from chainslit.chain import geometry
from chainslit.chain.orient import E_A
from chainslit.chain.registry import chain_response
from chainslit.dynamics import stepper as ig

STATUS_TEXT = {
    "t_end": "reached t_end",
    "periods": "completed the requested number of periods",
    "gap_floor": "the chain gap fell to the gap floor",
    "outside_table": "left the table's domain (a chain longer than the slit jammed "
                     "beyond the tabulated tilt: both ends within the table's eps_min)",
    "overlap": "the source reported overlap or contact with a wall",
    "nonfinite": "the source returned a non-finite response",
    "step_size": "the step size collapsed",
    "max_steps": "reached max_steps",
}
"""Orbit.status -> explanation (Orbit.message adds the time and values)."""


@dataclass
class Orbit:
    """One replayed orbit, sampled at the accepted steps (and at every stop and crossing event).

    Attributes
    ----------
    t : (m,) times (1/gammadot).
    r : (m, 3) centre of symmetry (d); x is the wall-normal height.
    p : (m, 3) unit orientation.
    theta, phi : (m,) paper Eq. 9 angles (rad): theta = arccos p_z from the
        vorticity axis; phi = atan2(p_y, p_x) from the wall normal, unwrapped
        (continuous in time, starting in (-pi, pi]).
    gap : (m,) chain gap (d), smallest over spheres and walls (inf: no walls).
    U, Omega : (m, 3) lab-frame velocity (gammadot d), angular velocity (gammadot).
    S : (m, 3, 3) stresslet (eta gammadot d^3); divide by S_INF for the paper's units.
    period : T (1/gammadot) between the first two same-direction crossings; nan if not closed.
    period_from_half : 2 x (first crossing interval), T by symmetry S3; nan if < 2 crossings.
    eps_min, t_eps_min : smallest chain gap (d) along the orbit (dense output) and its time.
    status : why it stopped (a key of STATUS_TEXT); message : the same in words.
    crossings, directions : times of p_x = 0 and the sign p_x takes after each.
    symmetry_error : max |deviation| from the S3 time reversal about the crossing with
        the widest two-sided window (x in d, p dimensionless); nan if none.
    closure_error : max |state(t_c0 + T) - state(t_c0)| over (x, p); nan if not closed.
    extrapolated : whether the source extrapolated (a table below its eps_min).
    chart : (m,) what was integrated from each point: 0 x, 1 (2) ln gap to the lower (upper) wall.
    n_steps, n_rejected, n_evaluations : stepper counts; seconds : wall time.
    source, options : description of the source and the replay options.
    """

    t: np.ndarray
    r: np.ndarray
    p: np.ndarray
    theta: np.ndarray
    phi: np.ndarray
    gap: np.ndarray
    U: np.ndarray
    Omega: np.ndarray
    S: np.ndarray
    period: float
    period_from_half: float
    eps_min: float
    t_eps_min: float
    status: str
    message: str
    crossings: np.ndarray
    directions: np.ndarray
    symmetry_error: float
    closure_error: float
    extrapolated: bool
    chart: np.ndarray
    n_steps: int
    n_rejected: int
    n_evaluations: int
    seconds: float
    source: dict
    options: dict
    _dense: dict = field(repr=False, default_factory=dict)
    contact_force: np.ndarray = None
    """With a contact model: the magnitude of the contact force (eta gammadot d^2) at each
    sample, once filled (chainslit.dynamics.contact_dynamics.contact_forces); else None."""

    def at(self, times):
        """Dense output (4th order) at ``times`` in [t[0], t[-1]]: dict t, r, p, theta, phi, gap."""
        d = self._dense
        tt = np.atleast_1d(np.asarray(times, dtype=float))
        if tt.size and (tt.min() < self.t[0] - 1e-12 or tt.max() > self.t[-1] + 1e-12):
            raise ValueError(f"times must lie in [{self.t[0]:g}, {self.t[-1]:g}]")
        if len(self.t) < 2:
            y = np.repeat(d["yc"][:1], len(tt), axis=0)
            seg = np.zeros(len(tt), dtype=int)
        else:
            seg = np.clip(np.searchsorted(self.t, tt, side="right") - 1, 0, len(self.t) - 2)
            hs = d["hs"][seg]
            th = (tt - self.t[seg]) / hs
            pw = np.stack([th, th ** 2, th ** 3, th ** 4], axis=1)
            y = d["yc"][seg] + hs[:, None] * np.einsum("mik,mk->mi", d["dq"][seg], pw)
        chart = d["chart"][seg]
        p = y[:, 3:6] / np.linalg.norm(y[:, 3:6], axis=1)[:, None]
        n, h = d["n"], d["h"]
        ext = 0.5 + 0.5 * (n - 1) * np.abs(p[:, 0])
        with np.errstate(over="ignore"):
            e = np.exp(np.where(chart == 0, 0.0, y[:, 0]))
        x = np.where(chart == 0, y[:, 0], np.where(chart == 1, ext + e, h - ext - e))
        lo = np.where(chart == 1, e, x - ext)
        up = np.where(chart == 2, e, h - x - ext) if math.isfinite(h) else np.full_like(x, np.inf)
        gap = np.minimum(lo, up) if math.isfinite(h) else np.full_like(x, np.inf)
        theta, phi = angles_of(p)
        return {"t": tt, "r": np.stack([x, y[:, 1], y[:, 2]], axis=1), "p": p,
                "theta": theta, "phi": phi, "gap": gap}

    def table_rows(self):
        """(header, rows) of the trajectory: t, r, p, angles (deg), gap, U, Omega, S/S_INF."""
        header = ("t", "x", "y", "z", "px", "py", "pz", "theta_deg", "phi_deg", "gap",
                  "Ux", "Uy", "Uz", "Omega_x", "Omega_y", "Omega_z",
                  "Sxx/S_INF", "Sxy/S_INF", "Sxz/S_INF", "Syy/S_INF", "Syz/S_INF", "Szz/S_INF",
                  "S1/S_INF", "S2/S_INF")
        s = self.S / geometry.S_INF
        cols = [self.t, *self.r.T, *self.p.T, np.degrees(self.theta), np.degrees(self.phi),
                self.gap, *self.U.T, *self.Omega.T, s[:, 0, 0], s[:, 0, 1], s[:, 0, 2],
                s[:, 1, 1], s[:, 1, 2], s[:, 2, 2], s[:, 1, 1] - s[:, 0, 0],
                s[:, 0, 0] - s[:, 2, 2]]
        return header, np.stack(cols, axis=1)

    def to_csv(self, path):
        """Write :meth:`table_rows` as CSV (a ``#`` comment line gives units and the summary)."""
        header, rows = self.table_rows()
        note = (f"# units: lengths d, time 1/gammadot, U gammadot d, Omega gammadot; "
                f"S over S_INF = 5 pi/12 eta gammadot d^3; {self.summary()}")
        np.savetxt(path, rows, delimiter=",", header=note + "\n" + ",".join(header),
                   comments="", fmt="%.12g")

    def summary(self):
        """One line: period, eps_min, status."""
        return (f"period {self.period:.8g}, eps_min {self.eps_min:.6g} at t = "
                f"{self.t_eps_min:.6g}, status {self.status} ({self.message})")


def angles_of(p):
    """Paper Eq. 9 angles of p (m, 3): theta = arccos p_z, phi = unwrapped atan2(p_y, p_x)."""
    p = np.asarray(p, dtype=float)
    theta = np.arctan2(np.hypot(p[:, 0], p[:, 1]), p[:, 2])
    phi = np.unwrap(np.arctan2(p[:, 1], p[:, 0])) if len(p) else np.zeros(0)
    return theta, phi


# --------------------------------------------------------------------------
# sources
# --------------------------------------------------------------------------
@dataclass(frozen=True)
class PointKernel:
    """Compiled point function with its arrays (see chainslit.dynamics.stepper)."""

    coef: np.ndarray
    geom: np.ndarray
    point: object


class FreeChain:
    """Analytic free-space source for the engine's free chain (no walls, h = inf).

    Omega = Omega_inf + B_N p x (E.p) (Bretherton), U = v(x), and the stresslet
    of an axisymmetric body S = a (p.E.p)(pp - I/3) + b (p(E.p) + (E.p)p -
    2/3 (p.E.p) I) + c E, for the ambient ``flow`` (chainslit.flows, linear, shearing along
    y; default the paper's v = x e_y); B_N and (a, b, c) are fitted to
    ``chain_response(n, inf, 0, p, model)`` at four orientations in the unit shear
    (``fit_residual``: the largest misfit, eta gammadot d^3 and gammadot).
    """

    def __init__(self, n, model="free", flow=None, **options):
        from chainslit.chain.freechains import bretherton_constant

        self.n, self.h = geometry.check_n(n), math.inf
        self.model, self.options = model, dict(options)
        self.b = bretherton_constant(self.n, model, **options)
        probes = np.array([[0.48, 0.6, 0.64], [0.9, 0.1, -0.42], [-0.2, 0.7, 0.3],
                           [0.1, -0.3, 0.95]])
        rows, rhs, resp = [], [], []
        for p in probes / np.linalg.norm(probes, axis=1)[:, None]:
            r = chain_response(self.n, math.inf, 0.0, p, model=model, **options)
            ep = E_A @ p
            pep = p @ ep
            basis = (pep * (np.outer(p, p) - np.eye(3) / 3),
                     np.outer(p, ep) + np.outer(ep, p) - 2 / 3 * pep * np.eye(3), E_A)
            rows.append(np.stack([m.ravel() for m in basis], axis=1))
            rhs.append(r.S.ravel())
            resp.append((p, r))
        coef, *_ = np.linalg.lstsq(np.concatenate(rows), np.concatenate(rhs), rcond=None)
        self.flow = flows.DEFAULT
        self.kernel = PointKernel(coef=np.zeros((1, 1, 1)),
                                  geom=np.array([self.n, self.b, *coef,
                                                 *self.flow.kernel_vector(math.inf)]),
                                  point=free_point)
        misfit = 0.0
        for p, r in resp:
            _, om, s = self.response(0.0, p)
            misfit = max(misfit, np.abs(s - r.S).max(), np.abs(om - r.Omega).max())
        self.fit_residual = float(misfit)
        self.meta = {"source": "free-chain", "model": model, "options": self.options,
                     "n": self.n, "h": self.h, "B": self.b}
        if flow is not None:
            self._bind(flows.check_flow(flow))

    def _bind(self, flow):
        flow.require_tabulated(math.inf, "FreeChain")
        self.flow = flow
        geom = np.concatenate([self.kernel.geom[:FREE_FLOW], flow.kernel_vector(math.inf)])
        self.kernel = PointKernel(coef=self.kernel.coef, geom=geom, point=free_point)
        self.meta = dict(self.meta, flow=flow.describe())

    def with_flow(self, flow):
        """The same free chain in another ambient flow (linear, shearing along y)."""
        flow = flows.check_flow(flow)
        if flow == self.flow:
            return self
        other = copy.copy(self)
        other._bind(flow)
        return other

    def response(self, x, p):
        """U, Omega, S like :meth:`chainslit.Direct.response` (x (m,), p (m, 3), or a scalar x)."""
        xs = np.atleast_1d(np.asarray(x, dtype=float))
        ps = np.asarray(p, dtype=float).reshape(-1, 3)
        out = np.empty((len(xs), ig.OUT_SIZE))
        for i in range(len(xs)):
            pi = ps[i] / np.linalg.norm(ps[i])
            free_point(xs[i], pi[0], pi[1], pi[2], self.kernel.coef, self.kernel.geom,
                                 out[i])
        u, om, s = out[:, 0:3], out[:, 3:6], out[:, 6:15].reshape(-1, 3, 3)
        if np.ndim(x) == 0:
            return u[0], om[0], s[0]
        return u, om, s

    def __repr__(self):
        return f"FreeChain(n={self.n}, model={self.model!r}, B={self.b:.10g})"


# --------------------------------------------------------------------------
# point functions and the stepper driver
# --------------------------------------------------------------------------
FREE_FLOW = 5
"""First of the flow's six slots (chainslit.flows.KERNEL_LAYOUT) in :func:`free_point`'s geom."""


@njit(ig.POINT_SIG, cache=True)
def free_point(x, px, py, pz, coef, geom, out):
    """Analytic free-space chain: U = v(x), Omega = Omega_inf + B p x (E.p), S of an axisymmetric body.

    geom = (n, B, a, b, c, vy0, vy1, vy2, vz0, vz1, vz2): S = a (p.E.p)(pp - I/3) + b (p(E.p)
    + (E.p)p - 2/3 (p.E.p) I) + c E (eta gammadot d^3), E = g (e_x e_y + e_y e_x)/2 with the
    flow's shear rate g = vy1, v = (0, vy0 + g x, vz0), Omega_inf = (0, 0, g/2) (the flow's
    slots, FREE_FLOW on); coef is unused.  Gap inf, rate 0.
    """
    b = geom[1]
    g = geom[FREE_FLOW + 1]
    ep0, ep1, ep2 = 0.5 * g * py, 0.5 * g * px, 0.0
    pep = px * ep0 + py * ep1
    out[0] = 0.0
    out[1] = geom[FREE_FLOW] + g * x
    out[2] = geom[FREE_FLOW + 3]
    out[3] = b * (py * ep2 - pz * ep1)
    out[4] = b * (pz * ep0 - px * ep2)
    out[5] = 0.5 * g + b * (px * ep1 - py * ep0)
    p = (px, py, pz)
    ep = (ep0, ep1, ep2)
    for i in range(3):
        for j in range(3):
            eij = 0.5 * g if (i == 0 and j == 1) or (i == 1 and j == 0) else 0.0
            dij = 1.0 if i == j else 0.0
            out[6 + 3 * i + j] = (geom[2] * pep * (p[i] * p[j] - dij / 3.0)
                                  + geom[3] * (p[i] * ep[j] + ep[i] * p[j] - 2.0 / 3.0 * pep * dij)
                                  + geom[4] * eij)
    out[15] = math.inf
    out[16] = 0.0
    return ig.POINT_OK


def python_point(source):
    """Point function (Python) for a source with ``response(x, p)``, ``n`` and ``h`` (e.g. Direct).

    The chain gap and d ln(eps)/dt of the sphere nearest to a wall (lower wall
    for x <= h/2) are computed from U and Omega; a ValueError of the source
    (overlap, outside its domain) gives status 3, non-finite answers status 4.
    """
    n, h = int(source.n), float(source.h)

    def point(x, px, py, pz, coef, geom, out):
        p = np.array([px, py, pz])
        try:
            u, om, s = source.response(float(x), p)
        except ValueError:
            out[:] = np.nan
            return ig.POINT_OVERLAP
        out[0:3] = u
        out[3:6] = om
        out[6:15] = np.asarray(s).ravel()
        if not np.all(np.isfinite(out[0:15])):
            return ig.POINT_FAILED
        if not math.isfinite(h):
            out[15], out[16] = math.inf, 0.0
            return ig.POINT_OK
        sg = 1.0 if px >= 0.0 else -1.0
        dpx = om[1] * pz - om[2] * py
        upper = x > 0.5 * h
        gap = (h - x if upper else x) - 0.5 - 0.5 * (n - 1) * abs(px)
        if not gap > 0.0:
            out[:] = np.nan
            return ig.POINT_OVERLAP
        v = -u[0] if upper else u[0]
        out[15] = gap
        out[16] = (v - 0.5 * (n - 1) * sg * dpx) / gap
        return ig.POINT_OK

    return point


def run_stepper(parts, ctrl, state, chart, t0=0.0, capacity=4096):
    """Run :func:`chainslit.dynamics.stepper.dp45` to a stop, growing the buffers as needed.

    Parameters
    ----------
    parts : :class:`SourceParts` (:func:`source_parts`): point, coef and geom as for
        :func:`chainslit.dynamics.stepper.dp45`; ``parts.compiled`` runs the compiled stepper
        (point must be a compiled point function) or its interpreted twin
        (``stepper.interpreted()``, any Python callable).
    ctrl : as for dp45 (:func:`make_ctrl`).
    state : (6,) start (q, y, z, p) in ``chart``; t0 : start time (gammadot^-1).
    capacity : records per buffer chunk.

    Returns
    -------
    dict: status (STOP_* code), t, yc (m, 6), chart (m,), x, gap, out (m, 17),
    pstatus, hs, dq (m, 6, 4), crossings, directions, n_eval, n_accept,
    n_reject, eps_min, t_eps_min.
    """
    point, coef, geom, compiled, _ = parts
    run = ig.dp45 if compiled else ig.interpreted()
    ctrl = np.ascontiguousarray(ctrl, dtype=float)
    st = np.array(state, dtype=float)
    fst = np.array([float(t0), 0.0])
    ist = np.array([int(chart), 0, 0, 0, 1], dtype=np.int64)
    chunks, crossings = [], []
    totals = {"n_eval": 0, "n_accept": 0, "n_reject": 0}
    eps_min, t_eps_min = math.inf, float(t0)
    while True:
        buf = {"T": np.empty(capacity), "YC": np.empty((capacity, 6)),
               "CH": np.empty(capacity, dtype=np.int64), "X": np.empty(capacity),
               "GAP": np.empty(capacity), "OUT": np.empty((capacity, ig.OUT_SIZE)),
               "PST": np.empty(capacity, dtype=np.int64), "HS": np.zeros(capacity),
               "DQ": np.zeros((capacity, 6, 4)), "TC": np.empty(64),
               "DC": np.empty(64, dtype=np.int64)}
        info = np.zeros(ig.INFO_SIZE)
        code = run(point, coef, geom, ctrl, st, fst, ist, buf["T"], buf["YC"], buf["CH"],
                   buf["X"], buf["GAP"], buf["OUT"], buf["PST"], buf["HS"], buf["DQ"],
                   buf["TC"], buf["DC"], info)
        m, mc = int(info[ig.N_REC]), int(info[ig.N_CROSS])
        if chunks:  # the first record repeats the previous chunk's last one
            chunks[-1] = {k: v[:-1] for k, v in chunks[-1].items()}
        chunks.append({k: buf[k][:m] for k in ("T", "YC", "CH", "X", "GAP", "OUT", "PST",
                                                 "HS", "DQ")})
        crossings.append((buf["TC"][:mc].copy(), buf["DC"][:mc].copy()))
        totals["n_eval"] += int(info[ig.N_EVAL])
        totals["n_accept"] += int(info[ig.N_ACCEPT])
        totals["n_reject"] += int(info[ig.N_REJECT])
        if info[ig.EPS_MIN] < eps_min:
            eps_min, t_eps_min = float(info[ig.EPS_MIN]), float(info[ig.T_EPS_MIN])
        if code != ig.STOP_BUFFER:
            break
    cat = {k: np.concatenate([c[k] for c in chunks]) for k in chunks[0]}
    return {"status": int(code), "t": cat["T"], "yc": cat["YC"], "chart": cat["CH"],
            "x": cat["X"], "gap": cat["GAP"], "out": cat["OUT"], "pstatus": cat["PST"],
            "hs": cat["HS"], "dq": cat["DQ"],
            "crossings": np.concatenate([c[0] for c in crossings]),
            "directions": np.concatenate([c[1] for c in crossings]).astype(int),
            "eps_min": eps_min, "t_eps_min": t_eps_min, **totals}


def make_ctrl(t_end, n, h, rtol=1e-8, atol=1e-10, gap_floor=1e-10, log_gap=1e-2,
              max_steps=1_000_000, stop_crossings=0, first_step=0.0, max_step=math.inf):
    """The ctrl vector of :func:`dp45` (see there for the meaning and units)."""
    ctrl = np.zeros(ig.CTRL_SIZE)
    ctrl[ig.C_T_END], ctrl[ig.C_RTOL], ctrl[ig.C_ATOL] = t_end, rtol, atol
    ctrl[ig.C_FLOOR], ctrl[ig.C_LOG_GAP], ctrl[ig.C_N], ctrl[ig.C_H] = gap_floor, log_gap, n, h
    ctrl[ig.C_MAX_STEPS], ctrl[ig.C_STOP_CROSSINGS] = max_steps, stop_crossings
    ctrl[ig.C_FIRST_STEP], ctrl[ig.C_MAX_STEP] = first_step, max_step
    return ctrl


# --------------------------------------------------------------------------
# replay
# --------------------------------------------------------------------------
def _positive(value, name, upper=None):
    if not geometry.is_real(value) or not math.isfinite(geometry._float(value)) or value <= 0:
        raise ValueError(f"{name} must be a positive finite number, got {geometry._short(value)}")
    if upper is not None and value >= upper:
        raise ValueError(f"{name} must be < {upper:g}, got {value!r}")
    return float(value)


def source_with_flow(source, flow):
    """``source`` driven by ``flow`` (chainslit.flows): itself when flow is None, else its
    ``with_flow(flow)`` (Table, Direct and FreeChain provide it); ValueError naming ``flow``
    for a source that cannot change its flow."""
    if flow is None:
        return source
    flow = flows.check_flow(flow)
    change = getattr(source, "with_flow", None)
    if change is None:
        if getattr(source, "flow", flows.DEFAULT) == flow:
            return source
        raise ValueError(f"flow: the source {type(source).__name__} has no with_flow(flow); "
                         "build it for this flow instead")
    return change(flow)


class SourceParts(NamedTuple):
    """What the stepper takes from a source (:func:`source_parts`; docs/sources.md).

    point : the point function ``point(x, px, py, pz, coef, geom, out) -> status`` of
        chainslit.dynamics.stepper; a numba njit function when ``compiled``, else a Python
        callable (:func:`python_point`).
    coef : C-contiguous float64 array of 3 dimensions, passed to ``point`` unchanged.
    geom : C-contiguous float64 array of 1 dimension, passed to ``point`` unchanged.
    compiled : whether ``point`` is compiled (the compiled stepper, ``startup``) or runs in
        the interpreted stepper (``replay`` only).
    description : {"type", "n", "h"} plus "model", "options", "path", "B", "flow" where the
        source's ``meta`` has them (``Orbit.source``).
    """

    point: Callable
    coef: np.ndarray
    geom: np.ndarray
    compiled: bool
    description: dict


def source_parts(source) -> SourceParts:
    """Check ``source`` against the source protocol (docs/sources.md) and return its
    :class:`SourceParts`: the compiled kernel's point function and arrays when the source has
    a ``kernel``, else :func:`python_point` around its ``response``.

    Raises ValueError naming ``source`` when ``n``, ``h`` or a callable ``response`` is
    missing, or when its kernel does not fit the stepper (outputs, array shapes, not compiled).
    """
    for attr in ("n", "h"):
        if not hasattr(source, attr):
            raise ValueError(f"source must be a Table, Direct or FreeChain (with n, h and "
                             f"response(x, p)); {type(source).__name__} has no attribute {attr!r}")
    if not callable(getattr(source, "response", None)):
        raise ValueError(f"source must have response(x, p), got {type(source).__name__}")
    kernel = getattr(source, "kernel", None)
    meta = dict(getattr(source, "meta", {}))
    desc = {"type": type(source).__name__, "n": int(source.n), "h": float(source.h)}
    for key in ("model", "options", "path", "B", "flow"):
        if key in meta:
            desc[key] = meta[key]
    if kernel is not None and hasattr(kernel, "coef") and hasattr(kernel, "geom"):
        if getattr(kernel, "out_size", ig.OUT_SIZE) != ig.OUT_SIZE:
            raise ValueError(f"source: its kernel writes {kernel.out_size} outputs, the stepper "
                             f"reads {ig.OUT_SIZE} (chainslit.dynamics.stepper)")
        point = getattr(kernel, "point", None)
        if not is_jitted(point):
            raise ValueError(f"source: its kernel's point must be a numba njit function with "
                             f"the stepper's POINT_SIG, got {type(point).__name__}")
        coef = np.ascontiguousarray(kernel.coef, dtype=float)
        geom = np.ascontiguousarray(kernel.geom, dtype=float)
        if coef.ndim != 3 or geom.ndim != 1:
            raise ValueError(f"source: its kernel needs coef of 3 dimensions and geom of 1, "
                             f"got {coef.ndim} and {geom.ndim}")
        return SourceParts(point, coef, geom, True, desc)
    return SourceParts(python_point(source), np.zeros((1, 1, 1)), np.zeros(1), False, desc)


def replay(source, x0: float, p0: ArrayLike, t_end: float, *, rtol: float = 1e-8,
           atol: float = 1e-10, gap_floor: float = 1e-10, log_gap: float = 1e-2,
           periods: float | None = None, max_steps: int = 1_000_000,
           first_step: float | None = None, max_step: float | None = None,
           r0: tuple[float, float] = (0.0, 0.0), flow=None, contact=None,
           mobility=None) -> "Orbit":
    """Integrate one chain orbit (paper Eqs. 8–9) with Dormand–Prince 5(4).

    Parameters
    ----------
    source : Table, Direct, FreeChain or any object with n, h and response(x, p)
        (the source protocol, docs/sources.md).
    x0 : float, start height of the centre (d).
    p0 : (3,) unit orientation at the start (see chainslit.orientation).
    t_end : float > 0, end time (1/gammadot); with ``periods``, the time limit.
    rtol, atol : error tolerances on x (or ln gap near a wall) and p.
    gap_floor : stop when the chain gap falls to this value (d).
    log_gap : integrate ln(gap) instead of x below this gap (d); > 4 gap_floor.
    periods : stop after this many periods (multiples of 1/2) counted from the
        first crossing of p_x = 0 (the start itself when p0_x = 0).
    max_steps : limit on accepted steps; first_step, max_step : step sizes (1/gammadot).
    r0 : (y0, z0) start of the lateral position (d).
    flow : the ambient flow (chainslit.flows; default: the source's own, the paper's shear):
        see :func:`source_with_flow`.
    contact : a contact model (chainslit.contacts; default none, the paper's problem): the
        walls' contact forces act through the chain's mobility table (``mobility``, default
        looked up for (n, h)); chainslit.dynamics.contact_dynamics.  Runs the interpreted
        stepper.

    Returns
    -------
    Orbit

    Raises
    ------
    ValueError naming the bad argument (x0 overlapping a wall, |p0| != 1,
    non-positive t_end or tolerance, ...).
    """
    from chainslit.dynamics.contact_dynamics import with_contact

    source = with_contact(source_with_flow(source, flow), contact, mobility)
    parts = source_parts(source)
    n, h = int(source.n), float(source.h)
    n, h, x0, p = geometry.validate_chain(n, h, x0, p0)
    delta = getattr(getattr(source, "contact", None), "delta", None)
    if delta is not None and min(min(g) for g in geometry.sphere_gaps(n, h, x0, p)) < delta:
        raise ValueError(f"x0: the chain's gap at x0 = {x0:g} is below the hard core's "
                         f"delta = {delta:g} d")
    t_end = _positive(t_end, "t_end")
    rtol = _positive(rtol, "rtol", upper=1.0)
    atol = _positive(atol, "atol")
    log_gap = _positive(log_gap, "log_gap", upper=1.0)
    gap_floor = _positive(gap_floor, "gap_floor", upper=0.25 * log_gap)
    if not isinstance(max_steps, (int, np.integer)) or max_steps < 1:
        raise ValueError(f"max_steps must be an integer >= 1, got {max_steps!r}")
    stop = 0
    if periods is not None:
        halves = 2 * _positive(periods, "periods")
        if abs(halves - round(halves)) > 1e-9:
            raise ValueError(f"periods must be a multiple of 1/2, got {periods!r}")
        stop = 1 + round(halves)
    first = 0.0 if first_step is None else _positive(first_step, "first_step")
    mstep = math.inf if max_step is None else _positive(max_step, "max_step")
    y0, z0 = (float(v) for v in r0)
    ctrl = make_ctrl(t_end, n, h, rtol, atol, gap_floor, log_gap, max_steps, stop,
                               first, mstep)
    chart, q = 0, x0
    if math.isfinite(h):
        lo, up = geometry.sphere_gaps(n, h, x0, p)
        if min(lo.min(), up.min()) < log_gap:
            chart = 1 if lo.min() <= up.min() else 2
            q = math.log(min(lo.min(), up.min()))
    start = time.perf_counter()
    res = run_stepper(parts, ctrl, np.array([q, y0, z0, *p]), chart)
    seconds = time.perf_counter() - start
    options = {"rtol": rtol, "atol": atol, "gap_floor": gap_floor, "log_gap": log_gap,
               "periods": periods, "t_end": t_end, "max_steps": max_steps}
    return _make_orbit(res, n, h, parts.description, options, seconds)


def _make_orbit(res, n, h, desc, options, seconds):
    """Assemble an :class:`Orbit` from the stepper's arrays."""
    t, yc, out = res["t"], res["yc"], res["out"]
    p = yc[:, 3:6] / np.linalg.norm(yc[:, 3:6], axis=1)[:, None]
    theta, phi = angles_of(p)
    tc, dc = res["crossings"], res["directions"]
    period = float(tc[2] - tc[0]) if len(tc) >= 3 else math.nan
    half = float(2 * (tc[1] - tc[0])) if len(tc) >= 2 else math.nan
    status = ig.STOP_NAMES[res["status"]]
    orbit = Orbit(t=t, r=np.stack([res["x"], yc[:, 1], yc[:, 2]], axis=1), p=p, theta=theta,
                  phi=phi, gap=res["gap"], U=out[:, 0:3], Omega=out[:, 3:6],
                  S=out[:, 6:15].reshape(-1, 3, 3), period=period, period_from_half=half,
                  eps_min=res["eps_min"], t_eps_min=res["t_eps_min"], status=status,
                  message="", crossings=tc, directions=dc, symmetry_error=math.nan,
                  closure_error=math.nan, extrapolated=bool(np.any(res["pstatus"] == 1)),
                  chart=res["chart"],
                  n_steps=res["n_accept"], n_rejected=res["n_reject"],
                  n_evaluations=res["n_eval"], seconds=seconds, source=desc, options=options,
                  _dense={"yc": yc, "hs": res["hs"], "dq": res["dq"], "chart": res["chart"],
                          "n": n, "h": h})
    orbit.message = _message(orbit)
    orbit.symmetry_error = symmetry_error(orbit)
    if len(tc) >= 3:
        ends = orbit.at([tc[0], tc[2]])
        a, b = ends["r"], ends["p"]
        orbit.closure_error = float(max(abs(a[1, 0] - a[0, 0]), np.abs(b[1] - b[0]).max()))
    return orbit


def _message(orbit):
    text = STATUS_TEXT[orbit.status]
    t_last = orbit.t[-1]
    if orbit.status == "gap_floor":
        return f"{text} {orbit.options['gap_floor']:g} d at t = {t_last:.8g}"
    if orbit.status == "periods":
        return f"{text} ({orbit.options['periods']:g}) at t = {t_last:.8g}"
    if orbit.status == "t_end":
        return f"{text} = {t_last:.8g} after {len(orbit.crossings)} crossings of p_x = 0"
    return f"{text}; last accepted state at t = {t_last:.8g}, gap {orbit.gap[-1]:.3g} d"


def symmetry_error(orbit, samples=64):
    """Largest deviation from the S3 time reversal about a crossing t_c of p_x = 0.

    Compares x(t_c + s) with x(t_c - s) (d), p_x with -p_x and p_y, p_z with
    themselves for s in (0, w], w the widest two-sided window of any
    crossing (at most half a period); nan without such a crossing.
    """
    tc = orbit.crossings
    if len(tc) == 0:
        return math.nan
    wins = np.minimum(tc - orbit.t[0], orbit.t[-1] - tc)
    k = int(np.argmax(wins))
    w = float(wins[k])
    if not np.isnan(orbit.period_from_half):
        w = min(w, 0.5 * orbit.period_from_half)
    if w <= 0:
        return math.nan
    s = np.linspace(w / samples, w, samples)
    a, b = orbit.at(tc[k] + s), orbit.at(tc[k] - s)
    dev = [np.abs(a["r"][:, 0] - b["r"][:, 0]), np.abs(a["p"][:, 0] + b["p"][:, 0]),
           np.abs(a["p"][:, 1:] - b["p"][:, 1:]).max(axis=1)]
    return float(max(d.max() for d in dev))


def start_state(theta_deg, phi_deg=90.0):
    """Unit orientation (3,) from the paper's angles in degrees (theta from z, phi from x)."""
    return geometry.orientation(math.radians(theta_deg), math.radians(phi_deg))


def source_for(n, h, table_dir=None, drives=("shear",)):
    """Table for (n, h) holding ``drives`` (free-space analytic chain for h = inf)."""
    if math.isinf(h):
        return FreeChain(n)
    from chainslit.tables.table import find_table

    return find_table(n, h, path=table_dir, drives=drives)
