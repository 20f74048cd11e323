"""Zarr v3 stores of coefficient tables: layout, attributes, provenance, manifest.

One store (a zarr group) per (model, options, n, h), named by
:func:`store_name`.  Layout:

* ``values`` (n_gap, n_tilt, k), float64, NaN fill, chunks = tiles of the
  grid (``tile_gap``, ``tile_tilt``, k): the stored functions at the grid
  nodes (:func:`stored_names`: the 11 body functions, plus vn/eps with the
  sphere–wall squeeze, k = 12; units in its attributes).  A tile that was not
  computed reads as NaN and can never pass for data.
* coordinates ``s`` (n_gap,), ``chi`` (n_tilt,), ``c`` (n_tilt,),
  ``x`` and ``eps`` (n_gap, n_tilt), each with ``units`` and ``long_name``.
* group attributes: ``schema_version``, ``model``, ``options`` (as given),
  ``resolved_options``, ``n``, ``h``, ``grid`` (:meth:`TableGrid.to_attrs`),
  ``stored_functions``, ``transforms``, ``units``, ``engine_version``,
  ``git_commit``, ``command``, ``build``, ``status`` and, once measured,
  ``interpolation_error``.

Consolidated metadata is written last, when the store is complete.
"""
import datetime
import hashlib
import json
import math
import os
import subprocess
import warnings
from pathlib import Path

import numpy as np
from chainslit.chain.orient import FUNCTION_NAMES
from chainslit.tables.grid import TableGrid

SCHEMA_VERSION = 1
STORE_KIND = "chainslit-coefficient-table"
MOBILITY_KIND = "chainslit-mobility-table"
"""Kind of the mobility stores of chainslit.tables.mobility (same layout, other functions)."""
KINDS = (STORE_KIND, MOBILITY_KIND)
MANIFEST_NAME = "manifest.json"
ENV_DIR = "CHAINSLIT_TABLES"
"""Environment variable naming a table directory searched before the user's and the shipped set."""

UNITS = {
    "length": "d (sphere diameter)", "time": "1/gammadot", "viscosity": "eta",
    "U": "gammadot d", "Omega": "gammadot", "S": "eta gammadot d^3",
    "x": "d", "eps": "d", "c": "1 (tilt cosine p_x)",
}


def function_units(name):
    """Units of a stored function."""
    if name == "vn_over_gap" or name.startswith("w"):
        return "gammadot"
    return "eta gammadot d^3" if name.startswith("s") else "gammadot d"


def stored_names(lubricated):
    """Names of the stored functions: FUNCTION_NAMES, plus "vn_over_gap" with the squeeze."""
    return FUNCTION_NAMES + (("vn_over_gap",) if lubricated else ())


TRANSFORMS = {
    "vn_over_gap": "q = vn/eps (gammadot), vn = u1 + (n-1)/2 sqrt(1-c^2) (w3 + 1/2) the "
                   "lowest sphere's normal velocity over cos(psi); near contact vn vanishes "
                   "like eps (squeeze), q is smooth in ln eps. Read back: u1 = b (eps q - "
                   "(n-1)/2 sqrt(1-c^2)(w3 + 1/2)) + (1 - b) u1 with b = 1/(1 + (eps/"
                   "blend_gap)^2), so u1 keeps the accuracy of each interpolant where it is "
                   "good and the normal velocity keeps its relative accuracy as eps -> 0",
}


def shipped_dir():
    """Directory of the shipped tables.

    A wheel installs them as package data (``chainslit/shipped_tables``); in a
    checkout (editable install) they are the repository's ``tables/`` folder,
    beside the package folder ``engine/``.
    """
    package = Path(__file__).resolve().parents[1]
    installed = package / "shipped_tables"
    return installed if installed.is_dir() else package.parent / "tables"


def user_dir():
    """The user's table directory: ``$XDG_DATA_HOME/chainslit/tables`` (default ~/.local/share)."""
    base = os.environ.get("XDG_DATA_HOME") or str(Path.home() / ".local" / "share")
    return Path(base) / "chainslit" / "tables"


