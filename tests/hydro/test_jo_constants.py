"""chainslit.hydro.pairlub.NEAR_FIELD reproduced from the published twin-multipole recurrences.

scripts/jeffrey_onishi_constants.py implements the Jeffrey & Onishi (1984) /
Jeffrey (1992) recurrences (corrected form of Townsend, arXiv:1802.08226) and
the lambda = 1 matching sums for the constants c_f.

Checks, fast ones first:

* the singular coefficients p_f, l_f of NEAR_FIELD are the closed forms at
  lambda = 1 (exact);
* the exact three-index recurrence reproduces the far-field polynomials
  published by Jeffrey & Onishi for X^A (f_1 = 3 lam, f_2 = 9 lam,
  f_3 = -4 lam + 27 lam^2 - 4 lam^3, f_4 = -24 lam + 81 lam^2 + 36 lam^3) and
  the first Oseen reflections of Y^A (f_1 = 3 lam / 2, f_2 = 9 lam / 4);
* the two-index lambda = 1 reduction used for high orders equals the diagonal
  sums of the exact recurrence;
* truncated as in Townsend's implementation (order 100), the sums give the
  published six-digit lambda = 1 values quoted in engine/hydro/pairlub.py;
* float64 and longdouble recurrences agree.

Slow (order K = 1200, about 8 s on an idle core):

* every constant agrees with the order-3000 reference values below within the
  script's uncertainty estimate (2 max(|tail|, |c(K) - c(2K/3)|), <= 4e-6;
  measured errors at K = 1200 <= 5e-7);
* NEAR_FIELD agrees with the computed constants within the accuracy pairlub
  documents for its c_f (1e-5 for X^A, Y^A, Y^B, Y^C, Y^H, Z^M; 1e-4 for X^G,
  Y^G, X^M, Y^M) plus 5e-7 rounding plus the script's uncertainty.  Measured
  |NEAR_FIELD - c|: <= 2.6e-6 (first group), <= 3.3e-5 (second group, Y^M_12).
  NEAR_FIELD is therefore NOT good to the 1e-6 that the sums now justify;
  the reference values below are;
* the xi ln xi coefficients h3 implied by the summands match the published
  g-functions, except Y^M_12 (implied 0.1272, J (64b): 0.1332).
"""
import importlib.util
import math
import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from chainslit.hydro import pairlub

_SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "jeffrey_onishi_constants.py"


