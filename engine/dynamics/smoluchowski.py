"""Steady Smoluchowski equation of a free axisymmetric particle in shear (spherical harmonics).

The orientation distribution psi(p) of a rigid axisymmetric, fore-aft symmetric particle
in the shear v = x e_y of unbounded fluid obeys (e.g. Doi & Edwards 1986, Sec. 8.5)

    d psi/dt = D_r lap psi - div(pdot psi),   pdot = Omega_inf x p + B (E.p - (p.E.p) p),

(lap and div on the unit sphere, B the Bretherton constant, D_r = 1/Pe in units of
gammadot).  The classical Galerkin method: psi = sum a_lm Y_lm over real orthonormal
spherical harmonics of even degree l <= L (the dynamics keep the p -> -p symmetry of an
isotropic start), projected onto the same harmonics,

    d a_i/dt = -D_r l_i (l_i + 1) a_i + sum_j a_j int Y_j (pdot . grad Y_i) dp,

the integral by Gauss–Legendre (in cos theta) times uniform (in phi) quadrature, exact for
these band-limited integrands; grad Y_i by fourth-order central differences in theta and
exactly in phi.  The steady state is the null vector with int psi = 1.

Stress per particle, in the units of chainslit.dynamics.brownian_runs (S_INF):
* hydrodynamic: <S(p)> with S(p) = a1 (pp - I/3)(p.E.p) + a2 [p(E.p) + (E.p)p -
  (2/3)(p.E.p) I] + a3 E, the general stresslet of a torque-free axisymmetric particle
  in a linear flow (a1, a2, a3 those of chainslit.dynamics.orbit_replay.FreeChain);
* Brownian: kT <B(p)> with B(p) = beta (pp - I/3) (the divergence of the stresslet per
  unit torque of an axisymmetric particle, docs/brownian.md), beta from the engine;
  kT = 1/(Pe M_r0).

Small Pe (first order in Pe, the same references): psi = (1 + (B Pe / 2)(p.E.p)) / (4 pi),
so <p_x p_y> = B Pe / 30 and the zero-shear stresses (checked in the tests).
"""
import math
from dataclasses import dataclass

import numpy as np
from scipy.special import sph_harm_y

from chainslit.chain.geometry import S_INF
from chainslit.chain.orient import E_A, OMEGA_A
from chainslit.chain.rigid_mobility import divergences, mobility


@dataclass(frozen=True)
class FreeParticle:
    """A free chain as an axisymmetric particle: Bretherton B, stresslet coefficients
    a1, a2, a3 (eta gammadot d^3), Brownian stress coefficient beta (per unit kT) and the
    perpendicular rotational mobility m_r0 (1/(eta d^3))."""

    n: int
    B: float
    a: tuple
    beta: float
    m_r0: float

    def stresslet(self, p):
        """S(p) (..., 3, 3) of the torque-free particle in the shear (gammadot = 1)."""
        p = np.asarray(p, dtype=float)
        ep = p @ E_A
        pep = np.einsum("...i,...i->...", p, ep)[..., None, None]
        eye = np.eye(3)
        pp = p[..., :, None] * p[..., None, :]
        sym = p[..., :, None] * ep[..., None, :] + ep[..., :, None] * p[..., None, :]
        a1, a2, a3 = self.a
        return a1 * (pp - eye / 3) * pep + a2 * (sym - 2.0 / 3.0 * pep * eye) + a3 * E_A


def free_particle(n):
    """:class:`FreeParticle` of a free chain of n spheres (model "free"): B and a1..a3 of
    chainslit.dynamics.orbit_replay.FreeChain (its fit to the engine), beta from the engine's
    Brownian stress field at one orientation, m_r0 from its mobility."""
    from chainslit.dynamics.orbit_replay import FreeChain

    chain = FreeChain(n)
    p = np.array([0.48, 0.6, 0.64])
    _, _, _, bst = divergences(n, math.inf, 0.0, p, "free")
    q = (np.outer(p, p) - np.eye(3) / 3).ravel()
    beta = float(q @ bst.ravel() / (q @ q))
    mob, _ = mobility(n, math.inf, 0.0, np.array([0.0, 0.0, 1.0]), "free")
    return FreeParticle(n=n, B=chain.b, a=tuple(float(v) for v in chain.kernel.geom[2:5]),
                        beta=beta, m_r0=float(mob[3, 3]))


def _labels(L):
    """(l, m, kind) of the real harmonics of even degree <= L; kind 0 cos, 1 sin."""
    out = []
    for l in range(0, L + 1, 2):
        out.append((l, 0, 0))
        for m in range(1, l + 1):
            out += [(l, m, 0), (l, m, 1)]
    return out


def _real(z, m, kind):
    if m == 0:
        return z.real
    return math.sqrt(2.0) * (z.real if kind == 0 else z.imag)


