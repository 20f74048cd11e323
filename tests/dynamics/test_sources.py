"""The source protocol (docs/sources.md): hand-written sources that replay and startup integrate.

A free sphere in the paper's shear v = x e_y (no walls) has the closed form
U = (0, x, 0), Omega = (0, 0, 1/2), S = S_INF (e_x e_y + e_y e_x): its orientation rotates
with the fluid about z at rate 1/2, p(t) = R_z(t/2) p0, and its centre is convected,
y(t) = y0 + x0 t.  Both sources below are defined here, outside the package.
"""
import math
import types

import numpy as np
import pytest
from numba import njit

import chainslit
from chainslit import flows
from chainslit.dynamics import stepper
from chainslit.dynamics.brownian_runs import brownian
from chainslit.dynamics.ensembles import startup
from chainslit.dynamics.orbit_replay import replay, source_parts

S_INF = chainslit.S_INF


def sphere_response(x):
    u = np.array([0.0, x, 0.0])
    om = np.array([0.0, 0.0, 0.5])
    s = np.zeros((3, 3))
    s[0, 1] = s[1, 0] = S_INF
    return u, om, s


class PySphere:
    """The minimal source: n, h and response(x, p) (scalar x, p (3,)); replay runs it
    interpreted through python_point."""

    n, h = 1, math.inf

    def response(self, x, p):
        return sphere_response(float(x))


@njit(stepper.POINT_SIG)
def sphere_point(x, px, py, pz, coef, geom, out):
    """Compiled free sphere: geom[0] is the shear rate g (U = (0, g x, 0), Omega_z = g/2)."""
    g = geom[0]
    for i in range(stepper.OUT_SIZE):
        out[i] = 0.0
    out[1] = g * x
    out[5] = 0.5 * g
    out[7] = out[9] = g * 5.0 * math.pi / 12.0      # S_xy = S_yx = S_INF g
    out[15] = math.inf                              # no walls: gap inf, rate 0
    return stepper.POINT_OK


class CompiledSphere(PySphere):
    """The same sphere with a compiled kernel (coef, geom, point): what startup needs."""

    def __init__(self):
        self.kernel = types.SimpleNamespace(coef=np.zeros((1, 1, 1)), geom=np.array([1.0]),
                                            point=sphere_point)
        self.meta = {"model": "closed form"}


def rotated(p0, t):
    c, s = np.cos(0.5 * t), np.sin(0.5 * t)
    return np.stack([p0[0] * c - p0[1] * s, p0[0] * s + p0[1] * c, np.full_like(t, p0[2])],
                    axis=1)


def test_closed_form_is_the_engines_free_sphere():
    for x, p in ((0.0, (1.0, 0.0, 0.0)), (0.7, (0.48, 0.6, 0.64))):
        r = chainslit.chain_response(1, math.inf, x, np.array(p), model="free")
        u, om, s = sphere_response(x)
        np.testing.assert_allclose(r.U, u, atol=1e-12)
        np.testing.assert_allclose(r.Omega, om, atol=1e-12)
        np.testing.assert_allclose(r.S, s, atol=1e-12)


