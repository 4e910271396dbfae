"""Sweep members stored in batches: one self-checking netCDF file per batch of members.

    data/raw/<scenario>/<group>.batch-<first>-<last>-<key>.nc

A batch file is its members' raw datasets stacked along ``member`` (:func:`pack`): dims of
different length between members (peaks) are padded with NaN, and their lengths kept per member
(``size_<dim>``) with each padded variable's own dtype, so :func:`unpack` gives each member back
bit for bit.  Each member keeps its cache key (``member_key`` along ``member``); an attribute
that differs between members is a ``run_<name>`` variable, one they share a batch attribute.
``<key>`` digests the member keys the file holds, so a file whose name is the expected one holds
exactly the expected members; any other batch file of the group is looked into by member key
(:func:`index`), so a member whose scene changed recomputes alone and an interrupted sweep keeps
the batches it finished.
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeAlias

import numpy as np

from pipeline.store import netcdf as store

if TYPE_CHECKING:  # a process that stores one run and goes builds no Dataset
    import xarray as xr

SIZE = 512
"""Members per batch file (and per dask task) at most (``stages.batch_size``: fewer for large
records).  A batch file costs ~10 ms to write whatever its size (per variable): 512 members of
small scenes write in 0.054 ms each, 128 in 0.14 ms each (measured on the benchmark's scenes)."""
KEY_VAR = "member_key"
"""The variable along ``member`` that holds each member's cache key."""
SIZE_PREFIX = "size_"
RUN_PREFIX = "run_"
DTYPE_ATTR = "unpadded_dtype"
JSON_ATTR = "json_encoded"


@dataclass(frozen=True)
class Batch:
    """Members ``first`` .. ``first + len(members) - 1`` of scene group ``group``; ``sweep``
    False: the one run of a group without sweep (stored in a file of its own); ``base``: the
    group's base scene, whose unswept parts the members share (their keys are computed by
    parts, ``cache_keys.member_keys``), or None."""

    group: str
    first: int
    members: list[Any]
    sweep: bool = True
    base: Any = None

    @property
    def last(self) -> int:
        return self.first + len(self.members) - 1

    @property
    def stem(self) -> str:
        return f"{self.group}.batch-{self.first}-{self.last}"


def batches(group: str, members: list[Any], size: int = SIZE, base: Any = None) -> list[Batch]:
    """The members of a group, in order, cut into batches of ``size`` (``base``: the group's)."""
    return [Batch(group, i, members[i : i + size], True, base) for i in range(0, len(members), size)]


def batch_key(keys: list[str]) -> str:
    """Digest of the member keys a batch file holds (its name's key)."""
    return hashlib.sha256("\n".join(keys).encode()).hexdigest()


def batch_path(folder: Path, batch: Batch, keys: list[str]) -> Path:
    return folder / f"{store.safe_name(batch.stem)}-{batch_key(keys)[:12]}.nc"


def group_files(folder: Path, group: str) -> list[Path]:
    """The batch files of ``group`` in ``folder``."""
    head = f"{store.safe_name(group)}.batch-"
    try:
        names = os.listdir(folder)
    except OSError:
        return []
    return [folder / n for n in sorted(names) if n.startswith(head) and n.endswith(".nc")]


def index(files: list[Path]) -> dict[str, tuple[Path, int]]:
    """Member key -> (batch file, position) over ``files`` (reads only their key variables; the
    file is checked whole when read)."""
    import netCDF4

    out: dict[str, tuple[Path, int]] = {}
    for path in files:
        try:
            with netCDF4.Dataset(path) as nc:
                keys = [str(k) for k in nc.variables[KEY_VAR][:]]
        except Exception:  # noqa: BLE001 -- a bad file is no cache: its members recompute
            continue
        for i, k in enumerate(keys):
            out[k] = (path, i)
    return out


# ----------------------------------------------------------------------------- pack / unpack


@dataclass
class Part:
    """A member's raw dataset as its parts: ``variables`` (name -> an ``xr.Variable`` or the
    engine's ``Recorded`` array, which has its dims, values and attrs; one named after its only
    dim is an index coordinate, as in the Dataset they make) and ``attrs``.  What a run's file is
    written from and a batch stacks without building a Dataset per member; :func:`stack` and
    :func:`pack` take Parts and Datasets alike (the attributes below are the Dataset's they
    read)."""

    variables: dict[str, Any]
    attrs: dict[str, Any]

    @property
    def indexes(self) -> list[str]:
        return [n for n, v in self.variables.items() if v.dims == (n,)]

    @property
    def coords(self) -> list[str]:
        return self.indexes

    @property
    def sizes(self) -> dict[str, int]:
        out: dict[str, int] = {}
        for v in self.variables.values():
            out.update(zip(map(str, v.dims), v.shape, strict=True))
        return out

    @property
    def dims(self) -> dict[str, int]:
        return self.sizes

    def xarray(self) -> Part:
        """The same Part with every variable an ``xr.Variable`` (the data shared)."""
        return Part({n: _variable(v) for n, v in self.variables.items()}, self.attrs)

    def dataset(self) -> xr.Dataset:
        import xarray as xr

        return xr.Dataset(self.xarray().variables, attrs=self.attrs)


def _variable(v: Any) -> xr.Variable:
    return v.to_xarray() if hasattr(v, "to_xarray") else v


Member: TypeAlias = "xr.Dataset | Part"
"""A member's raw dataset, whole or as its parts."""


def dataset(m: Member) -> xr.Dataset:
    """A member's raw dataset as a Dataset (a Part's made of its parts)."""
    return m.dataset() if isinstance(m, Part) else m


def ragged_dims(datasets: list[Member]) -> list[str]:
    """Dims without an index whose length differs between the datasets (peaks)."""
    unindexed = {str(d) for p in datasets for d in p.dims if d != "member" and d not in p.indexes}
    return sorted(d for d in unindexed if len({q.sizes.get(d) for q in datasets}) > 1)


def stack(datasets: list[Member], ragged: list[str]) -> xr.Dataset:
    """Datasets concatenated along ``member`` (a new dim, or the one they have), without
    attributes; the ``ragged`` dims padded with NaN.  What :func:`concat_stack` gives, in
    numpy when the datasets have the same variables, dims, attributes and indexes (a sweep's
    members do), else by it."""
    datasets = [d.xarray() if isinstance(d, Part) else d for d in datasets]
    fast = _numpy_stack(datasets, ragged)
    return concat_stack([dataset(d) for d in datasets], ragged) if fast is None else fast


def _numpy_stack(datasets: list[Member], ragged: list[str]) -> xr.Dataset | None:
    """:func:`stack` by numpy; None where it needs xarray's alignment (see :func:`stack`)."""
    import xarray as xr
    from xarray.core.dtypes import maybe_promote

    first = datasets[0]
    along = "member" in first.dims
    names = list(first.variables)
    indexes = set(first.indexes)
    if any(list(ds.variables) != names for ds in datasets) or "member" in indexes:
        return None
    if any(not ds.variables[n].equals(first.variables[n]) for n in indexes for ds in datasets[1:]):
        return None  # the outer join would align them
    sizes = {d: max(ds.sizes.get(d, 0) for ds in datasets) for d in ragged}
    out: dict[str, xr.Variable] = {}
    for name in names:
        vs = [ds.variables[name] for ds in datasets]
        v0 = vs[0]
        if any(v.dims != v0.dims or v.attrs != v0.attrs for v in vs):
            return None
        if name in indexes or (name in first.coords and "member" not in v0.dims):
            if not all(v.equals(v0) for v in vs[1:]):
                if name in indexes or along:
                    return None
            else:
                out[name] = v0.copy(deep=False)
                continue
        if along and v0.dims[:1] != ("member",):
            return None
        arrays = [np.asarray(v.values) for v in vs]
        inner = v0.dims[1:] if along else v0.dims
        shape = [sizes.get(d, n) for d, n in zip(inner, arrays[0].shape[1:] if along else arrays[0].shape)]
        if any(list(a.shape[1:] if along else a.shape) != shape for a in arrays):
            dtype, fill = maybe_promote(arrays[0].dtype)
            counts = [a.shape[0] if along else 1 for a in arrays]
            data = np.full((sum(counts), *shape), fill, dtype=dtype)
            at = 0
            for a, c in zip(arrays, counts, strict=True):
                block = a if along else a[np.newaxis]
                data[(slice(at, at + c), *(slice(0, n) for n in block.shape[1:]))] = block
                at += c
        else:
            data = np.concatenate(arrays) if along else np.stack(arrays)
        out[name] = xr.Variable(v0.dims if along else ("member", *v0.dims), data, dict(v0.attrs))
    coords = {n: v for n, v in out.items() if n in first.coords}
    return xr.Dataset({n: v for n, v in out.items() if n not in coords}, coords=coords)


def concat_stack(datasets: list[xr.Dataset], ragged: list[str]) -> xr.Dataset:
    """:func:`stack` by ``xr.concat`` (an outer join; the ``ragged`` dims indexed 0..len-1 so
    that it pads them, and that index dropped afterwards)."""
    import xarray as xr

    parts = [d.copy() for d in datasets]
    for p in parts:
        p.attrs = {}
    parts = [p.assign_coords({d: (d, list(range(p.sizes[d]))) for d in ragged if d in p.dims}) for p in parts]
    ds = xr.concat(
        parts,
        dim="member",
        join="outer",
        combine_attrs="drop_conflicts",
        data_vars="all",
        coords="different",
        compat="equals",
    )
    return ds.drop_vars(ragged)


def _attr_column(values: list[Any]) -> tuple[np.ndarray, dict[str, int]]:
    """One attribute across members as an array: numbers and strings as themselves, anything
    else (mixed, missing, lists) as JSON text."""
    if all(isinstance(v, (float, np.floating)) for v in values):
        return np.asarray(values, dtype=np.float64), {}
    if all(isinstance(v, (int, np.integer)) and not isinstance(v, (bool, np.bool_)) for v in values):
        return np.asarray(values, dtype=np.int64), {}
    if all(isinstance(v, str) for v in values):
        return np.asarray(values, dtype=str), {}
    return np.asarray([store.canonical_json(_plain(v)) for v in values], dtype=str), {JSON_ATTR: 1}


def _plain(v: Any) -> Any:
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, np.generic):
        return v.item()
    return v


