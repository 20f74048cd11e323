"""Coefficient tables: grid, symmetry maps, zarr store, parallel build, reading, accuracy."""
import json
import math
import shutil

import numpy as np
import pytest
from numba import njit

import chainslit
from chainslit.chain.direct import Direct
from chainslit.chain.orient import FUNCTION_NAMES, body_functions
from chainslit.cli import main as cli
from chainslit.tables import build as tablebuild
from chainslit.tables import executors
from chainslit.tables import store as tablestore
from chainslit.tables.check import components
from chainslit.tables.check import nearest_normal_velocity as lab_normal_velocity
from chainslit.tables.grid import (
    SIGN_S1,
    SIGN_S4,
    TableGrid,
    nearest_normal_velocity,
    to_fundamental,
)
from chainslit.tables.kernel import OUT_SIZE, _weights, table_point
from chainslit.tables.table import (
    Table,
    TableNotFoundError,
    find_table,
    linear_coefficients,
    spline_coefficients,
)

NOLUB = {"lubrication": False}
TINY = "gap=12,tilt=8,tile=4"


def build(tmp, n=2, h=3.0, resolution=TINY, scheduler="serial", check=60, **kw):
    """A small table (lubrication off: fast, and available before chainslit.hydro.lubrication)."""
    return tablebuild.build_table(n, h, options=dict(NOLUB), resolution=resolution, out=tmp,
                                  scheduler=scheduler, check_samples=check, progress=False,
                                  **kw)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """Tiny n = 2, h = 3 table built through the CLI (serial, 60 check samples)."""
    out = tmp_path_factory.mktemp("tiny")
    rc = cli.main(["tabulate", "--n", "2", "--h", "3", "--option", "lubrication=false",
                   "--resolution", TINY, "--scheduler", "serial", "--out", str(out),
                   "--check-samples", "60", "--no-progress"])
    assert rc == 0
    (path,) = out.glob("*.zarr")
    return path


@pytest.fixture(scope="module")
def lubricated(tmp_path_factory):
    """n = 2, h = 3 table with the model's defaults (sphere–wall squeeze on), 24 x 32 nodes."""
    pytest.importorskip("chainslit.hydro.lubrication")
    out = tmp_path_factory.mktemp("lubricated")
    return tablebuild.build_table(2, 3.0, resolution="gap=24,tilt=32", out=out,
                                  scheduler="serial", check_samples=0, progress=False)["path"]


def random_configs(rng, n, h, count, gap=None):
    """Random (x (m,), p (m, 3)) inside the slit; with ``gap`` next to a random wall."""
    p = rng.normal(size=(count, 3))
    p /= np.linalg.norm(p, axis=1)[:, None]
    p = p[(n - 1) * np.abs(p[:, 0]) + 1 < h - 1e-3]
    ext = 0.5 * (n - 1) * np.abs(p[:, 0]) + 0.5
    if gap is None:
        x = rng.uniform(ext, h - ext)
    else:
        x = np.where(rng.random(len(p)) < 0.5, ext + gap, h - ext - gap)
    return x, p


# --------------------------------------------------------------------------
# symmetry maps and the grid
# --------------------------------------------------------------------------
@pytest.mark.parametrize("n, h", [(3, 4.0), (2, 2.5)])
def test_symmetry_signs_of_the_eleven_functions(n, h):
    for x, c in [(1.6, 0.3), (1.05, -0.25), (0.8, 0.05)]:
        f = body_functions(n, h, x, c, **NOLUB)
        assert np.allclose(body_functions(n, h, x, -c, **NOLUB), SIGN_S1 * f, atol=1e-12)
        assert np.allclose(body_functions(n, h, h - x, -c, **NOLUB), SIGN_S4 * f, atol=1e-12)
        mirror = body_functions(n, h, h - x, c, **NOLUB)
        odd = np.array([name in ("u1", "u2", "u3") for name in FUNCTION_NAMES])
        assert np.allclose(mirror, np.where(odd, -1.0, 1.0) * f, atol=1e-12)
        assert np.array_equal(SIGN_S4 * SIGN_S1, np.where(odd, -1.0, 1.0))


