"""Dashboard views without a browser: systems and on-demand builds, stale outputs, validation,
log-rolling orbits, the calculator, confinement sweeps and the plot details."""
import math
import time

import numpy as np
import pytest

pytest.importorskip("panel")
hv = pytest.importorskip("holoviews")

import chainslit  # noqa: E402
from chainslit.app import (  # noqa: E402
    builds,
    calculator,
    components,
    data,
    ensembles,
    orbit,
    orbitplots,
    plots,
)


@pytest.fixture(scope="module")
def shipped():
    found = data.systems()
    if (2, 4.0) not in found:
        pytest.skip("the shipped N=2, H/d=4 table is missing")
    return found


def test_check_system_names_the_argument():
    assert data.check_system(3, "5.25") == (3, 5.25)
    for n, h, word in ((0, 4, "N must"), (9, 4, "N must"), (2, "abc", "H/d must"),
                       (2, "1.0", "H/d must"), (2, "nan", "H/d must"), (2, "5000", "H/d must")):
        with pytest.raises(ValueError, match=word):
            data.check_system(n, h)
    with pytest.raises(ValueError, match="seed must be an integer >= 0, got '-1'"):
        components.check_seed("-1")
    assert components.check_seed(" 7 ") == 7


def test_invalid_inputs_clear_every_orbit_output(shipped):
    view = orbit.OrbitExplorer(shipped)
    assert view.orbit is not None and all(p.visible for p in view._curves.panes)
    view.n, view.h_text = 4, "3"          # N=4 at H/d=3 is shipped; a steep tilt cannot fit
    view.theta0, view.phi0 = 90.0, 0.0      # p along x: the chain is longer than the slit
    assert view.alert.visible and "does not fit" in view.alert.object
    assert view.orbit is None and view.orbit_frame() is None
    assert not any(p.visible for p in view._curves.panes + view._views.panes)
    assert all(b.disabled for b in view.downloads) and "No orbit shown" in view.summary.object
    view.phi0 = 90.0                        # flat again: everything comes back
    assert view.orbit is not None and all(p.visible for p in view._curves.panes)
    view.h_text = "abc"
    assert "H/d must be a number" in view.table_note.object and view.orbit is None
    assert "No orbit shown" in view.summary.object
    view.h_text = "3"                       # the H/d of before the typo: the orbit is back
    assert view.orbit is not None and all(p.visible for p in view._curves.panes)
    assert "H/d must" not in view.table_note.object and "No orbit shown" not in view.summary.object


def test_missing_table_offers_a_build_with_its_cost(shipped):
    view = orbit.OrbitExplorer(shipped)
    view.h_text = "4.37"                    # no table: nothing shown, a build offered
    assert view.orbit is None and view.build_button.visible
    assert "No table for N=2, H/d=4.37" in view.table_note.object
    # the estimate is timed in a background thread (served: the quick worker), then shown
    deadline = time.perf_counter() + 60.0
    while (seconds := builds.known_estimate(2, 4.37, "coarse")) is None and \
            time.perf_counter() < deadline:
        time.sleep(0.05)
    assert seconds == builds.estimate_seconds(2, 4.37, "coarse") and 1.0 < seconds < 120.0
    deadline = time.perf_counter() + 10.0
    while f"about {seconds:.0f} s" not in view.table_note.object and \
            time.perf_counter() < deadline:
        time.sleep(0.05)
    assert f"about {seconds:.0f} s" in view.table_note.object


def test_coarse_build_is_found_and_cancel_leaves_no_table(tmp_path, monkeypatch):
    monkeypatch.setenv("CHAINSLIT_TABLES", str(tmp_path))
    h = 3.37
    assert data.find_table(1, h) is None
    build = builds.start(1, h, "coarse")
    assert builds.start(1, h, "coarse") is build           # one build per table, shared
    deadline = time.monotonic() + 120
    while build.state == "running" and time.monotonic() < deadline:
        time.sleep(0.2)
    assert build.state == "done", build.describe()
    tab = data.find_table(1, h)
    assert tab is not None and data.is_coarse_build(tab)
    assert "coarse app build" in data.table_label(tab)
    # the coarse table reproduces the engine it was built from
    _, _, s = tab.response(np.array([1.2]), np.array([[0.0, 1.0, 0.0]]))
    direct = chainslit.chain_response(1, h, 1.2, (0.0, 1.0, 0.0))
    np.testing.assert_allclose(s[0], direct.S, atol=2e-3 * abs(direct.S[0, 1]))
    slow = builds.start(3, 7.37, "coarse")
    time.sleep(1.0)
    slow.cancel()
    deadline = time.monotonic() + 10       # the build's own thread reaps the process
    while slow.finished is None and time.monotonic() < deadline:
        time.sleep(0.1)
    assert slow.state == "cancelled" and slow.finished is not None
    assert not slow.process.is_alive()
    assert data.find_table(3, 7.37) is None and "cancelled" in slow.describe()


