"""Start-up rheology of a dilute confined suspension (paper Secs. II C and V).

A suspension at equilibrium at rest is suddenly sheared.  Without Brownian
motion each chain follows its own periodic orbit; the ensemble's stress is the
average of the single-chain stresslets (paper Eq. 7).  Following the paper, each
trajectory is integrated over one period only, its stresslet is interpolated by
a periodic cubic spline on [0, T) and extended periodically to any time
(:mod:`chainslit.dynamics.ensemble_kernel`, compiled and threaded).

Trajectories come in batches of :data:`~chainslit.dynamics.ensemble_kernel.BATCH`;
batch b draws its initial configurations from ``numpy.random.default_rng([seed, b])``
and is summed in trajectory order by one thread, and the batch sums are added in
batch order.  The result is therefore bit-identical whatever the number of threads,
the wave size or the Dask chunking.  Memory is O(time grid + histogram bins): per
trajectory only a bounded sample of periods and gaps is kept beyond
:data:`SAMPLE_LIMIT` trajectories, plus fixed-bin histograms of all of them.

Normalisations: <S_xy>/S_INF and <S_i>/S_INF (Eqs. 18–19); the confinement
summary uses <S_xy>/(N <S_sphere^H>) (Eqs. 20–22) with <S_sphere^H> of the
same model from chainslit.chain.sphere_results.  Times in 1/gammadot.
"""
import itertools
import math
from dataclasses import dataclass, field

import numpy as np

from chainslit.chain import geometry
from chainslit.dynamics import ensemble_kernel as ek
from chainslit.dynamics import stepper
from chainslit.dynamics.runs import (
    Cancelled,  # noqa: F401  (the app and CLI import it from here)
    RunOptions,
    batch_range,
    numba_threads,
    run_waves,
)

SAMPLE_LIMIT = 200_000
"""Trajectories whose period and eps_min are kept individually (the rest: histograms only)."""
PERIOD_BINS = np.geomspace(1.0, 1e5, 4001)
"""Fixed period histogram edges (1/gammadot): 4000 log bins, 0.23% wide."""
EPS_BINS = np.geomspace(1e-12, 1e3, 1501)
"""Fixed eps_min histogram edges (d): 1500 log bins (free space, eps_min = inf, not binned)."""

EPS_CUT = 1e-5  # the paper excludes trajectories with eps_min <= 1e-5 (Sec. V)

T_MAX = 1e9
"""Largest ``t_max`` of :func:`startup` (1/gammadot).  The samples are double-precision times
whose spacing grows like t * 2.2e-16: beyond ~1e9 an orbit's phase at the sample times is no
longer resolved to the integrator's tolerance (at 1e17 the answers are wrong, at 1e308 NaN),
so a larger t_max is refused with a ValueError naming t_max (docs/contract.md, section 6)."""


MAX_TRAJECTORIES = 10**9
"""Largest ensemble of :func:`startup` (more is refused, ValueError naming trajectories,
rather than a MemoryError from the batch plan)."""

MAX_TIMES = 10**6
"""Most time samples (``n_times``) of :func:`startup` (each is a row of every running sum)."""


def _as_float(value):
    """``float(value)``, or inf for an integer too large for a float."""
    try:
        return float(value)
    except OverflowError:
        return math.inf


def _short(value):
    """repr of an argument for an error message, at most 40 characters."""
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


