"""Two-wall Fourier–Bessel core against closed forms, classical series and invariants."""
import math

import numpy as np
import pytest

from chainslit.hydro import greens
from chainslit.hydro.fts import A_RADIUS, rpy_pair_block, self_block

A = A_RADIUS


def oseen(r):
    rr = np.linalg.norm(r)
    return (np.eye(3) / rr + np.outer(r, r) / rr**3) / (8 * np.pi)


@pytest.mark.parametrize("height", [0.55, 0.75, 1.0, 2.0, 5.0])
def test_single_wall_self_mobility_matches_swan_brady(height):
    """Faxén-corrected Blake self mobility, Swan & Brady 2007 App. B (exact rational in a/h)."""
    blk, imag = greens.wall_block(height, height, 0.0, 0.0, math.inf, greens.MODE_LOWER)
    r = A / height
    par = -(9 / 16) * r + (1 / 8) * r**3 - (1 / 16) * r**5
    perp = -(9 / 8) * r + (1 / 2) * r**3 - (1 / 8) * r**5
    mu0 = 6 * np.pi * A
    assert blk[1, 1] * mu0 == pytest.approx(par, abs=1e-12)
    assert blk[2, 2] * mu0 == pytest.approx(par, abs=1e-12)
    assert blk[0, 0] * mu0 == pytest.approx(perp, abs=1e-12)
    assert imag < 1e-14


def test_single_wall_far_field_coefficients():
    """Leading self-mobility coefficients 9/16 (parallel), 9/8 (normal) far from one wall."""
    height = 200.0
    blk, _ = greens.wall_block(height, height, 0.0, 0.0, math.inf, greens.MODE_LOWER)
    mu0 = 6 * np.pi * A
    assert -blk[1, 1] * mu0 * height / A == pytest.approx(9 / 16, rel=1e-5)
    assert -blk[0, 0] * mu0 * height / A == pytest.approx(9 / 8, rel=1e-5)


@pytest.mark.parametrize("frac, coeff", [(0.5, 1.004), (0.25, 0.6526)])
def test_two_walls_faxen_leading_coefficients(frac, coeff):
    """Faxén's midplane (1.004) and quarter-plane (0.6526) parallel coefficients, a/l -> 0.

    l is the distance to the nearer wall; Faxén's values are given to 4 digits,
    the a^3 terms are 1e-9 at a/l = 1e-3.
    """
    h = 1000.0
    x = frac * h
    blk, _ = greens.wall_block(x, x, 0.0, 0.0, h)
    c = -blk[1, 1] * 6 * np.pi * A * x / A
    assert c == pytest.approx(coeff, abs=6e-4 if frac == 0.5 else 1e-4)


CASES = [(0.6, 0.6, 0.0, 0.0), (0.6, 2.2, 0.0, 0.0), (0.6, 0.9, 1.0, 0.3),
         (1.2, 2.0, 3.0, -1.0), (0.51, 0.51, 1.0, 0.0), (1.5, 1.4, 12.0, 5.0)]


@pytest.mark.parametrize("xi, xj, dy, dz", CASES)
def test_reciprocity_and_quadrature_convergence(xi, xj, dy, dz):
    h = 3.0
    b1, im1 = greens.wall_block(xi, xj, dy, dz, h)
    b2, _ = greens.wall_block(xi, xj, dy, dz, h, tol_scale=2.5)
    bt, _ = greens.wall_block(xj, xi, -dy, -dz, h)
    scale = np.abs(b1).max()
    assert np.abs(b1 - b2).max() < 1e-11 * scale   # k-quadrature converged
    assert np.abs(b1 - bt.T).max() < 1e-13 * scale  # W(r, r') = W(r', r)^T
    assert im1 < 1e-13 * scale                      # real after angular integration


@pytest.mark.parametrize("xw", [0.0, 3.0])
@pytest.mark.parametrize("xs, dy, dz", [(0.7, 0.5, 0.2), (2.0, 1.5, -0.5), (1.5, 0.0, 0.0)])
def test_disturbance_vanishes_on_both_walls(xw, xs, dy, dz):
    """G0 + W = 0 for a field point on either wall (point force: a = 0)."""
    blk, _ = greens.wall_block(xw, xs, dy, dz, 3.0, a=0.0)
    g0 = oseen(np.array([xw - xs, dy, dz]))
    assert np.abs(blk[:3, :3] + g0).max() < 1e-13 * np.abs(g0).max()


@pytest.mark.parametrize("h", [2.0, 10.0])
def test_hele_shaw_far_field(h):
    """rho >> H: u -> 3x(H-x)x'(H-x')(2 rr - I)F/(2 pi H^3 rho^2) (Liron & Mochon 1976),
    corrections ~exp(-pi rho/H) = 1e-11 at rho = 8H."""
    x, xp, rho = 0.3 * h, 0.6 * h, 8 * h
    blk, _ = greens.wall_block(x, xp, rho, 0.0, h, a=0.0)
    g = blk[:3, :3] + oseen(np.array([x - xp, rho, 0.0]))
    hs = 3 * x * (h - x) * xp * (h - xp) / (2 * np.pi * h**3 * rho**2)
    assert g[1, 1] / hs == pytest.approx(1.0, abs=1e-8)
    assert g[2, 2] / -hs == pytest.approx(1.0, abs=1e-8)


