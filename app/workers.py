"""The served dashboard's heavy work in niced worker processes.

A 10⁴ ensemble, a Brownian run, a multipole call or a build's timing keeps a core busy for
from a tenth of a second to minutes.  In the server process it competes with the event loop
(and, where the work holds the GIL, stops it); in a worker process at nice 10 the operating
system gives the interactive work the cores first.  Two pools of spawned workers, started
when the server starts, import the engine once:

* ``long``: one worker per core, for ensembles and Brownian runs (seconds to minutes);
* ``quick``: one worker, for the calculator's calls and build timings (well under a second
  once warm), so that they never queue behind a long run.

A job names a function by ``"module:name"``; it is called in the worker with the given
arguments and, where it takes them, ``progress`` (a callable(done, total) writing to a
``multiprocessing`` manager dict) and ``cancel`` (a manager Event).  The result comes back
pickled.  Outside a server (the views' functions called directly) everything runs in the
calling process.
"""
import concurrent.futures
import contextlib
import importlib
import multiprocessing
import multiprocessing.managers
import os
import threading

_STATE = {}
_LOCK = threading.Lock()

WORKERS = os.cpu_count() or 2
"""Long jobs (ensembles, Brownian runs) that run at once."""
POOLS = {"long": WORKERS, "quick": 1}
"""Worker processes per pool."""
POLL = 0.1
"""Seconds between progress reports (and cancel checks) while a job runs."""


def orphan_guard():
    """In a child process: exit as soon as the parent (the server) is gone, so that a killed
    server leaves no workers behind."""
    import time

    parent = os.getppid()

    def watch():
        while os.getppid() == parent:
            time.sleep(1.0)
        os._exit(0)

    threading.Thread(target=watch, daemon=True).start()


def _init():
    orphan_guard()
    with contextlib.suppress(OSError):
        os.nice(10)
    import chainslit.dynamics.ensembles  # noqa: F401  (import the engine once per worker)


def _job(target, args, kwargs, shared, cancel):
    """Body of every job (module level, so that spawn can import it)."""
    module, name = target.split(":")
    fn = getattr(importlib.import_module(module), name)
    if shared is not None:
        def report(done, total):
            shared["progress"] = (done, total)    # one item: read whole, never half-updated

        kwargs = {**kwargs, "progress": report, "cancel": cancel}
    return fn(*args, **kwargs)


def start():
    """Start the worker pools and their manager (once per process); returns the pools."""
    with _LOCK:
        if "pools" not in _STATE:
            ctx = multiprocessing.get_context("spawn")
            manager = multiprocessing.managers.SyncManager(ctx=ctx)
            manager.start(initializer=orphan_guard)
            _STATE["manager"] = manager
            _STATE["pools"] = {
                name: concurrent.futures.ProcessPoolExecutor(
                    max_workers=size, mp_context=ctx, initializer=_init)
                for name, size in POOLS.items()}
        return _STATE["pools"]


def active():
    """Whether the worker processes are in use (the server started them)."""
    return "pools" in _STATE


def call(target, *args, pool="long", progress=None, cancel=None, **kwargs):
    """Run ``target(*args, **kwargs)`` on a worker of ``pool``; blocks the calling thread
    (call it from a thread, e.g. ``loop.run_in_executor``).

    With ``progress`` or ``cancel`` given, the target is also passed ``progress=`` and
    ``cancel=``: ``progress(done, total)`` is called here every :data:`POLL` s with the
    worker's last report, and ``cancel`` (a threading.Event) is forwarded to the worker,
    whose exception (e.g. ``Cancelled``) is raised here.
    """
    if pool not in POOLS:
        raise ValueError(f"pool must be one of {sorted(POOLS)}, got {pool!r}")
    pools = start()
    watched = progress is not None or cancel is not None
    shared = stop = None
    if watched:
        manager = _STATE["manager"]
        shared, stop = manager.dict(progress=(0, 1)), manager.Event()
    fut = pools[pool].submit(_job, target, args, kwargs, shared, stop)
    while True:
        try:
            result = fut.result(timeout=POLL)
        except concurrent.futures.TimeoutError:
            pass
        else:
            if progress is not None:      # the worker's last report
                progress(*shared["progress"])
            return result
        if cancel is not None and cancel.is_set() and not stop.is_set():
            stop.set()
        if progress is not None:
            progress(*shared["progress"])


