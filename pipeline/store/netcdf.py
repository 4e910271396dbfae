"""Result store: content-addressed, atomically written, self-checking netCDF files.

Layout: ``root/<stage>/<scenario>/<name>-<key[:12]>.nc`` where ``key`` is :func:`scene_hash` of
the resolved scene and of the code that computes it (:mod:`pipeline.store.codehash`).

Every file written here carries these global attributes:

* ``content_sha256`` -- a digest of every variable (data and coordinates): name, dims, dtype,
  shape and values;
* ``pipeline_complete = 1``;
* ``store_key`` -- the full key it was stored under, when the writer gives one (:func:`cached`
  always does).

:func:`read_dataset` accepts a file only if it opens, has the first two and the digest of what
it reads back matches and, asked for a key, if its ``store_key`` is that key; anything else
(missing, truncated, corrupt, foreign, half-written, or an intact file of another key: copied or
renamed from elsewhere, or stored before files carried their key) is reported and treated as
absent, so :func:`cached` recomputes it, saying why in one line.  The key check compares one
attribute: the file name holds only the key's first 12 characters, and the content digest says
the file is intact, not which run it is.  Files are written to a hidden
temporary file in the same directory and renamed into place, so a reader never sees a partial
file and an interrupted write leaves the previous file untouched.

Times must be stored as floats (the project's natural units); datetime64/timedelta64
variables are refused, and files are read without CF time decoding, so that what is read back
is bit-for-bit what was written.
"""

from __future__ import annotations

import functools
import hashlib
import json
import logging
import os
import re
from collections.abc import Callable, Mapping, Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from pipeline.store import atomic, plain, provenance

if TYPE_CHECKING:  # xarray is imported where a Dataset is read or written: a run's own file needs none
    import xarray as xr

log = logging.getLogger(__name__)

CONVENTIONS = "CF-1.10"
INSTITUTION = "granular-multisoliton replication pipeline"
REFERENCES = "Multisoliton propagation in a linear granular chain, Phys. Rev. E 67, 066607 (2003)"
COMMENT = (
    "Units of the paper: grain mass m = 1, grain diameter 2R = 1, force constant P; lengths in "
    "grain diameters.  Contact j lies between grain j-1 and grain j (contact 0: impact point)."
)
COMPLETE_ATTR = "pipeline_complete"
SHA_ATTR = "content_sha256"
KEY_ATTR = "store_key"
_UNSAFE = re.compile(r"[^A-Za-z0-9_.=-]")
_INT64 = np.iinfo(np.int64)


# --------------------------------------------------------------------------- keys and paths


def _json_default(obj: Any) -> Any:
    """JSON fallback for numpy scalars/arrays, paths and pydantic models."""
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, Path):
        return str(obj)
    if hasattr(obj, "model_dump"):
        return obj.model_dump(mode="json")
    raise TypeError(f"{type(obj).__name__} is not JSON serialisable")


_CANONICAL = json.JSONEncoder(
    sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False, default=_json_default
)
"""The encoder of :func:`canonical_json`, built once (``json.dumps`` with these options builds
one per call; a 1e5-member sweep's keys call it twice per member).  Holds no state between
calls."""


def canonical_json(obj: Any) -> str:
    """Canonical JSON: sorted keys, no spaces, floats by ``repr``; NaN/inf are refused."""
    return _CANONICAL.encode(obj)


def scene_hash(scene_json: dict, code: str) -> str:
    """SHA-256 (hex) of the resolved scene (a ``model_dump(mode="json")`` dict) and a code hash."""
    payload = canonical_json({"code": code, "scene": scene_json})
    return hashlib.sha256(payload.encode("utf-8")).hexdigest()


def safe_name(name: str) -> str:
    """``name`` with every character outside ``[A-Za-z0-9_.=-]`` replaced by ``_``."""
    return _UNSAFE.sub("_", name)