def test_log_rolling_orbit_is_flat_and_noted(shipped):
    orb, _ = data.orbit(2, 4.0, 2.0, 0.0, 90.0)
    frame = data.orbit_frame(orb)
    assert frame.attrs["log_rolling"] and frame["phi_deg"].isna().all()
    assert (frame["theta_deg"] == 0.0).all() and frame["Sxy"].nunique() == 1
    # the constant is the symmetric value: the stresslet of the chain along z
    _, _, s = data.table(2, 4.0).response(np.array([2.0]), np.array([[0, 0, 1.0]]))
    assert frame["Sxy"].iloc[0] == pytest.approx(s[0, 0, 1] / (5 * math.pi / 12),
                                                 rel=1e-6)
    view = orbit.OrbitExplorer(shipped)
    view.theta0 = 0.0
    assert "log-rolling" in view.summary.object
    tilted = data.orbit_frame(data.orbit(2, 4.0, 2.0, 30.0, 90.0)[0])
    assert not tilted.attrs["log_rolling"] and tilted["phi_deg"].notna().all()


def test_start_height_at_the_slider_end_is_not_reported_clamped(shipped):
    view = orbit.OrbitExplorer(shipped)
    view.theta0 = 0.0                    # upright in z: reach 1/2, the slider's end is allowed
    view.x0 = 3.5
    assert "clamped" not in view.summary.object
    view.theta0, view.phi0 = 60.0, 0.0   # tilted in x: reach 0.93, the same x0 is moved
    assert "clamped from 3.5" in view.summary.object


def test_overlay_of_kept_orbits(shipped):
    view = orbit.OrbitExplorer(shipped)
    for theta in (20.0, 40.0, 60.0, 80.0, 100.0, 120.0):
        view.theta0 = theta
        view._keep()
    assert len(view.kept) == orbitplots.MAX_KEPT          # the oldest is dropped
    figs = view._curves
    assert len(figs.kept[0].data["xs"]) == orbitplots.MAX_KEPT
    assert all(len(t) > 0 for t in figs.kept[0].data["xs"])
    assert "kept:" in figs.figures[0].title.text
    view._clear()
    assert not view.kept and len(figs.kept[0].data["xs"]) == 0


def test_seed_is_validated_in_the_ensemble_views(shipped):
    view = ensembles.StressDecay(shipped, size=1000)
    view.seed_text = "-3"
    assert "seed must be an integer >= 0, got '-3'" in view.summary.object
    assert view.result is None and not view.plot.visible


def test_calculator_matches_the_engine():
    frame, seconds = calculator.response_frame(3, 5.0, 2.5, 80.0, 30.0, "slit-multipole", 3)
    p = (math.sin(math.radians(80)) * math.cos(math.radians(30)),
         math.sin(math.radians(80)) * math.sin(math.radians(30)), math.cos(math.radians(80)))
    ref = chainslit.chain_response(3, 5.0, 2.5, p, model="slit-multipole", L=3)
    val = dict(zip(frame["quantity"], frame["value"], strict=True))
    assert val["U'_y"] == pytest.approx(ref.U[1] - 2.5, abs=1e-12) and seconds > 0
    assert val["S1 = S_yy − S_xx"] == pytest.approx((ref.S[1, 1] - ref.S[0, 0]) /
                                                    (5 * math.pi / 12), abs=1e-12)
    with pytest.raises(ValueError, match=r"^x: the chain's centre must lie in"):
        calculator.response_frame(3, 5.0, 0.6, 80.0, 0.0, "slit-fts")
    err = calculator.measured_error(5, 7.0, "slit-multipole", 4)
    assert err["scene"] == "N=5 H=7 centre" and 0 < err["error"] < 0.1


