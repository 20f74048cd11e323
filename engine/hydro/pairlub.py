"""Exact near field of a rigid doublet of two touching equal spheres (pair superposition).

Conventions are those of chainslit.hydro.fts (11 generalized dof, SYM5 basis, forces,
torques and stresslets exerted ON THE FLUID, eta = 1) and chainslit.hydro.rigid
(rigid-body map ``rigid_projection``, ambient-strain map ``strain_drive``,
chain stresslet S = sum_k [S_k + (F_k d_k)_sym]).

Doublet body frame: axis e_x, origin at the contact point, sphere 1 at
-a e_x, sphere 2 at +a e_x.  The doublet's generalized velocity is
V = (U', Omega', -E5) (rigid motion relative to the ambient linear flow, origin
at the contact point) and its generalized force P = (F, T, S5) (totals over
both spheres, torque and stresslet about the contact point).

Exact resistance (Jeffrey & Onishi 1984; Jeffrey 1992)
------------------------------------------------------
For two equal spheres (lambda = 1) at gap xi = r/a - 2 every scalar resistance
function has the near-field form

    f(xi) = p_f / xi + l_f ln(1/xi) + c_f + O(xi ln xi),

with the singular coefficients p_f, l_f in closed form and the constants c_f
given by convergent sums over the twin-multipole coefficients: Jeffrey &
Onishi, J. Fluid Mech. 139:261 (1984), eqs. (3.17), (3.22)-(3.23) (X^A),
(4.15)-(4.18) (Y^A), (5.6) (Y^B), (7.10)
(Y^C); Jeffrey, Phys. Fluids A 4:16 (1992), eqs. (19)-(21) (X^G), (27)-(29)
(Y^G), (35)-(37) (Y^H), (48)-(50) (X^M), (64)-(66) (Y^M), (79)-(81) (Z^M); in
the corrected, uniformly non-dimensionalised form of Townsend,
arXiv:1802.08226 (2018), eqs. (14)-(46) (X^C in closed form, his eqs.
(26)-(27)); equation numbers of the 1984/1992 papers as cited by Townsend.
:data:`NEAR_FIELD` lists (p_f, l_f, c_f) at lambda = 1.  The c_f were
evaluated for this module from those published sums: the twin-multipole
coefficients f_k were generated with the published recurrences to order
k = 160 (checked against 40-digit arithmetic to 1e-13 up to k = 70, and via
:func:`pair_resistance`, against the FTS resistance of chainslit.hydro.fts at
s = r/a = 4 and 8: 2e-3 and 3e-5 relative); the terms of the sums decay as a
damped oscillation, roughly m^-3.5 cos(2.64 sqrt(m)), and that tail was
fitted and summed.  Uncertainty (spread over fit windows): <= 1e-5 for X^A,
Y^A, Y^B, Y^C, Y^H, Z^M and <= 1e-4 for X^G, Y^G, X^M, Y^M.  The six-digit
lambda = 1 values tabulated by Townsend (2018; repository table
``scalars_general_resistance_nearfield.txt``) and used in public
Stokesian-dynamics codes (0.995419, -0.350153, 0.998317, -0.273652, 0.23892,
-0.00162268, 0.702834, -0.027464, ...) are partial sums to order ~100; they
differ from ours by <= 7e-5 (A, B, C), <= 1e-4 (G, H) and <= 6e-4 (M).

The 22 x 22 resistance of the pair is assembled from the tensor forms of
Kim & Karrila, *Microhydrodynamics* (1991) ch. 11 (A, B, C, G, H, M; for
lambda = 1 the scalings are 6 pi a, 4 pi a^2, 8 pi a^3, 4 pi a^2, 8 pi a^3,
(20/3) pi a^3), R2(xi) = R_pole / xi + R_log ln(1/xi) + R_const + ..., and
projected with the rigid map Pi of the doublet.  Rigid motion and ambient
strain leave the gap unchanged, so Pi^T R_pole Pi = Pi^T R_log Pi = 0 (checked
in tests/hydro/test_pairlub.py); as R_pole is positive semi-definite this also
gives R_pole Pi = 0, so the O(xi) change of Pi with the gap adds nothing, and

    R_doublet = Pi^T R_const Pi       (lim xi -> 0, exact).

Entry by entry (body frame; F / U in eta a, T / Omega in eta a^3):

* axial translation: R[0,0] = 2 * 6 pi a (X^A_11 + X^A_12);
* broadside translation: R[1,1] = R[2,2] = 2 * 6 pi a (Y^A_11 + Y^A_12); no
  coupling to rotation or strain about the contact point (centre of symmetry);
* axial rotation: R[3,3] = 2 * 8 pi a^3 (X^C_11 + X^C_12) = 12 pi a^3 zeta(3);
* rotation about e_z (e_y): R[5,5] = 2 pi a^3 [8 (Y^C_11 + Y^C_12)
  + 8 (Y^B_11 - Y^B_12) + 6 (Y^A_11 - Y^A_12)] (the ln terms cancel);
* torque-strain coupling R[5,8] = R[8,5] (Omega_z with E_xy, likewise
  Omega_y with E_xz): Y^H, Y^G, and Y^A, Y^B through the strain-driven
  sphere velocities -E.x_k;
* stresslet-strain: X^M, X^G, X^A (axisymmetric B0), Y^M, Y^G, Y^A (B2, B3),
  Z^M alone (B1, B4).
"""
import functools

