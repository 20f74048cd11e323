"""Sphere–wall near-field resistance (lubrication) functions, FTS convention of :mod:`chainslit.hydro.fts`.

Geometry: one rigid sphere of radius ``a``, centre at height ``h = a (1 + eps)`` above a single no-slip
plane wall at x = 0; ``n = e_x`` points from the wall into the fluid, ``eps = gap / a``.  Wall and fluid
at infinity are at rest; viscosity 1.

Scalar functions (all dimensionless) are those of Jeffrey & Onishi (J. Fluid Mech. 139:261, 1984, "JO")
and Jeffrey (Phys. Fluids A 4:16, 1992) for the pair "sphere 1 = our sphere, sphere 2 = the wall", with
the signs and normalisation of Kim & Karrila / Townsend (arXiv:1802.08226).  JO's line-of-centres vector
points from sphere 1 to sphere 2, i.e. d_JO = -n, so the d-odd forms (B, G) carry a minus sign when
written with n = e_x, the unit vector from the wall to the sphere.  With V = (U, Omega, -E) and
P = (F, T, S) the loads exerted ON THE FLUID, P = R V with::

    F = A U + B^T Omega + G^T:(-E),   T = B U + C Omega + H^T:(-E),   S = G U + H Omega + M:(-E)
    A_ij   =  6 pi a   [X^A n_i n_j + Y^A (delta_ij - n_i n_j)]
    B_ij   = -4 pi a^2  Y^B eps_ijk n_k                       (T_i = B_ij U_j, F_j = B_ij Omega_i)
    C_ij   =  8 pi a^3 [X^C n_i n_j + Y^C (delta_ij - n_i n_j)]
    G_ijk  = -4 pi a^2 [X^G (n_i n_j - delta_ij/3) n_k + Y^G (n_i delta_jk + n_j delta_ik - 2 n_i n_j n_k)]
    H_ijk  =  8 pi a^3  Y^H (n_i eps_jkl n_l + n_j eps_ikl n_l)   (S_ij = H_ijk Omega_k)
    M_ijkl = (20/3) pi a^3 [X^M d0 + Y^M d1 + Z^M d2]_ijkl      (JO 1984 eq. 1.9 with d -> n)

(S_ij = G_ijk U_k, F_k = -G_ijk E_ij, T_k = -H_ijk E_ij).  By rotation about n and the mirrors
y -> -y, z -> -z these eleven scalars are the only independent entries: m = 0 {U_x, S0} and Omega_x,
m = 1 {U_y, Omega_z, S_xy} and {U_z, Omega_y, S_xz}, m = 2 {S_yy - S_zz, S_yz}.

Free sphere: X^A = Y^A = X^C = Y^C = X^M = Y^M = Z^M = 1, Y^B = X^G = Y^G = Y^H = 0.  In the notation of
Goldman, Cox & Brenner (Chem. Eng. Sci. 22:637, 1967, "GCB I"; loads ON the sphere, F = 6 pi a U F*_t,
T = 8 pi a^2 U T*_t, F = 6 pi a^2 Omega F*_r, T = 8 pi a^3 Omega T*_r):
Y^A = -F*_t, Y^B = -2 T*_t = -(3/2) F*_r, Y^C = -T*_r.

Where each function comes from:

* X^A  exact Brenner (1961) series; X^C exact Jeffery (1915) series; Y^A, Y^B exact O'Neill (1964) and
  Y^C exact Dean & O'Neill (1963) tridiagonal systems (eps >= 1e-4), joined to Chaoui & Feuillebois (2003).
* X^G, Y^G, Y^H, X^M, Y^M, Z^M: exact solution of the strain problems by least-squares collocation in
  bispherical coordinates (:func:`~chainslit.hydro.bispherical.sphere_loads`, eps >= 0.02), joined to
  near-contact forms whose
  1/eps, ln(1/eps) and eps ln(1/eps) coefficients are the lambda -> infinity limits of Jeffrey (1992) /
  Townsend (2018) (gap rescaled, xi = 2 eps / (1 + lambda)) and whose remaining coefficients were
  fitted to that exact solution on eps in [0.002, 0.03] (no published constants were found).
"""

