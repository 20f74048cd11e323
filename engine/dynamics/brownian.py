"""Brownian chains between the walls: steady and transient shear rheology across Péclet numbers.

:func:`brownian` runs the compiled Euler–Maruyama dynamics of
chainslit.dynamics.brownian_kernel from the coefficient table of a chain (its response to the
shear) and the mobility table of the same (N, H) (its mobility, the divergence of the
mobility and the Brownian stress field).  Docs: docs/brownian.md.

Units.  Pe = gammadot / D_r0, D_r0 = kT M_r0 the free-space rotational diffusivity of the
chain about an axis perpendicular to it (M_r0 from chainslit.tables.mobility.
free_rotational_mobility).  For Pe > 0 times are in 1/gammadot and kT = 1/(Pe M_r0) in
eta gammadot d^3; at Pe = 0 there is no shear and times are in 1/D_r0 (kT = 1/M_r0).
Stresslets per chain in S_INF = 5 pi/12 eta gammadot d^3 (the paper's normalisation; at
Pe = 0 in S_INF with gammadot replaced by D_r0).

Stress.  The hydrodynamic part is the chain's stresslet in the shear, S(q) of the
coefficient table; the Brownian part is kT B(q), whose mean is the mean stresslet of the
thermal forces (B = D.S_F, chainslit.chain.mobility).  S1 = S_yy - S_xx and
S2 = S_xx - S_zz (the paper's Eq. 13) are the per-chain contributions to N1 and N2.
"""
import math
import time as _time
from dataclasses import dataclass, field

import numpy as np

from chainslit.chain import geometry
from chainslit.chain.mobility import mobility as chain_mobility
from chainslit.dynamics import brownian_kernel as bk
from chainslit.dynamics.ensembles import Cancelled, _check_threads, _is_cancelled, sample_equilibrium
from chainslit.tables.kernel import velocity_coefficients
from chainslit.tables.mobility import MobilityTable, free_rotational_mobility, open_mobility

QUANTITIES = ("Sxy", "S1", "S2")
PARTS = ("hydro", "brownian", "total")


@dataclass
class Brownian:
    """Result of :func:`brownian`.

    Attributes
    ----------
    t : (k,) output times (1/gammadot; 1/D_r0 at Pe = 0).
    mean, se : {part: {quantity: (k,)}} ensemble mean and standard error of S_xy, S1, S2
        (S_INF) for the parts "hydro", "brownian" and "total".
    steady : {"part.quantity" or "pxpy", "pxpx", "pypy", "pzpz": (mean, standard error)}:
        trajectory time averages over t >= t_steady, the error from their scatter over
        the (independent) trajectories.
    p_corr, msd_x, msd_z, mean_x : (k,) <p(t).p(0)>, <(x - x0)^2>, <(z - z0)^2> (d^2), <x>.
    height : (edges (41,), density (40,)) of x/H; tilt : (edges, density) of p_x;
    orientation : (cos theta edges (21,), phi edges (37,), density (20, 36)) of p on the
        unit sphere (theta from the vorticity axis z, phi in the x-y plane from x), per unit
        solid angle; all three over t >= t_steady.
    rejected, stuck, left : wall-overlap steps redrawn, steps where MAX_TRIES redraws all
        overlapped (the chain stayed), trajectories that left the tables (0: an error).
    batch_height, batch_tilt : (batches, 40) sample counts of the two histograms per batch
        of chainslit.dynamics.brownian_kernel.BATCH trajectories (independent: their
        scatter gives the histograms' statistical errors).
    info : n, h, pe, kT, dt, steps, D_r0, sources, seed, threads, seconds.
    """

    t: np.ndarray
    mean: dict
    se: dict
    steady: dict
    p_corr: np.ndarray
    msd_x: np.ndarray
    msd_z: np.ndarray
    mean_x: np.ndarray
    height: tuple
    tilt: tuple
    orientation: tuple
    rejected: int
    stuck: int
    left: int
    info: dict = field(default_factory=dict)
    batch_height: np.ndarray = None
    batch_tilt: np.ndarray = None

    def steady_table(self):
        """Rows (part, quantity, mean, se) of the steady-state stresses."""
        return [(part, q, *self.steady[f"{part}.{q}"]) for part in PARTS for q in QUANTITIES]


