"""Compiled point function of a chain with wall contact forces (numba, ``cache=True``).

The same physics as chainslit.dynamics.contact_dynamics (U = U_flow + M F, S = S_flow +
S_F F, the hard core's forces from the complementarity problem of its at most two active
end constraints), as a point function of chainslit.dynamics.stepper:

    contact_point(x, px, py, pz, coef, geom, out) -> status

``coef`` is the coefficient table's (its kernel, bound to its flow); ``geom`` packs, after a
header of :data:`HEADER` slots (:func:`pack`), the table's geometry, the mobility table's
geometry and its spline coefficients (all 27 functions, flattened), so that orbits replay in
the compiled stepper and start-up ensembles run unchanged.  Lab-frame M and S_F come from
the stored body-frame functions by the rotation about e_x taking the body frame to p and
the midplane reflection S4 (chainslit.chain.rigid_mobility.mobility_to_lab and
stresslet_force_to_lab, which the tests compare).  Units as chainslit.contacts.
"""
import math

import numpy as np
from numba import njit

from chainslit.tables.kernel import (
    G_LUBRICATED,
    G_N,
    STATUS_OUTSIDE,
    _fold,
    _interpolate,
    table_point,
)

OUT_SIZE = 17
"""As chainslit.dynamics.stepper.OUT_SIZE."""
HEADER = 24
"""Header slots of the packed geom (:func:`pack`)."""
H_TG0, H_TG1, H_MG0, H_MG1, H_MC0, H_MC1, H_S0, H_S1, H_S2 = range(9)
H_KIND, H_A, H_B, H_N, H_H = 9, 10, 11, 12, 13
H_EXT = 14
"""The external generalized force: slots H_EXT .. H_EXT + 5."""
KIND_NONE, KIND_HARDCORE, KIND_REPULSION = 0, 1, 2
GAP_SCALED = 3
SF_EVEN = np.array([[0, 0], [0, 1], [1, 1]])
SF_ODD = np.array([[0, 2], [1, 2]])
EVEN = np.array([0, 1, 5])
ODD = np.array([2, 3, 4])
SLACK = 1e-9
"""As chainslit.contacts.ACTIVE_SLACK."""
FORCE_FLOOR = 1e-16
"""A repulsion below this (eta gammadot d^2) on every sphere is skipped: its effect on the
motion, M F with |M| <~ 0.1, is below 1e-17 gammadot d (round-off of the O(1) motion)."""


def pack(table_geom, mob_geom, mob_coef, kind, a, b, n, h, external):
    """The packed geom of :func:`contact_point` (float64, 1-D)."""
    tg = np.ascontiguousarray(table_geom, dtype=float)
    mg = np.ascontiguousarray(mob_geom, dtype=float)
    mc = np.ascontiguousarray(mob_coef, dtype=float)
    head = np.zeros(HEADER)
    t0 = HEADER
    m0 = t0 + len(tg)
    c0 = m0 + len(mg)
    head[[H_TG0, H_TG1, H_MG0, H_MG1, H_MC0, H_MC1]] = t0, m0, m0, c0, c0, c0 + mc.size
    head[[H_S0, H_S1, H_S2]] = mc.shape
    head[[H_KIND, H_A, H_B, H_N, H_H]] = kind, a, b, n, h
    head[H_EXT:H_EXT + 6] = external
    return np.concatenate([head, tg, mg, mc.ravel()])


