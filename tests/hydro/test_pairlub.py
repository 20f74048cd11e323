"""Touching-doublet near field (chainslit.hydro.pairlub) against exact published results.

Published values used (a = sphere radius, eta = 1):

* Stimson & Jeffery, Proc. R. Soc. A 111:110 (1926): two touching spheres
  translating along their line of centres, drag per sphere 6 pi a * 0.6451.
* Nir & Acrivos, J. Fluid Mech. 59:209 (1973), Table 2 (friction of the
  touching equal doublet in units of pi eta a, pi eta a^3), as transcribed in a
  public Brownian-dynamics utility: broadside 8.691, axial 8.691 - 0.951,
  rotation about a perpendicular axis 29.92, about the axis 29.92 - 15.50.
* Axial rotation: X^C_11 + X^C_12 = (3/4) zeta(3) at contact (Jeffrey & Onishi
  1984 closed form; Townsend 2018 eqs. 26-27).
"""
import math

import numpy as np
import pytest
from hydro_oracles import singular_parts
from scipy.special import zeta

from chainslit.chain.orient import E_A as E_SHEAR
from chainslit.hydro import pairlub
from chainslit.hydro.fts import SYM5, rpy_pair_block, self_block, to_sym5
from chainslit.hydro.grand_mobility import grand_mobility
from chainslit.hydro.rigid import solve_rigid

A = 0.5
PI = math.pi


@pytest.fixture(scope="module")
def r_exact():
    return pairlub.doublet_resistance_exact(A)


@pytest.fixture(scope="module")
def r_fts():
    return pairlub.doublet_resistance_fts(A)


def _random_rotation(rng):
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def _free_doublet_in_strain(res, e):
    """Force/torque-free doublet (body frame) in ambient strain e: (Y (6,), particle S (3,3))."""
    v_e = -to_sym5(e)
    y = -np.linalg.solve(res[:6, :6], res[:6, 6:] @ v_e)
    s5 = res[6:, :6] @ y + res[6:, 6:] @ v_e
    return y, -np.einsum("c,cij->ij", s5, SYM5)


def test_axial_drag_matches_stimson_jeffery(r_exact):
    per_sphere = r_exact[0, 0] / (2 * 6 * PI * A)
    assert per_sphere == pytest.approx(0.6451, rel=5e-3)
    assert abs(per_sphere - 0.6451) < 2e-4          # measured 0.64514


def test_broadside_drag_matches_nir_acrivos(r_exact):
    per_sphere = r_exact[1, 1] / (2 * 6 * PI * A)
    assert r_exact[2, 2] == pytest.approx(r_exact[1, 1], rel=1e-12)
    assert per_sphere == pytest.approx(8.691 / 12, rel=1e-3)   # measured 0.72466 vs 0.72425
    assert r_exact[0, 0] / (PI * A) == pytest.approx(8.691 - 0.951, rel=1e-3)


def test_axial_rotation_matches_zeta3_and_nir_acrivos(r_exact):
    per_sphere = r_exact[3, 3] / (2 * 8 * PI * A**3)
    assert per_sphere == pytest.approx(0.75 * float(zeta(3.0)), rel=1e-12)
    assert per_sphere == pytest.approx(0.9015, abs=1e-4)
    assert r_exact[3, 3] / (PI * A**3) == pytest.approx(29.92 - 15.50, rel=1e-3)


def test_perpendicular_rotation_matches_nir_acrivos(r_exact):
    """Rotation about e_z through the contact point: Y^A, Y^B, Y^C, ln terms cancelling."""
    assert r_exact[5, 5] / (PI * A**3) == pytest.approx(29.92, rel=1e-3)
    assert r_exact[4, 4] == pytest.approx(r_exact[5, 5], rel=1e-12)
    nf = {k: v[2] for k, v in pairlub.NEAR_FIELD.items()}
    combo = 2 * PI * A**3 * (8 * (nf["YC11"] + nf["YC12"]) + 8 * (nf["YB11"] - nf["YB12"])
                             + 6 * (nf["YA11"] - nf["YA12"]))
    assert r_exact[5, 5] == pytest.approx(combo, rel=1e-12)


def test_singular_parts_cancel_under_rigid_projection():
    pp, pl, r_pole, r_log = singular_parts(A)
    assert np.abs(r_pole).max() > 1.0 and np.abs(r_log).max() > 1.0
    assert np.abs(pp).max() < 1e-12 * np.abs(r_pole).max()
    assert np.abs(pl).max() < 1e-12 * np.abs(r_log).max()
    # the pole part is a positive semi-definite squeeze mode (so R_pole Pi = 0 too)
    assert np.linalg.eigvalsh(r_pole).min() > -1e-12 * np.abs(r_pole).max()
    assert np.abs(r_pole @ pairlub.doublet_map(A)).max() < 1e-12 * np.abs(r_pole).max()