def test_to_fundamental_reproduces_every_quadrant():
    n, h = 3, 4.0
    for x, c in [(1.7, 0.4), (2.6, 0.3), (2.9, -0.5), (1.2, -0.1)]:
        xf, cf, signs = to_fundamental(h, x, c)
        assert xf <= h / 2 and cf >= 0
        assert np.allclose(body_functions(n, h, x, c, **NOLUB),
                           signs * body_functions(n, h, float(xf), float(cf), **NOLUB), atol=1e-12)


def test_nearest_normal_velocity_is_the_lowest_sphere_velocity():
    n, h = 3, 4.0
    rng = np.random.default_rng(3)
    for _ in range(3):
        c, psi = rng.uniform(0.1, 0.9), rng.uniform(0, 2 * np.pi)
        s = math.sqrt(1 - c * c)
        p = np.array([c, s * math.cos(psi), s * math.sin(psi)])
        x = 0.5 + 0.5 * (n - 1) * c + 0.2
        r = chainslit.chain_response(n, h, x, p, **NOLUB)
        v_lab = lab_normal_velocity(n, h, np.array([x]), p[None], r.U[None], r.Omega[None])[0]
        vn = nearest_normal_velocity(n, body_functions(n, h, x, c, **NOLUB), c)
        assert v_lab == pytest.approx(math.cos(psi) * vn, rel=1e-10, abs=1e-14)


def test_grid_maps_invert_and_nodes_are_physical():
    g = TableGrid.create(3, 4.0, 10, 7, floor_share=0.3, tilt_floor=0.01)
    x, c, eps = g.nodes()
    s, chi = g.axes()
    assert np.allclose(g.chi_of_c(c), chi, atol=1e-12)
    assert np.allclose(g.s_of(eps, c[None, :]), s[:, None], atol=1e-12)
    assert np.allclose(eps[0], g.eps_min) and np.allclose(x[-1], 2.0)
    assert c[0] == 0 and c[-1] == 1 and np.all(np.diff(c) > 0)
    assert TableGrid.from_attrs(json.loads(json.dumps(g.to_attrs()))) == g


def test_jammed_grid_for_a_chain_longer_than_the_slit():
    g = TableGrid.create(4, 3.0, 6, 6)
    assert g.jammed and g.c_end == pytest.approx((3.0 - 1 - 2e-8) / 3)
    assert g.share_jam > 0
    x, c, eps = g.nodes()
    assert np.allclose(eps[:, -1], g.eps_min, rtol=1e-9)
    for i in range(6):
        for j in range(6):
            p = np.array([c[j], math.sqrt(1 - c[j] ** 2), 0.0])
            assert chainslit.chain.geometry.chain_gap(4, 3.0, x[i, j], p) > 0


def test_spline_reproduces_cubics_exactly():
    m_s, m_c = 7, 5
    s = np.arange(m_s)[:, None]
    t = np.arange(m_c)[None, :]
    poly = lambda a, b: 1 + 0.3 * a - 0.02 * a**3 + 0.5 * a * b**2 - 0.01 * (a * b) ** 3
    coef = spline_coefficients(poly(s, t)[..., None] * np.ones(11))
    for a, b in [(0.3, 0.2), (2.5, 3.7), (5.9, 0.01), (6.0, 4.0)]:
        i, *wa = _weights(a, m_s, 3)
        j, *wb = _weights(b, m_c, 3)
        val = np.einsum("i,j,ijk->k", wa, wb, coef[i:i + 4, j:j + 4])
        assert np.allclose(val, poly(a, b), rtol=1e-12)


def _interpolate(coef, a, b, m_s, m_c, order):
    """The kernels' tensor sum at cell coordinates (a, b) of coefficients coef."""
    i, *wa = _weights(a, m_s, order)
    j, *wb = _weights(b, m_c, order)
    return np.einsum("i,j,ijk->k", wa, wb, coef[i:i + 4, j:j + 4])


