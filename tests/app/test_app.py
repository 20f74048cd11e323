"""Dashboard tests: data frames, pure plotting functions and the tolerance control on the
shipped tables (the browser runs are in test_browser.py)."""
import math

import numpy as np
import pandas as pd
import pytest

pytest.importorskip("panel")
hv = pytest.importorskip("holoviews")

from chainslit.app import data, ensembles, orbit, plots, tolerance  # noqa: E402
from chainslit.app.confinementplots import ConfinementFigures  # noqa: E402
from chainslit.cli.main import main as cli_main  # noqa: E402
from chainslit.measure import lookup  # noqa: E402

CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run"]


@pytest.fixture(scope="module")
def system():
    """A shipped (N, H): N=2, H/d=4 when present, else the first chain table."""
    found = data.systems()
    if not found:
        pytest.skip("no complete tables in tables/")
    if (2, 4.0) in found:
        return 2, 4.0
    chains = [s for s in found if s[0] >= 2]
    return (chains or found)[0]


def _rendered(obj):
    """Render with bokeh (raises if the element cannot be drawn)."""
    return hv.renderer("bokeh").get_plot(obj)


# --------------------------------------------------------------------------
# unit tests: data frames and pure plots
# --------------------------------------------------------------------------
def test_orbit_and_chain_frames(system):
    n, h = system
    orb, _x_used = data.orbit(n, h, 0.5 * h, 80.0, 90.0)
    assert math.isfinite(orb.period) and orb.period > 0
    frame = data.orbit_frame(orb)
    assert {"t", "theta_deg", "phi_deg", "gap", "Sxy", "S1", "S2"} <= set(frame.columns)
    drawn = {col for col, _, _ in plots._ORBIT_PANELS} - {"p"} | {"px", "py", "pz"}
    assert drawn <= set(frame.columns)  # every column the orbit explorer draws
    x, p = data.orbit_state(orb, 0.5 * orb.period)
    chain = data.chain_frame(n, x, p)
    assert len(chain) == n
    centre = chain[["x", "y", "z"]].to_numpy().mean(axis=0)
    np.testing.assert_allclose(centre, [x, 0.0, 0.0], atol=1e-12)
    if n > 1:  # touching spheres: neighbours one diameter apart along p
        steps = np.diff(chain[["x", "y", "z"]].to_numpy(), axis=0)
        np.testing.assert_allclose(np.linalg.norm(steps, axis=1), 1.0, atol=1e-12)