def test_isolated_sphere_normalisation():
    vals = dict.fromkeys(pairlub.NEAR_FIELD, 0.0)
    for k in ("XA11", "YA11", "XC11", "YC11", "XM11", "YM11", "ZM11"):
        vals[k] = 1.0
    r2 = pairlub.pair_resistance(vals, A)
    one = np.linalg.inv(self_block(A))
    assert np.allclose(r2, np.kron(np.eye(2), one), rtol=0, atol=1e-12)


@pytest.mark.parametrize("which", ["exact", "fts"])
def test_symmetric_positive_definite_and_centrosymmetric(which, r_exact, r_fts):
    r = r_exact if which == "exact" else r_fts
    assert np.allclose(r, r.T, rtol=0, atol=1e-12)
    assert np.linalg.eigvalsh(r).min() > 1.0                 # ~4.6 (exact), ~4.5 (FTS)
    # inversion through the contact point: translation decouples from rotation and strain
    assert np.abs(r[:3, 3:]).max() < 1e-10 * np.abs(r).max()
    # axisymmetry: Omega_z couples to E_xy (B2) only, with Omega_y -> E_xz (B3) mirrored
    assert r[5, 8] == pytest.approx(-r[4, 9], rel=1e-10)
    assert abs(r[5, 8]) > 0.3 * r[5, 5]


def test_exact_and_fts_agree_in_sign_and_within_two_percent(r_exact, r_fts):
    mask = np.abs(r_exact) > 1e-8 * np.abs(r_exact).max()
    assert np.array_equal(mask, np.abs(r_fts) > 1e-8 * np.abs(r_fts).max())
    rel = (r_exact[mask] - r_fts[mask]) / r_exact[mask]
    assert np.all(np.abs(rel) < 0.02)
    assert np.abs(rel).max() > 1e-3        # but they do differ (near field missing in FTS)


def test_fts_axial_drag_by_hand(r_fts):
    """Axial translation at FTS level, derived by hand from the RPY/DBB formulas.

    Spheres at -+a e_x, r = 2a.  By symmetry F_1 = F_2 = F e_x and S_1 = -S_2 =
    sigma B0.  Mobilities (a = 1/2, r = 1): self 1/(6 pi a), pair axial
    (2 - 4a^2/(3r^2))/(8 pi r) = 5/(24 pi); U_x from a B0 stresslet at +-r:
    kappa = (2/sqrt6) [3/(8 pi r^2) - 3 a^2/(5 pi r^4)]; B0 strain from B0
    stresslets: self 3/(20 pi a^3), pair nu = -3/(4 pi r^3) + 9 a^2/(5 pi r^5).
    Then U = [mu_s + mu_c - kappa^2/(m_s - nu)] F, i.e. F/(6 pi a U) =
    400/623 = 0.642055 per sphere.  Without stresslets (FT level) the same
    blocks give 1/(6 pi a (mu_s + mu_c)) = 8/13 = 0.615385 -- the often-quoted
    RPY value.
    """
    mu_s, mu_c = 1 / (6 * PI * A), (2 - 4 * A**2 / 3) / (8 * PI)
    kappa = 2 / math.sqrt(6) * (3 / (8 * PI) - 3 * A**2 / (5 * PI))
    m_s, nu = 3 / (20 * PI * A**3), -3 / (4 * PI) + 9 * A**2 / (5 * PI)
    by_hand = 1 / (6 * PI * A * (mu_s + mu_c - kappa**2 / (m_s - nu)))
    assert by_hand == pytest.approx(400 / 623, rel=1e-12)
    assert r_fts[0, 0] / (2 * 6 * PI * A) == pytest.approx(by_hand, rel=1e-10)
    # FT level from the translational blocks of chainslit.hydro.fts alone
    m3 = self_block(A)[:3, :3] + rpy_pair_block(np.array([2 * A, 0.0, 0.0]), A)[:3, :3]
    assert 1 / (6 * PI * A * m3[0, 0]) == pytest.approx(8 / 13, rel=1e-12)


def test_fts_doublet_matches_registry_solve(r_fts):
    """doublet_resistance_fts reproduces chainslit.hydro.rigid.solve_rigid on the sphere data."""
    offs = np.array([[-A, 0.0, 0.0], [A, 0.0, 0.0]])
    res = np.linalg.inv(grand_mobility(offs, math.inf, "none", 1.0, A))
    y_reg, s_reg = solve_rigid(0.5 * (res + res.T), offs, E_SHEAR[None])
    y, s = _free_doublet_in_strain(r_fts, E_SHEAR)
    assert np.allclose(y, y_reg[:, 0], rtol=0, atol=1e-12)
    assert np.allclose(s, s_reg[0], rtol=0, atol=1e-12)


