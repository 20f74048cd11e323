"""Compiled evaluation of a coefficient table (numba, ``cache=True``).

All jitted table code lives in this one module (numba's cache does not see
edits of jitted helpers in other files, docs/tables.md).  The kernels are
pure: arrays in, arrays out.  An integrator calls them from its own njit code:

    from chainslit.tables.kernel import table_point, OUT_SIZE
    k = table.kernel                       # TableKernel(coef, geom)
    out = np.empty(OUT_SIZE)
    status = table_point(x, px, py, pz, k.coef, k.geom, out)

``coef`` (n_gap + 2, n_tilt + 2, k) holds, for the k stored functions (the
11 body functions, then vn/eps for tables with the sphere–wall squeeze),
either the tensor cubic B-spline coefficients (``order`` 3) or the node
values padded by one ghost layer on each side of both axes (``order`` 1,
tensor linear: coef[i + 1, j + 1] is node (i, j)); ``geom`` the grid
constants in the order :data:`chainslit.tables.grid.GEOM_LAYOUT`, its ``order`` entry
selecting the interpolation.  The kernels read ``geom`` by the slot names below
(G_N, G_H, ... G_ORDER, then the flow's G_VY0 ... G_VZ2 from GEOM_FLOW on), never by
bare numbers.

Output ``out`` (OUT_SIZE = 17): U (3, gammadot d, lab frame), Omega (3,
gammadot), S row-major (9, eta gammadot d^3), the chain gap eps (d) and
d ln(eps)/dt (gammadot) of the sphere nearest to a wall.
Status: 0 inside the table, 1 gap below eps_min (linear extrapolation in
ln eps, the lubrication asymptote), 2 outside the table (a jammed tilt of a
chain longer than the slit; NaN), 3 overlap or touching (NaN).
"""
import math

import numpy as np
from numba import njit

OUT_SIZE = 17
# Slots of ``geom`` (chainslit.tables.grid.GEOM_LAYOUT, in that order; tests/tables/test_geom_slots.py
# checks them).  Module-level ints: numba compiles them in as constants, and keeping them in this
# file keeps numba's cache in step with them (see the module docstring).
G_N, G_H, G_EPS_MIN, G_N_GAP, G_N_TILT, G_C_END, G_TAU_END = 0, 1, 2, 3, 4, 5, 6
G_SHARE_UNIFORM, G_SHARE_FLOOR, G_SHARE_JAM, G_TILT_FLOOR, G_ASINH_NORM, G_JAM_NORM = 7, 8, 9, 10, 11, 12
G_LUBRICATED, G_GAP_LINEAR, G_BLEND_GAP, G_ORDER = 13, 14, 15, 16
GEOM_FLOW = 17
"""First of the flow's six slots in a coefficient table's ``geom`` (after the grid constants of
chainslit.tables.grid.GEOM_LAYOUT): v_y = vy0 + vy1 x + vy2 x^2, v_z = vz0 + vz1 x + vz2 x^2
(chainslit.flows.KERNEL_LAYOUT).  The stored functions are the response to the unit shear
drive (strain (e_x e_y + e_y e_x)/2); the kernel scales them by the flow's shear rate vy1
and adds the flow's own velocity and angular velocity.  Flows with a quadratic part or a
shear along z are refused before a kernel is called (chainslit.flows.PlaneFlow.require_tabulated)."""
G_VY0, G_VY1, G_VY2, G_VZ0, G_VZ1, G_VZ2 = range(GEOM_FLOW, GEOM_FLOW + 6)
"""The flow's slots (chainslit.flows.KERNEL_LAYOUT, in that order)."""
DRIVE_OMEGA = 0.5
"""Ambient angular velocity Omega_z of the unit shear drive (chainslit.flows.UNIT_SHEAR), per
unit shear rate: part of the stored normal-velocity combination u1 + (n - 1)/2 s (w3 + 1/2)."""
STATUS_OK, STATUS_EXTRAPOLATED, STATUS_OUTSIDE, STATUS_OVERLAP = 0, 1, 2, 3
STATUS_NAMES = {0: "inside the table", 1: "gap below eps_min (extrapolated in ln eps)",
                2: "outside the table (jammed tilt)", 3: "overlap or contact"}