import numpy as np
from scipy.special import zeta

from chainslit.hydro.fts import A_RADIUS, LEVI, SYM5, rpy_pair_block, self_block
from chainslit.hydro.rigid import rigid_projection, strain_drive

_ZETA3 = float(zeta(3.0))

NEAR_FIELD = {
    # name: (pole p_f, log l_f, constant c_f), lambda = 1, xi = r/a - 2.
    # Singular coefficients: J&O (1984) / Jeffrey (1992) g-functions at lambda = 1.
    "XA11": (1 / 4, 9 / 40, 0.995359),      # J&O (3.17), A^X_11 (3.22)
    "XA12": (-1 / 4, -9 / 40, -0.350222),   # J&O (3.17), A^X_12 (3.23)
    "YA11": (0.0, 1 / 6, 0.998323),         # J&O (4.15), A^Y_11 (4.17)
    "YA12": (0.0, -1 / 6, -0.273662),       # J&O (4.16), A^Y_12 (4.18)
    "YB11": (0.0, -1 / 4, 0.238968),        # J&O (5.6), B^Y_11
    "YB12": (0.0, 1 / 4, -0.001665),        # J&O (5.6), B^Y_12
    "XC11": (0.0, 0.0, 7 * _ZETA3 / 8),     # Townsend (26): zeta(3, 1/2)/8
    "XC12": (0.0, 0.0, -_ZETA3 / 8),        # Townsend (27): -zeta(3)/8
    "YC11": (0.0, 1 / 5, 0.702852),         # J&O (7.10), C^Y_11
    "YC12": (0.0, 1 / 20, -0.027434),       # J&O (7.10), C^Y_12
    "XG11": (3 / 8, 27 / 80, -0.469294),    # Jeffrey (19)-(21), G^X_11
    "XG12": (-3 / 8, -27 / 80, 0.195409),   # Jeffrey (19)-(21), G^X_12
    "YG11": (0.0, 1 / 8, -0.141057),        # Jeffrey (27)-(29), G^Y_11
    "YG12": (0.0, -1 / 8, 0.102412),        # Jeffrey (27)-(29), G^Y_12
    "YH11": (0.0, 1 / 40, -0.074075),       # Jeffrey (35)-(37), H^Y_11
    "YH12": (0.0, 1 / 10, -0.029354),       # Jeffrey (35)-(37), H^Y_12
    "XM11": (3 / 20, 27 / 200, 0.717339),   # Jeffrey (48)-(50), M^X_11
    "XM12": (3 / 20, 27 / 200, -0.145999),  # Jeffrey (48)-(50), M^X_12
    "YM11": (0.0, 3 / 25, 0.884534),        # Jeffrey (64)-(66), M^Y_11
    "YM12": (0.0, 3 / 100, -0.207681),      # Jeffrey (64)-(66), M^Y_12
    "ZM11": (0.0, 0.0, 1.025090),           # Jeffrey (79)-(81), M^Z_11
    "ZM12": (0.0, 0.0, -0.072308),          # Jeffrey (79)-(81), M^Z_12
}
"""Near-field (pole, log, constant) of the 22 scalar resistance functions, lambda = 1."""

