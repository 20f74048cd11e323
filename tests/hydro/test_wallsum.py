"""The fast wall sums (chainslit.hydro.wallsum) against the per-k multipole reference.

Independent truth: the per-k kernel of chainslit.hydro.multipole (wall_source /
wall_target, multiplied per k node and weighted per entry by the Bessel
angular factor, which test_multichain checks against brute-force angular
quadrature), summed on one global k rule; the per-sector single-sphere
resistance of multipole; scipy's Bessel functions.
"""
import math

import numpy as np
import pytest
from scipy.special import j0, j1, jv

import chainslit
from chainslit.chain.geometry import orientation, sphere_centres
from chainslit.hydro import multichain as mc
from chainslit.hydro import multipole as mp
from chainslit.hydro import wallsum as ws

reference_wall_blocks = mc.reference_wall_blocks


@pytest.mark.parametrize("nmax", [4, 8, 16])
def test_bessel_table_matches_scipy(nmax):
    z = np.concatenate([[0.0], np.geomspace(1e-6, 1.0, 40), np.linspace(1.0, 250.0, 400)])
    got = ws.bessel_table(nmax, z, j0(z), j1(z))
    ref = jv(np.arange(nmax + 1)[:, None], z[None, :])
    assert np.abs(got - ref).max() < 5e-15        # |J_n| <= 1: absolute; measured 3.8e-15


_CASES = [(3, 5, 7.0, 1.3, (0.3, 0.6)), (2, 3, 3.0, 1.0, (0.2, -0.5)), (3, 2, math.inf, 0.8, (0.1, 0.3)),
          (5, 3, 4.0, 1.2, (0.5, 0.5)), (7, 2, 2.5, 0.9, (0.3, 0.0)), (3, 4, 100.0, 1.101, (0.4, 0.2)),
          (1, 3, 1.2 * 3, 1.6, (0.9, 0.1)), (3, 3, 3.0, 1.5, (1.0, 0.0))]


@pytest.mark.parametrize("deg, n, h, x, pxy", _CASES)
def test_blocks_match_the_per_k_reference(deg, n, h, x, pxy):
    """Every block of every pair (p = (p_x, p_y, p_z), p_z >= 0), a vertical chain (rho = 0) and
    one wall included; measured <= 2e-12
    relative to the largest entry (the two sums differ only in their k grids and order)."""
    p = np.array([*pxy, math.sqrt(max(0.0, 1.0 - pxy[0] ** 2 - pxy[1] ** 2))])
    centres = sphere_centres(n, x, p)
    pairs = [(t, s) for t in range(n) for s in range(t + 1)]
    ref = reference_wall_blocks(deg, centres, h, pairs)
    got = ws.wall_blocks(deg, centres, h, pairs)
    scale = max(np.abs(ref[q]).max() for q in pairs)
    assert max(np.abs(got[q] - ref[q]).max() for q in pairs) < 1e-10 * scale


def _response(n, h, x, p, L, reference):
    saved = (mc.wall_blocks, mc.single_wall_resistance)
    if reference:
        mc.wall_blocks, mc.single_wall_resistance = reference_wall_blocks, mp.single_wall_resistance
    try:
        r = chainslit.chain_response(n, h, x, p, model="slit-multipole", L=L)
    finally:
        mc.wall_blocks, mc.single_wall_resistance = saved
    return np.concatenate([r.U, r.Omega, r.S.ravel()])


@pytest.mark.parametrize("n, h, x, p", [
    (1, 1.3, 0.6, (1.0, 0.0, 0.0)), (2, 4.0, 1.3, orientation(1.0, 0.7)),
    (5, 6.0, 2.0, orientation(0.4, 1.9)), (3, 3.5, 1.6, orientation(1.4, 0.3)),
    (3, 5.0, 0.5 + math.sin(1.0) + 1e-8, orientation(1.0, 0.0)),
    (4, 100.0, 1.101, (0.4, 0.2, math.sqrt(0.8))), (2, 2.5, 0.9, (0.3, 0.0, math.sqrt(0.91)))])
