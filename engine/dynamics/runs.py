"""Run options shared by the ensemble drivers, and the wave loop they both run.

:func:`chainslit.dynamics.ensembles.startup` and :func:`chainslit.dynamics.brownian_runs.brownian`
take the same keyword arguments for how a run is carried out (never for what it computes):
``threads`` (numba threads), ``progress`` (a bar or a callback), ``cancel`` (an Event or a
callable) and, for startup, ``client`` / ``chunks`` (Dask).  :class:`RunOptions` validates them
once, with a ValueError naming the argument.  Both drivers cut their trajectories into waves of
whole batches; :func:`run_waves` checks ``cancel`` before each wave (raising :class:`Cancelled`)
and reports progress after it.  A wave only decides when the driver looks up: each batch is
computed and summed the same way whatever the waves, so the results do not depend on them.
"""
import contextlib
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from tqdm import tqdm


class Cancelled(Exception):
    """Raised by startup and brownian when their ``cancel`` signal is set (nothing is returned)."""


def check_threads(threads):
    """threads (None: every core numba may use) as an int in 1..NUMBA_NUM_THREADS; ValueError
    naming ``threads`` otherwise."""
    import numba

    limit = int(numba.config.NUMBA_NUM_THREADS)
    if threads is None:
        return limit
    if not isinstance(threads, (int, np.integer)) or isinstance(threads, bool) or threads < 1:
        raise ValueError(f"threads must be an integer >= 1, got {threads!r}")
    if threads > limit:
        raise ValueError(f"threads must be <= {limit} (NUMBA_NUM_THREADS), got {threads}")
    return int(threads)


@contextlib.contextmanager
def numba_threads(threads):
    """Run the block with ``threads`` numba threads (the previous number restored after)."""
    import numba

    saved = numba.get_num_threads()
    numba.set_num_threads(threads)
    try:
        yield
    finally:
        numba.set_num_threads(saved)


@dataclass(frozen=True)
class RunOptions:
    """How a run is carried out (validated by :meth:`from_kwargs`).

    threads : numba threads on this machine (resolved: an int in 1..NUMBA_NUM_THREADS).
    progress : True for a progress bar, a callable(done, total) called after every wave (done
        and total in trajectories), or False / None for neither.
    cancel : None, a threading.Event (anything with ``is_set()``) or a callable returning
        True to stop; checked before every wave.
    client, chunks : a dask.distributed Client (anything with ``submit`` and ``gather``) and
        the number of tasks to spread the batches over (None: the driver's default).
    """

    threads: int
    progress: bool | Callable | None = None
    cancel: object = None
    client: object = None
    chunks: int | None = None

    @classmethod
    def from_kwargs(cls, threads=None, progress=None, cancel=None, client=None, chunks=None):
        """The validated options; ValueError naming ``threads``, ``progress``, ``cancel``,
        ``client`` or ``chunks`` for a value of the wrong kind."""
        threads = check_threads(threads)
        if not (progress is None or isinstance(progress, (bool, np.bool_)) or callable(progress)):
            raise ValueError(f"progress must be True, False, None or a callable(done, total), "
                             f"got {progress!r}")
        if not (cancel is None or callable(getattr(cancel, "is_set", None)) or callable(cancel)):
            raise ValueError(f"cancel must be None, a threading.Event or a callable returning "
                             f"True to stop, got {cancel!r}")
        if client is not None and not (callable(getattr(client, "submit", None))
                                       and callable(getattr(client, "gather", None))):
            raise ValueError(f"client must be a dask.distributed Client (with submit and "
                             f"gather), got {type(client).__name__}")
        if chunks is not None and (not isinstance(chunks, (int, np.integer))
                                   or isinstance(chunks, (bool, np.bool_)) or chunks < 1):
            raise ValueError(f"chunks must be an integer >= 1, got {chunks!r}")
        return cls(threads=threads, progress=progress, cancel=cancel, client=client,
                   chunks=None if chunks is None else int(chunks))

    def cancelled(self):
        """Whether the cancel signal is set (False without one)."""
        if self.cancel is None:
            return False
        is_set = getattr(self.cancel, "is_set", None)
        return bool(is_set() if callable(is_set) else self.cancel())

    @contextlib.contextmanager
    def reporter(self, total, desc):
        """A ``report(done)`` for the block: advances the bar (``progress=True``, labelled
        ``desc``) and calls ``progress(done, total)`` (a callable); the bar is closed after."""
        bar = tqdm(total=int(total), desc=desc, unit="traj", disable=self.progress is not True,
                   leave=False)
        shown = 0

        def report(done):
            nonlocal shown
            bar.update(done - shown)
            shown = done
            if callable(self.progress):
                self.progress(done, int(total))

        try:
            yield report
        finally:
            bar.close()


def run_waves(options, total, wave, step, report, what, first=None):
    """Trajectories [0, total) in waves of ``wave`` (the first of ``first`` when given, so that
    progress moves early): before each wave raise :class:`Cancelled` (naming ``what`` and how
    many were done) when ``options`` is cancelled, then ``step(lo, hi)`` for the wave's
    trajectories [lo, hi) and ``report(hi)``."""
    total, lo = int(total), 0
    size = int(wave) if first is None else int(first)
    while lo < total:
        if options.cancelled():
            raise Cancelled(f"{what} cancelled after {lo} of {total} trajectories")
        hi = min(lo + size, total)
        step(lo, hi)
        report(hi)
        lo, size = hi, int(wave)


def batch_range(lo, hi, batch):
    """Indices of the batches of ``batch`` trajectories that hold trajectories [lo, hi)."""
    return range(lo // batch, -(-hi // batch))
