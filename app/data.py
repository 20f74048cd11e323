"""Data layer of the dashboard: tables, orbits, ensembles and the frames behind every plot.

Everything the views show passes through a :class:`pandas.DataFrame` built
here; :mod:`chainslit.app.plots` draws that frame and the view offers the same frame as
CSV, so a download holds exactly the plotted numbers.

Units and normalisations are those of ``docs/contract.md``:
lengths in sphere diameters d, time in 1/gammadot, velocities in gammadot d,
angular velocities in gammadot, stresslets over S_INF = 5 pi/12 eta gammadot d^3.

Caching (one server process, shared by all sessions):

* the table of each (N, H) is looked up once, and again whenever an app build
  finishes (:func:`find_table`, chainslit.app.builds);
* orbits are cached per (table, x0, theta0, phi0, periods, rtol) with ``pn.cache``;
* start-up ensembles are cached per (N, H, size, seed, table) in a dict guarded by a
  lock (their computation reports progress, which ``pn.cache`` cannot key on).
"""
import math
import os
import threading
import time
from pathlib import Path

import numpy as np
import pandas as pd
import panel as pn

import chainslit
from chainslit import flows
from chainslit.app import workers
from chainslit.chain.geometry import S_INF, orientation
from chainslit.chain.orient import FUNCTION_NAMES
from chainslit.tables.table import available_tables

T_MAX = 1000.0
"""Last time of every start-up ensemble (1/gammadot), as ``chainslit rheology``."""

N_TIMES = 2001
"""Samples of the ensemble means on [0, T_MAX]."""

ENSEMBLE_SIZES = (1000, 2000, 10000)
"""Ensemble sizes offered by the views (2000 is the default)."""

BENCH_ENV = "CHAINSLIT_BENCH_CSV"
"""Environment variable naming the benchmark CSV (default ``bench-out/bench.csv``)."""

ENSEMBLE_THREADS = max(1, (os.cpu_count() or 2) - 1)
"""Numba threads of one dashboard ensemble: one core stays free for the server."""

_ENSEMBLES = {}
_SUMMARIES = {}
_TABLES = {}
_LOCK = threading.Lock()


# --------------------------------------------------------------------------
# tables
# --------------------------------------------------------------------------
SYSTEMS_TTL = 30.0
"""Seconds a listing of the tables is reused (reading every store's attributes takes about
0.3 s, on the event loop of every new session); an app build finishing renews it at once."""

_SYSTEMS = {}


def systems(path=None):
    """(N, H) of every complete slit-fts table in the lookup order (shipped or built), sorted.

    Parameters
    ----------
    path : str or Path, optional
        Directory of stores (default: the shipped tables/ or ``CHAINSLIT_TABLES``).
        Read again after :data:`SYSTEMS_TTL` seconds or when an app build finishes: tables
        that finish building appear without a restart.

    Returns
    -------
    list of (int, float)
    """
    from chainslit.app import builds

    key = (None if path is None else str(path), os.environ.get("CHAINSLIT_TABLES"))
    now = time.monotonic()
    with _LOCK:
        hit = _SYSTEMS.get(key)
    if hit is not None and hit[0] == builds.generation() and now - hit[1] < SYSTEMS_TTL:
        return list(hit[2])
    gen = builds.generation()
    out = sorted({(int(e["n"]), float(e["h"])) for e in available_tables(path)
                  if e.get("status") == "complete" and e.get("model") == "slit-fts"
                  and not e.get("options")})
    with _LOCK:
        _SYSTEMS[key] = (gen, now, out)
    return list(out)


def system_label(n, h):
    """Label of one system, e.g. ``N=2, H/d=4``."""
    return f"N={int(n)}, H/d={float(h):g}"


MAX_N = 8
"""Longest chain the views offer."""

NO_WALLS_H = 100.0
"""Wall separation standing in for "no walls" (the shipped H/d = 100 tables)."""


