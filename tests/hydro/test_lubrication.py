"""Sphere–wall resistance functions (chainslit.hydro.lubrication) against published values and exact limits.

Units: viscosity 1, eps = gap / a.  Tolerances are set by the precision of the quoted numbers or by
the size of the first neglected term of the asymptotic form being compared.
"""
import mpmath
import numpy as np
import pytest

from chainslit.hydro import bispherical as bisph
from chainslit.hydro import lubrication as lub
from chainslit.hydro.fts import SYM5

PI = np.pi
ZETA3 = float(mpmath.zeta(3))

# Chaoui & Feuillebois, QJMAM 56:381 (2003), Tables 11 and 13 (coefficients of eps^k ln eps and eps^k,
# k = 0..5), as transcribed in the optical tweezers toolbox (ilent2/ott, +ott/+drag/ChaouiSphere.m).
CF_FT = ([-8 / 15, -64 / 375, 0.011595712294862, -0.002559314461340, 0.002165777707452, 0.000351260314552],
         [0.954293724783876, 0.429450132564500, -0.001897844702304, 0.002058408405495, 0.000096108639584,
          -0.001248147281379])
CF_TT = ([-1 / 10, -43 / 250, -0.036913066460225, 0.001486892317125, 0.000012689734456, 0.000103798994187],
         [-0.192952745666190, 0.100579155700110, 0.094493729126963, 0.003821112414990, -0.000819028830091,
          -0.000097511506358])
CF_TR = ([-2 / 5, -0.528001276176667, -0.212879560114862, -0.035965644690736, -0.006385459746252,
          0.000167620439255],
         [0.370892565890165, 0.340079923061464, 0.225531274283815, 0.097897336215370, 0.005878696055717,
          0.001503759398496])

# Goldman, Cox & Brenner, Chem. Eng. Sci. 22:653 (1967) (GCB II), sphere held fixed in shear:
# h/a, F/(6 pi a gammadot h), T/(4 pi a^3 gammadot).
GCB2 = [(10.0677, 1.0587, 0.99981), (3.7622, 1.1671, 0.99711), (2.3524, 1.2780, 0.99010),
        (1.5431, 1.4391, 0.97419), (1.1276, 1.6160, 0.95374), (1.0453, 1.6682, 0.94769),
        (1.005004, 1.6969, 0.94442), (1.003202, 1.6982, 0.94427)]


def cf_fit(table, eps):
    k = np.arange(6)
    return float(np.sum(np.array(table[0]) * eps**k * np.log(eps) + np.array(table[1]) * eps**k))


def brenner_mp(eps, dps=30):
    """Brenner (1961) eq. 2.19 term by term in multiple precision (independent of the module)."""
    with mpmath.workdps(dps):
        al = mpmath.acosh(1 + mpmath.mpf(eps))
        sa, total, n = mpmath.sinh(al), mpmath.mpf(0), 1
        while True:
            t = (mpmath.mpf(n * (n + 1)) / ((2 * n - 1) * (2 * n + 3))
                 * ((2 * mpmath.sinh((2 * n + 1) * al) + (2 * n + 1) * mpmath.sinh(2 * al))
                    / (4 * mpmath.sinh((n + mpmath.mpf(1) / 2) * al) ** 2 - (2 * n + 1) ** 2 * sa**2) - 1))
            total += t
            if n > 10 and abs(t) < mpmath.mpf(10) ** (-dps + 4) * abs(total):
                return float(4 * sa / 3 * total)
            n += 1


# ------------------------------------------------------------------------------------ X^A
@pytest.mark.parametrize("h_a, ref", [(1.1, 11.459), (1.5, 3.2054), (2.0, 2.1255), (3.0, 1.5692),
                                      (10.0, 1.1262)])
def test_brenner_published_values(h_a, ref):
    # Brenner (1961) Table 1, quoted to 5 significant figures.
    assert lub.xa_brenner(h_a - 1.0) == pytest.approx(ref, rel=5e-5)


