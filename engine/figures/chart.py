"""The speed-accuracy chart: cost against error on log axes, one series per method.

Writes ``speed_accuracy.png`` beside the rows' CSV and markdown
(:func:`chainslit.measure.accuracy.write_data`); with ``commit_data`` the CSV and the
chart are also copied to :data:`chainslit.measure.speeddata.DATA_FILE`, the file
``--tolerance`` reads.
"""
import os
import shutil

import numpy as np

from chainslit.figures.plotting import pyplot
from chainslit.measure.accuracy import write_data
from chainslit.measure.speeddata import DATA_FILE


def plot(rows, path):
    """Log-log chart of cost against error, one labelled marker per method/setting."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(10, 7))
    markers = {"model": "o", "table": "s", "orbit": "^", "ensemble": "D", "certified": "*"}
    floor = 1e-17  # an error of exactly 0 is drawn at the floor
    for label, group in _groups(rows):
        kind = group[0]["kind"]
        cost = np.array([r["cost_s"] for r in group])
        err = np.maximum([r["error"] for r in group], floor)
        ax.scatter(err, cost, marker=markers.get(kind, "x"), label=label, s=36)
        if kind == "model":                      # one line per scene through a model's orders
            for scene in dict.fromkeys(r["scene"] for r in group):
                idx = [i for i, r in enumerate(group) if r["scene"] == scene]
                if len(idx) > 1:
                    ax.plot(err[idx], cost[idx], "-", lw=0.6, color="0.6", zorder=0)
        for r, e, c in zip(group, err, cost, strict=True):
            if kind == "model" and r["setting"] != "defaults":
                first = r is next(q for q in group if q["scene"] == r["scene"])
                text = f"{r['setting']} ({r['scene']})" if first else r["setting"]
            elif kind == "model":
                text = r["scene"]
            elif kind == "table" or r["method"] in ("table replay", "ensemble"):
                text = r["setting"]
            elif kind == "certified":              # 41 points: the legend names them
                continue
            else:
                text = f"{r['method']} {r['setting']}"
            ax.annotate(text, (e, c), fontsize=6, xytext=(3, 2), textcoords="offset points")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("error (models and converged tables (certified, whole domain): max |d U'|, "
                  "|d Omega|, |d S|/S_INF; tables: normalised; orbits: relative T / eps_min; "
                  "ensemble: s.e. of <S_xy>(0)/S_INF)", fontsize=7)
    ax.set_ylabel("cost per call / period / ensemble (s)")
    ax.set_title("chainslit: speed against accuracy (measured on this machine)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _series(row):
    """Chart series of a row: its kind, except tables (one per interpolation order) and
    models (one per model)."""
    if row["kind"] == "model":
        return f"model {row['method']}"
    if row["kind"] == "certified":
        return "converged tables (certified)"
    return row["method"] if row["kind"] == "table" else row["kind"]


def _groups(rows):
    """(series label, rows) in order of first appearance (:func:`_series`)."""
    labels = list(dict.fromkeys(_series(r) for r in rows))
    return [(k, [r for r in rows if _series(r) == k]) for k in labels]


def write_outputs(rows, out_dir, commit_data=False):
    """Write speed_accuracy.{csv,md,png} into ``out_dir``; optionally copy the CSV to DATA_FILE
    and the chart beside it (engine/measure/data/speed_accuracy.png).

    Returns
    -------
    str : the markdown table.
    """
    text = write_data(rows, out_dir)
    csv_path = os.path.join(out_dir, "speed_accuracy.csv")
    plot(rows, os.path.join(out_dir, "speed_accuracy.png"))
    if commit_data:
        for src, dst in ((csv_path, DATA_FILE),
                         (os.path.join(out_dir, "speed_accuracy.png"), DATA_FILE.with_suffix(".png"))):
            tmp = f"{dst}.tmp"
            shutil.copyfile(src, tmp)
            os.replace(tmp, dst)
    return text