_I3 = np.eye(3)


def _tensors(v, e, a):
    """Blocks of one (alpha, beta) pair for direction e: dict of FU, TU, TO, SU, SO, SE.

    ``v`` maps "XA", "YA", "YB", "XC", "YC", "XG", "YG", "YH", "XM", "YM", "ZM"
    to scalar values (Kim & Karrila 1991, ch. 11 tensor forms).
    """
    ee = np.outer(e, e)
    perp = _I3 - ee
    eps_e = np.einsum("ijk,k->ij", LEVI, e)
    fu = 6 * np.pi * a * (v["XA"] * ee + v["YA"] * perp)
    tu = 4 * np.pi * a**2 * v["YB"] * eps_e
    to = 8 * np.pi * a**3 * (v["XC"] * ee + v["YC"] * perp)
    g = (v["XG"] * np.einsum("ij,k->ijk", ee - _I3 / 3, e)
         + v["YG"] * (np.einsum("i,jk->ijk", e, _I3) + np.einsum("j,ik->ijk", e, _I3)
                      - 2 * np.einsum("i,j,k->ijk", e, e, e)))
    h = v["YH"] * (np.einsum("ikl,l,j->ijk", LEVI, e, e) + np.einsum("jkl,l,i->ijk", LEVI, e, e))
    d, dd = _I3, np.einsum("ij,kl->ijkl", ee, _I3)
    m0 = 1.5 * np.einsum("ij,kl->ijkl", ee - d / 3, ee - d / 3)
    m1 = 0.5 * (np.einsum("ik,jl->ijkl", ee, d) + np.einsum("jk,il->ijkl", ee, d)
                + np.einsum("il,jk->ijkl", ee, d) + np.einsum("jl,ik->ijkl", ee, d)
                - 4 * np.einsum("ij,kl->ijkl", ee, ee))
    m2 = 0.5 * (np.einsum("ik,jl->ijkl", d, d) + np.einsum("jk,il->ijkl", d, d)
                - np.einsum("ij,kl->ijkl", d, d) + dd + np.einsum("ij,kl->ijkl", d, ee)
                - np.einsum("ik,jl->ijkl", ee, d) - np.einsum("jk,il->ijkl", ee, d)
                - np.einsum("il,jk->ijkl", ee, d) - np.einsum("jl,ik->ijkl", ee, d)
                + np.einsum("ij,kl->ijkl", ee, ee))
    m = v["XM"] * m0 + v["YM"] * m1 + v["ZM"] * m2
    return {
        "FU": fu, "TU": tu, "TO": to,
        "SU": 4 * np.pi * a**2 * np.einsum("cij,ijk->ck", SYM5, g),
        "SO": 8 * np.pi * a**3 * np.einsum("cij,ijk->ck", SYM5, h),
        "SE": 20 * np.pi * a**3 / 3 * np.einsum("cij,ijkl,dkl->cd", SYM5, m, SYM5),
    }