@njit(cache=True)
def _weights(t, m, order):
    """Interpolation weights at coordinate t (cell units, nodes 0..m-1) of order 1 or 3.

    Returns (first coefficient index i, w0, w1, w2, w3): the value is
    sum_b w_b coef[i + b].  Order 3: the uniform cubic B-spline.  Order 1:
    linear between nodes i and i + 1, i.e. (i, 0, 1 - u, u, 0) on coefficients
    padded by one ghost layer (coef[i + 1] is node i).  For t < 0 both
    extrapolate linearly from t = 0 (value plus slope).
    """
    if order == 1:
        if t < 0.0:
            return 0, 0.0, 1.0 - t, t, 0.0
        i = int(t)
        if i > m - 2:
            i = m - 2
        u = t - i
        return i, 0.0, 1.0 - u, u, 0.0
    if t < 0.0:
        return 0, 1.0 / 6.0 - 0.5 * t, 4.0 / 6.0, 1.0 / 6.0 + 0.5 * t, 0.0
    i = int(t)
    if i > m - 2:
        i = m - 2
    u = t - i
    v = 1.0 - u
    u2 = u * u
    u3 = u2 * u
    return (i, v * v * v / 6.0, (3.0 * u3 - 6.0 * u2 + 4.0) / 6.0,
            (-3.0 * u3 + 3.0 * u2 + 3.0 * u + 1.0) / 6.0, u3 / 6.0)


@njit(cache=True)
def _accumulate2(out, coef, i, j, wa, b1, b2, k0, nk):
    """out[k] += wa * (b1 coef[i, j, k0 + k] + b2 coef[i, j + 1, k0 + k]) for k < nk (order 1:
    two nodes)."""
    if wa == 0.0:
        return
    for k in range(nk):
        out[k] += wa * (b1 * coef[i, j, k0 + k] + b2 * coef[i, j + 1, k0 + k])


@njit(cache=True)
def _fill_nan(out):
    for k in range(out.shape[0]):
        out[k] = np.nan


@njit(cache=True)
def _coords(eps, c, geom):
    """Grid coordinates (s, chi) in [0, 1] of gap eps (d) and tilt cosine c of the
    fundamental domain (chainslit.tables.grid.TableGrid.s_of and chi_of_c)."""
    n = geom[G_N]
    h = geom[G_H]
    eps_min = geom[G_EPS_MIN]
    half = 0.5 * (n - 1.0)
    top = 0.5 * (h - 1.0) - half * c
    w_lin = geom[G_GAP_LINEAR]
    r0 = eps_min / top
    r = eps / top
    span = -math.log(r0) + w_lin * (1.0 - r0) + 0.5 * (1.0 - r0 * r0)
    s = (math.log(eps / eps_min) + w_lin * (r - r0) + 0.5 * (r * r - r0 * r0)) / span \
        if span > 0.0 else 0.0
    chi = geom[G_SHARE_UNIFORM] * math.asin(c) / geom[G_TAU_END]
    if geom[G_SHARE_FLOOR] > 0.0:
        chi += geom[G_SHARE_FLOOR] * math.asinh(c / geom[G_TILT_FLOOR]) / geom[G_ASINH_NORM]
    if geom[G_SHARE_JAM] > 0.0:
        chi += geom[G_SHARE_JAM] * math.log(0.5 * (h - 1.0) / top) / geom[G_JAM_NORM]
    return s, min(max(chi, 0.0), 1.0)


@njit(cache=True)
def _interp_at(s, chi, coef, geom, out):
    """out[:k] = the k stored functions interpolated at grid coordinates (s, chi)
    (:func:`_interp_n` with every function)."""
    _interp_n(s, chi, coef, geom, out, coef.shape[2])


@njit(cache=True)
def _interp_n(s, chi, coef, geom, out, nk):
    """out[:nk] = the first nk stored functions interpolated at grid coordinates (s, chi)
    (:func:`_interp_block` from function 0)."""
    _interp_block(s, chi, coef, geom, out, 0, nk)


