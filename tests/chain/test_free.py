"""Free-space chains: Bretherton's form, U' = 0, the exact doublet, wide-slit limit."""
import math

import numpy as np
import pytest

import chainslit
from chainslit.chain.freechains import bretherton_constant
from chainslit.chain.orient import E_A as E_SHEAR
from chainslit.chain.orient import OMEGA_A as OMEGA_SHEAR
from chainslit.chain.registry import (
    get_model,
    resolve_options,
    sphere_resistance,
    with_pair_corrections,
)
from chainslit.hydro.rigid import rigid_projection

A = 0.5


def chain_resistance(n, p, h=math.inf, model="free", x=0.0, **options):
    """6x6 rigid-chain resistance (F, T on the fluid per U, Omega) about the chain centre."""
    mdl = get_model(model)
    opts = resolve_options(mdl, options)
    p = np.asarray(p, float) / np.linalg.norm(p)
    offs = chainslit.chain.geometry.sphere_offsets(n)[:, None] * p[None, :]
    res, sq = sphere_resistance(mdl, offs + np.array([x, 0, 0]), h, opts)
    res, sq, offs = with_pair_corrections(res, sq, offs, p, opts)
    pi = rigid_projection(offs)
    return pi.T @ res @ pi


@pytest.mark.parametrize("n", [2, 3, 5, 8])
def test_bretherton_form_and_no_drift(n):
    """Omega' = B_N p x (E.p) and U' = 0 for every orientation (Bretherton 1962)."""
    b = bretherton_constant(n)
    rng = np.random.default_rng(n)
    for _ in range(4):
        p = rng.normal(size=3)
        p /= np.linalg.norm(p)
        r = chainslit.chain_response(n, math.inf, 0.3, p, model="free")
        assert np.abs(r.U - [0, 0.3, 0]).max() < 1e-12
        om = r.Omega - OMEGA_SHEAR
        assert np.abs(om - b * np.cross(p, E_SHEAR @ p)).max() < 1e-12


def test_doublet_axial_drag_stimson_jeffery():
    """Axial drag of two touching spheres: 0.6451 x 6 pi a per sphere (Stimson & Jeffery 1926).

    The exact pair correction makes the doublet exact; without it the FTS
    truncation is low, and the translation-only (FT) RPY level is lower still,
    1/(1 + 3/4 - 1/8) = 0.6154 per sphere."""
    r = chain_resistance(2, [0.0, 0.0, 1.0])
    assert r[2, 2] / (2 * 6 * np.pi * A) == pytest.approx(0.6451, rel=5e-3)
    r_fts = chain_resistance(2, [0.0, 0.0, 1.0], pair_correction=False)
    assert 1 / (1 + 3 / 4 - 1 / 8) < r_fts[2, 2] / (2 * 6 * np.pi * A) < 0.6451


def test_chain_resistance_positive_definite():
    for n in (2, 4, 8):
        for model, h, x in (("free", math.inf, 0.0), ("slit-fts", 6.0, 3.0),
                            ("superposition", 9.0, 2.0)):
            r = chain_resistance(n, [0.3, 0.8, 0.52], h, model, x)
            assert np.abs(r - r.T).max() < 1e-10 * np.abs(r).max()
            assert np.linalg.eigvalsh(0.5 * (r + r.T)).min() > 0


@pytest.mark.parametrize("n", [1, 2, 3])
def test_wide_slit_tends_to_free_as_h_cubed(n):
    """At the midplane the walls act through the reflected stresslet: deviation ~ (d/H)^3."""
    p = chainslit.orientation(1.0, 0.6)
    free = chainslit.chain_response(n, math.inf, 0.0, p, model="free")
    devs = []
    for h in (20.0, 40.0, 80.0):
        r = chainslit.chain_response(n, h, h / 2, p)
        devs.append(max(np.abs(r.S - free.S).max(), np.abs(r.Omega - free.Omega).max()))
    slopes = np.diff(np.log(devs)) / np.log(2.0)
    assert np.all(np.abs(slopes + 3.0) < 0.05)