def dataset_path(root: Path, stage: str, scenario: str, name: str, key: str) -> Path:
    """``root/stage/scenario/<safe name>-<key[:12]>.nc``."""
    if len(key) < 12:
        raise ValueError(f"key {key!r} is shorter than 12 characters")
    return Path(root) / stage / scenario / f"{safe_name(name)}-{key[:12]}.nc"


# --------------------------------------------------------------------------- attributes


def _attr_value(key: str, value: Any) -> Any:
    """One attribute value made netCDF-storable (see :func:`attrs_safe`)."""
    if isinstance(value, (bool, np.bool_)):
        return np.int8(value)
    if isinstance(value, (str, float, np.floating, np.integer)):
        return value
    if isinstance(value, int):
        return value if _INT64.min <= value <= _INT64.max else str(value)
    if isinstance(value, (dict, list, tuple)):
        return canonical_json(value)
    if isinstance(value, np.ndarray):
        if value.ndim == 1 and value.dtype.kind == "b":
            return value.astype(np.int8)
        if value.ndim == 1 and value.dtype.kind in "iuf" and value.size > 0:
            return value
        return canonical_json(value.tolist())
    if isinstance(value, Path):
        return str(value)
    if hasattr(value, "model_dump"):
        return canonical_json(value.model_dump(mode="json"))
    raise TypeError(f"attribute {key!r}: cannot store a {type(value).__name__} in netCDF")


def attrs_safe(attrs: Mapping[str, Any]) -> dict[str, Any]:
    """Attributes made netCDF-storable.

    bool -> int8; dict/list/tuple -> canonical JSON string; Path -> str; pydantic model ->
    JSON string; 1-D numeric arrays stay arrays (bool arrays become int8), other arrays become
    JSON; ints outside int64 become strings; ``None`` values are dropped (absent = unset).
    Anything else raises ``TypeError``.
    """
    out: dict[str, Any] = {}
    for k, v in attrs.items():
        if v is not None:  # most attributes are of a type stored as it is: no check for them
            out[str(k)] = v if type(v) in _AS_IS else _attr_value(str(k), v)
    return out


_AS_IS = frozenset({str, float, np.float64, np.float32, np.int64, np.int32, np.int8})
"""Attribute types :func:`_attr_value` returns as they are."""


def cf_attrs(title: str, **extra: Any) -> dict[str, Any]:
    """CF-style global attributes; ``extra`` adds to (or overrides) them."""
    stamp = datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
    attrs: dict[str, Any] = {
        "Conventions": CONVENTIONS,
        "title": title,
        "institution": INSTITUTION,
        "source": f"{provenance.PROJECT} {provenance.project_version()}",
        "history": f"{stamp} created",
        "references": REFERENCES,
        "comment": COMMENT,
    }
    attrs.update(extra)
    return attrs


def provenance_attrs(scene_json: dict, repo_root: Path, **extra: Any) -> dict[str, Any]:
    """Provenance attributes: ``scene_json`` (canonical JSON), ``code_commit``, ``code_dirty``
    (0/1), ``packages`` (JSON), ``environment_matches_lock`` (``provenance.lock_status``), the
    machine (``provenance.machine``: CPU, numpy's, numba's and the BLAS's code paths) and
    ``extra`` (integrator, dt, wall_time_s, energy_rel_error...)."""
    version = dict(provenance.code_version_at_start(Path(repo_root)))
    attrs: dict[str, Any] = {
        "scene_json": canonical_json(scene_json),
        "code_commit": version["commit"],
        "code_dirty": int(version["dirty"]),
        "packages": canonical_json(provenance.package_versions()),
        "environment_matches_lock": provenance.lock_status(Path(repo_root)),
        **provenance.machine(),
    }
    attrs.update(extra)
    return attrs


def scene_from_attrs(ds: xr.Dataset) -> dict:
    """The scene JSON stored by :func:`provenance_attrs`, parsed."""
    try:
        text = ds.attrs["scene_json"]
    except KeyError:
        raise KeyError("dataset has no 'scene_json' attribute (not written with provenance_attrs)") from None
    return json.loads(text)


# --------------------------------------------------------------------------- content digest