_MISSING = object()


def _same(values: list[Any]) -> bool:
    first = values[0]
    if first is _MISSING:
        return False
    if type(first) in (str, int, float):  # plain values (most attributes): no numpy per member
        return all(v is first or (type(v) is type(first) and v == first) for v in values)
    try:
        return all(v is not _MISSING and bool(np.all(v == first)) and type(v) is type(first) for v in values)
    except (TypeError, ValueError):
        return False


def pack(datasets: list[Member], keys: list[str]) -> xr.Dataset:
    """Members' raw datasets (as stored; Datasets or :class:`Part` s) as one batch dataset (see
    the module docstring)."""
    import xarray as xr

    ragged = ragged_dims(datasets)
    batch = stack(datasets, ragged)
    for d in ragged:
        batch[f"{SIZE_PREFIX}{d}"] = ("member", np.asarray([ds.sizes.get(d, 0) for ds in datasets], np.int64))
        for name in batch.data_vars:
            if d in batch[name].dims:
                batch[name].attrs[DTYPE_ATTR] = datasets[0].variables[name].dtype.str
    names = list(dict.fromkeys(k for ds in datasets for k in ds.attrs))
    attrs: dict[str, Any] = {}
    for name in names:
        values = [ds.attrs.get(name, _MISSING) for ds in datasets]
        if name != store.SHA_ATTR and _same(values):  # the batch file has a digest of its own
            attrs[name] = values[0]
        else:
            column, vattrs = _attr_column([None if v is _MISSING else v for v in values])
            batch[f"{RUN_PREFIX}{name}"] = xr.Variable(("member",), column, vattrs)
    batch[KEY_VAR] = ("member", np.asarray(keys, dtype=str))
    batch.attrs = attrs
    return batch