@pytest.mark.parametrize("eps", [2.0, 0.3, 1e-2, 1e-4, 1e-5])
def test_brenner_series_converged(eps):
    assert lub.xa_brenner(eps) == pytest.approx(brenner_mp(eps), rel=1e-12)


def test_brenner_series_meets_cox_brenner_asymptote():
    eps = np.array([1e-3, 1e-4, 1e-5, 2e-6])
    series = lub.xa_brenner(eps)
    # next neglected term is O(eps) (coefficient ~0.17 from the series): bound 0.3 eps
    assert np.all(np.abs(series - lub.near_contact("XA", eps)) < 0.3 * eps)
    const = series[2] - 1 / eps[2] - 0.2 * np.log(1 / eps[2])
    assert const == pytest.approx(0.9713, abs=1e-4)   # Cox & Brenner (1967), 4 digits
    # at the switch both forms agree to the 1e-12 accuracy required of the function
    e0 = lub.EPS_XA
    left, right = lub.xa_brenner([e0 * (1 - 1e-12), e0])
    assert abs(left - right) / right < 1e-12


def test_xa_far_field():
    # 1/X^A vs the single-wall mobility 1 - 9/8 x + x^3/2 - x^5/8 (Swan & Brady 2007, App. B), x = a/h;
    # that truncation is exact to O(x^3), so the residual is O(x^4).
    for h_a in (5.0, 10.0, 40.0):
        x = 1.0 / h_a
        xa = lub.xa_brenner(h_a - 1)
        assert abs(xa - 1 / (1 - 9 / 8 * x + x**3 / 2 - x**5 / 8)) < x**4
        assert abs((xa - 1 - 9 / 8 * x) / x**2 - (9 / 8) ** 2) < 1.5 * x


# ------------------------------------------------------------------------------------ X^C
def test_jeffery_values_and_limits():
    assert lub.xc_jeffery(0.01) == pytest.approx(1.1832, abs=5e-5)     # Jeffery (1915) series
    assert lub.xc_jeffery(1e-10) == pytest.approx(ZETA3, abs=1e-8)
    for eps in (1e-8, 1e-4, 0.1, 1.0, 30.0):
        al = float(mpmath.acosh(1 + mpmath.mpf(eps)))
        n = np.arange(1, int(50 / al) + 10)
        direct = np.sum((np.sinh(al) / np.sinh(n * al)) ** 3)
        assert lub.xc_jeffery(eps) == pytest.approx(direct, rel=1e-13)
    for eps in (1e-6, 1e-4, 1e-3):        # zeta(3) - eps ln(1/eps)/2 + O(eps)
        assert abs(lub.xc_jeffery(eps) - lub.near_contact("XC", eps)) < eps
    x = 1 / 10.0
    assert abs(lub.xc_jeffery(9.0) - 1 - x**3 / 8) < x**6 / 32


# ------------------------------------------------------------------------------- Y^A Y^B Y^C
@pytest.mark.parametrize("eps", [0.003, 0.03, 0.2, 0.6])
def test_oneill_against_chaoui_feuillebois(eps):
    f_t, t_t = lub.oneill_translation(eps)
    _f_r, t_r = lub.dean_oneill_rotation(eps)
    assert f_t == pytest.approx(cf_fit(CF_FT, eps), rel=1e-8)
    assert t_t == pytest.approx(cf_fit(CF_TT, eps), rel=1e-8)
    assert t_r == pytest.approx(cf_fit(CF_TR, eps), rel=1e-8)


@pytest.mark.parametrize("eps", [1e-3, 0.1, 1.0, 10.0])
def test_translation_rotation_reciprocity(eps):
    # two independent tridiagonal systems; the reciprocal theorem requires F*_r = (4/3) T*_t (GCB I)
    f_r = lub.dean_oneill_rotation(eps)[0]
    assert f_r == pytest.approx(4 / 3 * lub.oneill_translation(eps)[1], rel=1e-10)