def _canonical_values(values: np.ndarray) -> tuple[str, bytes | np.ndarray]:
    """(dtype label, bytes-like) of an array, independent of byte order, NaN payloads and of
    the str/object representation of strings."""
    kind = values.dtype.kind
    if kind in "OUS":
        items = [
            v.decode("utf-8", "surrogateescape") if isinstance(v, bytes) else str(v)
            for v in values.ravel().tolist()
        ]
        return "str", canonical_json(items).encode("utf-8")
    if kind == "b":
        return "bool", np.ascontiguousarray(values, dtype=np.uint8)
    if kind in "mM":
        raise TypeError("datetime64/timedelta64 variables are not supported: store times as floats")
    little = values.dtype.newbyteorder("<")
    data = np.ascontiguousarray(values, dtype=little)
    if kind in "fc":
        nan = np.isnan(data)
        if nan.any():
            data = np.where(nan, np.array(np.nan, dtype=little), data)
    return little.str.lstrip("<|"), data


def content_sha256(ds: xr.Dataset) -> str:
    """SHA-256 (hex) over every variable (data and coordinates), sorted by name: its name, dims,
    dtype, shape and values.  Attributes are not included."""
    return variables_sha256(ds.variables)


def variables_sha256(variables: Mapping[str, xr.Variable]) -> str:
    """:func:`content_sha256` of a dataset of these variables."""
    digest = hashlib.sha256()
    for name in sorted(map(str, variables)):
        var = variables[name]
        label, data = _canonical_values(np.asarray(var.values))
        size = data.nbytes if isinstance(data, np.ndarray) else len(data)
        digest.update(_header(name, tuple(map(str, var.dims)), label, tuple(var.shape), size))
        digest.update(data)
    return digest.hexdigest()


@functools.lru_cache(maxsize=4096)
def _header(name: str, dims: tuple[str, ...], label: str, shape: tuple[int, ...], nbytes: int) -> bytes:
    """The line :func:`variables_sha256` digests before a variable's values (kept: a sweep's
    members repeat the same few)."""
    header = {"name": name, "dims": list(dims), "dtype": label, "shape": list(shape), "nbytes": nbytes}
    return canonical_json(header).encode("utf-8") + b"\n"


# --------------------------------------------------------------------------- writing


def _prepare(ds: xr.Dataset, key: str | None = None) -> xr.Dataset:
    """A shallow copy of ``ds`` ready to write: encodings dropped, attributes made safe,
    ``content_sha256`` and ``pipeline_complete`` set, and ``store_key`` when ``key`` is given
    (one the dataset carries from where it was read is dropped)."""
    out = ds.copy(deep=False).drop_encoding()
    out.attrs = prepare_in_place(out.variables, ds.attrs)
    if key is not None:
        out.attrs[KEY_ATTR] = key
    return out


def prepare_in_place(variables: Mapping[str, xr.Variable], attrs: Mapping[str, Any]) -> dict[str, Any]:
    """Make the attributes of ``variables`` safe (in place), and return ``attrs`` as a dataset
    of them is stored: made safe, with ``content_sha256`` and ``pipeline_complete``.  The one
    implementation behind :func:`prepare`, for callers that hold variables without a Dataset."""
    for var in variables.values():
        var.attrs = attrs_safe(var.attrs)
    out = attrs_safe({k: v for k, v in attrs.items() if k not in (SHA_ATTR, COMPLETE_ATTR, KEY_ATTR)})
    out[SHA_ATTR] = variables_sha256(variables)
    out[COMPLETE_ATTR] = 1
    return out


def _encoding(ds: xr.Dataset) -> dict[str, dict[str, Any]]:
    """zlib compression for every float variable that has data (scalars cannot be chunked)."""
    return {
        str(name): dict(plain.COMPRESSION)
        for name, var in ds.variables.items()
        if var.dtype.kind == "f" and var.ndim > 0
    }


