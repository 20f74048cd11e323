"""Channel-flow rheology of a dilute suspension of chains (docs/poiseuille.md).

In pressure-driven flow between the walls, a dilute suspension (number density c per volume,
chains of N spheres) changes the flow rate Q at fixed pressure gradient G, or the pressure
gradient (and the wall shear stress) at fixed Q.  The plane-averaged momentum balance
d<sigma_xy>/dx = -G with <sigma_xy> = eta dv/dx + Sigma(x), Sigma the particles' stress, and
v = 0 at both walls give

    Delta Q = (1/eta) int_0^H (x - H/2) Sigma(x) dx,          Q_0 = G H^3 / (12 eta).

Assigning each chain's stresslet to its centre, int (x - H/2) Sigma dx = c H <(x - H/2) S_xy>
(the ensemble mean over chains), so with G = 2 eta gamma_w / H (gamma_w the wall shear rate)

    Delta Q / Q_0 = c d^3 (6 / H) <(x - H/2) S_xy> / (eta gamma_w d^3)   (lengths in d),

and, at fixed Q, the wall shear stress rises by the same relative amount -Delta Q / Q_0 (to
first order in c).  The centre assignment keeps the first moment of each chain's surface
traction about its centre; the second moment (1/2) int xi^2 f_y dS (xi the wall-normal
distance from the centre), exact in the formula because the Poiseuille profile is quadratic,
is left out: :func:`traction_moments` gives both for one configuration; for the uniform,
isotropic suspension the omitted term is about a third of the kept one at H/(Nd) = 1.5 and
3 % at H/(Nd) = 4, with the same sign (docs/poiseuille.md).
"""
import math

from chainslit.chain.geometry import S_INF


def flow_rate_change(result):
    """The flow-rate change of a channel flow from a start-up ensemble in that flow.

    Parameters
    ----------
    result : chainslit.dynamics.ensembles.Startup of a source bound to a flow with walls
        (plane Poiseuille, or any flow: in simple shear the value vanishes by symmetry), or a
        chainslit.dynamics.brownian_runs.Brownian run (its steady window: the total stress,
        hydrodynamic and Brownian; ``per_density_long`` only).

    Returns
    -------
    dict with
      ``per_density_t0``, ``per_density_long``: (mean, standard error) of Delta Q / Q_0 per unit
        number density c d^3, at t = 0 (the isotropic, uniform start) and at long times (the
        orbit time averages); negative: the chains slow the flow;
      ``per_volume_fraction_long``: the same per unit volume fraction phi = c N pi d^3 / 6;
      ``wall_stress_per_density_long``: the relative rise of the wall shear stress at fixed Q
        per unit c d^3 (= -per_density_long);
      ``kept_fraction``: the share of the ensemble in these means; orbits that do not close
        within the time limit (near the midplane of a Poiseuille flow, where the local shear
        rate vanishes, periods diverge) are not in them;
      ``per_density_long_all``: per_density_long x kept_fraction, the value for the whole
        ensemble if the orbits left out contribute nothing (their |x - H/2| and local shear
        are small): the two bracket the answer;
      ``h``, ``n``, ``scale`` (the flow's wall shear rate the stresslets were measured in).
    """
    info = result.info
    h, n = float(info["h"]), int(info["n"])
    if not math.isfinite(h):
        raise ValueError("result: a flow rate needs two walls (the ensemble has h = inf)")
    if hasattr(result, "steady"):           # a Brownian run: its flow is of unit scale
        k = 6.0 * S_INF / h
        m, se = result.steady["moment.total"]
        long = (k * m, k * se)
        phi = n * math.pi / 6.0
        return {"per_density_long": long,
                "per_volume_fraction_long": (long[0] / phi, long[1] / phi),
                "wall_stress_per_density_long": (-long[0], long[1]), "kept_fraction": 1.0,
                "per_density_long_all": long, "h": h, "n": n, "scale": 1.0,
                "pe": float(info["pe"])}
    scale = float(info.get("flow_scale", 1.0))
    if not scale > 0:
        raise ValueError(f"result: the ensemble's flow has no shear rate (scale {scale!r})")
    k = 6.0 * S_INF / (h * scale)

    def conv(pair):
        return (k * pair[0], k * pair[1])

    long = conv(result.mxy_long)
    phi = n * math.pi / 6.0
    total = result.kept + sum(result.excluded.values())
    not_closed = sum(v for k, v in result.excluded.items() if k.startswith("not closed"))
    kept_fraction = result.kept / max(result.kept + not_closed, 1)
    return {"per_density_t0": conv(result.mxy_t0), "per_density_long": long,
            "per_volume_fraction_long": (long[0] / phi, long[1] / phi),
            "wall_stress_per_density_long": (-long[0], long[1]),
            "kept_fraction": kept_fraction, "ensemble": total,
            "per_density_long_all": (long[0] * kept_fraction, long[1] * kept_fraction),
            "h": h, "n": n, "scale": scale}


