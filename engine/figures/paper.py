"""Every paper figure and Table I: the registry behind ``chainslit figures NAME``.

``chainslit figures figNN`` writes one paper figure as ``figNN_<slug>.{png,svg,csv,md}``,
``figures all`` writes Figs. 1–19 and Table I (``table1.csv``, ``table1.md``), ``--gallery
DIR`` also writes small PNGs and ``DIR/figures.md`` (the gallery).  The groups ``sphere``,
``orbits`` and ``rheology`` run their figures; ``freechains`` prints the free-chain constants.
"""
import os
import time

from tqdm import tqdm

from chainslit.figures import (
    confinement_figs,
    orbit_figs,
    schematic,
    sphere_figs,
    startup_figs,
    style,
    trajectories,
)
from chainslit.figures.plotting import write_csv as _write_csv
from chainslit.figures.sphere_figs import SPHERE_MODELS


def table1_rows(models=SPHERE_MODELS, heights=None):
    """Rows (H, L=2, highest-L value, highest L, {model: <S>/S_INF}) for ``heights`` of Table I."""
    from chainslit.chain.sphere_results import TABLE1, TABLE1_L, mean_stresslet

    rows = []
    for h in tqdm(sorted(heights or TABLE1), desc="Table I", unit="H", leave=False):
        vals = TABLE1[h]
        ours = {m: mean_stresslet(h, m) for m in models}
        rows.append((h, vals[0], vals[-1], TABLE1_L[len(vals) - 1], ours))
    return rows


def format_table1(rows, models=SPHERE_MODELS):
    """Plain-text Table I comparison (relative deviation from the highest-L column)."""
    head = f"{'H/d':>6} {'L=2':>7} {'best L':>12} " + " ".join(
        f"{m:>22}" for m in models)
    lines = [head, "-" * len(head)]
    for h, l2, best, lbest, ours in rows:
        cells = " ".join(f"{ours[m]:9.4f} ({(ours[m] / best - 1) * 100:+6.2f}%)"
                         for m in models)
        lines.append(f"{h:6.2f} {l2:7.3f} {best:7.3f} L={lbest:<2d} {cells}")
    return "\n".join(lines)


def write_table1(rows, path, models=SPHERE_MODELS):
    """CSV of the Table I comparison."""
    _write_csv(path, ("H", "paper_L2", "paper_best", "best_L", *models),
               [(h, l2, b, lb, *(o[m] for m in models)) for h, l2, b, lb, o in rows])


def table1_multipole_rows(heights=None, max_order=None):
    """Rows (H, L, paper value, slit-multipole value at that L): Table I column by column."""
    from chainslit.chain.sphere_results import TABLE1, TABLE1_L, mean_stresslet

    # strict=False: the rows at larger H stop before the highest orders of TABLE1_L
    cells = [(h, L, ref) for h in sorted(heights or TABLE1)
             for L, ref in zip(TABLE1_L, TABLE1[h], strict=False)
             if max_order is None or L <= max_order]
    return [(h, L, ref, mean_stresslet(h, "slit-multipole", L=L))
            for h, L, ref in tqdm(cells, desc="Table I, slit-multipole", unit="cell",
                                  leave=False)]


def format_table1_multipole(rows):
    """Plain-text Table I with slit-multipole at the paper's orders (deviation in %)."""
    orders = sorted({r[1] for r in rows})
    head = f"{'H/d':>6} " + " ".join(f"{'L=' + str(L):>18}" for L in orders)
    lines = ["slit-multipole at the paper's orders L (paper value in brackets):", head,
             "-" * len(head)]
    for h in sorted({r[0] for r in rows}):
        got = {r[1]: r for r in rows if r[0] == h}
        cells = [f"{got[L][3]:7.4f}({got[L][2]:5.3f})" + f"{(got[L][3] / got[L][2] - 1) * 100:+5.2f}%"
                 if L in got else " " * 18 for L in orders]
        lines.append(f"{h:6.2f} " + " ".join(c.rjust(18) for c in cells))
    return "\n".join(lines)



