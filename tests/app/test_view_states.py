"""Dashboard views without a browser, states reported by users: a valid H/d after an
invalid one, changing N, out-of-range calculator and Brownian inputs, error scenes quoted
for the wrong chain, a stale status beside an error, and the colour of the table explorer's
excluded regions.  (The browser-side checks are in test_browser_states.py.)"""
import asyncio
import re

import numpy as np
import pytest

pytest.importorskip("panel")
hv = pytest.importorskip("holoviews")

from chainslit.app import (  # noqa: E402
    brownian,
    calculator,
    data,
    ensembles,
    explore,
    orbit,
    plots,
)


@pytest.fixture(scope="module")
def shipped():
    found = data.systems()
    if not {(2, 4.0), (3, 3.6), (4, 3.0)} <= set(found):
        pytest.skip("the shipped N=2 H/d=4, N=3 H/d=3.6 and N=4 H/d=3 tables are missing")
    return found


def test_valid_h_after_an_invalid_one_recovers(shipped):
    view = orbit.OrbitExplorer(shipped)
    maps = explore.TableExplorer(shipped)
    for bad in ("0.5", "abc", ""):
        for v in (view, maps):
            v.h_text = bad
        assert view.orbit is None and f"got {bad!r}" in view.summary.object
        assert not maps.maps.visible and f"got {bad!r}" in maps.stale.object
        for v in (view, maps):
            v.h_text = "4"                  # the H/d of before: the same validated h
            assert "H/d must" not in v.table_note.object
        assert view.orbit is not None and "No orbit shown" not in view.summary.object
        assert all(p.visible for p in view._curves.panes + view._views.panes)
        assert not any(b.disabled for b in view.downloads)
        assert maps.maps.visible and maps.stale.object == ""


def test_changing_n_keeps_a_sensible_h(shipped):
    view = orbit.OrbitExplorer(shipped)
    view._h_input.get_root()      # a Bokeh model: Panel empties the box with no options
    view.n = 8                    # nothing tabulated for N = 8: the H/d stays, a build offered
    assert view.h_text == "4" and view._h_input.value == "4" and view._h_input.options
    assert "No table for N=8, H/d=4" in view.table_note.object and view.build_button.visible
    assert "got ''" not in view.summary.object
    view.n = 2
    assert view.h_text == "4" and view.orbit is not None
    assert "4" in view._h_input.options and "8" in view._h_input.options
    view.h_text = "abc"           # an invalid H/d: the tabulated one of N = 3 nearest to 4
    view.n = 3
    assert view.h_text == "3.6" and view._h_input.value == "3.6"
    assert view.orbit is not None and "N=3, H/d=3.6" in view.summary.object
    view.h_text = "0.9"
    view.n = 8                    # nothing tabulated: the last valid H/d
    assert view.h_text == "3.6" and "No table for N=8, H/d=3.6" in view.table_note.object


def test_calculator_refuses_every_out_of_range_input():
    view = calculator.Calculator()
    good = {"x": 2.0, "theta": 80.0, "phi": 90.0, "model": "slit-fts", "order": 4}
    for name, value, message in (
            ("theta", 200.0, "θ: must be a number in 0–180°, got 200"),
            ("theta", -1.0, "θ: must be a number in 0–180°, got -1"),
            ("phi", 361.0, "φ: must be a number in 0–360°, got 361"),
            ("theta", None, "θ: must be a number in 0–180°, got nothing"),
            ("x", None, "x: must be a number, got nothing"),
            ("order", 13, "L: the multipole order must be an integer 2–12, got 13"),
            ("order", 1, "L: the multipole order must be an integer 2–12, got 1")):
        view.param.update(**good)
        setattr(view, name, value)       # accepted as typed, never replaced by the old one
        if name == "order":
            view.model = "slit-multipole"
        assert getattr(view, name) == value
        assert message in view.summary.object and "not computed" in view.summary.object
        asyncio.run(view._compute())
        assert view.summary.object == f"**No result**: {message}" and view.frame is None
    view.param.update(**good)
    view.order = 50                      # L is not used by slit-fts
    asyncio.run(view._compute())
    assert view.frame is not None and "this call took" in view.summary.object


