"""Force–torque–stresslet (FTS) conventions and free-space (RPY) sphere blocks.

Conventions shared by every model (one source of truth)
-------------------------------------------------------
Units: sphere diameter d = 1 (radius ``a = 0.5``), viscosity eta = 1, shear rate 1.

Each sphere carries 11 generalized degrees of freedom, ordered

    velocity side  V = (U' [3], Omega' [3], -E [5])
    force side     P = (F [3],  T [3],      S [5])

* ``U' = U - u_inf(r_k)`` and ``Omega' = Omega - Omega_inf`` are the sphere's
  velocities relative to the ambient flow at its centre; ``E`` is the ambient
  rate of strain (the sphere is rigid, so its own strain rate is 0).
* ``F, T, S`` are the force, torque and stresslet the sphere exerts ON THE FLUID
  (Durlofsky, Brady & Bossis, J. Fluid Mech. 180:21, 1987).  The hydrodynamic
  force on the sphere is ``-F``; the particle's stresslet (its contribution to
  the suspension stress, paper Eq. 7) is ``-S``.
* Symmetric traceless tensors are stored in the orthonormal basis ``SYM5``
  (``A:B = sum_i A5_i B5_i``), see :func:`sym5_basis`.
* Grand mobility: ``V = M P``; grand resistance ``R = M^-1``: ``P = R V``.
  Both are symmetric positive definite.  An isolated sphere in free space has
  ``R = diag(6 pi a I3, 8 pi a^3 I3, (20/3) pi a^3 I5)``, so in unbounded shear
  ``-S = (20/3) pi a^3 E``, i.e. S_xy(particle) = 5 pi / 12 = S_INF (paper Eq. 10).
"""
import numpy as np

A_RADIUS = 0.5  # sphere radius in units of the diameter d


def sym5_basis():
    """Orthonormal basis of symmetric traceless 3x3 tensors, shape (5, 3, 3).

    B0 = (2xx - yy - zz)/sqrt6, B1 = (yy - zz)/sqrt2, B2 = (xy + yx)/sqrt2,
    B3 = (xz + zx)/sqrt2, B4 = (yz + zy)/sqrt2   (x = wall normal).
    """
    b = np.zeros((5, 3, 3))
    b[0] = np.diag([2.0, -1.0, -1.0]) / np.sqrt(6.0)
    b[1] = np.diag([0.0, 1.0, -1.0]) / np.sqrt(2.0)
    b[2, 0, 1] = b[2, 1, 0] = 1.0 / np.sqrt(2.0)
    b[3, 0, 2] = b[3, 2, 0] = 1.0 / np.sqrt(2.0)
    b[4, 1, 2] = b[4, 2, 1] = 1.0 / np.sqrt(2.0)
    return b


SYM5 = sym5_basis()


def to_sym5(t):
    """Components of the symmetric traceless part of ``t`` (..., 3, 3) -> (..., 5)."""
    t = np.asarray(t, dtype=float)
    ts = 0.5 * (t + np.swapaxes(t, -1, -2))
    return np.einsum("...ij,kij->...k", ts, SYM5)


def from_sym5(v):
    """Tensor from its SYM5 components (..., 5) -> (..., 3, 3)."""
    return np.einsum("...k,kij->...ij", np.asarray(v, dtype=float), SYM5)


def _levi():
    e = np.zeros((3, 3, 3))
    for i, j, k in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
        e[i, j, k], e[i, k, j] = 1.0, -1.0
    return e


LEVI = _levi()
_I3 = np.eye(3)


def _inv_r_derivs(r):
    """Derivatives of 1/R up to order 4 at R = r (3,): tuple of tensors."""
    rr = np.linalg.norm(r)
    d = _I3
    n = r
    t0 = 1.0 / rr
    t1 = -n / rr**3
    t2 = 3 * np.einsum("i,j->ij", n, n) / rr**5 - d / rr**3
    nnn = np.einsum("i,j,k->ijk", n, n, n)
    dn = (np.einsum("ij,k->ijk", d, n) + np.einsum("ik,j->ijk", d, n)
          + np.einsum("jk,i->ijk", d, n))
    t3 = -15 * nnn / rr**7 + 3 * dn / rr**5
    nnnn = np.einsum("i,j,k,l->ijkl", n, n, n, n)
    dnn = sum(np.einsum(s, d, n, n) for s in (
        "ij,k,l->ijkl", "ik,j,l->ijkl", "il,j,k->ijkl",
        "jk,i,l->ijkl", "jl,i,k->ijkl", "kl,i,j->ijkl"))
    dd = (np.einsum("ij,kl->ijkl", d, d) + np.einsum("ik,jl->ijkl", d, d)
          + np.einsum("il,jk->ijkl", d, d))
    t4 = 105 * nnnn / rr**9 - 15 * dnn / rr**7 + 3 * dd / rr**5
    return t0, t1, t2, t3, t4, (nnn, dn, nnnn, dnn, dd)