def format_table1_markdown(rows, mrows, models=SPHERE_MODELS):
    """Table I as Markdown: the paper's values and ours per model, then slit-multipole by L."""
    lines = ["# Table I: mean sphere stresslet between two walls", "",
             "⟨S^H_sphere⟩/S_INF for centres uniform across the channel (paper Table I). "
             "Deviation from the paper's highest-L value in brackets.", "",
             "| H/d | paper L=2 | paper (highest L) | " + " | ".join(models) + " |",
             "|---|---:|---:|" + "---:|" * len(models)]
    for h, l2, best, lbest, ours in rows:
        cells = " | ".join(f"{ours[m]:.4f} ({(ours[m] / best - 1) * 100:+.2f}%)" for m in models)
        lines.append(f"| {h:g} | {l2:.4f} | {best:.4f} (L={lbest}) | {cells} |")
    orders = sorted({r[1] for r in mrows})
    lines += ["", "slit-multipole at the paper's orders L (paper's value in brackets):", "",
              "| H/d | " + " | ".join(f"L={L}" for L in orders) + " |",
              "|---|" + "---:|" * len(orders)]
    for h in sorted({r[0] for r in mrows}):
        got = {r[1]: r for r in mrows if r[0] == h}
        lines.append(f"| {h:g} | " + " | ".join(
            f"{got[L][3]:.4f} ({got[L][2]:.4f})" if L in got else "" for L in orders) + " |")
    lines += ["", "**Command**: `chainslit figures table1 --out DIR`"]
    return "\n".join(lines) + "\n"


# name -> (title, kind, function); kind: "plain" f(out, tiny), "orbit" f(srcs, out, tiny),
# "ensemble" f(ens, out, tiny)
PAPER_FIGURES = {
    "fig01": ("geometry", "plain", schematic.fig01),
    "fig02": ("sphere velocities", "plain", sphere_figs.fig02),
    "fig03": ("sphere stresslet", "plain", sphere_figs.fig03),
    "fig04": ("dumbbell angles", "orbit", orbit_figs.fig04),
    "fig05": ("period vs start height", "orbit", orbit_figs.fig05),
    "fig06": ("period distributions", "ensemble", startup_figs.fig06),
    "fig07": ("trajectories near a wall", "orbit", trajectories.fig07),
    "fig08": ("eps_min vs theta_par", "orbit", orbit_figs.fig08),
    "fig09": ("eps_min vs N^2", "orbit", orbit_figs.fig09),
    "fig10": ("stresslet over half a period", "orbit", trajectories.fig10),
    "fig11": ("near-contact fraction", "ensemble", startup_figs.fig11),
    "fig12": ("trajectories in a narrow channel", "orbit", trajectories.fig12),
    "fig13": ("off-diagonal stresslets", "ensemble", startup_figs.fig13),
    "fig14": ("start-up, free space", "ensemble", startup_figs.fig14),
    "fig15": ("start-up, dumbbells", "ensemble", startup_figs.fig15),
    "fig16": ("start-up, chains", "ensemble", startup_figs.fig16),
    "fig17": ("start-up, normal stresses", "ensemble", startup_figs.fig17),
    "fig18": ("shear stress vs confinement", "ensemble", confinement_figs.fig18),
    "fig19": ("normal-stress amplitudes vs confinement", "ensemble",
              confinement_figs.fig19),
}
GROUPS = {"sphere": ("fig02", "fig03"),
          "orbits": ("fig04", "fig05", "fig07", "fig08", "fig09", "fig10", "fig12"),
          "rheology": ("fig06", "fig11", "fig13", "fig14", "fig15", "fig16", "fig17", "fig18",
                       "fig19"),
          "all": (*PAPER_FIGURES, "table1")}
FIGURES = {**{k: f"paper Fig. {int(k[3:])}: {v[0]}" for k, v in PAPER_FIGURES.items()},
           "table1": "paper Table I: <S_sphere^H>/S_INF, ours vs the paper, column by column "
                     "for slit-multipole",
           "freechains": "free-space chains N=1..8: Bretherton B_N, r_e, Jeffery period",
           "sphere": "paper Figs. 2-3", "orbits": "paper Figs. 4, 5, 7-10, 12",
           "rheology": "paper Figs. 6, 11, 13-19 (--trajectories each, default 10^4)",
           "all": "paper Figs. 1-19 and Table I",
           "brownian": "beyond the paper: Brownian chains, steady <S_xy>, N1, N2 vs Pe at "
                       "H/(Nd) = 1.2-3 and in free space (--trajectories per run)",
           "poiseuille": "beyond the paper: spheres and chains in plane Poiseuille flow "
                         "(slip, rotation, orbits, flow-rate change, Brownian profiles)",
           "contact": "beyond the paper: the stress against a hard-core contact model, N = 2-5 "
                      "at H/(Nd) = 1.2-3 (--trajectories per run, at most 10^4)"}