def test_linear_order_is_exact_at_nodes_and_for_bilinear_functions():
    m_s, m_c = 7, 5
    s = np.arange(m_s)[:, None]
    t = np.arange(m_c)[None, :]
    smooth = lambda a, b: np.sin(0.7 * a) * np.cos(0.4 * b) + 0.1 * a * b
    bilinear = lambda a, b: 1.0 + 0.3 * a - 0.7 * b + 0.05 * a * b
    lin = linear_coefficients(smooth(s, t)[..., None] * np.ones(11))
    cub = spline_coefficients(smooth(s, t)[..., None] * np.ones(11))
    for a in range(m_s):
        for b in range(m_c):
            assert np.all(_interpolate(lin, a, b, m_s, m_c, 1) == smooth(a, b))
            assert np.allclose(_interpolate(cub, a, b, m_s, m_c, 3), smooth(a, b), rtol=1e-12)
    lin = linear_coefficients(bilinear(s, t)[..., None] * np.ones(11))
    assert np.isfinite(lin).all() and lin.shape == (m_s + 2, m_c + 2, 11)
    # between the nodes, up to the last node, and linearly extrapolated below node 0
    for a, b in [(0.3, 0.2), (2.5, 3.7), (5.9, 0.01), (6.0, 4.0), (-0.4, 1.5), (-0.2, -0.3)]:
        assert np.allclose(_interpolate(lin, a, b, m_s, m_c, 1), bilinear(a, b), rtol=1e-14)


def test_linear_table_equals_cubic_at_the_grid_nodes(tiny):
    cubic, linear = Table(tiny), Table(tiny, order=1)
    assert (cubic.order, linear.order) == (3, 1) and "order=1" in repr(linear)
    x, c, _ = cubic.grid.nodes()
    xs = x.ravel()
    cs = np.broadcast_to(c, x.shape).ravel()
    p = np.stack([cs, np.sqrt(1 - cs**2) * math.cos(0.3), np.sqrt(1 - cs**2) * math.sin(0.3)], 1)
    a, b = cubic.evaluate(xs, p), linear.evaluate(xs, p)
    for name in ("U", "Omega", "S", "gap"):
        assert np.allclose(getattr(a, name), getattr(b, name), rtol=1e-9, atol=1e-11), name
    # the normal velocity (gap_rate alone divides round-off by gaps down to 1e-10)
    assert np.allclose(a.gap_rate * a.gap, b.gap_rate * b.gap, rtol=1e-9, atol=1e-15)
    mid = xs + 0.37 * (0.5 * cubic.h - xs) * (xs < 0.5 * cubic.h)  # off the nodes: they differ
    assert np.abs(linear.evaluate(mid, p).S - cubic.evaluate(mid, p).S).max() > 1e-6


def _mean_error(tables, n, h, direct, count, seed):
    """Mean over uniform random configurations of the largest normalised error
    (chainslit.tables.check.components, scaled by the largest |direct| of each component)."""
    x, p = random_configs(np.random.default_rng(seed), n, h, count)
    ref = components(x, *direct.response(x, p))
    scale = np.abs(ref).max(axis=0)
    scale = np.maximum(scale, 1e-3 * scale.max())
    return [float(np.mean(np.max(np.abs(components(x, *t.response(x, p)) - ref) / scale, 1)))
            for t in tables]


def test_linear_order_converges_at_second_order_and_trails_cubic(tiny, tmp_path):
    """tiny (12 x 8 nodes) against the same grid refined twice (23 x 15: every old node kept)."""
    fine = build(tmp_path, resolution="gap=23,tilt=15,tile=8", check=0, manifest=False)["path"]
    direct = Direct(2, 3.0, **NOLUB)
    lin = _mean_error([Table(tiny, order=1), Table(fine, order=1)], 2, 3.0, direct, 40, 3)
    cub = _mean_error([Table(tiny), Table(fine)], 2, 3.0, direct, 40, 3)
    assert cub[0] < lin[0] and cub[1] < lin[1]
    assert 1.6 < math.log2(lin[0] / lin[1]) < 2.5  # measured 1.9-2.1 over seeds