@njit(cache=True)
def lab_fields(x, px, py, pz, mcoef, mgeom, f, mob, sf):
    """Lab-frame M (36, row-major) and S_F (54, [a, b, l] row-major) of the chain at (x, p)
    from the mobility table's 27 stored functions; returns the table status."""
    status, flip, c, eps, qy, qz = _fold(x, px, py, pz, mgeom)
    if status >= STATUS_OUTSIDE:
        return status
    _interpolate(eps, c, mcoef, mgeom, f)
    if mgeom[G_LUBRICATED] > 0.0:
        for k in range(GAP_SCALED):
            f[k] *= eps
    n = mgeom[G_N]
    t = 0.5 * (n - 1.0) * math.sqrt(max(0.0, 1.0 - c * c))
    body = np.zeros((6, 6))
    ev = np.array([[f[0], f[1], f[2]], [f[1], f[3], f[4]], [f[2], f[4], f[5]]])
    tinv = np.eye(3)
    tinv[0, 2] = -t
    ev = tinv @ ev @ tinv.T
    od = np.array([[f[6], f[7], f[8]], [f[7], f[9], f[10]], [f[8], f[10], f[11]]])
    for i in range(3):
        for k in range(3):
            body[EVEN[i], EVEN[k]] = ev[i, k]
            body[ODD[i], ODD[k]] = od[i, k]
    sl = math.sqrt(qy * qy + qz * qz)
    cp, sp = (qy / sl, qz / sl) if sl > 0.0 else (1.0, 0.0)
    q = np.array([[1.0, 0.0, 0.0], [0.0, cp, -sp], [0.0, sp, cp]])
    q6 = np.zeros((6, 6))
    q6[:3, :3] = q
    q6[3:, 3:] = q
    g = np.ones(6)
    if flip:
        g[0] = g[1] = g[3] = g[4] = -1.0
    lab = q6 @ body @ q6.T
    for i in range(6):
        for k in range(6):
            mob[i * 6 + k] = g[i] * g[k] * lab[i, k]
    sb = np.zeros((3, 3, 6))
    m = 12
    for r in range(3):
        i, k = SF_EVEN[r, 0], SF_EVEN[r, 1]
        for e in range(3):
            sb[i, k, EVEN[e]] = f[m]
            sb[k, i, EVEN[e]] = f[m]
            m += 1
    for e in range(3):
        sb[2, 2, EVEN[e]] = -(sb[0, 0, EVEN[e]] + sb[1, 1, EVEN[e]])
    for r in range(2):
        i, k = SF_ODD[r, 0], SF_ODD[r, 1]
        for e in range(3):
            sb[i, k, ODD[e]] = f[m]
            sb[k, i, ODD[e]] = f[m]
            m += 1
    for a in range(3):
        for b in range(3):
            for l in range(6):
                acc = 0.0
                for i in range(3):
                    for j in range(3):
                        qq = q[a, i] * q[b, j]
                        if qq != 0.0:
                            for k in range(6):
                                acc += qq * sb[i, j, k] * q6[l, k]
                sf[(a * 3 + b) * 6 + l] = g[a] * g[b] * g[l] * acc
    return status


@njit(cache=True)
def repulsion_force(x, px, py, pz, n, h, strength, length, out):
    """The generalized force (6,) of chainslit.contacts.Repulsion on the chain at (x, p):
    strength exp(-gap / length) on each sphere from each wall; torque about the centre
    (s p) x e_x = s (0, p_z, -p_y) per unit force on sphere s."""
    half = 0.5 * (n - 1.0)
    fs, ms = 0.0, 0.0
    for k in range(int(n)):
        xk = x + (k - half) * px
        fk = strength * (math.exp(-(xk - 0.5) / length) - math.exp(-(h - xk - 0.5) / length))
        fs += fk
        ms += (k - half) * fk
    out[0], out[1], out[2] = fs, 0.0, 0.0
    out[3], out[4], out[5] = 0.0, ms * pz, -ms * py


@njit(cache=True)
def _end_constraint(n, px, py, pz, upper, out):
    """G (6,) of the end sphere nearest to the lower (upper) wall (chainslit.contacts)."""
    sg = 1.0 if px >= 0.0 else -1.0
    s = 0.5 * (n - 1.0) * (sg if upper else -sg)
    nx = -1.0 if upper else 1.0
    out[0], out[1], out[2] = nx, 0.0, 0.0
    # torque (s p) x (nx e_x) = s nx (0, p_z, -p_y)
    out[3], out[4], out[5] = 0.0, s * nx * pz, -s * nx * py


@njit(cache=True)
def _hardcore(mob, v, cons, k, lam):
    """The multipliers lam (k <= 2) of the active constraints cons (k, 6) for motion v (6,)
    (chainslit.contacts.hardcore_multipliers); False when none is admissible."""
    r0 = np.zeros(2)
    a = np.zeros((2, 2))
    for c in range(k):
        for i in range(6):
            r0[c] += cons[c, i] * v[i]
        for d in range(k):
            acc = 0.0
            for i in range(6):
                for j in range(6):
                    acc += cons[c, i] * mob[i * 6 + j] * cons[d, j]
            a[c, d] = acc
    tol = 1e-12 * (1.0 + max(abs(r0[0]), abs(r0[1])))
    # active sets, smallest first: {}, {0}, {1}, {0, 1}
    for mask in (0, 1, 2, 3):
        if mask >= (1 << k):
            break
        lam[0] = lam[1] = 0.0
        if mask == 1 or mask == 2:
            c = 0 if mask == 1 else 1
            if a[c, c] <= 0.0:
                continue
            lam[c] = -r0[c] / a[c, c]
        elif mask == 3:
            det = a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0]
            if det == 0.0:
                continue
            lam[0] = (-r0[0] * a[1, 1] + r0[1] * a[0, 1]) / det
            lam[1] = (-r0[1] * a[0, 0] + r0[0] * a[1, 0]) / det
        ok = lam[0] >= 0.0 and lam[1] >= 0.0
        for c in range(k):
            if r0[c] + a[c, 0] * lam[0] + a[c, 1] * lam[1] < -tol:
                ok = False
        if ok:
            return True
    return False


