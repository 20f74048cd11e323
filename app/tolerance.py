"""The dashboard's tolerance control (``chainslit serve --tolerance TOL``).

One :class:`ToleranceControl` per session holds the text of one widget shared
by every view: ``off`` or a tolerance > 0 on the measured error.  Each view it
applies to gets a link that turns the tolerance into the view's setting with
the lookups of ``chainslit orbit|rheology --tolerance`` (chainslit.measure.lookup) and
shows one line saying what it picked and why:

* the orbit explorer integrates with the rtol of :func:`chainslit.measure.lookup.pick_orbit`.
  The dashboard replays tables only; when the pick is the direct engine, the
  view uses the finest measured table rtol and says that it does not meet the
  tolerance;
* the ensemble views (period distribution, stress decay, confinement summary)
  use the ensemble size of :func:`chainslit.measure.lookup.pick_ensemble`, capped at the
  largest size the view offers.

The lookups read the measured rows (``engine/measure/data/speed_accuracy.csv``); the
errors are those of the measured scene, which the line names.  A tolerance
that does not parse, or that no measured setting meets, shows the lookup's
message in the line and leaves the view at its default.  Nothing here raises.
"""
import math

import panel as pn
import param

from chainslit.measure import lookup
from chainslit.measure.speeddata import read_csv

PRESETS = ("off", "1e-2", "1e-3", "1e-4", "1e-5", "1e-6", "1e-7", "1e-8")
"""Values offered by the widget (any other number > 0 may be typed)."""

DEFAULT_RTOL = 1e-8
"""rtol of the orbit explorer with the tolerance off (``chainslit.replay``'s default)."""


def fmt(value, digits=2):
    """A number short: ``1e-4``, ``2.8e-7``, ``0.034``, ``300``."""
    value = float(value)
    if value == 0 or not math.isfinite(value) or 1e-3 <= abs(value) < 1e4:
        return f"{float(f'{value:.{digits}g}'):g}"
    mantissa, exponent = f"{value:.{digits - 1}e}".split("e")
    if "." in mantissa:
        mantissa = mantissa.rstrip("0").rstrip(".")
    return f"{mantissa}e{int(exponent)}"


def _cost(seconds):
    return f"{fmt(1e3 * seconds)} ms" if seconds < 1 else f"{fmt(seconds)} s"


def _message(exc):
    """A lookup's error in the dashboard's words (the widget, not the --tolerance flag)."""
    return " ".join(str(exc).replace("--tolerance", "tolerance").split())


def read(text):
    """The tolerance of a widget text: None for ``off`` (or empty), else a float > 0.

    Raises
    ------
    ValueError
        Naming ``--tolerance`` when the text is not a finite number > 0.
    """
    if text is None or str(text).strip().lower() in ("", "off", "none"):
        return None
    return lookup.check_tolerance(str(text).strip())


class Setting(dict):
    """What a tolerance sets in one view: ``value`` (None: the view's default),
    ``text`` (the line to show) and ``ok`` (whether the tolerance is met)."""


def finest_table_orbit(path=None):
    """The measured table replay of smallest rtol, with the error that
    :func:`chainslit.measure.lookup.pick_orbit` gives it.

    As in ``chainslit.measure.lookup.pick_orbit``: the integration error against
    rtol = 1e-12 plus the measured table interpolation error.
    """
    rows = [r for r in read_csv(path) if r["kind"] == "orbit"]
    interp = next((r["error"] for r in rows if r["method"] == "table interpolation"), 0.0)
    table = [dict(r, rtol=float(r["setting"].split("=", 1)[1]))
             for r in rows if r["method"] == "table replay"]
    if not table:
        raise ValueError("the speed-accuracy data holds no table replay measurements")
    best = min(table, key=lambda r: r["rtol"])
    best["error"] += interp
    return best


def orbit_setting(text, path=None):
    """The orbit explorer's rtol for a tolerance text (see the module docstring).

    Returns
    -------
    Setting with ``value`` the rtol (None when off or not applicable).
    """
    try:
        tol = read(text)
        if tol is None:
            return Setting(value=None, text="", ok=True)
        pick = lookup.pick_orbit(tol, path)
        where = "table" if pick["source"] == "table" else "direct engine"
        head = (f"tolerance {fmt(tol)} → picked rtol={fmt(pick['rtol'])} ({where}, measured "
                f"error {fmt(pick['error'])}, cost {_cost(pick['cost_s'])})")
        if pick["source"] == "table":
            return Setting(value=pick["rtol"], text=f"{head}: {pick['reason']}", ok=True)
        fine = finest_table_orbit(path)
        return Setting(value=fine["rtol"], ok=False, text=(
            f"{head}: the tolerance needs the direct engine, and this view replays tables "
            f"only: using the finest measured table rtol={fmt(fine['rtol'])} (measured error "
            f"{fmt(fine['error'])}, cost {_cost(fine['cost_s'])}), which does not meet it; "
            "use `chainslit orbit --tolerance` for the direct engine"))
    except (ValueError, FileNotFoundError) as exc:
        return Setting(value=None, ok=False, text=(
            f"{_message(exc)}; tolerance not applied: rtol={fmt(DEFAULT_RTOL)}"))