def test_wide_slit_tends_to_single_wall():
    """Near the lower wall of a very wide slit the wall part is the single-wall one
    plus the upper wall's far field O(a/H)."""
    h = 1e4
    slit, _ = greens.wall_block(0.8, 1.1, 0.7, 0.2, h)
    low, _ = greens.wall_block(0.8, 1.1, 0.7, 0.2, math.inf, greens.MODE_LOWER)
    assert np.abs(slit - low).max() < 2e-4 * np.abs(low).max()


def test_upper_wall_is_mirror_of_lower():
    h = 4.0
    up, _ = greens.wall_block_upper(3.2, 2.9, 0.4, -0.3, h)
    slit_low, _ = greens.wall_block(0.8, 1.1, 0.4, -0.3, 1e5, greens.MODE_SLIT)
    m = greens.MIRROR11
    assert np.abs(m[:, None] * up * m[None, :] - slit_low).max() < 1e-4 * np.abs(up).max()


def _fd_grad(fun, r, step=1e-5):
    """Central-difference gradient of a tensor-valued function: (..., 3)."""
    cols = []
    for g in range(3):
        e = np.zeros(3)
        e[g] = step
        cols.append((fun(r + e) - fun(r - e)) / (2 * step))
    return np.stack(cols, axis=-1)


def test_free_rpy_blocks_against_finite_differences():
    """Point-multipole (a = 0) couplings equal derivatives of the Oseen tensor."""
    from chainslit.hydro.fts import LEVI, SYM5

    r = np.array([0.7, 1.3, -0.4])
    blk = rpy_pair_block(r, a=0.0)
    g1 = _fd_grad(oseen, r)                     # d_g G_ab
    omega_f = 0.5 * np.einsum("dga,abg->db", LEVI, g1)
    u_t = -0.5 * np.einsum("dgb,abg->ad", LEVI, g1)
    e_f = np.einsum("cag,abg->cb", SYM5, g1)
    assert np.abs(blk[3:6, :3] - omega_f).max() < 1e-8
    assert np.abs(blk[:3, 3:6] - u_t).max() < 1e-8
    assert np.abs(blk[6:, :3] - e_f).max() < 1e-8


def test_free_two_sphere_grand_mobility_positive_definite():
    r = np.array([0.3, 0.8, 0.52])
    r /= np.linalg.norm(r)  # touching spheres
    m = np.block([[self_block(), rpy_pair_block(r)], [rpy_pair_block(-r), self_block()]])
    assert np.abs(m - m.T).max() < 1e-15
    assert np.linalg.eigvalsh(m).min() > 0


def test_bessel_helper_matches_scipy():
    from scipy.special import jv

    z = np.concatenate([np.linspace(0, 10, 1001), np.linspace(10, 400, 3000)])
    b = greens.bessel_0_to_4(z)
    assert max(np.abs(b[n] - jv(n, z)).max() for n in range(5)) < 1e-13


def _wall_nn_mpmath(k, x, xp, h, dps=40):
    """W_nn, W_ll (m = n = 0) by the same 4x4 solve in 40-digit arithmetic."""
    import mpmath as mp

    mp.mp.dps = dps
    k, x, xp, h = (mp.mpf(v) for v in (k, x, xp, h))
    ik = 1j / k
    ekh = mp.e ** (-k * h)
    bm = mp.matrix([[ekh, 0, 1, 0], [1j * ekh, ik * ekh, -1j, ik], [1, h, ekh, h * ekh],
                    [1j, 1j * (h + 1 / k), -1j * ekh, ik * (1 - k * h) * ekh]])

    def g0(s):
        e = mp.e ** (-k * abs(s)) / (4 * k)
        return {"nn": e * (1 + k * abs(s)), "ll": e * (1 - k * abs(s)), "nl": -1j * k * s * e}

    lo, hi = g0(-xp), g0(h - xp)
    out = {}
    for b, (cn, cl) in {"n": ("nn", "nl"), "l": ("nl", "ll")}.items():
        c = mp.lu_solve(bm, mp.matrix([-lo[cn], -lo[cl], -hi[cn], -hi[cl]]))
        e1, e2 = mp.e ** (k * (x - h)), mp.e ** (-k * x)
        wn = (c[0] + c[1] * x) * e1 + (c[2] + c[3] * x) * e2
        dwn = (k * c[0] + c[1] * (k * x + 1)) * e1 + (-k * c[2] + c[3] * (1 - k * x)) * e2
        out["n" + b], out["l" + b] = complex(wn), complex(ik * dwn)
    return out


@pytest.mark.parametrize("kh", [0.004, 0.05, 0.5, 5.0])
def test_small_kh_solve_precision(kh):
    """The bounded-basis 4x4 solve loses digits as kH -> 0 (det ~ (kH)^4); at the smallest
    quadrature node (kH ~ 0.005: the first panel is [0, 0.5/H]) it keeps 1e-11."""
    h, x, xp = 2.0, 0.6, 1.3
    k = kh / h
    jet = greens.wall_jet(k, x, xp, h, greens.MODE_SLIT)
    ref = _wall_nn_mpmath(k, x, xp, h)
    scale = abs(ref["nn"])
    assert abs(jet[0, 0, 0, 0] - ref["nn"]) < 1e-11 * scale
    assert abs(jet[0, 0, 1, 1] - ref["ll"]) < 1e-11 * scale
    assert abs(jet[0, 0, 0, 1] - ref["nl"]) < 1e-11 * scale
    nodes, _ = greens.k_nodes(x + xp, 0.0, h)
    assert nodes.min() * h > 0.003
