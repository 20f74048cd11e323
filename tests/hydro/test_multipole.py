"""The Galerkin multipole model "slit-multipole" (chainslit.hydro.multipole) of one sphere.

Truth used: Stokes' law (free space, exact at every L), brute-force surface
quadrature of the moment definitions, rotation and mirror symmetry, the exact
classical sphere–wall resistances (Brenner 1961, Jeffery 1915, O'Neill 1964,
Dean & O'Neill 1963 in chainslit.hydro.lubrication), Faxén's midplane coefficient, and
the paper's Table I.  Units: d = 1 (a = 0.5), eta = 1; P = R V in the
chainslit.hydro.fts convention.  Each tolerance states the measured accuracy behind it.
"""
import functools
import math
from itertools import pairwise

import numpy as np
import pytest
from scipy.special import sph_harm_y

import chainslit
from chainslit.chain.sphere_results import TABLE1, TABLE1_L, mean_stresslet
from chainslit.hydro import multipole as mp
from chainslit.hydro.greens import MIRROR11
from chainslit.hydro.lubrication import near_field_resistance

A = 0.5
P = chainslit.orientation(math.pi / 2, math.pi / 2)
STOKES = np.diag([6 * np.pi * A] * 3 + [8 * np.pi * A**3] * 3 + [20 / 3 * np.pi * A**3] * 5)


@functools.cache
def ours(h, L):
    """<S_sphere^H>/S_INF of slit-multipole at order L (cached: shared by the Table I tests)."""
    return mean_stresslet(h, model="slit-multipole", L=L)


# ------------------------------------------------------------------------------ free space
@pytest.mark.parametrize("L", [2, 3, 5])
def test_free_space_is_stokes_law_at_every_order(L):
    """Stokes' densities (uniform, rigid-rotation and strain tractions) lie in the degree <= 1
    basis, so R = diag(6 pi a, 8 pi a^3, 20/3 pi a^3) exactly; measured error 5e-15."""
    r = mp.resistance(L, 0.0, math.inf, "none")
    assert np.abs(r - STOKES).max() < 1e-12 * STOKES.max()


# ------------------------------------------------------------------- transformation (ii)
def _unit_sphere_grid(nt=40):
    """Gauss–Legendre (cos theta) x trapezoid (phi) grid about e_x, independent of engine rules."""
    t, wt = np.polynomial.legendre.leggauss(nt)
    ph = 2 * np.pi * (np.arange(2 * nt) + 0.5) / (2 * nt)
    th, pp = np.meshgrid(np.arccos(t), ph, indexing="ij")
    w = (wt[:, None] * np.full(2 * nt, np.pi / nt)[None, :]).ravel()
    th, pp = th.ravel(), pp.ravel()
    u = np.stack([np.cos(th), np.sin(th) * np.cos(pp), np.sin(th) * np.sin(pp)], -1)
    return u, w, th, pp


@pytest.mark.parametrize("phi", [0.0, 0.7])
@pytest.mark.parametrize("xc, h", [(0.0, 0.0), (0.8, 3.0)])
@pytest.mark.parametrize("s", [-1, 1])
def test_moments_match_surface_quadrature(phi, xc, h, s):
    """_moments' closed form a^2 (ak)^l/l! int (K.u)^l Y_lm (and the x-weighted one) equals the
    definition int_S e^{s k (x - x_c) - i q.rho} {1, x} Y_lm dS times e^{-k x_c} / e^{k (x_c - h)},
    summed by brute force on a 40 x 80 grid (exact for e^{ak K.u} to ~1e-16 at ak <= 3).

    Compared against the integrand's scale int |.| dS: the brute-force sum cancels down to
    (ak)^l / l! for high l, and its roundoff relative to that scale is 3e-14 (measured)."""
    deg = 5
    sd = mp.basis_data(deg, None, phi)
    k = np.array([0.3, 1.0, 2.5, 6.0])
    e_cf, x_cf = mp._moments(sd, k, xc, h, s, A)
    u, w, th, ph = _unit_sphere_grid()
    r = A * u                                                         # point - centre
    q_rho = np.outer(k, math.cos(phi) * r[:, 1] + math.sin(phi) * r[:, 2])
    pref = np.exp(-k * xc) if s < 0 else np.exp(k * (xc - h))
    kern = pref[:, None] * np.exp(s * np.outer(k, r[:, 0]) - 1j * q_rho) * A * A
    for b, (_, l, m) in enumerate(sd["labels"]):
        y = sph_harm_y(l, m, th, ph)
        e_bf = (kern * y) @ w
        x_bf = (kern * (xc + r[:, 0]) * y) @ w
        e_scale = np.abs(kern * y) @ w
        x_scale = np.abs(kern * (xc + r[:, 0]) * y) @ w + np.abs(kern * y) @ w
        assert np.all(np.abs(e_cf[:, b] - e_bf) < 1e-12 * e_scale), (l, m)
        assert np.all(np.abs(x_cf[:, b] - x_bf) < 1e-12 * x_scale), (l, m)