def check_system(n, h):
    """(n, h) as (int, float), or a ValueError naming N or H/d."""
    try:
        n_val = int(n)
    except (TypeError, ValueError):
        raise ValueError(f"N must be an integer 1–{MAX_N}, got {n!r}") from None
    if not 1 <= n_val <= MAX_N or n_val != float(n):
        raise ValueError(f"N must be an integer 1–{MAX_N}, got {n!r}")
    try:
        h_val = float(str(h).strip())
    except ValueError:
        raise ValueError(f"H/d must be a number > 1 (the walls are 1 d apart at contact), "
                         f"got {h!r}") from None
    if not math.isfinite(h_val) or h_val <= 1.0:
        raise ValueError(f"H/d must be a number > 1 (the walls are 1 d apart at contact), "
                         f"got {h!r}")
    if h_val > 1000.0:
        raise ValueError(f"H/d must be at most 1000 (use {NO_WALLS_H:g} for no walls), "
                         f"got {h!r}")
    return n_val, h_val


FLOWS = ("simple shear", "plane Poiseuille")
"""The ambient flows the views offer: the paper's shear and plane Poiseuille flow (its wall
shear rate the unit of time, docs/poiseuille.md)."""
SHEAR = ("shear",)
BOTH_DRIVES = ("shear", "poiseuille")


def flow_of(name):
    """The chainslit.flows flow of a view's flow choice (:data:`FLOWS`)."""
    from chainslit import flows

    if name == "plane Poiseuille":
        return flows.PlanePoiseuille(wall_rate=1.0)
    if name in (None, "simple shear"):
        return flows.DEFAULT
    raise ValueError(f"flow must be one of {', '.join(FLOWS)}, got {name!r}")


def drives_of(name):
    """The table drives a view's flow choice needs."""
    return BOTH_DRIVES if name == "plane Poiseuille" else SHEAR


def find_table(n, h, drives=SHEAR):
    """The table the views use for (n, h) holding ``drives``, or None when none exists yet.

    The best table of the lookup order (chainslit.tables.table.find_table, as
    ``chainslit.open_table``: a converged, certified one first, then slit-fts), else the
    app's own coarse build (chainslit.app.builds, which holds both drives).  Looked up again
    whenever a build finishes.
    """
    from chainslit.app import builds
    from chainslit.tables.table import Table, TableNotFoundError
    from chainslit.tables.table import find_table as lookup

    drives = tuple(drives)
    key = (int(n), float(h), drives)
    gen = builds.generation()
    with _LOCK:
        hit = _TABLES.get(key)
    if hit is not None and hit[0] == gen:
        return hit[1]
    try:
        tab = lookup(key[0], key[1], drives=drives)
    except TableNotFoundError:
        path = builds.coarse_table_path(key[0], key[1], drives)
        tab = Table(path) if path is not None else None
    with _LOCK:
        _TABLES[key] = (gen, tab)
    return tab


def table_path(n, h, drives=SHEAR):
    """The path of the table :func:`find_table` gives for (n, h, drives), or None, without
    opening it when it is not open yet (attributes only: milliseconds; a view over many
    systems keys its cache by the path)."""
    from chainslit.app import builds
    from chainslit.tables.table import locate_table

    drives = tuple(drives)
    key = (int(n), float(h), drives)
    with _LOCK:
        hit = _TABLES.get(key)
    if hit is not None and hit[0] == builds.generation():
        return None if hit[1] is None else Path(hit[1].path)
    path = locate_table(key[0], key[1], drives=drives)
    return path if path is not None else builds.coarse_table_path(key[0], key[1], drives)


def preload_tables():
    """Open the table of every system that has one (:func:`find_table`), so that a view over
    many systems (the confinement summary: 32) never opens them on the event loop.  The
    served app runs this in a background thread at start; returns the count opened."""
    count = 0
    for n, h in systems():
        try:
            count += find_table(n, h) is not None
        except (ValueError, OSError):    # a damaged store: the view that needs it says so
            continue
    return count


def table(n, h, drives=SHEAR):
    """The table of (n, h) the views use (:func:`find_table`); TableNotFoundError if none."""
    from chainslit.tables.table import TableNotFoundError

    tab = find_table(n, h, drives)
    if tab is None:
        raise TableNotFoundError(f"no table for {system_label(n, h)} yet: build one from the "
                                 "view, or with `chainslit tabulate`")
    return tab


def is_coarse_build(tab):
    """Whether a table is the app's own coarse build."""
    return Path(tab.path).parent.name == "coarse"