@njit(cache=True)
def _acts(x, px, geom):
    """Whether any force acts on the chain at (x, p): an external force, a repulsion above
    :data:`FORCE_FLOOR` on the sphere nearest to a wall, or a hard-core candidate."""
    for i in range(6):
        if geom[H_EXT + i] != 0.0:
            return True
    kind = int(geom[H_KIND])
    if kind == KIND_NONE:
        return False
    h = geom[H_H]
    ends = 0.5 * (geom[H_N] - 1.0) * abs(px)
    gap = min(x, h - x) - 0.5 - ends
    if kind == KIND_HARDCORE:
        return gap <= geom[H_A] * (1.0 + SLACK)
    return geom[H_A] * math.exp(-gap / geom[H_B]) >= FORCE_FLOOR


@njit(cache=True)
def contact_point(x, px, py, pz, coef, geom, out):
    """U, Omega, S (and the chain gap and its log rate) with the contact forces (module
    docstring): the stepper's point-function interface; status as the table's, 4 when no
    admissible contact force exists (the chain cannot fit at delta)."""
    tg = geom[int(geom[H_TG0]):int(geom[H_TG1])]
    st = table_point(x, px, py, pz, coef, tg, out)
    if st >= STATUS_OUTSIDE:
        return st
    if not _acts(x, px, geom):      # no force now: the table's answer stands
        return st
    mg = geom[int(geom[H_MG0]):int(geom[H_MG1])]
    mcoef = geom[int(geom[H_MC0]):int(geom[H_MC1])].reshape(
        (int(geom[H_S0]), int(geom[H_S1]), int(geom[H_S2])))
    f = np.empty(int(geom[H_S2]))
    mob = np.empty(36)
    sf = np.empty(54)
    if lab_fields(x, px, py, pz, mcoef, mg, f, mob, sf) >= STATUS_OUTSIDE:
        return STATUS_OUTSIDE
    kind = int(geom[H_KIND])
    n, h = geom[H_N], geom[H_H]
    half = 0.5 * (n - 1.0)
    total = np.zeros(6)
    for i in range(6):
        total[i] = geom[H_EXT + i]
    if kind == KIND_REPULSION:
        frc = np.empty(6)
        repulsion_force(x, px, py, pz, n, h, geom[H_A], geom[H_B], frc)
        for i in range(6):
            total[i] += frc[i]
    v = np.empty(6)
    for i in range(6):
        acc = out[i]
        for j in range(6):
            acc += mob[i * 6 + j] * total[j]
        v[i] = acc
    if kind == KIND_HARDCORE:
        delta = geom[H_A]
        ends = half * abs(px)
        cons = np.zeros((2, 6))
        k = 0
        for upper in (False, True):
            gap = (h - x if upper else x) - 0.5 - ends
            if gap <= delta * (1.0 + SLACK):
                _end_constraint(n, px, py, pz, upper, cons[k])
                k += 1
        if k > 0:
            lam = np.zeros(2)
            if not _hardcore(mob, v, cons, k, lam):
                return 4
            for c in range(k):
                for j in range(6):
                    total[j] += lam[c] * cons[c, j]
            for i in range(6):
                acc = out[i]
                for j in range(6):
                    acc += mob[i * 6 + j] * total[j]
                v[i] = acc
    for i in range(6):
        out[i] = v[i]
    for ab in range(9):
        acc = out[6 + ab]
        for j in range(6):
            acc += sf[ab * 6 + j] * total[j]
        out[6 + ab] = acc
    # the chain gap's log rate from the new motion (as chainslit.dynamics.orbit_replay)
    upper = x > 0.5 * h
    gap = (h - x if upper else x) - 0.5 - half * abs(px)
    sg = 1.0 if px >= 0.0 else -1.0
    dpx = v[4] * pz - v[5] * py
    vn = -v[0] if upper else v[0]
    out[15] = gap
    out[16] = (vn - half * sg * dpx) / gap
    return st
