"""Converged tables: a slit-fts table corrected to slit-multipole, and its certificate.

Construction ("fts+multipole-correction", docs/tables.md): the stored functions
of a fine slit-fts table plus the difference slit-multipole(L) - slit-fts,
computed on a coarser grid with the same coordinates (s, chi) and interpolated
onto the fine nodes by tensor cubic splines.  The two models share the
sphere–wall lubrication (the singular squeeze and its logarithms), so their
difference is smooth down to contact and a coarse grid carries it; the fine
grid keeps the near-wall structure of the base table.  Both coarse builds are
ordinary resumable table builds (tile by tile, on Dask or serially) in a work
directory; the combination takes a second.

Certificate: the total error of the finished table's lookups against
slit-multipole at a higher order L_ref, at random configurations over the
whole domain — ``count`` with the chain gap log-uniform in [1e-3, midplane gap]
and ``near`` with the gap log-uniform in [1e-6, 1e-3], each next to a random
wall, p uniform on the allowed orientations — reported separately for
U' = U - x e_y (gammadot d), Omega (gammadot) and S (in units of the largest
|S_xy| of the samples), with the reference's own change from L_ref - 1 on the
same samples.  Reference answers are saved chunk by chunk in the work
directory, so an interrupted certificate resumes.
"""
import dataclasses
import hashlib
import time
from pathlib import Path

import numpy as np
from scipy.interpolate import RectBivariateSpline

from chainslit.chain.registry import resolve_options
from chainslit.tables import store as tablestore
from chainslit.tables.build import build_table, store_path
from chainslit.tables.check import _random_orientations, reference
from chainslit.tables.executors import executor
from chainslit.tables.table import Table

METHOD = "fts+multipole-correction"
TABLE_ORDER = {1: 10, 2: 6, 3: 6, 4: 6, 5: 6, 6: 4, 7: 4, 8: 4}
"""Multipole order L of the correction per chain length N (the table's model option)."""
REFERENCE_ORDER = {1: 12, 2: 8, 3: 8, 4: 7, 5: 7, 6: 6, 7: 6, 8: 6}
"""Order L_ref of the certificate's reference per N."""
NARROW_SPHERE_ORDERS = ((1.02, 28, 30), (1.1, 20, 22))
"""(largest H, L, L_ref) of a sphere in a nearly closed slit.  The two lubrication gaps
couple through the multipoles (pair-superposed lubrication treats each gap alone), so
the order must rise as H -> d: at H = 1.01 S_xy still changes by 4.6e-4 of its
maximum from L = 26 to 30, at H = 1.05 by 1.0e-4 from L = 18 to 22
(docs/benchmarks/narrow_sphere_H1.01.md, narrow_sphere_H1.05.md)."""
TARGETS = {"S": 1e-3, "Omega": 1e-3, "U'": 1e-3}
"""Certificate targets for N <= 5: S in units of max |S_xy|, Omega in gammadot, U' in gammadot d."""
TARGETS_LONG = {"S": 3e-3, "Omega": 3e-3, "U'": 3e-3}
"""The same for N = 6-8."""
CORRECTION_NODES = (24, 28)
"""(n_gap, n_tilt) of the correction grid for chains (a sphere uses 4 tilt nodes)."""


def orders(n, h):
    """(L, L_ref) of (n, h): the correction order and the certificate's reference order
    (:data:`TABLE_ORDER`, :data:`REFERENCE_ORDER`, raised by :data:`NARROW_SPHERE_ORDERS`)."""
    if n == 1:
        for top, L, L_ref in NARROW_SPHERE_ORDERS:
            if h <= top:
                return L, L_ref
    return TABLE_ORDER[n], REFERENCE_ORDER[n]


def targets(n):
    """Certificate targets of a chain of n spheres (:data:`TARGETS` or :data:`TARGETS_LONG`)."""
    return dict(TARGETS if n <= 5 else TARGETS_LONG)


def work_dir(n, h, out):
    """Work directory of the coarse builds and reference answers of (n, h) for tables in
    ``out`` (under the user table directory, never inside ``out``, which may be shipped)."""
    tag = hashlib.sha1(str(Path(out).resolve()).encode()).hexdigest()[:10]
    return tablestore.build_dir() / "work" / tag / f"N{n}_H{tablestore.format_h(h)}"


def correction_grid(base_grid, nodes=None):
    """The coarse grid: the base grid's coordinates with fewer nodes."""
    ng, nt = nodes or CORRECTION_NODES
    if base_grid.n == 1:
        nt = 4
    return dataclasses.replace(base_grid, n_gap=ng, n_tilt=nt)


def interpolate_onto(values, coarse, fine):
    """Tensor cubic spline of coarse node values (ng, nt, k) at the fine nodes: (NG, NT, k)."""
    sc, cc = coarse.axes()
    sf, cf = fine.axes()
    out = np.empty(fine.shape + (values.shape[2],))
    for j in range(values.shape[2]):
        out[:, :, j] = RectBivariateSpline(sc, cc, values[:, :, j], kx=3, ky=3)(sf, cf)
    return out


