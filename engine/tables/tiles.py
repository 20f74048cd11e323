"""The tile loop shared by every table kind (coefficient tables, mobility tables).

A table's ``values`` array is stored in tiles (zarr chunks, chainslit.tables.grid.TableGrid.tiles)
and filled with NaN when the store is created, so "which tiles are missing" is "which still hold
NaN" (chainslit.tables.store.missing_tiles).  Two pieces:

* :func:`fill_tile`, the task: computes and writes one tile unless it is already complete
  (idempotent, so a failed task can be retried and an interrupted build resumes);
* :func:`run_missing_tiles`, the client loop: submits one task per missing tile to an executor
  (chainslit.tables.executors), with a progress bar, collects the tiles that were computed and
  checks that none is missing afterwards.

What a table kind adds is its per-node function (``values_at``), wrapped in a module-level
``compute_tile(path, tile)`` that a Dask worker can import, and its own finalisation.
"""
import time

import numpy as np

from chainslit.tables import store as tablestore

MISSING_MESSAGE = "{count} tiles are still missing after the build: {first}"
"""Default message of the RuntimeError of :func:`run_missing_tiles` (str.format fields:
count, first (the first five tiles), path)."""


def fill_tile(path, tile, values_at, kind=tablestore.STORE_KIND):
    """Compute and write one tile of the store at ``path`` unless it is already complete.

    ``values_at(grid, attrs, x, c, eps)`` gives the stored functions (k,) of one node;
    ``kind`` is the store kind.  Returns a small dict: tile, computed (bool), nodes, seconds.
    """
    start = time.perf_counter()
    attrs = tablestore.read_attrs(path, kind=kind)
    grid = tablestore.grid_of(attrs)
    arr = tablestore.open_values(path, mode="r+")
    gs, ts = grid.tile_slices(tuple(tile))
    try:
        done = not np.isnan(arr[gs, ts, :]).any()
    except Exception:  # damaged chunk: recompute it
        done = False
    if done:
        return {"tile": list(tile), "computed": False, "nodes": 0,
                "seconds": time.perf_counter() - start}
    x, c, eps = grid.nodes()
    xb, eb, cb = x[gs, ts], eps[gs, ts], c[ts]
    block = np.empty((*xb.shape, arr.shape[2]))
    for i in range(xb.shape[0]):
        for j in range(xb.shape[1]):
            block[i, j] = values_at(grid, attrs, xb[i, j], cb[j], eb[i, j])
    arr[gs, ts, :] = block
    return {"tile": list(tile), "computed": True, "nodes": int(block.shape[0] * block.shape[1]),
            "seconds": time.perf_counter() - start}


def run_missing_tiles(ex, path, grid, compute_tile, desc, progress=True, message=MISSING_MESSAGE):
    """Run ``compute_tile(str(path), tile)`` on executor ``ex`` for every missing tile of the
    store at ``path`` (grid ``grid``), behind a tqdm bar labelled ``desc`` (``progress``).

    Returns (missing, computed): the tiles missing before the run and those a task computed
    (tuples, in the order the executor returned them).  Raises RuntimeError with ``message``
    (fields count, first, path) when tiles are still missing afterwards.
    """
    from tqdm.auto import tqdm

    missing = tablestore.missing_tiles(path, grid)
    bar = tqdm(total=len(missing), desc=desc, unit="tile", disable=not progress, leave=False)
    computed = []
    try:
        for res in ex.run(compute_tile, [(str(path), t) for t in missing], bar):
            if res["computed"]:
                computed.append(tuple(res["tile"]))
    finally:
        bar.close()
    left = tablestore.missing_tiles(path, grid)
    if left:
        raise RuntimeError(message.format(count=len(left), first=left[:5], path=path))
    return missing, computed