import math

import numpy as np
import scipy.linalg as sla

from chainslit import flows

from .bispherical import alpha as _alpha
from .bispherical import strain_scalars
from .fts import SYM5

__all__ = [
    "MISSING",
    "dean_oneill_rotation",
    "near_contact",
    "near_field_resistance",
    "near_field_singular",
    "oneill_translation",
    "resistance_scalars",
    "shear_fixed_sphere",
    "strain_functions",
    "xa_brenner",
    "xc_jeffery",
    "ya_oneill",
    "yb_oneill",
    "yc_dean_oneill",
]

#: Entries of :func:`near_field_resistance` without a near-field function (all 11 scalars are covered).
MISSING = ()

EPS_XA, EPS_Y, EPS_STRAIN = 1e-6, 1e-4, 0.02   # below these the near-contact forms are used

# Near-contact forms  f = c1/eps + c2 L + C + c3 eps L + D eps + E eps^2 L + F eps^2,  L = ln(1/eps):
# (c1, c2, c3, C, D, E, F).  c1, c2, c3: lambda -> inf limits of JO 1984 / Jeffrey 1992 (Townsend 2018
# eqs. 10-46, xi = 2 eps/(1+lambda)).  C, D: X^A from the exact series (Cox & Brenner 1967: C = 0.9713);
# Y^A, Y^B, Y^C from Chaoui & Feuillebois (2003) Tables 11, 13 (GCB I: 0.9588, 0.379, 0.3817); X^C = zeta(3);
# the strain functions: least-squares fit to bispherical.sphere_loads(fac=16) at eps = 0.002, 0.003,
# 0.005, 0.007,
# 0.01, 0.014, 0.02, 0.03 (max misfit 1e-7; no published constants were found).
_NEAR = {
    "XA": (1.0, 0.2, 1 / 21, 0.97127993, 0.0, 0.0, 0.0),
    "YA": (0.0, 8 / 15, 64 / 375, 0.954293724783876, 0.4294501325645, 0.0, 0.0),
    "YB": (0.0, -0.2, -43 / 125, 0.385905491332380, -0.201158311400220, 0.0, 0.0),
    "XC": (0.0, 0.0, -0.5, 1.2020569031595942, 0.0, 0.0, 0.0),
    "YC": (0.0, 0.4, 66 / 125, 0.370892565890165, 0.340079923061464, 0.0, 0.0),
    "XG": (1.5, -1.2, -13 / 14, 0.46046947, -0.81386631, -0.19139271, -0.45439972),
    "YG": (0.0, 0.7, 221 / 250, -0.92653401, 0.54968968, 0.20263801, 0.51821297),
    "YH": (0.0, -0.1, 1 / 125, 0.09359417, -0.21996404, 0.09811092, 0.06432442),
    "XM": (0.6, -1.08, -83 / 35, 2.53167409, 0.29445065, -1.40486839, -1.75562631),
    "YM": (0.0, 0.96, 1182 / 625, -0.61676794, -0.02257378, 1.13908881, 1.36089942),
    "ZM": (0.0, 0.0, -0.6, 1.29713457, 0.45188846, -0.46482261, -0.56188666),
}


def _check_eps(eps):
    eps = np.asarray(eps, dtype=float)
    if not np.all(np.isfinite(eps)) or np.any(eps <= 0):
        raise ValueError("eps (gap/radius) must be finite and > 0")
    return eps


def _vectorize(scalar_fn, eps, nout=1):
    eps = _check_eps(eps)
    return np.vectorize(scalar_fn, otypes=[float] * nout)(eps)


def _csch(x):
    return 2.0 * np.exp(-x) / -np.expm1(-2.0 * x)


