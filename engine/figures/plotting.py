"""Shared output helpers for the figure modules: headless matplotlib and CSV writing."""
import csv
import os


def pyplot():
    """matplotlib.pyplot on the non-interactive Agg backend (PNG output, no display)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def write_csv(path, header, rows):
    """Write ``rows`` under ``header`` to ``path`` (the data beside every PNG), atomically
    (temporary file + rename)."""
    tmp = f"{path}.tmp"
    with open(tmp, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows(rows)
    os.replace(tmp, path)


def finish(fig, ax, path, xlabel, ylabel, title, dpi=120, legend_size=7):
    """Label ``ax``, add its legend, save ``fig`` as PNG at ``path`` and close it."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend(fontsize=legend_size)
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    pyplot().close(fig)
