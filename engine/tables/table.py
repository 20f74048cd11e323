"""Coefficient tables for reading: :class:`Table` and the lookup :func:`find_table`.

A table answers any (x, p) exactly as the engine would, up to interpolation
error: the 11 functions of (x, c) (chainslit.chain.orient) are interpolated on the
grid of :mod:`chainslit.tables.grid` by a tensor cubic B-spline (``order=3``, the
default; C2: smooth right-hand sides for adaptive integrators; not-a-knot
ends except at the midplane, where each function's parity fixes f' = 0 or
f'' = 0) or tensor linearly (``order=1``: cheaper, second order in the node
spacing, only C0) and the orientation dependence is reconstructed exactly.
Below eps_min the interpolant continues linearly in ln eps (the lubrication
asymptote), flagged by a status.
Layout and attributes of the stores: :mod:`chainslit.tables.store`; building:
:mod:`chainslit.tables.build`.  The public ``chainslit.open_table``
(:mod:`chainslit.tables.ondemand`) is :func:`find_table` plus an optional build of a
missing table.
"""
import copy
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike
from chainslit import flows
from chainslit.chain import geometry
from chainslit.chain.registry import resolve_options
from chainslit.tables import store as tablestore
from chainslit.tables.grid import SIGN_S1, SIGN_S4, check_order
from chainslit.tables.kernel import GEOM_FLOW, OUT_SIZE, STATUS_NAMES, table_batch, table_point


class TableNotFoundError(FileNotFoundError):
    """No table for the requested (model, options, n, h); the message lists those available."""


class IncompleteTableError(TableNotFoundError):
    """The store for the requested (n, h) was found but its build never finished (interrupted):
    a :class:`TableNotFoundError` (no usable table; ``open_table(..., build=...)`` resumes it)
    whose message names that store and the command that resumes it."""


def spline_matrix(m, end="not-a-knot"):
    """Collocation matrix (m + 2, m + 2) of the uniform cubic B-spline on nodes 0..m-1.

    Rows: not-a-knot at node 1 (fourth difference of the coefficients 0), the
    m interpolation conditions (c_{i-1} + 4 c_i + c_{i+1})/6 = f_i, and at the
    last node: not-a-knot, "clamped" (f' = 0) or "natural" (f'' = 0).
    """
    a = np.zeros((m + 2, m + 2))
    a[0, :5] = (1.0, -4.0, 6.0, -4.0, 1.0)
    for i in range(m):
        a[i + 1, i:i + 3] = (1.0 / 6.0, 4.0 / 6.0, 1.0 / 6.0)
    if end == "not-a-knot":
        a[m + 1, m - 3:] = (1.0, -4.0, 6.0, -4.0, 1.0)
    elif end == "clamped":
        a[m + 1, m - 1:] = (-0.5, 0.0, 0.5)
    elif end == "natural":
        a[m + 1, m - 1:] = (1.0, -2.0, 1.0)
    else:
        raise ValueError(f"end must be 'not-a-knot', 'clamped' or 'natural', got {end!r}")
    return a


MIDPLANE_PARITY = SIGN_S4 * SIGN_S1
"""f(h - x, c) = MIDPLANE_PARITY * f(x, c): u1, u2, u3 odd, the rest even."""


def gap_end_conditions(k):
    """Spline end condition at the midplane (s = 1) for each of k stored functions.

    Even functions have f' = 0 there, odd ones f = 0 and (x being linear in s
    to second order at s = 1, chainslit.tables.grid) f'' = 0; vn/eps has no parity.
    """
    ends = ["clamped" if sgn > 0 else "natural" for sgn in MIDPLANE_PARITY]
    return (ends + ["not-a-knot"] * k)[:k]


