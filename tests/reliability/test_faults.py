"""Fault injection on table stores: damaged chunks and metadata, edited attributes, killed and
concurrent builds, and ``chainslit table verify`` (docs/tables.md, "Integrity")."""
import json
import os
import random
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from chainslit.cli import main as cli
from chainslit.tables import build as tablebuild
from chainslit.tables import store as tablestore
from chainslit.tables.table import Table, find_table

NOLUB = {"lubrication": False}
TINY = "gap=12,tilt=8,tile=4"
CHILD = Path(__file__).with_name("_build_child.py")


def build(out, resolution=TINY, **kw):
    return tablebuild.build_table(2, 3.0, options=dict(NOLUB), resolution=resolution, out=out,
                                  scheduler="serial", check_samples=0, progress=False, **kw)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """A complete tiny table (n = 2, h = 3, 6 tiles), never modified: copy it before harm."""
    return build(tmp_path_factory.mktemp("reference"))["path"]


@pytest.fixture
def copy(reference, tmp_path):
    """A fresh copy of the reference store in its own directory (no manifest)."""
    path = tmp_path / "tables" / reference.name
    shutil.copytree(reference, path)
    return path


def chunk(path, tile=(0, 0)):
    return path / "values" / "c" / str(tile[0]) / str(tile[1]) / "0"