@njit(cache=True)
def _interp_block(s, chi, coef, geom, out, k0, nk):
    """out[:nk] = the stored functions k0 .. k0 + nk - 1 interpolated at grid coordinates
    (s, chi).

    Order 3: the 16 weights w_a w_b of the tensor B-spline, each applied to one contiguous
    row coef[i + a, j + b, :] (an inner loop over the functions that the compiler
    vectorises); order 1: the two-by-two nodes of the cell.
    """
    m_s = int(geom[G_N_GAP])
    m_c = int(geom[G_N_TILT])
    order = int(geom[G_ORDER])
    i0, a0, a1, a2, a3 = _weights(s * (m_s - 1), m_s, order)
    j0, b0, b1, b2, b3 = _weights(chi * (m_c - 1), m_c, order)
    for k in range(nk):
        out[k] = 0.0
    if order == 1:  # only the middle two weights are nonzero
        _accumulate2(out, coef, i0 + 1, j0 + 1, a1, b1, b2, k0, nk)
        _accumulate2(out, coef, i0 + 2, j0 + 1, a2, b1, b2, k0, nk)
        return
    wa = (a0, a1, a2, a3)
    wb = (b0, b1, b2, b3)
    for a in range(4):
        if wa[a] == 0.0:
            continue
        for b in range(4):
            w = wa[a] * wb[b]
            row = coef[i0 + a, j0 + b]
            for k in range(nk):
                out[k] += w * row[k0 + k]


@njit(cache=True)
def _interpolate(eps, c, coef, geom, out):
    """out[:k] = the k stored functions interpolated at gap eps (d) and tilt cosine c of the
    fundamental domain."""
    s, chi = _coords(eps, c, geom)
    _interp_at(s, chi, coef, geom, out)


@njit(cache=True)
def _fold(x, px, py, pz, geom):
    """Map (x, p) onto the fundamental domain x <= h/2, p_x >= 0 (S4, then S1).

    Returns (status, flip, c, eps, qy, qz): flip whether S4 was applied, c the tilt
    cosine, eps the lowest sphere's gap (d) and (qy, qz) the folded p_y, p_z.
    """
    h = geom[G_H]
    flip = x > 0.5 * h
    if flip:
        xf, qx, qy, qz = h - x, -px, -py, pz
    else:
        xf, qx, qy, qz = x, px, py, pz
    if qx < 0.0:
        qx, qy, qz = -qx, -qy, -qz
    c = min(qx, 1.0)
    eps = xf - 0.5 - 0.5 * (geom[G_N] - 1.0) * c
    if not eps > 0.0:
        return STATUS_OVERLAP, flip, c, eps, qy, qz
    if c > geom[G_C_END] * (1.0 + 1e-14):
        return STATUS_OUTSIDE, flip, c, eps, qy, qz
    status = STATUS_EXTRAPOLATED if eps < geom[G_EPS_MIN] else STATUS_OK
    return status, flip, min(c, geom[G_C_END]), eps, qy, qz


@njit(cache=True)
def _block_size(geom):
    """Stored functions per drive: the 11 body functions, plus vn/eps with the squeeze."""
    return 12 if geom[G_LUBRICATED] > 0.0 else 11


