"""Rigid chains under "slit-multipole": the order-L multipole system of N spheres.

The one-sphere pieces are in :mod:`engine.multipole`; this module couples the
spheres of a chain (paper Sec. II A; hydrodynamics.md §3):

* free-space sphere–sphere blocks (the displacement theorems): computed in
  the frame whose polar axis is the chain orientation p, where the two
  surfaces do not overlap along the axis and the free Green's function
  factorises in the Cartesian representation (multipole.free_pair_kernel);
  the frame is rotated back to the lab basis by the exact unitary change of
  basis U(p) within each harmonic degree (quadrature on the sphere);
* wall blocks between spheres i and j: the per-k reflection kernel of
  multipole.wall_kernel at q-angle 0, each (target sector M, source sector M')
  entry multiplied by the angular integral
      int dphi_q e^{-i(M - M') phi_q} e^{i q.rho_ij} = 2 pi i^n J_n(k rho) e^{-i n phi_ij},
  n = M - M' (rotation invariance fixes the phi_q dependence of the kernel);
* the grand resistance R_L = X^H G^-1 X (11N x 11N, engine.fts convention) of
  the Galerkin matrix G, then sphere–wall lubrication per sphere by pair
  superposition as for one sphere.  No sphere–sphere lubrication: the chain
  is rigid (paper Sec. II A: "for rigid arrays of spheres, the sphere-sphere
  lubrication corrections are not needed").

Units: d = 1 (a = 0.5), eta = 1.
"""
import functools
import math

import numpy as np
from scipy.special import jv

from engine import multipole as mp
from engine.fts import A_RADIUS

K_CHUNK = 64
"""k nodes per batch of wall kernels (memory ~ K_CHUNK nb^2 complex numbers)."""


def axis_frame(p):
    """(3, 3) orthonormal right-handed frame with columns (p, e2, e3)."""
    p = np.asarray(p, dtype=float)
    p = p / np.linalg.norm(p)
    helper = np.eye(3)[int(np.argmin(np.abs(p)))]
    e2 = np.cross(helper, p)
    e2 /= np.linalg.norm(e2)
    return np.stack([p, e2, np.cross(p, e2)], axis=1)


def rotation(deg, frame):
    """U (nb, nb): lab-basis functions in the basis whose polar axis is frame[:, 0].

    U[a', a] = <phi^loc_a', phi^lab_a> on the unit sphere; both bases span the
    rotation-invariant space of degree <= deg components, so U is unitary and
    G_lab = U^H G_loc U.
    """
    labels = mp.basis_labels(deg)
    u_loc, w, th_loc, ph_loc = mp._sphere_rule(deg + 3, 2 * deg + 6)
    u_lab = u_loc @ frame.T
    th = np.arccos(np.clip(u_lab[:, 0], -1.0, 1.0))
    ph = np.arctan2(u_lab[:, 2], u_lab[:, 1])
    lab = mp.basis_values(labels, th, ph)                              # (nb, n, 3)
    loc = mp.basis_values(labels, th_loc, ph_loc) @ frame.T            # vectors to lab
    return np.einsum("n,anj,bnj->ab", w, loc.conj(), lab)


@functools.lru_cache(maxsize=256)
def free_pair_local(deg, dist, tol_scale=1.0, a=A_RADIUS):
    """Free-space Galerkin block (nb, nb) between two spheres on the polar axis,
    the target ``dist`` (d) above the source, in the axis frame."""
    sd = mp.basis_data(deg)
    k, wk = mp.k_rule(dist, math.inf, deg, 0.0, tol_scale)
    blk = np.einsum("k,kab->ab", wk * k / (2.0 * math.pi), mp.free_pair_kernel(sd, k, dist, a))
    return blk * (sd["sector"][:, None] == sd["sector"][None, :])