# --------------------------------------------------------------------------
# store, provenance, parallel build, resume
# --------------------------------------------------------------------------
def test_store_attributes_and_grid_round_trip(tiny):
    table = Table(tiny)
    meta = table.meta
    for key in ("schema_version", "model", "options", "resolved_options", "n", "h", "grid",
                "units", "engine_version", "git_commit", "command", "build",
                "interpolation_error", "stored_functions"):
        assert key in meta, key
    assert meta["schema_version"] == tablestore.SCHEMA_VERSION
    assert meta["options"] == NOLUB and meta["resolved_options"]["lubrication"] is False
    assert meta["command"].startswith("chainslit tabulate --n 2 --h 3")
    assert meta["git_commit"] == "unknown" or len(meta["git_commit"]) >= 7
    assert table.grid == tablebuild.make_grid(2, 3.0, TINY, lubricated=False)
    zmeta = json.loads((tiny / "zarr.json").read_text())
    assert zmeta["consolidated_metadata"] is not None
    vmeta = json.loads((tiny / "values" / "zarr.json").read_text())
    assert vmeta["fill_value"] == "NaN"
    assert vmeta["chunk_grid"]["configuration"]["chunk_shape"] == [4, 4, 11]
    x, c, eps = table.grid.nodes()
    import zarr

    root = zarr.open_group(str(tiny), mode="r")
    assert np.array_equal(root["x"][...], x) and np.array_equal(root["c"][...], c)
    assert root["eps"].attrs["units"] == "d"


def test_serial_and_two_worker_cluster_give_identical_bytes(tmp_path):
    serial = build(tmp_path / "serial", check=0)["path"]
    rep = build(tmp_path / "cluster", scheduler=None, workers=2, check=0)
    assert rep["executor"].startswith("LocalCluster(2 processes")
    files = [f for f in tablestore.store_files(serial) if f.startswith("values/c")]
    assert len(files) == len(rep["computed"]) == 6
    for f in files:
        assert (serial / f).read_bytes() == (rep["path"] / f).read_bytes(), f
    assert np.array_equal(Table(serial).values, Table(rep["path"]).values)


def test_resume_computes_only_the_missing_tiles(tiny, tmp_path):
    path = tmp_path / tiny.name
    shutil.copytree(tiny, path)
    grid = Table(path).grid
    before = {f: (path / f).read_bytes() for f in tablestore.store_files(path)
              if f.startswith("values/c")}
    gone = [(0, 1), (2, 0)]
    for i, j in gone:
        (path / "values" / "c" / str(i) / str(j) / "0").unlink()
    assert tablestore.missing_tiles(path, grid) == gone
    rep = build(tmp_path, check=0)
    assert sorted(rep["computed"]) == gone and rep["resumed"]
    for f, data in before.items():
        assert (path / f).read_bytes() == data
    assert build(tmp_path, check=0)["executor"] is None  # complete: nothing to do


# --------------------------------------------------------------------------
# reading: accuracy against the direct engine
# --------------------------------------------------------------------------
def test_response_matches_direct_within_the_measured_error(tiny):
    table = Table(tiny)
    err = table.meta["interpolation_error"]
    scales = np.array(err["scales"])
    rng = np.random.default_rng(11)
    x, p = random_configs(rng, 2, 3.0, 30)
    u, om, s = table.response(x, p)
    du, dom, ds = Direct(2, 3.0, **NOLUB).response(x, p)
    e = np.abs(components(x, u, om, s) - components(x, du, dom, ds)) / scales
    measured = max(b["max"] for b in err["bands"].values() if b.get("count"))
    assert 0 < e.max() <= 2.0 * measured
    u1, om1, s1 = table.response(float(x[0]), p[0])
    assert u1.shape == (3,) and s1.shape == (3, 3) and np.allclose(u1, u[0])


