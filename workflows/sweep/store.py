"""The results store: an append-only Zarr log of point records, and the gridded ``xarray.Dataset``.

Layout of ``<out>/sweep.zarr``:

* root group -- the log: dimensions ``point`` x ``mode``; one row per finished point, appended as points
  finish (so a killed sweep keeps what it finished); ``key`` (hash of the resolved case, see
  :func:`workflows.sweep.point.point_key`) says which design point a row is.  Attributes: the resolved
  base case (TOML), the sweep definition (JSON), the system, the diskxval version and the model's
  fingerprint (``model_fingerprint``, :mod:`workflows.sweep.fingerprint`): the code every row was
  computed with.
* ``<out>/sweep.log`` -- text: the traceback of every point left to retry (not stored), and each
  ``--recompute`` of a stale store.
* group ``grid`` -- the same numbers on the sweep's own dimensions (parameters (+ speed) x mode), written
  when the sweep ends.

Example
-------
>>> import tempfile, pathlib
>>> from diskxval.workflows.sweep.point import empty_record
>>> d = pathlib.Path(tempfile.mkdtemp()) / "s.zarr"
>>> append(d, [dict(empty_record(3), key="k1")], {"system": "disk"})
>>> sorted(read_log(d))
['k1']
"""
from __future__ import annotations

import json
import math
import warnings
from pathlib import Path

import numpy as np

from diskxval.case import CaseError

from .point import PER_MODE, PER_POINT, RECORD_VERSION, TIMINGS

#: fields stored as strings / as flags (the rest are numbers); the size guard reads them too
STRING_FIELDS = frozenset({"reduced_label", "reduced_part", "status", "message", "key"})
BOOL_FIELDS = frozenset({"paired", "in_band", "fe"})
LOG_NAME = "sweep.log"  #: the text log beside the store: tracebacks of points left to retry, recomputes


def _column(name, values):
    if name in STRING_FIELDS:
        return np.array(values, dtype=object)
    if name in BOOL_FIELDS:
        return np.array(values, dtype=bool)
    if name.startswith("n_"):
        return np.array(values, dtype=np.int64)
    return np.array(values, dtype=float)


def log_dataset(records: list, attrs: dict | None = None):
    """Flat ``point`` x ``mode`` Dataset of records (each with a ``key``)."""
    import xarray as xr
    data = {}
    for name in PER_MODE:
        data[name] = (("point", "mode"), _column(name, [r[name] for r in records]))
    for name in PER_POINT + TIMINGS:
        data[name] = (("point",), _column(name, [r[name] for r in records]))
    ds = xr.Dataset(data, coords={"key": ("point", _column("key", [r["key"] for r in records]))})
    ds.attrs.update(attrs or {})
    return ds


def append(path, records: list, attrs: dict) -> None:
    """Append finished points to the log at ``path`` (created with ``attrs`` on first use)."""
    if not records:
        return
    path = Path(path)
    ds = log_dataset(records, attrs)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # zarr-format-3 notes about consolidated metadata, not ours
        if (path / "zarr.json").exists():
            ds.to_zarr(path, append_dim="point", consolidated=False)
        else:
            path.parent.mkdir(parents=True, exist_ok=True)
            ds.to_zarr(path, mode="w-", consolidated=False)


def update_attrs(path, attrs: dict) -> None:
    """Record the latest definition on the log (a resumed or extended sweep)."""
    import zarr
    g = zarr.open_group(str(path), mode="r+")
    g.attrs.update(attrs)


def check_layout(path) -> dict:
    """Refuse what is not a diskxval sweep store of this record layout, before any work.

    Returns
    -------
    dict
        The store's attributes (empty when there is no store yet).

    Raises
    ------
    CaseError
        Naming the store and what differs; the store is left as it is.
    """
    path = Path(path)
    if not path.exists():
        return {}
    import zarr
    try:
        g = zarr.open_group(str(path), mode="r")
        names = {n for n, _ in g.arrays()}
        attrs = dict(g.attrs)
    except Exception as exc:  # not a Zarr group at all
        raise CaseError(f"{path}: not a diskxval sweep store ({type(exc).__name__}); choose another --out") from None
    want = set(PER_MODE + PER_POINT + TIMINGS) | {"key"}
    version = attrs.get("record_version")
    if version != RECORD_VERSION or names != want:
        raise CaseError(f"{path}: written with another record layout (record_version {version!r}, this diskxval "
                        f"writes {RECORD_VERSION}); run with --recompute to recompute its points, or choose "
                        "another --out")
    return attrs


def is_store(path) -> bool:
    """Whether ``path`` is a Zarr group (of any layout): what ``--recompute`` may discard."""
    path = Path(path)
    if not (path / "zarr.json").is_file():
        return False
    try:
        meta = json.loads((path / "zarr.json").read_text())
    except (OSError, ValueError):
        return False
    return meta.get("node_type") == "group"