# ----------------------------------------------------------------------------------------- X^A
def _brenner_scalar(eps):
    al = _alpha(eps)
    sa = np.sqrt(eps * (2.0 + eps))
    n = np.arange(1.0, np.ceil(40.0 / al) + 11.0)
    m = 2.0 * n + 1.0
    y = m * al
    # 4 sinh^2((n+1/2)al) - m^2 sinh^2 al = 2 (cosh y - 1 - y^2/2) - m^2 (sinh^2 al - al^2), no cancellation
    ys = np.minimum(y, 0.5) ** 2
    c2 = np.where(y < 0.5, ys**2 / 24 * (1 + ys / 30 * (1 + ys / 56 * (1 + ys / 90 * (1 + ys / 132)))),
                  np.cosh(np.minimum(y, 700.0)) - 1.0 - y**2 / 2)
    a2 = al**2
    sm = al**3 / 6 * (1 + a2 / 20 * (1 + a2 / 42 * (1 + a2 / 72))) if al < 0.5 else sa - al
    den = 2.0 * c2 - m**2 * sm * (sa + al)
    num = -2.0 * np.expm1(-y) + m * 2.0 * sa * (1.0 + eps) + m**2 * sa**2
    term = np.where(y < 700.0, n * (n + 1) / ((2 * n - 1) * (2 * n + 3)) * num / den, 0.0)
    return 4.0 / 3.0 * sa * np.sum(term[::-1])


def xa_brenner(eps):
    """Normal-translation resistance X^A = F / (6 pi a U), exact.

    Brenner (Chem. Eng. Sci. 16:242, 1961) eq. 2.19, cosh(alpha) = h/a::

        X^A = (4/3) sinh(alpha) sum_n n(n+1)/((2n-1)(2n+3))
              * [(2 sinh(2n+1)alpha + (2n+1) sinh 2alpha)
                 / (4 sinh^2(n+1/2)alpha - (2n+1)^2 sinh^2 alpha) - 1]

    summed as [2 (1 - e^-y) + m sinh 2alpha + m^2 sinh^2 alpha] / [2 (cosh y - 1 - y^2/2)
    - m^2 (sinh^2 alpha - alpha^2)] (m = 2n+1, y = m alpha), which has no cancellation.

    Parameters
    ----------
    eps : array_like
        Gap / radius, > 0.

    Returns
    -------
    ndarray
        X^A (force on the fluid / (6 pi a U), U along n): series for eps >= 1e-6 (relative
        accuracy ~1e-15), :func:`near_contact` below (relative error < 2e-13).
    """
    eps = _check_eps(eps)
    series = _vectorize(_brenner_scalar, np.maximum(eps, EPS_XA))
    return np.where(eps >= EPS_XA, series, near_contact("XA", np.minimum(eps, EPS_XA)))


# ----------------------------------------------------------------------------------------- X^C
def _jeffery_scalar(eps, n0=200):
    al = _alpha(eps)
    sa = np.sqrt(eps * (2.0 + eps))
    head = np.sum((sa * _csch(np.arange(1, n0) * al)) ** 3)
    u = n0 * al
    g = (sa * _csch(u)) ** 3
    tail = sa**3 / al * 0.5 * (_csch(u) / np.tanh(u) + np.log(np.tanh(u / 2)))   # int_{n0}^inf
    return head + tail + 0.5 * g + 3.0 * al * g / np.tanh(u) / 12.0            # Euler-Maclaurin


def xc_jeffery(eps):
    """Rotation about the wall normal, X^C = T / (8 pi a^3 Omega), exact.

    Jeffery (Proc. London Math. Soc. 14:327, 1915): X^C = sum_{n>=1} (sinh alpha / sinh n alpha)^3,
    cosh(alpha) = h/a.  Terms n < 200 are summed, the rest by Euler–Maclaurin with the closed-form
    integral of csch^3.  Limits: 1 + (a/h)^3/8 + ... far away, zeta(3) at contact.

    Parameters
    ----------
    eps : array_like
        Gap / radius, > 0.

    Returns
    -------
    ndarray
        X^C; relative error < 1e-13 for all eps > 0 (no near-contact switch is needed).
    """
    return _vectorize(_jeffery_scalar, eps)


