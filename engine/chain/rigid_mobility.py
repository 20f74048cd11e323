"""Mobility of a rigid chain between the walls, its divergence and the Brownian stress field.

Generalized force F = (force, torque about the chain centre) exerted on the chain from
outside; the chain moves with Y = (U, Omega) = M F (no ambient flow).  The rigid solve of
:mod:`chainslit.hydro.rigid` gives the 6 x 6 resistance A = Pi^T R Pi + G K G^T (G K G^T
the sphere–wall squeeze terms); the mobility is A^-1, by the Woodbury identity so that the
mobility along a contact normal keeps its relative accuracy while it vanishes like the gap.
The same solve gives S_F, the stresslet of the chain per unit generalized force (the
particle stresslet of paper Eq. 5, with the same sign and normalisation as the shear
response's S).

Two fields of configuration space enter Brownian dynamics (docs/brownian.md):

* the divergence d_i = sum_j D_j M_ij, with D_j = d/dx_j (translations; only x matters)
  for j = 1..3 and the rotation generators D_{3+k} f = d/dalpha f(R_k(alpha) config) about
  the lab axes through the chain centre;
* the Brownian stress field B_ab = sum_j D_j (S_F)_{ab, j}: the mean Brownian stresslet is
  kT <B> over the distribution of configurations (integration by parts of
  <S_F . (-kT D ln P)>, Batchelor 1977; Brady 1993).

Both are computed by central differences of the engine with steps limited by the gaps.
Units: M_tt in 1/(eta d), M_tr in 1/(eta d^2), M_rr in 1/(eta d^3); S_F in d (per unit
force) and 1 (per unit torque); d and B per unit kT as M and S_F divided by d.
"""
import math

import numpy as np

from chainslit.chain import geometry
from chainslit.chain.registry import chain_system
from chainslit.hydro.rigid import particle_stresslet, rigid_projection

EVEN = (0, 1, 5)
"""Generalized components even under the mirror z -> -z of the plane (e_x, p0): U_x, U_y, Omega_z."""
ODD = (2, 3, 4)
"""The odd ones: U_z, Omega_x, Omega_y."""

MOBILITY_NAMES = ("m_aa", "m_ay", "m_az", "m_yy", "m_yz", "m_zz",
                  "m_tz", "m_tz_rx", "m_tz_ry", "m_rxrx", "m_rxry", "m_ryry")
"""The 12 mobility functions of (x, c) at p0 = (c, sqrt(1 - c^2), 0): the even block in the
contact basis (a = U_x + (n - 1)/2 sqrt(1 - c^2) Omega_z, the normal velocity of the lowest
sphere's contact point; U_y; Omega_z) and the odd block (U_z, Omega_x, Omega_y)."""
SF_NAMES = tuple(f"sf_{s}_{g}" for s in ("xx", "xy", "yy") for g in ("tx", "ty", "rz")) + \
    tuple(f"sf_{s}_{g}" for s in ("xz", "yz") for g in ("tz", "rx", "ry"))
"""The 15 nonzero body-frame entries of S_F (stresslet component, generalized force):
even stresslet components (xx, xy, yy; zz = -xx - yy) by even forces, odd (xz, yz) by odd."""
NODE_NAMES = MOBILITY_NAMES + SF_NAMES
"""The 27 functions computed by the engine at a node (:func:`body_fields`)."""
DRIFT_NAMES = ("d_x", "d_y", "d_rz")
"""Nonzero body-frame components of the divergence d (even: U_x, U_y, Omega_z)."""
BSTRESS_NAMES = ("b_xx", "b_xy", "b_yy")
"""Nonzero body-frame components of the Brownian stress field B (b_zz = -b_xx - b_yy)."""
_SF_EVEN = ((0, 0), (0, 1), (1, 1))
_SF_ODD = ((0, 2), (1, 2))

GENERATORS = np.array([[[0.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]],
                       [[0.0, 0.0, 1.0], [0.0, 0.0, 0.0], [-1.0, 0.0, 0.0]],
                       [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]]])
"""GENERATORS[k] v = e_k x v: the infinitesimal rotation about lab axis k."""


def rotation(axis, angle):
    """Rotation matrix by ``angle`` (rad) about the unit vector ``axis`` (Rodrigues)."""
    axis = np.asarray(axis, dtype=float)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1.0 - math.cos(angle)) * (k @ k)