@njit(cache=True)
def _drive_terms(f, c, eps, cp, sp, sign, drive_rot, geom):
    """One drive's lab-frame disturbance per unit amplitude from its interpolated functions
    f[:11] (f[11] = vn/eps with the squeeze) at the folded configuration: (U (3), Omega (3),
    S_xx, S_xy, S_xz, S_yy, S_yz, S_zz, d ln eps/dt).  ``drive_rot``: the drive's own ambient
    rotation at the centre per unit amplitude (1/2 for the shear drive, 0 for the Poiseuille
    drive), part of the lowest sphere's normal velocity; ``sign``: -1 where S4 was applied
    (its action on lab vectors, chainslit.chain.orient.reconstruct)."""
    half = 0.5 * (geom[G_N] - 1.0)
    u1, u2, w3, s11, s12, s22 = f[0], f[1], f[2], f[3], f[4], f[5]
    u3, w1, w2, s13, s23 = f[6], f[7], f[8], f[9], f[10]
    sb = math.sqrt(max(0.0, 1.0 - c * c))
    rot = half * sb * (w3 + drive_rot)
    if geom[G_LUBRICATED] > 0.0:  # vn/eps stored: blend it in toward the wall (store.TRANSFORMS)
        q = f[11]
        g = eps / geom[G_BLEND_GAP]
        beta = 1.0 / (1.0 + g * g)
        rate = beta * q + (1.0 - beta) * (u1 + rot) / eps
        u1 = rate * eps - rot
    else:
        rate = (u1 + rot) / eps
    cc, ss, cs = cp * cp, sp * sp, cp * sp
    # S = Q B Q^T, B the body-frame stresslet (chainslit.chain.orient.reconstruct)
    b01, b02 = cp * s12, -sp * s13
    b11, b12, b22 = cp * s22, -sp * s23, -cp * (s11 + s22)
    return (sign * cp * u1, sign * (cc * u2 + ss * u3), cs * (u2 - u3),
            -sign * sp * w1, -sign * cs * (w2 + w3), -ss * w2 + cc * w3,
            cp * s11, cp * b01 - sp * b02, sign * (sp * b01 + cp * b02),
            cc * b11 - 2.0 * cs * b12 + ss * b22, sign * (cs * (b11 - b22) + (cc - ss) * b12),
            ss * b11 + 2.0 * cs * b12 + cc * b22, cp * rate)


@njit(cache=True)
def _folded_angle(qy, qz):
    sl = math.sqrt(qy * qy + qz * qz)
    if sl > 0.0:
        return qy / sl, qz / sl
    return 1.0, 0.0


@njit(cache=True)
def _answers(x, eps, flip, geom, ts, tp, pois, out):
    """Write U, Omega, S, eps and d ln eps/dt (OUT_SIZE) from the shear drive's terms ``ts``
    and the Poiseuille drive's ``tp`` (:func:`_drive_terms`; ignored unless ``pois``), scaled
    by the flow in ``geom``'s slots (GEOM_FLOW): the local shear rate g = vy1 + 2 vy2 x and the
    curvature vy2, plus the flow's velocity and angular velocity at x.  The Poiseuille drive is
    even under S4 where the shear drive is odd: its terms change sign where S4 was applied."""
    vy1, vy2 = geom[G_VY1], geom[G_VY2]
    g = vy1 + 2.0 * vy2 * x
    a = (-vy2 if flip else vy2) if pois else 0.0
    out[0] = g * ts[0] + a * tp[0]
    out[1] = g * ts[1] + a * tp[1] + (geom[G_VY0] + vy1 * x + vy2 * x * x)
    out[2] = g * ts[2] + a * tp[2] + geom[G_VZ0]
    out[3] = g * ts[3] + a * tp[3]
    out[4] = g * ts[4] + a * tp[4]
    out[5] = g * ts[5] + a * tp[5] + 0.5 * g
    out[6] = g * ts[6] + a * tp[6]
    out[7] = out[9] = g * ts[7] + a * tp[7]
    out[8] = out[12] = g * ts[8] + a * tp[8]
    out[10] = g * ts[9] + a * tp[9]
    out[11] = out[13] = g * ts[10] + a * tp[10]
    out[14] = g * ts[11] + a * tp[11]
    out[15] = eps
    out[16] = g * ts[12] + a * tp[12]