def discard(path) -> None:
    """Remove a stale store (``--recompute``): its rows are of another model and never mixed with new ones."""
    import shutil
    shutil.rmtree(path)


def log_event(folder, text: str) -> Path | None:
    """Append ``text`` (a line or a traceback) to the sweep's log ``<folder>/sweep.log``, with a UTC time.

    The log is for people: times are in it, and nothing machine-readable reads it.
    """
    if folder is None:
        return None
    import datetime
    path = Path(folder) / LOG_NAME
    path.parent.mkdir(parents=True, exist_ok=True)
    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    with open(path, "a", encoding="utf-8") as fh:
        fh.write(f"{stamp} {text.rstrip()}\n")
    return path


def _repair(path: Path) -> None:
    """Cut every log array to the rows all of them have: a kill during an append leaves some longer."""
    import zarr
    g = zarr.open_group(str(path), mode="r+")
    arrays = [a for _, a in g.arrays() if (a.metadata.dimension_names or (None,))[0] == "point"]
    n = min((a.shape[0] for a in arrays), default=0)
    for a in arrays:
        if a.shape[0] > n:
            a.resize((n,) + a.shape[1:])


def read_log(path) -> dict:
    """``{key: record}`` of every point in the log (empty if there is no store yet).

    A key stored twice (a point re-run after a failure) keeps its last row; rows of an append a kill
    interrupted are dropped (:func:`_repair`).
    """
    path = Path(path)
    if not (path / "zarr.json").exists():
        return {}
    _repair(path)
    import xarray as xr
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = xr.open_zarr(path, consolidated=False).load()
    n = ds.sizes["point"]
    cols = {name: ds[name].values for name in PER_MODE + PER_POINT + TIMINGS if name in ds}
    keys = ds["key"].values
    out = {}
    for i in range(n):
        rec = {"key": str(keys[i])}
        for name, col in cols.items():
            v = col[i]
            if name in PER_MODE:
                rec[name] = [_py(name, x) for x in v]
            else:
                rec[name] = _py(name, v)
        out[rec["key"]] = rec
    return out


def _py(name, x):
    if name in STRING_FIELDS:
        return str(x)
    if name in BOOL_FIELDS:
        return bool(x)
    if name.startswith("n_"):
        return int(x)
    return float(x)


def grid_dataset(definition, points, records: dict, attrs: dict):
    """The gridded Dataset: the definition's dims (+ ``mode``); one cell per point.

    Parameters
    ----------
    definition : workflows.sweep.definition.SweepDefinition
    points : list of Point
    records : dict
        ``{flat index: record}`` for the points (missing ones stay NaN / ``""``).
    attrs : dict
    """
    import xarray as xr
    shape = definition.shape
    n_modes = len(next(iter(records.values()))["reduced_hz"]) if records else 0
    dims = definition.dims
    data = {}
    for name in PER_MODE + PER_POINT + TIMINGS:
        per_mode = name in PER_MODE
        full = shape + ((n_modes,) if per_mode else ())
        if name in STRING_FIELDS:
            arr = np.full(full, "", dtype=object)
        elif name in BOOL_FIELDS:
            arr = np.zeros(full, dtype=bool)
        elif name.startswith("n_"):
            arr = np.full(full, -1, dtype=np.int64)
        else:
            arr = np.full(full, math.nan)
        for p in points:
            r = records.get(p.flat)
            if r is not None:
                arr[p.index] = r[name]
        data[name] = (dims + (("mode",) if per_mode else ()), arr)
    keys = np.full(shape, "", dtype=object)
    for p in points:
        if p.flat in records:
            keys[p.index] = records[p.flat]["key"]
    data["key"] = (dims, keys)
    ds = xr.Dataset(data, coords=definition.coords())
    ds = ds.assign_coords(mode=np.arange(n_modes))
    ds["fe_planned"] = (dims, _planned(definition, points))
    ds.attrs.update(attrs)
    return ds


def _planned(definition, points):
    out = np.zeros(definition.shape, dtype=bool)
    for p in points:
        out[p.index] = p.fe
    return out


def write_grid(path, ds) -> None:
    """Write the gridded Dataset as group ``grid`` of the store (replacing an older one)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds.to_zarr(path, group="grid", mode="w", consolidated=False)


def write_netcdf(path, ds) -> Path:
    """The gridded Dataset as NetCDF3 (scipy writer; booleans stored as 0/1 bytes), atomically."""
    from diskxval.io import atomic_path
    out = ds.copy()
    for name in list(out.data_vars):
        if out[name].dtype == bool:
            out[name] = out[name].astype("i1")
        elif out[name].dtype == object:
            out[name] = out[name].astype(str)
    for name in ("case_toml", "definition"):
        if name in out.attrs and not isinstance(out.attrs[name], str):
            out.attrs[name] = json.dumps(out.attrs[name])
    with atomic_path(path) as tmp:
        out.to_netcdf(tmp, engine="scipy")
    return Path(path)