def search_dirs(path=None):
    """Directories searched for tables, first match wins.

    ``path`` when given (and then only it); otherwise ``$CHAINSLIT_TABLES`` (if
    set), the user table directory, the shipped set.
    """
    if path is not None:
        return [Path(path)]
    env = os.environ.get(ENV_DIR)
    dirs = ([Path(env)] if env else []) + [user_dir(), shipped_dir()]
    out = []
    for d in dirs:
        if d not in out:
            out.append(d)
    return out


def build_dir():
    """Where tables built by users go by default: ``$CHAINSLIT_TABLES`` or the user directory."""
    env = os.environ.get(ENV_DIR)
    return Path(env) if env else user_dir()


def format_h(h):
    """Wall separation in a store name: ``4``, ``2.5``, ``1.01``."""
    return f"{float(h):.10g}"


def store_name(model, tag, n, h):
    """``{model}_N{n}_H{h}{tag}_s{schema}.zarr``; ``tag`` from :func:`option_tag`."""
    return f"{model}_N{int(n)}_H{format_h(h)}{tag}_s{SCHEMA_VERSION}.zarr"


def option_tag(resolved, defaults):
    """``_key-value`` for every resolved option that differs from the model default."""
    parts = [f"_{k}-{resolved[k]}" for k in sorted(resolved) if resolved[k] != defaults.get(k)]
    return "".join(parts)


def git_commit():
    """``git rev-parse HEAD`` of the engine's checkout, or "unknown"."""
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=Path(__file__).resolve().parent,
                             capture_output=True, text=True, timeout=10, check=False)
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    sha = out.stdout.strip()
    return sha if out.returncode == 0 and len(sha) >= 7 else "unknown"


def now_iso():
    """Current UTC time, ISO 8601."""
    return datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")


def jsonable(value):
    """Plain-JSON copy of ``value`` (numpy scalars and arrays converted; inf/nan as strings)."""
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [jsonable(v) for v in (value.tolist() if isinstance(value, np.ndarray) else value)]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        value = float(value)
        return value if math.isfinite(value) else str(value)
    return value


def _zarr():
    import zarr

    return zarr


# --------------------------------------------------------------------------
# create / open
# --------------------------------------------------------------------------
def create_store(path, grid, header, names=None, kind=STORE_KIND):
    """Create an empty store at ``path`` (must not exist): arrays with NaN fill and coordinates.

    ``header`` holds the attributes known before the build (model, options, ...);
    ``names`` the stored functions (default :func:`stored_names`), ``kind`` the store kind.
    Returns the zarr group.
    """
    zarr = _zarr()
    path = Path(path)
    if path.exists():
        raise ValueError(f"out: a store already exists at {path}")
    path.parent.mkdir(parents=True, exist_ok=True)
    root = zarr.open_group(str(path), mode="w-")
    names = list(names) if names is not None else stored_names(header["lubricated"])
    k = len(names)
    vals = root.create_array("values", shape=(grid.n_gap, grid.n_tilt, k),
                             chunks=(grid.tile_gap, grid.tile_tilt, k), dtype="float64",
                             fill_value=np.nan, dimension_names=("gap", "tilt", "function"))
    vals.attrs.update({"long_name": "stored functions at the grid nodes",
                       "functions": list(names),
                       "units": [function_units(f) for f in names]})
    x, c, eps = grid.nodes()
    s, chi = grid.axes()
    coords = {
        "s": (s, ("gap",), "1", "gap coordinate ln(eps/eps_min)/ln(eps_top(c)/eps_min)"),
        "chi": (chi, ("tilt",), "1", "tilt coordinate (chainslit.tables.grid)"),
        "c": (c, ("tilt",), UNITS["c"], "tilt cosine p_x of the nodes"),
        "x": (x, ("gap", "tilt"), UNITS["x"], "centre height of the node configurations"),
        "eps": (eps, ("gap", "tilt"), UNITS["eps"], "gap of the lowest sphere to the lower wall"),
    }
    for name, (data, dims, units, long_name) in coords.items():
        arr = root.create_array(name, shape=data.shape, chunks=data.shape, dtype="float64",
                                fill_value=np.nan, dimension_names=dims)
        arr[...] = data
        arr.attrs.update({"units": units, "long_name": long_name})
    _index_coordinates(root, s, chi, names)
    attrs = dict(header)
    attrs.update({"schema_version": SCHEMA_VERSION, "kind": kind, "grid": grid.to_attrs(),
                  "stored_functions": list(names),
                  "transforms": {k: TRANSFORMS[k] for k in names if k in TRANSFORMS},
                  "units": UNITS, "status": "incomplete"})
    root.attrs.update(jsonable(attrs))
    return root