def wall_pair(deg, xt, xs, rho_vec, h, a=A_RADIUS, tol_scale=1.0):
    """Wall-reflection Galerkin block (nb, nb) of target sphere (height xt) and source (xs).

    rho_vec: lateral offset (y, z) of the target from the source (d); h finite:
    two walls, h = inf: the lower wall only.
    """
    sd = mp.basis_data(deg)
    rho = float(math.hypot(rho_vec[0], rho_vec[1]))
    s_min = xt + xs if not math.isfinite(h) else min(xt + xs, 2.0 * h - xt - xs)
    k, wk = mp.k_rule(s_min, h, deg, rho, tol_scale)
    n = sd["sector"][:, None] - sd["sector"][None, :]
    weight = wk * k / (2.0 * math.pi)
    orders = np.arange(int(n.min()), int(n.max()) + 1)
    phi = math.atan2(rho_vec[1], rho_vec[0])
    fac = (1j ** orders) * np.exp(-1j * orders * phi)
    out = np.zeros(n.shape, dtype=complex)
    for lo in range(0, len(k), K_CHUNK):                 # bounded memory at large L
        kc, wc = k[lo:lo + K_CHUNK], weight[lo:lo + K_CHUNK]
        kern = mp.wall_kernel(sd, kc, xt, xs, h, a)
        if rho == 0.0:
            out += np.einsum("k,kab->ab", wc, kern) * (n == 0)
            continue
        bes = jv(orders[None, :], kc[:, None] * rho)                   # (nk, n_orders)
        ang = (bes * fac[None, :] * wc[:, None])[:, n - orders[0]]     # (nk, nb, nb)
        out += np.einsum("kab,kab->ab", ang, kern)
    return out


def galerkin_matrix(L, centres, p, h, walls="slit", a=A_RADIUS, tol_scale=1.0):
    """Galerkin matrix G (N nb, N nb) of a straight chain of touching-or-apart spheres
    on the line through ``centres`` along p (lab basis, walls "slit", "lower", "none")."""
    deg = mp.check_order(L) - 1
    sd = mp.basis_data(deg)
    nb, n = len(sd["labels"]), len(centres)
    g = np.zeros((n * nb, n * nb), dtype=complex)
    self_free = a ** 3 * (sd["free"] + np.outer(sd["null"], sd["null"].conj()))
    frame = axis_frame(p)
    umat = rotation(deg, frame) if n > 1 else None
    hh = h if walls == "slit" else math.inf
    for t in range(n):
        st = slice(t * nb, (t + 1) * nb)
        g[st, st] += self_free
        for s in range(t + 1):
            ss = slice(s * nb, (s + 1) * nb)
            blk = np.zeros((nb, nb), dtype=complex)
            if s != t:
                d = centres[t] - centres[s]
                dist = float(np.linalg.norm(d))
                if d @ frame[:, 0] < 0:
                    raise ValueError("centres must be ordered along p")
                blk += umat.conj().T @ free_pair_local(deg, round(dist, 12), tol_scale, a) @ umat
            if walls != "none":
                blk += wall_pair(deg, centres[t, 0], centres[s, 0],
                                 centres[t, 1:] - centres[s, 1:], hh, a, tol_scale)
            g[st, ss] += blk
            if s != t:
                g[ss, st] += blk.conj().T
    return 0.5 * (g + g.conj().T)


def chain_resistance(L, centres, p, h, walls="slit", a=A_RADIUS, tol_scale=1.0):
    """Grand resistance R_L (11N, 11N) of the spheres at order L, no lubrication."""
    deg = mp.check_order(L) - 1
    sd = mp.basis_data(deg)
    centres = np.asarray(centres, dtype=float)
    n, nb = len(centres), len(sd["labels"])
    g = galerkin_matrix(L, centres, p, h, walls, a, tol_scale)
    x1 = mp.scaled_projections(sd, a)
    x = np.zeros((n * nb, 11 * n), dtype=complex)
    for k in range(n):
        x[k * nb:(k + 1) * nb, 11 * k:11 * k + 11] = x1
    res = (x.conj().T @ np.linalg.solve(g, x)).real
    return 0.5 * (res + res.T)


def lubricated_resistance(L, centres, p, h, lubrication=True, a=A_RADIUS, tol_scale=1.0):
    """(R0, squeeze) for the registry: R_L plus the per-sphere wall corrections.

    ``squeeze`` holds (kappa, g (11N,), (sphere, wall)) as engine.registry
    expects; h = inf means free space (no walls, no corrections).
    """
    centres = np.asarray(centres, dtype=float)
    n = len(centres)
    if not math.isfinite(h):
        return chain_resistance(L, centres, p, h, "none", a, tol_scale), []
    if n == 1:
        res = mp.resistance(L, centres[0, 0], h, "slit", a, tol_scale)
    else:
        res = chain_resistance(L, centres, p, h, "slit", a, tol_scale)
    squeeze = []
    if lubrication:
        for k in range(n):
            d, sq = mp.wall_lubrication(L, centres[k, 0], h, a, tol_scale)
            res[11 * k:11 * k + 11, 11 * k:11 * k + 11] += d
            for kappa, g, (_, wall) in sq:
                gg = np.zeros(11 * n)
                gg[11 * k:11 * k + 11] = g
                squeeze.append((kappa, gg, (k, wall)))
    return res, squeeze
