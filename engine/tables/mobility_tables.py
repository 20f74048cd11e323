"""Mobility tables: the chain's 6 x 6 mobility, its divergence and the Brownian stress field.

One zarr store per (model, options, n, h), kind ``chainslit-mobility-table``, on the same
grid (chainslit.tables.grid) and symmetry reduction as the coefficient tables (x <= h/2,
c = p_x >= 0; the rest by S1 and S4), in a ``mobility`` sub-folder of a table directory.

* ``values`` (n_gap, n_tilt, 27): the 27 functions of chainslit.chain.rigid_mobility.NODE_NAMES
  computed by the engine at the nodes (one rigid solve each); the contact-basis row
  m_aa, m_ay, m_az is stored divided by the gap, so that the normal mobility of the
  lowest sphere's contact point, which vanishes like the gap (squeeze), is the gap times a
  function that stays finite and smooth in ln(gap).
* ``derived`` (n_gap, n_tilt, 6): d_x, d_y, d_rz (the divergence D.M) and b_xx, b_xy, b_yy
  (the Brownian stress field D.S_F), per unit kT, obtained by central differences of the
  tensor cubic splines of ``values`` at the nodes (chainslit.chain.rigid_mobility.divergence_from),
  with steps of 1e-4 of the gap (translations) and of the gap over the half length
  (rotations), at most 1e-4.  Differentiating the splines, not the engine, keeps the
  drift consistent with the interpolated mobility (the equilibrium distribution is then
  uniform to the accuracy of the interpolation) and avoids the engine's near-field
  functions, which are not smooth on steps of 1e-10.

The compiled kernel (chainslit.tables.kernel.mobility_point) interpolates the 12 mobility
functions and the 6 derived ones and returns lab-frame M, d and B.  The build is tile by
tile, resumable, serial or on Dask, like the coefficient tables; the derived array and
the error measurement are written when every tile is present.  Docs: docs/brownian.md.
"""
import math
import time
from pathlib import Path

import numpy as np

from chainslit.chain import geometry
from chainslit.chain.registry import get_model, resolve_options
from chainslit.chain.rigid_mobility import (
    BSTRESS_NAMES,
    DRIFT_NAMES,
    EVEN,
    NODE_NAMES,
    body_fields,
    divergence_from,
    divergences,
    mobility,
    mobility_to_lab,
    stresslet_force_to_lab,
)
from chainslit.tables import store as tablestore
from chainslit.tables.build import is_lubricated, make_grid
from chainslit.tables.executors import executor
from chainslit.tables.kernel import G_LUBRICATED, MOB_OUT, mobility_batch, stored_batch
from chainslit.tables.table import spline_coefficients
from chainslit.tables.tiles import fill_tile, run_missing_tiles

SUBDIR = "mobility"
"""Sub-folder of a table directory holding the mobility stores."""
GAP_SCALED = 3
"""The first GAP_SCALED stored functions are divided by the gap."""
DEFAULT_MODEL = "slit-multipole"
DEFAULT_ORDER = {1: 10, 2: 6, 3: 6, 4: 6, 5: 6}
"""Multipole order L of the shipped mobility tables (the converged coefficient tables' orders)."""
DEFAULT_RESOLUTION = "coarse"
ERROR_TARGETS = {"mobility_max": 1e-3, "normal_mobility_max_rel": 1e-2,
                 "drift_translation_max": 1e-2, "drift_rotation_max": 1e-2,
                 "brownian_stress_max": 1e-2}
"""Targets of the measured interpolation error (:func:`measure_errors`)."""


def mobility_dirs(path=None):
    """Directories searched for mobility stores (``mobility`` under each table directory)."""
    return [d / SUBDIR for d in tablestore.search_dirs(path)]


def store_path(n, h, model, options, out):
    """Path of the mobility store of (model, options, n, h) in directory ``out``."""
    mdl = get_model(model)
    tag = tablestore.option_tag(resolve_options(mdl, options), resolve_options(mdl, {}))
    return Path(out) / tablestore.store_name(f"mobility-{model}", tag, n, h)


def node_values(n, h, x, c, eps, model, options, scaled=True):
    """The 27 stored functions at one node (the contact-basis row divided by the gap when
    ``scaled``: models with the sphere–wall squeeze)."""
    f = body_fields(n, h, float(x), float(c), model, **options)
    if scaled:
        f[:GAP_SCALED] /= eps
    return f


