"""Wall contact forces (chainslit.contacts, chainslit.dynamics.contact_dynamics and
contact_kernel): the models as data, the geometry of the generalized force, the compiled
lab-frame mobility fields against the Python ones, closed-form rest gaps, the hard core's
complementarity problem, and orbits and ensembles with contact.
"""
import math

import numpy as np
import pytest

import chainslit
from chainslit import contacts as ct
from chainslit.dynamics import contact_kernel as ck
from chainslit.dynamics.contact_dynamics import ContactSource, contact_statistics
from chainslit.tables.mobility_tables import spline_fields

P0 = chainslit.orientation(math.radians(85), math.radians(80))
"""A start of the N = 3, H = 4.5 chain at x0 = 0.8 whose contact-free orbit comes within
4e-4 d of the lower wall (eps_min 3.96e-4)."""


@pytest.fixture(scope="module")
def trimer():
    return chainslit.open_table(3, 4.5)


@pytest.fixture(scope="module")
def sphere():
    return chainslit.open_table(1, 2.4)


def test_models_are_data_and_refuse_bad_parameters():
    assert ct.check_contact(None) is ct.NONE and not ct.NONE.active
    assert ct.parse("hardcore:delta=1e-3") == ct.HardCore(1e-3)
    assert ct.parse("repulsion:strength=10,debye_length=0.01") == ct.Repulsion(10.0, 0.01)
    assert ct.parse("none") == ct.NoContact()
    for bad, match in ((lambda: ct.HardCore(0.0), "delta must be a positive"),
                       (lambda: ct.HardCore(0.6), "delta must be < 0.5"),
                       (lambda: ct.Repulsion(-1.0, 0.1), "strength must be a positive"),
                       (lambda: ct.Repulsion(1.0, math.nan), "debye_length must be a positive"),
                       (lambda: ct.check_contact("hardcore"), "contact must be"),
                       (lambda: ct.parse("sticky"), "--contact must be"),
                       (lambda: ct.parse("hardcore:delta"), "not name=number")):
        with pytest.raises(ValueError, match=match):
            bad()
    assert ct.Repulsion(2.0, 0.1).describe()["units"]["debye_length"] == "d"


def test_generalized_force_gives_the_gap_rate():
    """G . (U, Omega) is the rate of the sphere's gap: against a central difference of the
    gap under the rigid motion (x + U_x dt, p + Omega x p dt)."""
    rng = np.random.default_rng(3)
    n, h = 4, 6.0
    for _ in range(5):
        p = rng.normal(size=3)
        p /= np.linalg.norm(p)
        x = 3.0
        v = rng.normal(size=6)
        dt = 1e-6
        lo1, up1 = ct.wall_gaps(n, h, x + v[0] * dt, p + np.cross(v[3:], p) * dt)
        lo0, up0 = ct.wall_gaps(n, h, x - v[0] * dt, p - np.cross(v[3:], p) * dt)
        for k in range(n):
            assert ct.generalized(n, p, k, False) @ v == pytest.approx(
                (lo1[k] - lo0[k]) / (2 * dt), rel=1e-7, abs=1e-9)
            assert ct.generalized(n, p, k, True) @ v == pytest.approx(
                (up1[k] - up0[k]) / (2 * dt), rel=1e-7, abs=1e-9)


def test_compiled_lab_fields_equal_the_python_ones(trimer):
    """M and S_F of the compiled kernel against chainslit.tables.mobility_tables.spline_fields
    (numpy, chainslit.chain.rigid_mobility's transforms), on both halves of the slit."""
    mob_t = ContactSource(trimer, ct.HardCore(1e-3)).mobility
    rng = np.random.default_rng(7)
    for _ in range(20):
        p = rng.normal(size=3)
        p /= np.linalg.norm(p)
        x = rng.uniform(0.5 + abs(p[0]) + 1e-3, 4.0 - abs(p[0]) - 1e-3)
        f = np.empty(mob_t.full_coef.shape[2])
        mob, sf = np.empty(36), np.empty(54)
        assert ck.lab_fields(x, *p, mob_t.full_coef, mob_t.geom, f, mob, sf) <= 1
        m_ref, s_ref = spline_fields(3, 4.5, mob_t.full_coef, mob_t.geom, np.array([x]),
                                     p.reshape(1, 3))
        assert np.abs(mob.reshape(6, 6) - m_ref[0]).max() < 1e-14
        assert np.abs(sf.reshape(3, 3, 6) - s_ref[0]).max() < 1e-13


@pytest.mark.parametrize("compiled", [True, False])
def test_repulsion_holds_a_pushed_sphere_at_the_closed_form_gap(sphere, compiled):
    """A sphere in shear pushed towards the lower wall by a constant force F comes to rest
    in x where strength exp(-gap / debye_length) = F (the upper wall's repulsion is e^-70
    smaller): gap = debye_length ln(strength / F).  The approach is exponential at the rate
    M_xx F / debye_length, about 0.3 gammadot here: by t = 120 it has settled to round-off."""
    rep = ct.Repulsion(strength=5.0, debye_length=0.02)
    src = ContactSource(sphere, rep, external=[-1.0, 0, 0, 0, 0, 0])
    if not compiled:
        src.kernel = None
    orbit = chainslit.replay(src, 1.0, [1.0, 0.0, 0.0], 120.0)
    assert orbit.status == "t_end"
    gap = orbit.r[-1, 0] - 0.5
    assert gap == pytest.approx(rep.rest_gap(1.0), rel=1e-7)
    assert abs(orbit.U[-1, 0]) < 1e-10