@dataclass
class Startup:
    """Ensemble response to the onset of shear.

    Attributes
    ----------
    t : (m,) times (1/gammadot).
    Sxy, S1, S2 : (m,) ensemble means over the kept trajectories, over S_INF.
    Sxy_se, S1_se, S2_se : (m,) standard errors of those means.
    periods : (k,) orbit periods T (1/gammadot) of the kept trajectories (the first
        SAMPLE_LIMIT trajectories' when the ensemble is larger; see period_hist).
    eps_min : (k_all,) minimal chain gap (d) of every closed trajectory (same limit).
    kept, excluded : number kept and a dict reason -> count.
    sxy_t0, sxy_long : <S_xy>/S_INF at t = 0 and the long-time value (the
        ensemble mean of orbit time averages), each as (mean, standard error).
    s1_amplitude, s2_amplitude : max - min of <S_1>, <S_2> over the first two
        median periods (paper Fig. 19), over S_INF.
    time_average_residual : max over kept trajectories of |time average| of
        S1, S2, S_xz, S_yz over one period, over S_INF (zero by symmetry S3).
    samples : a few single-trajectory series (m, 6): S_xy, S1, S2, S_xz, S_yz over S_INF and
        (x - h/2) S_xy / S_INF
        (Figs. 13, 16–17 insets).
    info : n, h, source description, seed, options, threads, seconds, and
        half_period_error (max |T - 2 (first crossing interval)| / T over kept trajectories).
    Sxz, Syz, Sxz_se, Syz_se : (m,) means and standard errors of S_xz, S_yz over S_INF
        (zero by symmetry; paper Fig. 13).
    period_hist, eps_hist : (edges, counts) fixed-bin histograms of the periods of
        every kept trajectory and the eps_min of every closed one (PERIOD_BINS, EPS_BINS).
    Mxy, Mxy_se : (m,) the first moment <(x - h/2) S_xy>/S_INF (d) and its standard error;
    mxy_t0, mxy_long : its value at t = 0 and long-time value (mean, standard error): zero by
        symmetry in simple shear, the flow-rate change of a channel flow in Poiseuille flow
        (chainslit.dynamics.channel.flow_rate_change).
    """

    t: np.ndarray
    Sxy: np.ndarray
    S1: np.ndarray
    S2: np.ndarray
    Sxy_se: np.ndarray
    S1_se: np.ndarray
    S2_se: np.ndarray
    periods: np.ndarray
    eps_min: np.ndarray
    kept: int
    excluded: dict
    sxy_t0: tuple
    sxy_long: tuple
    s1_amplitude: float
    s2_amplitude: float
    time_average_residual: float
    samples: dict = field(default_factory=dict)
    info: dict = field(default_factory=dict)
    Sxz: np.ndarray = field(default_factory=lambda: np.empty(0))
    Syz: np.ndarray = field(default_factory=lambda: np.empty(0))
    Sxz_se: np.ndarray = field(default_factory=lambda: np.empty(0))
    Syz_se: np.ndarray = field(default_factory=lambda: np.empty(0))
    period_hist: tuple = (PERIOD_BINS, np.zeros(len(PERIOD_BINS) - 1, dtype=np.int64))
    eps_hist: tuple = (EPS_BINS, np.zeros(len(EPS_BINS) - 1, dtype=np.int64))
    Mxy: np.ndarray = field(default_factory=lambda: np.empty(0))
    Mxy_se: np.ndarray = field(default_factory=lambda: np.empty(0))
    mxy_t0: tuple = (math.nan, math.nan)
    mxy_long: tuple = (math.nan, math.nan)

    def phase_coherence(self, t):
        """|<exp(4 pi i t / T_j)>| over kept trajectories: 1 while the stress oscillations
        (period T/2: p and -p are the same chain) are in phase, ~1/sqrt(kept) once randomised."""
        t = np.asarray(t, dtype=float)
        if not self.periods.size:
            return np.full(t.shape, math.nan)
        ph = np.exp(4j * np.pi * t[..., None] / self.periods)
        return np.abs(ph.mean(axis=-1))

    def near_contact_fraction(self, threshold=1e-3):
        """Fraction of closed trajectories with eps_min < threshold (paper Fig. 11)."""
        return float(np.mean(self.eps_min < threshold)) if self.eps_min.size else math.nan


def sample_equilibrium(n, h, count, rng, gap=0.0):
    """Initial configurations from rho_eq (paper Sec. II C): (x (count,), p (count, 3)).

    Centres uniform between the walls, orientations uniform on the sphere,
    configurations overlapping a wall (or with a sphere–wall gap below ``gap``, d: a hard
    core) rejected; in free space x = 0.
    """
    xs, ps, got = [], [], 0
    while got < count:
        m = 2 * (count - got) + 16
        p = rng.normal(size=(m, 3))
        p /= np.linalg.norm(p, axis=1)[:, None]
        if math.isinf(h):
            x = np.zeros(m)
            ok = np.ones(m, bool)
        else:
            x = rng.uniform(0.0, h, size=m)
            reach = 0.5 * (n - 1) * np.abs(p[:, 0]) + 0.5 + gap
            ok = (x - reach > 0) & (h - x - reach > 0)
        take = min(int(ok.sum()), count - got)
        xs.append(x[ok][:take])
        ps.append(p[ok][:take])
        got += take
    if not xs:
        return np.zeros(0), np.zeros((0, 3))
    return np.concatenate(xs), np.concatenate(ps)