def ensemble_setting(text, limit, path=None):
    """The ensemble size of a view for a tolerance text, capped at ``limit``.

    Returns
    -------
    Setting with ``value`` the number of trajectories (None when off or not
    applicable).
    """
    try:
        tol = read(text)
        if tol is None:
            return Setting(value=None, text="", ok=True)
        pick = lookup.pick_ensemble(tol, path)
        size = pick["trajectories"]
        head = (f"tolerance {fmt(tol)} → picked {size} trajectories (measured error "
                f"{fmt(pick['error'])}, cost {_cost(pick['cost_s'])})")
        if size <= limit:
            return Setting(value=size, text=f"{head}: {pick['reason']}", ok=True)
        return Setting(value=int(limit), ok=False, text=(
            f"{head}: {pick['reason']}; capped at {int(limit)} trajectories, the most this "
            "view computes, so the tolerance is not met"))
    except (ValueError, FileNotFoundError) as exc:
        return Setting(value=None, ok=False,
                       text=f"{_message(exc)}; tolerance not applied")


class ToleranceControl(param.Parameterized):
    """The session's tolerance, shared by the views (``off`` or a number > 0)."""

    text = param.String("off", label="tolerance (measured error)",
                        doc="off, or the largest measured error allowed, e.g. 1e-4")

    def __init__(self, initial=None, **params):
        if initial is not None:
            params.setdefault("text", fmt(initial, 6) if isinstance(initial, (int, float))
                              else str(initial))
        super().__init__(**params)

    def widget(self):
        """The shared input: presets offered, any number accepted."""
        return pn.widgets.AutocompleteInput.from_param(
            self.param.text, options=list(PRESETS), restrict=False, min_characters=0,
            case_sensitive=False, width=220)

    def panel(self):
        """The widget with a line saying what it does."""
        return pn.Row(self.widget(), pn.pane.Markdown(
            "Tolerance on the error measured by `chainslit bench` (engine/measure/data/"
            "speed_accuracy.csv): the orbit explorer picks the integrator rtol, the ensemble "
            "views the number of trajectories, each the cheapest measured one that meets it.",
            width=700))


class _Link:
    """Applies a :class:`ToleranceControl` to one view; ``line`` shows the result."""

    def __init__(self, control, view):
        self.control, self.view = control, view
        self.line = pn.pane.Alert("", alert_type="info", visible=False, margin=(0, 10),
                                  sizing_mode="stretch_width")
        control.param.watch(self.apply, "text")
        self.apply()

    def show(self, text, ok):
        """Show one line (hidden when empty)."""
        self.line.object = text
        self.line.alert_type = "info" if ok else "warning"
        self.line.visible = bool(text)


class OrbitLink(_Link):
    """The orbit explorer's rtol from :func:`orbit_setting`."""

    def apply(self, *events):
        """Set the view's rtol from the control (errors become the line)."""
        setting = orbit_setting(self.control.text)
        self.view.rtol = DEFAULT_RTOL if setting["value"] is None else setting["value"]
        self.show(setting["text"], setting["ok"])


class EnsembleLink(_Link):
    """An ensemble view's size from :func:`ensemble_setting`.

    A picked size the view does not offer is added to its choices; the
    largest size it offers is the cap.  Changing the size by hand afterwards
    is allowed, and the line then says the tolerance no longer applies.
    """

    def __init__(self, control, view):
        self.sizes = list(view.param.size.objects)
        self.applied = self.setting = None
        super().__init__(control, view)
        view.param.watch(self._size_changed, "size")

    def apply(self, *events):
        """Set the view's ensemble size from the control (errors become the line)."""
        self.setting = setting = ensemble_setting(self.control.text, max(self.sizes))
        self.applied = setting["value"]
        self.show(setting["text"], setting["ok"])
        if setting["value"] is not None:
            self.view.param.size.objects = sorted(set(self.sizes) | {setting["value"]})
            self.view.size = setting["value"]

    def _size_changed(self, event):
        if self.applied is not None and event.new != self.applied:
            self.show(f"{self.setting['text']} — trajectories set to {event.new} by hand: "
                      "the tolerance no longer applies", False)
        elif self.setting is not None and self.applied is not None:
            self.show(self.setting["text"], self.setting["ok"])


def link(control, view):
    """The link of a view (:class:`OrbitLink`, :class:`EnsembleLink`), or None."""
    if "rtol" in view.param:
        return OrbitLink(control, view)
    if "size" in view.param:
        return EnsembleLink(control, view)
    return None
