"""The command line's one error contract (docs/contract.md, section 9): every failure is one
line ``chainslit: error: ...`` on stderr with exit code 2 (130 for an interrupt or a cancelled
run), never a traceback unless ``--debug``."""
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from chainslit.cli import main as cli
from chainslit.dynamics.runs import Cancelled
from chainslit.tables import store as tablestore

ROOT = Path(__file__).resolve().parents[2]
TAB = ["tabulate", "--n", "2", "--h", "3", "--resolution", "gap=12,tilt=8,tile=4", "--scheduler",
       "serial", "--check-samples", "0", "--no-progress", "--option", "lubrication=false"]


def one_line(err):
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("chainslit: error: "), err[-2000:]
    assert "Traceback" not in err
    return lines[0]


@pytest.fixture
def env(monkeypatch, tmp_path):
    """Table directories of this test only."""
    monkeypatch.setenv("CHAINSLIT_TABLES", str(tmp_path / "tables"))
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "xdg"))
    return tmp_path


def raising(exc):
    def run(args):
        raise exc
    return run


@pytest.mark.parametrize("exc, code, text", [
    (ValueError("h must be > 1"), 2, "h must be > 1"),
    (tablestore.TableError("table /x is not a table"), 2, "/x is not a table"),
    (tablestore.CorruptTableError("table /x is damaged: a chunk"), 2, "damaged"),
    (PermissionError(13, "Permission denied", "/ro/t"), 2, "Permission denied: /ro/t"),
    (FileNotFoundError(2, "No such file or directory", "/nope"), 2, "No such file or directory"),
    (NotADirectoryError(20, "Not a directory", "/afile/t"), 2, "Not a directory: /afile/t"),
    (IsADirectoryError(21, "Is a directory", "/d"), 2, "Is a directory: /d"),
    (FileNotFoundError("store: no table store at /x"), 2, "store: no table store at /x"),
    (OSError(28, "No space left on device"), 2, "No space left on device"),
    (ZeroDivisionError("complex division by zero"), 2, "internal error (ZeroDivisionError"),
    (MemoryError(), 2, "internal error (MemoryError"),
    (KeyboardInterrupt(), 130, "interrupted"),
    (Cancelled("startup cancelled after 64 of 128 trajectories"), 130, "cancelled"),
])
def test_every_failure_is_one_line(exc, code, text, monkeypatch, capsys):
    monkeypatch.setitem(cli.SUBCOMMANDS, "models", (cli.add_models_arguments, raising(exc)))
    assert cli.main(["models"]) == code
    line = one_line(capsys.readouterr().err)
    assert text in line, line


@pytest.mark.parametrize("where", ["before", "after"])
def test_debug_reraises(where, monkeypatch):
    monkeypatch.setitem(cli.SUBCOMMANDS, "models",
                        (cli.add_models_arguments, raising(PermissionError(13, "denied", "/x"))))
    argv = ["--debug", "models"] if where == "before" else ["models", "--debug"]
    with pytest.raises(PermissionError):
        cli.main(argv)
    monkeypatch.setitem(cli.SUBCOMMANDS, "models",
                        (cli.add_models_arguments, raising(KeyboardInterrupt())))
    with pytest.raises(KeyboardInterrupt):
        cli.main(argv)


def test_usage_errors_are_one_line(capsys):
    assert cli.main(["response", "--n", "x"]) == 2
    assert "see 'chainslit response --help'" in one_line(capsys.readouterr().err)


def test_serve_on_a_port_in_use_is_one_line(capsys):
    """A port another server holds is refused by name before any worker process starts."""
    import socket

    pytest.importorskip("panel")
    with socket.socket() as held:
        held.bind(("127.0.0.1", 0))
        held.listen()
        port = held.getsockname()[1]
        assert cli.main(["serve", "--port", str(port), "--address", "127.0.0.1"]) == 2
    err = one_line(capsys.readouterr().err)
    assert f"--port {port}: cannot listen on 127.0.0.1:{port}" in err


# real file-system faults -------------------------------------------------------------------
def test_out_under_a_file(env, capsys):
    afile = env / "afile"
    afile.write_text("x")
    assert cli.main([*TAB, "--out", str(afile / "t")]) == 2
    assert str(afile) in one_line(capsys.readouterr().err)


@pytest.mark.parametrize("var", ["CHAINSLIT_TABLES", "XDG_DATA_HOME"])
def test_table_directory_is_a_file(var, env, monkeypatch, capsys):
    afile = env / "afile"
    afile.write_text("x")
    monkeypatch.setenv(var, str(afile))
    if var == "XDG_DATA_HOME":
        monkeypatch.delenv("CHAINSLIT_TABLES")
    assert cli.main(TAB) == 2
    line = one_line(capsys.readouterr().err)
    assert str(afile) in line
    if var == "CHAINSLIT_TABLES":      # the lookup refuses it too, instead of ignoring it
        assert "CHAINSLIT_TABLES" in line
        assert cli.main(["table", "list"]) == 2
        assert "is not a directory" in one_line(capsys.readouterr().err)


