"""The speed-accuracy measurements on disk: one CSV row per method/setting/scene.

Columns :data:`COLUMNS`; ``cost_s`` in seconds (per call, per point, per period or
per ensemble, by kind) and ``error`` in the measure of its kind (see
:mod:`chainslit.measure.accuracy`). :data:`DATA_FILE` is the committed file that
``--tolerance`` and the dashboard read.
"""
import csv
import math
import os
from pathlib import Path

DATA_FILE = Path(__file__).resolve().parent / "data" / "speed_accuracy.csv"
"""The committed measurements that ``--tolerance`` reads."""

COLUMNS = ("method", "setting", "scene", "cost_s", "error", "kind", "n", "h", "gap")
"""CSV columns: the five of the chart plus the scene's kind and (n, h, gap) for the lookup."""


def row(method, setting, scene, cost_s, error, kind, n, h, gap=math.nan):
    """One measurement as a dict with the :data:`COLUMNS` keys."""
    return {"method": method, "setting": setting, "scene": scene, "cost_s": float(cost_s),
            "error": float(error), "kind": kind, "n": int(n), "h": float(h), "gap": float(gap)}


def write_speed_csv(rows, path):
    """Write rows (dicts with :data:`COLUMNS`) to ``path``, atomically (temp file + rename)."""
    tmp = f"{path}.tmp"
    with open(tmp, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=COLUMNS)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{r[k]:.6g}" if isinstance(r[k], float) else r[k]) for k in COLUMNS})
    os.replace(tmp, path)


def read_csv(path=None):
    """Read a speed-accuracy CSV (default :data:`DATA_FILE`) into rows.

    Raises
    ------
    FileNotFoundError
        When the file is missing (with the command that writes it).
    ValueError
        When a column is missing or a number does not parse.
    """
    path = Path(path) if path is not None else DATA_FILE
    if not path.is_file():
        raise FileNotFoundError(f"no speed-accuracy data at {path}; write it with "
                                "'chainslit bench --out DIR --commit-data'")
    rows = []
    with open(path, newline="") as fh:
        for i, r in enumerate(csv.DictReader(fh), start=2):
            try:
                rows.append(row(r["method"], r["setting"], r["scene"], float(r["cost_s"]),
                                 float(r["error"]), r["kind"], int(r["n"]), float(r["h"]),
                                 float(r["gap"])))
            except (KeyError, TypeError, ValueError) as exc:
                raise ValueError(f"{path}: line {i} is not a speed-accuracy row ({exc})") from None
    return rows


def markdown(rows):
    """The rows as a markdown table (cost in ms, error in two significant digits)."""
    out = ["| scene | method | setting | ms | error |", "|---|---|---|---:|---:|"]
    out += [f"| {r['scene']} | {r['method']} | {r['setting']} | {1e3 * r['cost_s']:.4g} | "
            f"{r['error']:.1e} |" for r in rows]
    return "\n".join(out)