def test_tangential_far_field():
    for h_a in (5.0, 10.0, 20.0):
        x, eps = 1 / h_a, h_a - 1
        faxen = 1 / (1 - 9 / 16 * x + x**3 / 8 - 45 / 256 * x**4 - x**5 / 16)   # Faxen (1923), O(x^5)
        assert abs(lub.ya_oneill(eps) - faxen) < 0.3 * x**6
        assert abs(lub.yc_dean_oneill(eps) - 1 / (1 - 5 / 16 * x**3)) < 0.1 * x**6   # GCB I, O(x^5)
        assert abs(-0.5 * lub.yb_oneill(eps) / (3 / 32 * x**4) - 1) < 0.5 * x     # T*_t ~ (3/32) x^4


def test_tangential_near_contact_forms():
    eps = 1e-4
    # C&F two-term forms vs exact: next terms are O(eps^2 ln eps) ~ 1e-7
    assert abs(lub.oneill_translation(eps)[0] - lub.near_contact("YA", eps)) < 1e-7
    assert abs(-2 * lub.oneill_translation(eps)[1] - lub.near_contact("YB", eps)) < 1e-7
    assert abs(lub.dean_oneill_rotation(eps)[1] - lub.near_contact("YC", eps)) < 1e-7
    # GCB I forms (O'Neill & Stewartson 1967 constants) differ only by their constants (|dC| < 0.011)
    eps = 1e-3
    lg = np.log(eps)
    f_t, t_t = lub.oneill_translation(eps)
    f_r, t_r = lub.dean_oneill_rotation(eps)
    assert abs(f_t + (8 / 15 * lg - 0.9588)) < 6e-3
    assert abs(t_t - (-lg / 10 - 0.1895)) < 6e-3
    assert abs(f_r - (-2 / 15 * lg - 0.2526)) < 6e-3
    assert abs(t_r + (2 / 5 * lg - 0.3817)) < 1.2e-2


# --------------------------------------------------------------------- collocation solver
@pytest.mark.parametrize("eps", [0.05, 0.7])
def test_collocation_reproduces_exact_series(eps):
    ex, ey, ez = np.eye(3)
    f0, _, s0 = bisph.sphere_loads(0, eps, u=ez)
    assert -f0[2] / (6 * PI) == pytest.approx(lub.xa_brenner(eps), rel=1e-9)
    ft, tt, st = bisph.sphere_loads(1, eps, u=ex)
    fr, tr, sr = bisph.sphere_loads(1, eps, omega=ey)
    f_t, t_t = lub.oneill_translation(eps)
    f_r, t_r = lub.dean_oneill_rotation(eps)
    assert -ft[0] / (6 * PI) == pytest.approx(f_t, rel=1e-9)
    assert tt[1] / (8 * PI) == pytest.approx(t_t, rel=1e-9)
    assert fr[0] / (6 * PI) == pytest.approx(f_r, rel=1e-9)
    assert -tr[1] / (8 * PI) == pytest.approx(t_r, rel=1e-9)
    # reciprocity: force / torque in a strain = -(stresslet due to translation / rotation)
    fe, te, _ = bisph.sphere_loads(1, eps, e=bisph.STRAINS[1])
    assert fe[0] == pytest.approx(-st[0, 2], rel=1e-8)
    assert te[1] == pytest.approx(-sr[0, 2], rel=1e-8)
    f0e, _, _ = bisph.sphere_loads(0, eps, e=bisph.STRAINS[0])
    assert f0e[2] == pytest.approx(-1.5 * s0[2, 2], rel=1e-8)


def test_collocation_free_space_stresslet():
    # far from the wall the particle stresslet is (20/3) pi a^3 E (Batchelor 1970)
    for m in (0, 1, 2):
        _, _, s = bisph.sphere_loads(m, 1e3, e=bisph.STRAINS[m])
        np.testing.assert_allclose(s, 20 / 3 * PI * bisph.STRAINS[m], atol=1e-6)