@njit(cache=True)
def table_point(x, px, py, pz, coef, geom, out):
    """Evaluate one configuration (x, p) into ``out`` (OUT_SIZE,); returns the status.

    x: centre height (d); (px, py, pz): unit orientation.  Symmetries S1 and
    S4 map (x, p) onto the fundamental domain; the response is mapped back.  A table of
    both drives (coef holding 2 blocks of :func:`_block_size`) answers flows quadratic in x;
    for a flow without curvature only the shear block is interpolated.
    """
    status, flip, c, eps, qy, qz = _fold(x, px, py, pz, geom)
    if status >= STATUS_OUTSIDE:
        _fill_nan(out)
        return status
    s, chi = _coords(eps, c, geom)
    nb = _block_size(geom)
    cp, sp = _folded_angle(qy, qz)
    sign = -1.0 if flip else 1.0
    pois = coef.shape[2] >= 2 * nb and geom[G_VY2] != 0.0
    if pois:     # both blocks in one pass (one set of weights, rows read once)
        buf = np.empty(2 * nb)
        _interp_block(s, chi, coef, geom, buf, 0, 2 * nb)
        ts = _drive_terms(buf, c, eps, cp, sp, sign, DRIVE_OMEGA, geom)
        tp = _drive_terms(buf[nb:], c, eps, cp, sp, sign, 0.0, geom)
    else:        # the shear drive alone (a flow without curvature skips the other block)
        _interp_block(s, chi, coef, geom, out, 0, nb)
        ts = _drive_terms(out, c, eps, cp, sp, sign, DRIVE_OMEGA, geom)
        tp = ts
    _answers(x, eps, flip, geom, ts, tp, pois, out)
    return status


@njit(cache=True)
def table_batch(x, p, coef, geom, out, status):
    """Evaluate m configurations: x (m,), p (m, 3) -> out (m, OUT_SIZE), status (m,)."""
    buf = np.empty(OUT_SIZE)
    for i in range(x.shape[0]):
        status[i] = table_point(x[i], p[i, 0], p[i, 1], p[i, 2], coef, geom, buf)
        for k in range(OUT_SIZE):
            out[i, k] = buf[k]


# --------------------------------------------------------------------------
# mobility tables (chainslit.tables.mobility_tables)
# --------------------------------------------------------------------------
MOB_OUT = 52
"""Output of :func:`mobility_point`: M (6 x 6 row-major, lab frame), the divergence d (6)
and the Brownian stress field B (3 x 3 row-major), both per unit kT, and the gap eps (d)."""
MOB_FUNCTIONS = 18
"""Functions of a mobility kernel's ``coef``: the 12 mobility functions (the first three
divided by the gap), d_x, d_y, d_rz, b_xx, b_xy, b_yy (chainslit.chain.rigid_mobility)."""


@njit(cache=True)
def _set_sym3(m, i0, j0, a, b, c, d, e, f, stride):
    """Symmetric 3 x 3 block [[a, b, c], [b, d, e], [c, e, f]] at rows i0, columns j0 of m
    given as index triples (flattened, row stride ``stride``)."""
    vals = (a, b, c, b, d, e, c, e, f)
    for r in range(3):
        for k in range(3):
            m[i0[r] * stride + j0[k]] = vals[3 * r + k]