def _solve(res, squeeze, offsets):
    """(M (6, 6), S_F (3, 3, 6)) from the rigid system (see the module docstring)."""
    pi = rigid_projection(offsets)
    a0 = pi.T @ res @ pi
    eye = np.eye(6)
    if squeeze:
        kap = np.array([s[0] for s in squeeze])
        gs = np.array([s[1] for s in squeeze])             # (q, 11m)
        gmat = pi.T @ gs.T                                 # (6, q)
        a0_inv = np.linalg.solve(a0, np.concatenate([gmat, eye], axis=1))
        ainv_g, ainv = a0_inv[:, :gmat.shape[1]], a0_inv[:, gmat.shape[1]:]
        cap = np.diag(1.0 / kap) + gmat.T @ ainv_g
        kz = np.linalg.solve(cap, gmat.T @ ainv)           # K g^T V per unit F (q, 6)
        mob = ainv - ainv_g @ kz
        forces = res @ (pi @ mob) + gs.T @ kz
    else:
        mob = np.linalg.solve(a0, eye)
        forces = res @ (pi @ mob)
    mob = 0.5 * (mob + mob.T)
    sf = np.stack([particle_stresslet(forces[:, j], offsets) for j in range(6)], axis=-1)
    return mob, sf


def mobility(n, h, x, p, model="slit-fts", **options):
    """Mobility M (6, 6) and stresslet per unit force S_F (3, 3, 6) of the chain at (x, p).

    Lab frame; generalized force (F, T) on the chain, T about its centre; see the module
    docstring for units.  M is symmetric positive definite.
    """
    res, squeeze, offs, _, _ = chain_system(n, h, x, p, model, **options)
    return _solve(res, squeeze, offs)


def fd_step(n, h, x, p, scale=1e-5):
    """(translation step, rotation step) of the central differences: ``scale`` d and rad,
    reduced so that no sphere moves by more than a quarter of the chain's smallest gap."""
    gap = math.inf if math.isinf(h) else geometry.chain_gap(n, h, x, p)   # free space: no walls
    half = 0.5 * (n - 1)
    dx = min(scale, 0.25 * gap)
    dr = min(scale, 0.25 * gap / half) if half > 0 else scale
    return dx, dr


def divergence_from(evaluate, n, x, p, dx, dr):
    """d (m, 6) and B (m, 3, 3) at configurations x (m,), p (m, 3) by central differences.

    ``evaluate(x, p) -> (M (m, 6, 6), S_F (m, 3, 3, 6))`` gives the lab-frame fields;
    dx, dr (m,) the translation (d) and rotation (rad) steps.  D_x: x +- dx; rotations
    about e_y and e_z: +- dr (skipped for a sphere, whose label p changes nothing); the
    rotation about the wall normal e_x is exact by rotation covariance (the walls do not
    distinguish the rotated configuration): D_x M = A M + M A^T, A = diag([e_x]_x, [e_x]_x),
    and D_x S_F = J S_F + S_F J^T + S_F A^T (last index), J = [e_x]_x.
    """
    x = np.asarray(x, dtype=float)
    p = np.asarray(p, dtype=float)
    mob, sf = evaluate(x, p)
    mp, sp = evaluate(x + dx, p)
    mm, sm = evaluate(x - dx, p)
    div = (mp[..., :, 0] - mm[..., :, 0]) / (2 * dx[:, None])
    bst = (sp[..., 0] - sm[..., 0]) / (2 * dx[:, None, None])
    if n > 1:
        for k in (1, 2):
            axis = np.eye(3)[k]
            rp = np.einsum("mij,mj->mi", np.stack([rotation(axis, a) for a in dr]), p)
            rm = np.einsum("mij,mj->mi", np.stack([rotation(axis, -a) for a in dr]), p)
            mp, sp = evaluate(x, rp)
            mm, sm = evaluate(x, rm)
            div += (mp[..., :, 3 + k] - mm[..., :, 3 + k]) / (2 * dr[:, None])
            bst += (sp[..., 3 + k] - sm[..., 3 + k]) / (2 * dr[:, None, None])
    a6 = np.zeros((6, 6))
    a6[:3, :3] = a6[3:, 3:] = GENERATORS[0]
    div += (a6 @ mob + mob @ a6.T)[..., :, 3]
    j = GENERATORS[0]
    dsx = (np.einsum("ai,...ijk->...ajk", j, sf) + np.einsum("aj,...ijk->...iak", j, sf)
           + np.einsum("...ijl,kl->...ijk", sf, a6))
    bst += dsx[..., 3]
    return div, bst


def divergences(n, h, x, p, model="slit-fts", scale=1e-5, **options):
    """(M, S_F, d (6,), B (3, 3)) of the engine at one configuration (x, p).

    :func:`divergence_from` with steps :func:`fd_step`.  Reliable where the engine's
    near-field functions are smooth on the step (gaps >~ 1e-2 d): the tables
    differentiate their own splines instead (chainslit.tables.mobility_tables).
    """
    n, h, x, p = geometry.validate_chain(n, h, x, p)

    def evaluate(xs, ps):
        pairs = [mobility(n, h, xi, pi, model, **options) for xi, pi in zip(xs, ps, strict=True)]
        return np.stack([q[0] for q in pairs]), np.stack([q[1] for q in pairs])

    dx, dr = fd_step(n, h, x, p, scale)
    mob, sf = mobility(n, h, x, p, model, **options)
    div, bst = divergence_from(evaluate, n, np.array([x]), p[None], np.array([dx]),
                               np.array([dr]))
    return mob, sf, div[0], bst[0]


