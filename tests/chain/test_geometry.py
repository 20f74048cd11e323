"""Tests for chainslit.chain.geometry: frame, sphere positions, gaps and validation."""
import math

import numpy as np
import pytest

from chainslit.chain import geometry
from chainslit.chain.geometry import (
    S_INF,
    angles,
    chain_gap,
    orientation,
    sphere_centres,
    sphere_gaps,
    sphere_offsets,
    validate_chain,
    validate_model_name,
)


def test_s_inf_is_free_sphere_stresslet():
    # (20/3) pi a^3 * E_xy with a = 1/2, E_xy = 1/2 (paper Eq. 10)
    assert S_INF == pytest.approx((20.0 / 3.0) * math.pi * 0.5**3 * 0.5, rel=1e-15)
    assert S_INF == pytest.approx(5 * math.pi / 12, rel=1e-15)


@pytest.mark.parametrize(
    "theta, phi, expected",
    [
        (math.pi / 2, 0.0, (1.0, 0.0, 0.0)),          # along the wall normal x
        (math.pi / 2, math.pi / 2, (0.0, 1.0, 0.0)),  # along the flow y
        (0.0, 1.234, (0.0, 0.0, 1.0)),                # along the vorticity z
        (math.pi, 0.3, (0.0, 0.0, -1.0)),
        (math.pi / 3, math.pi / 4, (0.75**0.5 / 2**0.5, 0.75**0.5 / 2**0.5, 0.5)),
    ],
)
def test_orientation_known_values(theta, phi, expected):
    np.testing.assert_allclose(orientation(theta, phi), expected, atol=1e-15)


def test_angles_orientation_round_trip_random():
    rng = np.random.default_rng(20240611)
    theta = rng.uniform(0.0, math.pi, 500)
    phi = rng.uniform(-math.pi, math.pi, 500)
    for th, ph in zip(theta, phi, strict=True):
        p = orientation(th, ph)
        assert np.linalg.norm(p) == pytest.approx(1.0, abs=1e-15)
        th2, ph2 = angles(p)
        assert th2 == pytest.approx(th, abs=1e-12)
        assert ph2 == pytest.approx(ph, abs=1e-12)


def test_orientation_of_angles_round_trip_random_vectors():
    rng = np.random.default_rng(7)
    vectors = rng.normal(size=(500, 3))
    vectors /= np.linalg.norm(vectors, axis=1)[:, None]
    for p in vectors:
        th, ph = angles(p)
        assert 0.0 <= th <= math.pi
        assert -math.pi < ph <= math.pi
        np.testing.assert_allclose(orientation(th, ph), p, atol=1e-14)


@pytest.mark.parametrize("p, theta", [((0.0, 0.0, 1.0), 0.0), ((0.0, 0.0, -1.0), math.pi),
                                      ((-0.0, -0.0, 1.0), 0.0), ((-0.0, -0.0, -1.0), math.pi)])
def test_angles_at_poles(p, theta):
    th, ph = angles(p)
    assert th == theta
    assert ph == 0.0 and math.copysign(1.0, ph) == 1.0
    np.testing.assert_allclose(orientation(th, ph), p, atol=1e-15)


@pytest.mark.parametrize("phi", [0.0, 1.0, -2.0, math.pi])
def test_orientation_near_poles_round_trip(phi):
    for theta in (1e-9, math.pi - 1e-9):
        p = orientation(theta, phi)
        th, ph = angles(p)
        assert th == pytest.approx(theta, abs=1e-15)
        np.testing.assert_allclose(orientation(th, ph), p, atol=1e-15)


def test_phi_range_excludes_minus_pi():
    assert angles((-1.0, -0.0, 0.0)) == (math.pi / 2, math.pi)
    assert angles((-1.0, 0.0, 0.0)) == (math.pi / 2, math.pi)
    assert angles((0.0, -1.0, 0.0))[1] == pytest.approx(-math.pi / 2)


def test_angles_tolerates_small_norm_error_only():
    th, ph = angles(np.array([0.0, 1.0, 0.0]) * (1 + 5e-7))
    assert (th, ph) == pytest.approx((math.pi / 2, math.pi / 2))
    with pytest.raises(ValueError, match=r"p must be a unit vector"):
        angles((0.0, 1.1, 0.0))
    assert angles((0.0, 1.1, 0.0), p_tol=0.2)[0] == pytest.approx(math.pi / 2)