def _check_real(value, name, low=None, strict=False):
    if not geometry._is_real(value) or not math.isfinite(float(value)):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    value = float(value)
    if low is not None and (value <= low if strict else value < low):
        raise ValueError(f"{name} must be {'>' if strict else '>='} {low:g}, got {value!r}")
    return value


def _check_int(value, name, low):
    if not isinstance(value, (int, np.integer)) or isinstance(value, (bool, np.bool_)) \
            or value < low:
        raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")
    return int(value)


def _mobility_for(source, mobility):
    if mobility is not None:
        if not isinstance(mobility, MobilityTable):
            raise ValueError(f"mobility must be a MobilityTable, got {type(mobility).__name__}")
        mob = mobility
    else:
        try:      # the source's own model first, then any
            mob = open_mobility(int(source.n), float(source.h), model=getattr(source, "model", None))
        except FileNotFoundError:
            try:
                mob = open_mobility(int(source.n), float(source.h))
            except FileNotFoundError as exc:
                raise ValueError(f"source: no mobility data for n = {source.n}, h = "
                                 f"{float(source.h):g} ({exc})") from None
    if mob.n != int(source.n) or not math.isclose(mob.h, float(source.h), rel_tol=1e-9):
        raise ValueError(f"mobility: table is for n = {mob.n}, h = {mob.h:g}, the source for "
                         f"n = {source.n}, h = {float(source.h):g}")
    if mob.derived is None:
        raise ValueError(f"mobility: {mob.path} has no derived fields (unfinished build)")
    return mob


def _check_initial(initial, n, h, trajectories):
    try:
        x0, p0 = initial
        x0 = np.asarray(x0, dtype=float).reshape(-1)
        p0 = np.asarray(p0, dtype=float).reshape(-1, 3)
    except (TypeError, ValueError):
        raise ValueError("initial must be a pair (x (m,), p (m, 3))") from None
    if len(x0) != trajectories or len(p0) != trajectories:
        raise ValueError(f"initial must hold {trajectories} configurations, got {len(x0)}")
    for x, p in zip(x0, p0):
        geometry.validate_chain(n, h, x, p)
    return x0, p0 / np.linalg.norm(p0, axis=1)[:, None]


def default_dt(n, h, pe, kt):
    """Default time step: shear (0.01/gammadot), rotational diffusion (D_r dt <= 0.01 with
    D_r0 = 1/Pe) and translational diffusion across the room left by the walls
    (D_t0 dt <= (room/50)^2, room = h - n, at least 0.5 d)."""
    free, _ = chain_mobility(n, math.inf, 0.0, np.array([0.0, 0.0, 1.0]), "free")
    d_t = kt * float(np.diag(free)[:3].max())
    room = max(h - n, 0.5)
    cands = [(room / 50.0) ** 2 / d_t]
    if pe > 0:
        cands += [0.01, 0.01 * pe]
    else:
        cands += [0.01]
    return min(cands)


def relaxation_times(n, h, pe):
    """(tau_r, tau_t): the rotational time 1/D_r0 and the time room^2/D_t0 to diffuse across
    the room h - n (at least 0.5 d) left by the walls, in 1/gammadot (1/D_r0 at Pe = 0)."""
    free, _ = chain_mobility(n, math.inf, 0.0, np.array([0.0, 0.0, 1.0]), "free")
    m_r, m_t = float(free[3, 3]), float(np.diag(free)[:3].max())
    room = max(h - n, 0.5) if math.isfinite(h) else 1.0
    scale = pe if pe > 0 else 1.0
    return scale, room ** 2 * scale * m_r / m_t


def default_t_max(n, h, pe, cap=None):
    """A run long enough for a steady state: ten rotational and translational relaxation
    times (:func:`relaxation_times`) plus, as Pe grows to 10 and beyond, three free Jeffery
    periods; at most ``cap`` when given (then the height distribution may not have relaxed:
    chainslit.figures.brownian.pe_sweep says where)."""
    tau_r, tau_t = relaxation_times(n, h, pe)
    t = 10 * max(tau_r, tau_t)
    if pe > 0:
        t += 3 * 2 * math.pi * (n + 1.0 / n) * min(1.0, pe / 10.0)
    return t if cap is None else min(t, cap)