def table_label(tab):
    """Which table a view uses: model, grid and its measured error, in one line."""
    g = tab.grid
    cert = tab.meta.get("certificate")
    if tab.meta.get("construction") and cert:
        err = cert["errors"]
        what = (f"converged slit-multipole L={tab.options.get('L')}, certified vs "
                f"L={cert['reference']['L']}: S {err['S']:.1e} of max S_xy, Ω {err['Omega']:.1e} γ̇")
    else:
        summary = (tab.meta.get("interpolation_error") or {}).get("summary") or {}
        far = summary.get("gap >= 1e-3")
        what = f"{tab.model}" + (f", interpolation error {far:.1e}" if far is not None else "")
    where = ", coarse app build" if is_coarse_build(tab) else ""
    return f"table: {what}; {g.n_gap}×{g.n_tilt} nodes{where}"


def stored_functions(tab):
    """Names of the functions a table stores (``FUNCTION_NAMES`` plus e.g. ``vn_over_gap``)."""
    names = tab.meta.get("stored_functions") or list(FUNCTION_NAMES)
    return list(names)[: tab.values.shape[2]]


def function_label(name):
    """Axis label of a stored function with its unit (stresslets over S_INF)."""
    if name.startswith("s"):
        return f"{name} / S∞"
    if name.startswith("u"):
        return f"{name}  [γ̇d]"
    if name.startswith("w"):
        return f"{name}  [γ̇]"
    if name == "vn_over_gap":
        return "v_n / ε  [γ̇]"
    return name


# --------------------------------------------------------------------------
# orbits
# --------------------------------------------------------------------------
def height_range(n, h, p):
    """Allowed centre heights (lo, hi) of a chain with orientation p (d).

    Raises
    ------
    ValueError
        When the chain does not fit between the walls at this orientation.
    """
    reach = 0.5 + 0.5 * (int(n) - 1) * abs(float(p[0]))
    lo, hi = reach + 1e-9, float(h) - reach - 1e-9
    if lo >= hi:
        raise ValueError(f"theta0/phi0: a chain of N = {n} at |p_x| = {abs(p[0]):.3g} does not "
                         f"fit in H/d = {h:g}; choose a flatter orientation")
    return lo, hi


CONTACTS = ("none", "hard core, δ = 1e-3 d", "hard core, δ = 1e-2 d",
            "repulsion, 10 exp(−gap / 0.01 d)")
"""The wall contact models the Orbit explorer offers (chainslit.contacts; docs/contacts.md)."""


def contact_of(name):
    """The chainslit.contacts model of a view's contact choice (:data:`CONTACTS`)."""
    from chainslit import contacts

    models = {CONTACTS[0]: contacts.NONE, CONTACTS[1]: contacts.HardCore(1e-3),
              CONTACTS[2]: contacts.HardCore(1e-2), CONTACTS[3]: contacts.Repulsion(10.0, 0.01)}
    if name is None:
        return contacts.NONE
    if name not in models:
        raise ValueError(f"contact must be one of {', '.join(CONTACTS)}, got {name!r}")
    return models[name]


def orbit(n, h, x0, theta_deg, phi_deg, periods=1.0, rtol=1e-8, flow="simple shear",
          contact="none"):
    """Replay one orbit from the table of (n, h) (``chainslit.replay``), cached.

    Parameters
    ----------
    n, h : the system; x0 : start height (d), clamped into the allowed range.
    theta_deg, phi_deg : start orientation (paper Eq. 9 angles, degrees).
    periods : number of periods to integrate (multiple of 1/2).
    rtol : relative tolerance of the integrator; atol is min(1e-10, rtol/100), as
        ``chainslit orbit --tolerance``.
    flow : a name of :data:`FLOWS` (plane Poiseuille: a table holding its drive).
    contact : a name of :data:`CONTACTS` (a model other than none needs the system's
        mobility table); the orbit's ``contact_force`` then holds the force at each sample.

    Returns
    -------
    (Orbit, float)
        The orbit and the start height actually used.
    """
    tab = table(n, h, drives_of(flow))
    return _orbit(str(tab.path), int(n), float(h), float(x0), float(theta_deg), float(phi_deg),
                  float(periods), float(rtol), str(flow), str(contact))