# ------------------------------------------------------------------------------ strain couplings
def test_singular_coefficients_are_the_wall_limit_of_jeffrey_1992():
    # Jeffrey & Onishi (1984) / Jeffrey (1992) g1, g2, g3 (Townsend 2018 eqs. 10-46) at lambda -> inf,
    # rescaled with xi = 2 eps/(1+lambda): c1 = g1 (1+lambda)/2, c2 = g2, c3 = 2 g3/(1+lambda).
    lam = 1e9
    g = {"XA": (lambda q: 2 * q**2 / (1 + q) ** 3, lambda q: q * (1 + 7 * q + q**2) / (5 * (1 + q) ** 3),
                lambda q: (1 + 18 * q - 29 * q**2 + 18 * q**3 + q**4) / (42 * (1 + q) ** 3)),
         "YA": (lambda q: 0.0, lambda q: 4 / 15 * q * (2 + q + 2 * q**2) / (1 + q) ** 3,
                lambda q: 2 / 375 * (16 - 45 * q + 58 * q**2 - 45 * q**3 + 16 * q**4) / (1 + q) ** 3),
         "YB": (lambda q: 0.0, lambda q: -q * (4 + q) / (5 * (1 + q) ** 2),
                lambda q: -(32 - 33 * q + 83 * q**2 + 43 * q**3) / (250 * (1 + q) ** 2)),
         "XC": (lambda q: 0.0, lambda q: 0.0, lambda q: -q**2 / (4 * (1 + q))),
         "YC": (lambda q: 0.0, lambda q: 2 / 5 * q / (1 + q),
                lambda q: (8 + 6 * q + 33 * q**2) / (125 * (1 + q))),
         "XG": (lambda q: 3 * q**2 / (1 + q) ** 3,
                lambda q: 3 / 10 * (q + 12 * q**2 - 4 * q**3) / (1 + q) ** 3,
                lambda q: (5 + 181 * q - 453 * q**2 + 566 * q**3 - 65 * q**4) / (140 * (1 + q) ** 3)),
         "YG": (lambda q: 0.0, lambda q: (4 * q - q**2 + 7 * q**3) / (10 * (1 + q) ** 3),
                lambda q: (32 - 179 * q + 532 * q**2 - 356 * q**3 + 221 * q**4) / (500 * (1 + q) ** 3)),
         "YH": (lambda q: 0.0, lambda q: (2 * q - q**2) / (10 * (1 + q) ** 2),
                lambda q: (16 - 61 * q + 180 * q**2 + 2 * q**3) / (500 * (1 + q) ** 2)),
         "XM": (lambda q: 6 / 5 * q**2 / (1 + q) ** 3,
                lambda q: 3 / 25 * (q + 17 * q**2 - 9 * q**3) / (1 + q) ** 3,
                lambda q: (5 + 272 * q - 831 * q**2 + 1322 * q**3 - 415 * q**4) / (350 * (1 + q) ** 3)),
         "YM": (lambda q: 0.0, lambda q: 6 / 25 * (q - q**2 + 4 * q**3) / (1 + q) ** 3,
                lambda q: (24 - 201 * q + 882 * q**2 - 1182 * q**3 + 591 * q**4) / (625 * (1 + q) ** 3)),
         "ZM": (lambda q: 0.0, lambda q: 0.0, lambda q: -3 / 10 * (q**2 + q**4) / (1 + q) ** 3)}
    for name, (g1, g2, g3) in g.items():
        c1, c2, c3 = lub._NEAR[name][:3]
        assert g1(lam) * (1 + lam) / 2 == pytest.approx(c1, abs=1e-6), name
        assert g2(lam) == pytest.approx(c2, abs=1e-6), name
        assert g3(lam) * 2 / (1 + lam) == pytest.approx(c3, abs=1e-6), name