XARRAY_COORDINATES = "s chi c x eps"
"""Non-index coordinates of ``values`` (its ``coordinates`` attribute, read by xarray)."""


def _index_coordinates(root, s, chi, names):
    """Index coordinates named as the dimensions (gap = s, tilt = chi, function = the stored
    names) and the ``coordinates`` attribute, so that ``xarray.open_zarr`` labels everything."""
    for name, data, units, long_name in (
            ("gap", s, "1", "gap coordinate s of the nodes (as the array s)"),
            ("tilt", chi, "1", "tilt coordinate chi of the nodes (as the array chi)")):
        if name not in root:
            arr = root.create_array(name, shape=data.shape, chunks=data.shape, dtype="float64",
                                    dimension_names=(name,))
            arr[...] = data
            arr.attrs.update({"units": units, "long_name": long_name})
    if "function" not in root:
        arr = root.create_array("function", shape=(len(names),), dtype=str,
                                dimension_names=("function",))
        arr[...] = np.array(list(names))
        arr.attrs.update({"long_name": "stored function", "units_of_each":
                          [function_units(f) for f in names]})
    root["values"].attrs.update({"coordinates": XARRAY_COORDINATES})


def describe_for_xarray(path):
    """Add the index coordinates of :func:`_index_coordinates` to an existing store (metadata
    and three small arrays; the values are untouched) and consolidate it again."""
    root = _zarr().open_group(str(path), mode="r+", use_consolidated=False)
    if {"gap", "tilt", "function"} <= set(root.array_keys()) and \
            root["values"].attrs.get("coordinates") == XARRAY_COORDINATES:
        return False
    s, chi = np.asarray(root["s"][...]), np.asarray(root["chi"][...])
    _index_coordinates(root, s, chi, list(root.attrs["stored_functions"]))
    consolidate(path)
    return True


def read_attrs(path, consolidated=False, kind=STORE_KIND):
    """Group attributes of the store at ``path`` (checked kind and schema version;
    ``kind`` None accepts every kind of :data:`KINDS`)."""
    zarr = _zarr()
    path = Path(path)
    if not (path / "zarr.json").is_file():
        raise FileNotFoundError(f"no zarr store at {path}")
    root = zarr.open_group(str(path), mode="r", use_consolidated=consolidated or None)
    attrs = dict(root.attrs)
    check_schema(attrs, path, kind)
    return attrs


def check_schema(attrs, path, kind=STORE_KIND):
    """ValueError unless ``attrs`` describe a store of ``kind`` (None: any of :data:`KINDS`)
    and of this engine's schema version."""
    if attrs.get("kind") not in ((kind,) if kind else KINDS):
        want = "chainslit coefficient table" if kind == STORE_KIND else f"{kind or 'chainslit'} store"
        raise ValueError(f"{path} is not a {want} (kind {attrs.get('kind')!r})")
    version = attrs.get("schema_version")
    if version != SCHEMA_VERSION:
        raise ValueError(f"table {path} has schema_version {version!r}; this engine reads "
                         f"schema_version {SCHEMA_VERSION} (rebuild it with chainslit tabulate)")


def grid_of(attrs):
    """The :class:`TableGrid` written in the attributes."""
    return TableGrid.from_attrs(attrs["grid"])


def update_attrs(path, updates):
    """Merge ``updates`` into the group attributes (store opened without consolidation)."""
    zarr = _zarr()
    root = zarr.open_group(str(path), mode="r+", use_consolidated=False)
    root.attrs.update(jsonable(updates))


def consolidate(path):
    """Write the consolidated metadata (the last step of every write).

    zarr warns that consolidated metadata is not yet part of the v3
    specification; the project's conventions ask for it, so that one warning
    is silenced here.
    """
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Consolidated metadata", category=UserWarning)
        _zarr().consolidate_metadata(str(path))


def open_values(path, mode="r"):
    """The ``values`` array (unconsolidated open, for builders and checks)."""
    zarr = _zarr()
    return zarr.open_array(str(Path(path) / "values"), mode=mode)