def batch_configurations(n, h, seed, batch, size):
    """Initial configurations of batch ``batch`` (``size`` trajectories) of an ensemble:
    :func:`sample_equilibrium` with ``numpy.random.default_rng([seed, batch])``."""
    return sample_equilibrium(n, h, size, np.random.default_rng([int(seed), int(batch)]))


def initial_configurations(n, h, trajectories, seed):
    """The (x (k,), p (k, 3)) of every trajectory of :func:`startup` (batch by batch)."""
    parts = [batch_configurations(n, h, seed, b, hi - lo)
             for b, (lo, hi) in enumerate(batch_bounds(trajectories))]
    return np.concatenate([x for x, _ in parts]), np.concatenate([p for _, p in parts])


def batch_bounds(trajectories):
    """[(lo, hi)] trajectory range of every batch of an ensemble (ensemble_kernel.BATCH each)."""
    starts = [*range(0, int(trajectories), ek.BATCH), int(trajectories)]
    return list(itertools.pairwise(starts))


@dataclass(frozen=True, eq=False)
class EnsemblePlan:
    """What every batch of one start-up ensemble shares (:meth:`make` builds it).

    n, h : the chain; seed : batch b draws from ``numpy.random.default_rng([seed, b])``;
    bounds : [(lo, hi)] of every batch (:func:`batch_bounds`); times : (m,) output times
    (1/gammadot); eps_cut : trajectories with eps_min <= eps_cut (d) are excluded;
    ctrl : the stepper's control vector (chainslit.dynamics.orbit_replay.make_ctrl).
    """

    n: int
    h: float
    seed: int
    bounds: list
    times: np.ndarray
    eps_cut: float
    ctrl: np.ndarray

    @classmethod
    def make(cls, n, h, trajectories, seed, times, eps_cut=EPS_CUT, rtol=1e-7, t_limit=None):
        """The plan of :func:`startup` (``t_limit``, the time limit per orbit, default 40 x
        the free Jeffery period + 200; the stepper closes each orbit at its third crossing)."""
        from chainslit.dynamics.orbit_replay import make_ctrl

        if t_limit is None:
            t_limit = 200.0 + 40.0 * 2 * math.pi * (n + 1.0 / n)
        ctrl = make_ctrl(float(t_limit), n, h, rtol, 1e-10, 1e-10, 1e-2, 1_000_000, 3, 0.0,
                         math.inf)
        return cls(n, h, seed, batch_bounds(trajectories), times, eps_cut, ctrl)

    def configurations(self, batch):
        """Initial (x, p) of batch ``batch`` (:func:`batch_configurations`)."""
        lo, hi = self.bounds[batch]
        return batch_configurations(self.n, self.h, self.seed, batch, hi - lo)


def run_ensemble_batches(parts, plan, batches, threads, integrate_only=False):
    """Run ``batches`` (indices into ``plan.bounds``) of :class:`EnsemblePlan` ``plan`` with the
    compiled kernel ``parts`` (its point, coef and geom: chainslit.dynamics.orbit_replay.
    source_parts) on ``threads`` threads.

    Returns (sums (nb, m, 5), sqs (nb, m, 5), kept (nb,), rows (k, NSCAL)), batch-major.
    """
    xs, ps, starts = [], [], [0]
    for b in batches:
        lo, hi = plan.bounds[b]
        x, p = plan.configurations(b)
        xs.append(x)
        ps.append(p)
        starts.append(starts[-1] + hi - lo)
    xs = np.ascontiguousarray(np.concatenate(xs))
    ps = np.ascontiguousarray(np.concatenate(ps))
    nb, times = len(batches), plan.times
    sums = np.zeros((nb, len(times), ek.NCOMP))
    sqs = np.zeros((nb, len(times), ek.NCOMP))
    rows = np.zeros((len(xs), ek.NSCAL))
    kept = np.zeros(nb, dtype=np.int64)
    with numba_threads(threads):
        ek.integrate_batches(parts.point, parts.coef, parts.geom, plan.ctrl, xs, ps,
                             np.asarray(starts, dtype=np.int64), times, float(plan.eps_cut),
                             bool(integrate_only), sums, sqs, rows, kept)
    return sums, sqs, kept, rows


def _chunk(source, plan, batches):
    """One Dask task: ``batches`` on one thread (per-batch results, merged in batch order)."""
    from chainslit.dynamics.orbit_replay import source_parts

    return run_ensemble_batches(source_parts(source), plan, batches, 1)