def test_exact_strain_functions_follow_jeffrey_log_terms():
    # exact collocation values minus the wall-limit 1/eps and ln(1/eps) terms of Jeffrey (1992) leave
    # C + c3 eps L + D eps + ...: its slope in ln eps is c3 eps (L - 1) + O(|D| eps) with |D| eps < 0.03,
    # whereas an error dc2 in the log coefficient would add dc2 and an error dc1 would add ~dc1/eps.
    eps = np.array([0.02, 0.04])
    mid, lg_mid = np.sqrt(eps.prod()), np.log(1 / np.sqrt(eps.prod()))
    vals = lub.strain_functions(eps)
    for name in ("XG", "YG", "YH", "XM", "YM", "ZM"):
        c1, c2, c3 = lub._NEAR[name][:3]
        rem = vals[name] - c1 / eps - c2 * np.log(1 / eps)
        slope = (rem[1] - rem[0]) / np.log(eps[1] / eps[0])
        assert abs(slope - c3 * mid * (lg_mid - 1)) < 0.04, name


def test_near_contact_forms_join_exact_strain_functions():
    for eps in (0.02, 0.03):
        exact = bisph.strain_scalars(eps)
        for j, name in enumerate(("XG", "YG", "YH", "XM", "YM", "ZM")):
            assert lub.near_contact(name, eps) == pytest.approx(exact[j], rel=1e-6, abs=1e-7)


@pytest.mark.parametrize("h_a, f_ref, t_ref", GCB2)
def test_shear_fixed_sphere_against_gcb2(h_a, f_ref, t_ref):
    f_s, t_s = lub.shear_fixed_sphere(h_a - 1)
    assert f_s == pytest.approx(f_ref, abs=1e-4)     # GCB II quote 4-5 digits
    assert t_s == pytest.approx(t_ref, abs=1e-4)


def test_shear_fixed_sphere_contact_limit():
    # GCB II / O'Neill (1968): 1.7005 and 0.9440 at contact; the ln eps terms must cancel exactly
    f_s, t_s = lub.shear_fixed_sphere(np.array([1e-10, 1e-7]))
    np.testing.assert_allclose(f_s, 1.7005, atol=2e-4)
    np.testing.assert_allclose(t_s, 0.9440, atol=1e-4)


# ---------------------------------------------------------------------------------- assembly
def _rep11(q):
    """11x11 representation of an orthogonal 3x3 map (pseudovectors get det(q))."""
    q5 = np.einsum("aij,ik,jl,bkl->ab", SYM5, q, q, SYM5)
    t = np.zeros((11, 11))
    t[:3, :3], t[3:6, 3:6], t[6:, 6:] = q, np.linalg.det(q) * q, q5
    return t


def test_resistance_symmetric_positive_definite():
    # every decade in [1e-10, 1e3], the strain switch region and a GCB II gap (collocation values cached)
    eps = np.concatenate([np.logspace(-10, 3, 14), [3e-3, 0.02, 0.03, 0.0453, 0.1276]])
    r = lub.near_field_resistance(eps, a=0.5)
    assert r.shape == (19, 11, 11)
    np.testing.assert_allclose(r, np.swapaxes(r, 1, 2), rtol=0, atol=1e-12 * np.abs(r).max())
    assert np.all(np.linalg.eigvalsh(r).min(axis=1) > 0.5 * (20 / 3) * PI * 0.5**3)


def test_resistance_axial_and_mirror_symmetry():
    r = lub.near_field_resistance(0.1, a=0.5)          # a grid point of the SPD test (cached)
    th = 0.7
    rot = np.array([[1, 0, 0], [0, np.cos(th), -np.sin(th)], [0, np.sin(th), np.cos(th)]])
    for q in (rot, np.diag([1.0, -1.0, 1.0]), np.diag([1.0, 1.0, -1.0])):
        t = _rep11(q)
        np.testing.assert_allclose(t @ r @ t.T, r, atol=1e-12 * np.abs(r).max())
    # the wall breaks x -> -x: the mirror must change R (translation-rotation and U-strain couplings)
    t = _rep11(np.diag([-1.0, 1.0, 1.0]))
    assert np.abs(t @ r @ t.T - r).max() > 1e-2 * np.abs(r).max()


