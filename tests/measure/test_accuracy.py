"""Speed against accuracy (chainslit.measure.accuracy) and stability where methods fail (README table).

The selection tests use a small synthetic CSV so they do not depend on the
numbers of the committed data file; one test checks that the committed file
(engine/measure/data/speed_accuracy.csv) holds every kind of measurement.  The
stability tests are the rows of the README's "Stability where methods fail".
"""
import json
import math
import re
import shutil

import numpy as np
import pytest

import chainslit
from chainslit.cli import main as cli
from chainslit.dynamics.orbit_replay import replay, start_state
from chainslit.figures import chart
from chainslit.measure import accuracy, lookup, speeddata
from chainslit.tables.table import Table, find_table

ROWS = [
    ("free", "defaults", "N=2 H=4 centre", 0.0004, 0.2, "model", 2, 4.0, 1.0),
    ("superposition", "defaults", "N=2 H=4 centre", 0.0015, 0.01, "model", 2, 4.0, 1.0),
    ("slit-fts", "defaults", "N=2 H=4 centre", 0.0023, 1e-15, "model", 2, 4.0, 1.0),
    ("free", "defaults", "sphere H=10 x=5", 0.0001, 2e-3, "model", 1, 10.0, 4.5),
    ("slit-fts", "defaults", "sphere H=10 x=5", 0.0006, 1e-16, "model", 1, 10.0, 4.5),
    ("free", "defaults", "sphere H=2.4 x=0.6", 0.0001, 0.5, "model", 1, 2.4, 0.1),
    ("slit-fts", "defaults", "sphere H=2.4 x=0.6", 0.0006, 4.7e-3, "model", 1, 2.4, 0.1),
    ("slit-multipole", "L=3", "sphere H=2.4 x=0.6", 0.0062, 1e-4, "model", 1, 2.4, 0.1),
    ("table replay", "rtol=1e-04", "orbit", 0.0007, 4e-4, "orbit", 4, 6.0, 0.02),
    ("table replay", "rtol=1e-08", "orbit", 0.0009, 3e-7, "orbit", 4, 6.0, 0.02),
    ("table interpolation", "vs direct rtol=1e-08", "orbit", 0.0009, 7e-6, "orbit", 4, 6.0, 0.02),
    ("direct replay", "rtol=1e-08", "orbit", 7.0, 3e-7, "orbit", 4, 6.0, 0.02),
    ("ensemble", "n=100", "startup N=2 H=4", 0.1, 0.08, "ensemble", 2, 4.0, math.nan),
    ("ensemble", "n=1000", "startup N=2 H=4", 1.0, 0.02, "ensemble", 2, 4.0, math.nan),
]


@pytest.fixture
def data(speed_data):
    """A synthetic speed-accuracy CSV installed as the data file --tolerance reads."""
    return speed_data(ROWS)


def _one_line_error(capsys, pattern):
    cap = capsys.readouterr()
    lines = cap.err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("chainslit: error: "), cap.err
    assert re.search(pattern, lines[0]), lines[0]
    assert "Traceback" not in cap.err + cap.out


# --------------------------------------------------------------------------
# selection: a lookup in measured rows
# --------------------------------------------------------------------------
def test_pick_model_is_the_cheapest_meeting_tol_on_the_nearest_scene(data):
    p = start_state(80.0, 60.0)
    assert lookup.pick_model(0.5, 2, 4.0, 2.0, p)["method"] == "free"
    pick = lookup.pick_model(0.05, 3, 5.0, 2.5, p)
    assert pick["method"] == "superposition" and "N=2 H=4 centre" in pick["reason"]
    assert lookup.pick_model(1e-3, 2, 4.0, 2.0, p)["method"] == "slit-fts"
    assert lookup.pick_model(1e-2, 1, 10.0, 5.0, p)["method"] == "free"
    assert lookup.pick_model(1e-2, 1, 2.4, 0.6, p)["method"] == "slit-fts"  # near a wall
    with pytest.raises(ValueError, match=r"no measured model .* meets --tolerance 1e-20"):
        lookup.pick_model(1e-20, 2, 4.0, 2.0, p)
    for bad in (0.0, -1.0, math.nan, math.inf, "x"):
        with pytest.raises(ValueError, match="--tolerance must be"):
            lookup.pick_model(bad, 2, 4.0, 2.0, p)


def test_pick_orbit_adds_the_interpolation_error_and_can_pick_direct(data):
    pick = lookup.pick_orbit(1e-3)
    assert (pick["source"], pick["rtol"]) == ("table", 1e-4)
    assert pick["error"] == pytest.approx(4e-4 + 7e-6)
    pick = lookup.pick_orbit(1e-5)
    assert (pick["source"], pick["rtol"]) == ("table", 1e-8)
    assert lookup.pick_orbit(1e-6)["source"] == "direct"
    with pytest.raises(ValueError, match="smallest measured error is 3e-07"):
        lookup.pick_orbit(1e-8)