def member_attrs(batch: xr.Dataset, name: str) -> list[Any]:
    """Attribute ``name`` of every member of a batch (None where a member has none)."""
    n = batch.sizes["member"]
    var = batch.variables.get(f"{RUN_PREFIX}{name}")
    if var is None:
        value = batch.attrs.get(name)
        return [value] * n
    values = var.values.tolist()
    if var.attrs.get(JSON_ATTR):
        return [json.loads(v) for v in values]
    return values


def _private(name: str) -> bool:
    return name == KEY_VAR or name.startswith((SIZE_PREFIX, RUN_PREFIX))


def unpack(batch: xr.Dataset, i: int) -> xr.Dataset:
    """Member ``i`` of a batch dataset: its raw dataset as it was stored."""
    sizes = {
        str(n)[len(SIZE_PREFIX) :]: int(batch[n].values[i])
        for n in batch.variables
        if str(n).startswith(SIZE_PREFIX)
    }
    ds = batch.drop_vars([n for n in batch.variables if _private(str(n))]).isel(member=i)
    ds = ds.isel({d: slice(0, s) for d, s in sizes.items()})
    for name in list(ds.data_vars):
        dtype = ds[name].attrs.pop(DTYPE_ATTR, None)
        if dtype is not None:
            ds[name] = ds[name].astype(np.dtype(dtype))
    if "member" in ds.coords:
        ds = ds.drop_vars("member")
    attrs = dict(batch.attrs)
    attrs.pop(store.SHA_ATTR, None)
    for n in batch.variables:
        if str(n).startswith(RUN_PREFIX):
            value = member_attrs(batch, str(n)[len(RUN_PREFIX) :])[i]
            if value is not None:
                attrs[str(n)[len(RUN_PREFIX) :]] = value
    ds.attrs = attrs
    return ds


def keys_of(batch: xr.Dataset) -> list[str]:
    """The member keys a batch dataset holds, in member order (its ``member_key`` variable,
    covered by the file's content digest)."""
    return [str(k) for k in batch[KEY_VAR].values]


def holds(batch: xr.Dataset, keys: list[str]) -> bool:
    """Whether a batch dataset holds exactly the members ``keys``, in that order."""
    return KEY_VAR in batch.variables and keys_of(batch) == list(keys)


def other_members(batch: xr.Dataset, keys: list[str]) -> str:
    """Why a batch dataset found under the name of the members ``keys`` is not theirs (one
    phrase): how many of the members it holds are among them."""
    held = keys_of(batch) if KEY_VAR in batch.variables else []
    mine = len(set(held) & set(keys))
    return (
        f"holds {len(held)} member(s), {mine} of the {len(keys)} its name stands for "
        "(a file of another sweep or figure)"
    )


def public(batch: xr.Dataset) -> xr.Dataset:
    """A batch dataset without its bookkeeping (keys, sizes, per-member attributes, dtypes)."""
    out = batch.drop_vars([n for n in batch.variables if _private(str(n))])
    for var in out.variables.values():
        var.attrs.pop(DTYPE_ATTR, None)
    out.attrs = {}
    return out
