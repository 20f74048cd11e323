"""RunOptions and the wave loop shared by startup and brownian (chainslit.dynamics.runs)."""
import threading

import numba
import pytest

from chainslit.dynamics import ensembles
from chainslit.dynamics.runs import Cancelled, RunOptions, batch_range, run_waves


def test_cancelled_is_the_one_exception():
    assert ensembles.Cancelled is Cancelled


def test_defaults_and_resolved_threads():
    run = RunOptions.from_kwargs()
    assert run.threads == numba.config.NUMBA_NUM_THREADS
    assert run.progress is None and run.cancel is None and run.client is None
    assert run.chunks is None and not run.cancelled()
    assert RunOptions.from_kwargs(threads=1, chunks=3).chunks == 3


@pytest.mark.parametrize("kwargs, match", [
    ({"threads": 0}, "threads must be an integer >= 1"),
    ({"threads": 1.5}, "threads must be an integer >= 1"),
    ({"threads": 10**6}, "threads must be <="),
    ({"progress": "yes"}, "progress must be True, False, None or a callable"),
    ({"cancel": 1}, "cancel must be None, a threading.Event or a callable"),
    ({"client": object()}, "client must be a dask.distributed Client"),
    ({"chunks": 0}, "chunks must be an integer >= 1"),
    ({"chunks": True}, "chunks must be an integer >= 1"),
])
def test_bad_options_are_named(kwargs, match):
    with pytest.raises(ValueError, match=match):
        RunOptions.from_kwargs(**kwargs)


def test_cancel_event_or_callable():
    stop = threading.Event()
    run = RunOptions.from_kwargs(threads=1, cancel=stop)
    assert not run.cancelled()
    stop.set()
    assert run.cancelled()
    assert RunOptions.from_kwargs(threads=1, cancel=lambda: True).cancelled()


def test_waves_report_after_and_cancel_before():
    seen, steps = [], []
    run = RunOptions.from_kwargs(threads=1, progress=lambda done, total: seen.append((done, total)))
    with run.reporter(10, "test") as report:
        run_waves(run, 10, 4, lambda lo, hi: steps.append((lo, hi)), report, "test")
    assert steps == [(0, 4), (4, 8), (8, 10)] and seen == [(4, 10), (8, 10), (10, 10)]
    stop = threading.Event()
    run = RunOptions.from_kwargs(threads=1, cancel=stop)
    steps.clear()

    def step(lo, hi):
        steps.append((lo, hi))
        stop.set()

    with pytest.raises(Cancelled, match="test cancelled after 4 of 10 trajectories"):
        run_waves(run, 10, 4, step, lambda done: None, "test")
    assert steps == [(0, 4)]


def test_batch_range_covers_whole_batches():
    assert list(batch_range(0, 512, 256)) == [0, 1]
    assert list(batch_range(512, 600, 256)) == [2]
    assert list(batch_range(0, 1, 256)) == [0]