def test_hardcore_holds_a_pushed_sphere_at_delta_with_the_balancing_force(sphere):
    src = ContactSource(sphere, ct.HardCore(1e-3), external=[-2.0, 0, 0, 0, 0, 0])
    orbit = chainslit.replay(src, 1.0, [1.0, 0.0, 0.0], 60.0)
    gap = orbit.r[-1, 0] - 0.5
    assert 1e-3 * (1 - 1e-5) < gap <= 1e-3 * (1 + 1e-9)
    st = contact_statistics(orbit, src)
    assert st["max_force"] == pytest.approx(2.0, rel=1e-6)     # the wall takes the load
    assert 0 < st["fraction"] < 1


def test_two_constraint_complementarity():
    """A chain squeezed against both walls: both multipliers positive and both gap rates
    zero; with the flow opening one gap, only the other constraint acts; compiled and Python
    solvers agree."""
    rng = np.random.default_rng(11)
    a = rng.normal(size=(6, 6))
    mob = a @ a.T + 0.1 * np.eye(6)
    p = np.array([0.6, 0.8, 0.0])
    g_lo, g_up = ct.generalized(3, p, 0, False), ct.generalized(3, p, 2, True)
    cons = [(g_lo, 1e-3), (g_up, 1e-3)]
    for v in (-(g_lo + g_up) * 2.0, -g_lo + 3.0 * g_up, rng.normal(size=6)):
        lam = ct.hardcore_multipliers(mob, v, cons)
        rates = np.array([g_lo, g_up]) @ (v + mob @ (lam[0] * g_lo + lam[1] * g_up))
        assert np.all(lam >= 0) and np.all(rates >= -1e-12)
        assert np.allclose(lam * rates, 0.0, atol=1e-12)
        lam_c = np.zeros(2)
        assert ck._hardcore(mob.ravel(), v, np.stack([g_lo, g_up]), 2, lam_c)
        assert np.allclose(lam_c, lam, rtol=1e-10, atol=1e-14)
    lam = ct.hardcore_multipliers(mob, -(g_lo + g_up) * 2.0, cons)
    assert np.all(lam > 0)


def test_orbit_with_contact(trimer):
    """delta below the orbit's smallest gap: the orbit of the compiled contact kernel is the
    contact-free orbit to the bit.  delta = 1e-3 above it: the gap never falls below delta,
    the contact lasts a small share of the time, the orbit no longer closes (the contact is
    irreversible: the closure error grows by orders of magnitude) and the compiled and Python
    paths agree."""
    free = chainslit.replay(trimer, 0.8, P0, 200.0, periods=3.0)
    same = chainslit.replay(trimer, 0.8, P0, 200.0, periods=3.0, contact=ct.HardCore(1e-4))
    assert np.array_equal(free.r, same.r) and np.array_equal(free.S, same.S)
    src = ContactSource(trimer, ct.HardCore(1e-3))
    hit = chainslit.replay(src, 0.8, P0, 200.0, periods=3.0)
    assert hit.eps_min > 1e-3 * (1 - 1e-5) and free.eps_min < 4e-4
    st = contact_statistics(hit, src)
    assert 0 < st["fraction"] < 0.05 and st["max_force"] > 0
    assert hit.closure_error > 100 * free.closure_error
    src.kernel = None
    slow = chainslit.replay(src, 0.8, P0, 200.0, periods=3.0)
    assert slow.period == pytest.approx(hit.period, rel=1e-6)
    assert slow.eps_min == pytest.approx(hit.eps_min, rel=1e-6)
    with pytest.raises(ValueError, match="x0: the chain's gap"):
        chainslit.replay(trimer, 1.0 + 0.5 + 2e-4, [1.0, 0.0, 0.0], 10.0,
                         contact=ct.HardCore(1e-3))


def test_startup_with_contact(trimer):
    """A hard core below every kept trajectory's smallest gap changes nothing; one of 1e-2 d
    keeps every trajectory (no gap below the drop rule's 1e-5) and records the model."""
    a = chainslit.startup(trimer, 512, 100.0, seed=2, n_times=101)
    b = chainslit.startup(trimer, 512, 100.0, seed=2, n_times=101, contact=ct.HardCore(1e-12))
    assert np.array_equal(a.Sxy, b.Sxy) and a.kept == b.kept
    c = chainslit.startup(trimer, 512, 100.0, seed=2, n_times=101, contact=ct.HardCore(1e-2))
    assert c.kept == 512 and not c.excluded.get("eps_min <= 1e-05")
    assert c.info["contact"] == {"contact": "HardCore", "delta": 0.01, "units": "d"}
    assert np.all(np.isfinite(c.Sxy))