def test_pick_ensemble_and_missing_or_corrupt_data(data, tmp_path):
    assert lookup.pick_ensemble(0.1)["trajectories"] == 100
    assert lookup.pick_ensemble(0.05)["trajectories"] == 1000
    with pytest.raises(ValueError, match="no measured ensemble size meets"):
        lookup.pick_ensemble(0.001)
    with pytest.raises(FileNotFoundError, match="--commit-data"):
        lookup.pick_ensemble(0.1, path=tmp_path / "none.csv")
    bad = tmp_path / "bad.csv"
    bad.write_text("method,setting\nfree,defaults\n")
    with pytest.raises(ValueError, match="line 2 is not a speed-accuracy row"):
        speeddata.read_csv(bad)


def test_pick_model_returns_the_multipole_order(data, capsys):
    """A measured slit-multipole order is picked with its option L, and the CLI uses it."""
    p = chainslit.orientation(0.0, 0.0)
    pick = lookup.pick_model(1e-3, 1, 2.4, 0.6, p)
    assert (pick["method"], pick["options"]) == ("slit-multipole", {"L": 3})
    assert lookup.pick_model(1e-2, 1, 2.4, 0.6, p)["options"] == {}
    assert cli.main(["response", "--n", "1", "--h", "2.4", "--x", "0.6", "--theta", "0",
                     "--phi", "0", "--tolerance", "1e-3"]) == 0
    out = capsys.readouterr().out
    assert "picked model slit-multipole L=3" in out and "options L=3" in out


def test_committed_data_holds_every_kind():
    rows = speeddata.read_csv()
    kinds = {r["kind"] for r in rows}
    assert kinds == {"model", "table", "orbit", "ensemble", "certified"}
    assert all(math.isfinite(r["cost_s"]) and r["cost_s"] > 0 for r in rows)
    assert {r["method"] for r in rows if r["kind"] == "model"} == set(chainslit.models())
    table = [(r["method"], r["setting"]) for r in rows if r["kind"] == "table"]
    settings = {s for _, s in table}
    assert sorted(table) == sorted((m, s) for m in ("table cubic", "table linear")
                                   for s in settings)


def test_cli_tolerance(data, tmp_path, capsys):
    base = ["response", "--n", "2", "--h", "4", "--x", "2", "--theta", "80", "--phi", "60"]
    assert cli.main([*base, "--tolerance", "0.05"]) == 0
    out = capsys.readouterr().out
    assert "picked model superposition" in out and "measured error 0.01" in out
    assert cli.main([*base, "--tolerance", "0.05", "--json"]) == 0
    assert "superposition" in json.loads(capsys.readouterr().out)["selection"]
    assert cli.main([*base, "--tolerance", "1e-30"]) == 2
    _one_line_error(capsys, r"no measured model .* meets --tolerance 1e-30")
    assert cli.main([*base, "--tolerance", "0.05", "--model", "free"]) == 2
    _one_line_error(capsys, "do not give --model")
    out_dir = tmp_path / "orbit"
    assert cli.main(["orbit", "--n", "4", "--h", "6", "--x", "1.2", "--theta", "80",
                     "--tolerance", "1e-3", "--out", str(out_dir)]) == 0
    out = capsys.readouterr().out
    assert "picked source table, rtol 0.0001" in out and "period T" in out
    assert cli.main(["orbit", "--n", "4", "--h", "6", "--x", "1.2", "--theta", "80",
                     "--tolerance", "1e-9", "--out", str(tmp_path / "none")]) == 2
    _one_line_error(capsys, "no measured orbit source/tolerance meets")
    rheo = tmp_path / "rheo"
    assert cli.main(["rheology", "--n", "2", "--h", "4", "--tolerance", "0.1", "--t-max", "20",
                     "--out", str(rheo)]) == 0
    out = capsys.readouterr().out
    assert "picked 100 trajectories" in out and "kept" in out
    assert cli.main(["rheology", "--n", "2", "--h", "4", "--tolerance", "1e-4",
                     "--out", str(tmp_path / "r2")]) == 2
    _one_line_error(capsys, "no measured ensemble size meets --tolerance 0.0001")
    assert not (tmp_path / "none").exists() and not (tmp_path / "r2").exists()