@njit(cache=True)
def mobility_point(x, px, py, pz, coef, geom, out):
    """Lab-frame M, d, B of one configuration (x, p) into ``out`` (MOB_OUT,); the status.

    Body frame p0 = (c, sqrt(1 - c^2), 0): the even block (U_x, U_y, Omega_z) is stored in
    the contact basis a = U_x + (n - 1)/2 sqrt(1 - c^2) Omega_z (with the sphere–wall
    squeeze, geom[G_LUBRICATED] = 1, its a-row divided by the gap, so that the normal mobility
    of the lowest sphere vanishes like the gap), the odd block
    (U_z, Omega_x, Omega_y) as it is.  Q (rotation about e_x taking p0 to the folded p)
    and, for x > h/2, G = diag(-1, -1, 1, -1, -1, 1) (S4) map them to the lab frame.
    """
    status, flip, c, eps, qy, qz = _fold(x, px, py, pz, geom)
    if status >= STATUS_OUTSIDE:
        _fill_nan(out)
        return status
    f = np.empty(MOB_FUNCTIONS)
    _interpolate(eps, c, coef, geom, f)
    t = 0.5 * (geom[G_N] - 1.0) * math.sqrt(max(0.0, 1.0 - c * c))
    g = eps if geom[G_LUBRICATED] > 0.0 else 1.0   # the a-row is stored divided by the gap
    aa, ay, az = f[0] * g, f[1] * g, f[2] * g
    yy, yz, zz = f[3], f[4], f[5]
    # even block back from the contact basis: M_e = T^-1 M' T^-T, T^-1 = I - t e_x e_z^T
    exx = aa - 2.0 * t * az + t * t * zz
    exy = ay - t * yz
    exz = az - t * zz
    body = np.zeros(36)
    _set_sym3(body, (0, 1, 5), (0, 1, 5), exx, exy, exz, yy, yz, zz, 6)
    _set_sym3(body, (2, 3, 4), (2, 3, 4), f[6], f[7], f[8], f[9], f[10], f[11], 6)
    sl = math.sqrt(qy * qy + qz * qz)
    if sl > 0.0:
        cp, sp = qy / sl, qz / sl
    else:
        cp, sp = 1.0, 0.0
    q = np.zeros(36)   # Q6 = diag(Q, Q), Q rotation about e_x by psi
    for b in (0, 3):
        q[b * 6 + b] = 1.0
        q[(b + 1) * 6 + b + 1] = cp
        q[(b + 1) * 6 + b + 2] = -sp
        q[(b + 2) * 6 + b + 1] = sp
        q[(b + 2) * 6 + b + 2] = cp
    sg = np.ones(6)
    if flip:
        sg[0] = sg[1] = sg[3] = sg[4] = -1.0
    tmp = np.zeros(36)
    for i in range(6):
        for k in range(6):
            acc = 0.0
            for j in range(6):
                acc += q[i * 6 + j] * body[j * 6 + k]
            tmp[i * 6 + k] = acc
    for i in range(6):
        for k in range(6):
            acc = 0.0
            for j in range(6):
                acc += tmp[i * 6 + j] * q[k * 6 + j]
            out[i * 6 + k] = sg[i] * sg[k] * acc
    db = (f[12], f[13], 0.0, 0.0, 0.0, f[14])
    for i in range(6):
        acc = 0.0
        for j in range(6):
            acc += q[i * 6 + j] * db[j]
        out[36 + i] = sg[i] * acc
    bb = (f[15], f[16], 0.0, f[16], f[17], 0.0, 0.0, 0.0, -(f[15] + f[17]))
    for i in range(3):
        for k in range(3):
            acc = 0.0
            for j in range(3):
                for m in range(3):
                    acc += q[i * 6 + j] * bb[j * 3 + m] * q[k * 6 + m]
            out[42 + i * 3 + k] = sg[i] * sg[k] * acc
    out[51] = eps
    return status


@njit(cache=True)
def mobility_batch(x, p, coef, geom, out, status):
    """:func:`mobility_point` for m configurations: x (m,), p (m, 3) -> out (m, MOB_OUT)."""
    buf = np.empty(MOB_OUT)
    for i in range(x.shape[0]):
        status[i] = mobility_point(x[i], p[i, 0], p[i, 1], p[i, 2], coef, geom, buf)
        for k in range(MOB_OUT):
            out[i, k] = buf[k]


@njit(cache=True)
def stored_batch(x, p, coef, geom, out, status, flips):
    """The stored functions (no reconstruction) at the folded configurations of x (m,),
    p (m, 3): out (m, k), status (m,), flips (m,) 1 where S4 was applied."""
    buf = np.empty(coef.shape[2])
    for i in range(x.shape[0]):
        st, flip, c, eps, _, _ = _fold(x[i], p[i, 0], p[i, 1], p[i, 2], geom)
        status[i] = st
        flips[i] = 1 if flip else 0
        if st >= STATUS_OUTSIDE:
            _fill_nan(buf)
        else:
            _interpolate(eps, c, coef, geom, buf)
        for k in range(coef.shape[2]):
            out[i, k] = buf[k]


FACTOR_SIZE = 22
"""Output of :func:`_factors` (what a Brownian step needs at (x, p)): the lower Cholesky
factors (l11, l21, l22, l31, l32, l33) of the even block in the contact basis and of the odd
block, t, cos psi, sin psi, the S4 sign (+1 or -1), then the lab-frame divergence d (6, per
unit kT)."""


