"""Executors for table builds and checks: this process, a LocalCluster, or a Dask scheduler.

``executor(scheduler, workers)`` is a context manager yielding an object with
``run(func, args_list, progress)`` that yields ``func(*args)`` per task: in order
(serial) or as tasks complete (Dask, two retries per task). A LocalCluster's worker
processes get one BLAS/numba thread each so that they do not oversubscribe the cores.
"""
import logging
import numbers
import os
from contextlib import contextmanager

SCHEDULER_TIMEOUT_S = 5
"""Seconds to wait for a remote scheduler before ``executor`` reports it unreachable."""

class SerialExecutor:
    """Runs tasks in this process, in order (``scheduler="serial"``)."""

    name = "serial"
    workers = 1

    def run(self, func, args_list, progress=None):
        """Yield func(*args) for each args tuple."""
        for args in args_list:
            yield func(*args)
            if progress is not None:
                progress.update(1)


class DaskExecutor:
    """Runs tasks on a dask.distributed client; results yielded as they complete."""

    def __init__(self, client, name):
        self.client = client
        self.name = name
        self.workers = len(client.scheduler_info().get("workers", {})) or 1

    def run(self, func, args_list, progress=None):
        """Submit every task (retries 2) and yield results as they complete."""
        from distributed import as_completed

        futures = [self.client.submit(func, *args, pure=False, retries=2) for args in args_list]
        try:
            for fut in as_completed(futures):
                yield fut.result()
                if progress is not None:
                    progress.update(1)
        finally:
            self.client.cancel([f for f in futures if not f.done()])


_WORKER_ENV = ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def check_workers(workers):
    """``workers`` as None or an int >= 1; ValueError naming ``workers`` otherwise (0 used to
    mean "every CPU" silently)."""
    if workers is None:
        return None
    if not isinstance(workers, numbers.Integral) or isinstance(workers, bool) or workers < 1:
        raise ValueError(f"workers must be an integer >= 1 (or None: one per CPU), got {workers!r}")
    return int(workers)


@contextmanager
def executor(scheduler=None, workers=None, threads_per_worker=1):
    """Context manager yielding an executor.

    Parameters
    ----------
    scheduler : None (a LocalCluster of worker processes), "serial" (this
        process), "threads" (a LocalCluster with processes=False), an address
        ``tcp://host:port`` of a running scheduler, a distributed.Client, or an
        executor this function yielded (reused as it is).
    workers : int, LocalCluster workers (default: the CPU count).
    """
    workers = check_workers(workers)
    if scheduler == "serial":
        yield SerialExecutor()
        return
    if isinstance(scheduler, (SerialExecutor, DaskExecutor)):    # one that is already open
        yield scheduler
        return
    from distributed import Client

    if isinstance(scheduler, Client):
        yield DaskExecutor(scheduler, f"Client({scheduler.scheduler.address})")
        return
    if isinstance(scheduler, str) and scheduler not in ("threads", "local"):
        try:
            client = Client(scheduler, timeout=SCHEDULER_TIMEOUT_S)
        except (OSError, TimeoutError, ValueError, TypeError) as exc:
            raise ValueError(f"scheduler: cannot reach a Dask scheduler at {scheduler!r} "
                             f"({type(exc).__name__}: {' '.join(str(exc).split())})") from None
        try:
            yield DaskExecutor(client, f"scheduler {scheduler}")
        finally:
            client.close()
        return
    if scheduler not in (None, "threads", "local"):
        raise ValueError(f"scheduler must be None, 'serial', 'threads', an address or a Client, "
                         f"got {scheduler!r}")
    processes = scheduler != "threads"
    with local_client(workers, threads_per_worker, processes) as client:
        yield DaskExecutor(client, f"LocalCluster({len(client.scheduler_info()['workers'])} "
                                   f"{'processes' if processes else 'threads'})")


@contextmanager
def local_client(workers=None, threads_per_worker=1, processes=True):
    """A distributed.Client on a fresh LocalCluster (closed on exit).

    Worker processes start with NUMBA_NUM_THREADS, OMP_NUM_THREADS,
    OPENBLAS_NUM_THREADS and MKL_NUM_THREADS set to ``threads_per_worker``
    so that workers do not oversubscribe the cores (docs/tables.md).
    """
    from distributed import Client, LocalCluster

    workers = check_workers(workers) or os.cpu_count() or 1
    saved = {k: os.environ.get(k) for k in _WORKER_ENV}
    os.environ.update({k: str(threads_per_worker) for k in _WORKER_ENV})
    try:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=threads_per_worker,
                               processes=processes, dashboard_address=None,
                               silence_logs=logging.ERROR)
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    client = Client(cluster)
    try:
        yield client
    finally:
        client.close()
        cluster.close()