# ------------------------------------------------------------------------------ Y^A, Y^B, Y^C
def _oneill_scalar(eps, rotation):
    """(force, torque) magnitudes in GCB I normalisation from the O'Neill / Dean-O'Neill systems.

    With k_n = (n+1/2) coth((n+1/2) alpha) - coth(alpha) the continuity and boundary conditions reduce to
    a tridiagonal system for A_n (n >= 1); B_n..E_n follow from A_{n-1}, A_n, A_{n+1}, and the force and
    torque are sums over n (O'Neill 1964; Dean & O'Neill 1963; as written out in GCB I).  The recurrence
    coefficients were taken from a public transcription (haloless/StupidCFD, WallParallel{Trans,Rot}.m)
    and verified here against Chaoui & Feuillebois (2003) and the independent
    :func:`~chainslit.hydro.bispherical.sphere_loads`.
    """
    al = _alpha(eps)
    cth = 1.0 / np.tanh(al)
    nn = int(np.ceil(25.0 / al)) + 20
    k = (np.arange(nn + 2) + 0.5) / np.tanh((np.arange(nn + 2) + 0.5) * al) - cth
    i = np.arange(1, nn + 1)
    ca = (2 * i - 1) * k[i - 1] - (2 * i - 3) * k[i]
    cb = (2 * i + 5) * k[i] - (2 * i + 3) * k[i + 1]
    ab = np.zeros((3, nn))
    ab[0, 1:] = (cb * (i + 2) / (2 * i + 3))[:-1]
    ab[1] = -ca * i / (2 * i + 1) - cb * (i + 1) / (2 * i + 1)
    ab[2, :-1] = (ca * (i - 1) / (2 * i - 1))[1:]
    ct = [1.0 / np.tanh((i + s) * al) for s in (0.5, -0.5, 1.5)]
    cs = [_csch((i + s) * al) for s in (0.5, -0.5, 1.5)]
    if rotation:
        rhs = ((2 * i + 1) ** 2 * (np.exp(al) / (2 * i - 1) + np.exp(-al) / (2 * i + 3)) * cs[0]
               - (2 * i - 1) * cs[1] - (2 * i + 3) * cs[2])
        rhs *= -np.sqrt(2.0) * np.exp(-(i + 0.5) * al) / ((2 * i + 1) * np.sinh(al))
    else:
        rhs = np.sqrt(2.0) * (2 * ct[0] - ct[1] - ct[2])
    a_ = np.zeros(nn + 2)
    a_[1:nn + 1] = sla.solve_banded((1, 1), ab, rhs)
    n = np.arange(nn + 1)
    am, a0, ap, kn = np.where(n >= 1, a_[np.maximum(n - 1, 0)], 0.0), a_[n], a_[n + 1], k[n]
    e2 = 2.0 * np.exp(-(2 * n + 1) * al) / -np.expm1(-(2 * n + 1) * al)    # e^{-(n+1/2)al}/sinh
    lam = -(np.exp(-(n - 0.5) * al) / (2 * n - 1) - np.exp(-(n + 1.5) * al) / (2 * n + 3)) / np.sqrt(2)
    if rotation:
        e = np.sqrt(2.0) * (2 * n + 1) * e2 - lam / np.sinh(al) * _csch((n + 0.5) * al)
    else:
        e = 2.0 * np.sqrt(2.0) * e2
    e = e + kn * (n - 1) * n / (2 * n - 1) * am - kn * (n + 1) * (n + 2) / (2 * n + 3) * ap
    c = -2.0 * kn * ((n - 1) / (2 * n - 1) * am - a0 + (n + 2) / (2 * n + 3) * ap)
    if rotation:
        c = c + 4.0 * lam / np.sinh(al) * _csch((n + 0.5) * al)
    c[0] = 0.0
    b = np.where(n >= 1, (n - 1) * am - (2 * n + 1) * a0 + (n + 2) * ap, 0.0)
    d = -0.5 * (n - 1) * n * am + 0.5 * (n + 1) * (n + 2) * ap
    ea = np.exp(-(2 * n + 1) * al)
    g = np.sum((2 + ea) * (n * (n + 1) * (2 * a0 + c * cth) - (2 * n + 1 - cth) * e)
               + (2 - ea) * (n * (n + 1) * b * cth - (2 * n + 1 - cth) * d))
    if rotation:
        return -np.sqrt(2) / 6 * np.sinh(al) ** 2 * np.sum(e + n * (n + 1) * c), \
            (1.0 - g * np.sinh(al) ** 3 / (4 * np.sqrt(2))) / 3.0
    return (np.sqrt(2) / 6 * np.sinh(al) * np.sum(e + n * (n + 1) * c),
            g * np.sinh(al) ** 2 / (12 * np.sqrt(2)))


