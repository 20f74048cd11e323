"""Mobility of a rigid chain: closed forms, symmetry reduction, SPD, wall limits, divergences."""
import math

import numpy as np
import pytest
from chain_oracles import body_residual

from chainslit.chain import rigid_mobility as mb
from chainslit.hydro.lubrication import xa_brenner


def _unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def test_free_sphere_is_stokes():
    """Free sphere (a = d/2): M_tt = 1/(6 pi eta a) = 1/(3 pi), M_rr = 1/(8 pi eta a^3) = 1/pi."""
    m, sf = mb.mobility(1, math.inf, 0.0, [0.0, 0.0, 1.0], "free")
    assert np.allclose(m[:3, :3], np.eye(3) / (3 * math.pi), rtol=0, atol=1e-14)
    assert np.allclose(m[3:, 3:], np.eye(3) / math.pi, rtol=0, atol=1e-14)
    assert np.abs(m[:3, 3:]).max() < 1e-14
    assert np.abs(sf).max() < 1e-14          # a force or torque on a sphere makes no stresslet


@pytest.mark.parametrize("n,h,x,model,opts", [
    (2, 3.0, 1.1, "slit-fts", {}), (3, 6.0, 1.9, "slit-fts", {}),
    (2, 4.0, 0.9, "slit-multipole", {"L": 3}), (4, 5.0, 2.6, "slit-fts", {})])
def test_symmetric_positive_definite(n, h, x, model, opts):
    p = _unit([0.3, 0.5, 0.7])
    m, _ = mb.mobility(n, h, x, p, model, **opts)
    assert np.abs(m - m.T).max() < 1e-13 * np.abs(m).max()
    assert np.linalg.eigvalsh(m).min() > 0


@pytest.mark.parametrize("n,h,x,c", [(1, 3.0, 1.1, 0.4), (3, 6.0, 2.0, 0.3), (2, 3.0, 1.0, 0.8),
                                     (3, 4.5, 0.5 + 1e-6 + 0.2, 0.2)])
def test_reduction_reconstructs_any_azimuth(n, h, x, c):
    """The 27 body functions at (x, c) give M and S_F at every azimuth psi (to 1e-10)."""
    f = mb.body_fields(n, h, x, c)
    assert body_residual(n, h, x, c) < 1e-12
    s = math.sqrt(1 - c * c)
    for psi in (-2.5, -0.4, 0.9, 2.2):
        p = np.array([c, s * math.cos(psi), s * math.sin(psi)])
        m, sf = mb.mobility(n, h, x, p)
        m2 = mb.mobility_to_lab(n, f[:12], p)
        sf2 = mb.stresslet_force_to_lab(f[12:], p)
        assert np.abs(m - m2).max() <= 1e-10 * np.abs(m).max()
        assert np.abs(sf - sf2).max() <= 1e-10 * np.abs(sf).max()


@pytest.mark.parametrize("h_over_a", [1.5, 2.0, 4.0])
def test_sphere_normal_mobility_is_brenner(h_over_a):
    """A sphere near one wall (the other 1000 d away): M_xx 6 pi eta a = 1/X^A (Brenner 1961),
    to the multipole method's accuracy at L = 10 plus the far wall's O(a/H) effect."""
    a = 0.5
    x = h_over_a * a
    m, _ = mb.mobility(1, 1000.0, x, [0.0, 0.0, 1.0], "slit-multipole", L=10)
    assert m[0, 0] * 6 * math.pi * a == pytest.approx(1.0 / xa_brenner(h_over_a - 1.0), rel=2e-3)


def test_normal_mobility_vanishes_like_the_gap():
    """The lowest sphere's contact-point normal mobility m_aa ~ gap (squeeze), the other
    entries stay finite: m_aa/eps -> 2/(3 pi) (1/(6 pi eta a^2) with a = 1/2) for a sphere."""
    vals = []
    for eps in (1e-4, 1e-6, 1e-8):
        f = mb.body_fields(1, 3.0, 0.5 + eps, 0.5)
        vals.append(f[0] / eps)
    assert vals[-1] == pytest.approx(2 / (3 * math.pi), rel=2e-2)
    assert abs(vals[-1] - vals[-2]) < abs(vals[-2] - vals[-3])


def test_divergence_rotation_about_the_normal_is_exact():
    """The exact x-rotation term of divergence_from equals central differences of the engine."""
    n, h, x = 2, 3.0, 1.2
    p = _unit([0.4, 0.5, 0.6])
    _m0, _sf0, d, b = mb.divergences(n, h, x, p)
    step = 1e-5
    dx = 1e-5
    mp, sp = mb.mobility(n, h, x + dx, p)
    mm, sm = mb.mobility(n, h, x - dx, p)
    ref = (mp[:, 0] - mm[:, 0]) / (2 * dx)
    refb = (sp[..., 0] - sm[..., 0]) / (2 * dx)
    for k in range(3):
        ax = np.eye(3)[k]
        mp, sp = mb.mobility(n, h, x, mb.rotation(ax, step) @ p)
        mm, sm = mb.mobility(n, h, x, mb.rotation(ax, -step) @ p)
        ref += (mp[:, 3 + k] - mm[:, 3 + k]) / (2 * step)
        refb += (sp[..., 3 + k] - sm[..., 3 + k]) / (2 * step)
    assert np.abs(d - ref).max() < 1e-6 * np.abs(ref).max()
    assert np.abs(b - refb).max() < 1e-6 * np.abs(refb).max()


def test_free_chain_brownian_stress_is_axisymmetric():
    """Free space: B(p) = beta (pp - I/3) (docs/brownian.md), and no thermal drift."""
    for p in (_unit([0.2, 0.5, 0.8]), _unit([0.9, -0.1, 0.3])):
        _, _, d, b = mb.divergences(3, math.inf, 0.0, p, "free")
        q = np.outer(p, p) - np.eye(3) / 3
        beta = (q * b).sum() / (q * q).sum()
        assert np.abs(b - beta * q).max() < 1e-7 * abs(beta)
        assert np.abs(d).max() < 1e-7