def missing_tiles(path, grid):
    """Tiles with any NaN (or an unreadable chunk): those a build still has to compute."""
    arr = open_values(path)
    out = []
    for tile in grid.tiles:
        gs, ts = grid.tile_slices(tile)
        try:
            block = arr[gs, ts, :]
        except Exception:  # a damaged chunk file counts as missing
            out.append(tile)
            continue
        if np.isnan(block).any():
            out.append(tile)
    return out


# --------------------------------------------------------------------------
# checksums and manifest
# --------------------------------------------------------------------------
def store_files(path):
    """Relative paths of all files of a store, sorted."""
    path = Path(path)
    return sorted(str(p.relative_to(path)) for p in path.rglob("*") if p.is_file())


def checksum(path):
    """sha256 over the sorted (relative path, bytes) of every file of the store."""
    path = Path(path)
    digest = hashlib.sha256()
    for rel in store_files(path):
        digest.update(rel.encode())
        digest.update(b"\0")
        digest.update((path / rel).read_bytes())
        digest.update(b"\0")
    return digest.hexdigest()


def store_bytes(path):
    """Total size of the store's files (bytes)."""
    path = Path(path)
    return sum((path / rel).stat().st_size for rel in store_files(path))


def manifest_entry(path):
    """Manifest record of one complete store."""
    path = Path(path)
    attrs = read_attrs(path, consolidated=True, kind=None)
    err = attrs.get("interpolation_error") or {}
    return jsonable({
        "name": path.name, "model": attrs["model"], "options": attrs.get("options", {}),
        "resolved_options": attrs.get("resolved_options", {}), "n": attrs["n"], "h": attrs["h"],
        "schema_version": attrs["schema_version"], "status": attrs.get("status"),
        "grid": {k: attrs["grid"][k] for k in ("n_gap", "n_tilt", "eps_min")},
        "sha256": checksum(path), "bytes": store_bytes(path),
        "build_seconds": attrs.get("build", {}).get("seconds"),
        "max_error": err.get("summary"), "certificate": _certificate_summary(attrs),
        "construction": (attrs.get("construction") or {}).get("method"),
        "command": attrs.get("command"),
        "engine_version": attrs.get("engine_version"), "git_commit": attrs.get("git_commit"),
    })


def _certificate_summary(attrs):
    """The manifest's short form of a store's certificate (None when it has none)."""
    cert = attrs.get("certificate")
    if not cert:
        return None
    return {"errors": cert["errors"], "reference_L": cert["reference"]["L"],
            "reference_change": cert["reference"]["change_from_L_minus_1"],
            "targets": cert["targets"], "met": cert["met"]}


def write_manifest(directory):
    """(Re)write ``directory/manifest.json`` listing every table store in it; returns the dict."""
    directory = Path(directory)
    entries = []
    for p in sorted(directory.glob("*.zarr")):
        try:
            entries.append(manifest_entry(p))
        except (ValueError, FileNotFoundError, KeyError) as exc:
            entries.append({"name": p.name, "error": str(exc)})
    manifest = {"schema_version": SCHEMA_VERSION, "written": now_iso(),
                "total_bytes": sum(e.get("bytes", 0) for e in entries), "tables": entries}
    (directory / MANIFEST_NAME).write_text(json.dumps(manifest, indent=1) + "\n")
    return manifest


def read_manifest(directory):
    """The manifest dict of ``directory`` (empty tables list when absent)."""
    f = Path(directory) / MANIFEST_NAME
    if not f.is_file():
        return {"tables": []}
    return json.loads(f.read_text())


def record(path, updates):
    """Store measured ``updates`` in a complete store: merge them into its attributes,
    consolidate, and rewrite its directory's manifest when the store is listed there (so the
    manifest's checksum and summaries stay current)."""
    update_attrs(path, updates)
    consolidate(path)
    if verify_checksum(path)[0]:
        write_manifest(Path(path).parent)


def verify_checksum(path):
    """(listed, ok): whether the store is in its directory's manifest and matches its sha256."""
    path = Path(path)
    for entry in read_manifest(path.parent).get("tables", []):
        if entry.get("name") == path.name and "sha256" in entry:
            return True, entry["sha256"] == checksum(path)
    return False, False
