"""Start-up ensembles of the served dashboard in niced worker processes.

A 10⁴ ensemble keeps the cores busy for seconds.  In a thread of the server process it
competes on equal terms with the event loop and with the browsers' rendering on the same
machine; in a worker process at nice 10 the operating system gives the interactive work the
cores first.  The workers (spawn, one per core, started when the server starts) import the
engine once; progress and the cancel signal go through a ``multiprocessing`` manager, and the
result (a ``Startup``, a few hundred kB) comes back pickled.  Outside a server
(:func:`chainslit.app.data.ensemble` called directly) ensembles run in the calling process.
"""
import concurrent.futures
import contextlib
import multiprocessing
import multiprocessing.managers
import os
import threading

_STATE = {}
_LOCK = threading.Lock()

WORKERS = os.cpu_count() or 2
"""Ensembles that run at once."""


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


def _run(path, size, t_max, seed, n_times, shared, cancel):
    from chainslit.dynamics.ensembles import startup
    from chainslit.tables.table import Table

    def report(done, total):
        shared["done"], shared["total"] = done, total

    return startup(Table(path), size, t_max, seed, n_times=n_times, progress=report,
                   cancel=cancel)


def start():
    """Start the worker processes and their manager (once per process); returns the pool."""
    with _LOCK:
        if "pool" not in _STATE:
            ctx = multiprocessing.get_context("spawn")
            manager = multiprocessing.managers.SyncManager(ctx=ctx)
            manager.start(initializer=orphan_guard)
            _STATE["manager"] = manager
            _STATE["pool"] = concurrent.futures.ProcessPoolExecutor(
                max_workers=WORKERS, mp_context=ctx, initializer=_init)
        return _STATE["pool"]


def active():
    """Whether the worker processes are in use (the server started them)."""
    return "pool" in _STATE


def warm(path):
    """Run a tiny ensemble on every worker, so that the first real one does not wait for the
    workers to load the compiled kernels (returns the futures)."""
    pool = start()
    manager = _STATE["manager"]
    return [pool.submit(_run, str(path), 4, 5.0, 0, 6, manager.dict(), manager.Event())
            for _ in range(WORKERS)]


def run(path, size, t_max, seed, n_times, progress=None, cancel=None):
    """One ensemble on a worker; blocks the calling thread (call it from a thread).

    ``progress(done, total)`` is called about every 0.1 s; ``cancel`` (a threading.Event) is
    forwarded to the worker, which then raises ``Cancelled`` here.
    """
    pool = start()
    manager = _STATE["manager"]
    shared, stop = manager.dict(done=0, total=size), manager.Event()
    fut = pool.submit(_run, str(path), size, t_max, seed, n_times, shared, stop)
    while True:
        try:
            return fut.result(timeout=0.1)
        except concurrent.futures.TimeoutError:
            pass
        if cancel is not None and cancel.is_set() and not stop.is_set():
            stop.set()
        if progress is not None:
            progress(shared["done"], shared["total"])


def stop():
    """Shut the workers down (the server stops)."""
    with _LOCK:
        pool, manager = _STATE.pop("pool", None), _STATE.pop("manager", None)
    if pool is not None:
        pool.shutdown(wait=False, cancel_futures=True)
    if manager is not None:
        manager.shutdown()