def oneill_translation(eps):
    """Translation parallel to the wall, exact (O'Neill, Mathematika 11:67, 1964).

    Bispherical-coordinate solution reduced to one tridiagonal system for the coefficients A_n
    (GCB I section 2), truncated at 25/alpha + 20 terms.  Loads on the sphere: F = 6 pi a U F*_t
    (F*_t < 0) and T = 8 pi a^2 U T*_t along n x U (T*_t > 0, the rolling sense).

    Parameters
    ----------
    eps : array_like
        Gap / radius, > 0 (checked down to 1e-6; the truncation grows as 18 / sqrt(eps)).

    Returns
    -------
    (ndarray, ndarray)
        (-F*_t, T*_t); agree with Chaoui & Feuillebois (2003) to 1e-10.
    """
    return _vectorize(lambda e: _oneill_scalar(e, False), eps, nout=2)


def dean_oneill_rotation(eps):
    """Rotation about an axis parallel to the wall, exact (Dean & O'Neill, Mathematika 10:13, 1963).

    Same tridiagonal operator as :func:`oneill_translation` with the rotation data.  Loads on the
    sphere: F = 6 pi a^2 Omega F*_r along Omega x n (F*_r > 0), T = 8 pi a^3 Omega T*_r (T*_r < 0).

    Parameters
    ----------
    eps : array_like
        Gap / radius, > 0 (checked down to 1e-6).

    Returns
    -------
    (ndarray, ndarray)
        (F*_r, -T*_r); reciprocity requires F*_r = (4/3) T*_t (checked to 1e-10).
    """
    return _vectorize(lambda e: _oneill_scalar(e, True), eps, nout=2)


def _joined(exact, name, eps, eps0):
    eps = _check_eps(eps)
    return np.where(eps >= eps0, exact(np.maximum(eps, eps0)), near_contact(name, np.minimum(eps, eps0)))


def ya_oneill(eps):
    """Tangential translation, Y^A = F / (6 pi a U) (on the fluid) = -F*_t.

    Exact (:func:`oneill_translation`) for eps >= 1e-4, :func:`near_contact` (Chaoui & Feuillebois
    2003) below; they agree to 1e-10 at the switch.

    Parameters
    ----------
    eps : array_like
        Gap / radius, > 0.

    Returns
    -------
    ndarray
        Y^A (-> 1 + (9/16)(a/h) far away).
    """
    return _joined(lambda e: oneill_translation(e)[0], "YA", eps, EPS_Y)


def yb_oneill(eps):
    """Translation-rotation coupling Y^B = -2 T*_t = -(3/2) F*_r (normalised by 4 pi a^2).

    Exact (:func:`oneill_translation`) for eps >= 1e-4, :func:`near_contact` (Chaoui & Feuillebois
    2003) below; they agree to 1e-10 at the switch.

    Parameters
    ----------
    eps : array_like
        Gap / radius, > 0.

    Returns
    -------
    ndarray
        Y^B (< 0; -> -(3/16)(a/h)^4 far away).
    """
    return _joined(lambda e: -2.0 * oneill_translation(e)[1], "YB", eps, EPS_Y)