def test_calculator_quotes_errors_only_for_the_n_measured():
    assert calculator.measured_error(1, 2.4, "slit-multipole", 10)["scene"].startswith("sphere")
    assert calculator.measured_error(2, 4.0, "slit-multipole", 10) is None   # spheres only
    assert calculator.measured_error(3, 4.5, "slit-fts") is None   # measured on N = 2, 5, 8
    assert calculator.measured_error(5, 6.0, "slit-fts")["scene"] == "N=5 H=7 centre"
    assert calculator.measured_error(8, 100.0, "free")["scene"] == "N=8 H=9 centre"
    view = calculator.Calculator(n=3, h_text="4.5")
    view._show(calculator.check_inputs(3, "4.5", 2.25, 80.0, 90.0, "slit-fts", 4),
               calculator.response_frame(3, 4.5, 2.25, 80.0, 90.0, "free")[0], 1e-3)
    assert "no benchmark measurement of slit-fts on N = 3" in view.summary.object
    assert "scene" not in view.summary.object


def test_brownian_refuses_a_negative_seed():
    view = brownian.BrownianView()
    view.load()
    if not view.systems:
        pytest.skip("no mobility tables")
    view.seed = -1
    assert view.seed == -1
    assert "Not run: seed must be an integer >= 0, got -1" in view.status.object
    asyncio.run(view._run())             # refused before anything runs
    assert view.result is None and "got -1" in view.status.object
    assert view.progress.styles == {"visibility": "hidden"} and not view.run_button.disabled
    view.seed = 3
    assert "got -1" not in view.status.object


def test_brownian_in_poiseuille_flow_builds_its_table_then_runs():
    """The Brownian view in plane Poiseuille flow: with no table holding that drive, Run
    builds the app's coarse two-drive table first, then runs in the flow; the summary gives
    the flow-rate change, the mean axial velocity and the dispersion."""
    from chainslit.app import builds

    view = brownian.BrownianView()
    view.load()
    system = (1, 2.4)
    if system not in view.systems:
        pytest.skip("no mobility table for a sphere at H = 2.4 d")
    view.system, view.chains, view.pe = system, 250, 10.0
    view.flow = "plane Poiseuille"
    before = data.find_table(*system, data.BOTH_DRIVES)
    asyncio.run(view._run())
    assert view.result is not None, view.status.object
    assert view.result.info["flow"]["flow"] == "PlanePoiseuille"
    assert "flow-rate change" in view.summary.object
    speed = float(re.search(r"mean axial velocity\*\* (\S+) γ̇_w d", view.summary.object)
                  .group(1))
    assert 0.0 < speed < 2.4 / 4          # below the centreline velocity wall rate H / 4
    assert data.find_table(*system, data.BOTH_DRIVES) is not None
    if before is None:
        assert builds.current(*system, "coarse").state == "done"
    view.flow = "simple shear"
    assert "press **Run** for the new settings" in view.status.object


def test_error_clears_the_ensemble_status(shipped):
    view = ensembles.StressDecay(shipped, size=data.ENSEMBLE_SIZES[0])
    assert view.result is not None
    assert view.runner.status.object.startswith(("computed in", "from the cache"))
    view.seed_text = "-3"
    assert "seed must be an integer >= 0, got '-3'" in view.summary.object
    assert view.runner.status.object == ""
    view.seed_text = "0"
    assert view.runner.status.object == "from the cache" and view.result is not None
    view.h_text = "0.5"
    assert "got '0.5'" in view.summary.object and view.runner.status.object == ""


