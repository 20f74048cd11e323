"""Chains under slit-multipole (chainslit.hydro.multichain): each transformation, then the whole.

Independent truth: the FTS engine slit-fts (a separate code: Fourier–Bessel
Green's-function derivatives with Faxén operators) at L = 2, where both are
the same truncation; the exact touching doublet (Stimson & Jeffery 1926, Nir &
Acrivos 1973 via chainslit.hydro.pairlub); brute-force angular quadrature; rotation
invariance of free space.
"""
import math
from itertools import pairwise

import numpy as np
import pytest

import chainslit
from chainslit.chain.geometry import orientation
from chainslit.hydro import multichain as mc
from chainslit.hydro import multipole as mp
from chainslit.hydro.greens import MIRROR11
from chainslit.hydro.pairlub import doublet_map, doublet_resistance_exact

A = 0.5


def test_bessel_angular_integral_matches_brute_force_quadrature():
    """wall_pair's 2 pi i^n J_n(k rho) e^{-in phi} equals a direct trapezoid over the q angle."""
    deg, xt, xs, rv, h = 2, 1.1, 0.7, np.array([0.6, -0.4]), 2.5
    blk = mc.wall_pair(deg, xt, xs, rv, h)
    k, wk = mp.k_rule(min(xt + xs, 2 * h - xt - xs), h, deg, float(np.hypot(*rv)))
    nphi, acc = 96, 0.0
    for j in range(nphi):      # integrand ~ e^{i k rho cos}: 96 points exact to ~1e-16 here
        ph = 2 * np.pi * j / nphi
        kern = mp.wall_kernel(mp.basis_data(deg, None, ph), k, xt, xs, h)
        phase = np.exp(1j * k * (rv[0] * np.cos(ph) + rv[1] * np.sin(ph)))
        acc = acc + np.einsum("k,kab->ab", wk * k * phase / (2 * np.pi * nphi), kern)
    assert np.abs(acc - blk).max() < 1e-12 * np.abs(blk).max()


def test_rotation_is_unitary_and_one_sphere_paths_agree():
    deg = 3
    u = mc.rotation(deg, mc.axis_frame([0.3, 0.5, 0.8]))
    assert np.abs(u.conj().T @ u - np.eye(len(u))).max() < 1e-12
    for L in (2, 4):     # full basis (all sectors, chain code) vs one sector at a time
        r_chain = mc.chain_resistance(L, np.array([[0.8, 0.0, 0.0]]), [0.3, 0.5, 0.8], 2.0)
        r_sector = mp.resistance(L, 0.8, 2.0)
        assert np.abs(r_chain - r_sector).max() < 1e-12 * np.abs(r_sector).max()


_NEAR_CONTACT_X = 0.5 + math.sin(1.0) + 1e-8       # n = 3, p_x = sin 1: lowest gap 1e-8 d


@pytest.mark.parametrize("n,h,x,theta,phi", [(1, 1.3, 0.6, 1.0, 0.7), (2, 4.0, 1.3, 1.0, 0.7),
                                             (5, 6.0, 2.0, 0.4, 1.9), (3, 3.5, 1.6, 1.4, 0.3),
                                             (3, 5.0, _NEAR_CONTACT_X, 1.0, 0.0)])
@pytest.mark.parametrize("lub", [False, True])
def test_order_two_is_the_fts_engine(n, h, x, theta, phi, lub):
    """L = 2 spans constant and linear densities: exactly FTS (measured agreement ~1e-15).

    slit-fts builds the FTS grand mobility from Green's-function derivatives and
    inverts it; slit-multipole projects the same 11 functions per sphere and
    inverts the Galerkin matrix: in the same 11-dimensional space the two
    coincide, and the lubrication differences R_exact - R^sw_L are then equal
    too.  slit-fts's touching-pair correction is the one difference, switched off.
    """
    p = orientation(theta, phi)
    r = chainslit.chain_response(n, h, x, p, model="slit-multipole", L=2, lubrication=lub)
    f = chainslit.chain_response(n, h, x, p, model="slit-fts", lubrication=lub,
                              pair_correction=False)
    assert np.abs(r.U - f.U).max() < 1e-11
    assert np.abs(r.Omega - f.Omega).max() < 1e-11
    assert np.abs(r.S - f.S).max() < 1e-11 * np.abs(f.S).max()


def _doublet(L):
    centres = np.array([[-A, 0.0, 0.0], [A, 0.0, 0.0]])
    r = mc.chain_resistance(L, centres, [1.0, 0.0, 0.0], math.inf, "none")
    pi = doublet_map(A)
    return pi.T @ r @ pi


def test_free_doublet_converges_to_the_exact_touching_doublet():
    """Axial drag per sphere -> 0.64514 (Stimson & Jeffery 1926), all entries -> exact.

    Galerkin resistances increase monotonically with L; no sphere–sphere
    lubrication is added (rigid doublet), so convergence at contact is
    algebraic: measured error of the axial drag 2.3e-3 (L=3), 1e-4 (L=6),
    4e-6 (L=8).  The exact doublet's constants are known to ~1e-5.
    """
    ex = doublet_resistance_exact(A)
    axial = [_doublet(L)[0, 0] / (12 * np.pi * A) for L in (2, 3, 4, 6, 8)]
    assert all(b > a for a, b in pairwise(axial))
    assert abs(axial[-1] - 0.64514) < 2e-5
    r8 = _doublet(8)
    diag = np.diag(ex)
    assert np.all(np.abs(np.diag(r8) - diag) < 2e-3 * np.abs(diag))
    assert abs(r8[1, 1] / (12 * np.pi * A) - 0.72466) < 1e-4          # broadside


