"""Closed forms the dynamics tests compare against (imported as ``dynamics_oracles``).

Jeffery's orbit of an axisymmetric body in unbounded shear (Jeffery 1922) and the first-order
(zero-shear) limit of the free-space Smoluchowski solution.
"""
import math

import numpy as np

from chainslit.chain.geometry import S_INF


def jeffery_orientation(b, p0, t):
    """Jeffery's closed form p(t) (m, 3) for Bretherton constant b from p0 at t = 0.

    q' = (W + b E) q with W q = e_z x q / 2 is linear: q_x = p0x cos(wt) -
    p0y sin(wt)/r_e, q_y = p0y cos(wt) + r_e p0x sin(wt), q_z = p0z,
    w = sqrt(1 - b^2)/2, r_e = sqrt((1 + b)/(1 - b)); p = q/|q|.
    """
    re = math.sqrt((1 + b) / (1 - b))
    w = 0.5 * math.sqrt(1 - b * b)
    t = np.asarray(t, dtype=float)
    c, s = np.cos(w * t), np.sin(w * t)
    q = np.stack([p0[0] * c - p0[1] / re * s, p0[1] * c + re * p0[0] * s,
                  np.full_like(t, p0[2])], axis=-1)
    return q / np.linalg.norm(q, axis=-1)[..., None]


def jeffery_constant(b, p):
    """Orbit constant C = sqrt(p_x^2 + p_y^2/r_e^2)/|p_z|
    = tan(theta) sqrt(cos^2 phi + sin^2 phi/r_e^2) (Jeffery 1922)."""
    re = math.sqrt((1 + b) / (1 - b))
    p = np.asarray(p, dtype=float)
    with np.errstate(divide="ignore"):
        return np.sqrt(p[..., 0] ** 2 + (p[..., 1] / re) ** 2) / np.abs(p[..., 2])


def small_pe(particle, pe):
    """First order in Pe: {"pxpy": B Pe/30, "hydro.Sxy", "brownian.Sxy", "total.Sxy"} (S_INF).

    <S_h> = (2 a1/15 + 2 a2/3 + a3) E at Pe -> 0 (isotropic moments <pp> = I/3,
    <pp (p.E.p)> = (2/15) E); <S_B> = kT beta <pp - I/3> = beta B E / (15 M_r0), both
    independent of Pe: the zero-shear viscosity of the dilute suspension.
    """
    a1, a2, a3 = particle.a
    hydro = 0.5 * (2 * a1 / 15 + 2 * a2 / 3 + a3) / S_INF
    brown = particle.beta * particle.B / (30 * particle.m_r0) / S_INF
    return {"pxpy": particle.B * pe / 30, "hydro.Sxy": hydro, "brownian.Sxy": brown,
            "total.Sxy": hydro + brown}