# -------------------------------------------------------------------- rotation invariance
@pytest.mark.parametrize("L, M, xc, h", [
    (5, 0, 0.8, 3.0), (5, 1, 0.8, 3.0), (5, 2, 0.6, 1.5), (8, 1, 0.9, 2.2),   # two walls
    (5, -1, 0.7, math.inf), (5, 2, 0.55, math.inf),                          # lower wall only
])
def test_wall_matrix_independent_of_q_angle_and_hermitian(L, M, xc, h):
    """The sector-M wall matrix does not depend on the angle of q (one angle suffices, as the
    module uses) and is Hermitian (reciprocity); measured 2e-15 and 6e-17 relative."""
    w0 = mp.wall_matrix(L, M, xc, h, phi=0.0)
    w1 = mp.wall_matrix(L, M, xc, h, phi=0.7)
    scale = np.abs(w0).max()
    assert np.abs(w0 - w1).max() < 1e-12 * scale
    assert np.abs(w0 - w0.conj().T).max() < 1e-12 * scale


# ------------------------------------------------------------------- single wall: classical
FT = slice(0, 6)  # X^A, Y^A, Y^B, X^C, Y^C: the classical exact entries (strain rows excluded)


def classical_error(L, eps):
    """max |R_L - R_exact|_ij / sqrt(R_ii R_jj) over the force–torque block, one wall, no lubrication."""
    ex = near_field_resistance(eps)[FT, FT]
    r = mp.single_wall_resistance(L, A * (1.0 + eps))[FT, FT]
    d = np.sqrt(np.diag(ex))
    return np.max(np.abs(r - ex) / np.outer(d, d))


def test_single_wall_converges_to_classical_resistances_at_gap_one_radius():
    """eps = 1 (centre 1.0 above the wall): the error falls monotonically with L and is < 1e-9
    at L = 11.  Measured (normalised as in classical_error): L = 2 7e-3, 5 1.5e-5, 9 1.1e-9,
    11 7e-12, 15 1e-14 (which also bounds the error of the classical series themselves)."""
    errs = [classical_error(L, 1.0) for L in (2, 3, 5, 7, 9, 11)]
    assert np.all(np.diff(errs) < 0), errs
    assert errs[-1] < 1e-9


def test_single_wall_converges_to_classical_resistances_at_gap_two_radii():
    """eps = 2: measured 2e-13 at L = 9 and 1e-14 at L = 11 (the roundoff floor)."""
    assert classical_error(11, 2.0) < 1e-12


def test_single_wall_resistance_grows_with_order():
    """Nested Galerkin bases of a positive single-layer operator: R_{L+1} - R_L is positive
    semi-definite (measured smallest eigenvalue 5.7e-13 at L = 10, eps = 1, above the 1e-13
    floating-point floor of |R| ~ 20) and the normal drag X^A strictly increases."""
    rs = [mp.single_wall_resistance(L, 1.0) for L in range(2, 12)]
    for lo, hi in pairwise(rs):
        d = hi - lo
        assert np.linalg.eigvalsh(0.5 * (d + d.T)).min() > -1e-13
    assert np.all(np.diff([r[0, 0] for r in rs]) > 0)


# -------------------------------------------------------------------- two walls: symmetry
@pytest.mark.parametrize("L, h, x", [(3, 3.0, 0.8), (5, 3.0, 0.8), (5, 1.2, 0.55), (8, 1.5, 0.6)])
def test_slit_mirror_symmetry(L, h, x):
    """R(h - x) = D R(x) D with D = diag(MIRROR11) (reflection x -> h - x), and R symmetric;
    measured 3e-15 relative."""
    r1 = mp.resistance(L, x, h)
    r2 = mp.resistance(L, h - x, h)
    d = np.diag(MIRROR11)
    assert np.abs(r2 - d @ r1 @ d).max() < 1e-10 * np.abs(r1).max()
    assert np.abs(r1 - r1.T).max() < 1e-10 * np.abs(r1).max()


def test_wide_slit_midplane_matches_faxen():
    """Midplane of a slit of half-width l = 500 (lambda = a/l = 1e-3): the parallel mobility
    6 pi a M_yy = 1 - 1.004 lambda + 0.418 lambda^3 + ... (Faxén 1923; Happel & Brenner
    eq. 7-4.28).  (1 - mu)/lambda matches 1.004 to its printed rounding (+-5e-4; the next term
    is 4e-7).  Measured 1.0041207, the same at L = 2, 3, 5."""
    h = 1000.0
    r = mp.resistance(3, h / 2, h)
    mu = np.linalg.inv(r[:6, :6]) * 6 * np.pi * A       # rigid sphere, no ambient strain
    lam = A / (h / 2)
    for j in (1, 2):
        assert (1 - mu[j, j]) / lam == pytest.approx(1.004, abs=5e-4)


# ---------------------------------------------------------------------- paper's Table I
# The paper's values carry 4 digits (rounding <= 0.02%).  Measured deviation of ours from the
# paper: L >= 4 at most 0.30% (H = 1.01, L = 4 and 10); L = 3 at H >= 1.2 at most 0.49%
# (H = 1.2: 2.4440 vs 2.456, a thin margin below 0.5%).  The two implementations differ in
# lubrication and quadrature details, so the same truncation order need not agree exactly.
# (strict=False: the rows at larger H stop before the highest orders of TABLE1_L)
TABLE_CASES = [(h, L, ref) for h in sorted(TABLE1)
               for L, ref in zip(TABLE1_L, TABLE1[h], strict=False)
               if L >= 4 or (L == 3 and h >= 1.2)]
