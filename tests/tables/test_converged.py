"""Converged tables (chainslit.tables.converged), the lookup preference and xarray access.

Independent truth: the direct slit-multipole engine (the model the correction
brings the table to), the slit-fts table it starts from (which must be worse
against that engine), cubic polynomials for the correction's interpolation,
and the store's own grid for the xarray labels.
"""
import dataclasses
import json

import numpy as np
import pytest

from chainslit.chain.direct import Direct
from chainslit.cli import main as cli
from chainslit.tables import build as tablebuild
from chainslit.tables import converged
from chainslit.tables import store as tablestore
from chainslit.tables.grid import TableGrid
from chainslit.tables.table import Table, find_table

xr = pytest.importorskip("xarray")


def test_correction_interpolation_reproduces_cubics():
    fine = TableGrid.create(2, 4.0, 20, 18)
    coarse = converged.correction_grid(fine, (7, 6))
    sc, cc = coarse.axes()
    sf, cf = fine.axes()
    f = lambda s, c: 1.0 + s ** 3 - 2.0 * s * c ** 2 + 0.5 * c ** 3        # noqa: E731
    vals = f(sc[:, None], cc[None, :])[:, :, None]
    got = converged.interpolate_onto(vals, coarse, fine)[:, :, 0]
    assert np.abs(got - f(sf[:, None], cf[None, :])).max() < 1e-12
    assert coarse.c_end == fine.c_end and coarse.share_floor == fine.share_floor


@pytest.fixture(scope="module")
def pair(tmp_path_factory):
    """A small lubricated n = 2, h = 3 slit-fts table and its converged table (L = 3,
    certified against L = 4: seconds)."""
    out = tmp_path_factory.mktemp("conv")
    rep = tablebuild.build_table(2, 3.0, resolution="gap=16,tilt=12,tile=8", out=out,
                                 scheduler="serial", check_samples=0, progress=False)
    conv = converged.build_converged(2, 3.0, base=rep["path"], L=3, out=out, nodes=(10, 8),
                                     scheduler="serial", certify_table=False, progress=False,
                                     check_samples=40)
    cert = converged.certify(conv["path"], L_ref=4, count=200, near=50, seed=1,
                             scheduler="serial", progress=False)
    return rep["path"], conv["path"], cert


def _samples(n, h, m, seed):
    rng = np.random.default_rng(seed)
    p = rng.normal(size=(m, 3))
    p /= np.linalg.norm(p, axis=1)[:, None]
    p[:, 0] *= 0.5
    p /= np.linalg.norm(p, axis=1)[:, None]
    ext = 0.5 + 0.5 * (n - 1) * np.abs(p[:, 0])
    x = rng.uniform(ext + 0.05, h - ext - 0.05)
    return x, p


def test_correction_brings_the_table_to_the_multipole_model(pair):
    """Against direct slit-multipole L = 3 the converged table is closer than its slit-fts base
    (here ~5x: the base differs by the FTS truncation, the converged table by interpolation)."""
    fts, conv, _ = pair
    x, p = _samples(2, 3.0, 12, 3)
    ref = Direct(2, 3.0, "slit-multipole", L=3).response(x, p)
    err = {}
    for name, path in (("fts", fts), ("conv", conv)):
        got = Table(path).response(x, p)
        err[name] = max(np.abs(got[k] - ref[k]).max() for k in range(3))
    assert err["conv"] < 0.3 * err["fts"]


def test_store_records_the_construction_and_the_certificate(pair):
    fts, conv, cert = pair
    attrs = tablestore.read_attrs(conv, consolidated=True)
    cons = attrs["construction"]
    assert cons["method"] == converged.METHOD and cons["L"] == 3
    assert cons["base"]["sha256"] == tablestore.checksum(fts)
    assert attrs["model"] == "slit-multipole" and attrs["options"] == {"L": 3}
    stored = attrs["certificate"]
    assert stored["errors"] == cert["errors"] and stored["reference"]["L"] == 4
    assert stored["samples"] == {"count": 200, "near_contact": 50, "seed": 1,
                                 "gap_ranges": [[1e-3, "midplane"], [1e-6, 1e-3]]}
    assert set(stored["errors"]) == {"U'", "Omega", "S"}
    assert stored["met"] == all(stored["errors"][k] <= stored["targets"][k] for k in stored["targets"])
    entry = next(e for e in json.loads((conv.parent / "manifest.json").read_text())["tables"]
                 if e["name"] == conv.name)
    assert entry["certificate"]["errors"] == cert["errors"]


def test_converged_store_carries_its_own_interpolation_error(pair, capsys):
    """The grid's part of the error, measured against the table's own model (slit-multipole
    L = 3), bounds the table's error at new random configurations (within 2x: 40 samples)."""
    from chainslit.tables.check import components

    _, conv, _ = pair
    err = tablestore.read_attrs(conv, consolidated=True)["interpolation_error"]
    assert err["samples"] >= 40 and "certificate" in err["role"]
    entry = next(e for e in json.loads((conv.parent / "manifest.json").read_text())["tables"]
                 if e["name"] == conv.name)
    assert entry["max_error"] == err["summary"]
    x, p = _samples(2, 3.0, 12, 5)
    ref = components(x, *Direct(2, 3.0, "slit-multipole", L=3).response(x, p))
    got = components(x, *Table(conv).response(x, p))
    worst = (np.abs(got - ref) / np.array(err["scales"])).max()
    assert worst <= 2 * err["bands"]["gap >= 1e-3"]["max"]
    again = converged.interpolation_error(conv, 40, write=False, progress=False)
    assert again["summary"] == err["summary"]