def build_converged(n, h, base=None, L=None, out=None, nodes=None, scheduler=None, workers=None,
                    certify_table=True, count=200, near=50, seed=0, progress=True,
                    check_samples=1000):
    """Build (or resume) the converged table of (n, h) from the slit-fts table ``base``.

    Parameters
    ----------
    n, h : chain and slit (d).  base : path of the slit-fts store (default: its
    name in ``out``).  L : correction order (default :func:`orders`).
    out : directory of the result (default: the user table directory).
    nodes : (n_gap, n_tilt) of the correction grid (default :data:`CORRECTION_NODES`).
    scheduler, workers : the executor (chainslit.tables.executors.executor).
    certify_table, count, near, seed : measure and store the certificate (see
    :func:`certify`).
    check_samples : random configurations of the interpolation error against the
    table's own model, slit-multipole(L) (0: not measured; see :func:`interpolation_error`).

    Returns
    -------
    dict: path, seconds, certificate (or None), errors (interpolation error or None).
    """
    start = time.perf_counter()
    out = Path(out) if out is not None else tablestore.build_dir()
    L = int(L or orders(int(n), float(h))[0])
    base = Path(base) if base is not None else store_path(n, h, "slit-fts", {}, out)
    fts = Table(base)
    if fts.model != "slit-fts":
        raise ValueError(f"base: {base} is a {fts.model!r} table, not slit-fts")
    options = {"L": L}
    path = store_path(n, h, "slit-multipole", options, out)
    work = work_dir(n, h, out)
    coarse = correction_grid(fts.grid, nodes)
    with executor(scheduler, workers) as ex:
        if not path.exists():
            built = {}
            for model, opts in (("slit-multipole", options), ("slit-fts", fts.options)):
                rep = build_table(n, h, model, opts, resolution=coarse, out=work / model,
                                  scheduler=ex, check_samples=0, progress=progress,
                                  manifest=False, command="chainslit.tables.converged")
                built[model] = Table(rep["path"]).values
            diff = built["slit-multipole"] - built["slit-fts"]
            values = fts.values + interpolate_onto(diff, coarse, fts.grid)
            _write(path, fts, values, options, coarse, base, time.perf_counter() - start)
        errors = None
        if check_samples and not Table(path).meta.get("interpolation_error"):
            errors = interpolation_error(path, check_samples, seed, ex, progress=progress)
        cert = None
        if certify_table:
            cert = certify(path, count=count, near=near, seed=seed, ex=ex, progress=progress)
    tablestore.consolidate(path)
    tablestore.write_manifest(path.parent)
    return {"path": path, "seconds": time.perf_counter() - start, "certificate": cert,
            "errors": errors}


def interpolation_error(path, count=1000, seed=0, scheduler="serial", progress=True, write=True,
                        workers=None):
    """Interpolation error of a converged store against its own model, slit-multipole(L).

    The same measurement as every other table's (chainslit.tables.check.measure_errors,
    ``count`` random configurations); with the certificate it splits the total error
    into the grid's part (this) and the truncation in L (the rest).  write: store it as
    the attribute ``interpolation_error`` (consolidated; the manifest too when it lists
    the store).  scheduler: as :func:`chainslit.tables.executors.executor` (an open
    executor or a Client too).
    """
    from chainslit.tables.check import measure_errors

    path = Path(path)
    with executor(scheduler, workers) as ex:
        errors = measure_errors(path, count=count, seed=seed, executor=ex, progress=progress)
    errors["role"] = ("the grid's part of the total error; a converged table is held to its "
                      "certificate's targets, the bands' targets are the slit-fts tables'")
    if write:
        tablestore.record(path, {"interpolation_error": errors})
    return errors


def _write(path, fts, values, options, coarse, base, seconds):
    """Write the converged store (all values at once, then its attributes; consolidated last)."""
    model = "slit-multipole"
    resolved = resolve_options(model, options)
    header = {"model": model, "options": options, "resolved_options": resolved, "n": fts.n,
              "h": fts.h, "lubricated": fts.lubricated,
              "engine_version": fts.meta.get("engine_version"),
              "git_commit": tablestore.git_commit(),
              "command": f"chainslit tabulate --n {fts.n} --h {fts.h:g} --converged",
              "created": tablestore.now_iso(), "symmetry": fts.meta.get("symmetry")}
    tmp = path.with_name(path.name + ".partial")
    if tmp.exists():
        import shutil
        shutil.rmtree(tmp)
    tablestore.create_store(tmp, fts.grid, header)
    tablestore.open_values(tmp, mode="r+")[...] = values
    construction = {"method": METHOD, "L": options["L"],
                    "base": {"name": Path(base).name, "model": fts.model,
                             "options": fts.meta.get("resolved_options"),
                             "sha256": tablestore.checksum(base)},
                    "correction_grid": {"n_gap": coarse.n_gap, "n_tilt": coarse.n_tilt},
                    "interpolation": "tensor cubic spline in (s, chi)"}
    tablestore.update_attrs(tmp, {"construction": construction, "status": "complete",
                                  "build": {"seconds": round(seconds, 3),
                                            "finished": tablestore.now_iso()}})
    tablestore.consolidate(tmp)
    tmp.rename(path)