def test_free_space_is_rotation_invariant():
    """The same doublet along any p: resistance about the axis frame unchanged (~1e-13)."""
    ref = _doublet(4)
    p = np.array([0.3, 0.6, 0.74])
    p /= np.linalg.norm(p)
    r = mc.chain_resistance(4, np.outer([-A, A], p), p, math.inf, "none")
    frame = mc.axis_frame(p)
    rot11 = np.zeros((22, 22))
    from chainslit.hydro.fts import SYM5
    q5 = np.einsum("aij,ik,jl,bkl->ab", SYM5, frame, frame, SYM5)    # SYM5 in the new frame
    for k in range(2):
        o = 11 * k
        rot11[o:o + 3, o:o + 3] = frame
        rot11[o + 3:o + 6, o + 3:o + 6] = frame
        rot11[o + 6:o + 11, o + 6:o + 11] = q5.T
    r_body = doublet_map(A).T @ rot11.T @ r @ rot11 @ doublet_map(A)
    assert np.abs(r_body[:6, :6] - ref[:6, :6]).max() < 1e-11 * np.abs(ref).max()


def test_chain_mirror_symmetry_and_positive_definite():
    """x -> H - x with p_x -> -p_x maps R by MIRROR11 per sphere (the S4 symmetry)."""
    h, x, p = 3.0, 1.2, orientation(1.1, 0.5)
    offs = np.array([-0.5, 0.5])[:, None] * p
    r = mc.chain_resistance(3, offs + np.array([x, 0.0, 0.0]), p, h)  # (2, 3) + (3,): broadcast
    pm = p * np.array([-1.0, 1.0, 1.0])
    offm = np.array([-0.5, 0.5])[:, None] * pm
    rm = mc.chain_resistance(3, offm + np.array([h - x, 0.0, 0.0]), pm, h)
    d = np.concatenate([MIRROR11, MIRROR11])
    assert np.abs(rm - d[:, None] * r * d[None, :]).max() < 1e-10 * np.abs(r).max()
    assert np.linalg.eigvalsh(r).min() > 0


def test_chain_converges_in_L():
    """N = 2 in a slit: successive changes of S_xy shrink (measured 0.025, 0.006, 0.0014)."""
    p = orientation(math.radians(80), math.radians(60))
    s = [chainslit.chain_response(2, 4.0, 2.0, p, model="slit-multipole", L=L).S[0, 1]
         for L in (2, 3, 4, 5)]
    steps = np.abs(np.diff(s))
    assert steps[1] < 0.5 * steps[0] and steps[2] < 0.5 * steps[1]


def test_tabulate_with_slit_multipole(tmp_path):
    """`chainslit tabulate --model slit-multipole --L 3` builds a store that records L and
    answers within its own measured interpolation error of the direct engine."""
    from chainslit.cli import main as cli
    from chainslit.tables.table import find_table

    out = tmp_path / "mp"
    assert cli.main(["tabulate", "--n", "1", "--h", "2.4", "--model", "slit-multipole",
                     "--L", "3", "--resolution", "tiny", "--out", str(out),
                     "--scheduler", "serial", "--check-samples", "40"]) == 0
    table = find_table(1, 2.4, path=str(out), model="slit-multipole", L=3)
    meta = table.meta
    assert meta["options"] == {"L": 3} and "--L 3" in meta["command"]
    p = orientation(0.3, 1.1)
    direct = chainslit.chain_response(1, 2.4, 0.9, p, model="slit-multipole", L=3)
    _u, om, s = table.response(np.array([0.9]), p[None])
    err = meta["interpolation_error"]["bands"]["gap >= 1e-3"]["max"]
    assert np.abs(om[0] - direct.Omega).max() <= 2 * err
    assert np.abs(s[0] - direct.S).max() / chainslit.S_INF <= 2 * err


@pytest.mark.parametrize("L, h, walls", [(2, 3.0, "slit"), (4, 1.3, "slit"), (6, math.inf, "lower"),
                                         (9, 2.4, "slit")])
def test_one_sphere_sector_solve_equals_the_full_solve(L, h, walls):
    """One sphere: the sector-by-sector compiled solve against numpy's solve of the whole
    Galerkin matrix (rotations about e_x commute with the walls)."""
    deg = L - 1
    g = mc.galerkin_matrix(L, np.array([[0.61, 0.0, 0.0]]), np.array([1.0, 0.0, 0.0]), h, walls)
    x1 = mp.scaled_projections(mp.basis_data(deg), 0.5)
    full = (x1.conj().T @ np.linalg.solve(g, x1)).real
    got = mc.one_sphere_resistance(deg, g, x1)
    assert np.abs(got - full).max() <= 1e-13 * np.abs(full).max()
