"""Compiled Brownian dynamics of rigid chains between the walls (numba, ``cache=True``).

Euler–Maruyama for the overdamped Langevin equation of the configuration q = (r, p)
with configuration-dependent mobility M(q) (Ermak & McCammon 1978), in the Itô form

    dq = [shear * (U, Omega)(q) + kT d(q)] dt + sqrt(2 kT dt) L(q) xi,   L L^T = M,

where (U, Omega) is the force-free response to the shear (the coefficient table),
d = D.M the divergence of the mobility (the thermal drift; tabulated, chainslit.tables.mobility_tables)
and xi six independent standard normals.  The rotation part is applied exactly,
p <- exp([dtheta]_x) p (Rodrigues), so the drift needs no geometric correction: with the
rotation generators D_k of chainslit.chain.rigid_mobility, the generator of this update is
(U + kT d).D + kT M_jk D_j D_k to first order in dt, whose adjoint (the generators are
divergence free on the rotation group) has the Boltzmann distribution as its steady
state when d = D.M (docs/brownian.md).

Contact (par[7..9], chainslit.contacts): a hard core of delta moves the rejection below
(gaps must stay above delta: the excluded region grows); a repulsion adds its drift M F dt,
M F from the same Cholesky factors (chainslit.tables.kernel.factor_apply).

Walls: a step that would make any sphere touch or cross a wall is rejected and redrawn
with fresh noise (at most MAX_TRIES times, then the chain stays where it is); every
rejection is counted.  The exact process never reaches contact (the normal mobility
vanishes like the gap and the drift pushes away), so rejections only happen within a
step's reach of the wall; their bias is of the order of the step there (docs/brownian.md).

Trajectories run in batches of BATCH (numba prange over batches, each batch serially);
each trajectory has its own generator (xoshiro256+, seeded from its own seed), so the
results do not depend on the number of threads.  Per step: one lookup of the coefficient
table (U, Omega), one of the mobility table giving two 3 x 3 Cholesky factors (the
mirror-even and mirror-odd blocks of M in the body frame) and the drift, six normals.
Units: as chainslit.dynamics.brownian_runs (times in 1/gammadot, or 1/D_r0 at Pe = 0;
stresslets in S_INF).
"""
import math

import numpy as np
from numba import njit, prange

from chainslit.chain.geometry import S_INF
from chainslit.dynamics.contact_kernel import repulsion_force
from chainslit.tables.kernel import (
    FACTOR_SIZE,
    MOB_FUNCTIONS,
    MOB_OUT,
    OUT_SIZE,
    brownian_point,
    factor_apply,
    factor_noise,
    mobility_point,
    table_point,
)

BATCH = 64
"""Trajectories per batch (the unit of accumulation)."""
MAX_TRIES = 1000
"""Redraws of a rejected step before the chain is left where it is (counted as stuck)."""
NQ = 9
"""Stress quantities: S_xy, S1, S2 of the hydrodynamic part, of the Brownian part, of the sum."""
NT = 2 * NQ + 6
"""Per-time accumulators: sums (0..8) and sums of squares (9..17) of the NQ stress
quantities, then sums of p.p0, (x - x0)^2, (z - z0)^2, x, y - y0 and (y - y0)^2 (18..23; y the
flow direction)."""
NSTEADY = NQ + 5
"""Steady-window means per trajectory: the NQ stress quantities, <p_x p_y>, <p_x^2>,
<p_y^2>, <p_z^2> and the moment <(x - h/2) S_xy> of the total stress (S_INF d)."""
CONTACT_NONE, CONTACT_HARDCORE, CONTACT_REPULSION = 0, 1, 2
"""par[7]: the contact model (chainslit.contacts); par[8], par[9] its parameters (delta; or
strength and debye_length)."""
NHIST = 40
NTH, NPH = 20, 36
NPROF = 3
"""Orientation moments summed per height bin (rows 2 + NTH ..): p_x^2, p_x p_y, p_y^2."""
HIST_ROWS = 2 + NTH + NPROF
"""Histogram rows: height, p_x, NTH rows of the orientation over (cos theta, phi), then the
NPROF orientation-moment rows over the height bins."""


# --------------------------------------------------------------------------
# random numbers: xoshiro256+ (Blackman & Vigna 2018), seeded by splitmix64, and
# normals by Marsaglia's polar method; one generator per trajectory
# --------------------------------------------------------------------------
@njit(cache=True)
def _rotl(x, k):
    return (x << np.uint64(k)) | (x >> np.uint64(64 - k))