def spline_coefficients(values, gap_ends=None):
    """Tensor B-spline coefficients (m_s + 2, m_c + 2, k) interpolating values (m_s, m_c, k).

    ``gap_ends``: end condition at the last gap node per function (default
    not-a-knot); the tilt axis is not-a-knot at both ends.
    """
    values = np.asarray(values, dtype=float)
    m_s, m_c, k = values.shape
    gap_ends = ["not-a-knot"] * k if gap_ends is None else list(gap_ends)
    pad = np.zeros((m_s + 2, m_c, k))
    pad[1:-1] = values
    tmp = np.empty_like(pad)
    for end in set(gap_ends):
        sel = [i for i, e in enumerate(gap_ends) if e == end]
        block = pad[:, :, sel].reshape(m_s + 2, -1)
        tmp[:, :, sel] = np.linalg.solve(spline_matrix(m_s, end), block).reshape(
            m_s + 2, m_c, len(sel))
    pad = np.zeros((m_s + 2, m_c + 2, k))
    pad[:, 1:-1] = tmp
    rhs = np.moveaxis(pad, 1, 0).reshape(m_c + 2, -1)
    coef = np.linalg.solve(spline_matrix(m_c), rhs).reshape(m_c + 2, m_s + 2, k)
    return np.ascontiguousarray(np.moveaxis(coef, 0, 1))


def linear_coefficients(values):
    """Order-1 coefficients (m_s + 2, m_c + 2, k): the node values values (m_s, m_c, k)
    padded by one ghost layer on each side of both axes (coef[i + 1, j + 1] is node
    (i, j)).  The ghosts (linear extrapolation, 2 f_0 - f_1) only ever get weight 0
    in chainslit.tables.kernel; they keep every coefficient finite."""
    values = np.asarray(values, dtype=float)
    pad = np.pad(values, ((1, 1), (1, 1), (0, 0)), mode="reflect", reflect_type="odd")
    return np.ascontiguousarray(pad)


def interpolation_coefficients(values, order=3):
    """Coefficients of interpolation ``order`` (1 or 3) for node values (m_s, m_c, k).

    Order 3: :func:`spline_coefficients` with the midplane parity conditions
    (:func:`gap_end_conditions`); order 1: :func:`linear_coefficients`.
    """
    if check_order(order) == 1:
        return linear_coefficients(values)
    return spline_coefficients(values, gap_end_conditions(np.shape(values)[2]))


@dataclass(frozen=True)
class TableKernel:
    """Arrays for the compiled kernels of :mod:`chainslit.tables.kernel`.

    ``point(x, px, py, pz, coef, geom, out) -> status`` and
    ``batch(x, p, coef, geom, out, status)`` are njit functions; call them
    from njit code with ``coef`` and ``geom``.  ``out`` has ``out_size`` slots.
    """

    coef: np.ndarray
    geom: np.ndarray
    point: object = table_point
    batch: object = table_batch
    out_size: int = OUT_SIZE


@dataclass(frozen=True)
class TableEvaluation:
    """Table answers with diagnostics: U (m, 3), Omega (m, 3), S (m, 3, 3) as in
    :meth:`Table.response`; gap (m,) the chain gap (d); gap_rate (m,) d ln(gap)/dt
    of the nearest sphere (gammadot); status (m,) codes of chainslit.tables.kernel."""

    U: np.ndarray
    Omega: np.ndarray
    S: np.ndarray
    gap: np.ndarray
    gap_rate: np.ndarray
    status: np.ndarray