def yc_dean_oneill(eps):
    """Rotation about a tangential axis, Y^C = T / (8 pi a^3 Omega) (on the fluid) = -T*_r.

    Exact (:func:`dean_oneill_rotation`) for eps >= 1e-4, :func:`near_contact` (Chaoui & Feuillebois
    2003) below; they agree to 1e-10 at the switch.

    Parameters
    ----------
    eps : array_like
        Gap / radius, > 0.

    Returns
    -------
    ndarray
        Y^C (-> 1 + (5/16)(a/h)^3 far away).
    """
    return _joined(lambda e: dean_oneill_rotation(e)[1], "YC", eps, EPS_Y)


def near_contact(name, eps):
    """Near-contact expansion of one scalar function.

    f = c1/eps + c2 L + C + c3 eps L + D eps + E eps^2 L + F eps^2 with L = ln(1/eps) and the coefficients
    of ``_NEAR`` (provenance in the comment there): the singular c1, c2 and the c3 term are the wall limits
    of Jeffrey & Onishi (1984) / Jeffrey (1992); e.g. X^A = 1/eps + L/5 + 0.9713 (Cox & Brenner 1967),
    Y^A = (8/15) L + 0.9543 (GCB I: 0.9588), X^C = zeta(3) - eps L / 2.

    Parameters
    ----------
    name : str
        One of "XA", "YA", "YB", "XC", "YC", "XG", "YG", "YH", "XM", "YM", "ZM".
    eps : array_like
        Gap / radius, > 0.

    Returns
    -------
    ndarray
        The expansion; error vs the exact functions < 1e-7 for eps <= 0.03 (strain functions), < 0.3 eps
        (X^A), < eps (X^C), O(eps^2 ln eps) (Y^A, Y^B, Y^C).
    """
    eps = _check_eps(eps)
    c1, c2, c3, c0, d1, e2, f2 = _NEAR[name]
    lg = np.log(1.0 / eps)
    return c1 / eps + c2 * lg + c0 + c3 * eps * lg + d1 * eps + e2 * eps**2 * lg + f2 * eps**2


def strain_functions(eps):
    """Strain-coupling functions X^G, Y^G, Y^H, X^M, Y^M, Z^M (JO normalisation and signs, d = -n).

    X^G, Y^G, Y^H follow from the force and torque on a sphere held in a pure strain (by the symmetry of R
    they are also the stresslet due to translation / rotation), X^M, Y^M, Z^M from its stresslet.  Exact
    (:func:`~chainslit.hydro.bispherical.sphere_loads`) for eps >= 0.02, :func:`near_contact` below
    (they agree to 3e-8 at 0.02).

    Parameters
    ----------
    eps : array_like
        Gap / radius, > 0.

    Returns
    -------
    dict of ndarray
        Keys "XG", "YG", "YH" (normalised by 4 pi a^2, 4 pi a^2, 8 pi a^3) and "XM", "YM", "ZM"
        ((20/3) pi a^3); -> 0, 0, 0, 1, 1, 1 far from the wall.
    """
    eps = _check_eps(eps)
    names = ("XG", "YG", "YH", "XM", "YM", "ZM")
    exact = np.array([strain_scalars(float(e)) if e >= EPS_STRAIN else (np.nan,) * 6 for e in eps.ravel()])
    exact = exact.reshape((*eps.shape, 6))
    small = np.minimum(eps, EPS_STRAIN)
    return {k: np.where(eps >= EPS_STRAIN, exact[..., j], near_contact(k, small))
            for j, k in enumerate(names)}


