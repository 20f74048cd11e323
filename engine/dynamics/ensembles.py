"""Start-up rheology of a dilute confined suspension (paper Secs. II C and V).

A suspension at equilibrium at rest is suddenly sheared.  Without Brownian
motion each chain follows its own periodic orbit; the ensemble's stress is the
average of the single-chain stresslets (paper Eq. 7).  Following the paper, each
trajectory is integrated over one period only, its stresslet is interpolated by
a cubic spline on [0, T] and extended periodically to any time.

Normalisations: <S_xy>/S_INF and <S_i>/S_INF (Eqs. 18–19); the confinement
summary uses <S_xy>/(N <S_sphere^H>) (Eqs. 20–22) with <S_sphere^H> of the
same model from chainslit.chain.sphere.  Times in 1/gammadot.
"""
import math
from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import CubicSpline
from tqdm import tqdm

from chainslit.chain import geometry
from chainslit.chain.geometry import S_INF

EPS_CUT = 1e-5  # the paper excludes trajectories with eps_min <= 1e-5 (Sec. V)


@dataclass
class Startup:
    """Ensemble response to the onset of shear.

    Attributes
    ----------
    t : (m,) times (1/gammadot).
    Sxy, S1, S2 : (m,) ensemble means over the kept trajectories, over S_INF.
    Sxy_se, S1_se, S2_se : (m,) standard errors of those means.
    periods : (k,) orbit periods T (1/gammadot) of the kept trajectories.
    eps_min : (k_all,) minimal chain gap (d) of every closed trajectory.
    kept, excluded : number kept and a dict reason -> count.
    sxy_t0, sxy_long : <S_xy>/S_INF at t = 0 and the long-time value (the
        ensemble mean of orbit time averages), each as (mean, standard error).
    s1_amplitude, s2_amplitude : max - min of <S_1>, <S_2> over the first two
        median periods (paper Fig. 19), over S_INF.
    time_average_residual : max over kept trajectories of |time average| of
        S1, S2, S_xz, S_yz over one period, over S_INF (zero by symmetry S3).
    samples : a few single-trajectory S_xy, S1, S2 series over S_INF (Figs. 16–17 insets).
    info : n, h, source description, seed, options.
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


def sample_equilibrium(n, h, count, rng):
    """Initial configurations from rho_eq (paper Sec. II C): (x (count,), p (count, 3)).

    Centres uniform between the walls, orientations uniform on the sphere,
    configurations overlapping a wall rejected; in free space x = 0.
    """
    xs, ps = [], []
    while len(xs) < count:
        m = 2 * (count - len(xs)) + 16
        p = rng.normal(size=(m, 3))
        p /= np.linalg.norm(p, axis=1)[:, None]
        if math.isinf(h):
            x = np.zeros(m)
            ok = np.ones(m, bool)
        else:
            x = rng.uniform(0.0, h, size=m)
            reach = 0.5 * (n - 1) * np.abs(p[:, 0]) + 0.5
            ok = (x - reach > 0) & (h - x - reach > 0)
        xs.extend(x[ok][: count - len(xs)])
        ps.extend(p[ok][: count - len(ps)])
    return np.asarray(xs), np.asarray(ps)


def _components(s):
    """(S_xy, S1, S2, S_xz, S_yz) over S_INF from stresslets (..., 3, 3)."""
    return np.stack([s[..., 0, 1], s[..., 1, 1] - s[..., 0, 0], s[..., 0, 0] - s[..., 2, 2],
                     s[..., 0, 2], s[..., 1, 2]], axis=-1) / S_INF


def trajectory(source, x0, p0, rtol, t_limit):
    """One orbit over at least one period: (times, components (m, 5), T, eps_min, status)."""
    from chainslit.dynamics.orbits import replay

    orb = replay(source, x0, p0, t_limit, rtol=rtol, periods=1)
    t, keep = np.unique(orb.t, return_index=True)
    eps_min = math.inf if math.isinf(float(source.h)) else orb.eps_min  # no walls
    return t, _components(orb.S[keep]), orb.period, eps_min, orb.status


def _chunk(source, xs, ps, times, rtol, t_limit, eps_cut, n_samples):
    """Partial sums over a chunk of trajectories (no per-trajectory arrays kept)."""
    m = len(times)
    acc = {"sum": np.zeros((m, 3)), "sq": np.zeros((m, 3)), "t0": [], "long": [],
           "periods": [], "eps": [], "excluded": {}, "resid": 0.0, "samples": []}
    for x0, p0 in zip(xs, ps):
        t, comp, period, eps_min, status = trajectory(source, x0, p0, rtol, t_limit)
        if not math.isfinite(period):
            acc["excluded"][f"not closed ({status})"] = acc["excluded"].get(
                f"not closed ({status})", 0) + 1
            continue
        acc["eps"].append(eps_min)
        if eps_min <= eps_cut:
            key = f"eps_min <= {eps_cut:g}"
            acc["excluded"][key] = acc["excluded"].get(key, 0) + 1
            continue
        spl = CubicSpline(t, comp, axis=0)
        vals = spl(np.mod(times, period))[:, :3]
        acc["sum"] += vals
        acc["sq"] += vals * vals
        mean = spl.integrate(0.0, period) / period
        acc["t0"].append(comp[0, 0])
        acc["long"].append(mean[0])
        acc["periods"].append(period)
        acc["resid"] = max(acc["resid"], float(np.abs(mean[1:]).max()))
        if len(acc["samples"]) < n_samples:
            acc["samples"].append(vals)
    return acc


def _merge(parts):
    out = parts[0]
    for p in parts[1:]:
        out["sum"] += p["sum"]
        out["sq"] += p["sq"]
        for k in ("t0", "long", "periods", "eps", "samples"):
            out[k].extend(p[k])
        for k, v in p["excluded"].items():
            out["excluded"][k] = out["excluded"].get(k, 0) + v
        out["resid"] = max(out["resid"], p["resid"])
    return out


def _mean_se(values):
    v = np.asarray(values, float)
    if v.size < 2:
        return (float(v.mean()) if v.size else math.nan, math.nan)
    return float(v.mean()), float(v.std(ddof=1) / math.sqrt(v.size))


def startup(source, trajectories: int, t_max: float, seed: int = 0, *, n_times: int = 2001,
            rtol: float = 1e-7, eps_cut: float = EPS_CUT, chunks: int | None = None, client=None,
            progress: bool = False, n_samples: int = 3, t_limit: float | None = None) -> "Startup":
    """The paper's start-up problem: ensemble stress after the onset of shear.

    Parameters
    ----------
    source : Table, Direct or FreeChain (see chainslit.dynamics.orbits.replay).
    trajectories : int >= 2, ensemble size before exclusions.
    t_max : float > 0, last time (1/gammadot); ``n_times`` uniform samples.
    seed : int, seed of numpy's default_rng for the initial configurations.
    rtol : integrator tolerance; eps_cut : exclude eps_min <= eps_cut (paper: 1e-5).
    chunks : number of work chunks (default 1 serially, 4 per worker on Dask);
    client : a dask.distributed Client to spread the chunks over (optional).
    t_limit : time limit per orbit (default 40 x the free Jeffery period + 200).

    Returns
    -------
    Startup
    """
    if not isinstance(trajectories, (int, np.integer)) or trajectories < 2:
        raise ValueError(f"trajectories must be an integer >= 2, got {trajectories!r}")
    if not (isinstance(t_max, (int, float)) and math.isfinite(t_max) and t_max > 0):
        raise ValueError(f"t_max must be a finite number > 0, got {t_max!r}")
    if not (isinstance(seed, (int, np.integer)) and seed >= 0):
        raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
    n, h = int(source.n), float(source.h)
    geometry._check_n(n)
    rng = np.random.default_rng(seed)
    xs, ps = sample_equilibrium(n, h, int(trajectories), rng)
    times = np.linspace(0.0, float(t_max), int(n_times))
    if t_limit is None:
        t_limit = 200.0 + 40.0 * 2 * math.pi * (n + 1.0 / n)
    nchunk = chunks or (1 if client is None else 8)
    idx = np.array_split(np.arange(len(xs)), nchunk)
    args = [(source, xs[i], ps[i], times, rtol, t_limit, eps_cut, n_samples) for i in idx]
    if client is None:
        it = tqdm(args, desc=f"startup n={n} h={h:g}", unit="chunk", disable=not progress)
        parts = [_chunk(*a) for a in it]
    else:
        futs = [client.submit(_chunk, *a, pure=False) for a in args]
        parts = client.gather(futs)
    acc = _merge(parts)
    kept = len(acc["periods"])
    mean = acc["sum"] / max(kept, 1)
    var = np.maximum(acc["sq"] / max(kept, 1) - mean**2, 0.0)
    se = np.sqrt(var / max(kept - 1, 1))
    window = times <= 2 * np.median(acc["periods"]) if kept else times < 0
    amp = [float(np.ptp(mean[window, j])) if window.any() else math.nan for j in (1, 2)]
    samples = {}
    for j, s in enumerate(acc["samples"]):
        samples[f"trajectory {j}"] = s
    return Startup(
        t=times, Sxy=mean[:, 0], S1=mean[:, 1], S2=mean[:, 2],
        Sxy_se=se[:, 0], S1_se=se[:, 1], S2_se=se[:, 2],
        periods=np.asarray(acc["periods"]), eps_min=np.asarray(acc["eps"]),
        kept=kept, excluded=acc["excluded"], sxy_t0=_mean_se(acc["t0"]),
        sxy_long=_mean_se(acc["long"]), s1_amplitude=amp[0], s2_amplitude=amp[1],
        time_average_residual=acc["resid"], samples=samples,
        info={"n": n, "h": h, "source": repr(source), "seed": int(seed),
              "trajectories": int(trajectories), "rtol": rtol, "eps_cut": eps_cut})


def confinement_summary(result, model="slit-fts"):
    """Eqs. 20–22: short- and long-time <S_xy>/(N <S_sphere^H>) with <S_sphere^H> of ``model``."""
    from chainslit.chain.sphere import mean_stresslet

    n, h = result.info["n"], result.info["h"]
    sphere = 1.0 if math.isinf(h) else mean_stresslet(h, model)
    scale = n * sphere
    return {"sphere_mean": sphere,
            "short": (result.sxy_t0[0] / scale, result.sxy_t0[1] / scale),
            "long": (result.sxy_long[0] / scale, result.sxy_long[1] / scale),
            "N1_amplitude": result.s1_amplitude / scale,
            "N2_amplitude": result.s2_amplitude / scale}
