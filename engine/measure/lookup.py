"""Tolerance-driven selection: a lookup in the measured speed-accuracy rows.

``--tolerance TOL`` (CLI and dashboard) takes the cheapest measured row whose
measured error is <= TOL (:mod:`chainslit.measure.speeddata`, default the committed
:data:`~chainslit.measure.speeddata.DATA_FILE`); nothing is extrapolated beyond the
measured rows.
"""
import math

from chainslit.measure.speeddata import read_csv


class Choice(dict):
    """The picked row plus ``reason`` (one line saying what was measured)."""


def check_tolerance(tol):
    """``tol`` as a float, or ValueError naming --tolerance."""
    try:
        val = float(tol)
    except (TypeError, ValueError):
        raise ValueError(f"--tolerance must be a number > 0, got {tol!r}") from None
    if not (math.isfinite(val) and val > 0):
        raise ValueError(f"--tolerance must be a finite number > 0, got {tol!r}")
    return val


def _cheapest(rows, tol, what):
    """The cheapest row with error <= tol, or ValueError listing the best measured."""
    ok = [r for r in rows if math.isfinite(r["error"]) and r["error"] <= tol]
    if not ok:
        best = min(rows, key=lambda r: r["error"])
        raise ValueError(f"no measured {what} meets --tolerance {tol:g}: the smallest measured "
                         f"error is {best['error']:.2g} ({best['method']} {best['setting']}, "
                         f"{best['scene']})")
    pick = Choice(min(ok, key=lambda r: r["cost_s"]))
    pick["reason"] = (f"cheapest measured {what} with error <= {tol:g}: measured error "
                      f"{pick['error']:.2g} at {_cost_text(pick['cost_s'])} on "
                      f"'{pick['scene']}'")
    return pick


def _cost_text(seconds):
    """Cost in ms or s."""
    return f"{1e3 * seconds:.3g} ms" if seconds < 1 else f"{seconds:.3g} s"


def nearest_scene(rows, n, h, gap):
    """The measured model scene nearest to (n, h, gap) in log distance, same sphere/chain class."""
    scenes = {}
    for r in rows:
        if r["kind"] == "model" and (r["n"] == 1) == (n == 1):
            scenes[r["scene"]] = (r["n"], r["h"], r["gap"])
    if not scenes:
        raise ValueError(f"no measured model scene for {'a sphere' if n == 1 else 'a chain'}")

    def dist(v):
        vn, vh, vg = v
        hh = h if math.isfinite(h) else 1e6
        gg = gap if math.isfinite(gap) else 1e6
        return (abs(math.log(n / vn)) + abs(math.log(hh / vh))
                + 0.5 * abs(math.log(max(gg, 1e-12) / max(vg, 1e-12))))

    return min(scenes, key=lambda s: dist(scenes[s]))


def pick_model(tol, n, h, x, p, path=None):
    """Cheapest registry model whose measured error on the nearest scene meets ``tol``.

    A converged table of exactly (n, h) (a "certified" row) competes too:
    ``method`` is then "converged table".

    Returns
    -------
    Choice with ``method`` (the model name, or "converged table"), ``options`` (its
    model options, e.g. {"L": 3} for a measured multipole order), ``error``,
    ``cost_s``, ``scene``, ``reason``.
    """
    from chainslit.chain.geometry import sphere_gaps

    tol = check_tolerance(tol)
    rows = read_csv(path)
    if math.isfinite(h):
        lo, up = sphere_gaps(n, h, x, p)
        gap = float(min(lo.min(), up.min()))
    else:
        gap = math.inf
    scene = nearest_scene(rows, n, h, gap)
    cand = [r for r in rows if r["kind"] == "model" and r["scene"] == scene]
    # a converged table of exactly this (n, h): its certificate covers every configuration
    cand += [r for r in rows if r["kind"] == "certified" and r["n"] == n
             and math.isclose(r["h"], h, rel_tol=1e-9)]
    pick = _cheapest(cand, tol, f"model for the scene class of '{scene}'")
    if pick["kind"] == "certified":
        pick["options"] = {}
        pick["reason"] += "; the error is the table's certificate (chainslit.tables.converged)"
        return pick
    pick["options"] = ({"L": int(pick["setting"].split("=", 1)[1])}
                       if pick["setting"].startswith("L=") else {})
    pick["reason"] += "; errors are against slit-multipole at a high order L (chainslit.measure.bench)"
    return pick


def pick_orbit(tol, path=None):
    """Cheapest measured (source, rtol) whose error on the period meets ``tol``.

    A table replay's error is its integration error against rtol = 1e-12 plus,
    when the data holds it, the table's interpolation error measured against
    the direct engine.

    Returns
    -------
    Choice with ``source`` ('table' or 'direct') and ``rtol`` added.
    """
    tol = check_tolerance(tol)
    rows = [dict(r) for r in read_csv(path) if r["kind"] == "orbit"]
    if not rows:
        raise ValueError("the speed-accuracy data holds no orbit measurements")
    interp = next((r["error"] for r in rows if r["method"] == "table interpolation"), 0.0)
    cand = []
    for r in rows:
        if r["method"] == "table replay":
            r["error"] = r["error"] + interp
            r["source"] = "table"
        elif r["method"] == "direct replay":
            r["source"] = "direct"
        else:
            continue
        r["rtol"] = float(r["setting"].split("=", 1)[1])
        cand.append(r)
    pick = _cheapest(cand, tol, "orbit source/tolerance")
    pick["reason"] += (" (integration error vs rtol=1e-12" +
                       (f" + table interpolation error {interp:.2g} vs direct)" if interp else ")"))
    return pick


def pick_ensemble(tol, path=None):
    """Smallest measured ensemble whose standard error of <S_xy>(0)/S_INF meets ``tol``.

    Returns
    -------
    Choice with ``trajectories`` added.
    """
    tol = check_tolerance(tol)
    rows = [r for r in read_csv(path) if r["kind"] == "ensemble"]
    if not rows:
        raise ValueError("the speed-accuracy data holds no ensemble measurements")
    pick = _cheapest(rows, tol, "ensemble size")
    pick["trajectories"] = int(pick["setting"].split("=", 1)[1])
    pick["reason"] += " (standard error of <S_xy>(0)/S_INF)"
    return pick