@pn.cache(max_items=128)
def _orbit(path, n, h, x0, theta_deg, phi_deg, periods, rtol, flow="simple shear",
           contact="none"):
    """:func:`orbit` of the table at ``path`` (the cache key names the table and the flow)."""
    p0 = orientation(math.radians(theta_deg), math.radians(phi_deg))
    lo, hi = height_range(n, h, p0)
    model = contact_of(contact)
    core = getattr(model, "delta", 0.0)
    lo, hi = lo + core, hi - core
    if lo >= hi:
        raise ValueError(f"contact: the chain does not fit with a hard core of {core:g} d at "
                         "this orientation; choose a flatter one")
    x_used = min(max(float(x0), lo), hi)
    src = table(n, h, drives_of(flow)).with_flow(flow_of(flow))
    if model.active:
        from chainslit.dynamics.contact_dynamics import ContactSource, contact_forces

        try:
            src = ContactSource(src, model)
        except ValueError as exc:
            raise ValueError(f"contact: {exc}; the contact models need the chain's mobility "
                             "table (`chainslit tabulate --mobility`)") from None
    orb = chainslit.replay(src, x_used, p0, 5000.0, periods=periods, rtol=rtol,
                           atol=min(1e-10, 1e-2 * float(rtol)))
    if model.active:
        orb.contact_force = contact_forces(orb, src)[0]
    return orb, x_used


CLAMP_TOLERANCE = 1e-6
"""A start height moved by less than this (d) is not reported as clamped."""

LOG_ROLLING = 1e-6
"""|(p_x, p_y)| below this along a whole orbit: the chain log-rolls about z (the round-off
of a start along z grows to about 3e-9 over a period of the table replay)."""


def is_log_rolling(orb):
    """Whether p stays along the vorticity axis z (to :data:`LOG_ROLLING`) for the whole orbit."""
    return bool(np.max(np.hypot(orb.p[:, 0], orb.p[:, 1])) < LOG_ROLLING)


def orbit_frame(orb):
    """Orbit samples: t, x, p, theta/phi (deg), gap (d), S_xy, S1, S2 over S_INF.

    A log-rolling chain (p along z, :func:`is_log_rolling`) is a fixed point: p and the
    stresslets are shown at their symmetric values (theta 0, S constant), phi, which is
    undefined there, as NaN; ``frame.attrs["log_rolling"]`` says so.
    """
    s = orb.S / S_INF
    frame = pd.DataFrame({
        "t": orb.t, "x": orb.r[:, 0], "px": orb.p[:, 0], "py": orb.p[:, 1], "pz": orb.p[:, 2],
        "theta_deg": np.degrees(orb.theta), "phi_deg": np.degrees(orb.phi), "gap": orb.gap,
        "Sxy": s[:, 0, 1], "S1": s[:, 1, 1] - s[:, 0, 0], "S2": s[:, 0, 0] - s[:, 2, 2],
        "contact_force": np.zeros(len(orb.t)) if orb.contact_force is None else
        orb.contact_force})
    rolling = is_log_rolling(orb)
    if rolling:
        frame[["px", "py"]] = 0.0
        frame["pz"] = np.sign(frame["pz"].iloc[0])
        frame["theta_deg"] = 0.0 if frame["pz"].iloc[0] > 0 else 180.0
        frame["phi_deg"] = np.nan
        for col in ("Sxy", "S1", "S2"):
            frame[col] = float(frame[col].mean())
    frame.attrs["log_rolling"] = rolling
    return frame


def chain_frame(n, x, p):
    """Sphere centres (k, x, y, z) of a chain at height x with orientation p (d).

    The lateral position (y, z) of the centre never matters (the walls are
    homogeneous in their plane), so the centre is drawn at y = z = 0.
    """
    k = np.arange(1, int(n) + 1)
    off = (k - 0.5 * (int(n) + 1))[:, None] * np.asarray(p, dtype=float)[None, :]
    return pd.DataFrame({"k": k, "x": float(x) + off[:, 0], "y": off[:, 1], "z": off[:, 2]})


def orbit_state(orb, t):
    """(x, p) of an orbit at time t (dense output, t clipped to the orbit)."""
    t = min(max(float(t), float(orb.t[0])), float(orb.t[-1]))
    st = orb.at([t])
    return float(st["r"][0, 0]), st["p"][0]