def test_factor_apply_is_the_mobility_times_a_force():
    """chainslit.tables.kernel.factor_apply (M F from the Brownian step's Cholesky factors)
    against the lab-frame M of mobility_point, on both halves of the slit."""
    from chainslit.tables.kernel import (
        FACTOR_SIZE,
        MOB_OUT,
        _factors,
        _fold,
        _interpolate,
        factor_apply,
        mobility_point,
    )

    mob_t = chainslit.open_mobility(3, 4.5)
    rng = np.random.default_rng(5)
    for _ in range(10):
        p = rng.normal(size=3)
        p /= np.linalg.norm(p)
        x = rng.uniform(0.5 + abs(p[0]) + 1e-2, 4.0 - abs(p[0]) - 1e-2)
        out = np.empty(MOB_OUT)
        mobility_point(x, *p, mob_t.coef, mob_t.geom, out)
        _, flip, c, eps, qy, qz = _fold(x, *p, mob_t.geom)
        f = np.empty(mob_t.coef.shape[2])
        _interpolate(eps, c, mob_t.coef, mob_t.geom, f)
        fac = np.empty(FACTOR_SIZE)
        _factors(f, eps, c, flip, qy, qz, mob_t.geom, fac)
        force = rng.normal(size=6)
        got = np.empty(6)
        factor_apply(fac, force, got)
        want = out[:36].reshape(6, 6) @ force
        assert np.allclose(got, want, rtol=1e-10, atol=1e-13 * np.abs(want).max())


def _height_errors(r):
    """Standard errors of the height density from the scatter over the batches."""
    cnt = r.batch_height
    frac = cnt / cnt.sum(axis=1, keepdims=True)
    return frac.std(axis=0, ddof=1) / math.sqrt(len(cnt)) * cnt.shape[1]


def test_brownian_equilibrium_holds_the_boltzmann_factor_of_the_repulsion(sphere):
    """Pe = 0, a sphere (H = 2.4 d) with Repulsion(3 kT / lambda, lambda = 0.1 d): the
    steady height density is exp(-U / kT) normalised, U = strength lambda (exp(-g / lambda)
    + exp(-g' / lambda)) the repulsion's potential, bin by bin within 4 standard errors; a
    uniform density (no repulsion) misses the near-wall bins by far more."""
    from chainslit.dynamics.brownian_runs import thermal_energy

    kt, lam, h = thermal_energy(1, 0.0), 0.1, 2.4
    rep = ct.Repulsion(3.0 * kt / lam, lam)
    r = chainslit.brownian(sphere, 0.0, 1024, 8.0, seed=4, contact=rep, progress=False)
    assert r.info["contact"]["contact"] == "Repulsion"
    edges, dens = r.height
    xe = edges * h
    xs = np.linspace(0.5, h - 0.5, 100001)
    w = np.exp(-rep.strength * lam * (np.exp(-(xs - 0.5) / lam) + np.exp(-(h - xs - 0.5) / lam))
               / kt)
    z_norm = np.trapezoid(w, xs)
    se = _height_errors(r)
    far = 0.0
    for k in range(len(dens)):
        m = (xs >= xe[k]) & (xs <= xe[k + 1])
        if m.sum() < 2:
            continue
        pred = np.trapezoid(w[m], xs[m]) / z_norm * h / (xe[k + 1] - xe[k])
        assert abs(dens[k] - pred) < 4 * se[k] + 1e-9, (xe[k], dens[k], pred)
        uniform = h / (h - 1.0) * (min(xe[k + 1], h - 0.5) - max(xe[k], 0.5)) / (xe[k + 1] -
                                                                                 xe[k])
        far = max(far, abs(dens[k] - uniform) / max(se[k], 1e-12))
    assert far > 20


def test_brownian_hard_core_excludes_gaps_below_delta(sphere):
    """Pe = 0 with HardCore(0.12): the starts and the steady heights keep the sphere 0.12 d
    off both walls, and inside that the density is uniform (the hard core only excludes)."""
    r = chainslit.brownian(sphere, 0.0, 512, 4.0, seed=6, contact=ct.HardCore(0.12),
                           progress=False)
    edges, dens = r.height
    x = 0.5 * (edges[1:] + edges[:-1]) * 2.4
    dx = (edges[1] - edges[0]) * 2.4
    assert np.all(dens[(x + 0.5 * dx) < 0.62] == 0) and np.all(dens[(x - 0.5 * dx) > 1.78] == 0)
    inner = (x - 0.5 * dx > 0.62) & (x + 0.5 * dx < 1.78)
    se = _height_errors(r)
    uniform = 2.4 / (2.4 - 1.24)
    assert np.all(np.abs(dens[inner] - uniform) < 4 * se[inner] + 1e-9)
    with pytest.raises(ValueError, match="initial: a configuration"):
        chainslit.brownian(sphere, 0.0, 2, 1.0, contact=ct.HardCore(0.12),
                           initial=(np.array([0.55, 1.2]), np.tile([1.0, 0.0, 0.0], (2, 1))))