BEYOND = {
    "brownian": ("chainslit.figures.brownian_figs", ("pe_sweep", "startup_damping"), 2000),
    "poiseuille": ("chainslit.figures.poiseuille_figs", ("channel_figure", "orientation_figure"),
                   4096),
    "contact": ("chainslit.figures.contact_figs", ("contact_figure",), 10000),
}
"""The figure sets beyond the paper: name -> (module, its figure functions, most trajectories
per run); each function takes (out_dir, trajectories=, threads=, tiny=, table_dir=) and
returns the file names it wrote."""


def _table1(out_dir, tiny=False):
    heights = (2.4, 10.0) if tiny else None
    rows = table1_rows(heights=heights)
    mrows = table1_multipole_rows(heights, 3 if tiny else None)
    text = format_table1(rows) + "\n\n" + format_table1_multipole(mrows)
    if out_dir:
        os.makedirs(out_dir, exist_ok=True)
        write_table1(rows, os.path.join(out_dir, "table1.csv"))
        _write_csv(os.path.join(out_dir, "table1_multipole.csv"),
                   ("H", "L", "paper", "slit_multipole"), mrows)
        with open(os.path.join(out_dir, "table1.md"), "w") as fh:
            fh.write(format_table1_markdown(rows, mrows))
        text += (f"\nwrote {os.path.join(out_dir, 'table1.csv')}, table1_multipole.csv, "
                 "table1.md")
    return text


def run_figure(name, out_dir, trajectories=10000, threads=None, tiny=False, table_dir=None,
               gallery=None):
    """Produce one named figure or group; returns the text to print.

    ``trajectories`` and ``threads`` are those of the start-up ensembles; ``tiny`` shrinks
    every scene (tests); ``gallery`` (a directory) also writes the gallery there.
    """
    if name == "freechains":
        from chainslit.chain.freechains import format_rows, freechain_evidence

        rows, evidence = freechain_evidence()
        text = format_rows(rows) + "\n" + evidence
        if out_dir:
            os.makedirs(out_dir, exist_ok=True)
            _write_csv(os.path.join(out_dir, "freechains.csv"),
                       ("N", "B_N", "r_e", "T_jeffery", "B_spread_over_orientations",
                        "max_abs_Uprime"), rows)
            text += f"\nwrote {os.path.join(out_dir, 'freechains.csv')}"
        return text
    if name == "table1":
        return _table1(out_dir, tiny)
    if name in BEYOND:
        import importlib

        module, functions, most = BEYOND[name]
        mod = importlib.import_module(module)
        start = time.perf_counter()
        files = []
        with style.style_context():
            for fn in functions:
                files += getattr(mod, fn)(out_dir or "figures-out",
                                          trajectories=min(trajectories, most), threads=threads,
                                          tiny=tiny, table_dir=table_dir)
        notes = [f"  layout of {f[:-4]}: {p}" for f in files if f.endswith(".png")
                 for p in style.LAYOUT.get(f[:-4], [])]
        return "\n".join([f"{name}: {', '.join(files)} ({time.perf_counter() - start:.0f} s)",
                          *notes])
    names = GROUPS.get(name, (name,))
    unknown = [k for k in names if k not in PAPER_FIGURES and k != "table1"]
    if unknown:
        raise ValueError(f"name: unknown figure {name!r}; available: {', '.join(FIGURES)}")
    out_dir = out_dir or "figures-out"
    os.makedirs(out_dir, exist_ok=True)
    srcs = orbit_figs.SceneSources(out_dir, table_dir)
    ens = startup_figs.Ensembles(srcs, trajectories, threads)
    lines, start = [], time.perf_counter()
    for key in tqdm(names, desc="figures", unit="figure", disable=len(names) < 2):
        t0 = time.perf_counter()
        if key == "table1":
            lines.append(_table1(out_dir, tiny).splitlines()[-1])
            continue
        _, kind, func = PAPER_FIGURES[key]
        srcs.begin()
        ctx = {"plain": (), "orbit": (srcs,), "ensemble": (ens,)}[kind]
        with style.style_context():
            files = func(*ctx, out_dir, tiny=tiny)
        lines.append(f"{key}: {', '.join(files)} ({time.perf_counter() - t0:.1f} s)")
        lines += [f"  layout: {p}" for p in style.LAYOUT.get(files[0][:-4], [])]
    if gallery:
        lines.append(write_gallery(out_dir, gallery, list(PAPER_FIGURES)))
    lines.append(f"wrote into {out_dir} in {time.perf_counter() - start:.0f} s")
    return "\n".join(lines)