def test_sweep_systems_and_axes():
    got = ensembles.sweep_systems([2, 3], 1.1, 4.0, 3)
    assert got[0] == (2, 2.2) and (3, 12.0) in got and len(got) == 6
    with pytest.raises(ValueError, match=r"H/d = 0\.8"):
        ensembles.sweep_systems([2], 0.4, 1.0, 2)
    with pytest.raises(ValueError, match="N: choose"):
        ensembles.sweep_systems([], 1.1, 2.0, 2)
    assert plots.log_ticks(1.1, 9.0) == [2, 5]
    frame = data.period_frame({})
    assert plots.period_plot(frame) is not None


def test_period_axis_shows_the_free_period(shipped):
    res, _ = data.ensemble(2, 4.0, 1000, seed=0)
    frame = data.period_frame({(2, 4.0): res})
    lo, hi = plots.period_plot(frame).opts.get().kwargs["xlim"]
    assert lo < frame["T_inf"].iloc[0] < frame["T"].min() < hi


def test_worker_ensembles_match_and_cancel(shipped):
    import threading

    from chainslit.app import workers
    from chainslit.dynamics.ensembles import Cancelled, startup

    path = data.table(2, 4.0).path
    try:
        ticks = []
        got = workers.run(path, 300, 40.0, 4, 41, progress=lambda d, t: ticks.append((d, t)))
        ref = startup(data.table(2, 4.0), 300, 40.0, 4, n_times=41)
        np.testing.assert_array_equal(got.Sxy, ref.Sxy)       # bit-identical to in-process
        np.testing.assert_array_equal(got.periods, ref.periods)
        assert ticks and ticks[-1][1] == 300
        stop = threading.Event()
        stop.set()
        with pytest.raises(Cancelled):
            workers.run(path, 20000, 1000.0, 5, 101, cancel=stop)
    finally:
        workers.stop()
    assert not workers.active()


def test_worker_jobs_match_the_calling_process(shipped):
    """Served, Brownian runs, calculator calls and build timings go to the worker pools: the
    same numbers as in the calling process, and a cancelled Brownian run raises there."""
    import threading

    from chainslit.app import brownian as bview
    from chainslit.app import workers
    from chainslit.dynamics.ensembles import Cancelled

    local = calculator.response_frame(2, 4.0, 2.0, 50.0, 30.0, "slit-fts")[0]
    found = bview.brownian_systems()
    try:
        workers.start()
        served = calculator.response_frame(2, 4.0, 2.0, 50.0, 30.0, "slit-fts")[0]
        np.testing.assert_array_equal(served["value"], local["value"])
        assert workers.call("chainslit.app.builds:estimate_seconds", 2, 4.37, "coarse",
                            pool="quick") > 0
        with pytest.raises(ValueError, match="pool"):
            workers.call("chainslit.app.builds:estimate_seconds", 2, 4.0, "coarse",
                         pool="fast")
        if found:
            n, h = found[0]
            path = str(data.table(n, h).path)
            ticks = []
            got = workers.call("chainslit.app.workers:brownian", path, 10.0, 64, 20.0, 3,
                               progress=lambda d, t: ticks.append((d, t)))
            ref = chainslit.brownian(data.table(n, h), 10.0, 64, 20.0, seed=3)
            np.testing.assert_array_equal(got.mean["total"]["Sxy"], ref.mean["total"]["Sxy"])
            assert ticks
            stop = threading.Event()
            stop.set()
            with pytest.raises(Cancelled):
                workers.call("chainslit.app.workers:brownian", path, 10.0, 2000, 500.0, 3,
                             cancel=stop)
    finally:
        workers.stop()
    assert not workers.active()


def test_sweep_builds_missing_tables_in_parallel(shipped, tmp_path, monkeypatch):
    import asyncio

    monkeypatch.setenv("CHAINSLIT_TABLES", str(tmp_path))
    view = ensembles.ConfinementSummary(shipped)
    view.chains = ensembles.sweep_systems([2], 1.331, 1.371, 2)   # H/d = 2.662, 2.742
    assert all(data.find_table(*s) is None for s in view.chains)
    assert asyncio.run(view._tables())
    assert all(data.find_table(*s) is not None for s in view.chains)
    first, second = sorted(view.builds, key=lambda b: b.started)
    deadline = time.perf_counter() + 30.0         # the processes exit just after the stores
    while None in (first.finished, second.finished) and time.perf_counter() < deadline:
        time.sleep(0.05)
    assert second.started < first.finished        # they ran at the same time