def resistance_scalars(eps):
    """All eleven scalar functions at gap ``eps``.

    Parameters
    ----------
    eps : array_like
        Gap / radius, > 0.

    Returns
    -------
    dict of ndarray
        "XA", "YA", "YB", "XC", "YC" (:func:`xa_brenner`, :func:`ya_oneill`, :func:`yb_oneill`,
        :func:`xc_jeffery`, :func:`yc_dean_oneill`) and the entries of :func:`strain_functions`.
    """
    out = {"XA": xa_brenner(eps), "YA": ya_oneill(eps), "YB": yb_oneill(eps), "XC": xc_jeffery(eps),
           "YC": yc_dean_oneill(eps)}
    out.update(strain_functions(eps))
    return out


# --------------------------------------------------------------------------------- assembly
def _structure(a):
    """Constant 11x11 matrices K_s with R = sum_s f_s K_s (lab frame, d = -e_x), one per scalar."""
    d, i3 = np.array([-1.0, 0.0, 0.0]), np.eye(3)
    lc = np.zeros((3, 3, 3))
    for i, j, k in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
        lc[i, j, k], lc[i, k, j] = 1.0, -1.0
    dd, ed = np.outer(d, d), lc @ d                                   # d_i d_j, eps_ijk d_k
    dev = dd - i3 / 3.0
    g_x = np.einsum("ij,k->ijk", dev, d)
    g_y = np.einsum("i,jk->ijk", d, i3) + np.einsum("j,ik->ijk", d, i3) - 2 * np.einsum("i,j,k->ijk", d, d, d)
    h_y = np.einsum("i,jk->ijk", d, ed) + np.einsum("j,ik->ijk", d, ed)
    dddd = np.einsum("i,j,k,l->ijkl", d, d, d, d)
    d0 = 1.5 * np.einsum("ij,kl->ijkl", dev, dev)
    d1 = 0.5 * (np.einsum("i,jl,k->ijkl", d, i3, d) + np.einsum("j,il,k->ijkl", d, i3, d)
                + np.einsum("i,jk,l->ijkl", d, i3, d) + np.einsum("j,ik,l->ijkl", d, i3, d) - 4 * dddd)
    d2 = 0.5 * (np.einsum("ik,jl->ijkl", i3, i3) + np.einsum("jk,il->ijkl", i3, i3) + dddd
                - np.einsum("ij,kl->ijkl", i3, i3) + np.einsum("ij,kl->ijkl", dd, i3)
                + np.einsum("ij,kl->ijkl", i3, dd)
                - np.einsum("ik,jl->ijkl", dd, i3) - np.einsum("jk,il->ijkl", dd, i3)
                - np.einsum("il,jk->ijkl", dd, i3) - np.einsum("jl,ik->ijkl", dd, i3))
    v3 = [np.einsum("aij,ijk->ak", SYM5, g) for g in (g_x, g_y, h_y)]              # SYM5_a : g
    m5 = [np.einsum("aij,ijkl,bkl->ab", SYM5, dm, SYM5) for dm in (d0, d1, d2)]    # SYM5_a : d : SYM5_b
    pi, f, t, s = np.pi, slice(0, 3), slice(3, 6), slice(6, 11)

    def blk(rows, cols, mat):
        k = np.zeros((11, 11))
        k[rows, cols] = mat
        k[cols, rows] = mat.T
        return k

    return {"XA": blk(f, f, 6 * pi * a * dd), "YA": blk(f, f, 6 * pi * a * (i3 - dd)),
            "YB": blk(t, f, 4 * pi * a**2 * ed), "XC": blk(t, t, 8 * pi * a**3 * dd),
            "YC": blk(t, t, 8 * pi * a**3 * (i3 - dd)), "XG": blk(s, f, 4 * pi * a**2 * v3[0]),
            "YG": blk(s, f, 4 * pi * a**2 * v3[1]), "YH": blk(s, t, 8 * pi * a**3 * v3[2]),
            "XM": blk(s, s, 20 / 3 * pi * a**3 * m5[0]), "YM": blk(s, s, 20 / 3 * pi * a**3 * m5[1]),
            "ZM": blk(s, s, 20 / 3 * pi * a**3 * m5[2])}