def _mobility_values(grid, attrs, x, c, eps):
    return node_values(grid.n, grid.h, x, c, eps, attrs["model"], attrs.get("options", {}),
                       bool(attrs["gap_scaled"]))


def compute_tile(path, tile):
    """Compute and write one tile of the mobility store at ``path`` unless it is complete."""
    return fill_tile(path, tile, _mobility_values, tablestore.MOBILITY_KIND)


# --------------------------------------------------------------------------
# evaluation of the splines of the stored functions (Python side)
# --------------------------------------------------------------------------
FLIP6 = np.array([-1.0, -1.0, 1.0, -1.0, -1.0, 1.0])
"""G of S4 (rotation by pi about e_z) acting on (U, Omega)."""


def folded(h, x, p):
    """(flip (m,), folded p (m, 3)): S4 where x > h/2 (p -> diag(-1, -1, 1) p), then S1."""
    flip = x > 0.5 * h
    q = np.where(flip[:, None], p * FLIP6[:3], p)
    q = np.where((q[:, 0] < 0)[:, None], -q, q)
    return flip, q


def spline_fields(n, h, coef, geom, x, p):
    """Lab-frame M (m, 6, 6) and S_F (m, 3, 3, 6) from the splines of all 27 functions."""
    x = np.ascontiguousarray(np.asarray(x, dtype=float))
    p = np.ascontiguousarray(np.asarray(p, dtype=float).reshape(-1, 3))
    out = np.empty((len(x), coef.shape[2]))
    status = np.empty(len(x), dtype=np.int64)
    flips = np.empty(len(x), dtype=np.int64)
    stored_batch(x, p, coef, geom, out, status, flips)
    flip, q = folded(h, x, p)
    eps = np.where(flip, h - x, x) - 0.5 - 0.5 * (n - 1) * q[:, 0]
    f = out.copy()
    if geom[G_LUBRICATED] > 0:
        f[:, :GAP_SCALED] *= eps[:, None]
    mob = mobility_to_lab(n, f[:, :12], q)
    sf = stresslet_force_to_lab(f[:, 12:], q)
    g = np.where(flip[:, None], FLIP6, 1.0)
    mob = mob * g[:, :, None] * g[:, None, :]
    g3 = g[:, :3]
    sf = sf * g3[:, :, None, None] * g3[:, None, :, None] * g[:, None, None, :]
    return mob, sf


def derived_values(grid, values, scaled):
    """(n_gap, n_tilt, 6) d and B (body frame, per unit kT) at the nodes from the splines of
    ``values`` (see the module docstring); ``scaled``: the a-row is divided by the gap."""
    n, h = grid.n, grid.h
    coef = spline_coefficients(values)
    geom = grid.kernel_geometry(scaled, 3)
    x, c, eps = grid.nodes()
    cc = np.broadcast_to(c[None, :], x.shape)
    xs, cs, es = x.ravel(), cc.ravel(), eps.ravel()
    p = np.stack([cs, np.sqrt(np.clip(1 - cs * cs, 0, None)), np.zeros_like(cs)], axis=1)
    half = 0.5 * (n - 1)
    dx = np.minimum(1e-4, 1e-4 * es)
    dr = np.minimum(1e-4, 1e-4 * es / half) if half > 0 else np.full_like(es, 1e-4)
    div, bst = divergence_from(lambda a, b: spline_fields(n, h, coef, geom, a, b), n, xs, p,
                               dx, dr)
    out = np.stack([div[:, 0], div[:, 1], div[:, 5], bst[:, 0, 0], bst[:, 0, 1], bst[:, 1, 1]],
                   axis=1)
    return out.reshape((*x.shape, 6))