def sample_certificate(n, h, count, near, seed, c_end):
    """Random (x (m,), p (m, 3), gap (m,)): ``count`` with the chain gap log-uniform in
    [1e-3, midplane gap], then ``near`` in [1e-6, 1e-3], each next to a random wall."""
    rng = np.random.default_rng([seed, 20261217])
    m = count + near
    p = _random_orientations(rng, m, n, h, c_end)
    ext = 0.5 * (n - 1) * np.abs(p[:, 0]) + 0.5
    top = 0.5 * h - ext                                     # midplane gap
    lo = np.concatenate([np.full(count, 1e-3), np.full(near, 1e-6)])
    hi = np.concatenate([top[:count], np.full(near, 1e-3)])
    lo = np.minimum(lo, 0.999 * top)
    hi = np.minimum(hi, top)
    gap = np.exp(rng.uniform(np.log(lo), np.log(hi)))
    upper = rng.random(m) < 0.5
    x = np.where(upper, h - ext - gap, ext + gap)
    return x, p, gap


def _reference_cached(work, n, h, L, x, p, ex, progress, cache=True):
    """Reference answers of slit-multipole at order L, saved in ``work`` (resumable)."""
    f = work / f"reference_L{L}_{len(x)}.npz"
    if cache and f.is_file():
        data = np.load(f)
        if data["x"].shape == x.shape and np.array_equal(data["x"], x):
            return data["U"], data["Omega"], data["S"]
    u, om, s = reference(n, h, "slit-multipole", {"L": L}, x, p, executor=ex, progress=progress)
    work.mkdir(parents=True, exist_ok=True)
    np.savez(f, x=x, U=u, Omega=om, S=s)
    return u, om, s


def certify(path, L_ref=None, count=200, near=50, seed=0, ex=None, scheduler="serial",
            workers=None, progress=True, write=True, cache=True):
    """Measure a table's certificate and store it in its attributes (see the module doc).

    write: store it (attributes, consolidated; the directory's manifest too when it lists
    the store); cache: reuse reference answers saved by an
    earlier run on the same samples (False: compute them afresh, as ``table check`` does).

    Returns the certificate dict: reference (model, L, its change from L - 1), samples,
    errors {U', Omega, S} (max over all samples and over the near-contact ones), targets,
    met (bool), seconds.
    """
    start = time.perf_counter()
    path = Path(path)
    table = Table(path)
    n, h = table.n, table.h
    L_ref = int(L_ref or orders(n, h)[1])
    if count < 200 or near < 50:
        raise ValueError(f"count and near must be >= 200 and >= 50, got {count} and {near}")
    if ex is None:
        with executor(scheduler, workers) as ex2:
            return certify(path, L_ref, count, near, seed, ex2, progress=progress, write=write,
                           cache=cache)
    x, p, gap = sample_certificate(n, h, count, near, seed, table.grid.c_end)
    work = work_dir(n, h, path.parent)
    ref = _reference_cached(work, n, h, L_ref, x, p, ex, progress, cache)
    low = _reference_cached(work, n, h, L_ref - 1, x, p, ex, progress, cache)
    got = table.response(x, p)
    scale = float(np.abs(ref[2][:, 0, 1]).max())
    nearby = gap < 1e-3

    def errs(a, b):
        du = np.abs(a[0] - b[0]).max(1)
        dw = np.abs(a[1] - b[1]).max(1)
        ds = np.abs(a[2] - b[2]).reshape(len(x), -1).max(1) / scale
        return {"U'": du, "Omega": dw, "S": ds}

    tab, own = errs(got, ref), errs(low, ref)
    goal = targets(n)
    cert = {
        "reference": {"model": "slit-multipole", "L": L_ref,
                      "change_from_L_minus_1": {k: float(v.max()) for k, v in own.items()}},
        "table": {"model": table.model, "options": table.options},
        "samples": {"count": count, "near_contact": near, "seed": seed,
                    "gap_ranges": [[1e-3, "midplane"], [1e-6, 1e-3]]},
        "scale": {"max_abs_Sxy": scale},
        "errors": {k: float(v.max()) for k, v in tab.items()},
        "errors_near_contact": {k: float(v[nearby].max()) for k, v in tab.items()},
        "units": {"U'": "gammadot d", "Omega": "gammadot", "S": "max |S_xy| of the samples"},
        "targets": goal,
        "met": bool(all(float(tab[k].max()) <= goal[k] for k in goal)),
        "measured": tablestore.now_iso(),
        "seconds": round(time.perf_counter() - start, 3),
    }
    if write:
        tablestore.record(path, {"certificate": cert})
    return cert
