"""Mobility tables: exact at the nodes, symmetric, consistent kernels, measured error."""
import math

import numpy as np
import pytest

from chainslit.chain import rigid_mobility as mb
from chainslit.tables import mobility_tables as tm
from chainslit.tables.mobility_tables import FLIP6, open_mobility


@pytest.fixture(scope="module")
def dimer():
    """The shipped converged mobility table of N = 2, H = 2.4 (H/(Nd) = 1.2)."""
    return open_mobility(2, 2.4)


def test_nodes_reproduce_the_engine(dimer):
    """At grid nodes the spline interpolates: table M equals the engine for several azimuths
    (the reduction and the gap scaling of the contact row are exact).  The bound is the
    round-off of the node's gap recomputed from its height (a gap of 1e-10 from x ~ 1 keeps
    six digits) and of its spline coordinates."""
    x, c, eps = dimer.grid.nodes()
    rng = np.random.default_rng(1)
    for i, j in ((0, 3), (5, 10), (len(x) - 1, 0), (12, len(c) - 1)):
        s = math.sqrt(1 - c[j] ** 2)
        psi = rng.uniform(-math.pi, math.pi)
        p = np.array([c[j], s * math.cos(psi), s * math.sin(psi)])
        m_tab = dimer.evaluate([x[i, j]], p[None])[0][0]
        m_ref = mb.mobility(2, 2.4, x[i, j], p, dimer.model, **dimer.options)[0]
        assert np.abs(m_tab - m_ref).max() <= 1e-7 * np.abs(m_ref).max()


def test_kernel_matches_python_path_and_symmetries(dimer):
    rng = np.random.default_rng(2)
    p = rng.normal(size=(20, 3))
    p /= np.linalg.norm(p, axis=1)[:, None]
    ext = 0.5 + 0.5 * np.abs(p[:, 0])
    x = rng.uniform(ext + 1e-3, 2.4 - ext - 1e-3)
    m, d, b, _, st = dimer.evaluate(x, p)
    assert (st <= 1).all()
    m2, _ = tm.spline_fields(2, 2.4, dimer.full_coef, dimer.geom, x, p)
    assert np.abs(m - m2).max() < 1e-13
    # S4: rotation by pi about the midline; S1: p -> -p is the same chain
    mf, df, bf, _, _ = dimer.evaluate(2.4 - x, p * FLIP6[:3])
    g = FLIP6
    assert np.abs(mf - m * g[None, :, None] * g[None, None, :]).max() < 1e-12
    assert np.abs(df - d * g[None, :]).max() < 1e-12
    g3 = g[:3]
    assert np.abs(bf - b * g3[None, :, None] * g3[None, None, :]).max() < 1e-12
    mn, dn, bn, _, _ = dimer.evaluate(x, -p)
    assert np.abs(mn - m).max() < 1e-12 and np.abs(dn - d).max() < 1e-12
    assert np.all(np.linalg.eigvalsh(m) > 0)


def test_measured_error_against_the_engine(dimer):
    """A fresh measurement (other seed) of the table against its model: M to 1e-3 of the
    free chain's mobility, the contact-normal mobility to 1e-2 relative down to gaps of
    1e-6, the drift and the Brownian stress field to 1e-2 (spline derivatives)."""
    err = tm.measure_errors(dimer, count=24, seed=9, fd_count=4)
    assert err["mobility_max"] < 1e-3
    assert err["normal_mobility_max_rel"] < 1e-2
    assert err["drift_translation_max"] < 1e-2
    assert err["drift_rotation_max"] < 1e-2
    assert err["brownian_stress_max"] < 1e-2


def test_missing_table_names_the_way_out():
    with pytest.raises(FileNotFoundError, match="chainslit tabulate --mobility"):
        open_mobility(2, 5.123)


def test_small_build_resumes_and_is_complete(tmp_path):
    """A tiny slit-fts build: every tile computed, derived fields written, store complete;
    a second call computes nothing."""
    rep = tm.build_mobility(1, 2.0, model="slit-fts", resolution="tiny", out=tmp_path,
                            scheduler="serial", progress=False, check_samples=8)
    assert rep["computed"] and rep["errors"]["mobility_max"] < 1e-2
    again = tm.build_mobility(1, 2.0, model="slit-fts", resolution="tiny", out=tmp_path,
                              scheduler="serial", progress=False, check_samples=8)
    assert again["computed"] == []
    t = tm.MobilityTable(rep["path"])
    assert t.derived is not None and np.isfinite(t.derived).all()
    with pytest.raises(ValueError, match="jammed"):
        tm.build_mobility(3, 2.5, out=tmp_path, scheduler="serial", progress=False)


def test_certificate_against_a_higher_order():
    """The certificate machinery on a sphere table (few samples): errors against
    slit-multipole at L = 12 below the target, the reference's own change reported."""
    cert = tm.certify(open_mobility(1, 2.4).path, count=6, near=2, write=False)
    assert cert["reference"]["L"] == 12
    assert cert["errors"]["M"] < 1e-3 and cert["met"]
    assert cert["reference"]["change_from_L_minus_1"]["M"] < 1e-3