def brownian(source, pe: float, trajectories: int, t_max: float, seed: int = 0,
             dt: float | None = None, threads: int | None = None, *, mobility=None,
             t_steady: float | None = None, records: int = 200, initial=None,
             drift: bool = True, progress=None, cancel=None) -> Brownian:
    """Brownian chains in shear between the walls (Pe = gammadot / D_r0).

    Parameters
    ----------
    source : Table of the chain (its shear response; chainslit.open_table).
    pe : Péclet number >= 0 (0: no shear, times in 1/D_r0).
    trajectories : int >= 1, independent chains, started from the equilibrium
        distribution (centres uniform between the walls, orientations uniform, no overlap).
    t_max : last time (> 0); dt : time step (default :func:`default_dt`; rounded so that
        t_max is a whole number of steps).
    seed : int >= 0 (trajectory i draws from its own generator seeded by (seed, i)).
    threads : numba threads (default: all); the result does not depend on it.
    mobility : the MobilityTable (default: looked up for (n, h) as chainslit.open_mobility).
    t_steady : start of the steady-state window (default t_max / 2).
    records : output times (about; every ``t_max/records`` a sample).
    initial : optional (x (m,), p (m, 3)) start configurations instead of equilibrium
        samples (m = trajectories; validated: unit p, no wall overlap).
    drift : include the thermal drift kT D.M (True; False only to show what it does:
        the equilibrium distribution is then wrong next to the walls).
    progress : callable(done, total) called after each wave of 2 x threads x BATCH chains.
    cancel : a threading.Event (or callable returning True) checked between waves; when
        set, chainslit.dynamics.ensembles.Cancelled is raised.  Waves do not change the
        result (each batch is summed in the same order).

    Returns
    -------
    :class:`Brownian`.
    """
    if not (hasattr(source, "kernel") and hasattr(source.kernel, "coef")):
        raise ValueError(f"source must be a Table (chainslit.open_table), got "
                         f"{type(source).__name__}")
    pe = _check_real(pe, "pe", 0.0)
    trajectories = _check_int(trajectories, "trajectories", 1)
    t_max = _check_real(t_max, "t_max", 0.0, strict=True)
    seed = _check_int(seed, "seed", 0)
    records = _check_int(records, "records", 1)
    threads = _check_threads(threads)
    mob = _mobility_for(source, mobility)
    n, h = int(source.n), float(source.h)
    m_r0 = free_rotational_mobility(n)
    kt = 1.0 / (pe * m_r0) if pe > 0 else 1.0 / m_r0
    shear = 1.0 if pe > 0 else 0.0
    if dt is None:
        dt = default_dt(n, h, pe, kt)
    dt = _check_real(dt, "dt", 0.0, strict=True)
    n_steps = max(1, int(math.ceil(t_max / dt - 1e-9)))
    dt = t_max / n_steps
    record = max(1, n_steps // records)
    n_rec = n_steps // record + 1
    t_steady = 0.5 * t_max if t_steady is None else _check_real(t_steady, "t_steady", 0.0)
    if t_steady > t_max:
        raise ValueError(f"t_steady must be <= t_max = {t_max:g}, got {t_steady!r}")
    k_steady = min(int(math.ceil(t_steady / (dt * record) - 1e-9)), n_rec - 1)
    if initial is None:
        x0, p0 = sample_equilibrium(n, h, trajectories, np.random.default_rng([seed, 7]))
    else:
        x0, p0 = _check_initial(initial, n, h, trajectories)
    seeds = (np.random.default_rng([seed, 11]).integers(0, 2**32 - 1, trajectories)
             .astype(np.int64))
    sg, mg = np.asarray(source.kernel.geom), np.asarray(mob.geom)
    coords = [i for i in range(len(sg)) if i not in (3, 4, 13, 16)]   # all but sizes, flags
    same = bool(np.array_equal(sg[coords], mg[coords]))
    par = np.array([n, h, kt, shear, dt, 1.0 if drift else 0.0, 1.0 if same else 0.0])
    start = _time.perf_counter()
    import numba

    saved = numba.get_num_threads()
    numba.set_num_threads(threads)
    vcoef, nv = velocity_coefficients(source.kernel.coef)
    wave = 2 * threads * bk.BATCH          # trajectories between cancel checks
    parts = []
    try:
        for lo in range(0, trajectories, wave):
            if _is_cancelled(cancel):
                raise Cancelled("brownian: cancelled")
            hi = min(lo + wave, trajectories)
            parts.append(bk.run_batches(
                np.ascontiguousarray(x0[lo:hi]), np.ascontiguousarray(p0[lo:hi]), seeds[lo:hi],
                source.kernel.coef, vcoef, nv, source.kernel.geom, mob.coef, mob.geom, par,
                n_steps, record, k_steady))
            if callable(progress):
                progress(hi, trajectories)
    finally:
        numba.set_num_threads(saved)
    acc, steady, hist, counts = (np.concatenate([p[i] for p in parts]) for i in range(4))
    seconds = _time.perf_counter() - start
    left = int(counts[:, 2].sum())
    kept = trajectories
    if left:
        raise RuntimeError(f"{left} trajectories reached configurations outside the tables")
    tot = acc.sum(axis=0)
    mean_all = tot[:, :bk.NQ] / kept
    var = np.maximum(tot[:, bk.NQ:2 * bk.NQ] / kept - mean_all ** 2, 0.0)
    se_all = np.sqrt(var / max(kept - 1, 1))
    mean, se = {}, {}
    for a, part in enumerate(PARTS):
        mean[part] = {q: mean_all[:, 3 * a + b] for b, q in enumerate(QUANTITIES)}
        se[part] = {q: se_all[:, 3 * a + b] for b, q in enumerate(QUANTITIES)}
    st = steady.sum(axis=0)
    names = [f"{part}.{q}" for part in PARTS for q in QUANTITIES] + ["pxpy", "pxpx", "pypy",
                                                                      "pzpz"]
    steady_out = {}
    for j, name in enumerate(names):
        m = st[j, 0] / kept
        v = max(st[j, 1] / kept - m * m, 0.0)
        steady_out[name] = (float(m), float(math.sqrt(v / max(kept - 1, 1))))
    hsum = hist.sum(axis=0)
    h_counts = hsum[0, :bk.NHIST]
    c_counts = hsum[1, :bk.NHIST]
    o_counts = hsum[2:2 + bk.NTH, :bk.NPH]
    total = max(h_counts.sum(), 1.0)
    h_edges = np.linspace(0.0, 1.0, bk.NHIST + 1)
    c_edges = np.linspace(-1.0, 1.0, bk.NHIST + 1)
    th_edges = np.linspace(-1.0, 1.0, bk.NTH + 1)
    ph_edges = np.linspace(-math.pi, math.pi, bk.NPH + 1)
    solid = (2.0 / bk.NTH) * (2 * math.pi / bk.NPH)
    times = np.arange(n_rec) * record * dt
    info = {"n": n, "h": h, "pe": pe, "kT": kt, "dt": dt, "steps": n_steps,
            "record_every": record, "t_steady": t_steady, "D_r0": kt * m_r0, "M_r0": m_r0,
            "trajectories": trajectories, "kept": kept, "seed": seed, "threads": threads,
            "seconds": seconds, "steps_per_second": trajectories * n_steps / seconds,
            "time_unit": "1/gammadot" if pe > 0 else "1/D_r0",
            "source": {"path": str(getattr(source, "path", "")),
                       "model": getattr(source, "model", None)},
            "mobility": {"path": str(mob.path), "model": mob.model, "options": mob.options}}
    return Brownian(
        t=times, mean=mean, se=se, steady=steady_out,
        p_corr=tot[:, 2 * bk.NQ] / kept, msd_x=tot[:, 2 * bk.NQ + 1] / kept,
        msd_z=tot[:, 2 * bk.NQ + 2] / kept, mean_x=tot[:, 2 * bk.NQ + 3] / kept,
        height=(h_edges, h_counts / total / (1.0 / bk.NHIST)),
        tilt=(c_edges, c_counts / total / (2.0 / bk.NHIST)),
        orientation=(th_edges, ph_edges, o_counts / total / solid),
        rejected=int(counts[:, 0].sum()), stuck=int(counts[:, 1].sum()), left=left, info=info,
        batch_height=hist[:, 0, :bk.NHIST], batch_tilt=hist[:, 1, :bk.NHIST])