FAST_TABLE = {(1.2, 3), (1.2, 4), (1.2, 5), (2.4, 4), (10.0, 3)}


@pytest.mark.parametrize("h, L, ref", [c for c in TABLE_CASES if c[:2] in FAST_TABLE])
def test_table1_subset(h, L, ref):
    assert ours(h, L) == pytest.approx(ref, rel=5e-3)


@pytest.mark.slow
@pytest.mark.parametrize("h, L, ref", [c for c in TABLE_CASES if c[:2] not in FAST_TABLE])
def test_table1_rest(h, L, ref):
    assert ours(h, L) == pytest.approx(ref, rel=5e-3)


def _check_l2_between(h, l_ref):
    """Our L = 2 lies above our higher-order value and below the paper's L = 2, i.e. it
    overestimates, like the paper's L = 2, but by less than the paper's L = 2 overestimates
    the paper's own value at that order."""
    paper = dict(zip(TABLE1_L, TABLE1[h], strict=False))  # shorter rows at larger H
    assert ours(h, l_ref) < ours(h, 2) < paper[2]
    assert ours(h, 2) - ours(h, l_ref) < paper[2] - paper[l_ref]


@pytest.mark.parametrize("h, l_ref", [(2.4, 4), (10.0, 3)])
def test_table1_l2_column_overestimates_less_than_the_papers(h, l_ref):
    """The L = 2 column is not within 0.5% of the paper (up to -2.9% at H = 1.2): a different
    low-order truncation.  Measured at H = 10: ours L = 2, 3 = 1.048714, 1.048711 (paper 1.051,
    1.049); at H = 2.4: ours 1.30776 vs L = 4 1.30513 (paper 1.322 vs 1.306)."""
    _check_l2_between(h, l_ref)


@pytest.mark.slow
@pytest.mark.parametrize("h", sorted(TABLE1))
def test_table1_l2_column_all_widths(h):
    """As above at every H, against each row's highest order (measured: holds at every H)."""
    _check_l2_between(h, TABLE1_L[len(TABLE1[h]) - 1])


# ------------------------------------------------------------------------- lubrication
SXY = 6 + 1  # S[0, 1] in the state vector (U' (3), Omega (3), S.ravel() (9))


def _state(L, eps, lubrication=True):
    x = A * (1.0 + eps)
    r = chainslit.chain_response(1, 20.0, x, P, model="slit-multipole", L=L, lubrication=lubrication)
    return np.concatenate([r.U - np.array([0.0, x, 0.0]), r.Omega, r.S.ravel()])


@pytest.mark.parametrize("eps", [1e-3, 1e-4, 1e-6])
def test_lubrication_removes_the_order_dependence(eps):
    """Near the lower wall of a wide slit (H = 20, gap eps a) pair superposition makes the free
    sphere's (U', Omega, S) independent of L: measured relative spread 1.5e-6 for L = 3, 5, 8
    (rtol 2e-5).  Without it L = 3 and L = 8 differ by > 20% in S_xy (checked, so the
    comparison has teeth)."""
    s8 = _state(8, eps)
    for L in (3, 5):
        np.testing.assert_allclose(_state(L, eps), s8, rtol=2e-5, atol=1e-12)
    bare3, bare8 = _state(3, eps, False), _state(8, eps, False)
    assert abs(bare3[SXY] - bare8[SXY]) > 0.2 * abs(bare8[SXY])


# --------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("L", [1, 31, 2.5, True, "4", None])
def test_bad_order_names_l(L):
    with pytest.raises(ValueError, match=r"^L \(multipole order\) must be an integer in 2\.\.30"):
        mp.check_order(L)
    with pytest.raises(ValueError, match=r"^L \(multipole order\)"):
        chainslit.chain_response(1, 2.0, 1.0, P, model="slit-multipole", L=L)


def test_numpy_integer_order_accepted():
    assert mp.check_order(np.int64(4)) == 4


def test_single_wall_strain_functions_match_the_bispherical_solution():
    """Independent check of the strain rows (X^G, Y^G, Y^H, X^M, Y^M, Z^M) of
    chainslit.hydro.lubrication, which come from a bispherical collocation (no published values):
    the multipole method at L = 18 agrees with every entry of the 11 x 11 sphere–wall
    resistance to ~1e-14 at eps = 1 and 0.5 (measured 1.0e-14 and 5.1e-14; L = 12 gives
    5.5e-13 and 2.9e-9), so 1e-11 leaves room only for round-off."""
    for eps in (1.0, 0.5):
        exact = near_field_resistance(eps)
        r = mp.resistance(18, 0.5 * (1.0 + eps), math.inf, "lower")
        scale = np.sqrt(np.outer(np.diag(exact), np.diag(exact)))
        assert (np.abs(r - exact) / scale).max() < 1e-11