def test_orbit_start_is_clamped_and_bad_orientation_named(system):
    n, h = system
    _, x_used = data.orbit(n, h, 0.0, 80.0, 90.0)
    lo, hi = data.height_range(n, h, [0.0, 1.0, 0.0])
    assert lo <= x_used <= hi
    if n > h - 1:  # a chain longer than the slit cannot stand upright
        with pytest.raises(ValueError, match="theta0/phi0"):
            data.height_range(n, h, [1.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="theta0/phi0"):
        data.height_range(5, 3.0, [1.0, 0.0, 0.0])


def test_table_maps(system):
    n, h = system
    tab = data.table(n, h)
    angles = data.angle_frame(tab, 0.5 * h, "S_xy", ntheta=13, nphi=25)
    assert len(angles) == 13 * 25 and np.isfinite(angles["value"]).any()
    assert isinstance(plots.angle_map(angles, "S_xy / S_INF"), hv.Image)
    for name in [*data.stored_functions(tab)[:2], "s12"]:
        funcs = data.function_frame(tab, name)
        assert np.isfinite(funcs["value"]).all()
        for log_gap in (False, True):
            img = plots.function_map(funcs, data.function_label(name), log_gap)
            assert isinstance(img, hv.Image)
            assert np.isfinite(img.dimension_values(2)).any()
    _rendered(plots.function_map(data.function_frame(tab, "s12"), "s12", True))
    with pytest.raises(ValueError, match="function"):
        data.function_frame(tab, "nope")


def test_ensemble_plots_and_progress(system):
    n, h = system
    calls = []
    res, seconds = data.ensemble(n, h, 24, seed=3, progress=lambda d, t: calls.append((d, t)))
    assert calls and calls[-1][0] == calls[-1][1] and seconds > 0
    again, seconds_again = data.ensemble(n, h, 24, seed=3)
    assert again is res and seconds_again == 0.0  # cached per (N, H, size, seed)
    frame = data.stress_frame(res)
    median = float(np.median(res.periods))
    layout = hv.Layout([plots.stress_panel(frame, i // 3, i % 3, median, "x")  # as the view
                        for i in range(9)]).cols(3)
    pipe = hv.streams.Pipe(data=(frame, median, "x"))
    late = hv.DynamicMap(lambda data: plots.stress_panel(data[0], 0, 2, *data[1:]),
                         streams=[pipe])
    plot = _rendered(late.opts(framewise=True))
    pipe.send((frame[frame["t"] <= 500.0], median, "y"))  # how the view switches systems
    assert plot.handles["x_range"].end <= 500.0 + 1e-9
    periods = data.period_frame({(n, h): res})
    assert periods["p"].max() == pytest.approx(1.0)
    assert isinstance(plots.period_plot(periods), hv.Overlay)
    assert isinstance(plots.period_plot(data.period_frame({(n, h): res}, relative=True),
                                        relative=True), hv.Overlay)
    summary = data.confinement_frame(24, seed=3)
    if n >= 2:
        assert (summary["N"] == n).any()
    figs = ConfinementFigures()
    figs.update(summary, data.confinement_systems())
    assert len(figs.sources[0]["marks"].data["x"]) == 2 * len(summary)   # t = 0 and long
    _rendered(layout)


def test_ensemble_progress_and_cancel(system):
    import threading

    from chainslit.dynamics.ensembles import Cancelled, startup

    n, h = system
    tab = data.table(n, h)
    serial = startup(tab, 600, 50.0, seed=1, n_times=51)
    ticks = []
    stepped = startup(tab, 600, 50.0, seed=1, n_times=51, threads=1,
                      progress=lambda d, t: ticks.append((d, t)))
    assert ticks == [(512, 600), (600, 600)]        # one call per wave of 2 batches of 256
    np.testing.assert_array_equal(serial.Sxy, stepped.Sxy)
    np.testing.assert_array_equal(serial.periods, stepped.periods)
    stop = threading.Event()
    stop.set()
    with pytest.raises(Cancelled, match="cancelled after 0 of 600"):
        data.ensemble(n, h, 600, seed=2, cancel=stop)
    assert data.cached_ensemble(n, h, 600, seed=2) is None


def test_speed_accuracy(tmp_path):
    assert data.bench_frame(tmp_path / "missing.csv") is None
    path = tmp_path / "bench.csv"
    path.write_text("scene,model,ms_per_call,max_error_vs_reference\n"
                    "N=2 H=4 centre,free,0.1,0.5\nN=2 H=4 centre,slit-fts,5.0,0.0\n")
    frame = data.bench_frame(path)
    assert len(frame) == 2
    chart = plots.speed_accuracy_plot(frame)
    assert isinstance(chart, hv.Overlay)
    _rendered(chart)


def test_serve_cli_help_and_bad_port(capsys):
    assert cli_main(["serve", "--help"]) == 0
    out = capsys.readouterr().out
    assert "--port" in out and "--tolerance" in out
    assert cli_main(["serve", "--port", "70000"]) == 2
    assert "--port" in capsys.readouterr().err
    for bad in ("abc", "-1", "nan"):
        assert cli_main(["serve", "--tolerance", bad]) == 2
        cap = capsys.readouterr()
        lines = cap.err.splitlines()
        assert len(lines) == 1 and lines[0].startswith("chainslit: error: --tolerance"), cap.err
        assert "Traceback" not in cap.err + cap.out


# --------------------------------------------------------------------------
# the tolerance control (chainslit.app.tolerance) on the views, without a browser
# --------------------------------------------------------------------------
SPEED_ROWS = [  # synthetic measurements: what the picks are does not depend on bench runs
    ("table replay", "rtol=1e-04", "orbit N=4 H=6", 6e-4, 4e-4, "orbit", 4, 6.0, 0.02),
    ("table replay", "rtol=1e-06", "orbit N=4 H=6", 7e-4, 3e-6, "orbit", 4, 6.0, 0.02),
    ("table replay", "rtol=1e-09", "orbit N=4 H=6", 9e-4, 4e-8, "orbit", 4, 6.0, 0.02),
    ("table interpolation", "vs direct rtol=1e-08", "orbit N=4 H=6", 9e-4, 2e-6, "orbit",
     4, 6.0, 0.02),
    ("direct replay", "rtol=1e-08", "orbit N=4 H=6", 7.0, 3e-7, "orbit", 4, 6.0, 0.02),
    ("ensemble", "n=24", "startup N=2 H=4", 0.05, 0.08, "ensemble", 2, 4.0, math.nan),
    ("ensemble", "n=40", "startup N=2 H=4", 0.1, 0.05, "ensemble", 2, 4.0, math.nan),
    ("ensemble", "n=20000", "startup N=2 H=4", 20.0, 1e-3, "ensemble", 2, 4.0, math.nan),
]


@pytest.fixture
def app_speed_data(speed_data):
    """The synthetic rows installed as the data the tolerance lookups read."""
    return speed_data(SPEED_ROWS)


def test_tolerance_picks_the_orbit_rtol(system, app_speed_data):
    control = tolerance.ToleranceControl()
    view = orbit.OrbitExplorer([system])
    link = tolerance.link(control, view)
    assert view.rtol == tolerance.DEFAULT_RTOL and not link.line.visible
    control.text = "1e-4"
    pick = lookup.pick_orbit(1e-4)
    assert pick["source"] == "table" and view.rtol == pick["rtol"] == 1e-6
    assert view._shown[6] == pick["rtol"] and "rtol 1e-6," not in link.line.object
    assert "rtol 1e-6  \n" in view.summary.object   # written as the banner writes it
    assert link.line.visible and link.line.alert_type == "info"
    assert link.line.object.startswith("tolerance 1e-4 → picked rtol=1e-6 (table, measured "
                                       "error 5e-6, cost 0.7 ms): ")
    assert pick["reason"] in link.line.object
    control.text = "1e-6"  # only the direct engine meets it: the finest table rtol, said so
    assert lookup.pick_orbit(1e-6)["source"] == "direct" and view.rtol == 1e-9
    assert "direct engine" in link.line.object and "rtol=1e-9" in link.line.object
    assert link.line.alert_type == "warning"
    for text, message in (("1e-30", "no measured orbit source/tolerance meets tolerance 1e-30"),
                          ("abc", "tolerance must be a number > 0, got 'abc'")):
        control.text = text
        assert view.rtol == tolerance.DEFAULT_RTOL and view.orbit is not None
        assert link.line.visible and link.line.object.startswith(message), link.line.object
        assert link.line.alert_type == "warning"
    control.text = "off"
    assert view.rtol == tolerance.DEFAULT_RTOL and not link.line.visible


def test_tolerance_picks_the_ensemble_size(system, app_speed_data):
    n, h = system
    control = tolerance.ToleranceControl("0.06")
    views = [ensembles.StressDecay([system]), ensembles.PeriodDistribution([system]),
             ensembles.ConfinementSummary([system])]
    links = [tolerance.link(control, v) for v in views]  # one control shared by three views
    pick = lookup.pick_ensemble(0.06)
    for view, link in zip(views, links, strict=True):
        assert view.size == pick["trajectories"] == 40 and 40 in view.param.size.objects
        assert link.line.object.startswith("tolerance 0.06 → picked 40 trajectories "
                                           "(measured error 0.05, cost 100 ms): ")
        assert pick["reason"] in link.line.object
    assert views[0].result.info["trajectories"] == 40  # the ensemble shown is the picked one
    views[0].size = data.ENSEMBLE_SIZES[0]   # a size chosen by hand
    assert "by hand" in links[0].line.object and links[0].line.alert_type == "warning"
    control.text = "1e-30"
    for link in links:
        assert link.line.object.startswith("no measured ensemble size meets tolerance 1e-30")
        assert link.line.visible and link.line.alert_type == "warning"
    assert views[1].size == 40  # not applied: the size stays
    capped = tolerance.ensemble_setting("2e-3", 10000)
    assert capped["value"] == 10000 and not capped["ok"]
    assert "picked 20000 trajectories" in capped["text"] and "capped at 10000" in capped["text"]
    assert tolerance.ensemble_setting("off", 10000) == {"value": None, "text": "", "ok": True}
    assert data.cached_ensemble(n, h, 40, 0) is not None


def test_brownian_view_frames_and_plots():
    from chainslit.app import brownian as bview

    found = bview.brownian_systems()
    if not found:
        pytest.skip("no mobility tables")
    n, h = found[0]
    res = bview.run(n, h, 10.0, 64, 0, progress=None)
    assert bview.run(n, h, 10.0, 64, 0) is res          # cached once per process
    frame = bview.transient_frame(res)
    assert {"t", "total_Sxy", "total_Sxy_se", "brownian_S1"} <= set(frame.columns)
    assert np.isfinite(frame["total_Sxy"]).all()
    dist = bview.distribution_frame(res)
    assert dist["height_density"].sum() * (dist["x_over_H"].iloc[1] - dist["x_over_H"].iloc[0]) \
        == pytest.approx(1.0)
    _rendered(bview.transient_plot(frame, "Sxy", "γ̇t"))
    _rendered(bview.distribution_plot(dist, "height"))
    _rendered(bview.distribution_plot(dist, "orientation"))
    assert np.nanmax(dist["pxpy"]) > 0.0          # shear aligns the chains: p_x p_y > 0
    view = bview.BrownianView()
    view.on_show()
    assert view.system in found
    view._show((n, h, 10.0, 64, 0, "simple shear"), res)
    assert "total" in view.summary.object and "rejected wall steps" in view.summary.object
    assert "flow-rate change" not in view.summary.object


def test_confinement_figures_follow_the_data_one_colour_per_n():
    """The confinement view sends each finished group of systems to the figures it already
    has (chainslit.app.confinementplots): markers, lines and error bars per N, one colour
    per N, the x axis over every system of the summary and the y range over the data."""
    cols = ["N", "H", "H_over_N", "kept", "sphere_mean", "Sxy_t0", "Sxy_long", "eq20_short",
            "eq20_short_se", "eq20_long", "eq20_long_se", "N1_amplitude", "N2_amplitude"]
    chains = [(2, 4.0), (2, 8.0), (3, 6.0)]

    def frame(rows):
        return pd.DataFrame([dict.fromkeys(cols, 0.0) | {
            "N": n, "H": h, "H_over_N": h / n, "eq20_short": v, "eq20_long": v / 2,
            "eq20_short_se": 0.1, "N1_amplitude": v, "N2_amplitude": v} for n, h, v in rows],
            columns=cols)

    figs = ConfinementFigures()
    figs.update(frame([(2, 4.0, 1.0)]), chains)
    short, n1, _ = figs.figures
    assert (short.x_range.start, short.x_range.end) == pytest.approx((2.0 / 1.15, 4.0 * 1.15))
    assert short.y_range.start < 0.5 and short.y_range.end > 1.0 + 0.1   # t = 0 bar shown
    figs.update(frame([(2, 4.0, 1.0), (2, 8.0, 100.0), (3, 6.0, 50.0)]), chains)
    assert n1.y_range.end > 100.0 > 1.0 < short.y_range.end     # followed the new rows
    src = figs.sources[0]
    assert len(src["solid"].data["xs"]) == 2 and len(src["dashed"].data["xs"]) == 2  # per N
    colours = dict(zip(src["marks"].data["label"], src["marks"].data["color"], strict=True))
    assert colours["N=2 t = 0"] == colours["N=2 long time"] != colours["N=3 t = 0"]
    assert sorted(set(src["marks"].data["fill"])) == [0.0, 1.0]  # long time: open markers
    assert len(src["bars"].data["x0"]) == 6              # one error bar per point of Fig. 18
