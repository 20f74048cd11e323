"""Test configuration.

Small dense linear algebra dominates the engine; threaded BLAS only competes
for the cores (measured 2.5 s vs 9-16 s for tests/test_lubrication.py on two
busy cores), so tests run single-threaded BLAS unless the caller says otherwise.
"""
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")


def install_speed_data(rows, tmp_path, monkeypatch):
    """Write synthetic speed-accuracy ``rows`` (tuples of engine.accuracy._row's arguments) as a
    CSV and install it as the data file the ``--tolerance`` lookups read; returns its path."""
    from engine import accuracy

    path = tmp_path / "speed_accuracy.csv"
    accuracy.write_csv([accuracy._row(*r) for r in rows], path)
    monkeypatch.setattr(accuracy, "DATA_FILE", path)
    return path
