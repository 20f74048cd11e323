"""Exact sphere–wall strain problems by least-squares collocation in bispherical coordinates.

One rigid sphere (radius 1) above a plane wall, the flow written as v = r p / 2 + w with p, w
harmonic (O'Neill, Mathematika 11:67, 1964), expanded in bispherical harmonics
s^1/2 sinh((n+1/2)(alpha - xi) or xi) P_n^m(cos eta) and fitted to the surface data on the wall and
the sphere; forces, torques and particle stresslets follow from the surface tractions.  It supplies
X^G, Y^G, Y^H, X^M, Y^M, Z^M of :mod:`chainslit.hydro.lubrication` for eps >= 0.02 (no published values);
the multipole method of :mod:`chainslit.hydro.multipole` confirms them to 1e-14 at eps = 1 and 0.5
(tests/hydro/test_multipole.py).
"""
import functools

import numpy as np
import scipy.linalg as sla
from numpy.polynomial.legendre import leggauss
from scipy.special import assoc_legendre_p_all

__all__ = ["STRAINS", "alpha", "fields", "harmonics", "sphere_loads", "strain_scalars"]


def alpha(eps):
    """Bispherical coordinate of the sphere, cosh(alpha) = 1 + eps, without cancellation."""
    return np.log1p(eps + np.sqrt(eps * (2.0 + eps)))


def harmonics(fam, nmin, nmax, al, c, xi, mu):
    """s^1/2 f(xi) P_n^fam(mu) and its (d/drho, d/dz) for f = f_wall, f_sphere; shape (K, 2 (nmax-nmin+1))."""
    leg = assoc_legendre_p_all(nmax, fam, mu, norm=True, diff_n=1)
    q, dq = leg[0, nmin:, fam, :].T, leg[1, nmin:, fam, :].T
    kk = np.arange(nmin, nmax + 1) + 0.5
    den = -np.expm1(-2.0 * kk * al)
    e1, e2 = np.exp(-kk * xi), np.exp(-kk * (2.0 * al - xi))
    e3, e4 = np.exp(-kk * (al - xi)), np.exp(-kk * (al + xi))
    radial = (((e1 - e2) / den, -kk * (e1 + e2) / den), ((e3 - e4) / den, kk * (e3 + e4) / den))
    sn = np.sqrt(1.0 - mu**2)[:, None]
    s = (np.cosh(xi) - mu)[:, None]
    out = [[], [], []]
    for f, df in radial:
        g = np.sqrt(s) * f * q
        g_xi = (0.5 * np.sinh(xi) / np.sqrt(s) * f + np.sqrt(s) * df) * q
        g_eta = 0.5 * sn / np.sqrt(s) * f * q - np.sqrt(s) * f * dq * sn
        out[0].append(g)
        out[1].append((-sn * np.sinh(xi) * g_xi + (mu[:, None] * np.cosh(xi) - 1.0) * g_eta) / c)
        out[2].append(((1.0 - np.cosh(xi) * mu[:, None]) * g_xi - np.sinh(xi) * sn * g_eta) / c)
    return [np.hstack(o) for o in out]


def fields(m, nmax, al, c, xi, mu):
    """Velocity (Vr, Vp, Vz), divergence D, pressure p, vorticity (Or, Op, Oz) per unknown coefficient.

    Representation v = r p / 2 + w (p, w harmonic; O'Neill 1964): v_rho = (rho p/2 + Ua + Ub) cos m phi,
    v_phi = (Ub - Ua) sin m phi, v_z = (z p/2 + W) cos m phi with p, W of order m, Ua of order m-1 and
    Ub of order m+1 (Ua absent and v_phi = 0 for m = 0).
    """
    s = np.cosh(xi) - mu
    r, z = (c * np.sqrt(1.0 - mu**2) / s)[:, None], (c * np.sinh(xi) / s)[:, None]
    g, gr, gz = harmonics(m, m, nmax, al, c, xi, mu)
    zero = 0.0 * g
    cols = [(0.5 * r * g, zero, 0.5 * z * g, 1.5 * g + 0.5 * (r * gr + z * gz), g,
             -m * z / (2 * r) * g, 0.5 * (r * gz - z * gr), 0.5 * m * g),               # p
            (zero, zero, g, gz, zero, -m / r * g, -gr, zero)]                            # W
    sg = 1.0 if m else 0.0
    g, gr, gz = harmonics(m + 1, m + 1, nmax, al, c, xi, mu)                            # Ub
    cols.append((g, sg * g, 0 * g, gr + (m + 1) * g / r, 0 * g, -sg * gz, gz, sg * (gr + g / r) + m * g / r))
    if m:
        g, gr, gz = harmonics(m - 1, m - 1, nmax, al, c, xi, mu)                        # Ua
        cols.append((g, -g, 0 * g, gr - (m - 1) * g / r, 0 * g, gz, gz, -(gr + g / r) + m * g / r))
    return [np.hstack([col[j] for col in cols]) for j in range(8)], r[:, 0], z[:, 0]


EZ = np.array([0.0, 0.0, 1.0])
STRAINS = {0: np.diag([-0.5, -0.5, 1.0]), 1: np.array([[0, 0, 0.5], [0, 0, 0], [0.5, 0, 0]]),
            2: np.diag([1.0, -1.0, 0.0])}