# --------------------------------------------------------------------------
# measurement and outputs (small versions of what chainslit bench runs)
# --------------------------------------------------------------------------
def test_measurements_and_chart(tmp_path):
    rows = accuracy.table_rows(tmp_path, resolutions=("tiny",), samples=30)
    assert [(r["method"], r["setting"]) for r in rows] == [("table cubic", "tiny 12x12"),
                                                           ("table linear", "tiny 12x12")]
    assert 1e-5 < rows[0]["error"] < rows[1]["error"] < 1.0
    orbit = accuracy.orbit_rows(rtols=(1e-5, 1e-8), repeat=1)
    assert orbit[0]["error"] > orbit[1]["error"] > 0
    ens = accuracy.ensemble_rows(sizes=(20, 80), t_max=20.0)
    assert ens[0]["error"] > ens[1]["error"] > 0
    bench = [("N=2 H=4 centre", "free", "defaults", 0.4, 0.2),
             ("N=2 H=4 centre", "slit-fts", "defaults", 2.3, 0.0),
             ("N=2 H=4 centre", "slit-multipole", "L=3", 16.0, 0.008)]
    rows += orbit + ens + accuracy.model_rows(bench, quick=True)
    text = chart.write_outputs(rows, tmp_path / "out")
    for name in ("speed_accuracy.png", "speed_accuracy.csv", "speed_accuracy.md"):
        assert (tmp_path / "out" / name).stat().st_size > 0
    back = speeddata.read_csv(tmp_path / "out" / "speed_accuracy.csv")
    assert [r["setting"] for r in back] == [r["setting"] for r in rows]
    assert "| table N=2 H=4 | table cubic | tiny 12x12 |" in text
    assert "| table N=2 H=4 | table linear | tiny 12x12 |" in text
    assert not list((tmp_path / "out").glob("*.tmp"))


# --------------------------------------------------------------------------
# stability where methods fail
# --------------------------------------------------------------------------
GAPS = [1e-2, 1e-4, 1e-6, 1e-8, 1e-10]


def test_gaps_down_to_the_floor_are_finite_and_monotone():
    """Sphere and flat dimer at gap 1e-2 .. 1e-10: finite; U_y and Omega_z fall, S_xy grows."""
    for n, p in ((1, np.array([1.0, 0.0, 0.0])), (2, np.array([0.0, 1.0, 0.0]))):
        rs = [chainslit.chain_response(n, 4.0, 0.5 + g, p) for g in GAPS]
        uy = np.array([r.U[1] for r in rs])
        wz = np.array([r.Omega[2] for r in rs])
        sxy = np.array([r.S[0, 1] for r in rs])
        assert all(np.all(np.isfinite(a)) for a in (uy, wz, sxy))
        assert np.all(np.diff(uy) < 0) and np.all(np.diff(wz) < 0) and np.all(np.diff(sxy) > 0)
    tab = find_table(2, 4.0, model="slit-fts")
    U, _Om, _S = tab.response(0.5 + np.array(GAPS), np.tile([0.0, 1.0, 0.0], (len(GAPS), 1)))
    assert np.all(np.isfinite(U)) and np.all(np.diff(U[:, 1]) < 0)
    np.testing.assert_allclose(U[:, 1], [r.U[1] for r in rs], rtol=1e-4)


@pytest.mark.parametrize("h", [1.05, 1.01])
def test_narrow_slit_sphere_direct_and_table_agree(h):
    """H -> 1: the midplane sphere moves with the midplane fluid (symmetry), spins below 1/2."""
    p = np.array([1.0, 0.0, 0.0])
    r = chainslit.chain_response(1, h, h / 2, p)
    U, Om, _ = find_table(1, h, model="slit-fts").response([h / 2], [p])
    assert r.U[1] == pytest.approx(h / 2, rel=1e-12) and 0 < r.Omega[2] < 0.5
    assert Om[0, 2] == pytest.approx(r.Omega[2], rel=1e-6) and U[0, 1] == pytest.approx(h / 2)


def test_chain_spanning_the_channel():
    """H < N: a chain that cannot fit is a clear error; the shipped jammed table refuses
    orientations beyond its tilt range (outside-domain status in replay)."""
    with pytest.raises(ValueError, match="chain does not fit between the walls"):
        chainslit.chain_response(4, 3.0, 1.5, np.array([1.0, 0.0, 0.0]))
    assert np.all(np.isfinite(chainslit.chain_response(4, 3.0, 1.5, np.array([0.0, 1.0, 0.0])).U))
    tab = find_table(4, 3.0)
    c = 0.5 * (tab.grid.c_end + 2.0 / 3.0)
    o = replay(tab, 1.5, np.array([c, math.sqrt(1 - c * c), 0.0]), 10.0)
    assert o.status == "outside_table" and len(o.t) == 1


def test_p_along_vorticity_response():
    p = np.array([0.0, 0.0, 1.0])
    r = chainslit.chain_response(2, 4.0, 1.2, p)
    U, Om, _ = find_table(2, 4.0, model="slit-fts").response([1.2], [p])
    assert np.abs(r.Omega[:2]).max() < 1e-12 and np.abs(Om[0, :2]).max() < 1e-9
    np.testing.assert_allclose(U[0], r.U, atol=1e-5)