def _assemble(scalars, a):
    if not a > 0:
        raise ValueError("a (sphere radius) must be > 0")
    struct = _structure(a)
    return sum(np.asarray(scalars[k])[..., None, None] * struct[k] for k in struct)


def near_field_resistance(eps, a=0.5):
    """Sphere–wall grand resistance R^sw in the :mod:`chainslit.hydro.fts` convention.

    P = R V with V = (U, Omega, -E5) of the sphere relative to fluid and wall at rest and P = (F, T, S5)
    exerted on the fluid; lab components, x = wall normal, SYM5 basis.  R = sum_s f_s(eps) K_s with the
    tensor forms of the module docstring and the scalars of :func:`resistance_scalars`.  :data:`MISSING`
    is empty: every entry has a near-field function.

    Parameters
    ----------
    eps : array_like
        Gap / radius, > 0.
    a : float, optional
        Sphere radius (default 0.5, the project unit d = 1).

    Returns
    -------
    ndarray, shape eps.shape + (11, 11)
        Symmetric positive definite (checked for eps in [1e-10, 1e3]); -> diag(6 pi a I3, 8 pi a^3 I3,
        (20/3) pi a^3 I5) as eps -> infinity.  Cost: ~0.05-0.5 s per new eps in [0.02, 0.1] (cached).
    """
    return _assemble(resistance_scalars(eps), a)


def near_field_singular(eps, a=0.5):
    """The divergent part of :func:`near_field_resistance`: only its 1/eps and ln(1/eps) terms.

    Coefficients (JO signs, L = ln(1/eps)): X^A 1/eps + L/5, Y^A (8/15) L, Y^B -L/5, Y^C (2/5) L,
    X^G (3/2)/eps - (6/5) L, Y^G (7/10) L, Y^H -L/10, X^M (3/5)/eps - (27/25) L, Y^M (24/25) L; X^C and
    Z^M are bounded.  The 1/eps parts form the rank-one squeeze matrix of the contact point.

    Parameters
    ----------
    eps : array_like
        Gap / radius, > 0.
    a : float, optional
        Sphere radius.

    Returns
    -------
    ndarray, shape eps.shape + (11, 11)
        Same tensor forms as :func:`near_field_resistance`, without free-space values or bounded terms.
    """
    eps = _check_eps(eps)
    lg = np.log(1.0 / eps)
    return _assemble({k: v[0] / eps + v[1] * lg for k, v in _NEAR.items()}, a)


def shear_fixed_sphere(eps):
    """Force and torque on a sphere held fixed in the wall shear flow u = gammadot x e_y.

    Goldman, Cox & Brenner (Chem. Eng. Sci. 22:653, 1967, "GCB II") normalisation: F = 6 pi a gammadot h
    f_s e_y and T = 4 pi a^3 gammadot t_s e_z on the sphere.  Computed as -R V with
    V = (-h e_y, -e_z / 2, -E), E = (e_x e_y + e_y e_x) / 2, from :func:`near_field_resistance`.

    Parameters
    ----------
    eps : array_like
        Gap / radius, > 0.

    Returns
    -------
    (ndarray, ndarray)
        (f_s, t_s): -> (1, 1) far from the wall, (1.70062, 0.94399) at contact (GCB II: 1.7005, 0.9440).
    """
    eps = _check_eps(eps)
    shear = flows.UNIT_SHEAR
    e5 = np.einsum("aij,ij->a", SYM5, shear.strain(0.0, math.inf))
    v = np.zeros((*eps.shape, 11))
    # the sphere (radius 1, centre at height 1 + eps) at rest relative to the ambient shear
    v[..., 1] = -shear.velocity(1.0 + eps, math.inf)[..., 1]
    v[..., 5] = -shear.vorticity(0.0, math.inf)[2]
    v[..., 6:] = -e5
    p = np.einsum("...ij,...j->...i", near_field_resistance(eps, a=1.0), v)
    return -p[..., 1] / (6 * np.pi * (1.0 + eps)), -p[..., 5] / (4 * np.pi)