@pytest.mark.parametrize("L", [3, 4, 6])
def test_chain_response_matches_the_reference_engine(n, h, x, p, L):
    """U, Omega, S of slit-multipole with the fast sums against the same model on the per-k
    reference and the per-sector single-wall resistance; measured <= 4e-14 of max |S|."""
    p = np.asarray(p, dtype=float)
    fast, ref = _response(n, h, x, p, L, False), _response(n, h, x, p, L, True)
    assert np.abs(fast - ref).max() < 1e-10 * np.abs(ref[6:]).max()


def test_fast_single_wall_resistance_is_the_per_sector_one():
    """Up to L = 14, where the scaled constants a^l / l! fall below 1e-15 of the largest
    (they must still count; measured 1e-12)."""
    for L in (2, 4, 7, 14):
        for height in (0.5 + 1e-6, 0.6, 2.0):
            fast = mc.single_wall_resistance(L, height)
            ref = mp.single_wall_resistance(L, height)
            assert np.abs(fast - ref).max() < 1e-10 * np.abs(ref).max()


def test_batched_single_wall_resistances_match_one_at_a_time():
    heights = [0.5 + 1e-6, 0.52, 0.9, 3.0]
    batch = mc.single_wall_resistances(4, heights)
    for h_, r in zip(heights, batch, strict=True):
        ref = mp.single_wall_resistance(4, h_)
        assert np.abs(r - ref).max() < 1e-10 * np.abs(ref).max()


def test_one_sphere_in_a_slit_at_high_order_is_the_per_sector_one():
    for L in (12, 16):
        for x, h in ((0.515, 1.05), (1.3, 7.0)):
            fast = mc.chain_resistance(L, np.array([[x, 0.0, 0.0]]), [1.0, 0.0, 0.0], h)
            ref = mp.resistance(L, x, h)
            assert np.abs(fast - ref).max() < 1e-10 * np.abs(ref).max()


@pytest.mark.parametrize("deg, x, h", [(1, 0.5001, 1.2), (3, 2.0, 7.0), (9, 0.7, 3.5)])
def test_compiled_small_k_fields_match_the_reference(deg, x, h):
    """The compiled source and target fields of the kH < SMALL_KH nodes against
    multipole.wall_source / wall_target (numpy, the reference); measured <= 4e-15 relative."""
    bt = ws.basis_tables(deg)
    k = np.geomspace(1e-4, ws.SMALL_KH, 7) / h
    w, t = ws._small_fields(bt, k, x, h, 0.5)
    w_ref, t_ref = mp.wall_source(bt["sd"], k, x, h), mp.wall_target(bt["sd"], k, x, h)
    assert np.abs(w - w_ref).max() <= 1e-13 * np.abs(w_ref).max()
    assert np.abs(t - t_ref).max() <= 1e-13 * np.abs(t_ref).max()


def test_vectorised_basis_values_match_per_label_harmonics():
    """multipole.basis_values (one call for all distinct Y_lm) against scipy per label."""
    from scipy.special import sph_harm_y

    labels = mp.basis_labels(4)
    th, ph = np.linspace(0.1, 3.0, 9), np.linspace(-3.0, 6.0, 9)
    got = mp.basis_values(labels, th, ph)
    for b, (mu, l, m) in enumerate(labels):
        ref = sph_harm_y(l, m, th, ph)[:, None] * mp.E_MU[mu][None, :]
        assert np.abs(got[b] - ref).max() < 1e-15


@pytest.mark.parametrize("two", [True, False])
def test_response_columns_are_the_entries_of_the_full_wall_response(two):
    """The compact per-coupling response (the primitives' linear maps written out) equals the
    full one's entries to rounding, and the cached
    coupling pattern holds every entry that is non-zero at the nodes of a real k rule."""
    k, _ = mp.k_rule(0.9, 3.0 if two else math.inf, 3)
    h = 3.0 if two else 0.0
    nsrc = len(ws.SOURCE_PRIMS) if two else 5
    full = ws.wall_response(k, h, two)[:, :, :nsrc].reshape(len(k), -1)
    cb, cb_index = ws._couplings(two)
    got = ws.wall_response_columns(k, h, two, cb // nsrc, cb % nsrc)
    assert np.abs(got - full[:, cb]).max() <= 1e-15 * np.abs(full).max()   # measured 1.3e-18
    assert not np.any(full[:, cb_index < 0])