def pair_resistance(values, a=A_RADIUS):
    """22 x 22 grand resistance of two equal spheres on the x axis from scalar values.

    Parameters
    ----------
    values : dict, the 22 names of :data:`NEAR_FIELD` -> float (dimensionless
        resistance functions, Jeffrey & Onishi normalisation at lambda = 1).
    a : float, sphere radius.

    Returns
    -------
    (22, 22) array in the chainslit.hydro.fts convention, sphere 1 (rows/cols 0-10) at
    -x, sphere 2 at +x; d = e_x points from 1 to 2.  Blocks (2,2) and (2,1)
    are (1,1) and (1,2) with d -> -d (Kim & Karrila 1991, ch. 11); the
    force-rotation and force/torque-strain blocks follow by reciprocity, so the
    result is symmetric by construction.
    """
    d = np.array([1.0, 0.0, 0.0])
    blk = {}
    for al in range(2):
        for be in range(2):
            suffix = "11" if al == be else "12"
            v = {k[:2]: values[k] for k in values if k.endswith(suffix)}
            blk[al, be] = _tensors(v, d if al == 0 else -d, a)
    r = np.zeros((22, 22))
    for al in range(2):
        for be in range(2):
            b, bt = blk[al, be], blk[be, al]
            sub = np.zeros((11, 11))
            sub[:3, :3], sub[3:6, :3], sub[3:6, 3:6] = b["FU"], b["TU"], b["TO"]
            sub[6:, :3], sub[6:, 3:6], sub[6:, 6:] = b["SU"], b["SO"], b["SE"]
            sub[:3, 3:6] = bt["TU"].T
            sub[:3, 6:], sub[3:6, 6:] = bt["SU"].T, bt["SO"].T
            r[11 * al:11 * al + 11, 11 * be:11 * be + 11] = sub
    return r


def doublet_map(a=A_RADIUS):
    """Pi (22, 11): doublet (U', Omega', -E5) about the contact point -> sphere data.

    Columns 0-5: chainslit.hydro.rigid.rigid_projection; column 6 + i: the ambient
    strain E = -SYM5[i] through chainslit.hydro.rigid.strain_drive, so that
    Pi^T R Pi carries the chain stresslet of rigid.solve_rigid (paper Eq. 5).
    """
    offs = np.array([[-a, 0.0, 0.0], [a, 0.0, 0.0]])
    return np.hstack([rigid_projection(offs), strain_drive(offs, -SYM5)])


def doublet_resistance_exact(a=A_RADIUS):
    """Exact resistance of a rigid doublet of two touching equal spheres.

    Parameters
    ----------
    a : float
        Sphere radius (engine units: diameter 1, so a = 0.5); eta = 1.

    Returns
    -------
    (11, 11) ndarray
        Body frame (axis e_x, origin at the contact point).  Velocity
        (U', Omega', -E5) of the rigid doublet relative to the ambient linear
        flow, force (F, T, S5) exerted on the fluid (totals over both spheres,
        T and S about the contact point), chainslit.hydro.fts convention.  F / U scales
        as eta a, T / Omega, T / E and S / E as eta a^3.

    Notes
    -----
    R = Pi^T R_const Pi, R_const the constant part of the lambda = 1
    near-field forms (:data:`NEAR_FIELD`; Jeffrey & Onishi 1984, Jeffrey
    1992, Townsend 2018), Pi = :func:`doublet_map`; see the module notes for
    why this is the exact contact limit.

    Independent checks (tests/hydro/test_pairlub.py), per sphere unless stated:
    axial drag R[0,0] / (12 pi a) = 0.64514 (Stimson & Jeffery 1926: 0.6451);
    broadside R[1,1] / (12 pi a) = 0.72466 (Nir & Acrivos 1973, Table 2:
    8.691 / 12 = 0.72425); axial rotation R[3,3] / (16 pi a^3) =
    (3/4) zeta(3) = 0.90154 (Nir & Acrivos: 14.42 / 16 = 0.90125); rotation
    about e_z, whole doublet, R[5,5] / (pi a^3) = 29.921 (Nir & Acrivos:
    29.92).  In shear the free doublet turns as Omega - Omega_inf =
    B p x (E.p) (axis p in the shear plane) with Bretherton constant
    B = sqrt(2) R[5,8] / R[5,5] = 0.594, i.e. a Jeffery orbit of equivalent
    aspect ratio sqrt((1 + B) / (1 - B)) = 1.98; no published exact value was
    found to compare with (FTS level: B = 0.607).
    """
    pi = doublet_map(a)
    r_c = pair_resistance({k: v[2] for k, v in NEAR_FIELD.items()}, a)
    out = pi.T @ r_c @ pi
    return 0.5 * (out + out.T)