@pytest.mark.parametrize("source", [PySphere(), CompiledSphere()], ids=["python", "compiled"])
def test_replay_rotates_a_free_sphere_with_the_fluid(source):
    p0 = chainslit.orientation(1.1, 0.3)
    x0, y0 = 0.4, -0.2
    o = replay(source, x0, p0, 30.0, rtol=1e-10, atol=1e-12, r0=(y0, 0.0))
    assert o.status == "t_end" and o.t[-1] == pytest.approx(30.0)
    np.testing.assert_allclose(o.p, rotated(p0, o.t), rtol=0, atol=1e-8)
    np.testing.assert_allclose(o.r[:, 0], x0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(o.r[:, 1], y0 + x0 * o.t, rtol=0, atol=1e-8)
    tt = np.linspace(0.0, 30.0, 41)
    np.testing.assert_allclose(o.at(tt)["p"], rotated(p0, tt), rtol=0, atol=1e-8)
    # p_x = 0 twice per turn: period 4 pi, crossings 2 pi apart
    assert o.period == pytest.approx(4 * math.pi, rel=1e-8)
    np.testing.assert_allclose(o.S, np.broadcast_to(sphere_response(0.0)[2], o.S.shape),
                               atol=1e-12)
    assert np.all(np.isinf(o.gap))
    assert o.source["type"] == type(source).__name__ and o.source["n"] == 1


def test_source_parts_name_the_path_taken():
    py, cc = source_parts(PySphere()), source_parts(CompiledSphere())
    assert not py.compiled and cc.compiled and cc.point is sphere_point
    assert cc.description == {"type": "CompiledSphere", "n": 1, "h": math.inf,
                              "model": "closed form"}
    point, coef, geom, compiled, desc = py     # still a tuple
    assert point is py.point and compiled is False
    assert coef.ndim == 3 and geom.ndim == 1 and desc["type"] == "PySphere"


def test_startup_needs_the_compiled_kernel():
    r = startup(CompiledSphere(), 4, 12.0, seed=0, n_times=13, threads=1)
    assert r.kept == 4 and r.excluded == {}
    np.testing.assert_allclose(r.Sxy, 1.0, atol=1e-12)    # S_xy / S_INF of a free sphere
    np.testing.assert_allclose(r.S1, 0.0, atol=1e-12)
    np.testing.assert_allclose(r.periods, 4 * math.pi, rtol=1e-6)
    with pytest.raises(ValueError, match="source: startup needs a compiled kernel"):
        startup(PySphere(), 4, 12.0)


def test_brownian_needs_a_table():
    for source in (PySphere(), CompiledSphere()):
        with pytest.raises(ValueError, match="source must be a Table"):
            brownian(source, 1.0, 4, 1.0)


class _NoN:
    h = math.inf

    def response(self, x, p):
        return sphere_response(x)


class _NoH:
    n = 1

    def response(self, x, p):
        return sphere_response(x)


class _NoResponse:
    n, h = 1, math.inf


class _NotCallable(_NoResponse):
    response = 3.0


def _kernel_source(**kernel):
    parts = {"coef": np.zeros((1, 1, 1)), "geom": np.array([1.0]), "point": sphere_point}
    parts.update(kernel)
    return type("KernelSphere", (PySphere,), {"kernel": types.SimpleNamespace(**parts)})()


@pytest.mark.parametrize("source, match", [
    (_NoN(), "source must be .* has no attribute 'n'"),
    (_NoH(), "source must be .* has no attribute 'h'"),
    (_NoResponse(), r"source must have response\(x, p\)"),
    (_NotCallable(), r"source must have response\(x, p\)"),
    (object(), "source must be"),
    (_kernel_source(point=lambda *a: 0), "source: its kernel's point must be a numba njit"),
    (_kernel_source(coef=np.zeros((1, 1))), "source: its kernel needs coef of 3 dimensions"),
    (_kernel_source(out_size=15), "source: its kernel writes 15 outputs"),
])
def test_a_source_missing_a_part_is_named(source, match):
    with pytest.raises(ValueError, match=match):
        source_parts(source)
    with pytest.raises(ValueError, match=match):
        replay(source, 0.0, np.array([1.0, 0.0, 0.0]), 1.0)


def test_flow_needs_with_flow_unless_it_is_the_sources_own():
    p0 = np.array([1.0, 0.0, 0.0])
    assert replay(PySphere(), 0.0, p0, 1.0, flow=flows.SimpleShear()).status == "t_end"
    with pytest.raises(ValueError, match="flow: the source PySphere has no with_flow"):
        replay(PySphere(), 0.0, p0, 1.0, flow=flows.SimpleShear(2.0))