def test_pole_vault_orbits_near_contact_close_with_a_status():
    """N = 4, H = 6 started flat close to the wall: the chain vaults over its end near
    contact (eps_min down to ~1e-10) and the orbit still closes with finite arrays (slit-fts
    table). The converged table brings the chain closer (measured eps_min 2.9e-9 against 1.1e-8
    from x = 0.6): from x = 0.55 it reaches the 1e-10 gap floor and stops there with that status."""
    tab = find_table(4, 6.0, model="slit-fts")
    for x, theta in ((0.6, 89.0), (0.55, 90.0)):
        o = replay(tab, x, start_state(theta), 3000.0, periods=1)
        assert o.status == "periods" and o.period > 0 and o.eps_min >= 1e-10 * (1 - 1e-9)
        assert np.all(np.isfinite(o.r)) and np.all(np.isfinite(o.S))
    assert o.eps_min < 1e-9
    conv = find_table(4, 6.0)
    assert conv.meta.get("construction")
    near = replay(conv, 0.6, start_state(89.0), 3000.0, periods=1)
    far = replay(tab, 0.6, start_state(89.0), 3000.0, periods=1)
    assert near.status == "periods" and near.eps_min < far.eps_min
    o = replay(conv, 0.55, start_state(90.0), 3000.0, periods=1)
    assert o.status == "gap_floor" and o.eps_min == pytest.approx(1e-10, rel=1e-6)
    assert np.all(np.isfinite(o.r)) and np.all(np.isfinite(o.S))


class _Blowup:
    """A source whose normal velocity diverges at x = 2 in finite time (t = 1/0.24)."""

    n, h = 2, 4.0

    def response(self, x, p):
        ux = 0.01 / (2.0 - x) ** 2 if x < 2.0 else -0.01 / (x - 2.0) ** 2
        return np.array([ux, x, 0.0]), np.zeros(3), np.zeros((3, 3))


def test_step_size_collapse_is_a_status_not_a_hang():
    o = replay(_Blowup(), 1.5, np.array([0.0, 1.0, 0.0]), 10.0, max_steps=20000)
    assert o.status == "step_size" and "step size collapsed" in o.message
    assert o.t[-1] == pytest.approx(0.125 / 0.03, rel=1e-3) and np.all(np.isfinite(o.r))


def test_corrupt_missing_and_unknown_stores(tmp_path, capsys):
    src = find_table(2, 4.0).path
    bad = tmp_path / src.name
    shutil.copytree(src, bad)
    chunk = next(p for p in sorted((bad / "values").rglob("*")) if p.is_file())
    chunk.write_bytes(b"garbage")
    with pytest.raises(ValueError, match="is damaged: corrupt or unreadable"):
        Table(bad)
    argv = ["orbit", "--n", "2", "--h", "4", "--x", "1.2", "--theta", "80",
            "--table-dir", str(bad), "--out", str(tmp_path / "o")]
    assert cli.main(argv) == 2
    _one_line_error(capsys, "is damaged: corrupt or unreadable")
    (bad / "zarr.json").write_text("{")
    assert cli.main(argv) == 2
    _one_line_error(capsys, "is damaged: corrupt or unreadable")
    argv[argv.index("--table-dir") + 1] = str(tmp_path / "empty")
    assert cli.main(argv) == 2
    _one_line_error(capsys, r"no table for n = 2, h = 4")
    assert not (tmp_path / "o").exists()


def test_unreachable_scheduler_one_line_no_files(tmp_path, monkeypatch, capsys):
    from chainslit.tables import executors

    monkeypatch.setattr(executors, "SCHEDULER_TIMEOUT_S", 1)
    out = tmp_path / "tabs"
    assert cli.main(["tabulate", "--n", "2", "--h", "3", "--resolution", "tiny",
                     "--scheduler", "tcp://127.0.0.1:9", "--out", str(out)]) == 2
    _one_line_error(capsys, "cannot reach a Dask scheduler")
    assert not out.exists() or not any(out.iterdir())

    import distributed

    def refuse(*args, **kwargs):
        raise OSError("Timed out trying to connect to tcp://127.0.0.1:9")

    monkeypatch.setattr(distributed, "Client", refuse)
    rheo = tmp_path / "rheo"
    assert cli.main(["rheology", "--n", "2", "--h", "4", "--trajectories", "10",
                     "--scheduler", "tcp://127.0.0.1:9", "--out", str(rheo)]) == 2
    _one_line_error(capsys, "cannot reach a Dask scheduler")
    assert not rheo.exists()