def doublet_resistance_fts(a=A_RADIUS):
    """The same doublet resistance at FTS level (RPY / Durlofsky–Brady–Bossis).

    Parameters
    ----------
    a : float
        Sphere radius; eta = 1.

    Returns
    -------
    (11, 11) ndarray
        As :func:`doublet_resistance_exact`: R = Pi^T inv(M2) Pi, M2 the
        22 x 22 free-space grand mobility of spheres at -a e_x and +a e_x
        (chainslit.hydro.fts ``self_block``, ``rpy_pair_block``), Pi = :func:`doublet_map`
        (the construction of chainslit.hydro.rigid.solve_rigid).

    Notes
    -----
    Axial drag per sphere 400/623 = 0.6421 (derived by hand in the tests);
    the often-quoted RPY value 8/13 = 0.6154 is the FT truncation (no
    stresslets).  Entries lie within 1.5 % of the exact ones.
    """
    x1, x2 = np.array([-a, 0.0, 0.0]), np.array([a, 0.0, 0.0])
    m2 = np.zeros((22, 22))
    m2[:11, :11] = m2[11:, 11:] = self_block(a)
    m2[:11, 11:] = rpy_pair_block(x1 - x2, a)
    m2[11:, :11] = rpy_pair_block(x2 - x1, a)
    r2 = np.linalg.inv(m2)
    r2 = 0.5 * (r2 + r2.T)
    pi = doublet_map(a)
    out = pi.T @ r2 @ pi
    return 0.5 * (out + out.T)


def rotation_to(p):
    """Proper rotation Q (3, 3) with Q e_x = p / |p|.

    Rodrigues' formula about e_x x p; for p = -e_x the rotation by pi about
    e_z.  Vectors and pseudovectors (proper rotation) map as v_lab = Q v_body.
    """
    p = np.asarray(p, dtype=float)
    p = p / np.linalg.norm(p)
    ex = np.array([1.0, 0.0, 0.0])
    v = np.cross(ex, p)
    c = float(ex @ p)
    if c < -1.0 + 1e-12:
        return np.diag([-1.0, -1.0, 1.0])
    vx = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    return _I3 + vx + vx @ vx / (1.0 + c)


def sym5_rotation(q):
    """Induced map D (5, 5) on SYM5 components: (Q A Q^T)_5 = D A_5."""
    return np.einsum("cij,ik,dkl,jl->cd", SYM5, q, SYM5, q)


def frame_rotation(q):
    """T (11, 11) = blockdiag(Q, Q, D): body-frame generalized vectors -> lab frame."""
    t = np.zeros((11, 11))
    t[:3, :3] = t[3:6, 3:6] = q
    t[6:, 6:] = sym5_rotation(q)
    return t


def doublet_correction(p, a=A_RADIUS):
    """Near-field correction of a touching doublet with axis p, in the lab frame.

    Parameters
    ----------
    p : (3,) array_like
        Doublet axis (normalised here; p and -p give the same result).
    a : float
        Sphere radius; eta = 1.

    Returns
    -------
    (11, 11) ndarray
        Delta R = T (R_exact - R_FTS) T^T, T = :func:`frame_rotation`
        (:func:`rotation_to` (p)), acting on the doublet's (U', Omega', -E5)
        about its contact point (chainslit.hydro.fts convention).  Both matrices are
        invariant under rotations about the axis, so Delta R depends on p
        only.  For pair superposition on a chain, with Pi_c the 11 x 11 map of
        the chain's (U', Omega', -E5) to the contact point c
        (``rigid_projection`` and ``strain_drive`` with the single offset c),
        add Pi_c^T Delta R Pi_c to the chain's rigid resistance.
    """
    t = frame_rotation(rotation_to(p))
    return t @ (_body_correction(a)) @ t.T


@functools.lru_cache(maxsize=16)
def _body_correction_cached(a):
    d = doublet_resistance_exact(a) - doublet_resistance_fts(a)
    d.setflags(write=False)
    return d


def _body_correction(a):
    return _body_correction_cached(float(a))