def test_exact_is_the_small_gap_limit_through_registry():
    """Spheres at gap xi from the full near-field forms -> same shear response as the doublet."""
    xi = 1e-7
    vals = {k: p / xi + lg * math.log(1 / xi) + c for k, (p, lg, c) in pairlub.NEAR_FIELD.items()}
    r2 = pairlub.pair_resistance(vals, A)
    half = A * (1 + xi / 2)
    offs = np.array([[-half, 0.0, 0.0], [half, 0.0, 0.0]])
    r_exact = pairlub.doublet_resistance_exact(A)
    for p in (np.array([1.0, 0, 0]), np.array([0.6, 0.8, 0.0]), np.array([0.0, 0.6, 0.8])):
        q = pairlub.rotation_to(p)
        t = pairlub.frame_rotation(q)
        r2_lab = np.kron(np.eye(2), t) @ r2 @ np.kron(np.eye(2), t).T
        y_reg, s_reg = solve_rigid(r2_lab, offs @ q.T, E_SHEAR[None])
        y, s = _free_doublet_in_strain(t @ r_exact @ t.T, E_SHEAR)
        assert np.allclose(y, y_reg[:, 0], rtol=0, atol=1e-5)
        assert np.allclose(s, s_reg[0], rtol=0, atol=1e-5 * np.abs(s).max())


def test_doublet_rotation_in_simple_shear(r_exact, r_fts):
    """Bretherton constant B: Omega_z = (1 + B)/2 with p along the gradient (x),
    (1 - B)/2 with p along the flow (y).

    No published exact value was found to compare with; B = 0.594 (equivalent
    spheroid aspect ratio 1.98) here, 0.607 at FTS level.
    """
    om = {}
    for name, r in (("exact", r_exact), ("fts", r_fts)):
        w = []
        for p in (np.array([1.0, 0, 0]), np.array([0.0, 1.0, 0])):
            t = pairlub.frame_rotation(pairlub.rotation_to(p))
            y, _ = _free_doublet_in_strain(t @ r @ t.T, E_SHEAR)
            w.append(0.5 + y[5])                       # Omega_inf = 0.5 e_z
        om[name] = w
        b = 2 * w[0] - 1
        assert w[1] == pytest.approx(0.5 * (1 - b), rel=1e-10)
        assert b == pytest.approx(2 * r[5, 8] / (math.sqrt(2) * r[5, 5]), rel=1e-10)
    b_exact = 2 * om["exact"][0] - 1
    assert b_exact == pytest.approx(0.594, abs=2e-3)
    assert 2 * om["fts"][0] - 1 > b_exact + 0.01    # the FTS doublet aligns too strongly


def test_rotation_to_is_proper_rotation():
    rng = np.random.default_rng(1)
    specials = [np.array([1.0, 0, 0]), np.array([-1.0, 0, 0]), np.array([0, 0, 2.0])]
    for p in specials + list(rng.normal(size=(5, 3))):
        q = pairlub.rotation_to(p)
        assert np.allclose(q @ q.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(q) == pytest.approx(1.0, abs=1e-12)
        assert np.allclose(q[:, 0], p / np.linalg.norm(p), atol=1e-12)
        d = pairlub.sym5_rotation(q)
        e = rng.normal(size=(3, 3))
        assert np.allclose(d @ to_sym5(e), to_sym5(q @ e @ q.T), atol=1e-12)


def test_doublet_correction_is_rotation_covariant():
    rng = np.random.default_rng(7)
    base = pairlub.doublet_resistance_exact(A) - pairlub.doublet_resistance_fts(A)
    assert np.allclose(pairlub.doublet_correction([1.0, 0, 0], A), base, atol=1e-12)
    for _ in range(4):
        p = rng.normal(size=3)
        p /= np.linalg.norm(p)
        g = _random_rotation(rng)
        tg = pairlub.frame_rotation(g)
        lhs = pairlub.doublet_correction(g @ p, A)
        rhs = tg @ pairlub.doublet_correction(p, A) @ tg.T
        assert np.allclose(lhs, rhs, rtol=0, atol=1e-12 * np.abs(base).max())
        assert np.allclose(pairlub.doublet_correction(-p, A), pairlub.doublet_correction(p, A),
                           rtol=0, atol=1e-12 * np.abs(base).max())
    # the correction is not rotation invariant: it does depend on p
    assert not np.allclose(pairlub.doublet_correction([0, 1.0, 0], A), base, atol=1e-3)


@pytest.mark.parametrize("fn", [pairlub.doublet_resistance_exact, pairlub.doublet_resistance_fts])
def test_scaling_with_radius(fn):
    """R(a) = a D R(1) D with D = diag(1, 1, 1, a, ..., a): F/U ~ a, T/Omega, S/E ~ a^3."""
    a = 0.8
    d = np.diag([1.0] * 3 + [a] * 8)
    assert np.allclose(fn(a), a * d @ fn(1.0) @ d, rtol=1e-12, atol=1e-12)