def _normal_velocity_errors(table, direct, gap, rng, coef=None):
    """Relative error of the nearest sphere's normal velocity at chain gap ``gap``."""
    x, p = random_configs(rng, 2, 3.0, 12, gap=gap)
    keep = np.abs(p[:, 1]) > 0.2          # cos(psi) not near 0, where V_n vanishes anyway
    x, p = x[keep], p[keep]
    du, dom, _ = direct.response(x, p)
    v_ref = lab_normal_velocity(2, 3.0, x, p, du, dom)
    out = np.empty((len(x), OUT_SIZE))
    for i in range(len(x)):
        table_point(x[i], *p[i], table.kernel.coef if coef is None else coef,
                    table.kernel.geom, out[i])
    v_tab = lab_normal_velocity(2, 3.0, x, p, out[:, 0:3], out[:, 3:6])
    return np.abs(v_tab - v_ref) / np.abs(v_ref), v_ref, out


def test_near_contact_normal_velocity_within_one_percent(lubricated):
    table = Table(lubricated)
    assert table.lubricated and table.meta["stored_functions"][-1] == "vn_over_gap"
    direct = Direct(2, 3.0)
    rng = np.random.default_rng(5)
    naive = np.ascontiguousarray(table.kernel.coef[:, :, :11])  # U interpolated directly
    for gap in (1e-10, 1e-8, 1e-6, 1e-4, 1e-2):
        rel, v_ref, out = _normal_velocity_errors(table, direct, gap, rng)
        assert rel.max() < 1e-2, (gap, rel.max())
        assert np.all(np.abs(v_ref) < 2 * gap)            # the squeeze: V_n ~ gap
        assert np.allclose(out[:, 15], gap, rtol=1e-6)
        if gap <= 1e-8:   # interpolating u1 directly loses the gap dynamics entirely
            rel_naive, _, _ = _normal_velocity_errors(table, direct, gap, rng, naive)
            assert rel_naive.max() > 1.0


def test_gap_rate_output_is_the_normal_velocity_over_the_gap(lubricated):
    """d ln(eps)/dt from the kernel equals V_n/eps computed from the lab U, Omega."""
    table = Table(lubricated)
    rng = np.random.default_rng(2)
    for gap in (1e-10, 1e-8, 1e-3):
        x, p = random_configs(rng, 2, 3.0, 8, gap=gap)
        ev = table.evaluate(x, p)
        v_lab = lab_normal_velocity(2, 3.0, x, p, ev.U, ev.Omega)
        assert np.allclose(ev.gap, gap, rtol=1e-6)
        assert np.allclose(ev.gap_rate * ev.gap, v_lab, rtol=1e-5, atol=1e-9 * gap)


def test_numba_kernel_is_callable_from_njit_code(tiny):
    table = Table(tiny)

    @njit
    def omega_z(xs, ps, coef, geom):
        out = np.empty(OUT_SIZE)
        acc = np.empty(xs.shape[0])
        for i in range(xs.shape[0]):
            table_point(xs[i], ps[i, 0], ps[i, 1], ps[i, 2], coef, geom, out)
            acc[i] = out[5]
        return acc

    x, p = random_configs(np.random.default_rng(4), 2, 3.0, 20)
    k = table.kernel
    assert np.allclose(omega_z(x, p, k.coef, k.geom), table.response(x, p)[1][:, 2], rtol=1e-14)


def test_jammed_table_answers_inside_and_refuses_beyond_c_end(tmp_path):
    rep = build(tmp_path, n=3, h=2.5, resolution="gap=8,tilt=8", check=0)
    table = Table(rep["path"])
    assert table.grid.jammed
    x, p = random_configs(np.random.default_rng(1), 3, 2.5, 10)
    u, om, s = table.response(x, p)
    du, dom, ds = Direct(3, 2.5, **NOLUB).response(x, p)
    assert np.abs(om - dom).max() < 0.1
    c = 0.5 * (table.grid.c_end + 0.75)   # between c_end and the jam tilt (h - 1)/(n - 1)
    with pytest.raises(ValueError, match="beyond the table's c_end"):
        table.response(1.25, np.array([c, math.sqrt(1 - c * c), 0.0]))