def _write_netcdf(ds: xr.Dataset, path: Path) -> None:
    """Write ``ds`` to ``path`` (netCDF4/HDF5, compressed floats).  A seam for tests.

    What ``ds.to_netcdf(path, mode="w", format="NETCDF4", engine="netcdf4", encoding=...)``
    does -- the same store, encoders and file -- with the store's lock named: xarray's own
    netCDF4/HDF5 lock (``NetCDF4DataStore``'s default).  Left to choose, ``to_netcdf`` asks the
    active dask scheduler for one (and whether to close the file between writes, for chunked
    data), which imports ``distributed`` (~0.2 s of a one-run process) and, inside a dask
    worker, gives a cluster-wide lock with a scheduler round trip per HDF5 call.  Each file
    here is a fresh temporary file of one writer, so the per-file write lock ``to_netcdf``
    would add has nothing to exclude.  Lazy (dask or on-disk) variables are loaded first, as
    ``to_netcdf`` computes them before it returns.
    """
    from xarray.backends import NetCDF4DataStore
    from xarray.backends.netCDF4_ import NETCDF4_PYTHON_LOCK

    ds.load()
    store = NetCDF4DataStore.open(os.fspath(path), mode="w", format="NETCDF4", lock=NETCDF4_PYTHON_LOCK)
    try:
        ds.dump_to_store(store, encoding=_encoding(ds))
    finally:
        store.close()


def _write_prepared(ds: xr.Dataset, path: Path) -> None:
    """Atomic write of an already prepared dataset (see :func:`write_dataset`)."""
    atomic.write_with(path, lambda tmp: _write_netcdf(ds, tmp))


def prepare(ds: xr.Dataset, key: str | None = None) -> xr.Dataset:
    """``ds`` as :func:`write_dataset` stores it (attributes made safe, ``content_sha256`` and
    ``pipeline_complete`` set, ``store_key`` when given), without writing it: a shallow copy."""
    return _prepare(ds, key)


def write_dataset(ds: xr.Dataset, path: Path, key: str | None = None) -> xr.Dataset:
    """Write ``ds`` to ``path`` atomically, with ``content_sha256``, ``pipeline_complete`` and
    (given ``key``, the full key it is stored under) ``store_key``; returns it as stored
    (:func:`prepare`).

    The data go to a hidden temporary file in the same directory, are fsync'ed and renamed over
    ``path``; on any exception (KeyboardInterrupt included) the temporary file is removed, a
    previous file at ``path`` is left as it was, and the exception propagates.  ``ds`` itself is
    not modified.
    """
    prepared = _prepare(ds, key)
    _write_prepared(prepared, Path(path))
    return prepared


# --------------------------------------------------------------------------- reading


def _invalid(path: Path, reason: str) -> None:
    """Log why the file at ``path`` is not used."""
    log.warning("ignoring %s: %s", path, reason)


def key_mismatch(ds: xr.Dataset, key: str) -> str | None:
    """Why ``ds`` (read back intact) is not the dataset of ``key``, or None when its
    ``store_key`` is ``key``.  One attribute compared: nothing is hashed again."""
    stored = ds.attrs.get(KEY_ATTR)
    if stored == key:
        return None
    if not isinstance(stored, str):
        return f"no {KEY_ATTR} attribute (stored before files carried their key)"
    return f"stored under key {stored[:12]}, not {key[:12]} (a file of another run or figure)"


