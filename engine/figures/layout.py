"""Checks of a drawn figure against the project's print rules (:mod:`.style`).

:func:`problems` draws the figure (Agg, no file) and returns one line per rule broken:

- the width is one column (:data:`SINGLE`) or two (:data:`DOUBLE`);
- every piece of text is at least :data:`MIN_PT` points and inside the figure;
- no legend and no note (``ax.text``/``ax.annotate``) covers plotted data of any panel: the
  data are the vertices of the lines drawn in data coordinates (densified along each segment
  to every two pixels, so a straight segment through a legend counts), the markers of
  scatters and the ends of error bars, all clipped to their panel;
- every panel with data has an x and a y label (its own or a label on the panel it shares
  that axis with).

Reference lines (``axhline``, ``axvline``: not in data coordinates) and drawings (panels with
the axis switched off, e.g. the geometry sketch, whose labels name what they sit on) are not
data for this check.
"""
import itertools

import numpy as np

SINGLE = 3.4
"""Width of a one-column figure (inches)."""
DOUBLE = 7.0
"""Width of a two-column figure (inches)."""
MIN_PT = 7.0
"""Smallest text size at print size (points)."""


def _densify(xy, step=2.0):
    """Points every ``step`` pixels along the polyline ``xy`` (display coordinates)."""
    xy = xy[np.all(np.isfinite(xy), axis=1)]
    if len(xy) < 2:
        return xy
    out = [xy[:1]]
    for a, b in itertools.pairwise(xy):
        k = int(min(np.hypot(*(b - a)) / step, 2000))
        if k > 1:
            out.append(a + (b - a) * (np.arange(1, k + 1)[:, None] / k))
        else:
            out.append(b[None])
    return np.concatenate(out)


def data_points(ax):
    """Display coordinates of the data plotted in ``ax`` (inside the panel only)."""
    from matplotlib.collections import LineCollection, PathCollection

    pts = []
    for line in ax.get_lines():
        if not line.get_visible() or line.get_transform() != ax.transData:
            continue
        xy = line.get_xydata()
        if len(xy) == 0:
            continue
        disp = ax.transData.transform(np.asarray(xy, float))
        pts.append(_densify(disp) if line.get_linestyle() not in ("None", "", " ") else disp)
    for coll in ax.collections:
        if not coll.get_visible():
            continue
        if isinstance(coll, PathCollection):
            off = coll.get_offsets()
            if len(off):
                pts.append(coll.get_offset_transform().transform(np.asarray(off, float)))
        elif isinstance(coll, LineCollection) and coll.get_transform() == ax.transData:
            for seg in coll.get_segments():
                if len(seg):
                    pts.append(ax.transData.transform(np.asarray(seg, float)))
    if not pts:
        return np.zeros((0, 2))
    pts = np.concatenate(pts)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    box = ax.get_window_extent()
    inside = ((pts[:, 0] >= box.x0) & (pts[:, 0] <= box.x1) & (pts[:, 1] >= box.y0)
              & (pts[:, 1] <= box.y1))
    return pts[inside]


def _covered(box, pts, margin=1.0):
    return int(np.sum((pts[:, 0] > box.x0 + margin) & (pts[:, 0] < box.x1 - margin)
                      & (pts[:, 1] > box.y0 + margin) & (pts[:, 1] < box.y1 - margin)))


def _has_data(ax):
    return any(line.get_transform() == ax.transData and len(line.get_xydata())
               for line in ax.get_lines()) or any(len(c.get_offsets()) if hasattr(
                   c, "get_offsets") else 0 for c in ax.collections)


def _labelled(ax, which):
    get = "get_xlabel" if which == "x" else "get_ylabel"
    shared = ax.get_shared_x_axes() if which == "x" else ax.get_shared_y_axes()
    return any(getattr(a, get)().strip() for a in shared.get_siblings(ax))


def problems(fig):
    """The print rules ``fig`` breaks, one line each (empty: none)."""
    from matplotlib.text import Text

    out = []
    width = fig.get_size_inches()[0]
    if min(abs(width - SINGLE), abs(width - DOUBLE)) > 0.01:
        out.append(f"width {width:.2f} in is neither one column ({SINGLE} in) nor two "
                   f"({DOUBLE} in)")
    fig.draw_without_rendering()
    renderer = fig.canvas.get_renderer()
    page = fig.bbox
    ticks = {id(label) for a in fig.axes for axis in (a.xaxis, a.yaxis)
             for tick in axis.get_major_ticks() + axis.get_minor_ticks()
             for label in (tick.label1, tick.label2)}

    def outside(box):
        return box.x0 < page.x0 - 1 or box.x1 > page.x1 + 1 or box.y0 < page.y0 - 1 \
            or box.y1 > page.y1 + 1

    for a in fig.axes:   # drawn tick labels, axis labels and titles of each panel
        if a.get_visible() and outside(a.get_tightbbox(renderer)):
            out.append(f"panel {a.get_title(loc='left')[:20]!r} runs outside the figure")
    for t in fig.findobj(Text):
        text = t.get_text().strip()
        if not t.get_visible() or not text or (t.axes is not None and not t.axes.get_visible()):
            continue
        if t.get_fontsize() < MIN_PT - 1e-6:
            out.append(f"text {text[:30]!r} at {t.get_fontsize():.1f} pt < {MIN_PT} pt")
        if id(t) not in ticks and outside(t.get_window_extent(renderer)):
            out.append(f"text {text[:30]!r} runs outside the figure")
    axes = [a for a in fig.axes if a.get_visible()]
    data = [data_points(a) for a in axes]
    every = np.concatenate(data) if data else np.zeros((0, 2))
    legends = [(f"legend of panel {k}", a.get_legend()) for k, a in enumerate(axes)]
    legends += [("figure legend", lg) for lg in fig.legends]
    for what, lg in legends:
        if lg is None or not lg.get_visible():
            continue
        k = _covered(lg.get_window_extent(renderer), every)
        if k:
            out.append(f"{what} covers {k} data points")
    for j, a in enumerate(axes):
        if not a.axison:
            continue
        for t in a.texts:
            if not t.get_visible() or not t.get_text().strip():
                continue
            k = _covered(t.get_window_extent(renderer), every)
            if k:
                out.append(f"note {t.get_text().strip()[:30]!r} in panel {j} covers {k} data "
                           "points")
        if _has_data(a):
            for which in ("x", "y"):
                if not _labelled(a, which):
                    out.append(f"panel {j} ({a.get_title(loc='left')[:20]!r}) has no "
                               f"{which} label")
    return out


def legend_colours(fig):
    """(label, colour as hex) of every legend entry of ``fig`` that has a colour."""
    from matplotlib.colors import to_hex

    out = []
    legends = [a.get_legend() for a in fig.axes] + list(fig.legends)
    for lg in legends:
        if lg is None:
            continue
        for handle, text in zip(lg.legend_handles, lg.get_texts(), strict=False):
            colour = None
            for get in ("get_color", "get_facecolor", "get_edgecolor"):
                if hasattr(handle, get):
                    c = getattr(handle, get)()
                    c = c[0] if hasattr(c, "ndim") and getattr(c, "ndim", 0) == 2 and len(c) else c
                    try:
                        colour = to_hex(c)
                    except (ValueError, TypeError):
                        continue
                    break
            if colour is not None and text.get_text().strip():
                out.append((text.get_text().strip(), colour))
    return out