# --------------------------------------------------------------------------
# bad input, lookup, CLI
# --------------------------------------------------------------------------
def test_bad_input_messages(tiny, tmp_path, monkeypatch):
    table = Table(tiny)
    p = np.array([0.0, 1.0, 0.0])
    with pytest.raises(ValueError, match="x must be finite"):
        table.response(np.array([1.0, np.nan]), np.array([p, p]))
    with pytest.raises(ValueError, match="p must be unit"):
        table.response(1.0, 2 * p)
    with pytest.raises(ValueError, match="x: chain at x = 0.4"):
        table.response(0.4, p)
    with pytest.raises(ValueError, match="same length"):
        table.response(np.array([1.0, 1.2]), p[None])
    with pytest.raises(ValueError, match="n must be"):
        find_table(0, 3.0, path=tiny.parent)
    with pytest.raises(ValueError, match="h must be"):
        find_table(2, 0.5, path=tiny.parent)
    with pytest.raises(ValueError, match="unknown model"):
        find_table(2, 3.0, path=tiny.parent, model="nope")
    with pytest.raises(ValueError, match="option 'foo'"):
        find_table(2, 3.0, path=tiny.parent, foo=1)
    with pytest.raises(TableNotFoundError, match=r"available: \(n=2, h=3\)"):
        find_table(2, 4.0, path=tiny.parent, **NOLUB)
    with pytest.raises(ValueError, match="resolution"):
        tablebuild.parse_resolution("gap=ten", 2)
    with pytest.raises(ValueError, match="n_gap must be"):
        TableGrid.create(2, 3.0, 2, 8)
    bad = tmp_path / tiny.name
    shutil.copytree(tiny, bad)
    meta = json.loads((bad / "zarr.json").read_text())
    meta["attributes"]["schema_version"] = 99
    meta["consolidated_metadata"] = None
    (bad / "zarr.json").write_text(json.dumps(meta))
    with pytest.raises(ValueError, match="schema_version 99; this engine reads"):
        Table(bad)
    monkeypatch.setattr(executors, "SCHEDULER_TIMEOUT_S", 1)
    with pytest.raises(ValueError, match="cannot reach a Dask scheduler") as info:
        build(tmp_path / "x", scheduler="tcp://127.0.0.1:9", check=0)
    assert "\n" not in str(info.value)