# --------------------------------------------------------------------------
# start-up ensembles
# --------------------------------------------------------------------------
def _key(n, h, size, seed, flow=FLOWS[0]):
    path = table_path(n, h, drives_of(flow))
    return (int(n), float(h), int(size), int(seed), None if path is None else str(path),
            str(flow))


def cached_ensemble(n, h, size, seed=0, flow=FLOWS[0]):
    """The cached ``Startup`` of (n, h, size, seed) in ``flow`` (a name of :data:`FLOWS`) on
    the current table of (n, h), or None."""
    key = _key(n, h, size, seed, flow)
    with _LOCK:
        return _ENSEMBLES.get(key)


def ensemble(n, h, size, seed=0, flow=FLOWS[0], progress=None, cancel=None):
    """Start-up ensemble (``chainslit.dynamics.ensembles.startup``) of one system, cached.

    Parameters
    ----------
    n, h : the system (its table: :func:`table`).
    size : int >= 2, trajectories before exclusions; seed : int >= 0.
    flow : a name of :data:`FLOWS` (plane Poiseuille: a table holding its drive).
    progress : callable(done, total), optional, called after every wave of batches
        (done and total in trajectories).
    cancel : threading.Event, optional; when set the run stops within a wave and
        raises :class:`chainslit.dynamics.ensembles.Cancelled` (nothing is cached).

    Returns
    -------
    (Startup, float)
        The result and the seconds its computation took (0 when cached).
    """
    from chainslit.dynamics.ensembles import startup

    key = _key(n, h, size, seed, flow)
    with _LOCK:
        if key in _ENSEMBLES:
            if progress is not None:
                progress(1, 1)
            return _ENSEMBLES[key], 0.0
    start = time.perf_counter()
    if workers.active():     # the served app: a niced worker process
        res = workers.run(key[4], key[2], T_MAX, key[3], N_TIMES, progress=progress,
                          cancel=cancel, flow=flow_of(key[5]))
    else:
        res = startup(table(n, h, drives_of(flow)).with_flow(flow_of(flow)), key[2], T_MAX,
                      key[3], n_times=N_TIMES, progress=progress, cancel=cancel,
                      threads=ENSEMBLE_THREADS)
    seconds = time.perf_counter() - start
    with _LOCK:
        _ENSEMBLES[key] = res
    return res, seconds


def stress_frame(res):
    """Ensemble means and standard errors over S_INF against gammadot t, and the flow-rate
    change of a channel flow per unit volume fraction, dQ (chainslit.dynamics.channel: the
    first moment (6 / H) <(x - H/2) S_xy> / (eta gammadot d^3) over N pi / 6; 0 without walls)."""
    h, n = float(res.info["h"]), int(res.info["n"])
    scale = float(res.info.get("flow_scale", 1.0)) or 1.0
    k = 6.0 * S_INF / (h * scale) / (n * math.pi / 6.0) if math.isfinite(h) else 0.0
    mxy = res.Mxy if len(res.Mxy) else np.zeros_like(res.t)
    mse = res.Mxy_se if len(res.Mxy_se) else np.zeros_like(res.t)
    return pd.DataFrame({"t": res.t, "Sxy": res.Sxy, "Sxy_se": res.Sxy_se, "S1": res.S1,
                         "S1_se": res.S1_se, "S2": res.S2, "S2_se": res.S2_se,
                         "dQ": k * mxy, "dQ_se": k * mse})


@pn.cache(max_items=16)
def jeffery_period(n):
    """Free-space Jeffery period T_inf of an N-chain (1/gammadot, model ``free``)."""
    from chainslit.chain.freechains import bretherton_constant, jeffery_from_b

    return jeffery_from_b(bretherton_constant(int(n), "free"))[1]


def period_frame(results, bins=40, relative=False):
    """Period distributions p(T)/p_max of several ensembles (paper Fig. 6).

    Parameters
    ----------
    results : dict (n, h) -> Startup.
    bins : histogram bins per system.
    relative : histogram log10(gammadot (T - T_inf)) instead of gammadot T
        (periods not above T_inf are left out).

    Returns
    -------
    DataFrame with columns system, N, H, T (bin centre), p (p(T)/p_max), T_inf.
    """
    rows = []
    for (n, h), res in results.items():
        per = np.asarray(res.periods, dtype=float)
        t_inf = jeffery_period(n)
        if relative:
            per = per[per > t_inf]
            per = np.log10(per - t_inf)
        if per.size == 0:
            continue
        hist, edges = np.histogram(per, bins=bins)
        centres = 0.5 * (edges[1:] + edges[:-1])
        peak = max(hist.max(), 1)
        for c, v in zip(centres, hist, strict=False):
            rows.append((system_label(n, h), n, h, c, v / peak, t_inf))
    return pd.DataFrame(rows, columns=["system", "N", "H", "T", "p", "T_inf"])


