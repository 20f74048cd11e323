"""Test configuration and shared fixtures.

Small dense linear algebra dominates the engine; threaded BLAS only competes
for the cores (measured 2.5 s vs 9-16 s for tests/hydro/test_lubrication.py on two
busy cores), so tests run single-threaded BLAS unless the caller says otherwise.
"""
import os

import pytest

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")


@pytest.fixture(autouse=True, scope="session")
def _private_user_tables(tmp_path_factory):
    """Point the user table directory at an empty temporary folder for the whole run.

    Table lookups search ``$CHAINSLIT_TABLES``, the user directory and the shipped
    set; tests must see the shipped set only, and never write into the real home.
    """
    saved = {k: os.environ.get(k) for k in ("XDG_DATA_HOME", "CHAINSLIT_TABLES")}
    os.environ["XDG_DATA_HOME"] = str(tmp_path_factory.mktemp("xdg-data"))
    os.environ.pop("CHAINSLIT_TABLES", None)
    yield
    for key, value in saved.items():
        if value is None:
            os.environ.pop(key, None)
        else:
            os.environ[key] = value


@pytest.fixture
def speed_data(tmp_path, monkeypatch):
    """Installer of synthetic speed-accuracy data for the ``--tolerance`` lookups.

    ``speed_data(rows)`` writes ``rows`` (tuples of the arguments of
    :func:`chainslit.measure.speeddata.row`) as a CSV, makes it the data file the
    lookups read, and returns its path.
    """
    from chainslit.measure import speeddata

    def install(rows):
        path = tmp_path / "speed_accuracy.csv"
        speeddata.write_speed_csv([speeddata.row(*r) for r in rows], path)
        monkeypatch.setattr(speeddata, "DATA_FILE", path)
        return path

    return install