def body_frame(c):
    """p0 = (c, sqrt(1 - c^2), 0), the body-frame orientation at tilt cosine c."""
    return np.array([c, math.sqrt(max(0.0, 1.0 - c * c)), 0.0])


def contact_basis(n, c):
    """T (3, 3): even block (U_x, U_y, Omega_z) -> (a, U_y, Omega_z) at p0 (c >= 0)."""
    t = np.eye(3)
    t[0, 2] = 0.5 * (n - 1) * math.sqrt(max(0.0, 1.0 - c * c))
    return t


def body_fields(n, h, x, c, model="slit-fts", **options):
    """The 27 functions :data:`NODE_NAMES` at height x (d) and tilt cosine c >= 0: mobility
    entries (before any gap scaling; the tables divide the a-row by the gap) and S_F."""
    mob, sf = mobility(n, h, x, body_frame(c), model, **options)
    ev = mob[np.ix_(EVEN, EVEN)]
    od = mob[np.ix_(ODD, ODD)]
    t = contact_basis(n, c)
    ev = t @ ev @ t.T
    out = [ev[0, 0], ev[0, 1], ev[0, 2], ev[1, 1], ev[1, 2], ev[2, 2],
           od[0, 0], od[0, 1], od[0, 2], od[1, 1], od[1, 2], od[2, 2]]
    out += [sf[i, k, g] for i, k in _SF_EVEN for g in EVEN]
    out += [sf[i, k, g] for i, k in _SF_ODD for g in ODD]
    return np.array(out)


def _sym3(shape, vals):
    out = np.zeros((*shape, 3, 3))
    for (i, k), v in zip(((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)), vals, strict=True):
        out[..., i, k] = out[..., k, i] = v
    return out


def frame_rotation(p):
    """Q (..., 3, 3): rotation about e_x by psi = atan2(p_z, p_y), taking p0 to p (c >= 0)."""
    p = np.asarray(p, dtype=float)
    psi = np.arctan2(p[..., 2], p[..., 1])
    q = np.zeros((*p.shape[:-1], 3, 3))
    q[..., 0, 0] = 1.0
    q[..., 1, 1] = q[..., 2, 2] = np.cos(psi)
    q[..., 2, 1] = np.sin(psi)
    q[..., 1, 2] = -np.sin(psi)
    return q


def mobility_to_lab(n, f, p):
    """Lab-frame M (..., 6, 6) from the 12 mobility functions ``f`` (..., 12) (a-row not
    gap-scaled) at orientation p (..., 3) with p_x >= 0."""
    f = np.asarray(f, dtype=float)
    p = np.asarray(p, dtype=float)
    shape = f.shape[:-1]
    s = np.sqrt(np.clip(1.0 - p[..., 0] ** 2, 0.0, None))
    ev = _sym3(shape, [f[..., m] for m in range(6)])
    od = _sym3(shape, [f[..., 6 + m] for m in range(6)])
    tinv = np.zeros((*shape, 3, 3))
    tinv[..., 0, 0] = tinv[..., 1, 1] = tinv[..., 2, 2] = 1.0
    tinv[..., 0, 2] = -0.5 * (n - 1) * s
    ev = np.einsum("...ij,...jk,...lk->...il", tinv, ev, tinv)
    body = np.zeros((*shape, 6, 6))
    body[..., np.array(EVEN)[:, None], np.array(EVEN)[None, :]] = ev
    body[..., np.array(ODD)[:, None], np.array(ODD)[None, :]] = od
    q6 = np.zeros((*shape, 6, 6))
    q6[..., :3, :3] = q6[..., 3:, 3:] = frame_rotation(p)
    return np.einsum("...ij,...jk,...lk->...il", q6, body, q6)


def stresslet_force_to_lab(f, p):
    """Lab-frame S_F (..., 3, 3, 6) from the 15 functions ``f`` (..., 15) at p (p_x >= 0)."""
    f = np.asarray(f, dtype=float)
    shape = f.shape[:-1]
    body = np.zeros((*shape, 3, 3, 6))
    m = 0
    for i, k in _SF_EVEN:
        for g in EVEN:
            body[..., i, k, g] = body[..., k, i, g] = f[..., m]
            m += 1
    for g in EVEN:
        body[..., 2, 2, g] = -(body[..., 0, 0, g] + body[..., 1, 1, g])
    for i, k in _SF_ODD:
        for g in ODD:
            body[..., i, k, g] = body[..., k, i, g] = f[..., m]
            m += 1
    q = frame_rotation(p)
    q6 = np.zeros((*shape, 6, 6))
    q6[..., :3, :3] = q6[..., 3:, 3:] = q
    return np.einsum("...ai,...ijk,...bj,...lk->...abl", q, body, q, q6)
