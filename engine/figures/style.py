"""One style for every figure: print sizes, text sizes, one colour map per quantity, file sets.

Every figure is drawn at the size it prints at in a two-column journal: one column (3.4 in)
or two (7.0 in) wide, chosen per figure (:func:`subplots`, :func:`mosaic`); text is at least
7 pt at that size (the rules and their check: :mod:`chainslit.figures.layout`).
Colours carry meaning and keep it across figures: chain length N has a fixed qualitative
palette (:func:`colour`); the initial angle θ∥, the start height x∥, the confinement H/(Nd)
and the Péclet number each have their own sequential map keyed by the value
(:func:`theta_colour`, :func:`x_colour`, :func:`confinement_colour`, :func:`pe_colour`), so
θ∥ = 30° is the same colour wherever it appears.  Single trajectories are grey
(:data:`SAMPLE_GREYS`).

Every figure is written as a file set ``<stem>.{png,svg,csv,md}``: the PNG at :data:`DPI`
dots per inch, the SVG (vector), the plotted data as CSV and a caption in Markdown.
Before writing, :func:`chainslit.figures.layout.problems` checks the drawn figure (width,
text sizes, legends and notes clear of the data, labelled axes); what it finds is kept in
:data:`LAYOUT` and printed by ``chainslit figures``.  Units follow docs/contract.md:
lengths in d, times in 1/γ̇, stresslets over S_INF.
"""
import math
import os

from chainslit.figures.layout import DOUBLE, SINGLE, legend_colours, problems
from chainslit.figures.plotting import pyplot, write_csv

DPI = 300
"""Resolution of the PNGs (dots per inch at print size)."""

N_COLOURS = {1: "#4d4d4d", 2: "#1f77b4", 3: "#ff7f0e", 4: "#2ca02c", 5: "#d62728",
             6: "#9467bd", 7: "#8c564b", 8: "#e377c2"}
"""Colour of a chain of N spheres, the same in every figure."""
SAMPLE_GREYS = ("0.25", "0.5", "0.7")
"""Line colours of single trajectories, distinct from every colour map."""
MODEL_GREYS = {"free": "0.6", "superposition": "0.45", "slit-fts": "0.15",
               "slit-multipole": "0.4"}
"""Colours of the hydrodynamic models where a figure compares them (with line styles)."""
THETA_NODES = (0.0, 5.0, 15.0, 30.0, 45.0, 60.0, 75.0, 80.0, 85.0, 89.0, 90.0)
"""Initial angles θ∥ (deg) the figures use; the θ∥ map spaces them evenly (rank), so that
85°, 89° and 90° stay apart."""
X_NODES = (0.55, 1.0, 1.2, 1.5, 2.0, 3.0, 4.0, 5.0)
"""Start heights x∥/d the figures colour by; spaced evenly like :data:`THETA_NODES`."""
MAPS = {"theta": ("plasma", 0.0, 0.9), "x": ("cividis", 0.0, 0.8),
        "confinement": ("viridis", 0.0, 0.85), "pe": ("magma", 0.15, 0.8)}
"""Colour map and the part of it used (from, to) per quantity."""
PE_RANGE = (-1.0, 3.0)
"""log10 Pe mapped onto the Pe map's ends (Pe = 0.1 … 1000)."""

LABELS = {
    "t": r"$\dot\gamma t$",
    "T": r"$\dot\gamma T$",
    "sxy": r"$\langle S_{xy}\rangle / S_\infty$",
    "s1": r"$\langle S_1\rangle / S_\infty$",
    "s2": r"$\langle S_2\rangle / S_\infty$",
    "eps": r"$\epsilon / d$",
    "eps_min": r"$\epsilon_{\min} / d$",
    "theta": r"$\theta$ (deg)",
    "phi": r"$\varphi$ (deg)",
    "theta_par": r"$\theta_\parallel$ (deg)",
    "x_par": r"$x_\parallel / d$",
    "confinement": r"$H/(Nd)$",
}
"""Axis labels shared by the figures."""