def test_resistance_free_space_limit():
    a = 0.5
    free = np.diag([6 * PI * a] * 3 + [8 * PI * a**3] * 3 + [20 / 3 * PI * a**3] * 5)
    for eps in (1e6, 1e8):
        np.testing.assert_allclose(lub.near_field_resistance(eps, a=a), free, atol=2e-6 * free.max())
    r3 = lub.near_field_resistance(1e3, a=a)
    np.testing.assert_allclose(r3, free, atol=1.2e-3 * free.max())
    assert r3[0, 0] / free[0, 0] - 1 == pytest.approx(9 / 8 / 1001, rel=2e-3)
    assert r3[1, 1] / free[1, 1] - 1 == pytest.approx(9 / 16 / 1001, rel=2e-3)


def test_resistance_blocks_match_scalar_functions():
    a, eps = 0.5, 1.0
    r = lub.near_field_resistance(eps, a=a)
    # x normal: U_x -> F_x (X^A), U_y -> F_y (Y^A), Omega_x -> T_x (X^C)
    assert r[0, 0] == pytest.approx(6 * PI * a * lub.xa_brenner(eps), rel=1e-13)
    assert r[1, 1] == pytest.approx(6 * PI * a * lub.ya_oneill(eps), rel=1e-13)
    assert r[3, 3] == pytest.approx(8 * PI * a**3 * lub.xc_jeffery(eps), rel=1e-13)
    # GCB I signs: a sphere sliding along +y feels a torque +z (rolling sense), so T_z(fluid) < 0
    t_t = lub.oneill_translation(eps)[1]
    assert r[5, 1] == pytest.approx(-8 * PI * a**2 * t_t, rel=1e-12)
    assert r[1, 5] == pytest.approx(-6 * PI * a**2 * lub.dean_oneill_rotation(eps)[0], rel=1e-9)
    # U_y -> S5[2] = sqrt(2) S_xy: SYM5_2 : G_{..y} = -sqrt(2) 4 pi a^2 Y^G (G carries -n in JO signs)
    yg = lub.strain_functions(eps)["YG"]
    assert r[8, 1] == pytest.approx(-np.sqrt(2) * 4 * PI * a**2 * yg, rel=1e-12)


def test_singular_part_captures_divergence():
    eps = np.array([1e-10, 1e-8])
    reg = lub.near_field_resistance(eps) - lub.near_field_singular(eps)
    full = lub.near_field_resistance(eps)
    assert np.abs(full[0]).max() > 1e9
    # what is left is bounded: it changes by O(eps ln eps) ~ 1e-6 between the two gaps (plus ~1e-5
    # round-off from cancelling the 1e10-sized squeeze terms)
    assert np.abs(reg[0] - reg[1]).max() < 1e-4
    assert np.abs(reg[0]).max() < 50.0
    # the 1/eps parts (X^A, X^G, X^M) form the rank-one squeeze matrix of the contact point
    sv = np.linalg.svd(1e-10 * lub.near_field_singular(1e-10), compute_uv=False)
    assert sv[1] < 1e-7 * sv[0]


@pytest.mark.parametrize("eps0", [lub.EPS_XA, lub.EPS_Y, lub.EPS_STRAIN])
def test_no_jump_at_switches(eps0):
    r = lub.near_field_resistance(np.array([eps0 * (1 - 1e-9), eps0]))   # eps0 itself: exact branch
    scale = np.abs(r[1]) + 1.0
    assert np.max(np.abs(r[0] - r[1]) / scale) < 1e-7


def test_invalid_gap_raises():
    with pytest.raises(ValueError, match="eps"):
        lub.xa_brenner(0.0)
    with pytest.raises(ValueError, match="eps"):
        lub.near_field_resistance([-1.0])
    with pytest.raises(ValueError, match="a"):
        lub.near_field_resistance(0.1, a=0.0)