@pytest.mark.parametrize(
    "p, match",
    [((1.0, 0.0), r"p must have shape \(3,\)"),
     (np.eye(3), r"p must have shape \(3,\)"),
     ((np.nan, 0.0, 1.0), r"p must be finite"),
     ((0.0, np.inf, 0.0), r"p must be finite"),
     (("a", 0, 0), r"p must be a 3-vector"),
     ((0.0, 0.0, 0.0), r"p must be a unit vector")],
)
def test_angles_rejects_bad_p(p, match):
    with pytest.raises(ValueError, match=match):
        angles(p)


@pytest.mark.parametrize("bad", [math.nan, math.inf, "1", None, True])
def test_orientation_rejects_bad_angles(bad):
    with pytest.raises(ValueError, match=r"theta must be a finite number"):
        orientation(bad, 0.0)
    with pytest.raises(ValueError, match=r"phi must be a finite number"):
        orientation(0.0, bad)


@pytest.mark.parametrize("n", [1, 2, 3, 4, 7, 64])
def test_sphere_offsets(n):
    s = sphere_offsets(n)
    assert s.shape == (n,)
    np.testing.assert_allclose(np.diff(s), 1.0)
    np.testing.assert_allclose(s, -s[::-1])
    assert s[0] == pytest.approx(-(n - 1) / 2)


def test_sphere_offsets_small_cases():
    np.testing.assert_array_equal(sphere_offsets(1), [0.0])
    np.testing.assert_array_equal(sphere_offsets(2), [-0.5, 0.5])
    np.testing.assert_array_equal(sphere_offsets(3), [-1.0, 0.0, 1.0])


@pytest.mark.parametrize("n", [1, 2, 5, 8])
def test_sphere_centres_spacing_and_symmetry(n):
    rng = np.random.default_rng(n)
    p = rng.normal(size=3)
    p /= np.linalg.norm(p)
    x = 3.7
    c = sphere_centres(n, x, p)
    assert c.shape == (n, 3)
    np.testing.assert_allclose(np.linalg.norm(np.diff(c, axis=0), axis=1), 1.0, rtol=1e-14)
    np.testing.assert_allclose(c + c[::-1], np.tile([2 * x, 0.0, 0.0], (n, 1)), atol=1e-14)
    np.testing.assert_allclose(c.mean(axis=0), [x, 0.0, 0.0], atol=1e-14)
    if n > 1:  # consecutive spheres step along +p
        np.testing.assert_allclose(c[1] - c[0], p, atol=1e-14)


def test_sphere_centres_does_not_modify_input():
    p = np.array([0.6, 0.8, 0.0])
    sphere_centres(3, 2.0, p)
    np.testing.assert_array_equal(p, [0.6, 0.8, 0.0])


def test_gaps_chain_along_wall_normal():
    # centres at x = 1, 2, 3 in a slit of width 5
    lower, upper = sphere_gaps(3, 5.0, 2.0, (1.0, 0.0, 0.0))
    np.testing.assert_allclose(lower, [0.5, 1.5, 2.5])
    np.testing.assert_allclose(upper, [3.5, 2.5, 1.5])
    assert chain_gap(3, 5.0, 2.0, (1.0, 0.0, 0.0)) == pytest.approx(0.5)


def test_gaps_tilted_dimer():
    # offsets +-1/2 along p = (0.6, 0.8, 0): centre heights 1 -+ 0.3
    lower, upper = sphere_gaps(2, 3.0, 1.0, (0.6, 0.8, 0.0))
    np.testing.assert_allclose(lower, [0.2, 0.8])
    np.testing.assert_allclose(upper, [1.8, 1.2])
    assert chain_gap(2, 3.0, 1.0, (0.6, 0.8, 0.0)) == pytest.approx(0.2)
    # near the upper wall the upper gap is the smaller one
    assert chain_gap(2, 3.0, 2.1, (0.6, 0.8, 0.0)) == pytest.approx(3.0 - 2.4 - 0.5)


def test_gaps_chain_parallel_to_walls_and_no_upper_wall():
    lower, upper = sphere_gaps(4, math.inf, 0.75, (0.0, 0.6, 0.8))
    np.testing.assert_allclose(lower, 0.25)
    assert np.all(np.isinf(upper))
    assert chain_gap(4, math.inf, 0.75, (0.0, 0.6, 0.8)) == pytest.approx(0.25)


def test_gaps_report_overlap_as_negative():
    lower, _ = sphere_gaps(1, 4.0, 0.3, (1.0, 0.0, 0.0))
    assert lower[0] == pytest.approx(-0.2)


