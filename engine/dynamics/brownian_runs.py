"""Brownian chains between the walls: steady and transient shear rheology across Péclet numbers.

:func:`brownian` runs the compiled Euler–Maruyama dynamics of
chainslit.dynamics.brownian_kernel from the coefficient table of a chain (its response to the
shear) and the mobility table of the same (N, H) (its mobility, the divergence of the
mobility and the Brownian stress field).  Docs: docs/brownian.md.

Units.  Pe = gammadot / D_r0, D_r0 = kT M_r0 the free-space rotational diffusivity of the
chain about an axis perpendicular to it (M_r0 from chainslit.tables.mobility_tables.
free_rotational_mobility).  For Pe > 0 times are in 1/gammadot and kT = 1/(Pe M_r0) in
eta gammadot d^3; at Pe = 0 there is no shear and times are in 1/D_r0 (kT = 1/M_r0).
Stresslets per chain in S_INF = 5 pi/12 eta gammadot d^3 (the paper's normalisation; at
Pe = 0 in S_INF with gammadot replaced by D_r0).

Stress.  The hydrodynamic part is the chain's stresslet in the shear, S(q) of the
coefficient table; the Brownian part is kT B(q), whose mean is the mean stresslet of the
thermal forces (B = D.S_F, chainslit.chain.rigid_mobility).  S1 = S_yy - S_xx and
S2 = S_xx - S_zz (the paper's Eq. 13) are the per-chain contributions to N1 and N2.
"""
import math
import time as _time
from dataclasses import dataclass, field

import numpy as np

from chainslit import contacts, flows
from chainslit.chain import geometry
from chainslit.chain.rigid_mobility import mobility as chain_mobility
from chainslit.dynamics import brownian_kernel as bk
from chainslit.dynamics.ensembles import sample_equilibrium
from chainslit.dynamics.runs import RunOptions, numba_threads, run_waves
from chainslit.tables.grid import GEOM_LAYOUT
from chainslit.tables.kernel import velocity_coefficients
from chainslit.tables.mobility_tables import free_rotational_mobility, mobility_for
from chainslit.tables.table import TableKernel

QUANTITIES = ("Sxy", "S1", "S2")
PARTS = ("hydro", "brownian", "total")
PROFILE = ("pxpx", "pxpy", "pypy")
"""The orientation moments of :attr:`Brownian.orientation_profile` (per height bin)."""