def write_gallery(out_dir, gallery_dir, names, width=900):
    """Small PNGs (``width`` px) of the figures in ``out_dir`` under ``gallery_dir/figures`` and
    ``gallery_dir/figures.md`` with each figure and its caption; returns a summary line.

    Every figure of ``names`` found in ``out_dir`` is included, so regenerating one figure
    into the same directory refreshes it without dropping the others."""
    from PIL import Image

    img_dir = os.path.join(gallery_dir, "figures")
    os.makedirs(img_dir, exist_ok=True)
    parts = ["# Figure gallery", "",
             "Every figure of the paper as this project reproduces it "
             "(`chainslit figures all --out DIR --gallery docs`); full-size PNG, SVG, CSV and "
             "captions are written to DIR. Thumbnails below.", ""]
    total, claims = 0, []
    for key in names:
        stem = next((f[:-4] for f in sorted(os.listdir(out_dir))
                     if f.startswith(key + "_") and f.endswith(".png")), None)
        if stem is None:
            continue
        with Image.open(os.path.join(out_dir, stem + ".png")) as im:
            im = im.convert("RGB")
            im.thumbnail((width, width * 2))
            path = os.path.join(img_dir, stem + ".png")
            im.save(path, optimize=True)
        total += os.path.getsize(path)
        with open(os.path.join(out_dir, stem + ".md")) as fh:
            cap = fh.read().split("\n")
        parts += [f"## {cap[0].lstrip('# ')}", "", f"![{stem}](figures/{stem}.png)", ""]
        parts += [*cap[1:], ""]
        claims += [(int(key[3:]), row) for row in claim_rows(cap)]
    keep = {f"{line.split('](figures/')[1][:-1]}" for line in parts if "](figures/" in line}
    for name in os.listdir(img_dir):      # thumbnails of figures no longer produced
        if name.endswith(".png") and name not in keep:
            os.remove(os.path.join(img_dir, name))
    table1 = os.path.join(out_dir, "table1.md")
    if os.path.isfile(table1):
        with open(table1) as fh:
            parts += ["#" + fh.read()]
    with open(os.path.join(gallery_dir, "figures.md"), "w") as fh:
        fh.write("\n".join(parts))
    count = sum(1 for line in parts if line.startswith("## "))
    write_agreement(os.path.join(gallery_dir, "agreement.md"), claims)
    return (f"gallery: {gallery_dir}/figures.md, {count} figures, {total / 1e6:.2f} MB; "
            f"{len(claims)} claims in {gallery_dir}/agreement.md")


def claim_rows(caption_lines):
    """The rows (claim, paper, ours, verdict) of a caption's claims table."""
    rows, inside = [], False
    for line in caption_lines:
        if line.strip() == style.CLAIMS_HEADING:
            inside = True
            continue
        if inside and line.startswith("| ") and not line.startswith("| claim |"):
            cells = [c.strip() for c in line.strip().strip("|").split(" | ")]
            if len(cells) == 4:
                rows.append(tuple(cells))
        elif inside and line.startswith("**"):
            break
    return rows


def write_agreement(path, claims):
    """docs/agreement.md: every claim the paper makes about its figures, ours beside it."""
    counts = {v: sum(1 for _, r in claims if r[3].split(":")[0] == v) for v in style.VERDICTS}
    lines = ["# Agreement with the paper", "",
             "Every checkable statement the paper makes about its figures and Table I, with "
             "the number this project computes for it and the verdict. The rows are written "
             "by the figure code from the numbers it has just drawn (`chainslit figures all "
             "--out DIR --gallery docs`); each figure's caption in [figures.md](figures.md) "
             "has the same rows and the details.", "",
             "Verdicts: " + ", ".join(f"{v} {counts[v]}" for v in style.VERDICTS) + ".", "",
             "| Fig. | claim | the paper | ours | verdict |", "|---:|---|---|---|---|"]
    lines += [f"| {n} | {a} | {b} | {c} | {d} |" for n, (a, b, c, d) in claims]
    with open(path, "w") as fh:
        fh.write("\n".join(lines) + "\n")