class _Totals:
    """Running sums over batches, added strictly in batch order."""

    def __init__(self, m):
        self.sum = np.zeros((m, ek.NCOMP))
        self.sq = np.zeros((m, ek.NCOMP))
        self.kept = 0
        # rows: S_xy at t0 / long, then the moment (x - h/2) S_xy at t0 / long: (sum, sum of sq.)
        self.scalars = np.zeros((4, 2))
        self.resid = 0.0
        self.half = 0.0
        self.excluded = {}
        self.periods, self.eps = [], []
        self.stored = 0
        self.period_counts = np.zeros(len(PERIOD_BINS) - 1, dtype=np.int64)
        self.eps_counts = np.zeros(len(EPS_BINS) - 1, dtype=np.int64)
        self.first_kept = []

    def add(self, sums, sqs, kept, rows, sizes, offset, eps_cut, n_samples):
        for b in range(len(kept)):
            self.sum += sums[b]
            self.sq += sqs[b]
        self.kept += int(kept.sum())
        status = rows[:, ek.R_STATUS].astype(int)
        closed = status == stepper.STOP_CROSSINGS
        for code in np.unique(status[~closed]):
            reason = (f"not closed ({stepper.STOP_NAMES.get(int(code), 'spline')})"
                      if code < ek.CODE_SPLINE else
                      "too few steps for a spline" if code == ek.CODE_SPLINE else
                      "non-finite stresslet")
            self.excluded[reason] = self.excluded.get(reason, 0) + int((status == code).sum())
        eps = rows[closed, ek.R_EPS]
        near = eps <= eps_cut
        if near.any():
            key = f"eps_min <= {eps_cut:g}"
            self.excluded[key] = self.excluded.get(key, 0) + int(near.sum())
        good = closed.copy()
        good[closed] = ~near
        if int(good.sum()) != int(kept.sum()):
            raise RuntimeError("ensemble kernel: kept count and scalar rows disagree")
        per = rows[good, ek.R_PERIOD]
        lo = 0
        for size in sizes:   # batch by batch, so that the sums do not depend on the wave size
            sel = good[lo:lo + size]
            for j, col in enumerate((ek.R_T0, ek.R_MEAN, ek.R_T0 + ek.I_MOMENT,
                                     ek.R_MEAN + ek.I_MOMENT)):
                v = rows[lo:lo + size][sel, col]
                self.scalars[j] += (v.sum(), (v * v).sum())
            lo += size
        if good.any():
            means = rows[good][:, ek.R_MEAN + 1:ek.R_MEAN + ek.I_MOMENT]
            self.resid = max(self.resid, float(np.abs(means).max()))
            self.half = max(self.half, float((np.abs(per - rows[good, ek.R_HALF]) / per).max()))
        self.period_counts += np.histogram(per, PERIOD_BINS)[0]
        self.eps_counts += np.histogram(eps[np.isfinite(eps)], EPS_BINS)[0]
        room = SAMPLE_LIMIT - self.stored
        if room > 0:
            self.periods.extend(per[:room].tolist())
            self.eps.extend(eps[:room].tolist())
            self.stored += min(room, len(rows))
        if len(self.first_kept) < n_samples:
            idx = np.flatnonzero(good)[: n_samples - len(self.first_kept)]
            self.first_kept.extend(int(offset + i) for i in idx)

    def mean_se(self, j):
        k = self.kept
        if k < 1:
            return math.nan, math.nan
        s, q = self.scalars[j]
        mean = s / k
        if k < 2:
            return float(mean), math.nan
        var = max(q / k - mean * mean, 0.0) * k / (k - 1)
        return float(mean), float(math.sqrt(var / k))


