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


def _lift(s, rank):
    """Scalar field s (...) broadcast against tensors of the given rank (..., 3, ..., 3)."""
    return s.reshape(s.shape + (1,) * rank)


def _inv_r_derivs(r):
    """Derivatives of 1/R up to order 4 at R = r (..., 3): tuple of tensors (..., 3^k)."""
    rr = np.linalg.norm(r, axis=-1)
    d = _I3
    n = r
    t0 = 1.0 / rr
    t1 = -n / _lift(rr**3, 1)
    nn = np.einsum("...i,...j->...ij", n, n)
    t2 = 3 * nn / _lift(rr**5, 2) - d / _lift(rr**3, 2)
    nnn = np.einsum("...ij,...k->...ijk", nn, n)
    dn = (np.einsum("ij,...k->...ijk", d, n) + np.einsum("ik,...j->...ijk", d, n)
          + np.einsum("jk,...i->...ijk", d, n))
    t3 = -15 * nnn / _lift(rr**7, 3) + 3 * dn / _lift(rr**5, 3)
    nnnn = np.einsum("...ijk,...l->...ijkl", nnn, n)
    dnn = sum(np.einsum(s, d, nn) for s in (
        "ij,...kl->...ijkl", "ik,...jl->...ijkl", "il,...jk->...ijkl",
        "jk,...il->...ijkl", "jl,...ik->...ijkl", "kl,...ij->...ijkl"))
    dd = (np.einsum("ij,kl->ijkl", d, d) + np.einsum("ik,jl->ijkl", d, d)
          + np.einsum("il,jk->ijkl", d, d))
    t4 = 105 * nnnn / _lift(rr**9, 4) - 15 * dnn / _lift(rr**7, 4) + 3 * dd / _lift(rr**5, 4)
    return t0, t1, t2, t3, t4, (rr, nn, nnn, dn, nnnn, dnn, dd)


def _r_derivs(aux):
    """Derivatives of R = |r| of orders 2..4 (the ones entering G and its gradients)."""
    rr, nn, nnn, dn, nnnn, dnn, dd = aux
    r2 = _I3 / _lift(rr, 2) - nn / _lift(rr**3, 2)
    r3 = -dn / _lift(rr**3, 3) + 3 * nnn / _lift(rr**5, 3)
    r4 = -dd / _lift(rr**3, 4) + 3 * dnn / _lift(rr**5, 4) - 15 * nnnn / _lift(rr**7, 4)
    return r2, r3, r4


def _as_matrix(spec, *consts):
    """The linear map t -> einsum(spec, *consts, t) as a matrix acting on flattened t.

    ``spec`` names the batch tensor last, e.g. "dgb,...abg->...ad"; the matrix is
    (3^rank_in, size_out), so a stack of tensors is mapped by one matrix product.
    """
    rank = len(spec.split("->")[0].split(",")[-1]) - 3
    basis = np.eye(3**rank).reshape((3**rank,) + (3,) * rank)
    return np.einsum(spec, *consts, basis).reshape(3**rank, -1)


# the Faxén contractions of the RPY block (rows: flattened derivative tensor)
_UT = _as_matrix("dgb,...abg->...ad", -0.5 * LEVI)
_US = _as_matrix("cbg,...abg->...ac", -SYM5)
_OF = _as_matrix("dga,...abg->...db", 0.5 * LEVI)
_EF = _as_matrix("cag,...abg->...cb", SYM5)
_OT = _as_matrix("dga,eHb,...abgH->...de", -0.25 * LEVI, LEVI)
_OS = _as_matrix("dga,cbH,...abgH->...dc", -0.5 * LEVI, SYM5)
_ET = _as_matrix("cag,eHb,...abgH->...ce", -0.5 * SYM5, LEVI)
_ES = _as_matrix("cag,eHb,...abgH->...ce", -SYM5, SYM5)


def rpy_pair_block(r, a=A_RADIUS):
    """Free-space FTS grand-mobility block for two spheres, field minus source r (..., 3).

    Oseen tensor G = (2 I/R - grad grad R)/(8 pi), Faxén operators as in
    chainslit.hydro.greens (Durlofsky, Brady & Bossis 1987); lap lap G = 0 for R > 0 and
    lap G = -grad grad (1/R)/(4 pi).  Valid for |r| >= 2a (non-overlapping);
    returns (..., 11, 11): V_field = block @ P_source.  A stack of separations is
    evaluated in one pass (the grand mobility of a chain needs all its pairs at once).
    """
    r = np.asarray(r, dtype=float)
    lead = r.shape[:-1]
    _, i1, i2, i3, i4, aux = _inv_r_derivs(r)
    r2, r3, r4 = _r_derivs(aux)
    c = 1.0 / (8 * np.pi)
    g0 = c * (2 * _I3 * _lift(aux[0] ** -1, 2) - r2)
    g1 = c * (2 * np.einsum("ab,...g->...abg", _I3, i1) - r3)      # d_g G_ab
    g2 = c * (2 * np.einsum("ab,...gd->...abgd", _I3, i2) - r4)   # d_g d_d G_ab
    l0 = -i2 / (4 * np.pi)                                       # lap G
    l1 = -i3 / (4 * np.pi)                                       # d_g lap G
    l2 = -i4 / (4 * np.pi)                                       # d_g d_d lap G
    a2 = a * a
    # source derivative d' = -d on functions of r - r'
    f1 = (g1 + a2 / 6 * l1).reshape(-1, 27)
    f1s = (g1 + (a2 / 10 + a2 / 6) * l1).reshape(-1, 27)
    f2 = (g2 + a2 / 10 * l2).reshape(-1, 81)
    blk = np.zeros((f1.shape[0], 11, 11))
    blk[:, :3, :3] = (g0 + a2 / 3 * l0).reshape(-1, 3, 3)
    blk[:, :3, 3:6] = (f1 @ _UT).reshape(-1, 3, 3)
    blk[:, :3, 6:] = (f1s @ _US).reshape(-1, 3, 5)
    blk[:, 3:6, :3] = (f1 @ _OF).reshape(-1, 3, 3)
    blk[:, 3:6, 3:6] = (g2.reshape(-1, 81) @ _OT).reshape(-1, 3, 3)
    blk[:, 3:6, 6:] = (f2 @ _OS).reshape(-1, 3, 5)
    blk[:, 6:, :3] = (f1s @ _EF).reshape(-1, 5, 3)
    blk[:, 6:, 3:6] = (f2 @ _ET).reshape(-1, 5, 3)
    blk[:, 6:, 6:] = ((g2 + a2 / 5 * l2).reshape(-1, 81) @ _ES).reshape(-1, 5, 5)
    return blk.reshape((*lead, 11, 11))


def self_block(a=A_RADIUS):
    """Free-space FTS self mobility of one sphere: diag(1/(6 pi a), 1/(8 pi a^3), 3/(20 pi a^3))."""
    return np.diag([1 / (6 * np.pi * a)] * 3 + [1 / (8 * np.pi * a**3)] * 3
                   + [3 / (20 * np.pi * a**3)] * 5)
