"""Exact orientation structure: the whole (x, theta, phi) dependence as 11 functions.

See docs/reduction.md.  With p = (c, s cos psi, s sin psi), c = p_x,
s = sqrt(1 - c^2) and Q(psi) the rotation about e_x taking p0 = (c, s, 0) to p,
the body-frame forcing is Q^T E Q = cos(psi) E_A - sin(psi) E_B with
E_A = (xy + yx)/2 (the shear's strain) and E_B = (xz + zx)/2.  The mirror
z -> -z of the plane (e_x, p0) makes

    E_A:  U'_A = (u1, u2, 0), Omega'_A = (0, 0, w3), S_A = {s11, s12, s22}
    E_B:  U'_B = (0, 0, u3),  Omega'_B = (w1, w2, 0), S_B = {s13, s23}

so that, for a unit shear drive (the strain E_A of chainslit.flows.UNIT_SHEAR),

    U' = Q[cos psi U'_A - sin psi U'_B],  Omega = Omega_inf + Q[cos psi Omega'_A - sin psi Omega'_B],
    S = Q[cos psi S_A - sin psi S_B] Q^T.

A linear flow along y with local shear rate g = dv_y/dx drives g times these disturbances;
its own velocity v(x) and angular velocity Omega_inf(x) are added in the lab frame
(:func:`reconstruct`, ``flow=``).  The 11 functions of (x, c) are stored in the order of
:data:`FUNCTION_NAMES`.
"""
import math

import numpy as np

from chainslit import flows
from chainslit.chain.registry import chain_system
from chainslit.hydro.rigid import solve_rigid

FUNCTION_NAMES = ("u1", "u2", "w3", "s11", "s12", "s22", "u3", "w1", "w2", "s13", "s23")
E_A = flows.UNIT_SHEAR.strain(0.0, math.inf)
"""The unit shear drive's strain (e_x e_y + e_y e_x)/2 (gammadot)."""
OMEGA_A = flows.UNIT_SHEAR.vorticity(0.0, math.inf)
"""The unit shear drive's ambient angular velocity (0, 0, 1/2) (gammadot)."""
E_B = 0.5 * (np.outer([1.0, 0, 0], [0, 0, 1.0]) + np.outer([0, 0, 1.0], [1.0, 0, 0]))
"""The body-frame partner of E_A: Q^T E_A Q = cos(psi) E_A - sin(psi) E_B."""


def body_solve(n, h, x, c, model, options):
    """(Y (6, 2), S (2, 3, 3)) of the rigid solve at p0 = (c, sqrt(1 - c^2), 0) for the strains
    E_A and E_B (chainslit.hydro.rigid.solve_rigid); ``options`` a dict of model options."""
    c = float(c)
    if not -1.0 <= c <= 1.0:
        raise ValueError(f"c must be in [-1, 1] (tilt cosine p_x), got {c}")
    p0 = np.array([c, math.sqrt(max(0.0, 1.0 - c * c)), 0.0])
    res, squeeze, offs, _, _ = chain_system(n, h, x, p0, model, **options)
    return solve_rigid(res, offs, np.array([E_A, E_B]), squeeze)


def body_functions(n, h, x, c, model="slit-fts", **options):
    """The 11 functions at height x (d) and tilt cosine c = p_x, gammadot = 1.

    Returns (11,) in the order of FUNCTION_NAMES: velocities in gammadot d,
    angular velocities in gammadot, stresslets in eta gammadot d^3.
    """
    y, s = body_solve(n, h, x, c, model, options)
    ya, yb = y[:, 0], y[:, 1]
    sa, sb = s[0], s[1]
    return np.array([ya[0], ya[1], ya[5], sa[0, 0], sa[0, 1], sa[1, 1],
                     yb[2], yb[3], yb[4], sb[0, 2], sb[1, 2]])


def wall_angles(p):
    """(c, psi) of unit vectors p (..., 3): c = p_x, psi = atan2(p_z, p_y) (0 at the poles)."""
    p = np.asarray(p, dtype=float)
    return p[..., 0], np.arctan2(p[..., 2], p[..., 1])


def reconstruct(funcs, x, p, flow=None, h=math.inf):
    """U, Omega, S at (x, p) from the 11 functions evaluated at (x, c = p_x).

    Parameters
    ----------
    funcs : (..., 11) function values (order FUNCTION_NAMES).
    x : (...) heights; p : (..., 3) unit orientations.
    flow : the ambient flow (chainslit.flows, default the paper's unit shear): linear in x,
        shearing along y; h : the wall separation it is evaluated at (d).

    Returns
    -------
    U (..., 3), Omega (..., 3), S (..., 3, 3) in lab units (the flow's scale as gammadot).
    """
    flow = flows.check_flow(flow)
    flow.require_tabulated(h, "the 11 shear-drive functions")
    f = np.asarray(funcs, dtype=float)
    x = np.asarray(x, dtype=float)
    rate = flow.gradient(x, h)[..., 1, 0]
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
    q = np.zeros((*psi.shape, 3, 3))
    q[..., 0, 0] = 1.0
    q[..., 1, 1] = cp
    q[..., 1, 2] = -sp
    q[..., 2, 1] = sp
    q[..., 2, 2] = cp
    g = rate[..., None]
    u = g * np.einsum("...ij,...j->...i", q, ub) + flow.velocity(x, h)
    om = g * np.einsum("...ij,...j->...i", q, wb) + flow.vorticity(x, h)
    s = g[..., None] * np.einsum("...ij,...jk,...lk->...il", q, sbody, q)
    return u, om, s