def summary_row(n, h, res):
    """One row of the confinement summary (paper Eqs. 20–22), cached per ensemble."""
    from chainslit.dynamics.ensembles import confinement_summary

    key = _key(n, h, int(res.info["trajectories"]), int(res.info["seed"]))
    with _LOCK:
        if key in _SUMMARIES:
            return _SUMMARIES[key]
    c = confinement_summary(res, sphere_mean=res.info.get("sphere_mean"))
    row = {"N": int(n), "H": float(h), "H_over_N": float(h) / int(n), "kept": res.kept,
           "sphere_mean": c["sphere_mean"], "Sxy_t0": res.sxy_t0[0],
           "Sxy_long": res.sxy_long[0], "eq20_short": c["short"][0],
           "eq20_short_se": c["short"][1], "eq20_long": c["long"][0],
           "eq20_long_se": c["long"][1], "N1_amplitude": c["N1_amplitude"],
           "N2_amplitude": c["N2_amplitude"]}
    with _LOCK:
        _SUMMARIES[key] = row
    return row


def confinement_systems(path=None):
    """The systems of the confinement summary: shipped chains with N >= 2."""
    return [(n, h) for n, h in systems(path) if n >= 2]


def confinement_frame(size, seed=0, path=None, chains=None):
    """Confinement summary rows of the chain systems (default: every chain table) whose
    ensemble is cached."""
    rows = []
    for n, h in confinement_systems(path) if chains is None else chains:
        res = cached_ensemble(n, h, size, seed)
        if res is not None:
            rows.append(summary_row(n, h, res))
    cols = ["N", "H", "H_over_N", "kept", "sphere_mean", "Sxy_t0", "Sxy_long", "eq20_short",
            "eq20_short_se", "eq20_long", "eq20_long_se", "N1_amplitude", "N2_amplitude"]
    return pd.DataFrame(rows, columns=cols)


# --------------------------------------------------------------------------
# table explorer
# --------------------------------------------------------------------------
QUANTITIES = {
    "U'_x": ("U'_x = U_x  [γ̇d]", lambda x, p, ev: ev.U[:, 0]),
    "U'_y": ("U'_y = U_y − x  [γ̇d]",
             lambda x, p, ev: ev.U[:, 1] - flows.DEFAULT.velocity(x, math.inf)[..., 1]),
    "U'_z": ("U'_z  [γ̇d]", lambda x, p, ev: ev.U[:, 2]),
    "Ω_x": ("Ω_x  [γ̇]", lambda x, p, ev: ev.Omega[:, 0]),
    "Ω_y": ("Ω_y  [γ̇]", lambda x, p, ev: ev.Omega[:, 1]),
    "Ω_z": ("Ω_z  [γ̇]", lambda x, p, ev: ev.Omega[:, 2]),
    "S_xx": ("S_xx / S∞", lambda x, p, ev: ev.S[:, 0, 0] / S_INF),
    "S_xy": ("S_xy / S∞", lambda x, p, ev: ev.S[:, 0, 1] / S_INF),
    "S_xz": ("S_xz / S∞", lambda x, p, ev: ev.S[:, 0, 2] / S_INF),
    "S_yy": ("S_yy / S∞", lambda x, p, ev: ev.S[:, 1, 1] / S_INF),
    "S_yz": ("S_yz / S∞", lambda x, p, ev: ev.S[:, 1, 2] / S_INF),
    "S1": ("S1 / S∞ = (S_yy − S_xx) / S∞",
           lambda x, p, ev: (ev.S[:, 1, 1] - ev.S[:, 0, 0]) / S_INF),
    "S2": ("S2 / S∞ = (S_xx − S_zz) / S∞",
           lambda x, p, ev: (ev.S[:, 0, 0] - ev.S[:, 2, 2]) / S_INF),
    "gap": ("chain gap ε  [d]", lambda x, p, ev: ev.gap),
}
"""Quantity of the (theta, phi) map -> (axis label, function of (x, p, TableEvaluation))."""