def test_cli_table_info_check_export_list(tiny, tmp_path, capsys):
    assert cli.main(["table", "info", str(tiny)]) == 0
    out = capsys.readouterr().out
    assert "status    complete" in out and "checksum  matches the manifest" in out
    rc = cli.main(["table", "check", "--path", str(tiny.parent), "--n", "2", "--h", "3",
                   "--option", "lubrication=false", "--samples", "20", "--scheduler", "serial"])
    assert rc in (0, 1) and "gap >= 1e-3" in capsys.readouterr().out
    csv = tmp_path / "nodes.csv"
    assert cli.main(["table", "export", str(tiny), "--out", str(csv)]) == 0
    data = np.loadtxt(csv, delimiter=",", skiprows=1)
    assert data.shape == (96, 18)
    dense = tmp_path / "dense.zarr"
    assert cli.main(["table", "export", str(tiny), "--dense", "--out", str(dense), "--nx", "4",
                     "--ntheta", "3", "--nphi", "4"]) == 0
    import zarr

    root = zarr.open_group(str(dense), mode="r")
    assert root["U"].shape == (4, 3, 4, 3) and root["S"].attrs["units"] == "eta gammadot d^3"
    assert cli.main(["table", "list", "--path", str(tiny.parent)]) == 0
    assert "n=2" in capsys.readouterr().out
    assert cli.main(["table", "info", "--n", "5", "--h", "3", "--path", str(tiny.parent)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "available: (n=2, h=3)" in err


def test_shipped_demonstration_table_opens_from_the_default_path():
    if not list(tablestore.shipped_dir().glob("slit-fts_N1_H2.4_s1.zarr")):
        pytest.skip("demonstration table not built (python scripts/build_tables.py --demo)")
    pytest.importorskip("chainslit.hydro.lubrication")
    table = chainslit.open_table(1, 2.4, model="slit-fts")
    listed, ok = tablestore.verify_checksum(table.path)
    assert listed and ok
    assert table.meta["interpolation_error"]["pass"]
    x = np.array([0.5 + 1e-6, 1.2, 1.9 - 1e-3])
    p = np.tile(chainslit.orientation(1.0, 0.3), (3, 1))
    u, om, s = table.response(x, p)
    du, dom, ds = Direct(1, 2.4).response(x, p)
    assert np.abs(s - ds).max() < 1e-4 * chainslit.S_INF and np.abs(u - du).max() < 1e-5


def test_shipped_table_linear_order_is_less_accurate_than_cubic():
    try:
        cubic = chainslit.open_table(2, 4.0, model="slit-fts")
    except TableNotFoundError:
        pytest.skip("shipped N = 2, H = 4 table not built")
    linear = chainslit.open_table(2, 4.0, model="slit-fts", order=1)
    assert linear.path == cubic.path and linear.order == 1
    e_lin, e_cub = _mean_error([linear, cubic], 2, 4.0, Direct(2, 4.0), 24, 0)
    assert e_cub < e_lin < 1e-2


@pytest.mark.parametrize("bad", [0, 2, 4, 3.0, "3", True, None])
def test_bad_order_names_order(tiny, bad):
    with pytest.raises(ValueError, match="order must be one of 1 .* 3"):
        Table(tiny, order=bad)
    with pytest.raises(ValueError, match="order must be one of 1"):
        find_table(2, 3.0, path=tiny, order=bad, **NOLUB)
    with pytest.raises(ValueError, match="order must be one of 1"):
        TableGrid.create(2, 3.0, 6, 6).kernel_geometry(False, bad)


def test_open_table_builds_a_missing_table_on_demand(tmp_path, monkeypatch):
    monkeypatch.setenv("CHAINSLIT_TABLES", str(tmp_path))
    with pytest.raises(TableNotFoundError) as info:
        chainslit.open_table(1, 3.3)
    msg = str(info.value)
    assert "\n" not in msg and "nearest available: (n=1, h=3.5)" in msg
    assert "chainslit tabulate --n 1 --h 3.3" in msg and "build='coarse'" in msg
    table = chainslit.open_table(1, 3.3, build="coarse", progress=False)
    assert (table.n, table.h) == (1, 3.3) and table.path.parent == tmp_path
    coarse = tablebuild.make_grid(1, 3.3, "coarse", table.lubricated)
    assert (table.grid.n_gap, table.grid.n_tilt) == (coarse.n_gap, coarse.n_tilt)
    stamp = (table.path / "zarr.json").stat().st_mtime_ns
    again = chainslit.open_table(1, 3.3, build="default", progress=False)   # exists: as it is
    assert again.path == table.path and (table.path / "zarr.json").stat().st_mtime_ns == stamp
    u, om, s = table.response([1.0], [[0.0, 1.0, 0.0]])
    d = chainslit.chain_response(1, 3.3, 1.0, [0.0, 1.0, 0.0])
    assert abs(s[0, 0, 1] - d.S[0, 1]) < 1e-3 * abs(d.S[0, 1])
    with pytest.raises(ValueError, match="build must be None, 'coarse' or 'default'"):
        chainslit.open_table(1, 3.3, build="fine")


def test_locate_table_names_the_store_find_table_opens(tmp_path):
    """locate_table reads attributes only and names the store find_table (model None) opens:
    for every shipped system, for a built one in a given directory; None where none holds
    the drives asked for, and a bad n is refused by name."""
    from chainslit.tables.table import available_tables, locate_table

    for entry in available_tables()[:12]:
        n, h = int(entry["n"]), float(entry["h"])
        assert locate_table(n, h) == find_table(n, h).path
    tablebuild.build_table(2, 3.0, resolution=TINY, out=tmp_path, scheduler="serial",
                           check_samples=0, progress=False)      # default options: model None
    got = locate_table(2, 3.0, path=tmp_path)
    assert got is not None and got == find_table(2, 3.0, path=tmp_path).path
    assert locate_table(2, 3.0, path=tmp_path, drives=("shear", "poiseuille")) is None
    assert locate_table(2, 3.7, path=tmp_path) is None
    with pytest.raises(ValueError, match="n must be"):
        locate_table(0, 3.0)