SAMPLE_LIMIT = 200_000
"""Trajectories per block of start configurations and seeds (drawn one block at a time, so
memory does not grow with the ensemble), and the trajectories whose batches keep their own
histogram rows (``Brownian.batch_height`` / ``batch_tilt``).  A multiple of BATCH."""
MAX_STEPS = 10 ** 8
"""Most time steps per trajectory (t_max / dt); more is refused (ValueError naming t_max)."""
MIN_STEPS = 20
"""Fewest time steps over t_max: a given dt with fewer is refused (ValueError naming dt); the
default dt is shortened to t_max / MIN_STEPS where it would give fewer."""
DT_FRACTIONS = (0.1, 0.1, 0.01)
"""Largest dt accepted, as fractions of the shear time 1/gammadot (Pe > 0), the rotational
time tau_r and the translational time tau_t across the room (:func:`relaxation_times`):
ten times the default's share of the first two, 25 times of the third (:func:`dt_limit`)."""
WAVE_BATCHES = 2
"""Batches per thread in each wave after the first (the first has one per thread, so that
progress moves early); waves never change the result."""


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
    mean_y, var_y : (k,) the mean axial displacement <y - y0> (d) and its variance (d^2): their
        slopes are the mean axial velocity and twice the axial dispersion coefficient.
    steady["moment.total"] : <(x - h/2) S_xy> of the total stress (S_INF d), the first moment
        of chainslit.dynamics.channel (a channel flow's flow-rate change).
    height : (edges (41,), density (40,)) of x/H; tilt : (edges, density) of p_x;
    orientation : (cos theta edges (21,), phi edges (37,), density (20, 36)) of p on the
        unit sphere (theta from the vorticity axis z, phi in the x-y plane from x), per unit
        solid angle; all three over t >= t_steady.
    rejected, stuck, left : wall-overlap steps redrawn, steps where MAX_TRIES redraws all
        overlapped (the chain stayed), trajectories that left the tables (0: an error).
    batch_height, batch_tilt : (batches, 40) sample counts of the two histograms per batch
        of chainslit.dynamics.brownian_kernel.BATCH trajectories (independent: their
        scatter gives the histograms' statistical errors); the first SAMPLE_LIMIT / BATCH
        batches only (a bounded sample; height and tilt hold every trajectory).
    orientation_profile : (edges (41,) of x/H, {"pxpx", "pxpy", "pypy": (40,)}): the mean
        orientation moments in each height bin over t >= t_steady (NaN in an empty bin).
    batch_orientation : (batches, 3, 40) the sums of those moments per batch, beside
        batch_height (their counts): the profile's statistical errors.
    info : n, h, pe, kT, dt, steps, D_r0, sources, seed, threads, seconds, dt_limit,
        memory_estimate and max_memory (bytes), sample_limit, batch_rows.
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
    mean_y: np.ndarray = field(default_factory=lambda: np.empty(0))
    var_y: np.ndarray = field(default_factory=lambda: np.empty(0))
    batch_height: np.ndarray = None
    batch_tilt: np.ndarray = None
    orientation_profile: tuple = None
    batch_orientation: np.ndarray = None

    def steady_table(self):
        """Rows (part, quantity, mean, se) of the steady-state stresses."""
        return [(part, q, *self.steady[f"{part}.{q}"]) for part in PARTS for q in QUANTITIES]


def _check_real(value, name, low=None, strict=False):
    if not geometry.is_real(value) or not math.isfinite(float(value)):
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


def _check_initial(initial, n, h, trajectories, core=0.0):
    try:
        x0, p0 = initial
        x0 = np.asarray(x0, dtype=float).reshape(-1)
        p0 = np.asarray(p0, dtype=float).reshape(-1, 3)
    except (TypeError, ValueError):
        raise ValueError("initial must be a pair (x (m,), p (m, 3))") from None
    if len(x0) != trajectories or len(p0) != trajectories:
        raise ValueError(f"initial must hold {trajectories} configurations, got {len(x0)}")
    for x, p in zip(x0, p0, strict=True):
        geometry.validate_chain(n, h, x, p)
        if core and min(g.min() for g in geometry.sphere_gaps(n, h, x, p)) <= core:
            raise ValueError(f"initial: a configuration (x = {x:g}) has a sphere–wall gap "
                             f"within the hard core's delta = {core:g} d")
    return x0, p0 / np.linalg.norm(p0, axis=1)[:, None]


def _unit_flow(source, flow):
    """The source driven by ``flow`` divided by its scale (so gammadot = 1 in Pe and time)."""
    from chainslit.dynamics.orbit_replay import source_with_flow

    if flow is None:
        return source
    flow = flows.check_flow(flow)
    scale = flow.scale(float(source.h))
    if not scale > 0.0:
        raise ValueError(f"flow: {flow!r} has no shear (scale 0); Brownian chains without a flow "
                         "are pe=0")
    return source_with_flow(source, flow if scale == 1.0 else (1.0 / scale) * flow)


def thermal_energy(n, pe):
    """kT of a run of chains of n spheres at Pe (the unit of Pe: D_r0 = kT M_r0): 1/(Pe M_r0)
    in eta gammadot d^3 at Pe > 0, 1/M_r0 in eta D_r0 d^3 at Pe = 0."""
    m_r0 = free_rotational_mobility(int(n))
    return 1.0 / (pe * m_r0) if pe > 0 else 1.0 / m_r0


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
    chainslit.figures.brownian_figs.pe_sweep says where)."""
    tau_r, tau_t = relaxation_times(n, h, pe)
    t = 10 * max(tau_r, tau_t)
    if pe > 0:
        t += 3 * 2 * math.pi * (n + 1.0 / n) * min(1.0, pe / 10.0)
    return t if cap is None else min(t, cap)


def dt_limit(n, h, pe):
    """Largest time step :func:`brownian` accepts: the smallest of 0.1/gammadot (Pe > 0),
    0.1 tau_r and 0.01 tau_t (:data:`DT_FRACTIONS`, :func:`relaxation_times`)."""
    tau_r, tau_t = relaxation_times(n, h, pe)
    f_shear, f_rot, f_trans = DT_FRACTIONS
    cands = [f_rot * tau_r, f_trans * tau_t]
    if pe > 0:
        cands.append(f_shear)
    return min(cands)


def available_memory():
    """Bytes of memory available now (MemAvailable of /proc/meminfo, else the free physical
    pages of os.sysconf); None when neither can be read."""
    import os

    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
    except (OSError, ValueError, AttributeError):
        return None


_SAMPLE_BYTES = 220
"""Peak bytes per trajectory of drawing a block of start configurations (over-drawn normals,
uniforms, masks) plus the block's x, p and seeds, and the previous block while a wave
straddles the two (measured: 44 MB of peak RSS growth for a 1e6-chain run)."""
_INITIAL_BYTES = 72
"""Bytes per trajectory of validated ``initial`` configurations (copies of x and p)."""


def memory_estimate(trajectories, n_rec, threads, initial=False):
    """Bytes a :func:`brownian` run needs beyond its tables: one block of start configurations
    (at most :data:`SAMPLE_LIMIT`), the per-batch accumulators of one wave and the running
    totals (``n_rec`` output times), the kept batch histogram rows and, with ``initial``,
    copies of every given configuration.  Flat in ``trajectories`` beyond SAMPLE_LIMIT
    (except for ``initial``, which the caller already holds)."""
    trajectories, n_rec = int(trajectories), int(n_rec)
    batch = 8 * (n_rec * bk.NT + 2 * bk.NSTEADY + bk.HIST_ROWS * max(bk.NHIST, bk.NPH) + 3)
    nb = -(-trajectories // bk.BATCH)
    wave = min(nb, WAVE_BATCHES * int(threads))
    block = min(trajectories, SAMPLE_LIMIT)
    rows = min(nb, SAMPLE_LIMIT // bk.BATCH) * (3 + bk.NPROF) * bk.NHIST * 8
    results = 8 * n_rec * (bk.NT + 6 * bk.NQ + 1)
    total = (_SAMPLE_BYTES * block + (2 * wave + 2) * batch + rows + results
             + 64 * wave * bk.BATCH)
    if initial:
        total += _INITIAL_BYTES * trajectories
    return int(total)


def block_inputs(n, h, seed, block, count, gap=0.0):
    """Start configurations and kernel seeds of block ``block`` (``count`` trajectories) of a
    run: x (count,), p (count, 3), seeds (count,) int64.  Block 0 draws them from
    numpy.random.default_rng([seed, 7]) and default_rng([seed, 11]) (so a run of at most
    :data:`SAMPLE_LIMIT` trajectories is one block), block j >= 1 from default_rng([seed, 7,
    j]) and default_rng([seed, 11, j])."""
    key = [int(seed)] if block == 0 else [int(seed), None, int(block)]

    def rng(tag):
        k = list(key)
        if len(k) == 1:
            k.append(tag)
        else:
            k[1] = tag
        return np.random.default_rng(k)

    x0, p0 = sample_equilibrium(n, h, count, rng(7), gap)
    seeds = rng(11).integers(0, 2**32 - 1, count).astype(np.int64)
    return x0, p0, seeds


def brownian(source, pe: float, trajectories: int, t_max: float, seed: int = 0,
             dt: float | None = None, threads: int | None = None, *, mobility=None,
             t_steady: float | None = None, records: int = 200, initial=None,
             drift: bool = True, progress=None, cancel=None, flow=None,
             max_memory: float | None = None, contact=None) -> Brownian:
    """Brownian chains in shear between the walls (Pe = gammadot / D_r0).

    Parameters
    ----------
    source : Table of the chain (its shear response; chainslit.open_table).
    pe : Péclet number >= 0 (0: no shear, times in 1/D_r0).
    trajectories : int >= 1, independent chains, started from the equilibrium
        distribution (centres uniform between the walls, orientations uniform, no overlap),
        drawn in blocks of :data:`SAMPLE_LIMIT` (:func:`block_inputs`).
    t_max : last time (> 0; at most :data:`MAX_STEPS` steps of dt); dt : time step (default
        :func:`default_dt`, shortened to t_max / MIN_STEPS for short runs; a given dt must be
        at most :func:`dt_limit` and give at least :data:`MIN_STEPS` steps; rounded so that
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
    progress : callable(done, total) called after each wave (the first of threads x BATCH
        chains, then 2 x threads x BATCH; True: a progress bar).
    cancel : a threading.Event (or callable returning True) checked between waves; when
        set, chainslit.dynamics.ensembles.Cancelled is raised.  Waves do not change the
        result (each batch is summed in the same order).  threads, progress and cancel are
        checked by chainslit.dynamics.runs.RunOptions (ValueError naming the argument).
    flow : the ambient flow (chainslit.flows; default: the source's own, the paper's shear).
        Its scale (chainslit.flows.PlaneFlow.scale) is the gammadot of Pe and of the time
        unit: the flow is normalised by it before the run.
    contact : a wall contact model (chainslit.contacts; default none): a HardCore keeps every
        sphere–wall gap above delta (the rejection of wall-crossing steps moves to delta, and
        the starts are drawn with gaps above it); a Repulsion adds its drift M F, its strength
        in the run's force unit: eta d^2 per time unit (eta gammadot d^2 at Pe > 0, eta D_r0
        d^2 at Pe = 0), in which the thermal energy is :func:`thermal_energy`.  The stress
        outputs do not include the contact forces' stresslet S_F F (docs/contacts.md).
    max_memory : bytes the run may use beyond its tables (default: half the memory available
        now, :func:`available_memory`); a run whose :func:`memory_estimate` exceeds it is
        refused before it starts (ValueError naming ``trajectories``).  Memory is flat in
        ``trajectories`` beyond SAMPLE_LIMIT: statistics are summed wave by wave.

    Every argument is checked (ValueError naming it) before the run or its progress bar
    starts.

    Returns
    -------
    :class:`Brownian`.
    """
    plan = plan_brownian(source, pe, trajectories, t_max, seed, dt, threads, mobility=mobility,
                         t_steady=t_steady, records=records, initial=initial, drift=drift,
                         progress=progress, cancel=cancel, flow=flow, max_memory=max_memory,
                         contact=contact)
    return _run(plan)


@dataclass(frozen=True, eq=False)
class BrownianPlan:
    """A validated :func:`brownian` request (:func:`plan_brownian`): everything but the run."""

    source: object
    mob: object
    run: RunOptions
    n: int
    h: float
    pe: float
    kt: float
    m_r0: float
    trajectories: int
    seed: int
    dt: float
    n_steps: int
    record: int
    n_rec: int
    t_steady: float
    k_steady: int
    initial: tuple | None
    par: np.ndarray
    memory: int
    max_memory: float | None
    dt_limit: float
    contact: object = None


def plan_brownian(source, pe, trajectories, t_max, seed=0, dt=None, threads=None, *,
                  mobility=None, t_steady=None, records=200, initial=None, drift=True,
                  progress=None, cancel=None, flow=None, max_memory=None,
                  contact=None) -> BrownianPlan:
    """Check the arguments of :func:`brownian` (same signature) without running anything:
    a ValueError names the first bad one; returns the :class:`BrownianPlan`, whose ``memory``
    is the up-front :func:`memory_estimate` (bytes)."""
    if not isinstance(getattr(source, "kernel", None), TableKernel):   # docs/sources.md
        raise ValueError(f"source must be a Table (chainslit.open_table), got "
                         f"{type(source).__name__}")
    pe = _check_real(pe, "pe", 0.0)
    trajectories = _check_int(trajectories, "trajectories", 1)
    t_max = _check_real(t_max, "t_max", 0.0, strict=True)
    seed = _check_int(seed, "seed", 0)
    records = _check_int(records, "records", 1)
    if max_memory is not None:
        max_memory = _check_real(max_memory, "max_memory", 0.0, strict=True)
    run = RunOptions.from_kwargs(threads=threads, progress=progress, cancel=cancel)
    source = _unit_flow(source, flow)
    mob = mobility_for(source, mobility)
    n, h = int(source.n), float(source.h)
    contact = contacts.check_contact(contact)
    m_r0 = free_rotational_mobility(n)
    kt = 1.0 / (pe * m_r0) if pe > 0 else 1.0 / m_r0
    shear = 1.0 if pe > 0 else 0.0
    limit = dt_limit(n, h, pe)
    unit = "1/gammadot" if pe > 0 else "1/D_r0"
    if dt is None:
        dt = min(default_dt(n, h, pe, kt), t_max / MIN_STEPS)
    else:
        dt = _check_real(dt, "dt", 0.0, strict=True)
        if dt > limit:
            raise ValueError(
                f"dt must be <= {limit:.4g} {unit} here (0.1/gammadot, 0.1 tau_r, 0.01 tau_t "
                f"with tau_r, tau_t = {', '.join(f'{v:.4g}' for v in relaxation_times(n, h, pe))}"
                f"; default {default_dt(n, h, pe, kt):.4g}), got {dt!r}")
        if t_max / dt < MIN_STEPS - 1e-9:
            raise ValueError(f"dt must give at least {MIN_STEPS} steps over t_max = {t_max:g} "
                             f"(dt <= {t_max / MIN_STEPS:.4g}), got {dt!r} "
                             f"({t_max / dt:.3g} steps)")
    steps = t_max / dt
    if not steps <= MAX_STEPS:
        raise ValueError(f"t_max must give at most {MAX_STEPS:.0e} steps of dt = {dt:.4g} per "
                         f"trajectory (t_max <= {MAX_STEPS * dt:.4g}), got {t_max!r} "
                         f"({steps:.3g} steps)")
    n_steps = max(1, math.ceil(steps - 1e-9))
    dt = t_max / n_steps
    record = max(1, n_steps // records)
    n_rec = n_steps // record + 1
    t_steady = 0.5 * t_max if t_steady is None else _check_real(t_steady, "t_steady", 0.0)
    if t_steady > t_max:
        raise ValueError(f"t_steady must be <= t_max = {t_max:g}, got {t_steady!r}")
    k_steady = min(math.ceil(t_steady / (dt * record) - 1e-9), n_rec - 1)
    memory = memory_estimate(trajectories, n_rec, run.threads, initial=initial is not None)
    budget = max_memory
    if budget is None:
        avail = available_memory()
        budget = None if avail is None else 0.5 * avail
    if budget is not None and memory > budget:
        raise ValueError(
            f"trajectories = {trajectories} with records = {records} ({n_rec} output times"
            f"{', initial' if initial is not None else ''}): estimated {memory / 2**20:.1f} MiB, "
            f"more than max_memory = {budget / 2**20:.1f} MiB"
            f"{'' if max_memory is not None else ' (half the memory available now)'}")
    core = contact.delta if isinstance(contact, contacts.HardCore) else 0.0
    if initial is not None:
        initial = _check_initial(initial, n, h, trajectories, core)
    sg, mg = np.asarray(source.kernel.geom), np.asarray(mob.geom)
    coords = [i for i, key in enumerate(GEOM_LAYOUT)
              if key not in ("n_gap", "n_tilt", "lubricated", "order")]
    same = bool(np.array_equal(sg[coords], mg[coords]))
    kind, a, b = ((bk.CONTACT_HARDCORE, contact.delta, 0.0)
                  if isinstance(contact, contacts.HardCore) else
                  (bk.CONTACT_REPULSION, contact.strength, contact.debye_length)
                  if isinstance(contact, contacts.Repulsion) else (bk.CONTACT_NONE, 0.0, 0.0))
    par = np.array([n, h, kt, shear, dt, 1.0 if drift else 0.0, 1.0 if same else 0.0,
                    kind, a, b])
    return BrownianPlan(source=source, mob=mob, run=run, n=n, h=h, pe=pe, kt=kt, m_r0=m_r0,
                        trajectories=trajectories, seed=seed, dt=dt, n_steps=n_steps,
                        record=record, n_rec=n_rec, t_steady=t_steady, k_steady=k_steady,
                        initial=initial, par=par, memory=memory, max_memory=budget,
                        dt_limit=limit, contact=contact)


class _Inputs:
    """Start configurations and seeds of trajectories [lo, hi), one block at a time
    (:func:`block_inputs`; at most two blocks held), or slices of the given ``initial``."""

    def __init__(self, plan):
        self.plan = plan
        self.blocks = {}
        if plan.initial is not None:
            self.seeds = (np.random.default_rng([plan.seed, 11])
                          .integers(0, 2**32 - 1, plan.trajectories).astype(np.int64))

    def _block(self, j):
        if j not in self.blocks:
            for k in [k for k in self.blocks if k < j]:
                del self.blocks[k]
            lo = j * SAMPLE_LIMIT
            count = min(SAMPLE_LIMIT, self.plan.trajectories - lo)
            self.blocks[j] = block_inputs(self.plan.n, self.plan.h, self.plan.seed, j, count,
                                          gap=self.plan.par[8] if int(self.plan.par[7]) ==
                                          bk.CONTACT_HARDCORE else 0.0)
        return self.blocks[j]

    def __call__(self, lo, hi):
        if self.plan.initial is not None:
            x0, p0 = self.plan.initial
            return x0[lo:hi], p0[lo:hi], self.seeds[lo:hi]
        parts = []
        for j in range(lo // SAMPLE_LIMIT, -(-hi // SAMPLE_LIMIT)):
            x, p, s = self._block(j)
            a, b = max(lo - j * SAMPLE_LIMIT, 0), min(hi - j * SAMPLE_LIMIT, len(x))
            parts.append((x[a:b], p[a:b], s[a:b]))
        if len(parts) == 1:
            return parts[0]
        return tuple(np.concatenate([q[i] for q in parts]) for i in range(3))


def _run(plan):
    source, mob, run = plan.source, plan.mob, plan.run
    n, h, pe, kt, dt, n_rec = plan.n, plan.h, plan.pe, plan.kt, plan.dt, plan.n_rec
    trajectories = plan.trajectories
    start = _time.perf_counter()
    vcoef, nv = velocity_coefficients(source.kernel.coef)
    inputs = _Inputs(plan)
    tot = np.zeros((n_rec, bk.NT))
    st = np.zeros((bk.NSTEADY, 2))
    hsum = np.zeros((bk.HIST_ROWS, max(bk.NHIST, bk.NPH)))
    counts = np.zeros(3, dtype=np.int64)
    keep_rows = SAMPLE_LIMIT // bk.BATCH
    rows_h, rows_c, rows_o = [], [], []
    kept_rows = 0

    def wave(lo, hi):
        nonlocal kept_rows
        x0, p0, seeds = inputs(lo, hi)
        acc, steady, hist, cnt = bk.brownian_batches(
            np.ascontiguousarray(x0), np.ascontiguousarray(p0), np.ascontiguousarray(seeds),
            source.kernel.coef, vcoef, nv, source.kernel.geom, mob.coef, mob.geom, plan.par,
            plan.n_steps, plan.record, plan.k_steady)
        for b in range(len(acc)):      # batch order: the sums do not depend on the waves
            tot[...] += acc[b]
            st[...] += steady[b]
            hsum[...] += hist[b]
        counts[...] += cnt.sum(axis=0)
        room = keep_rows - kept_rows
        if room > 0:
            rows_h.append(hist[:room, 0, :bk.NHIST].copy())
            rows_c.append(hist[:room, 1, :bk.NHIST].copy())
            rows_o.append(hist[:room, 2 + bk.NTH:, :bk.NHIST].copy())
            kept_rows += min(room, len(hist))

    desc = f"brownian n={n} h={h:g} pe={pe:g}"
    with numba_threads(run.threads), run.reporter(trajectories, desc) as report:
        run_waves(run, trajectories, WAVE_BATCHES * run.threads * bk.BATCH, wave, report,
                  "brownian", first=run.threads * bk.BATCH)
    seconds = _time.perf_counter() - start
    left = int(counts[2])
    kept = trajectories
    if left:
        raise RuntimeError(f"{left} trajectories reached configurations outside the tables")
    mean_all = tot[:, :bk.NQ] / kept
    var = np.maximum(tot[:, bk.NQ:2 * bk.NQ] / kept - mean_all ** 2, 0.0)
    se_all = np.sqrt(var / max(kept - 1, 1))
    mean, se = {}, {}
    for a, part in enumerate(PARTS):
        mean[part] = {q: mean_all[:, 3 * a + b] for b, q in enumerate(QUANTITIES)}
        se[part] = {q: se_all[:, 3 * a + b] for b, q in enumerate(QUANTITIES)}
    names = [f"{part}.{q}" for part in PARTS for q in QUANTITIES] + ["pxpy", "pxpx", "pypy",
                                                                      "pzpz", "moment.total"]
    steady_out = {}
    for j, name in enumerate(names):
        m = st[j, 0] / kept
        v = max(st[j, 1] / kept - m * m, 0.0)
        steady_out[name] = (float(m), float(math.sqrt(v / max(kept - 1, 1))))
    h_counts = hsum[0, :bk.NHIST]
    c_counts = hsum[1, :bk.NHIST]
    o_counts = hsum[2:2 + bk.NTH, :bk.NPH]
    with np.errstate(invalid="ignore", divide="ignore"):
        prof = hsum[2 + bk.NTH:, :bk.NHIST] / np.where(h_counts > 0, h_counts, np.nan)
    total = max(h_counts.sum(), 1.0)
    h_edges = np.linspace(0.0, 1.0, bk.NHIST + 1)
    c_edges = np.linspace(-1.0, 1.0, bk.NHIST + 1)
    th_edges = np.linspace(-1.0, 1.0, bk.NTH + 1)
    ph_edges = np.linspace(-math.pi, math.pi, bk.NPH + 1)
    solid = (2.0 / bk.NTH) * (2 * math.pi / bk.NPH)
    times = np.arange(n_rec) * plan.record * dt
    info = {"n": n, "h": h, "pe": pe, "kT": kt, "dt": dt, "steps": plan.n_steps,
            "record_every": plan.record, "t_steady": plan.t_steady, "D_r0": kt * plan.m_r0,
            "M_r0": plan.m_r0, "trajectories": trajectories, "kept": kept, "seed": plan.seed,
            "threads": run.threads, "seconds": seconds,
            "steps_per_second": trajectories * plan.n_steps / seconds,
            "dt_limit": plan.dt_limit, "memory_estimate": plan.memory,
            "max_memory": plan.max_memory, "sample_limit": SAMPLE_LIMIT,
            "batch_rows": kept_rows,
            "time_unit": "1/gammadot" if pe > 0 else "1/D_r0",
            "source": {"path": str(getattr(source, "path", "")),
                       "model": getattr(source, "model", None)},
            "mobility": {"path": str(mob.path), "model": mob.model, "options": mob.options},
            "flow": getattr(getattr(source, "flow", None), "describe", dict)(),
            "contact": (plan.contact or contacts.NONE).describe()}
    return Brownian(
        t=times, mean=mean, se=se, steady=steady_out,
        p_corr=tot[:, 2 * bk.NQ] / kept, msd_x=tot[:, 2 * bk.NQ + 1] / kept,
        msd_z=tot[:, 2 * bk.NQ + 2] / kept, mean_x=tot[:, 2 * bk.NQ + 3] / kept,
        mean_y=tot[:, 2 * bk.NQ + 4] / kept,
        var_y=np.maximum(tot[:, 2 * bk.NQ + 5] / kept - (tot[:, 2 * bk.NQ + 4] / kept) ** 2, 0.0),
        height=(h_edges, h_counts / total / (1.0 / bk.NHIST)),
        tilt=(c_edges, c_counts / total / (2.0 / bk.NHIST)),
        orientation=(th_edges, ph_edges, o_counts / total / solid),
        rejected=int(counts[0]), stuck=int(counts[1]), left=left, info=info,
        batch_height=np.concatenate(rows_h), batch_tilt=np.concatenate(rows_c),
        orientation_profile=(h_edges, dict(zip(PROFILE, prof, strict=True))),
        batch_orientation=np.concatenate(rows_o))