@njit(cache=True)
def _chol3(a, b, c, d, e, f, out, o):
    """Lower Cholesky factor of [[a, b, c], [b, d, e], [c, e, f]] into out[o:o + 6]; a pivot
    that is not positive (round-off of a mobility that vanishes at contact) gives 0."""
    l11 = math.sqrt(a) if a > 0.0 else 0.0
    l21 = b / l11 if l11 > 0.0 else 0.0
    l31 = c / l11 if l11 > 0.0 else 0.0
    r = d - l21 * l21
    l22 = math.sqrt(r) if r > 0.0 else 0.0
    l32 = (e - l31 * l21) / l22 if l22 > 0.0 else 0.0
    r = f - l31 * l31 - l32 * l32
    l33 = math.sqrt(r) if r > 0.0 else 0.0
    out[o], out[o + 1], out[o + 2] = l11, l21, l22
    out[o + 3], out[o + 4], out[o + 5] = l31, l32, l33


@njit(cache=True)
def _factors(f, eps, c, flip, qy, qz, geom, out):
    """Into ``out`` (FACTOR_SIZE,), from the interpolated mobility functions f at (x, p).

    M = G Q6 blockdiag(T^-1 L' L'^T T^-T, L_o L_o^T) Q6^T G (see :func:`mobility_point`),
    so L xi for six standard normals xi is :func:`factor_noise` of these factors: two 3 x 3
    Cholesky factors instead of the lab-frame 6 x 6 one.
    """
    g = eps if geom[G_LUBRICATED] > 0.0 else 1.0
    _chol3(f[0] * g, f[1] * g, f[2] * g, f[3], f[4], f[5], out, 0)
    _chol3(f[6], f[7], f[8], f[9], f[10], f[11], out, 6)
    out[12] = 0.5 * (geom[G_N] - 1.0) * math.sqrt(max(0.0, 1.0 - c * c))
    sl = math.sqrt(qy * qy + qz * qz)
    cp, sp = (qy / sl, qz / sl) if sl > 0.0 else (1.0, 0.0)
    sg = -1.0 if flip else 1.0
    out[13], out[14], out[15] = cp, sp, sg
    # d: body (d_x, d_y, 0; 0, 0, d_rz) -> lab (Q about e_x, then S4 signs (-1, -1, 1))
    out[16] = sg * f[12]
    out[17] = sg * cp * f[13]
    out[18] = sp * f[13]
    out[19] = 0.0
    out[20] = -sg * sp * f[14]
    out[21] = cp * f[14]


VELOCITY_FUNCTIONS = (0, 1, 2, 6, 7, 8, 11)
"""Stored functions a Brownian step needs from a coefficient table (u1, u2, w3, u3, w1, w2 and,
with the squeeze, vn/eps): :func:`velocity_coefficients` puts them first."""


