"""Exact orientation structure: the whole (x, theta, phi) dependence as 11 functions.

See docs/reduction.md.  With p = (c, s cos psi, s sin psi), c = p_x,
s = sqrt(1 - c^2) and Q(psi) the rotation about e_x taking p0 = (c, s, 0) to p,
the body-frame forcing is Q^T E Q = cos(psi) E_A - sin(psi) E_B with
E_A = (xy + yx)/2 (the shear's strain) and E_B = (xz + zx)/2.  The mirror
z -> -z of the plane (e_x, p0) makes

    E_A:  U'_A = (u1, u2, 0), Omega'_A = (0, 0, w3), S_A = {s11, s12, s22}
    E_B:  U'_B = (0, 0, u3),  Omega'_B = (w1, w2, 0), S_B = {s13, s23}

so that, with gammadot = 1,

    U' = Q[cos psi U'_A - sin psi U'_B],  Omega = Omega_inf + Q[cos psi Omega'_A - sin psi Omega'_B],
    S = Q[cos psi S_A - sin psi S_B] Q^T.

The 11 functions of (x, c) are stored in the order of :data:`FUNCTION_NAMES`.
"""
import math

import numpy as np

from chainslit.chain.registry import Response, chain_system
from chainslit.hydro.rigid import E_SHEAR, OMEGA_SHEAR, solve_rigid

FUNCTION_NAMES = ("u1", "u2", "w3", "s11", "s12", "s22", "u3", "w1", "w2", "s13", "s23")
E_B = 0.5 * (np.outer([1.0, 0, 0], [0, 0, 1.0]) + np.outer([0, 0, 1.0], [1.0, 0, 0]))


def _body_solve(n, h, x, c, model, options):
    c = float(c)
    if not -1.0 <= c <= 1.0:
        raise ValueError(f"c must be in [-1, 1] (tilt cosine p_x), got {c}")
    p0 = np.array([c, math.sqrt(max(0.0, 1.0 - c * c)), 0.0])
    res, squeeze, offs, _, _ = chain_system(n, h, x, p0, model, **options)
    return solve_rigid(res, offs, np.array([E_SHEAR, E_B]), squeeze)


def body_functions(n, h, x, c, model="slit-fts", **options):
    """The 11 functions at height x (d) and tilt cosine c = p_x, gammadot = 1.

    Returns (11,) in the order of FUNCTION_NAMES: velocities in gammadot d,
    angular velocities in gammadot, stresslets in eta gammadot d^3.
    """
    y, s = _body_solve(n, h, x, c, model, options)
    ya, yb = y[:, 0], y[:, 1]
    sa, sb = s[0], s[1]
    return np.array([ya[0], ya[1], ya[5], sa[0, 0], sa[0, 1], sa[1, 1],
                     yb[2], yb[3], yb[4], sb[0, 2], sb[1, 2]])


def body_residuals(n, h, x, c, model="slit-fts", **options):
    """Components that the mirror symmetry forces to zero (for tests): max |.|."""
    y, s = _body_solve(n, h, x, c, model, options)
    zero_a = [y[2, 0], y[3, 0], y[4, 0], s[0][0, 2], s[0][1, 2]]
    zero_b = [y[0, 1], y[1, 1], y[5, 1], s[1][0, 0], s[1][0, 1], s[1][1, 1], s[1][2, 2]]
    return float(np.max(np.abs(zero_a + zero_b)))


def wall_angles(p):
    """(c, psi) of unit vectors p (..., 3): c = p_x, psi = atan2(p_z, p_y) (0 at the poles)."""
    p = np.asarray(p, dtype=float)
    return p[..., 0], np.arctan2(p[..., 2], p[..., 1])


def reconstruct(funcs, x, p):
    """U, Omega, S at (x, p) from the 11 functions evaluated at (x, c = p_x).

    Parameters
    ----------
    funcs : (..., 11) function values (order FUNCTION_NAMES).
    x : (...) heights; p : (..., 3) unit orientations.

    Returns
    -------
    U (..., 3), Omega (..., 3), S (..., 3, 3) in lab units (gammadot = 1).
    """
    f = np.asarray(funcs, dtype=float)
    x = np.asarray(x, dtype=float)
    _, psi = wall_angles(p)
    cp, sp = np.cos(psi), np.sin(psi)
    u1, u2, w3, s11, s12, s22, u3, w1, w2, s13, s23 = np.moveaxis(f, -1, 0)
    ub = np.stack([cp * u1, cp * u2, -sp * u3], axis=-1)
    wb = np.stack([-sp * w1, -sp * w2, cp * w3], axis=-1)
    szz = -(s11 + s22)
    sbody = np.stack([
        np.stack([cp * s11, cp * s12, -sp * s13], axis=-1),
        np.stack([cp * s12, cp * s22, -sp * s23], axis=-1),
        np.stack([-sp * s13, -sp * s23, cp * szz], axis=-1)], axis=-2)
    q = np.zeros(psi.shape + (3, 3))
    q[..., 0, 0] = 1.0
    q[..., 1, 1] = cp
    q[..., 1, 2] = -sp
    q[..., 2, 1] = sp
    q[..., 2, 2] = cp
    u = np.einsum("...ij,...j->...i", q, ub)
    u[..., 1] += x
    om = np.einsum("...ij,...j->...i", q, wb) + OMEGA_SHEAR
    s = np.einsum("...ij,...jk,...lk->...il", q, sbody, q)
    return u, om, s


def response_from_functions(funcs, x, p):
    """:class:`chainslit.chain.registry.Response` for one configuration from its 11 functions."""
    u, om, s = reconstruct(funcs, x, p)
    return Response(U=u, Omega=om, S=s)
