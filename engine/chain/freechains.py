"""Free-space chains: Bretherton constant, equivalent aspect ratio, Jeffery period.

In unbounded shear an axisymmetric body has U' = 0 and
Omega' = B_N p x (E.p) (Bretherton, J. Fluid Mech. 14:284, 1962), so its
orientation follows a Jeffery orbit with r_e = sqrt((1 + B)/(1 - B)) and period
2 pi (r_e + 1/r_e) / gammadot (Jeffery 1922; docs/chain.md).
"""
import math

import numpy as np

from chainslit.chain.orient import E_A, OMEGA_A
from chainslit.chain.registry import chain_response


def bretherton_constant(n, model="free", h=math.inf, x=None, p=None, **options):
    """B_N from Omega' = B p x (E.p) at one orientation (least squares on 3 components).

    With walls (finite h) this is the local value at height x (default midplane).
    """
    if p is None:
        p = np.array([0.48, 0.6, 0.64])
    p = np.asarray(p, float) / np.linalg.norm(p)
    if x is None:
        x = 0.0 if math.isinf(h) else h / 2
    r = chain_response(n, h, x, p, model=model, **options)
    basis = np.cross(p, E_A @ p)
    om = r.Omega - OMEGA_A
    return float(basis @ om / (basis @ basis))


def jeffery_from_b(b):
    """(r_e, period 2 pi (r_e + 1/r_e)) from a Bretherton constant 0 <= b < 1."""
    re = math.sqrt((1 + b) / (1 - b))
    return re, 2 * math.pi * (re + 1 / re)


def freechain_rows(n_max=8, model="free", **options):
    """Rows (N, B_N, r_e, T, spread of B over 3 orientations, max |U'|)."""
    rows = []
    probes = (np.array([0.48, 0.6, 0.64]), np.array([0.9, 0.1, -0.42]),
              np.array([-0.2, 0.7, 0.3]))
    for n in range(1, n_max + 1):
        bs, upr = [], 0.0
        for p in probes:
            p = p / np.linalg.norm(p)
            bs.append(bretherton_constant(n, model, p=p, **options))
            r = chain_response(n, math.inf, 0.0, p, model=model, **options)
            upr = max(upr, float(np.abs(r.U).max()))
        b = float(np.mean(bs))
        re, t = jeffery_from_b(b)
        rows.append((n, b, re, t, float(np.ptp(bs)), upr))
    return rows


def format_rows(rows):
    """Plain-text table of :func:`freechain_rows`."""
    lines = [f"{'N':>2} {'B_N':>10} {'r_e':>9} {'T gammadot':>11} {'B spread':>9} {'max|U`|':>9}"]
    for n, b, re, t, spread, upr in rows:
        lines.append(f"{n:2d} {b:10.6f} {re:9.5f} {t:11.5f} {spread:9.1e} {upr:9.1e}")
    return "\n".join(lines)


def freechain_evidence(n_max=8):
    """Rows of :func:`freechain_rows` plus a text on their numerical convergence.

    The free model has no discretisation parameter (closed-form RPY blocks), so
    the evidence is (i) the spread of B_N over orientations (the Bretherton form
    holds to round-off), (ii) U' = 0, and (iii) slit-fts in a wide slit at the
    midplane approaching B_N as (d/H)^3, with its k-quadrature refined 3x.
    """
    rows = freechain_rows(n_max)
    lines = ["B spread over 3 orientations and max|U'| are round-off: the Bretherton form is exact "
             "for the free model, which has no discretisation parameter."]
    for n in (2, 5):
        b_free = rows[n - 1][1]
        vals = []
        for h in (40.0, 80.0):
            b = bretherton_constant(n, "slit-fts", h=h)
            b_fine = bretherton_constant(n, "slit-fts", h=h, quad_scale=3.0)
            vals.append((h, b, abs(b - b_fine)))
        slope = math.log(abs(vals[1][1] - b_free) / abs(vals[0][1] - b_free)) / math.log(2.0)
        lines.append(f"N={n}: slit-fts midplane B at H=40: {vals[0][1]:.8f}, H=80: {vals[1][1]:.8f}"
                     f" (free {b_free:.8f}); |B - B_free| ~ H^{slope:.2f}; quadrature refinement "
                     f"changes B by {max(v[2] for v in vals):.1e}")
    return rows, "\n".join(lines)
