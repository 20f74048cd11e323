"""One style for every figure: mathtext labels, a fixed colour per chain length N, file sets.

Every paper figure is written as a file set ``figNN_<slug>.{png,svg,csv,md}``: the PNG at
:data:`DPI` dots per inch, the SVG (vector), the plotted data as CSV and a caption in
Markdown (what is shown, the command, the sources, the parameters, and what the paper
says with our numbers beside it).  Units follow docs/contract.md: lengths in d, times in
1/gammadot, stresslets over S_INF.
"""
import os

from chainslit.figures.plotting import pyplot, write_csv

DPI = 200
"""Resolution of the PNGs."""

N_COLOURS = {1: "#4d4d4d", 2: "#1f77b4", 3: "#ff7f0e", 4: "#2ca02c", 5: "#d62728",
             6: "#9467bd", 7: "#8c564b", 8: "#e377c2"}
"""Colour of a chain of N spheres, the same in every figure."""

CYCLE = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#17becf",
         "#bcbd22")
"""Colours of the other families (initial angles, positions, wall separations)."""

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
    "font.size": 9, "axes.titlesize": 9, "axes.labelsize": 9, "legend.fontsize": 7,
    "xtick.labelsize": 8, "ytick.labelsize": 8, "lines.linewidth": 1.2,
    "legend.frameon": False, "savefig.bbox": "tight", "svg.fonttype": "none",
    "axes.spines.top": False, "axes.spines.right": False,
    "figure.constrained_layout.use": True,
}
"""The project's matplotlib settings, applied per figure by :func:`style_context`."""


def style_context():
    """A context in which figures are drawn in the project style (rcParams restored after)."""
    p = pyplot()
    return p.rc_context({**RC, "axes.prop_cycle": p.cycler(color=CYCLE)})


def plt():
    """pyplot (headless); draw inside :func:`style_context` for the project style."""
    return pyplot()


def colour(n):
    """The colour of chain length n."""
    return N_COLOURS.get(int(n), "black")


def legend_outside(ax, **kwargs):
    """A legend to the right of the axes, clear of the data."""
    kwargs.setdefault("loc", "upper left")
    kwargs.setdefault("bbox_to_anchor", (1.02, 1.0))
    return ax.legend(**kwargs)


def caption(number, title, shown, parameters, sources, paper, command=None, extra=()):
    """The Markdown caption of paper figure ``number``.

    shown: what the panels plot; parameters: list of (name, value) including the ones we
    chose where the paper's text does not fix them; sources: tables / ensembles used;
    paper: lines comparing the paper's statements with our numbers.
    """
    command = command or f"chainslit figures fig{number:02d} --out DIR"
    lines = [f"# Fig. {number}: {title}", "", shown, "", "**Parameters**", ""]
    lines += [f"- {k}: {v}" for k, v in parameters]
    lines += ["", f"**Command**: `{command}`", "", "**Sources**", ""]
    lines += [f"- {s}" for s in sources] or ["- none (analytic or schematic)"]
    lines += ["", "**The paper and ours**", ""]
    lines += [f"- {s}" for s in paper] or ["- (no quantitative statement in the paper's text)"]
    lines += list(extra)
    return "\n".join(lines) + "\n"


def save(fig, out_dir, stem, header, rows, text):
    """Write ``stem``.png (DPI), .svg, .csv (header, rows) and .md (``text``); close ``fig``.

    Returns the file names written (relative to ``out_dir``).
    """
    os.makedirs(out_dir, exist_ok=True)
    p = pyplot()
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