def _as_unprivileged():
    """Command prefix that runs a child without root's power over permission bits, or None."""
    if os.geteuid() != 0:
        return []
    setpriv = shutil.which("setpriv")
    return [setpriv, "--reuid=65534", "--regid=65534", "--clear-groups"] if setpriv else None


@pytest.fixture
def shared_tmp():
    """A temporary directory the unprivileged child can reach (pytest's tmp_path is 0700)."""
    path = Path(tempfile.mkdtemp(prefix="chainslit-ro-"))
    path.chmod(0o777)
    yield path
    shutil.rmtree(path, ignore_errors=True)


@pytest.mark.parametrize("how", ["out", "CHAINSLIT_TABLES", "XDG_DATA_HOME"])
def test_read_only_directories(how, shared_tmp):
    prefix = _as_unprivileged()
    if prefix is None:
        pytest.skip("running as root without setpriv: permission bits do not apply")
    tmp_path = shared_tmp
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    env = dict(os.environ, HOME=str(tmp_path), XDG_DATA_HOME=str(tmp_path / "xdg"),
               NUMBA_CACHE_DIR=str(tmp_path / "numba"))   # the checkout is not theirs to write
    env.pop("CHAINSLIT_TABLES", None)
    argv = list(TAB)
    if how == "out":
        argv += ["--out", str(ro / "t")]
    else:
        env[how] = str(ro)
    r = subprocess.run([*prefix, sys.executable, "-m", "chainslit", *argv], env=env, cwd=ROOT,
                       capture_output=True, text=True, timeout=300)
    if prefix and "setpriv" in r.stderr:
        pytest.skip(f"setpriv unusable here: {r.stderr.strip()[:200]}")
    assert r.returncode == 2, r.stderr[-2000:]
    line = one_line(r.stderr)
    assert "Permission denied" in line and str(ro) in line


# a broken store found through a directory ---------------------------------------------------
def _copy_shipped(directory):
    src = tablestore.shipped_dir() / "slit-fts_N2_H3_s1.zarr"
    dst = directory / src.name
    shutil.copytree(src, dst)
    return dst


def test_incomplete_store_is_named_not_listed_as_nearest(tmp_path, capsys):
    store = _copy_shipped(tmp_path)
    meta = json.loads((store / "zarr.json").read_text())
    meta["attributes"]["status"] = "building"
    meta["consolidated_metadata"] = None
    (store / "zarr.json").write_text(json.dumps(meta))
    assert cli.main(["table", "info", "--n", "2", "--h", "3", "--path", str(tmp_path)]) == 2
    line = one_line(capsys.readouterr().err)
    assert str(store) in line and "incomplete" in line and "chainslit tabulate" in line
    assert "nearest available" not in line


def test_corrupt_store_is_named(tmp_path, capsys):
    store = _copy_shipped(tmp_path)
    (store / "zarr.json").write_text("{garbage")
    assert cli.main(["table", "info", "--n", "2", "--h", "3", "--path", str(tmp_path)]) == 2
    line = one_line(capsys.readouterr().err)
    assert str(store) in line and "damaged" in line and "nearest available" not in line


# arguments refused before any work ------------------------------------------------------------
@pytest.mark.parametrize("workers", ["0", "-1"])
def test_tabulate_refuses_workers_below_one(workers, env, capsys, monkeypatch):
    from chainslit.tables import build

    monkeypatch.setattr(build, "build_table", raising(AssertionError("built anyway")))
    assert cli.main(["tabulate", "--n", "2", "--h", "3", "--workers", workers]) == 2
    assert "--workers must be >= 1" in one_line(capsys.readouterr().err)


@pytest.mark.parametrize("extra", [["--model", "free"], ["--option", "lubrication=false"],
                                   ["--L", "6"]])
def test_converged_with_a_model_is_refused_up_front(extra, env, capsys, monkeypatch):
    from chainslit.tables import build

    monkeypatch.setattr(build, "build_table", raising(AssertionError("built anyway")))
    assert cli.main(["tabulate", "--n", "2", "--h", "3", "--converged", *extra]) == 2
    assert "--converged corrects the default slit-fts table" in one_line(capsys.readouterr().err)


def test_response_with_huge_h_is_one_line(capsys):
    argv = ["response", "--n", "2", "--h", "1e20", "--x", "3", "--theta", "90", "--phi", "0"]
    assert cli.main(argv) == 2
    assert "h must be <= 1e+08" in one_line(capsys.readouterr().err)