def test_excluded_regions_are_drawn_in_the_legend_colour(shipped):
    tab = data.table(4, 3.0)             # jammed: the table stops at p_x = 2/3
    angles = data.angle_frame(tab, 1.5, "S_xy", ntheta=13, nphi=25)
    funcs = data.function_frame(tab, "s12")
    assert angles["value"].isna().any()
    _, _, image = plots.resample_nodes(funcs["c"].to_numpy().reshape(-1, tab.grid.n_tilt)[0],
                                       np.log10(funcs["eps"].to_numpy()).reshape(
                                           -1, tab.grid.n_tilt),
                                       funcs["value"].to_numpy().reshape(-1, tab.grid.n_tilt))
    assert np.isnan(image).any()         # the function map has excluded regions too
    legend = re.search(r"background:\s*(#[0-9a-fA-F]{6})", explore.UNREACHABLE).group(1)
    assert "grey" in explore.UNREACHABLE and legend.lower() == "#dddddd"
    for element in (plots.angle_map(angles, "S_xy"),
                    plots.function_map(funcs, "s12", log_gap=True),
                    plots.function_map(funcs, "s12", log_gap=False)):
        mappers = [r.glyph.color_mapper for r in hv.render(element).renderers
                   if hasattr(r.glyph, "color_mapper")]
        assert mappers and all(m.nan_color.lower() == legend.lower() for m in mappers)


def test_orbit_and_stress_views_in_poiseuille_flow(shipped, tmp_path, monkeypatch):
    """The flow choice: plane Poiseuille needs a table holding its drive. Without one the view
    says so and offers the build (the app builds both drives); with one it replays the orbit
    in Poiseuille flow (the chain is carried downstream at less than the centreline
    velocity), and back in shear it uses the shipped table again."""
    from chainslit.tables.build import build_table

    monkeypatch.setenv("CHAINSLIT_TABLES", str(tmp_path))
    data._TABLES.clear()
    view = orbit.OrbitExplorer(shipped)
    assert view.orbit is not None and view.flow == "simple shear"
    view.flow = "plane Poiseuille"
    assert view.orbit is None and view.build_button.visible
    assert "No table holding the Poiseuille drive for N=2, H/d=4" in view.table_note.object
    build_table(2, 4.0, "slit-fts", resolution="coarse", out=tmp_path, scheduler="serial",
                check_samples=0, progress=False, drives=("shear", "poiseuille"))
    data._TABLES.clear()
    view.table_changed()
    assert view.orbit is not None and not view.build_button.visible
    drift = float(re.search(r"mean axial velocity (\S+) γ̇d", view.summary.object).group(1))
    assert 0.0 < drift < 4.0 / 4.0          # v_max = wall rate H / 4 = 1
    view.flow = "simple shear"
    assert view.orbit is not None and "plane Poiseuille" not in view.summary.object
    assert "converged" in view.table_note.object or "slit-fts" in view.table_note.object
    # the stress decay in Poiseuille flow: the flow-rate change in place of <S_xy>
    stress = ensembles.StressDecay(shipped, size=data.ENSEMBLE_SIZES[0])
    assert stress.result is not None
    stress.flow = "plane Poiseuille"
    assert stress.result is not None and "flow-rate change" in stress.summary.object
    frame = stress.frame()
    assert frame["dQ"].iloc[0] < -3 * frame["dQ_se"].iloc[0]     # the chains slow the flow
    stress.flow = "simple shear"
    assert "flow-rate change" not in stress.summary.object
    data._TABLES.clear()


def test_orbit_explorer_contact_switch(shipped):
    """A hard core in the Orbit explorer: the orbit's gap stays at or above delta, the samples
    where the contact force acts are in the frame (red on the gap panel) and the summary
    says how long and how hard it acts; a system without a mobility table says so; back to
    none, the contact line goes."""
    view = orbit.OrbitExplorer(shipped)
    view.n, view.h_text = 3, "4.5"
    view.param.update(x0=0.8, theta0=85.0, phi0=80.0, periods=1.0)
    assert view.orbit is not None and view.orbit.eps_min < 1e-3
    view.contact = "hard core, δ = 1e-3 d"
    assert view.orbit is not None, view.summary.object
    assert view.orbit.eps_min > 1e-3 * (1 - 1e-5)
    frame = view.orbit_frame()
    assert (frame["contact_force"] > 0).any() and (frame["contact_force"] == 0).any()
    assert "**contact** hard core, δ = 1e-3 d: acts" in view.summary.object
    assert len(view._curves.contact.data["t"]) == int((frame["contact_force"] > 0).sum())
    view.n, view.h_text = 2, "2.2"
    assert view.orbit is None and "mobility table" in view.summary.object
    view.contact = "none"
    assert view.orbit is not None and "**contact**" not in view.summary.object