def flip(f, at=None):
    data = bytearray(f.read_bytes())
    data[len(data) // 2 if at is None else at] ^= 0x10
    f.write_bytes(bytes(data))


def assert_clear(exc, path):
    """The one clear error: a ValueError subclass naming the store, what, and the fix."""
    assert isinstance(exc, tablestore.CorruptTableError) and isinstance(exc, ValueError)
    msg = str(exc)
    assert str(path) in msg and "damaged" in msg
    assert "chainslit tabulate" in msg and f"rm -r {path}" in msg
    assert "\n" not in msg


def test_new_arrays_carry_crc32c(reference):
    for name in ("values", "s", "chi", "c", "x", "eps", "gap", "tilt", "function"):
        meta = json.loads((reference / name / "zarr.json").read_text())
        codecs = [c["name"] for c in meta["codecs"]]
        assert codecs[-1] == "crc32c" and "zstd" in codecs, (name, codecs)


@pytest.mark.parametrize("harm", ["flip", "truncate"])
def test_damaged_chunk_gives_one_clear_error(copy, harm, tmp_path, capsys):
    f = chunk(copy, (1, 1))
    if harm == "flip":
        flip(f)
    else:
        f.write_bytes(f.read_bytes()[:len(f.read_bytes()) // 2])
    with pytest.raises(tablestore.CorruptTableError) as info:
        Table(copy)
    assert_clear(info.value, copy)
    assert "checksum" in str(info.value)
    # the CLI shows it as one line (no traceback), exit status 2
    capsys.readouterr()
    assert cli.main(["table", "export", str(copy), "--out", str(tmp_path / "v.csv")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("chainslit: error: table ") and "\n" not in err
    assert "Traceback" not in err and str(copy) in err
    assert cli.main(["table", "verify", "--path", str(copy.parent)]) == 2


def test_tabulate_rebuilds_damaged_tiles_bit_identically(copy, reference, capsys):
    flip(chunk(copy, (0, 1)))
    flip(chunk(copy, (2, 0)), at=3)
    rc = cli.main(["tabulate", "--n", "2", "--h", "3", "--option", "lubrication=false",
                   "--resolution", TINY, "--scheduler", "serial", "--out", str(copy.parent),
                   "--check-samples", "0", "--no-progress"])
    out = capsys.readouterr().out
    assert rc == 0
    assert "nothing to do" not in out and "damaged   2 tiles" in out
    assert "2 computed of 6" in out
    assert Table(copy).values.tobytes() == Table(reference).values.tobytes()
    assert tablestore.verify_store(copy) is None


def test_garbled_root_metadata_is_a_damaged_store(copy, capsys):
    (copy / "zarr.json").write_text('{"zarr_format": 3, "node_type": "gr')
    with pytest.raises(tablestore.CorruptTableError) as info:
        find_table(2, 3.0, path=copy.parent, **NOLUB)
    msg = str(info.value)
    assert str(copy) in msg and "invalid JSON" in msg and f"rm -r {copy}" in msg
    with pytest.raises(tablestore.CorruptTableError):
        Table(copy)
    capsys.readouterr()
    assert cli.main(["table", "list", "--path", str(copy.parent)]) == 0
    assert f"damaged: table {copy}" in capsys.readouterr().out
    assert cli.main(["table", "verify", "--path", str(copy.parent)]) == 2
    line = capsys.readouterr().out.splitlines()[0]
    assert line.startswith(f"damaged  {copy}:") and "JSON" in line


def _smallest_shipped():
    shipped = tablestore.shipped_dir()
    listed = {e["name"] for e in tablestore.read_manifest(shipped)["tables"] if "sha256" in e}
    return min((p for p in shipped.glob("*.zarr") if p.name in listed),
               key=tablestore.store_bytes)


def test_edited_attribute_of_a_manifest_store_is_detected(tmp_path, capsys):
    src = _smallest_shipped()
    path = tmp_path / src.name
    shutil.copytree(src, path)
    shutil.copy(src.parent / tablestore.MANIFEST_NAME, tmp_path / tablestore.MANIFEST_NAME)
    Table(path)                                    # intact: matches the manifest
    assert cli.main(["table", "verify", "--path", str(tmp_path)]) == 0
    capsys.readouterr()
    text = (path / "zarr.json").read_text()
    meta = json.loads(text)
    eps = meta["attributes"]["grid"]["eps_min"]
    meta["attributes"]["grid"]["eps_min"] = eps * 2
    cons = meta.get("consolidated_metadata")
    assert cons is not None
    (path / "zarr.json").write_text(json.dumps(meta, indent=2))
    with pytest.raises(tablestore.CorruptTableError) as info:
        Table(path)
    assert "sha256" in str(info.value) and str(path) in str(info.value)
    assert cli.main(["table", "verify", "--path", str(tmp_path)]) == 2
    assert "differs from" in capsys.readouterr().out


def test_verify_exit_codes(reference, tmp_path, capsys):
    assert cli.main(["table", "verify", "--path", str(reference.parent)]) == 0
    out = capsys.readouterr().out
    assert f"ok       {reference}" in out and "0 damaged" in out
    empty = tmp_path / "empty"
    empty.mkdir()
    assert cli.main(["table", "verify", "--path", str(empty)]) == 0


def test_verify_cost_is_cached_per_process(reference):
    tablestore.verify_digest(reference)           # no manifest entry beside a copy: passes
    path = _smallest_shipped()
    tablestore._DIGESTS.clear()
    start = time.perf_counter()
    tablestore.verify_digest(path)
    first = time.perf_counter() - start
    start = time.perf_counter()
    tablestore.verify_digest(path)
    assert time.perf_counter() - start < max(first, 1e-3)


# --------------------------------------------------------------------------
# interrupted and concurrent builds
# --------------------------------------------------------------------------
def test_legacy_store_without_identity_is_recreated(tmp_path, reference):
    """What an engine without the atomic create left when killed at once: a group, no kind."""
    import zarr

    path = tmp_path / reference.name
    zarr.open_group(str(path), mode="w-")
    with pytest.raises(tablestore.CorruptTableError) as info:
        Table(path)
    assert "no 'kind'" in str(info.value) and f"rm -r {path}" in str(info.value)
    rep = build(tmp_path)
    assert rep["path"] == path and len(rep["computed"]) == 6
    assert Table(path).values.tobytes() == Table(reference).values.tobytes()


def test_foreign_store_is_not_overwritten(tmp_path):
    import zarr

    path = tablebuild.store_path(2, 3.0, "slit-fts", NOLUB, tmp_path)
    root = zarr.open_group(str(path), mode="w-")
    root.create_array("values", shape=(2,), dtype="float64")[...] = 1.0
    with pytest.raises(tablestore.CorruptTableError) as info:
        build(tmp_path)
    assert f"rm -r {path}" in str(info.value)
    assert (path / "values").is_dir()


def _spawn(out, resolution=TINY):
    proc = subprocess.Popen([sys.executable, str(CHILD), str(out), resolution],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "ready"
    return proc


def _kill_and_resume(tmp_path, reference, delay):
    out = tmp_path / f"killed-{delay:.3f}"
    proc = _spawn(out)
    time.sleep(delay)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=60)
    rep = build(out)                                   # the rerun resumes or recreates
    assert rep["path"].name == reference.name
    assert Table(rep["path"]).values.tobytes() == Table(reference).values.tobytes()
    assert not list(out.glob("*.partial-*")) and not tablestore.lock_path(rep["path"]).exists()
    return rep


@pytest.mark.parametrize("delay", [0.0, 0.05])
def test_build_killed_at_the_start_resumes(tmp_path, reference, delay):
    _kill_and_resume(tmp_path, reference, delay)


@pytest.mark.slow
def test_build_killed_at_random_points_resumes_bit_identically(tmp_path, reference):
    rng = random.Random(7)
    for delay in [rng.uniform(0.0, 1.5) for _ in range(4)]:
        _kill_and_resume(tmp_path, reference, delay)


def test_stale_lock_of_a_dead_process_is_taken_over(tmp_path, reference):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    path = tmp_path / reference.name
    tablestore.lock_path(path).write_text(json.dumps(
        {"pid": dead.pid, "host": socket.gethostname(), "started": "then"}))
    rep = build(tmp_path)
    assert len(rep["computed"]) == 6 and not tablestore.lock_path(path).exists()


def test_live_lock_makes_a_build_wait(tmp_path, reference):
    path = tmp_path / reference.name
    with tablestore.build_lock(path):
        owner = json.loads(tablestore.lock_path(path).read_text())
        assert owner["pid"] == os.getpid() and owner["host"] == socket.gethostname()
        with pytest.raises(tablestore.TableError) as info, \
                tablestore.build_lock(path, timeout=0.3):
            pass
        assert str(tablestore.lock_path(path)) in str(info.value)
    assert not tablestore.lock_path(path).exists()


def test_two_concurrent_builds_cooperate(tmp_path):
    out = tmp_path / "both"
    resolution = "gap=24,tilt=16,tile=4"                 # 24 tiles: the builds overlap
    procs = [_spawn(out, resolution) for _ in range(2)]
    reps = []
    for proc in procs:
        stdout, stderr = proc.communicate(timeout=300)
        assert proc.returncode == 0, stderr
        reps.append(json.loads(stdout.strip().splitlines()[-1]))
    assert reps[0]["path"] == reps[1]["path"]
    computed = [tuple(t) for r in reps for t in r["computed"]]
    assert len(computed) == reps[0]["tiles"] == len(set(computed))   # no tile done twice
    table = Table(reps[0]["path"])
    assert not np.isnan(table.values).any()
    assert tablestore.verify_store(table.path) is None