RC = {
    "font.size": 8, "axes.titlesize": 8, "axes.labelsize": 8, "legend.fontsize": 7,
    "legend.title_fontsize": 7, "xtick.labelsize": 7, "ytick.labelsize": 7,
    "lines.linewidth": 1.0, "lines.markersize": 3, "errorbar.capsize": 1.5,
    "legend.frameon": False, "legend.handlelength": 1.6, "legend.borderaxespad": 0.3,
    "savefig.bbox": "standard", "svg.fonttype": "none", "axes.spines.top": False,
    "axes.spines.right": False, "axes.linewidth": 0.6, "xtick.major.width": 0.6,
    "ytick.major.width": 0.6, "figure.constrained_layout.use": True,
    "axes.titlelocation": "left",
}
"""The project's matplotlib settings, applied per figure by :func:`style_context`."""

LAYOUT = {}
"""stem -> the layout problems :func:`save` found in that figure (empty list: none)."""
LEGENDS = {}
"""stem -> the (label, colour) of every legend entry of that figure (:func:`save`)."""


def style_context():
    """A context in which figures are drawn in the project style (rcParams restored after)."""
    p = pyplot()
    return p.rc_context({**RC, "axes.prop_cycle": p.cycler(color=list(SAMPLE_GREYS))})


def plt():
    """pyplot (headless); draw inside :func:`style_context` for the project style."""
    return pyplot()


def _width(width):
    if width not in ("single", "double"):
        raise ValueError(f"width: 'single' or 'double', not {width!r}")
    return SINGLE if width == "single" else DOUBLE


def subplots(nrows=1, ncols=1, width="double", height=2.6, **kwargs):
    """``pyplot.subplots`` at print size: ``width`` 'single' (3.4 in) or 'double' (7 in),
    ``height`` in inches."""
    return pyplot().subplots(nrows, ncols, figsize=(_width(width), height), **kwargs)


def mosaic(layout, width="double", height=2.6, **kwargs):
    """``pyplot.subplot_mosaic`` at print size (see :func:`subplots`)."""
    return pyplot().subplot_mosaic(layout, figsize=(_width(width), height), **kwargs)


def colour(n):
    """The colour of chain length n."""
    return N_COLOURS.get(int(n), "black")


def _from_map(name, t):
    import matplotlib

    cmap, lo, hi = MAPS[name]
    t = min(max(float(t), 0.0), 1.0)
    return matplotlib.colors.to_hex(matplotlib.colormaps[cmap](lo + (hi - lo) * t))


def _rank(value, nodes):
    """Position of ``value`` among ``nodes`` in [0, 1], linear between neighbouring nodes."""
    v = float(value)
    if v <= nodes[0]:
        return 0.0
    for k in range(1, len(nodes)):
        if v <= nodes[k]:
            return (k - 1 + (v - nodes[k - 1]) / (nodes[k] - nodes[k - 1])) / (len(nodes) - 1)
    return 1.0


def theta_colour(theta_deg):
    """The colour of an initial angle θ∥ (degrees)."""
    return _from_map("theta", _rank(theta_deg, THETA_NODES))


def x_colour(x):
    """The colour of a start height x∥ (units of d)."""
    return _from_map("x", _rank(x, X_NODES))


def confinement_colour(ratio):
    """The colour of a confinement H/(Nd) (``math.inf``: free space, the map's dark end):
    linear in Nd/H from H/(Nd) = 0.75 to free space."""
    r = float(ratio)
    return _from_map("confinement", 1.0 if math.isinf(r) else 1.0 - 0.75 / max(r, 0.75))


def pe_colour(pe):
    """The colour of a Péclet number (log10 Pe from 0.1 to 1000 across the map; Pe = 0
    grey)."""
    if float(pe) <= 0.0:
        return "#8c8c8c"
    lo, hi = PE_RANGE
    return _from_map("pe", (math.log10(float(pe)) - lo) / (hi - lo))


def legend_outside(ax, **kwargs):
    """A legend to the right of the axes, clear of the data."""
    kwargs.setdefault("loc", "upper left")
    kwargs.setdefault("bbox_to_anchor", (1.02, 1.0))
    return ax.legend(**kwargs)