# --------------------------------------------------------------------------
# the table
# --------------------------------------------------------------------------
class MobilityTable:
    """A complete mobility store (read-only).

    Attributes: n, h, model, options, grid, meta (attributes plus path), values (27 node
    functions), derived (6), ``coef``/``geom`` of the compiled kernel
    (chainslit.tables.kernel.mobility_point, 18 functions).
    """

    def __init__(self, path, require_complete=True):
        zarr = tablestore._zarr()
        path = Path(path)
        if not (path / "zarr.json").is_file():
            raise FileNotFoundError(f"no mobility store at {path}")
        try:
            root = zarr.open_group(str(path), mode="r")
            attrs = dict(root.attrs)
        except (ValueError, KeyError, TypeError, OSError) as exc:
            raise tablestore.corrupt_error(path, tablestore.describe_exception(exc)) from None
        tablestore.check_schema(attrs, path, tablestore.MOBILITY_KIND)
        tablestore.verify_digest(path, attrs)
        if require_complete and attrs.get("status") != "complete":
            raise ValueError(f"mobility table {path} is incomplete; resume it with "
                             f"'chainslit tabulate --mobility' and the same arguments")
        self.path = path
        self.meta = dict(attrs, path=str(path))
        self.grid = tablestore.grid_of(attrs)
        self.n, self.h = int(attrs["n"]), float(attrs["h"])
        self.model = attrs["model"]
        self.options = dict(attrs.get("options", {}))
        try:
            self.values = np.asarray(root["values"][...])
            self.derived = np.asarray(root["derived"][...]) if "derived" in root else None
        except (ValueError, KeyError, RuntimeError, OSError) as exc:
            raise tablestore.corrupt_error(path, tablestore.describe_exception(exc),
                                           attrs) from None
        if np.isnan(self.values).any():
            raise ValueError(f"mobility table {path} has missing tiles")
        self.scaled = bool(attrs["gap_scaled"])
        self.full_coef = spline_coefficients(self.values)
        self.geom = self.grid.kernel_geometry(self.scaled, 3)
        if self.derived is not None:
            self.coef = spline_coefficients(np.concatenate([self.values[..., :12], self.derived],
                                                           axis=2))

    def __repr__(self):
        return (f"MobilityTable(n={self.n}, h={self.h:g}, model={self.model!r}, "
                f"options={self.options}, grid={self.grid.n_gap}x{self.grid.n_tilt})")

    def evaluate(self, x, p):
        """(M (m, 6, 6), d (m, 6), B (m, 3, 3), gap (m,), status (m,)) from the kernel.

        M in the units of chainslit.chain.rigid_mobility; d and B per unit kT.
        """
        xs = np.ascontiguousarray(np.atleast_1d(np.asarray(x, dtype=float)))
        ps = np.ascontiguousarray(np.asarray(p, dtype=float).reshape(-1, 3))
        out = np.empty((len(xs), MOB_OUT))
        status = np.empty(len(xs), dtype=np.int64)
        mobility_batch(xs, ps, self.coef, self.geom, out, status)
        return (out[:, :36].reshape(-1, 6, 6), out[:, 36:42], out[:, 42:51].reshape(-1, 3, 3),
                out[:, 51], status)

    def free_rotational_mobility(self):
        """The free-space mobility of the chain for rotation about an axis perpendicular to
        it (1/(eta d^3)): D_r0 = kT times this (the unit of Pe = gammadot / D_r0)."""
        return free_rotational_mobility(self.n)


def free_rotational_mobility(n):
    """M_rr perpendicular to the axis of a free chain of n spheres (1/(eta d^3)); a sphere:
    1/pi (= 1/(8 pi eta a^3), a = 1/2).  Uses the free model (exact two-sphere near field)."""
    mob, _ = mobility(n, math.inf, 0.0, np.array([0.0, 0.0, 1.0]), "free")
    return float(mob[3, 3])