def sphere_loads(m, eps, u=(0.0, 0.0, 0.0), omega=(0.0, 0.0, 0.0), e=None, fac=15.0):
    """Force, torque and particle stresslet ON the sphere (a = 1) with surface data U + Omega x x' - E.x'.

    Frame: wall z = 0, sphere centre (0, 0, 1 + eps); the data must belong to azimuthal order m
    (e.g. m = 0: U = e_z, E = STRAINS[0]; m = 1: U = e_x, Omega = e_y, STRAINS[1]; m = 2: STRAINS[2]).
    The harmonic functions of :func:`fields` are expanded in s^1/2 sinh((n+1/2)(alpha-xi) or xi)
    P_n^k(cos eta), n <= fac/alpha + 8; the data on the wall (0) and on the sphere and div v = 0 (div v is
    harmonic) are imposed in the least-squares sense at Gauss-Legendre nodes.  Traction:
    sigma.n = -p n + (omega - 2 Omega) x n - 2 E.n; particle stresslet
    S = int sym(x' sigma.n) dS + 2 V E (Batchelor 1970; the velocity term).  Relative accuracy ~1e-9.
    """
    u, omega = np.asarray(u, float), np.asarray(omega, float)
    e_mat = np.zeros((3, 3)) if e is None else np.asarray(e, float)
    al, c, h = alpha(eps), np.sqrt(eps * (2.0 + eps)), 1.0 + eps
    nmax = int(np.ceil(fac / al)) + 8
    mu, w = leggauss(nmax + 8)
    keys = (0, 2, 3) if m == 0 else (0, 1, 2, 3)
    rows, rhs = [], []
    for xi in (0.0, al):
        f, rho, z = fields(m, nmax, al, c, xi, mu)
        sc = (np.sqrt(w) / np.sqrt(np.cosh(xi) - mu))[:, None]
        hloc = (c / (np.cosh(xi) - mu))[:, None]
        ph = np.pi / (2 * max(m, 1))
        x0 = np.stack([rho, 0 * rho, z - h], 1)
        x1 = np.stack([rho * np.cos(ph), rho * np.sin(ph), z - h], 1)
        v0, v1 = (u + np.cross(omega, xx) - xx @ e_mat.T for xx in (x0, x1))
        data = (v0[:, 0], -v1[:, 0] * np.sin(ph) + v1[:, 1] * np.cos(ph), v0[:, 2])
        for j in keys:
            rows.append(f[j] * sc * (hloc if j == 3 else 1.0))   # D times the local metric
            rhs.append((data[j] if (xi > 0 and j < 3) else 0.0 * rho) * sc[:, 0])
    a_mat = np.vstack(rows)
    scale = 1.0 / np.linalg.norm(a_mat, axis=0)
    x = scale * sla.lstsq(a_mat * scale, np.concatenate(rhs), lapack_driver="gelsy")[0]
    p, o_r, o_p, o_z = (f[j] @ x for j in (4, 5, 6, 7))          # f, rho, z: sphere (last xi)
    dsurf = c**2 / (np.cosh(al) - mu) ** 2 * w * (2.0 * np.pi / 8)
    force, torque, stress = np.zeros(3), np.zeros(3), np.zeros((3, 3))
    for ph in 2.0 * np.pi * np.arange(8) / 8:
        er, ep, ez = np.array([np.cos(ph), np.sin(ph), 0.0]), np.array([-np.sin(ph), np.cos(ph), 0.0]), EZ
        xs = rho[:, None] * er + (z - h)[:, None] * ez                 # = outward normal (a = 1)
        om = (np.outer(o_r * np.sin(m * ph), er) + np.outer(o_p * np.cos(m * ph), ep)
              + np.outer(o_z * np.sin(m * ph), ez))
        t = -(p * np.cos(m * ph))[:, None] * xs + np.cross(om - 2.0 * omega, xs) - 2.0 * xs @ e_mat
        force += dsurf @ t
        torque += dsurf @ np.cross(xs, t)
        stress += np.einsum("k,ki,kj->ij", dsurf, xs, t)
    stress = 0.5 * (stress + stress.T) - np.trace(stress) / 3.0 * np.eye(3) + 8.0 * np.pi / 3.0 * e_mat
    return force, torque, stress


@functools.lru_cache(maxsize=512)
def strain_scalars(eps):
    """(X^G, Y^G, Y^H, X^M, Y^M, Z^M) from the three strain problems (solver frame, d_JO = -e_z).

    From the tensor forms: F_z(E0) = -4 pi X^G, F_x(E1) = -4 pi Y^G, T_y(E1) = 8 pi Y^H (loads on the
    sphere, a = 1) and S_p = (20/3) pi [X^M, Y^M, Z^M] E for E0, E1, E2 = STRAINS[0, 1, 2].
    """
    f0, _, s0 = sphere_loads(0, eps, e=STRAINS[0])
    f1, t1, s1 = sphere_loads(1, eps, e=STRAINS[1])
    _, _, s2 = sphere_loads(2, eps, e=STRAINS[2])
    pi = np.pi
    return (-f0[2] / (4 * pi), -f1[0] / (4 * pi), t1[1] / (8 * pi),
            3 * s0[2, 2] / (20 * pi), 3 * s1[0, 2] / (10 * pi), 3 * s2[0, 0] / (20 * pi))