def traction_moments(n, h, x, p, model="slit-fts", flow=None, **options):
    """The two moments of a chain's surface traction that set a channel's flow-rate change.

    Returns (first, second): first = (x - h/2) S_xy, the term the ensembles carry; second =
    (1/2) int xi^2 f_y dS of the traction the chain exerts (xi = wall-normal distance from
    the centre), at force–torque–stresslet level: each particle k at offset d_k (xi_k) with
    force F_k, torque T_k and stresslet S_k gives xi_k^2 F_ky + 2 xi_k (S_k,xy + T_k,z / 2)
    + (a^2/3) F_ky (the uniform part of its density; its degree-2 density is not in the FTS
    representation).  Delta Q / Q_0 is proportional to <first + second> (module docstring);
    units eta * scale * d^4.
    """
    from chainslit import flows as _flows
    from chainslit.chain.registry import flow_drive, flow_system
    from chainslit.hydro.fts import A_RADIUS, from_sym5
    from chainslit.hydro.rigid import solve_drive

    flow = _flows.check_flow(flow)
    system = flow_system(n, h, x, p, model, flow, **options)
    res, squeeze, offs = system[:3]
    ve, forces, _, _ = flow_drive(system, flow, float(x), float(h))
    moments = {}
    _, s = solve_drive(res, offs, ve, squeeze, forces=forces, generalized=moments)
    gen = moments["forces"][:, 0]
    second = 0.0
    for k, d in enumerate(offs):
        blk = gen[11 * k:11 * k + 11]
        f, t, sk = blk[:3], blk[3:6], from_sym5(blk[6:])
        xi = float(d[0])
        second += xi * xi * f[1] + 2.0 * xi * (sk[0, 1] + 0.5 * t[2]) + A_RADIUS ** 2 / 3 * f[1]
    # gen holds the forces on the fluid; the chain's traction on the fluid is the same
    return float((float(x) - 0.5 * float(h)) * s[0, 0, 1]), float(-0.5 * second)


def orientation_profile(result, merge=1):
    """The steady mean orientation moments of a Brownian run against height, with errors.

    Parameters
    ----------
    result : chainslit.dynamics.brownian_runs.Brownian.
    merge : adjacent height bins merged into one (a divisor of the 40 bins).

    Returns
    -------
    dict: ``edges`` (k + 1,) and ``x`` (k,) bin edges and centres (d), ``count`` (k,)
    samples per bin (k = 40 / merge), and for each of "pxpx", "pxpy", "pypy" a pair
    (mean (k,), standard error (k,)): the ratio of the sums
    over the kept batches (chainslit.dynamics.brownian_kernel.BATCH trajectories each,
    independent), its error from their scatter (the delta method); NaN in empty bins.
    """
    import numpy as np

    from chainslit.dynamics.brownian_runs import PROFILE

    edges = result.orientation_profile[0] * float(result.info["h"])
    bins = len(edges) - 1
    if not isinstance(merge, int) or merge < 1 or bins % merge:
        raise ValueError(f"merge must be a divisor of {bins}, got {merge!r}")
    edges = edges[::merge]
    counts = result.batch_height.reshape(len(result.batch_height), -1, merge).sum(axis=-1)
    sums = result.batch_orientation.reshape(*result.batch_orientation.shape[:2], -1,
                                            merge).sum(axis=-1)
    nb = len(counts)
    total = counts.sum(axis=0)
    out = {"edges": edges, "x": 0.5 * (edges[1:] + edges[:-1]), "count": total}
    with np.errstate(invalid="ignore", divide="ignore"):
        for j, name in enumerate(PROFILE):
            ratio = sums[:, j].sum(axis=0) / total
            resid = sums[:, j] - ratio * counts
            se = np.sqrt((resid ** 2).sum(axis=0) * nb / max(nb - 1, 1)) / total
            out[name] = (np.where(total > 0, ratio, np.nan), np.where(total > 0, se, np.nan))
    return out


def local_orientation(n, h, pe, x, flow, L=24):
    """The orientation moments of a free chain in local equilibrium with the local shear.

    In a channel wide against the chain (h >> n d), away from the walls (more than the chain
    length n d from either), the orientation of a free chain at height x relaxes, in a few
    rotational times, to the steady Smoluchowski distribution of simple shear at the local
    rate gamma(x) = dv_y/dx (chainslit.dynamics.smoluchowski), i.e. at the local Péclet number
    pe |gamma(x)| / scale: a free, fore-aft symmetric chain is not turned by the curvature
    of the profile (it is even about its centre), and its mobility does not depend on x.  A
    negative local rate mirrors the distribution (y -> -y): p_x p_y changes sign.

    Parameters
    ----------
    n, h : chain length and slit width (d); pe : Péclet number on the flow's scale
        (chainslit.flows.PlaneFlow.scale, the wall shear rate of plane Poiseuille flow);
    x : (m,) heights (d); flow : the flow (chainslit.flows); L : Galerkin degree.

    Returns {"pxpx", "pxpy", "pypy": (m,)}; at zero local rate the isotropic values.
    """
    import numpy as np

    from chainslit import flows as _flows
    from chainslit.dynamics import smoluchowski as sm

    flow = _flows.check_flow(flow)
    particle = sm.free_particle(int(n))
    x = np.atleast_1d(np.asarray(x, dtype=float))
    grad = flow.gradient(x, h)
    if np.any(grad[:, 2, 0] != 0.0):
        raise ValueError(f"flow: {flow!r} must be along e_y (the shear plane of the "
                         "Smoluchowski solution)")
    rate = grad[:, 1, 0] / flow.scale(h)
    out = {k: np.empty(len(x)) for k in ("pxpx", "pxpy", "pypy")}
    for i, g in enumerate(rate):
        if g == 0.0:
            out["pxpx"][i], out["pxpy"][i], out["pypy"][i] = 1 / 3, 0.0, 1 / 3
            continue
        s = sm.solve(particle, pe * abs(g), L=L).stresses
        out["pxpx"][i], out["pxpy"][i], out["pypy"][i] = (
            s["pxpx"], math.copysign(s["pxpy"], g), s["pypy"])
    return out