def _r_derivs(r, aux):
    """Derivatives of R = |r| of orders 2..4 (the ones entering G and its gradients)."""
    rr = np.linalg.norm(r)
    nnn, dn, nnnn, dnn, dd = aux
    n = r
    r2 = _I3 / rr - np.einsum("i,j->ij", n, n) / rr**3
    r3 = -dn / rr**3 + 3 * nnn / rr**5
    r4 = -dd / rr**3 + 3 * dnn / rr**5 - 15 * nnnn / rr**7
    return r2, r3, r4


def rpy_pair_block(r, a=A_RADIUS):
    """Free-space FTS grand-mobility block for two spheres, field minus source r (3,).

    Oseen tensor G = (2 I/R - grad grad R)/(8 pi), Faxén operators as in
    chainslit.hydro.greens (Durlofsky, Brady & Bossis 1987); lap lap G = 0 for R > 0 and
    lap G = -grad grad (1/R)/(4 pi).  Valid for |r| >= 2a (non-overlapping);
    returns (11, 11): V_field = block @ P_source.
    """
    r = np.asarray(r, dtype=float)
    i0, i1, i2, i3, i4, aux = _inv_r_derivs(r)
    r2, r3, r4 = _r_derivs(r, aux)
    c = 1.0 / (8 * np.pi)
    g0 = c * (2 * _I3 * i0 - r2)
    g1 = c * (2 * np.einsum("ab,g->abg", _I3, i1) - r3)           # d_g G_ab
    g2 = c * (2 * np.einsum("ab,gd->abgd", _I3, i2) - r4)        # d_g d_d G_ab
    l0 = -i2 / (4 * np.pi)                                       # lap G
    l1 = -i3 / (4 * np.pi)                                       # d_g lap G
    l2 = -i4 / (4 * np.pi)                                       # d_g d_d lap G
    a2 = a * a
    b5 = SYM5
    blk = np.zeros((11, 11))
    blk[:3, :3] = g0 + a2 / 3 * l0
    # source derivative d' = -d on functions of r - r'
    ut = -0.5 * np.einsum("dgb,abg->ad", LEVI, g1 + a2 / 6 * l1)
    us = -np.einsum("cbg,abg->ac", b5, g1 + (a2 / 10 + a2 / 6) * l1)
    of = 0.5 * np.einsum("dga,abg->db", LEVI, g1 + a2 / 6 * l1)
    ot = -0.25 * np.einsum("dga,eHb,abgH->de", LEVI, LEVI, g2)
    os_ = -0.5 * np.einsum("dga,cbH,abgH->dc", LEVI, b5, g2 + a2 / 10 * l2)
    ef = np.einsum("cag,abg->cb", b5, g1 + (a2 / 10 + a2 / 6) * l1)
    et = -0.5 * np.einsum("cag,eHb,abgH->ce", b5, LEVI, g2 + a2 / 10 * l2)
    es = -np.einsum("cag,eHb,abgH->ce", b5, b5, g2 + a2 / 5 * l2)
    blk[:3, 3:6], blk[:3, 6:] = ut, us
    blk[3:6, :3], blk[3:6, 3:6], blk[3:6, 6:] = of, ot, os_
    blk[6:, :3], blk[6:, 3:6], blk[6:, 6:] = ef, et, es
    return blk


def self_block(a=A_RADIUS):
    """Free-space FTS self mobility of one sphere: diag(1/(6 pi a), 1/(8 pi a^3), 3/(20 pi a^3))."""
    return np.diag([1 / (6 * np.pi * a)] * 3 + [1 / (8 * np.pi * a**3)] * 3
                   + [3 / (20 * np.pi * a**3)] * 5)
