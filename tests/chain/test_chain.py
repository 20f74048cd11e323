"""Rigid chains: symmetries (docs/reduction.md), the 11-function reconstruction, free-space limits."""
import math

import numpy as np
import pytest
from chain_oracles import body_residuals

import chainslit
from chainslit.chain.orient import body_functions, reconstruct

RY = np.diag([-1.0, -1.0, 1.0])
MY = np.diag([1.0, -1.0, 1.0])
MZ = np.diag([1.0, 1.0, -1.0])
MODELS = ("slit-fts", "superposition")


def random_configs(n, h, count, seed):
    """Random (x, p) with the whole chain inside the slit."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        p = rng.normal(size=3)
        p /= np.linalg.norm(p)
        ext = 0.5 * (n - 1) * abs(p[0]) + 0.5
        if h - 2 * ext < 0.02:
            continue
        out.append((rng.uniform(ext + 0.01, h - ext - 0.01), p))
    return out


def rel(a, b):
    return np.abs(np.asarray(a) - np.asarray(b)).max() / max(1.0, np.abs(b).max())


def resp(n, h, x, p, model):
    r = chainslit.chain_response(n, h, x, p, model=model)
    return r.U - np.array([0.0, x, 0.0]), r.Omega, r.S


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("n, h", [(2, 4.0), (3, 2.5), (4, 6.0)])
def test_symmetries_s1_to_s4(model, n, h):
    for x, p in random_configs(n, h, 2, seed=n):
        u, om, s = resp(n, h, x, p, model)
        # S1: chain inversion
        u1, om1, s1 = resp(n, h, x, -p, model)
        assert max(rel(u1, u), rel(om1, om), rel(s1, s)) < 1e-10
        # S2: z-reflection (Omega is a pseudovector)
        u2, om2, s2 = resp(n, h, x, MZ @ p, model)
        assert max(rel(u2, MZ @ u), rel(om2, -MZ @ om), rel(s2, MZ @ s @ MZ)) < 1e-10
        # S3: y-reflection with flow reversal
        u3, om3, s3 = resp(n, h, x, MY @ p, model)
        assert max(rel(u3, -MY @ u), rel(om3, MY @ om), rel(s3, -MY @ s @ MY)) < 1e-10
        # S4: rotation by pi about the midline
        u4, om4, s4 = resp(n, h, h - x, RY @ p, model)
        assert max(rel(u4, RY @ u), rel(om4, RY @ om), rel(s4, RY @ s @ RY)) < 1e-10


@pytest.mark.parametrize("model", (*MODELS, "free"))
@pytest.mark.parametrize("n, h", [(1, 2.0), (2, 4.0), (5, 7.0)])
def test_stresslet_symmetric_traceless(model, n, h):
    for x, p in random_configs(n, h, 2, seed=10 + n):
        s = chainslit.chain_response(n, h, x, p, model=model).S
        assert np.abs(s - s.T).max() < 1e-12 * np.abs(s).max()
        assert abs(np.trace(s)) < 1e-12 * np.abs(s).max()


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("n, h", [(2, 4.0), (4, 3.0), (5, 7.0)])
def test_reconstruction_from_eleven_functions(model, n, h):
    for x, p in random_configs(n, h, 3, seed=20 + n):
        f = body_functions(n, h, x, p[0], model=model)
        u, om, s = reconstruct(f, x, p)
        r = chainslit.chain_response(n, h, x, p, model=model)
        assert rel(u, r.U) < 1e-10 and rel(om, r.Omega) < 1e-10 and rel(s, r.S) < 1e-10
        assert body_residuals(n, h, x, p[0], model=model) < 1e-10


def test_sphere_in_channel_exact_limits():
    """U(H/2) = H/2 e_y exactly; no migration; only S_xy survives (paper Sec. III)."""
    p = chainslit.orientation(0.3, 1.1)
    for h in (1.2, 2.4, 10.0):
        r = chainslit.chain_response(1, h, h / 2, p)
        assert np.abs(r.U - [0.0, h / 2, 0.0]).max() < 1e-12
        for x in (0.5 + 1e-6, 0.55, 0.5 + 0.3 * (h - 1)):
            r = chainslit.chain_response(1, h, x, p)
            assert abs(r.U[0]) < 1e-12 and abs(r.U[2]) < 1e-12
            s = r.S / chainslit.S_INF
            off = s.copy()
            off[0, 1] = off[1, 0] = 0.0
            assert np.abs(off).max() < 1e-10
            assert np.abs(r.Omega[:2]).max() < 1e-12


def test_gap_rate_vanishes_linearly_and_stays_accurate_to_1e10():
    """Normal velocity of the nearest sphere ~ eps (times a slow log), accurate at eps = 1e-10.

    Reference: the same force-/torque-free system solved in 40-digit arithmetic
    (mpmath) with the squeeze terms added to R, i.e. without the Woodbury split.
    """
    import mpmath as mp

    from chainslit.chain.orient import E_A as E_SHEAR
    from chainslit.chain.registry import chain_system
    from chainslit.hydro.rigid import rigid_projection, strain_drive

    n, h = 2, 6.0
    th = math.radians(60)
    p = np.array([math.sin(th), math.cos(th), 0.0])
    rates = []
    for eps in (1e-4, 1e-7, 1e-10):
        x = 0.5 + eps + 0.5 * (n - 1) * p[0]
        r = chainslit.chain_response(n, h, x, p)
        z = r.info["gap_rates"]["sphere 1 lower"]
        rates.append(z / eps)
        if eps == 1e-10:
            res, squeeze, offs, _, _ = chain_system(n, h, x, p)
            mp.mp.dps = 40
            full = mp.matrix(res.tolist())
            for kap, g, _ in squeeze:
                full += mp.mpf(kap) * mp.matrix(np.outer(g, g).tolist())
            pi = mp.matrix(rigid_projection(offs).tolist())
            ve = mp.matrix(strain_drive(offs, E_SHEAR[None]).tolist())
            y = -mp.lu_solve(pi.T * full * pi, pi.T * full * ve)
            g_low = next(g for _, g, lab in squeeze if lab == (0, "lower"))
            z_ref = float((mp.matrix(g_low.tolist()).T * (pi * y + ve))[0])
            assert z == pytest.approx(z_ref, rel=1e-8)
    assert all(0.05 < v < 5 for v in rates)      # linear in eps up to a slow factor
    assert rates[0] > rates[1] > rates[2]        # the log-slow decrease of the prefactor
