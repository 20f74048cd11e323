"""Start-up rheology: ensemble identities, statistics and the decay of stress oscillations."""
import math

import numpy as np
import pytest

import chainslit
from chainslit.chain.geometry import S_INF
from chainslit.dynamics.ensembles import initial_configurations, startup
from chainslit.dynamics.orbit_replay import FreeChain


@pytest.fixture(scope="module")
def dumbbell_h4():
    return chainslit.open_table(2, 4.0)


def test_free_space_stress_is_periodic():
    """Unbounded suspension: every orbit has the Jeffery period, so <S_xy>(t) repeats exactly."""
    src = FreeChain(3)
    r = startup(src, 200, 120.0, seed=3, n_times=2401)
    period = r.periods[0]
    assert np.ptp(r.periods) < 1e-6 * period
    shifted = np.interp(r.t + period, r.t, r.Sxy)
    ok = r.t + period <= r.t[-1]
    assert np.abs(shifted[ok] - r.Sxy[ok]).max() < 2e-3   # time-grid interpolation only
    late = r.t > 120.0 - period
    early = r.t < period
    assert np.ptp(r.Sxy[late]) == pytest.approx(np.ptp(r.Sxy[early]), rel=0.02)


def test_t0_equals_independent_ensemble_average(dumbbell_h4):
    """<S_xy>(0) is the average of the table stresslet over the same rho_eq sample."""
    r = startup(dumbbell_h4, 300, 50.0, seed=5)
    assert r.excluded == {}
    x, p = initial_configurations(2, 4.0, 300, 5)
    _, _, s = dumbbell_h4.response(x, p)
    assert r.Sxy[0] == pytest.approx(s[:, 0, 1].mean() / S_INF, rel=1e-10)
    # and a fresh sample agrees within the statistical error
    x2, p2 = initial_configurations(2, 4.0, 3000, 99)
    _, _, s2 = dumbbell_h4.response(x2, p2)
    se = math.hypot(r.Sxy_se[0], s2[:, 0, 1].std() / S_INF / math.sqrt(3000))
    assert abs(r.Sxy[0] - s2[:, 0, 1].mean() / S_INF) < 4 * se


def test_normal_stresses_vanish_at_t0_and_time_averages_vanish(dumbbell_h4):
    r = startup(dumbbell_h4, 300, 50.0, seed=6)
    assert abs(r.S1[0]) < 4 * r.S1_se[0] and abs(r.S2[0]) < 4 * r.S2_se[0]
    # S1, S2, S_xz, S_yz average to zero over each orbit (symmetry S3); spline error only
    assert r.time_average_residual < 1e-3


def test_long_time_value_and_decay_with_confinement():
    """With walls the oscillations decay, slower in the wider slit (paper Fig. 15: at
    gammadot t ~ 1e3 still oscillating for H = 7, only noise for H = 2.5); the late mean
    equals the ensemble of orbit time averages."""
    coh = {}
    for h in (2.5, 7.0):
        r = startup(chainslit.open_table(2, h), 300, 1000.0, seed=7)
        late = r.t > 800.0
        assert r.Sxy[late].mean() == pytest.approx(r.sxy_long[0], abs=4 * r.sxy_long[1])
        assert r.phase_coherence(0.0) == pytest.approx(1.0)
        coh[h] = float(r.phase_coherence(1000.0))
    noise = 3 / math.sqrt(300)
    assert coh[2.5] < noise < coh[7.0]


def test_statistical_error_falls_as_inverse_sqrt_n_and_seed_independence(dumbbell_h4):
    small = startup(dumbbell_h4, 150, 20.0, seed=11, n_times=41)
    large = startup(dumbbell_h4, 600, 20.0, seed=12, n_times=41)
    assert small.Sxy_se[0] / large.Sxy_se[0] == pytest.approx(2.0, rel=0.25)
    diff = np.abs(small.Sxy - large.Sxy)
    se = np.hypot(small.Sxy_se, large.Sxy_se)
    assert np.all(diff < 4.5 * se)


def test_bad_input():
    src = FreeChain(2)
    with pytest.raises(ValueError, match="trajectories must be"):
        startup(src, 1, 10.0)
    with pytest.raises(ValueError, match="t_max must be"):
        startup(src, 10, -1.0)
    with pytest.raises(ValueError, match="seed must be"):
        startup(src, 10, 1.0, seed=-3)