def _check_points(n, h, x, p, p_tol=geometry.P_TOL):
    """Validate vectorised (x, p); returns (x (m,), p (m, 3) normalised, scalar)."""
    try:
        xa = np.asarray(x, dtype=float)
        pa = np.asarray(p, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise ValueError("x and p must be numbers: x (m,) heights, p (m, 3) orientations") from None
    scalar = xa.ndim == 0
    if xa.ndim > 1:
        raise ValueError(f"x must be a number or a 1-d array of heights, got shape {xa.shape}")
    xs = np.atleast_1d(xa)
    if pa.shape == (3,) and scalar:
        pa = pa[None]
    if pa.ndim != 2 or pa.shape[1] != 3:
        raise ValueError(f"p must have shape (m, 3) (unit orientations), got shape {pa.shape}")
    if len(pa) != len(xs):
        raise ValueError(f"x and p must have the same length, got {len(xs)} and {len(pa)}")
    if not np.all(np.isfinite(xs)):
        i = int(np.argmin(np.isfinite(xs)))
        raise ValueError(f"x must be finite, got {float(xs[i])!r} at index {i}")
    if not np.all(np.isfinite(pa)):
        raise ValueError(f"p must be finite (index {int(np.argmin(np.isfinite(pa).all(1)))})")
    with np.errstate(over="ignore"):     # |p| ~ 1e308 overflows to inf: refused below
        norm = np.linalg.norm(pa, axis=1)
    bad = np.abs(norm - 1.0) > p_tol
    if bad.any():
        i = int(np.argmax(bad))
        raise ValueError(f"p must be unit vectors (| |p| - 1 | <= {p_tol:g}), got |p| = "
                         f"{float(norm[i])!r} at index {i}")
    pa = pa / norm[:, None]
    ext = 0.5 * (n - 1) * np.abs(pa[:, 0]) + 0.5
    extent = 2 * ext
    if np.any(extent >= h):
        i = int(np.argmax(extent >= h))
        raise ValueError(f"p: chain does not fit between the walls at index {i}: (n - 1)|p_x| + 1 = "
                         f"{extent[i]:.6g} >= h = {h:g}")
    gap = np.minimum(xs - ext, h - xs - ext)
    if np.any(gap <= 0):
        i = int(np.argmax(gap <= 0))
        raise ValueError(f"x: chain at x = {float(xs[i])!r} (index {i}) overlaps a wall: gap "
                         f"{gap[i]:.6g} (sphere diameters); the gap must be > 0")
    return np.ascontiguousarray(xs), np.ascontiguousarray(pa), scalar


class Table:
    """One coefficient table (read-only), the same "source" interface as :class:`chainslit.Direct`.

    Parameters
    ----------
    path : str or Path, a complete store written by ``chainslit tabulate``.
    order : int, interpolation order: 3 (tensor cubic B-spline, default) or 1
        (tensor linear between the nodes); ValueError naming ``order`` otherwise.
        The stored ``interpolation_error`` (meta) was measured for order 3.
    flow : the ambient flow of the answers (chainslit.flows; default the paper's shear).  A
        table holds the response to the unit shear drive (``drives``), so any flow linear in
        x that shears along y is answered from it (:meth:`with_flow`).

    Attributes
    ----------
    n, h, model, options : the chain, slit and model of the table.
    order : the interpolation order (1 or 3).
    flow, drives : the ambient flow of the answers and the drives the store holds.
    grid : :class:`chainslit.tables.grid.TableGrid` rebuilt from the store.
    meta : dict, the store's attributes (provenance, units, measured errors) plus ``path``.
    values : (n_gap, n_tilt, k) stored functions at the nodes (k = 11, or 12 with vn/eps).
    kernel : :class:`TableKernel` for compiled callers.
    """

    def __init__(self, path, require_complete=True, order=3, flow=None):
        order = check_order(order)
        flow = flows.check_flow(flow)
        zarr = tablestore._zarr()
        path = Path(path)
        if not (path / "zarr.json").is_file():
            raise FileNotFoundError(f"no table store at {path}")
        try:
            consolidated = _has_consolidated(path)
            root = zarr.open_group(str(path), mode="r", use_consolidated=consolidated)
            attrs = dict(root.attrs)
        except (ValueError, KeyError, TypeError, RuntimeError, OSError) as exc:
            raise _corrupt(path, exc) from None
        tablestore.check_schema(attrs, path)
        tablestore.verify_digest(path, attrs)
        if require_complete and (attrs.get("status") != "complete" or not consolidated):
            raise ValueError(f"table {path} is incomplete (interrupted build?); resume it with "
                             f"'chainslit tabulate' and the same arguments")
        self.path = path
        self.meta = dict(attrs, path=str(path), source="table")
        self.grid = tablestore.grid_of(attrs)
        self.n, self.h = int(attrs["n"]), float(attrs["h"])
        self.model = attrs["model"]
        self.options = dict(attrs.get("options", {}))
        self.lubricated = bool(attrs["lubricated"])
        try:
            self.values = np.asarray(root["values"][...])
        except (ValueError, KeyError, RuntimeError, OSError) as exc:
            raise _corrupt(path, exc, attrs) from None
        if np.isnan(self.values).any():
            raise ValueError(f"table {path} has missing tiles; resume it with 'chainslit tabulate'")
        self.order = order
        self.drives = tuple(attrs.get("drives", tablestore.DRIVES))
        self.kernel = TableKernel(coef=interpolation_coefficients(self.values, order),
                                  geom=self.grid.kernel_geometry(self.lubricated, order))
        self._bind(flow)

    def _bind(self, flow):
        """Make ``flow`` the ambient flow of this table's answers (its kernel's flow slots)."""
        flow.require_tabulated(self.h, f"a table of the drives {list(self.drives)}", self.drives)
        self.flow = flow
        grid_geom = self.kernel.geom[:GEOM_FLOW]
        self.kernel = TableKernel(coef=self.kernel.coef,
                                  geom=np.concatenate([grid_geom, flow.kernel_vector(self.h)]))
        self.meta["flow"] = flow.describe()

    def with_flow(self, flow):
        """The same table answering for another ambient flow (chainslit.flows): the stored
        response to the unit shear drive, scaled by the flow's shear rate, plus the flow's own
        velocity and angular velocity.  No data is copied."""
        flow = flows.check_flow(flow)
        if flow == self.flow:
            return self
        other = copy.copy(self)
        other.meta = dict(self.meta)
        other._bind(flow)
        return other

    def __repr__(self):
        flow = "" if self.flow == flows.DEFAULT else f"flow={self.flow!r}, "
        return (f"Table(n={self.n}, h={self.h:g}, model={self.model!r}, options={self.options}, "
                f"grid={self.grid.n_gap}x{self.grid.n_tilt}, order={self.order}, {flow}"
                f"path={str(self.path)!r})")

    def evaluate(self, x, p):
        """Vectorised answers with diagnostics (:class:`TableEvaluation`); no domain errors.

        x (m,), p (m, 3) unit orientations (not validated beyond shapes);
        configurations outside the table come back as NaN with their status.
        """
        xs = np.ascontiguousarray(np.atleast_1d(np.asarray(x, dtype=float)))
        ps = np.ascontiguousarray(np.asarray(p, dtype=float).reshape(-1, 3))
        if len(xs) != len(ps):
            raise ValueError(f"x and p must have the same length, got {len(xs)} and {len(ps)}")
        out = np.empty((len(xs), OUT_SIZE))
        status = np.empty(len(xs), dtype=np.int64)
        table_batch(xs, ps, self.kernel.coef, self.kernel.geom, out, status)
        return TableEvaluation(U=out[:, 0:3], Omega=out[:, 3:6], S=out[:, 6:15].reshape(-1, 3, 3),
                               gap=out[:, 15], gap_rate=out[:, 16], status=status)

    def response(self, x: ArrayLike, p: ArrayLike, *, return_status: bool = False):
        """U, Omega, S of chains at heights x with orientations p (same meaning as chain_response).

        Parameters
        ----------
        x : float or (m,), centre heights (d).
        p : (3,) or (m, 3), unit orientations.
        return_status : bool, keyword only; True appends the status of each answer
            (:data:`STATUS_NAMES`): 0 inside the table, 1 chain gap below the grid's
            eps_min, answered by extrapolation.

        Returns
        -------
        U (m, 3) in gammadot d (lab frame), Omega (m, 3) in gammadot, S (m, 3, 3)
        in eta gammadot d^3; single arrays (3,), (3,), (3, 3) for a scalar x.
        With ``return_status=True``: (U, Omega, S, status), status an int array (m,)
        (an int for a scalar x).
        Chain gaps below the grid's eps_min (1e-10 by default) are answered by
        linear extrapolation in ln(gap), the lubrication asymptote (status 1: its
        error grows as the gap shrinks, e.g. tens of percent at a gap of 1e-16);
        ask for ``return_status=True`` (or use :meth:`evaluate`) to see which.

        Raises
        ------
        ValueError naming the argument: shapes, non-finite values, |p| != 1, a
        chain that does not fit or overlaps a wall, or a jammed tilt outside
        the table (a chain longer than the slit, both ends within eps_min of
        the walls).
        """
        xs, ps, scalar = _check_points(self.n, self.h, x, p)
        ev = self.evaluate(xs, ps)
        outside = ev.status == 2
        if outside.any():
            i = int(np.argmax(outside))
            raise ValueError(f"p: tilt |p_x| = {abs(ps[i, 0]):.9g} at index {i} is beyond the "
                             f"table's c_end = {self.grid.c_end:.9g} (both chain ends within "
                             f"eps_min = {self.grid.eps_min:g} of the walls)")
        if not isinstance(return_status, (bool, np.bool_)):
            raise ValueError(f"return_status must be True or False, got {return_status!r}")
        if scalar:
            out = (ev.U[0], ev.Omega[0], ev.S[0])
            return (*out, int(ev.status[0])) if return_status else out
        return (ev.U, ev.Omega, ev.S, ev.status) if return_status else (ev.U, ev.Omega, ev.S)

    def dense(self, nx=32, ntheta=19, nphi=36):
        """The literal (x, theta, phi) grid over the whole channel.

        x: nx cell centres of (1/2, h - 1/2); theta in [0, pi] (ntheta nodes);
        phi in [0, 2 pi) (nphi nodes).  Returns a dict of arrays: x, theta,
        phi, U (nx, ntheta, nphi, 3), Omega (..., 3), S (..., 3, 3), gap, status;
        configurations that overlap a wall or lie outside the table are NaN.
        """
        for name, val, low in (("nx", nx, 1), ("ntheta", ntheta, 2), ("nphi", nphi, 1)):
            if not isinstance(val, (int, np.integer)) or val < low:
                raise ValueError(f"{name} must be an integer >= {low}, got {val!r}")
        xg = 0.5 + (np.arange(nx) + 0.5) * (self.h - 1.0) / nx
        th = np.linspace(0.0, math.pi, ntheta)
        ph = 2.0 * math.pi * np.arange(nphi) / nphi
        X, T, P = np.meshgrid(xg, th, ph, indexing="ij")
        p = np.stack([np.sin(T) * np.cos(P), np.sin(T) * np.sin(P), np.cos(T)], axis=-1)
        ev = self.evaluate(X.ravel(), p.reshape(-1, 3))
        shape = X.shape
        return {"x": xg, "theta": th, "phi": ph, "U": ev.U.reshape(shape + (3,)),
                "Omega": ev.Omega.reshape(shape + (3,)), "S": ev.S.reshape(shape + (3, 3)),
                "gap": ev.gap.reshape(shape), "status": ev.status.reshape(shape)}


def _corrupt(path, exc, attrs=None):
    """:class:`chainslit.tables.store.CorruptTableError` (a ValueError) for a store that cannot
    be read: one line naming the store, what is wrong and the command that repairs it."""
    return tablestore.corrupt_error(path, "corrupt or unreadable: "
                                    + tablestore.describe_exception(exc), attrs)


def _has_consolidated(path):
    """Whether the store's root metadata holds consolidated metadata."""
    import json

    meta = json.loads((Path(path) / "zarr.json").read_text())
    return meta.get("consolidated_metadata") is not None


def _table_from_store(path):
    """A :class:`Table` of a store whose tiles are complete but whose build is not finished."""
    return Table(path, require_complete=False)


# --------------------------------------------------------------------------
# lookup
# --------------------------------------------------------------------------
def available_tables(path=None):
    """Tables in ``path`` or, by default, in every directory of the lookup order.

    List of dicts (name, path, model, options, resolved_options, n, h, status);
    a store name found in an earlier directory hides the same name in a later
    one (see :func:`chainslit.tables.store.search_dirs`).
    """
    return _scan(path)[0]


def damaged_stores(path=None):
    """Stores in the lookup order (or ``path``) whose metadata cannot be read or that carry no
    identity: list of (path, :class:`chainslit.tables.store.CorruptTableError`)."""
    return _scan(path)[1]


_SCANNED = {}
"""Store path -> (identity of its zarr.json, attrs): :func:`_scan` reads a store's metadata
again only when that file changed (every write of the attributes replaces it)."""


def _store_attrs(p):
    """:func:`chainslit.tables.store.read_attrs` of ``p``, remembered while its zarr.json
    keeps its inode, size and modification time (a table lookup scans every store, and a
    view may look up dozens of systems at once)."""
    try:
        st = (p / "zarr.json").stat()
    except OSError:
        return tablestore.read_attrs(p)      # raises FileNotFoundError naming the store
    ident = (st.st_ino, st.st_size, st.st_mtime_ns)
    hit = _SCANNED.get(p)
    if hit is not None and hit[0] == ident:
        return dict(hit[1])
    attrs = tablestore.read_attrs(p)
    if len(_SCANNED) > 4096:
        _SCANNED.clear()
    _SCANNED[p] = (ident, dict(attrs))
    return attrs


def _scan(path=None):
    """(tables as :func:`available_tables`, damaged stores as :func:`damaged_stores`)."""
    out, seen, damaged = [], set(), []
    for directory in tablestore.search_dirs(path):
        if not directory.is_dir():
            continue
        for p in sorted(directory.glob("*.zarr")):
            if p.name in seen:
                continue
            try:
                attrs = _store_attrs(p)
            except tablestore.CorruptTableError as exc:
                damaged.append((p, exc))
                seen.add(p.name)
                continue
            except (ValueError, FileNotFoundError):
                continue
            seen.add(p.name)
            cert = attrs.get("certificate") or {}
            out.append({"name": p.name, "path": p, "model": attrs.get("model"),
                        "options": attrs.get("options", {}),
                        "resolved_options": attrs.get("resolved_options", {}),
                        "n": attrs.get("n"), "h": attrs.get("h"), "status": attrs.get("status"),
                        "converged": bool(attrs.get("construction")),
                        "certified": bool(cert.get("met")),
                        "drives": tuple(attrs.get("drives", tablestore.DRIVES))})
    return out, damaged


DEFAULT_MODELS = ("slit-multipole", "slit-fts")
"""What ``model=None`` looks for, in order: a converged slit-multipole table
(chainslit.tables.converged, carrying a certificate), then a slit-fts table with
the model's default options."""


def _holds(entry, drives):
    return set(drives) <= set(entry.get("drives", tablestore.DRIVES))


def _best(found, n, h, drives=tablestore.DRIVES):
    """The table ``model=None`` picks among ``found`` for (n, h) holding ``drives``, or None."""
    same = [e for e in found if e["n"] == n and math.isclose(float(e["h"]), h, rel_tol=1e-9)
            and e["status"] == "complete" and _holds(e, drives)]
    conv = sorted((e for e in same if e["model"] == DEFAULT_MODELS[0] and e["converged"]),
                  key=lambda e: (not e["certified"], -int(e["options"].get("L", 0))))
    if conv:
        return conv[0]
    fts = [e for e in same if e["model"] == "slit-fts"
           and e["resolved_options"] == resolve_options("slit-fts")]
    return fts[0] if fts else None


def locate_table(n: int, h: float, path: str | os.PathLike | None = None,
                 drives=tablestore.DRIVES) -> Path | None:
    """The store :func:`find_table` (``model=None``) opens for (n, h, drives), or None.

    Reads store attributes only (cached by file identity), not the values: a caller that
    needs the path, e.g. for a cache key or to hand to another process, pays milliseconds,
    not the tens of milliseconds of opening and verifying a table.  A damaged store that
    may be the one asked for raises as :func:`find_table` does.
    """
    n, h = geometry.check_n(n), geometry.check_h(h)
    found, damaged = _scan(tablestore.check_path(path))
    key = f"_N{n}_H{tablestore.format_h(h)}"
    for p, exc in damaged:
        if key + "_" in p.name or p.name.endswith(key + f"_s{tablestore.SCHEMA_VERSION}.zarr"):
            raise exc
    entry = _best(found, n, h, tuple(drives))
    return None if entry is None else Path(entry["path"])


def find_table(n: int, h: float, path: str | os.PathLike | None = None, model: str | None = None,
               order: int = 3, drives=tablestore.DRIVES, **options) -> "Table":
    """Find and open the table of a chain of n spheres in a slit h (lookup only: nothing is
    built; ``chainslit.open_table`` builds a missing one when asked to).

    Parameters
    ----------
    n : int, spheres in the chain; h : float, wall separation (d).
    path : directory of stores or the path of one store. Default: the lookup
        order ``$CHAINSLIT_TABLES``, the user table directory, the shipped set
        (:func:`chainslit.tables.store.search_dirs`); a given path is searched alone.
    model : str, the model the table was built with; **options : its options
        (default: the model's defaults), matched against the stored ones.
        None (default): the best table there is (:data:`DEFAULT_MODELS`): the
        converged, certified one where it exists, else slit-fts; ``Table.model``
        and ``Table.meta`` (construction, certificate) say which.  With options
        and no model, the options are slit-fts options.
    order : int, interpolation order of the returned table: 3 (tensor cubic
        B-spline, default) or 1 (tensor linear); see :class:`Table`.
    drives : the drives the table must hold (default the shear drive; ("shear",
        "poiseuille") for flows quadratic in x).

    Returns
    -------
    :class:`Table`

    Raises
    ------
    ValueError for a bad n, h, order, model or option, or an unknown schema version;
    :class:`TableNotFoundError` listing the (n, h) available otherwise.
    """
    n = geometry.check_n(n)
    h = geometry.check_h(h)
    path = tablestore.check_path(path)
    order = check_order(order)
    if model is None and options:
        model = "slit-fts"          # options without a model are slit-fts options, as before
    want = resolve_options(model, options) if model is not None else None
    if path is not None and (Path(path) / "zarr.json").is_file():
        table = Table(path, order=order)
        model = table.model if model is None else model
        if (table.n, table.model) != (n, model) or not math.isclose(table.h, h, rel_tol=1e-9):
            raise ValueError(f"path: the table at {path} is n = {table.n}, h = {table.h:g}, "
                             f"model {table.model!r}, not n = {n}, h = {h:g}, model {model!r}")
        return table
    found, damaged = _scan(path)
    key = f"_N{n}_H{tablestore.format_h(h)}"
    for p, exc in damaged:        # a damaged store that may be the one asked for: say so
        if key + "_" in p.name or p.name.endswith(key + f"_s{tablestore.SCHEMA_VERSION}.zarr"):
            raise exc
    if model is None:
        entry = _best(found, n, h, drives)
        if entry is not None:
            return Table(entry["path"], order=order)
        _raise_incomplete(found, n, h, model, want)
        raise TableNotFoundError(_drive_hint(drives) + _not_found(n, h, None, options, found,
                                                                 path))
    for entry in found:
        if (entry["n"] == n and math.isclose(float(entry["h"]), h, rel_tol=1e-9)
                and entry["model"] == model and entry["resolved_options"] == want
                and _holds(entry, drives)):
            return Table(entry["path"], order=order)
    raise TableNotFoundError(_drive_hint(drives) + _not_found(n, h, model, options, found, path))


def _drive_hint(drives):
    if "poiseuille" not in drives:
        return ""
    return ("no table holding the Poiseuille drive (a flow quadratic in x needs one; build it "
            "with open_table(..., flow=..., build='coarse') or 'chainslit tabulate --drives "
            "shear poiseuille'); ")


def _raise_incomplete(found, n, h, model, want):
    """Raise :class:`IncompleteTableError` for a store of (n, h) whose build did not finish and
    that would have been the answer (``model`` None: a slit-fts table at default options or a
    converged one), rather than report it as missing and list it among the "nearest"."""
    for e in found:
        if (e["n"] == n and math.isclose(float(e["h"]), h, rel_tol=1e-9)
                and e["status"] != "complete"
                and (e["model"] == model and e["resolved_options"] == want if model is not None
                     else (e["model"] == "slit-fts"
                           and e["resolved_options"] == resolve_options("slit-fts"))
                     or (e["model"] == DEFAULT_MODELS[0] and e["converged"]))):
            cmd = tablestore.repair_command(e["path"]) or "chainslit tabulate"
            raise IncompleteTableError(
                f"table {e['path']} for n = {n}, h = {h:g} is incomplete (status "
                f"{e['status']!r}: an interrupted build?); resume it with '{cmd}' (or "
                f"chainslit.open_table(..., build='coarse')), or remove it ('rm -r {e['path']}')")


def _not_found(n, h, model, options, found, path):
    """One short line: what is missing, the nearest tables, and the two ways out."""
    found = [e for e in found if e["status"] == "complete"]     # usable ones only
    same = [e for e in found if model is None or e["model"] == model] or found

    def distance(e):
        eh = float(e["h"])
        dh = abs(math.log(eh / h)) if math.isfinite(eh) and math.isfinite(h) else (
            0.0 if eh == h else 10.0)
        return (e["n"] != n, abs(e["n"] - n), dh)

    near = sorted(same, key=distance)[:3]
    listing = ", ".join(f"(n={e['n']}, h={float(e['h']):g})" for e in near) or "none"
    opts = "".join(f" --option {k}={v}" for k, v in options.items())
    where = "" if path is None else f" in {path}"
    what = f"model {model!r}" if model is not None else "any model"
    build = model or "slit-fts"
    return (f"no table for n = {n}, h = {h:g}, {what}{where}; nearest available: "
            f"{listing}; build one with 'chainslit tabulate --n {n} --h {h:g} --model {build}"
            f"{opts}' (or chainslit.open_table(..., build='coarse')), or use the direct engine "
            f"('--source direct')")


__all__ = ["IncompleteTableError", "Table", "TableEvaluation", "TableKernel", "TableNotFoundError",
           "find_table",
           "available_tables", "damaged_stores", "spline_coefficients", "linear_coefficients",
           "interpolation_coefficients", "STATUS_NAMES"]