def check_dataset(path: Path, key: str | None = None) -> tuple[xr.Dataset | None, str]:
    """``(dataset, "")`` for a valid file at ``path`` (fully loaded, the file closed) -- of
    ``key``, when given -- or ``(None, why not)``; never raises for a bad file, and logs
    nothing (:func:`read_dataset` and :func:`cached` say it)."""
    path = Path(path)
    if not path.is_file():
        return None, "a folder, not a file" if path.is_dir() else "no such file"
    import xarray as xr

    try:
        with xr.open_dataset(
            path, engine="netcdf4", decode_times=False, decode_timedelta=False, cache=False
        ) as opened:
            ds = opened.load()
    except Exception as exc:  # noqa: BLE001 -- netCDF4/HDF5 raise OSError, RuntimeError, ...
        return None, f"cannot be read ({type(exc).__name__}: {exc})"
    try:
        complete = int(ds.attrs.get(COMPLETE_ATTR, 0)) == 1
    except (TypeError, ValueError):
        complete = False
    if not complete:
        return None, f"no {COMPLETE_ATTR} = 1 attribute (not written by the pipeline)"
    if key is not None and (why := key_mismatch(ds, key)) is not None:
        return None, why  # before the digest: a file of another key is not used, intact or not
    expected = ds.attrs.get(SHA_ATTR)
    if not isinstance(expected, str):
        return None, f"no {SHA_ATTR} attribute"
    try:
        actual = content_sha256(ds)
    except Exception as exc:  # noqa: BLE001 -- a bad file must never raise
        return None, f"content cannot be hashed ({type(exc).__name__}: {exc})"
    if actual != expected:
        return None, f"content digest {actual[:12]} does not match {expected[:12]}"
    return ds, ""


def read_dataset(path: Path, key: str | None = None) -> xr.Dataset | None:
    """The dataset at ``path``, fully loaded and with the file closed, or None if the file is
    missing, unreadable, incomplete, does not match its ``content_sha256`` or -- given ``key``
    -- was not stored under that key (a warning names the file and the reason).  Never raises
    for a bad file."""
    ds, why = check_dataset(path, key)
    if ds is None:
        _invalid(Path(path), why)
    return ds


def stored(path: Path, key: str | None = None, force: bool = False) -> xr.Dataset | None:
    """The valid file at ``path`` stored under ``key``, or None (and, when ``force``, None
    without looking); a file there that is not used is said in one warning: which, why, and that
    it is recomputed."""
    path = Path(path)
    if force or not path.exists():
        return None
    ds, why = check_dataset(path, key)
    if ds is None:
        log.warning("recomputing %s: %s", path, why)
    return ds


def cached(
    path: Path, compute: Callable[[], xr.Dataset], force: bool = False, key: str | None = None
) -> tuple[xr.Dataset, bool]:
    """``(dataset, hit)``: the valid file at ``path`` stored under ``key`` (``hit`` True), or
    else -- or when ``force`` -- ``compute()``, written atomically to ``path`` with ``key``
    (replacing a corrupt file, or one of another key) and returned with the attributes as stored
    (``hit`` False).  A file there that is not used is said in one warning (:func:`stored`)."""
    import xarray as xr

    ds = stored(path, key, force)
    if ds is not None:
        return ds, True
    result = compute()
    if not isinstance(result, xr.Dataset):
        raise TypeError(f"compute() returned {type(result).__name__}, not an xarray Dataset")
    prepared = _prepare(result, key)
    _write_prepared(prepared, Path(path))
    return prepared, False


def write_variables(
    variables: Mapping[str, Any],
    attrs: Mapping[str, Any],
    path: Path,
    key: str | None = None,
    coords: Sequence[str] = (),
) -> dict[str, Any]:
    """:func:`write_dataset` of a dataset of ``variables`` (name -> dims, values, attrs; an
    index coordinate named after its one dim; ``coords``: the other coordinates) and ``attrs``,
    without building it: plain arrays of numbers or strings are written by netCDF4 alone
    (:mod:`pipeline.store.plain`, the same file), anything else through xarray.  The variables'
    attributes are made safe in place; returns the global attributes as stored."""
    stored_attrs = prepare_in_place(variables, attrs)
    if key is not None:
        stored_attrs[KEY_ATTR] = key
    if plain.writable(variables) and not coords:
        atomic.write_with(Path(path), lambda tmp: plain.write(tmp, variables, stored_attrs))
    else:
        import xarray as xr

        arrays = {n: (v.dims, v.values, v.attrs) for n, v in variables.items()}
        ds = xr.Dataset(arrays, attrs=stored_attrs)
        _write_prepared(ds.set_coords(list(coords)) if coords else ds, Path(path))
    return stored_attrs