def _load_script():
    spec = importlib.util.spec_from_file_location("jeffrey_onishi_constants", _SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    sys.modules.setdefault(spec.name, mod)
    spec.loader.exec_module(mod)
    return mod


jo = _load_script()

# Order-3000 values of this script (float64; uncertainty <= 3e-8 each, the
# script's estimate at K = 3000; run time a few minutes).
REFERENCE = {
    "XA11": 0.9953608124, "XA12": -0.3502193868,
    "YA11": 0.9983238596, "YA12": -0.2736627606,
    "YB11": 0.2389675682, "YB12": -0.0016651218,
    "YC11": 0.7028515076, "YC12": -0.0274344880,
    "XG11": -0.4692745029, "XG12": 0.1954211982,
    "YG11": -0.1410594354, "YG12": 0.1024140469,
    "YH11": -0.0740730083, "YH12": -0.0293514602,
    "XM11": 0.7173242919, "XM12": -0.1459820583,
    "YM11": 0.8845184681, "YM12": -0.2076481863,
    "ZM11": 1.0250890384, "ZM12": -0.0723059013,
}
REFERENCE_UNCERTAINTY = 3e-8

# Accuracy engine/hydro/pairlub.py documents for its constants.
DOCUMENTED = {name: (1e-4 if name[:2] in ("XG", "YG", "XM", "YM") else 1e-5)
              for name in pairlub.NEAR_FIELD}
ROUNDING = 5e-7            # NEAR_FIELD lists six decimals

SLOW_ORDER = 1200


def test_singular_coefficients_are_the_closed_forms():
    """p_f, l_f of NEAR_FIELD = the g-functions at lambda = 1 (exact).

    At lambda = 1 the normalisation of Jeffrey & Onishi (s = 2r/(a1 + a2),
    X^A_12 scaled by -(1 + lam)/2, Y^B_12 by -(1 + lam)^2/4, the M's by
    (1 + lam)^3/8) and Townsend's uniform one coincide with pairlub's, so
    e.g. X^A_11: g1 = 2 lam^2/(1+lam)^3 -> 1/4, g2 = lam(1+7lam+lam^2)/(5(1+lam)^3)
    -> 9/40, and X^A_12 = -g1/xi - g2 ln(1/xi) + ...
    """
    lam = Fraction(1)
    g1 = 2 * lam**2 / (1 + lam)**3
    g2 = lam * (1 + 7 * lam + lam**2) / (5 * (1 + lam)**3)
    assert (g1, g2) == (Fraction(1, 4), Fraction(9, 40))
    closed = jo.closed_form_singular(lam)
    assert closed["XA11"] == (g1, g2)
    assert closed["XA12"] == (-g1, -g2)
    assert set(closed) == set(pairlub.NEAR_FIELD)
    for name, (p, lg, _) in pairlub.NEAR_FIELD.items():
        ps, ls = closed[name]
        assert p == pytest.approx(float(ps), abs=1e-15), name
        assert lg == pytest.approx(float(ls), abs=1e-15), name
    # a few by hand (Jeffrey 1992 g-functions at lambda = 1)
    assert closed["XG11"] == (Fraction(3, 8), Fraction(27, 80))
    assert closed["XM12"] == (Fraction(3, 20), Fraction(27, 200))
    assert closed["YB11"] == (0, Fraction(-1, 4))
    assert closed["YC12"] == (0, Fraction(1, 20))
    assert closed["YH12"] == (0, Fraction(1, 10))
    assert closed["ZM11"] == (0, 0)


@pytest.mark.parametrize("lam", [Fraction(1, 3), Fraction(1), Fraction(5, 2)])
def test_exact_recurrence_reproduces_published_far_field(lam):
    fa = jo.far_field_exact("XA", 4, lam)
    assert fa == [1, 3 * lam, 9 * lam, -4 * lam + 27 * lam**2 - 4 * lam**3,
                  -24 * lam + 81 * lam**2 + 36 * lam**3]
    fy = jo.far_field_exact("YA", 2, lam)
    assert fy == [1, Fraction(3, 2) * lam, Fraction(9, 4) * lam]


def test_lambda1_reduction_matches_exact_recurrence():
    order = 16
    fast = jo.summand_sequences(order)
    for name in jo.SEQUENCES:
        exact = jo.far_field_exact(name, order)
        ref = np.array([float(f / 4**k) for k, f in enumerate(exact)])   # t_k at lambda = 1
        assert np.allclose(fast[name], ref, rtol=1e-13, atol=1e-15), name


def test_townsend_truncation_gives_published_values():
    """The six-digit lambda = 1 values quoted in engine/hydro/pairlub.py (Townsend 2018)."""
    published = {"XA11": "0.995419", "XA12": "-0.350153", "YA11": "0.998317",
                 "YA12": "-0.273652", "YB11": "0.23892", "YB12": "-0.00162268",
                 "YC11": "0.702834", "YC12": "-0.027464"}
    partial = jo.townsend_partial_sums(jo.summand_sequences(200))
    for name, text in published.items():
        decimals = len(text.split(".")[1])
        assert abs(partial[name] - float(text)) <= 0.5 * 10.0**-decimals, (name, partial[name])


def test_float64_matches_longdouble():
    a = jo.summand_sequences(300)
    b = jo.summand_sequences(300, np.longdouble)
    for name in a:
        assert np.max(np.abs(a[name] - b[name])) < 1e-13, name


def test_main_prints_table(capsys):
    assert jo.main(["--order", "60"]) == 0
    out = capsys.readouterr().out
    assert "XA11" in out and "ZM12" in out and "MISMATCH" not in out


@pytest.fixture(scope="module")
def slow_run():
    seq = jo.summand_sequences(SLOW_ORDER)
    return seq, jo.near_field_constants(SLOW_ORDER, sequences=seq)


@pytest.mark.slow
def test_constants_converge_to_reference(slow_run):
    _, res = slow_run
    for name, ref in REFERENCE.items():
        val, unc, _ = res[name]
        assert unc < 5e-6, (name, unc)
        assert abs(val - ref) <= unc + REFERENCE_UNCERTAINTY, (name, val, ref, unc)
    assert res["XC11"][0] == pytest.approx(1.0517997903, abs=1e-10)
    assert res["XC12"][0] == pytest.approx(-0.1502571129, abs=1e-10)


@pytest.mark.slow
def test_near_field_table_within_documented_accuracy(slow_run):
    _, res = slow_run
    for name, (_, _, c) in pairlub.NEAR_FIELD.items():
        val, unc, _ = res[name]
        tol = DOCUMENTED[name] + ROUNDING + unc
        assert abs(c - val) <= tol, (name, c, val, tol)
    for name in ("XC11", "XC12"):
        assert pairlub.NEAR_FIELD[name][2] == pytest.approx(res[name][0], abs=1e-15)


@pytest.mark.slow
def test_published_h3_consistent_except_ym12(slow_run):
    """The m^-2 part of the summands gives h3 (the xi ln xi coefficient).

    Noise of the fit at K = 1200 (transient oscillation): <= 1.1e-3.
    """
    seq, _ = slow_run
    g = jo.g_functions()
    for name, (fn, _, hn, _, _) in jo.CONSTANTS.items():
        h3 = jo._h(g[fn], hn)[2]
        implied = jo.implied_h3(name, seq[fn])
        if name == "YM12":
            assert abs(implied - jo.H3_ACCELERATION["YM12"]) < 2e-3, implied
            assert abs(implied - h3) > 4e-3, implied
        else:
            assert abs(implied - h3) < 2e-3, (name, implied, h3)
    assert math.isclose(jo.H3_ACCELERATION["YM12"], 3 * 848 / (2500 * 8))