def legend_below(fig, ax=None, ncol=4, **kwargs):
    """One legend for the whole figure below its panels (handles from ``ax``, or ``handles=``)."""
    if ax is not None:
        kwargs.setdefault("handles", ax.get_legend_handles_labels()[0])
    return fig.legend(loc="outside lower center", ncol=ncol, **kwargs)


CLAIMS_HEADING = "**Claims of the paper, checked**"
"""The caption section holding the claims table (collected into docs/agreement.md)."""
VERDICTS = ("agrees", "agrees roughly", "differs", "not checked")
"""What a claim's check can conclude (:func:`claim`)."""


def claim(name, paper, ours, verdict):
    """One claim of the paper about a figure: ``name`` (short), ``paper`` (its words or
    value), ``ours`` (our number), ``verdict`` (one of :data:`VERDICTS`, optionally followed
    by ': why')."""
    if verdict.split(":")[0] not in VERDICTS:
        raise ValueError(f"verdict: one of {', '.join(VERDICTS)}, not {verdict!r}")
    return tuple(str(v).replace("|", "\\|").replace("\n", " ") for v in (name, paper, ours,
                                                                        verdict))


def agrees(ok, rough=False):
    """The verdict of a check that passed (``ok``) or not; ``rough``: a qualitative match."""
    return ("agrees roughly" if rough else "agrees") if ok else "differs"


def caption(number, title, shown, parameters, sources, paper, command=None, extra=(),
            claims=()):
    """The Markdown caption of paper figure ``number``.

    shown: what the panels plot; parameters: list of (name, value) including the ones we
    chose where the paper's text does not fix them; sources: tables / ensembles used;
    paper: lines comparing the paper's statements with our numbers; claims: :func:`claim`
    rows, written as a table under :data:`CLAIMS_HEADING`.
    """
    command = command or f"chainslit figures fig{number:02d} --out DIR"
    lines = [f"# Fig. {number}: {title}", "", shown, "", "**Parameters**", ""]
    lines += [f"- {k}: {v}" for k, v in parameters]
    lines += ["", f"**Command**: `{command}`", "", "**Sources**", ""]
    lines += [f"- {s}" for s in sources] or ["- none (analytic or schematic)"]
    if claims:
        lines += ["", CLAIMS_HEADING, "", "| claim | the paper | ours | verdict |",
                  "|---|---|---|---|"]
        lines += [f"| {a} | {b} | {c} | {d} |" for a, b, c, d in claims]
    lines += ["", "**The paper and ours**", ""]
    lines += [f"- {s}" for s in paper] or ["- (no quantitative statement in the paper's text)"]
    lines += list(extra)
    return "\n".join(lines) + "\n"


def with_runs(text, command, runs, not_shown=None):
    """The caption of a figure beyond the paper: ``text`` (title and what is shown, ending in
    a blank line) followed by the command, what is not shown (if anything) and one bullet per
    run of ``runs``."""
    parts = [text, f"**Command**: `{command}`\n\n"]
    if not_shown:
        parts.append(f"**Not shown**: {not_shown}\n\n")
    parts += ["**Runs**\n\n", "\n".join(f"- {line}" for line in runs), "\n"]
    return "".join(parts)


def save(fig, out_dir, stem, header, rows, text):
    """Check ``fig``'s layout (kept in :data:`LAYOUT`), write ``stem``.png (DPI), .svg, .csv
    (header, rows) and .md (``text``); close ``fig``.

    Returns the file names written (relative to ``out_dir``).
    """
    os.makedirs(out_dir, exist_ok=True)
    p = pyplot()
    LAYOUT[stem] = problems(fig)
    LEGENDS[stem] = legend_colours(fig)
    names = []
    for ext, kw in (("png", {"dpi": DPI}), ("svg", {})):
        path = os.path.join(out_dir, f"{stem}.{ext}")
        fig.savefig(f"{path}.tmp", format=ext, **kw)
        os.replace(f"{path}.tmp", path)
        names.append(f"{stem}.{ext}")
    p.close(fig)
    write_csv(os.path.join(out_dir, f"{stem}.csv"), header, rows)
    with open(os.path.join(out_dir, f"{stem}.md"), "w") as fh:
        fh.write(text)
    return [*names, f"{stem}.csv", f"{stem}.md"]