def _grid(L):
    """Quadrature (theta (q,), phi (q,), weights (q,)) exact for degree <= 2L + 4."""
    nt = L + 3
    mu, w = np.polynomial.legendre.leggauss(nt)
    nphi = 2 * L + 5
    phi = 2 * math.pi * np.arange(nphi) / nphi
    th = np.arccos(mu)
    T, P = np.meshgrid(th, phi, indexing="ij")
    W = np.repeat(w[:, None], nphi, axis=1) * (2 * math.pi / nphi)
    return T.ravel(), P.ravel(), W.ravel()


def _harmonics(labels, th, ph, dth=1e-4):
    """Y (k, q), dY/dtheta (k, q) (4th-order differences), dY/dphi (k, q)."""
    k = len(labels)
    y = np.empty((k, len(th)))
    yt = np.empty_like(y)
    yp = np.empty_like(y)
    offs = (-2, -1, 1, 2)
    cw = (1.0 / 12, -8.0 / 12, 8.0 / 12, -1.0 / 12)
    for i, (l, m, kind) in enumerate(labels):
        z = sph_harm_y(l, m, th, ph)
        y[i] = _real(z, m, kind)
        der = np.zeros(len(th), dtype=complex)
        for o, c in zip(offs, cw, strict=True):
            der += c * sph_harm_y(l, m, th + o * dth, ph)
        yt[i] = _real(der / dth, m, kind)
        zp = 1j * m * z
        yp[i] = _real(zp, m, kind)
    return y, yt, yp


@dataclass
class SmoluchowskiSolution:
    """Steady state: coefficients a (k,), the quadrature and the moments.

    pp : <p p> (3, 3); hydro, brownian, total : mean stresslet per particle (3, 3) in
    S_INF; stresses : {part.quantity: value} for Sxy, S1, S2 (as chainslit.dynamics.brownian_runs).
    """

    pe: float
    L: int
    a: np.ndarray
    pp: np.ndarray
    hydro: np.ndarray
    brownian: np.ndarray
    stresses: dict
    particle: FreeParticle

    @property
    def total(self):
        return self.hydro + self.brownian


def _components(s):
    return {"Sxy": s[0, 1], "S1": s[1, 1] - s[0, 0], "S2": s[0, 0] - s[2, 2]}


def solve(particle, pe, L=32):
    """Steady orientation distribution of ``particle`` at Péclet number pe > 0 (degree L)."""
    if not (isinstance(pe, (int, float)) and math.isfinite(pe) and pe > 0):
        raise ValueError(f"pe must be a finite number > 0, got {pe!r}")
    if not isinstance(L, int) or L < 2 or L % 2:
        raise ValueError(f"L must be an even integer >= 2, got {L!r}")
    labels = _labels(L)
    th, ph, w = _grid(L)
    y, yt, yp = _harmonics(labels, th, ph)
    st, ct, sp, cp = np.sin(th), np.cos(th), np.sin(ph), np.cos(ph)
    p = np.stack([st * cp, st * sp, ct], axis=1)
    ep = p @ E_A
    pdot = np.cross(OMEGA_A, p) + particle.B * (ep - np.einsum("qi,qi->q", p, ep)[:, None] * p)
    e_th = np.stack([ct * cp, ct * sp, -st], axis=1)
    e_ph = np.stack([-sp, cp, np.zeros_like(sp)], axis=1)
    grad = (yt * np.einsum("qi,qi->q", pdot, e_th)[None, :]
            + yp * (np.einsum("qi,qi->q", pdot, e_ph) / st)[None, :])
    dr = 1.0 / pe
    ll = np.array([l for l, _, _ in labels], dtype=float)
    a_mat = (grad * w[None, :]) @ y.T - np.diag(dr * ll * (ll + 1))
    a_mat[0, :] = 0.0
    a_mat[0, 0] = 1.0
    rhs = np.zeros(len(labels))
    rhs[0] = 1.0 / math.sqrt(4 * math.pi)
    a = np.linalg.solve(a_mat, rhs)
    psi = a @ y
    pp = np.einsum("q,qi,qj->ij", psi * w, p, p)
    hydro = np.einsum("q,qij->ij", psi * w, particle.stresslet(p)) / S_INF
    kt = 1.0 / (pe * particle.m_r0)
    brown = kt * particle.beta * (pp - np.eye(3) * np.trace(pp) / 3) / S_INF
    stresses = {}
    for part, s in (("hydro", hydro), ("brownian", brown), ("total", hydro + brown)):
        stresses.update({f"{part}.{k}": float(v) for k, v in _components(s).items()})
    stresses.update({"pxpy": float(pp[0, 1]), "pxpx": float(pp[0, 0]),
                     "pypy": float(pp[1, 1]), "pzpz": float(pp[2, 2])})
    return SmoluchowskiSolution(pe=float(pe), L=L, a=a, pp=pp, hydro=hydro, brownian=brown,
                                stresses=stresses, particle=particle)