def test_validate_chain_returns_canonical_types():
    p = np.array([0.6, 0.8, 0.0]) * (1 + 5e-7)
    n, h, x, q = validate_chain(np.int64(3), 4, 2, p)
    assert (type(n), type(h), type(x)) == (int, float, float)
    assert (n, h, x) == (3, 4.0, 2.0)
    assert np.linalg.norm(q) == pytest.approx(1.0, abs=1e-15)
    np.testing.assert_allclose(q, [0.6, 0.8, 0.0], rtol=1e-6)
    assert q is not p
    assert validate_chain(2, math.inf, 5.0, (0.0, 1.0, 0.0))[1] == math.inf


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"n": 0}, r"^n must be an integer number of spheres \(1 to 64\), got 0"),
        ({"n": -2}, r"^n must be an integer"),
        ({"n": 65}, r"^n must be .*got 65"),
        ({"n": True}, r"^n must be an integer .*bool"),
        ({"n": 2.0}, r"^n must be an integer .*float"),
        ({"n": "3"}, r"^n must be an integer .*str"),
        ({"h": 0.9}, r"^h must be > 1 \(wall separation in sphere diameters\), got 0\.9$"),
        ({"h": 1.0}, r"^h must be > 1 .*got 1\.0$"),
        ({"h": -math.inf}, r"^h must be > 1"),
        ({"h": math.nan}, r"^h must be > 1 .*got nan"),
        ({"h": "4"}, r"^h must be a number"),
        ({"h": None}, r"^h must be a number"),
        ({"h": True}, r"^h must be a number"),
        ({"x": math.nan}, r"^x must be a finite number"),
        ({"x": math.inf}, r"^x must be a finite number"),
        ({"x": "2"}, r"^x must be a finite number"),
        ({"p": (1.0, 0.0)}, r"^p must have shape \(3,\)"),
        ({"p": (0.0, math.nan, 0.0)}, r"^p must be finite"),
        ({"p": (0.0, 1.1, 0.0)}, r"^p must be a unit vector"),
        ({"p": (0.0, 1.0 + 2e-6, 0.0)}, r"^p must be a unit vector"),
        ({"p_tol": -1.0}, r"^p_tol must be"),
    ],
)
def test_validate_chain_names_bad_argument(kwargs, match):
    args = {"n": 3, "h": 6.0, "x": 3.0, "p": (0.0, 1.0, 0.0)}
    args.update(kwargs)
    p_tol = args.pop("p_tol", geometry.P_TOL)
    with pytest.raises(ValueError, match=match):
        validate_chain(**args, p_tol=p_tol)


@pytest.mark.parametrize(
    "n, h, x, p, match",
    [
        (1, 4.0, 0.4, (0.0, 1.0, 0.0), r"overlaps the lower wall.*sphere 1 of 1 has gap -0\.1"),
        (1, 4.0, 0.5, (0.0, 1.0, 0.0), r"lower wall.*the gap must be > 0"),  # touching
        (3, 6.0, 1.2, (1.0, 0.0, 0.0), r"x = 1\.2.*lower wall.*sphere 1 of 3.*gap must be > 0"),
        (3, 6.0, 1.2, (-1.0, 0.0, 0.0), r"lower wall.*sphere 3 of 3 has gap -0\.3"),
        (1, 2.0, 1.6, (0.0, 1.0, 0.0), r"overlaps the upper wall \(x = h = 2\).*gap -0\.1"),
        (1, 2.0, 1.5, (0.0, 0.0, 1.0), r"upper wall.*the gap must be > 0"),  # touching
        (1, 1e8, 2e8, (0.0, 0.0, 1.0), r"upper wall"),  # the largest finite h (H_MAX)
        (3, 2.5, 1.25, (1.0, 0.0, 0.0), r"does not fit.*n = 3.*h must be > 3 \(got h = 2\.5\)"),
        (3, 3.0, 1.5, (1.0, 0.0, 0.0), r"does not fit"),  # would touch both walls
    ],
)
def test_validate_chain_rejects_wall_contact(n, h, x, p, match):
    with pytest.raises(ValueError, match=match):
        validate_chain(n, h, x, p)


def test_validate_chain_accepts_tight_fit():
    # a 3-chain across the slit with small but positive gaps at both walls
    n, h, x, p = validate_chain(3, 3.01, 1.505, (1.0, 0.0, 0.0))
    assert chain_gap(n, h, x, p) == pytest.approx(0.005)


def test_validate_model_name():
    assert validate_model_name("free", ["slit-fts", "free"]) == "free"
    with pytest.raises(ValueError, match=r"^unknown model 'nope'; available: free, slit-fts$"):
        validate_model_name("nope", {"slit-fts", "free"})
    with pytest.raises(ValueError, match=r"^unknown model 3; available: free$"):
        validate_model_name(3, ["free"])