def velocity_coefficients(coef):
    """(coefficients with the velocity functions of each drive first, their number) for
    :func:`brownian_point`: per drive block (11 functions, 12 with the squeeze) the entries of
    :data:`VELOCITY_FUNCTIONS` in it, block after block."""
    k = coef.shape[2]
    nb = 12 if k % 12 == 0 else 11
    first = [b * nb + j for b in range(k // nb) for j in VELOCITY_FUNCTIONS if j < nb]
    rest = [j for j in range(k) if j not in first]
    return np.ascontiguousarray(coef[:, :, first + rest]), len(first)


@njit(cache=True)
def _velocity_block(f, j0, per, buf):
    """buf[:12] = one drive's functions with only the velocity entries (from f[j0:j0 + per])."""
    for k in range(12):
        buf[k] = 0.0
    buf[0], buf[1], buf[2] = f[j0], f[j0 + 1], f[j0 + 2]
    buf[6], buf[7], buf[8] = f[j0 + 3], f[j0 + 4], f[j0 + 5]
    if per == 7:
        buf[11] = f[j0 + 6]


@njit(cache=True)
def brownian_point(x, px, py, pz, vcoef, nv, nf, sgeom, mcoef, mgeom, same, f, sbuf, fac):
    """One Brownian step's lookups: U and Omega of the coefficient table into ``sbuf[0:6]`` (as
    :func:`table_point`; the stresslet slots are not filled) and the mobility table's
    :func:`_factors` into ``fac``, with one fold and, when the two grids share their
    coordinates (``same``: every entry of the geometries but the node counts equal), one
    coordinate computation.  ``vcoef``, ``nv``: :func:`velocity_coefficients` of a table
    with ``nf`` stored functions (one drive block or two); only those nv and the mobility and
    drift functions are interpolated."""
    status, flip, c, eps, qy, qz = _fold(x, px, py, pz, sgeom)
    if status >= STATUS_OUTSIDE:
        return status
    s, chi = _coords(eps, c, sgeom)
    _interp_n(s, chi, vcoef, sgeom, f, nv)
    per = 7 if _block_size(sgeom) == 12 else 6
    cp, sp = _folded_angle(qy, qz)
    sign = -1.0 if flip else 1.0
    _velocity_block(f, 0, per, sbuf)
    ts = _drive_terms(sbuf, c, eps, cp, sp, sign, DRIVE_OMEGA, sgeom)
    pois = nv >= 2 * per and sgeom[G_VY2] != 0.0
    tp = ts
    if pois:
        _velocity_block(f, per, per, sbuf)
        tp = _drive_terms(sbuf, c, eps, cp, sp, sign, 0.0, sgeom)
    _answers(x, eps, flip, sgeom, ts, tp, pois, sbuf)
    if not same:
        s, chi = _coords(eps, c, mgeom)
    _interp_n(s, chi, mcoef, mgeom, f, 15)
    _factors(f, eps, c, flip, qy, qz, mgeom, fac)
    return status


@njit(cache=True)
def factor_apply(fac, force, out):
    """out (6,) = M F in the lab frame for a generalized force F (6,): L (L^T F) with the
    factors of :func:`_factors` (L^T is the transpose of :func:`factor_noise`'s map)."""
    cp, sp, sg = fac[13], fac[14], fac[15]
    # back to the body frame: the transpose of the lab map of factor_noise
    bx = sg * force[0]
    by = cp * sg * force[1] + sp * force[2]
    bz = -sp * sg * force[1] + cp * force[2]
    rx = sg * force[3]
    ry = cp * sg * force[4] + sp * force[5]
    rz = -sp * sg * force[4] + cp * force[5]
    # even block (u_x, u_y, w_z): T^-T, then L_e^T; odd block (u_z, w_x, w_y): L_o^T
    a0, a1, a2 = bx, by, rz - fac[12] * bx
    xi = np.empty(6)
    xi[0] = fac[0] * a0 + fac[1] * a1 + fac[3] * a2
    xi[1] = fac[2] * a1 + fac[4] * a2
    xi[2] = fac[5] * a2
    xi[3] = fac[6] * bz + fac[7] * rx + fac[9] * ry
    xi[4] = fac[8] * rx + fac[10] * ry
    xi[5] = fac[11] * ry
    factor_noise(fac, xi, out)


@njit(cache=True)
def factor_noise(fac, xi, out):
    """out (6,) = L xi in the lab frame, L L^T = M, from :func:`_factors`."""
    a = fac[0] * xi[0]
    uy = fac[1] * xi[0] + fac[2] * xi[1]
    wz = fac[3] * xi[0] + fac[4] * xi[1] + fac[5] * xi[2]
    ux = a - fac[12] * wz                        # back from the contact basis, T^-1
    uz = fac[6] * xi[3]
    wx = fac[7] * xi[3] + fac[8] * xi[4]
    wy = fac[9] * xi[3] + fac[10] * xi[4] + fac[11] * xi[5]
    cp, sp, sg = fac[13], fac[14], fac[15]
    out[0] = sg * ux
    out[1] = sg * (cp * uy - sp * uz)
    out[2] = sp * uy + cp * uz
    out[3] = sg * wx
    out[4] = sg * (cp * wy - sp * wz)
    out[5] = sp * wy + cp * wz