def open_mobility(n, h, path=None, model=None, build=None, **options):
    """The mobility table of (n, h): ``model`` (default: slit-multipole at the shipped order,
    else any) from the first directory of the lookup order holding one (``mobility/``
    under each table directory).  A missing table raises FileNotFoundError naming the ways
    out, or with ``build="coarse"|"default"`` is built (into ``path`` when given, else
    ``$CHAINSLIT_TABLES`` or the user table directory) and returned."""
    n, h = geometry.check_n(n), geometry.check_h(h)
    if build is not None and build not in ("coarse", "default"):
        raise ValueError(f"build must be None, 'coarse' or 'default', got {build!r}")
    found = []
    for d in mobility_dirs(path):
        for p in sorted(d.glob("*.zarr")) if d.is_dir() else []:
            try:
                attrs = tablestore.read_attrs(p, kind=tablestore.MOBILITY_KIND)
            except (ValueError, FileNotFoundError):
                continue
            if attrs.get("status") != "complete" or attrs.get("n") != n or \
                    not math.isclose(float(attrs.get("h")), h, rel_tol=1e-9):
                continue
            if model is not None and (attrs.get("model") != model or
                                      (options and attrs.get("options") != options)):
                continue
            found.append((attrs.get("model") != DEFAULT_MODEL, p))
    if not found and build is not None:
        rep = build_mobility(n, h, model=model, options=options or None, resolution=build,
                             out=path, scheduler="serial", check_samples=50)
        return MobilityTable(rep["path"])
    if not found:
        raise FileNotFoundError(
            f"no mobility table for n = {n}, h = {h:g}; build one with 'chainslit tabulate "
            f"--mobility --n {n} --h {h:g}' (about a minute for a short chain)")
    return MobilityTable(sorted(found)[0][1])


# --------------------------------------------------------------------------
# build and error measurement
# --------------------------------------------------------------------------
def mobility_for(source, mobility=None):
    """The mobility table for a coefficient source: ``mobility`` itself (checked: a
    MobilityTable of the source's (n, h) with derived fields), else the source's own model's
    table of (n, h), else any; ValueError naming ``source`` or ``mobility`` otherwise."""
    if mobility is not None:
        if not isinstance(mobility, MobilityTable):
            raise ValueError(f"mobility must be a MobilityTable, got {type(mobility).__name__}")
        mob = mobility
    else:
        try:      # the source's own model first, then any
            mob = open_mobility(int(source.n), float(source.h), model=getattr(source, "model", None))
        except FileNotFoundError:
            try:
                mob = open_mobility(int(source.n), float(source.h))
            except FileNotFoundError as exc:
                raise ValueError(f"source: no mobility data for n = {source.n}, h = "
                                 f"{float(source.h):g} ({exc})") from None
    if mob.n != int(source.n) or not math.isclose(mob.h, float(source.h), rel_tol=1e-9):
        raise ValueError(f"mobility: table is for n = {mob.n}, h = {mob.h:g}, the source for "
                         f"n = {source.n}, h = {float(source.h):g}")
    if mob.derived is None:
        raise ValueError(f"mobility: {mob.path} has no derived fields (unfinished build)")
    return mob