@njit(cache=True)
def _seed(state, seed):
    """Fill the 4-word state from a 64-bit seed with splitmix64 (its recommended seeding);
    state[4] is the cached second normal flag, state[5] its bits."""
    z = np.uint64(seed)
    for i in range(4):
        z = z + np.uint64(0x9E3779B97F4A7C15)
        w = z
        w = (w ^ (w >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
        w = (w ^ (w >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
        state[i] = w ^ (w >> np.uint64(31))
    state[4] = np.uint64(0)


@njit(cache=True)
def _uniform(s):
    """Next uniform double in [0, 1) (53 high bits of xoshiro256+)."""
    result = s[0] + s[3]
    t = s[1] << np.uint64(17)
    s[2] ^= s[0]
    s[3] ^= s[1]
    s[1] ^= s[2]
    s[0] ^= s[3]
    s[2] ^= t
    s[3] = _rotl(s[3], 45)
    return float(result >> np.uint64(11)) * (1.0 / 9007199254740992.0)


@njit(cache=True)
def normals(s, out, m):
    """m standard normals into out[:m] (polar method, both of each pair used)."""
    i = 0
    while i < m:
        u = 2.0 * _uniform(s) - 1.0
        v = 2.0 * _uniform(s) - 1.0
        r = u * u + v * v
        if r >= 1.0 or r == 0.0:
            continue
        fac = math.sqrt(-2.0 * math.log(r) / r)
        out[i] = u * fac
        i += 1
        if i < m:
            out[i] = v * fac
            i += 1


@njit(cache=True)
def _rotate(px, py, pz, wx, wy, wz):
    """exp([w]_x) p (Rodrigues), renormalised."""
    ang = math.sqrt(wx * wx + wy * wy + wz * wz)
    if ang < 1e-300:
        return px, py, pz
    kx, ky, kz = wx / ang, wy / ang, wz / ang
    c, s = math.cos(ang), math.sin(ang)
    dot = kx * px + ky * py + kz * pz
    cx, cy, cz = ky * pz - kz * py, kz * px - kx * pz, kx * py - ky * px
    qx = px * c + cx * s + kx * dot * (1.0 - c)
    qy = py * c + cy * s + ky * dot * (1.0 - c)
    qz = pz * c + cz * s + kz * dot * (1.0 - c)
    nrm = math.sqrt(qx * qx + qy * qy + qz * qz)
    return qx / nrm, qy / nrm, qz / nrm


@njit(cache=True)
def _clear(x, h, half, px, gap):
    """Whether every sphere of the chain at (x, p) is off both walls by more than ``gap``
    (0, or a hard core's delta; d)."""
    ext = 0.5 + half * abs(px) + gap
    return x - ext > 0.0 and h - x - ext > 0.0


@njit(cache=True)
def _stresses(x, px, py, pz, scoef, sgeom, mcoef, mgeom, kt, shear, sbuf, mbuf, row):
    """row[0:3] = hydrodynamic (S_xy, S1, S2)/S_INF (times ``shear``), row[3:6] the
    Brownian kT (B_xy, B1, B2)/S_INF.  Returns False where a table has no value."""
    st = table_point(x, px, py, pz, scoef, sgeom, sbuf)
    sm = mobility_point(x, px, py, pz, mcoef, mgeom, mbuf)
    if st >= 2 or sm >= 2:
        return False
    sxx, sxy, syy, szz = sbuf[6], sbuf[7], sbuf[10], sbuf[14]
    row[0] = shear * sxy / S_INF
    row[1] = shear * (syy - sxx) / S_INF
    row[2] = shear * (sxx - szz) / S_INF
    bxx, bxy, byy, bzz = mbuf[42], mbuf[43], mbuf[46], mbuf[50]
    row[3] = kt * bxy / S_INF
    row[4] = kt * (byy - bxx) / S_INF
    row[5] = kt * (bxx - bzz) / S_INF
    return True


@njit(cache=True)
def _trajectory(i, x0, p0, seed, scoef, vcoef, nv, sgeom, mcoef, mgeom, par, n_steps, record,
                k_steady, acc, steady, hist, counts):
    """One trajectory: accumulate into acc (n_rec, NT), steady (NSTEADY, 2) (sum, sum of
    squares of the trajectory's window means), hist and counts (rejected, stuck, bad)."""
    n, h, kt, shear, dt, drift = par[0], par[1], par[2], par[3], par[4], par[5]
    same = par[6] > 0.0
    kind = int(par[7])
    core = par[8] if kind == CONTACT_HARDCORE else 0.0
    frc = np.empty(6)
    mf = np.empty(6)
    half = 0.5 * (n - 1.0)
    amp = math.sqrt(2.0 * kt * dt)
    rs = np.zeros(6, dtype=np.uint64)
    _seed(rs, seed)
    x, px, py, pz = x0, p0[0], p0[1], p0[2]
    y = 0.0
    z = 0.0
    sbuf = np.empty(OUT_SIZE)
    mbuf = np.empty(MOB_OUT)
    fac = np.empty(FACTOR_SIZE)
    scratch = np.empty(MOB_FUNCTIONS)
    base = np.empty(6)
    noise = np.empty(6)
    xi = np.empty(6)
    dq = np.empty(6)
    row = np.empty(NQ)
    wmean = np.zeros(NSTEADY)
    nwin = 0
    for step in range(n_steps + 1):
        if step % record == 0:
            k = step // record
            if not _stresses(x, px, py, pz, scoef, sgeom, mcoef, mgeom, kt, shear, sbuf, mbuf,
                             row):
                counts[2] += 1
                return
            for c in range(3):
                row[6 + c] = row[c] + row[3 + c]
            for c in range(NQ):
                acc[k, c] += row[c]
                acc[k, NQ + c] += row[c] * row[c]
            acc[k, 2 * NQ] += px * p0[0] + py * p0[1] + pz * p0[2]
            acc[k, 2 * NQ + 1] += (x - x0) * (x - x0)
            acc[k, 2 * NQ + 2] += z * z
            acc[k, 2 * NQ + 3] += x
            acc[k, 2 * NQ + 4] += y
            acc[k, 2 * NQ + 5] += y * y
            if k >= k_steady:
                for c in range(NQ):
                    wmean[c] += row[c]
                wmean[NQ] += px * py
                wmean[NQ + 1] += px * px
                wmean[NQ + 2] += py * py
                wmean[NQ + 3] += pz * pz
                wmean[NQ + 4] += (x - 0.5 * h) * row[6]
                nwin += 1
                ih = min(int(x / h * NHIST), NHIST - 1)
                ic = min(int(0.5 * (px + 1.0) * NHIST), NHIST - 1)
                it = min(int(0.5 * (pz + 1.0) * NTH), NTH - 1)
                ip = min(int((math.atan2(py, px) + math.pi) / (2 * math.pi) * NPH), NPH - 1)
                hist[0, ih] += 1.0
                hist[1, ic] += 1.0
                hist[2 + it, ip] += 1.0
                hist[2 + NTH, ih] += px * px
                hist[3 + NTH, ih] += px * py
                hist[4 + NTH, ih] += py * py
        if step == n_steps:
            break
        brownian_point(x, px, py, pz, vcoef, nv, scoef.shape[2], sgeom, mcoef, mgeom, same,
                       scratch, sbuf, fac)
        for r in range(6):
            base[r] = (shear * sbuf[r] + drift * kt * fac[16 + r]) * dt
        if kind == CONTACT_REPULSION:          # the drift of the repulsion, M F
            repulsion_force(x, px, py, pz, n, h, par[8], par[9], frc)
            factor_apply(fac, frc, mf)
            for r in range(6):
                base[r] += mf[r] * dt
        moved = False
        for _ in range(MAX_TRIES):
            normals(rs, xi, 6)
            factor_noise(fac, xi, noise)
            for r in range(6):
                dq[r] = base[r] + amp * noise[r]
            xn = x + dq[0]
            qx, qy, qz = _rotate(px, py, pz, dq[3], dq[4], dq[5])
            if _clear(xn, h, half, qx, core):
                x, px, py, pz = xn, qx, qy, qz
                y += dq[1]
                z += dq[2]
                moved = True
                break
            counts[0] += 1
        if not moved:
            counts[1] += 1
    if nwin > 0:
        for c in range(NSTEADY):
            m = wmean[c] / nwin
            steady[c, 0] += m
            steady[c, 1] += m * m


@njit(cache=True, parallel=True, nogil=True)
def brownian_batches(x0, p0, seeds, scoef, vcoef, nv, sgeom, mcoef, mgeom, par, n_steps, record,
                     k_steady):
    """All trajectories: x0 (m,), p0 (m, 3), seeds (m,) (uint32 as int64); par = (n, h, kT,
    shear (1 or 0), dt, drift factor (1; 0 only to demonstrate what the drift does),
    1 when both tables share their grid coordinates (chainslit.tables.kernel.brownian_point),
    contact kind and its two parameters (:data:`CONTACT_NONE` ...)).

    Returns per batch: acc (nb, n_rec, NT), steady (nb, NSTEADY, 2), hist (nb, HIST_ROWS,
    max(NHIST, NPH)), counts (nb, 3) = rejected steps, stuck steps, trajectories that left
    the tables.
    """
    m = x0.shape[0]
    nb = (m + BATCH - 1) // BATCH
    n_rec = n_steps // record + 1
    acc = np.zeros((nb, n_rec, NT))
    steady = np.zeros((nb, NSTEADY, 2))
    hist = np.zeros((nb, HIST_ROWS, max(NHIST, NPH)))
    counts = np.zeros((nb, 3), dtype=np.int64)
    for b in prange(nb):
        for i in range(b * BATCH, min((b + 1) * BATCH, m)):
            _trajectory(i, x0[i], p0[i], seeds[i], scoef, vcoef, nv, sgeom, mcoef, mgeom, par,
                        n_steps, record, k_steady, acc[b], steady[b], hist[b], counts[b])
    return acc, steady, hist, counts