def test_certificate_samples_cover_the_gap_ranges():
    x, p, gap = converged.sample_certificate(3, 4.0, 200, 50, 0, 1.0)
    ext = 0.5 + np.abs(p[:, 0])
    assert np.allclose(np.minimum(x - ext, 4.0 - x - ext), gap)
    assert gap[:200].min() >= 1e-3 and np.all(gap[:200] <= 2.0 - ext[:200] + 1e-12)
    assert gap[200:].min() >= 1e-6 and gap[200:].max() <= 1e-3
    assert ((x > 2.0)[200:]).mean() > 0.2 and ((x < 2.0)[200:]).mean() > 0.2   # both walls


def test_table_check_remeasures_the_certificate(pair, capsys):
    _, conv, cert = pair
    with pytest.raises(ValueError, match="count and near"):
        converged.certify(conv, L_ref=4, count=100, near=50, write=False)
    again = converged.certify(conv, L_ref=4, count=200, near=50, seed=1, write=False, cache=False,
                              progress=False)
    assert again["errors"] == pytest.approx(cert["errors"], rel=1e-9)
    rc = cli.main(["table", "info", str(conv)])
    assert rc == 0
    out = capsys.readouterr().out
    assert "fts+multipole-correction" in out and "certificate vs slit-multipole L=4" in out


def test_open_table_prefers_the_converged_table(pair):
    fts, conv, _ = pair
    assert find_table(2, 3.0, path=conv.parent).path == conv
    assert find_table(2, 3.0, path=conv.parent, model="slit-fts").path == fts
    assert find_table(2, 3.0, path=conv.parent, model="slit-multipole", L=3).path == conv
    with pytest.raises(ValueError, match="L"):          # options alone are slit-fts options
        find_table(2, 3.0, path=conv.parent, L=3)


def test_every_shipped_converged_store_carries_both_measurements():
    """Certificate and interpolation error (against the table's own L, 1000 samples) for each
    converged store of the manifest; the manifest matches the stores' attributes."""
    shipped = tablestore.shipped_dir()
    entries = [e for e in tablestore.read_manifest(shipped).get("tables", [])
               if e.get("construction") == converged.METHOD]
    assert len(entries) >= 41
    for e in entries:
        attrs = tablestore.read_attrs(shipped / e["name"], consolidated=True)
        err = attrs["interpolation_error"]
        assert err["samples"] >= 1000 and e["max_error"] == err["summary"], e["name"]
        assert e["certificate"]["errors"] == attrs["certificate"]["errors"], e["name"]


def test_shipped_converged_stores_use_the_orders_of_their_slit():
    """Each shipped converged store is built at the correction order of its (N, H) and
    certified against that reference order (the narrow-slit spheres at the raised orders)."""
    shipped = tablestore.shipped_dir()
    entries = [e for e in tablestore.read_manifest(shipped).get("tables", [])
               if e.get("construction") == converged.METHOD]
    for e in entries:
        L, L_ref = converged.orders(e["n"], float(e["h"]))
        assert e["options"]["L"] == L and e["certificate"]["reference_L"] == L_ref, e["name"]
    narrow = [e for e in entries if e["n"] == 1 and float(e["h"]) <= 1.1]
    assert len(narrow) == 2 and all(e["options"]["L"] > converged.TABLE_ORDER[1] for e in narrow)


def test_every_shipped_certificate_meets_the_targets_of_its_chain():
    """The stored errors are within converged.targets(n) for every shipped converged store,
    and so is the reference's own change from L_ref - 1."""
    shipped = tablestore.shipped_dir()
    entries = [e for e in tablestore.read_manifest(shipped).get("tables", [])
               if e.get("construction") == converged.METHOD]
    assert len(entries) >= 41
    for e in entries:
        cert, goal = e["certificate"], converged.targets(e["n"])
        assert cert["targets"] == goal and cert["met"], e["name"]
        assert all(cert["errors"][k] <= goal[k] for k in goal), e["name"]
        assert all(cert["reference_change"][k] <= goal[k] for k in goal), e["name"]


def test_shipped_default_lookup_is_converged_where_one_ships():
    table = find_table(2, 4.0)
    assert table.model == "slit-multipole" and table.meta["construction"]["method"] == converged.METHOD
    assert table.meta["certificate"]["met"]


def test_a_shipped_store_opens_in_xarray_with_labelled_axes():
    table = find_table(5, 7.0, model="slit-fts")
    ds = xr.open_zarr(table.path)
    assert ds["values"].dims == ("gap", "tilt", "function")
    s, chi = table.grid.axes()
    np.testing.assert_array_equal(ds["gap"].values, s)
    np.testing.assert_array_equal(ds["tilt"].values, chi)
    assert list(ds["function"].values) == table.meta["stored_functions"]
    for name in ("c", "x", "eps"):
        assert name in ds.coords and "units" in ds[name].attrs
    x_nodes, c_nodes, _ = table.grid.nodes()
    # stored when the table was built; the transcendental functions of another CPU may differ
    # in the last bit, so the node heights are compared to rounding, not bitwise
    np.testing.assert_allclose(ds["x"].values, x_nodes, rtol=4e-15, atol=0)
    got = ds["values"].sel(function="s12").values
    np.testing.assert_array_equal(got, table.values[:, :, table.meta["stored_functions"].index("s12")])


def test_bad_base_is_refused(pair, tmp_path):
    _, conv, _ = pair
    with pytest.raises(ValueError, match="base"):
        converged.build_converged(2, 3.0, base=conv, out=tmp_path, scheduler="serial",
                                  certify_table=False, progress=False)
    assert dataclasses.is_dataclass(converged.correction_grid(Table(conv).grid))