def _samples(n, h, count, seed, c_end):
    from chainslit.tables.converged import sample_certificate

    return sample_certificate(n, h, count, max(count // 4, 1), seed, c_end)


def contact_normal(n, h, x, p):
    """g (m, 6): the generalized vector whose mobility quadratic form g.M.g is the normal
    mobility of the contact point of the sphere nearest to a wall."""
    offs = geometry.sphere_offsets(n)
    heights = x[:, None] + offs[None, :] * p[:, :1]
    gaps = np.minimum(heights - 0.5, h - heights - 0.5)
    k = gaps.argmin(axis=1)
    d = offs[k][:, None] * p
    g = np.zeros((len(x), 6))
    g[:, 0] = 1.0
    g[:, 4] = d[:, 2]
    g[:, 5] = -d[:, 1]
    return g


def measure_errors(table, count=200, seed=0, fd_count=12, progress=False):
    """Interpolation error of a mobility table against the direct engine of its model.

    Random configurations (chain gap log-uniform in [1e-3, midplane] and, a quarter as
    many, in [1e-6, 1e-3]).  M: max |table - direct| over entries, each in units of
    sqrt(M0_ii M0_jj) (M0 the free chain's mobility); the contact-normal mobility g.M.g
    in relative terms.  d and B: against :func:`chainslit.chain.rigid_mobility.divergences` at
    ``fd_count`` of the configurations with gaps >= 1e-2, relative to the largest |d| of
    the translational and rotational parts and the largest |B| (floored at the free
    chain's mean translational and rotational mobility and its largest |S_F|).
    """
    from tqdm.auto import tqdm

    n, h = table.n, table.h
    x, p, gap = _samples(n, h, count, seed, table.grid.c_end)
    m_tab, d_tab, b_tab, _, _ = table.evaluate(x, p)
    ref = np.empty_like(m_tab)
    for i in tqdm(range(len(x)), desc="mobility check", disable=not progress, leave=False):
        ref[i] = mobility(n, h, x[i], p[i], table.model, **table.options)[0]
    free, _ = mobility(n, math.inf, 0.0, np.array([0.0, 0.0, 1.0]), "free")
    scale = np.sqrt(np.outer(np.diag(free), np.diag(free)))
    err_m = (np.abs(m_tab - ref) / scale).reshape(len(x), -1).max(axis=1)
    g = contact_normal(n, h, x, p)
    gn_ref = np.einsum("mi,mij,mj->m", g, ref, g)
    gn_tab = np.einsum("mi,mij,mj->m", g, m_tab, g)
    rel_n = np.abs(gn_tab - gn_ref) / np.abs(gn_ref)
    near = gap < 1e-3
    far = np.flatnonzero(gap >= 1e-2)[:fd_count]
    d_ref = np.empty((len(far), 6))
    b_ref = np.empty((len(far), 3, 3))
    for j, i in enumerate(far):
        _, _, d_ref[j], b_ref[j] = divergences(n, h, x[i], p[i], table.model, **table.options)
    diag = np.diag(free)
    _, sf_free = mobility(n, math.inf, 0.0, np.array([0.0, 0.0, 1.0]), "free")
    dt = max(np.abs(d_ref[:, :3]).max(), diag[:3].mean())
    dr = max(np.abs(d_ref[:, 3:]).max(), diag[3:].mean())
    db = max(np.abs(b_ref).max(), np.abs(sf_free).max(), 1e-300)
    out = {
        "samples": len(x), "near_contact": int(near.sum()), "seed": int(seed),
        "mobility_max": float(err_m.max()),
        "mobility_max_near_contact": float(err_m[near].max()) if near.any() else None,
        "normal_mobility_max_rel": float(rel_n.max()),
        "normal_mobility_max_rel_near_contact": float(rel_n[near].max()) if near.any() else None,
        "divergence_samples": len(far),
        "drift_translation_max": float(np.abs(d_tab[far, :3] - d_ref[:, :3]).max() / dt),
        "drift_rotation_max": float(np.abs(d_tab[far, 3:] - d_ref[:, 3:]).max() / dr),
        "brownian_stress_max": float(np.abs(b_tab[far] - b_ref).max() / db),
        "units": "M entries in units of sqrt(M0_ii M0_jj), M0 the free chain's mobility; "
                 "normal mobility relative; d (translation, rotation) and B in units of the "
                 "larger of their largest sampled size and the free chain's mean M0_tt, "
                 "M0_rr and largest |S_F|",
        "targets": dict(ERROR_TARGETS),
    }
    out["pass"] = bool(all(out[k] <= v for k, v in ERROR_TARGETS.items()))
    return out


def write_derived(path):
    """(Re)compute the ``derived`` array of the store at ``path`` from its ``values`` (no
    engine calls: the splines' central differences, :func:`derived_values`)."""
    zarr = tablestore._zarr()
    attrs = tablestore.read_attrs(path, kind=tablestore.MOBILITY_KIND)
    root = zarr.open_group(str(path), mode="r+", use_consolidated=False)
    values = np.asarray(root["values"][...])
    derived = derived_values(tablestore.grid_of(attrs), values, bool(attrs["gap_scaled"]))
    if "derived" in root:
        del root["derived"]
    arr = tablestore.create_array(root, "derived", shape=derived.shape, chunks=derived.shape,
                                  dtype="float64", fill_value=np.nan,
                                  dimension_names=("gap", "tilt", "derived_function"))
    arr[...] = derived
    arr.attrs.update({"functions": list(DRIFT_NAMES + BSTRESS_NAMES),
                      "long_name": "divergence of M and Brownian stress field per unit kT"})


def _mobility_chunk(n, h, model, options, x, p):
    return np.stack([mobility(n, h, xi, pi, model, **options)[0] for xi, pi in zip(x, p, strict=True)])


def certify(path, L_ref=None, count=200, near=50, seed=0, scheduler="serial", workers=None,
            write=True):
    """Certificate of a mobility table: its lookups against slit-multipole at order L_ref
    (default chainslit.tables.converged.REFERENCE_ORDER) at ``count`` configurations with
    the chain gap log-uniform in [1e-3, midplane] and ``near`` in [1e-6, 1e-3]
    (chainslit.tables.converged.sample_certificate), with the reference's own change from
    L_ref - 1.  Errors: M entries in units of sqrt(M0_ii M0_jj) (M0 the free chain's
    mobility), the contact-normal mobility relative.  Target: 1e-3 on M (the coefficient
    tables' target); stored in the attributes and the directory's manifest."""
    from chainslit.tables.converged import REFERENCE_ORDER, sample_certificate

    start = time.perf_counter()
    table = MobilityTable(path)
    n, h = table.n, table.h
    L_ref = int(L_ref or REFERENCE_ORDER[n])
    x, p, gap = sample_certificate(n, h, count, near, seed, table.grid.c_end)
    chunks = [(n, h, "slit-multipole", {"L": L}, x[i:i + 16], p[i:i + 16])
              for L in (L_ref, L_ref - 1) for i in range(0, len(x), 16)]
    with executor(scheduler, workers) as ex:
        blocks = list(ex.run(_mobility_chunk, chunks))
    half = len(blocks) // 2
    ref, low = np.concatenate(blocks[:half]), np.concatenate(blocks[half:])
    m_tab = table.evaluate(x, p)[0]
    free, _ = mobility(n, math.inf, 0.0, np.array([0.0, 0.0, 1.0]), "free")
    scale = np.sqrt(np.outer(np.diag(free), np.diag(free)))
    g = contact_normal(n, h, x, p)

    def errs(a, b):
        em = (np.abs(a - b) / scale).reshape(len(x), -1).max(axis=1)
        gn_a, gn_b = (np.einsum("mi,mij,mj->m", g, m, g) for m in (a, b))
        return em, np.abs(gn_a - gn_b) / np.abs(gn_b)

    tab_m, tab_n = errs(m_tab, ref)
    own_m, own_n = errs(low, ref)
    nearby = gap < 1e-3
    cert = {"reference": {"model": "slit-multipole", "L": L_ref,
                          "change_from_L_minus_1": {"M": float(own_m.max()),
                                                    "normal_mobility": float(own_n.max())}},
            "table": {"model": table.model, "options": table.options},
            "samples": {"count": count, "near_contact": near, "seed": seed,
                        "gap_ranges": [[1e-3, "midplane"], [1e-6, 1e-3]]},
            "errors": {"M": float(tab_m.max()), "normal_mobility": float(tab_n.max())},
            "errors_near_contact": {"M": float(tab_m[nearby].max()),
                                    "normal_mobility": float(tab_n[nearby].max())},
            "units": {"M": "sqrt(M0_ii M0_jj), M0 the free chain's mobility",
                      "normal_mobility": "relative"},
            "targets": {"M": 1e-3}, "met": bool(tab_m.max() <= 1e-3),
            "measured": tablestore.now_iso(), "seconds": round(time.perf_counter() - start, 3)}
    if write:
        tablestore.update_attrs(path, {"certificate": cert})
        tablestore.consolidate(path)
        tablestore.write_manifest(Path(path).parent)
    return cert


def build_mobility(n, h, model=None, options=None, resolution=DEFAULT_RESOLUTION, out=None,
                   scheduler=None, workers=None, progress=True, check_samples=200, seed=0,
                   command=None, manifest=True):
    """Build (or resume) the mobility table of (model, options, n, h) in ``out/mobility``.

    Defaults: slit-multipole at :data:`DEFAULT_ORDER`, the ``coarse`` grid of the
    coefficient tables, ``out`` the user table directory.  Returns a dict: path, tiles,
    computed, seconds, errors.
    """
    n, h = geometry.check_n(n), geometry.check_h(h)
    if not math.isfinite(h):
        raise ValueError("h must be finite for a mobility table (tabulate free space as a "
                         "wide slit with model='free')")
    model = model or DEFAULT_MODEL
    options = dict(options or ({"L": DEFAULT_ORDER.get(n, 4)} if model == DEFAULT_MODEL else {}))
    resolved = resolve_options(get_model(model), options)
    grid_scaled = is_lubricated(model, h, resolved)
    grid = make_grid(n, h, resolution, grid_scaled)
    if grid.jammed:
        raise ValueError(f"h = {h:g}: mobility tables need a slit wider than the chain "
                         f"(h > n - 1 + 1 = {n}); this one is jammed")
    out = Path(out) if out is not None else tablestore.build_dir()
    folder = out / SUBDIR
    path = store_path(n, h, model, options, folder)
    with tablestore.build_lock(path):
        return _build_mobility_locked(n, h, model, options, resolution, resolved, grid_scaled,
                                      grid, folder, path, scheduler, workers, progress,
                                      check_samples, seed, command, manifest)


def _build_mobility_locked(n, h, model, options, resolution, resolved, grid_scaled, grid,
                           folder, path, scheduler, workers, progress, check_samples, seed,
                           command, manifest):
    """:func:`build_mobility` once it holds the store's build lock."""
    from chainslit.tables.build import clear_interrupted

    clear_interrupted(path)
    if path.exists():
        attrs = tablestore.read_attrs(path, kind=tablestore.MOBILITY_KIND)
        if attrs.get("grid") != tablestore.jsonable(grid.to_attrs()) or \
                attrs.get("resolved_options") != tablestore.jsonable(resolved):
            raise ValueError(f"out: {path} exists with another grid or options; delete it")
        tablestore.repair_coordinates(path, grid)
        if attrs.get("status") == "complete" and not tablestore.damaged_tiles(path, grid) \
                and "derived" in _group_keys(path) and not _damaged_derived(path):
            return {"path": path, "tiles": len(grid.tiles), "computed": [], "seconds": 0.0,
                    "errors": attrs.get("interpolation_error")}
    else:
        header = {"model": model, "options": options, "resolved_options": resolved, "n": n,
                  "h": float(h), "lubricated": grid_scaled, "content": "mobility",
                  "command": command or f"build_mobility(n={n}, h={h}, model={model!r}, "
                                        f"options={options}, resolution={resolution!r})",
                  "git_commit": tablestore.git_commit(), "created": tablestore.now_iso(),
                  "gap_scaled": list(NODE_NAMES[:GAP_SCALED]) if grid_scaled else [],
                  "derived_functions": list(DRIFT_NAMES + BSTRESS_NAMES),
                  "units_mobility": {"tt": "1/(eta d)", "tr": "1/(eta d^2)",
                                     "rr": "1/(eta d^3)", "S_F": "d per force, 1 per torque",
                                     "derived": "per unit kT: M / d and S_F / d"},
                  "symmetry": "x <= h/2 and c >= 0 stored; S1 and S4 give the rest"}
        tablestore.create_store(path, grid, header, names=NODE_NAMES,
                                kind=tablestore.MOBILITY_KIND)
    start = time.perf_counter()
    with executor(scheduler, workers) as ex:
        _, computed = run_missing_tiles(
            ex, path, grid, compute_tile, f"mobility n={n} h={h:g}", progress,
            message="tiles still missing in {path} after the build")
    write_derived(path)
    seconds = time.perf_counter() - start
    table = MobilityTable(path, require_complete=False)
    errors = measure_errors(table, check_samples, seed, progress=progress) if check_samples \
        else None
    tablestore.update_attrs(path, {"status": "complete", "interpolation_error": errors,
                                   "build": {"seconds": round(seconds, 3),
                                             "finished": tablestore.now_iso(),
                                             "tiles_computed_last_run": len(computed)}})
    tablestore.consolidate(path)
    if manifest:
        tablestore.write_manifest(folder)
    else:
        tablestore.refresh_manifest(path)
    return {"path": path, "tiles": len(grid.tiles), "computed": computed, "seconds": seconds,
            "errors": errors}


def _group_keys(path):
    return set(tablestore._zarr().open_group(str(path), mode="r",
                                             use_consolidated=False).array_keys())


def _damaged_derived(path):
    """Whether the ``derived`` array fails its checksum or decoding (write_derived redoes it)."""
    try:
        tablestore._zarr().open_array(str(Path(path) / "derived"), mode="r")[...]
    except Exception:  # any decode failure
        return True
    return False


__all__ = [
    "EVEN",
    "MobilityTable",
    "build_mobility",
    "free_rotational_mobility",
    "measure_errors",
    "open_mobility",
]