def startup(source, trajectories: int, t_max: float, seed: int = 0, *, n_times: int = 2001,
            rtol: float = 1e-7, eps_cut: float = EPS_CUT, threads: int | None = None,
            chunks: int | None = None, client=None, progress=False, cancel=None,
            n_samples: int = 3, t_limit: float | None = None, flow=None, contact=None,
            mobility=None) -> "Startup":
    """The paper's start-up problem: ensemble stress after the onset of shear.

    Parameters
    ----------
    source : Table or FreeChain (a source with a compiled kernel; see
        chainslit.dynamics.orbit_replay.replay).
    trajectories : int >= 2, ensemble size before exclusions.
    t_max : float > 0, last time (1/gammadot); ``n_times`` uniform samples.
    seed : int >= 0; batch b of the ensemble draws from numpy's default_rng([seed, b]).
    rtol : integrator tolerance; eps_cut : exclude eps_min <= eps_cut (paper: 1e-5).
    threads : numba threads on this machine (default: every core numba may use).
    chunks, client : spread the batches over a dask.distributed Client in ``chunks``
        tasks (default 8), one thread each; same result as locally.
    progress : True for a progress bar, or a callable(done, total) called after every
        wave of batches (done and total in trajectories).
    cancel : a threading.Event (or a callable returning True) checked between waves of
        2 batches per thread (about 0.15 s apart for N = 5 on this project's 2-core
        machine); when set, :class:`Cancelled` is raised and nothing is returned.
        threads, chunks, client, progress and cancel are checked by
        chainslit.dynamics.runs.RunOptions (ValueError naming the argument).
    t_limit : time limit per orbit (default 40 x the free Jeffery period + 200).
    flow : the ambient flow (chainslit.flows; default: the source's own, the paper's shear);
        times are in 1/gammadot of the unit shear, stresses scale with the flow's rate.
    contact : a contact model (chainslit.contacts; default none): the walls' contact forces
        through the mobility table ``mobility`` (default looked up for (n, h)), in the
        compiled kernel of chainslit.dynamics.contact_kernel.  ``eps_cut`` still drops the
        trajectories whose gap falls below it (with a hard core of delta >= eps_cut, none).

    Returns
    -------
    Startup (bit-identical for any ``threads``, ``chunks`` or ``client``)
    """
    import time as _time

    from chainslit.dynamics.orbit_replay import source_parts, source_with_flow

    if (not isinstance(trajectories, (int, np.integer)) or isinstance(trajectories, bool)
            or not 2 <= trajectories <= MAX_TRAJECTORIES):
        raise ValueError(f"trajectories must be an integer from 2 to {MAX_TRAJECTORIES:.0e}, got "
                         f"{_short(trajectories)}")
    if not (isinstance(t_max, (int, float, np.floating, np.integer)) and not isinstance(t_max, bool)
            and math.isfinite(_as_float(t_max)) and t_max > 0):
        raise ValueError(f"t_max must be a finite number > 0, got {_short(t_max)}")
    if t_max > T_MAX:
        raise ValueError(f"t_max must be <= {T_MAX:g} (1/gammadot): beyond it the time samples "
                         f"cannot resolve an orbit's phase in double precision, got {_short(t_max)}")
    if not (isinstance(seed, (int, np.integer)) and not isinstance(seed, bool) and seed >= 0):
        raise ValueError(f"seed must be an integer >= 0, got {_short(seed)}")
    if (not isinstance(n_times, (int, np.integer)) or isinstance(n_times, bool)
            or not 2 <= n_times <= MAX_TIMES):
        raise ValueError(f"n_times must be an integer from 2 to {MAX_TIMES:.0e}, got "
                         f"{_short(n_times)}")
    if not (isinstance(rtol, float) and 0 < rtol < 1):
        raise ValueError(f"rtol must be a float in (0, 1), got {rtol!r}")
    run = RunOptions.from_kwargs(threads=threads, progress=progress, cancel=cancel,
                                 client=client, chunks=chunks)
    from chainslit.dynamics.contact_dynamics import with_contact

    source = with_contact(source_with_flow(source, flow), contact, mobility)
    parts = source_parts(source)
    if not parts.compiled:
        raise ValueError(f"source: startup needs a compiled kernel (a Table or FreeChain), got "
                         f"{type(source).__name__}; tabulate the model first "
                         f"('chainslit tabulate')")
    n, h = int(source.n), float(source.h)
    geometry.check_n(n)
    times = np.linspace(0.0, float(t_max), int(n_times))
    plan = EnsemblePlan.make(n, h, trajectories, seed, times, eps_cut, rtol, t_limit)
    bounds = plan.bounds
    totals = _Totals(len(times))
    start = _time.perf_counter()

    def add(batches, results):
        sizes = [bounds[b][1] - bounds[b][0] for b in batches]
        totals.add(*results, sizes, bounds[batches[0]][0], eps_cut, n_samples)

    def wave(lo, hi):
        batches = list(batch_range(lo, hi, ek.BATCH))
        add(batches, run_ensemble_batches(parts, plan, batches, run.threads))

    with run.reporter(int(trajectories), f"startup n={n} h={h:g}") as report:
        if run.client is None:     # waves of 2 batches per thread
            run_waves(run, int(trajectories), 2 * run.threads * ek.BATCH, wave, report,
                      "startup")
        else:
            nchunk = max(1, min(len(bounds), run.chunks or 8))
            groups = [list(g) for g in np.array_split(np.arange(len(bounds)), nchunk) if len(g)]
            futs = [run.client.submit(_chunk, source, plan, g, pure=False) for g in groups]
            for g, results in zip(groups, run.client.gather(futs), strict=True):
                add(g, results)
                report(bounds[g[-1]][1])
    seconds = _time.perf_counter() - start
    kept = totals.kept
    mean = totals.sum / max(kept, 1)
    var = np.maximum(totals.sq / max(kept, 1) - mean**2, 0.0)
    se = np.sqrt(var / max(kept - 1, 1))
    periods = np.asarray(totals.periods)
    window = times <= 2 * np.median(periods) if periods.size else times < 0
    amp = [float(np.ptp(mean[window, j])) if window.any() else math.nan for j in (1, 2)]
    samples = {}
    for j, i in enumerate(totals.first_kept):
        b = i // ek.BATCH
        xs, ps = plan.configurations(b)
        series, _ = ek.trajectory_series(parts.point, parts.coef, parts.geom, plan.ctrl,
                                         float(xs[i - bounds[b][0]]),
                                         np.ascontiguousarray(ps[i - bounds[b][0]]), times,
                                         float(eps_cut))
        samples[f"trajectory {j}"] = series
    return Startup(
        t=times, Sxy=mean[:, 0], S1=mean[:, 1], S2=mean[:, 2],
        Sxy_se=se[:, 0], S1_se=se[:, 1], S2_se=se[:, 2],
        periods=periods, eps_min=np.asarray(totals.eps),
        kept=kept, excluded=totals.excluded, sxy_t0=totals.mean_se(0),
        sxy_long=totals.mean_se(1), s1_amplitude=amp[0], s2_amplitude=amp[1],
        time_average_residual=totals.resid, samples=samples,
        info={"n": n, "h": h, "source": repr(source), "seed": int(seed),
              "trajectories": int(trajectories), "rtol": rtol, "eps_cut": eps_cut,
              "threads": run.threads if run.client is None else "dask", "seconds": seconds,
              "flow": _flow_of(source).describe(), "flow_scale": _flow_of(source).scale(h),
              "contact": getattr(source, "contact", None).describe()
              if hasattr(source, "contact") else {"contact": "NoContact"},
              "half_period_error": totals.half, "sample_limit": SAMPLE_LIMIT},
        Sxz=mean[:, 3], Syz=mean[:, 4], Sxz_se=se[:, 3], Syz_se=se[:, 4],
        Mxy=mean[:, ek.I_MOMENT], Mxy_se=se[:, ek.I_MOMENT], mxy_t0=totals.mean_se(2),
        mxy_long=totals.mean_se(3),
        period_hist=(PERIOD_BINS, totals.period_counts), eps_hist=(EPS_BINS, totals.eps_counts))


def _flow_of(source):
    from chainslit import flows
    return getattr(source, "flow", None) or flows.DEFAULT


def confinement_summary(result, model="slit-fts", sphere_mean=None):
    """Eqs. 20–22: short- and long-time <S_xy>/(N <S_sphere^H>) with <S_sphere^H> of ``model``.

    ``sphere_mean``: <S_sphere^H>/S_INF of ``model`` at the result's H when already known
    (chainslit.chain.sphere_results.mean_stresslet; computed here otherwise).
    """
    from chainslit.chain.sphere_results import mean_stresslet

    n, h = result.info["n"], result.info["h"]
    if sphere_mean is not None:
        sphere = float(sphere_mean)
    else:
        sphere = 1.0 if math.isinf(h) else mean_stresslet(h, model)
    scale = n * sphere
    return {"sphere_mean": sphere,
            "short": (result.sxy_t0[0] / scale, result.sxy_t0[1] / scale),
            "long": (result.sxy_long[0] / scale, result.sxy_long[1] / scale),
            "N1_amplitude": result.s1_amplitude / scale,
            "N2_amplitude": result.s2_amplitude / scale}