def angle_frame(tab, x, quantity, ntheta=61, nphi=121):
    """One quantity over (theta, phi) at centre height x from a table.

    Configurations that overlap a wall (or lie beyond a jammed table's tilt)
    are NaN.  Returns a DataFrame theta_deg, phi_deg, value (long format,
    theta varying slowest).
    """
    if quantity not in QUANTITIES:
        raise ValueError(f"quantity must be one of {sorted(QUANTITIES)}, got {quantity!r}")
    th = np.linspace(0.0, 180.0, ntheta)
    ph = np.linspace(0.0, 360.0, nphi)
    tg, pg = np.meshgrid(np.radians(th), np.radians(ph), indexing="ij")
    p = np.stack([np.sin(tg) * np.cos(pg), np.sin(tg) * np.sin(pg), np.cos(tg)], -1)
    p = p.reshape(-1, 3)
    xs = np.full(len(p), float(x))
    ev = tab.evaluate(xs, p)
    val = np.asarray(QUANTITIES[quantity][1](xs, p, ev), dtype=float)
    val = np.where(ev.status >= 2, np.nan, val)
    return pd.DataFrame({"theta_deg": np.repeat(th, nphi), "phi_deg": np.tile(ph, ntheta),
                         "value": val})


def function_frame(tab, name):
    """A stored function at the table nodes over (x, tilt cosine c) (fundamental domain).

    Returns a DataFrame i_gap, j_tilt (node indices), x (d), c = p_x, eps
    (gap of the lowest sphere, d), value (the stored node value; stresslets
    over S_INF), rows ordered gap-major like ``Table.values``.
    """
    names = stored_functions(tab)
    if name not in names:
        raise ValueError(f"function must be one of {names}, got {name!r}")
    x, c, eps = tab.grid.nodes()
    vals = np.asarray(tab.values[..., names.index(name)], dtype=float)
    if name.startswith("s"):
        vals = vals / S_INF
    cc = np.broadcast_to(c[None, :], x.shape)
    ii, jj = np.indices(x.shape)
    return pd.DataFrame({"i_gap": ii.ravel(), "j_tilt": jj.ravel(), "x": x.ravel(),
                         "c": cc.ravel(), "eps": eps.ravel(), "value": vals.ravel()})


# --------------------------------------------------------------------------
# speed–accuracy chart
# --------------------------------------------------------------------------
def bench_path():
    """Where the speed–accuracy data are read.

    ``$CHAINSLIT_BENCH_CSV`` if set, else bench-out/bench.csv in the working directory (where
    ``make bench`` writes it) if it exists, else the measurements shipped with the package
    (:data:`chainslit.measure.speeddata.DATA_FILE`, the file ``--tolerance`` reads).
    """
    from chainslit.measure.speeddata import DATA_FILE

    env = os.environ.get(BENCH_ENV)
    if env:
        return Path(env)
    here = Path("bench-out") / "bench.csv"
    if here.is_file():
        return here
    return DATA_FILE


def bench_frame(path=None):
    """Rows of ``chainslit bench`` (scene, model, ms_per_call, max_error_vs_reference), from a
    bench.csv or from the speed–accuracy CSV (its model rows).

    Returns
    -------
    DataFrame or None
        None when the file does not exist or holds no rows ("not measured yet").
    """
    path = Path(path) if path is not None else bench_path()
    if not path.is_file():
        return None
    frame = pd.read_csv(path)
    if {"method", "setting", "cost_s", "error", "kind"} <= set(frame.columns):
        # the speed–accuracy CSV: its model rows, one series per model (orders in the label)
        rows = frame[frame["kind"] == "model"]
        frame = pd.DataFrame({
            "scene": rows["scene"], "ms_per_call": 1e3 * rows["cost_s"].astype(float),
            "model": [m if s == "defaults" else f"{m} {s}" for m, s in
                      zip(rows["method"], rows["setting"], strict=False)],
            "max_error_vs_reference": rows["error"].astype(float)})
    need = {"scene", "model", "ms_per_call", "max_error_vs_reference"}
    if not need <= set(frame.columns) or frame.empty:
        return None
    return frame