def run(path, size, t_max, seed, n_times, progress=None, cancel=None, flow=None):
    """One start-up ensemble (``chainslit.dynamics.ensembles.startup``) of the table at
    ``path`` in ``flow`` (a chainslit.flows flow, default the paper's shear) on a long
    worker; blocks the calling thread."""
    return call("chainslit.app.workers:ensemble", str(path), size, t_max, seed, n_times,
                flow, progress=progress or (lambda done, total: None), cancel=cancel)


def ensemble(path, size, t_max, seed, n_times, flow=None, progress=None, cancel=None):
    """The job of :func:`run` (in the worker)."""
    from chainslit.dynamics.ensembles import startup
    from chainslit.tables.table import Table

    res = startup(Table(path), size, t_max, seed, n_times=n_times, progress=progress,
                  cancel=cancel, flow=flow)
    res.info["sphere_mean"] = sphere_mean(res.info["h"])    # for the confinement summary
    return res


def sphere_mean(h):
    """<S_sphere^H>/S_INF of slit-fts at H (the confinement summary's normalisation, paper
    Eqs. 20–22), computed beside each ensemble so that the server never does."""
    import math

    from chainslit.chain.sphere_results import mean_stresslet

    return 1.0 if math.isinf(h) else mean_stresslet(h, "slit-fts")


def brownian(path, pe, size, t_max, seed, flow=None, progress=None, cancel=None):
    """A Brownian run (``chainslit.brownian``) of the chain whose coefficient table is at
    ``path`` (its mobility table looked up for the same (N, H)) in ``flow`` (a
    chainslit.flows flow, default the paper's shear); a long job."""
    import chainslit
    from chainslit.tables.table import Table

    return chainslit.brownian(Table(path), pe, size, t_max, seed=seed, progress=progress,
                              cancel=cancel, flow=flow)


def chain_response(n, h, x, p, model, options, flow=None):
    """One direct-engine call (``chainslit.chain_response``) and its seconds, as plain
    arrays (U, Omega, S, seconds); a quick job."""
    import time

    import numpy as np

    import chainslit

    start_time = time.perf_counter()
    res = chainslit.chain_response(n, h, x, p, model=model, flow=flow, **options)
    seconds = time.perf_counter() - start_time
    return np.asarray(res.U), np.asarray(res.Omega), np.asarray(res.S), seconds


def warm(path):
    """Run a tiny ensemble on every long worker and a slit-fts call on the quick one, so
    that the first real job does not wait for a worker to load the compiled kernels
    (returns the futures)."""
    pools = start()
    manager = _STATE["manager"]
    futs = [pools["long"].submit(_job, "chainslit.app.workers:ensemble",
                                 (str(path), 4, 5.0, 0, 6), {}, manager.dict(),
                                 manager.Event())
            for _ in range(POOLS["long"])]
    futs.append(pools["quick"].submit(_job, "chainslit.app.workers:warm_calls", (), {},
                                      None, None))
    return futs


def warm_calls():
    """The job that loads the quick worker's kernels: one call of each slit model."""
    import chainslit

    for model, options in (("slit-fts", {}), ("slit-multipole", {"L": 2})):
        chainslit.chain_response(2, 4.0, 2.0, (0.6, 0.8, 0.0), model=model, **options)
    return True


def stop():
    """Shut the workers down (the server stops)."""
    with _LOCK:
        pools, manager = _STATE.pop("pools", None), _STATE.pop("manager", None)
    for pool in (pools or {}).values():
        pool.shutdown(wait=False, cancel_futures=True)
    if manager is not None:
        manager.shutdown()
