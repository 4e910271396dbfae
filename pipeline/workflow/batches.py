"""Sweep members stored in batches: one self-checking netCDF file per batch of members.

    data/raw/<scenario>/<group>.batch-<first>-<last>-<key>.nc

A batch file is its members' raw datasets stacked along ``member`` (:func:`pack_part`, as plain
arrays that netCDF4 alone writes where the members stack in numpy; :func:`pack`, the same batch
as a Dataset): dims of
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

from pipeline.engine.record import Recorded
from pipeline.store import netcdf as store

if TYPE_CHECKING:  # a process that stores one run and goes builds no Dataset
    import xarray as xr

SIZE = 512
"""Members per batch file (and per dask task) at most (``stages.batch_size``: fewer for large
records).  Packing and writing a batch file costs ~6 ms a file (netCDF's per-variable cost)
and ~0.06 ms a member: 512 members of small scenes are packed and written in 0.07 ms each, 128
in 0.11 ms each (measured on the benchmark's scenes)."""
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
    """A member's raw dataset as its parts: ``variables`` (name -> an ``xr.Variable`` or a plain
    ``Recorded`` array, which has its dims, values and attrs; one named after its only dim is an
    index coordinate, as in the Dataset they make), ``attrs``, and ``other_coords``, the
    coordinates that are no index (none in what the engine records).  What a run's or a batch's
    file is written from, and what a batch stacks, without building a Dataset; :func:`stack`,
    :func:`pack_part` and :func:`pack` take Parts and Datasets alike (the attributes below are
    the Dataset's they read)."""

    variables: dict[str, Any]
    attrs: dict[str, Any]
    other_coords: tuple[str, ...] = ()

    @classmethod
    def of(cls, ds: xr.Dataset) -> Part:
        """A Dataset's parts (its variables and attributes shared, not copied)."""
        return cls(
            dict(ds.variables), dict(ds.attrs), tuple(str(n) for n in ds.coords if n not in ds.indexes)
        )

    @property
    def indexes(self) -> list[str]:
        return [n for n, v in self.variables.items() if v.dims == (n,)]

    @property
    def coords(self) -> list[str]:
        return self.indexes + [n for n in self.other_coords if n not in self.indexes]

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
        return Part({n: _variable(v) for n, v in self.variables.items()}, self.attrs, self.other_coords)

    def dataset(self) -> xr.Dataset:
        import xarray as xr

        ds = xr.Dataset(self.xarray().variables, attrs=self.attrs)
        return ds.set_coords(list(self.other_coords)) if self.other_coords else ds


def _variable(v: Any) -> xr.Variable:
    return v.to_xarray() if isinstance(v, Recorded) else v


Member: TypeAlias = "xr.Dataset | Part"
"""A member's raw dataset, whole or as its parts."""


def dataset(m: Member) -> xr.Dataset:
    """A member's raw dataset as a Dataset (a Part's made of its parts)."""
    return m.dataset() if isinstance(m, Part) else m


def ragged_dims(datasets: list[Member], sizes: list[dict[str, int]] | None = None) -> list[str]:
    """Dims without an index whose length differs between the datasets (peaks); ``sizes``: each
    dataset's, when the caller has them."""
    sizes = [dict(p.sizes) for p in datasets] if sizes is None else sizes
    unindexed = {str(d) for p, s in zip(datasets, sizes) for d in s if d != "member" and d not in p.indexes}
    return sorted(d for d in unindexed if len({s.get(d) for s in sizes}) > 1)


def stack(datasets: list[Member], ragged: list[str]) -> xr.Dataset:
    """Datasets concatenated along ``member`` (a new dim, or the one they have), without
    attributes; the ``ragged`` dims padded with NaN.  What :func:`concat_stack` gives, in
    numpy when the datasets have the same variables, dims, attributes and indexes (a sweep's
    members do), else by it."""
    fast = _numpy_stack(datasets, ragged)
    return concat_stack([dataset(d) for d in datasets], ragged) if fast is None else fast


def _numpy_stack(datasets: list[Member], ragged: list[str]) -> xr.Dataset | None:
    """:func:`stack` by numpy; None where it needs xarray's alignment (see :func:`stack`)."""
    plain = _plain_stack(datasets, ragged)
    return None if plain is None else plain.dataset()


def _equal(a: Any, b: Any) -> bool:
    """``xr.Variable.equals`` of two arrays: the same dims and values (NaN equal to NaN)."""
    x, y = np.asarray(a.values), np.asarray(b.values)
    return (
        a.dims == b.dims
        and x.shape == y.shape
        and bool(np.array_equal(x, y, equal_nan=x.dtype.kind in "fc" and y.dtype.kind in "fc"))
    )


def _promote(dtype: np.dtype) -> np.dtype | None:
    """The type a padded numeric array takes to hold NaN, as xarray promotes it (``dtypes.
    maybe_promote``: integers of 2 bytes or fewer to float32, others to float64); None for
    other kinds (padded by xarray)."""
    if dtype.kind == "f":
        return dtype
    if dtype.kind in "iu":
        return np.dtype(np.float32 if dtype.itemsize <= 2 else np.float64)
    return None


def _plain_stack(
    datasets: list[Member], ragged: list[str], sizes: list[dict[str, int]] | None = None
) -> Part | None:
    """:func:`stack` as a Part of plain arrays (``Recorded``: data variables first, then the
    coordinates, as xarray orders them); None where it needs xarray's alignment (see
    :func:`stack`).  ``sizes``: each dataset's, when the caller has them."""
    first = datasets[0]
    along = "member" in first.dims
    names = list(first.variables)
    indexes = set(first.indexes)
    coord_names = set(first.coords)
    if any(list(ds.variables) != names for ds in datasets) or "member" in indexes:
        return None
    if any(not _equal(ds.variables[n], first.variables[n]) for n in indexes for ds in datasets[1:]):
        return None  # the outer join would align them
    each = ([dict(ds.sizes) for ds in datasets] if sizes is None else sizes) if ragged else []
    longest = {d: max(s.get(d, 0) for s in each) for d in ragged}
    out: dict[str, Recorded] = {}
    for name in names:
        vs = [ds.variables[name] for ds in datasets]
        v0 = vs[0]
        if any(v.dims != v0.dims or v.attrs != v0.attrs for v in vs):
            return None
        if name in indexes or (name in coord_names and "member" not in v0.dims):
            if all(_equal(v, v0) for v in vs[1:]):
                out[name] = Recorded(tuple(v0.dims), np.asarray(v0.values), dict(v0.attrs))
                continue
            if name in indexes or along:
                return None
        if along and tuple(v0.dims[:1]) != ("member",):
            return None
        arrays = [np.asarray(v.values) for v in vs]
        inner = v0.dims[1:] if along else v0.dims
        shape = [longest.get(d, n) for d, n in zip(inner, arrays[0].shape[1:] if along else arrays[0].shape)]
        if any(list(a.shape[1:] if along else a.shape) != shape for a in arrays):
            dtype = _promote(arrays[0].dtype)
            if dtype is None:
                return None
            counts = [a.shape[0] if along else 1 for a in arrays]
            data = np.full((sum(counts), *shape), np.nan, dtype=dtype)
            at = 0
            for a, c in zip(arrays, counts, strict=True):
                block = a if along else a[np.newaxis]
                data[(slice(at, at + c), *(slice(0, n) for n in block.shape[1:]))] = block
                at += c
        else:
            data = np.concatenate(arrays) if along else np.stack(arrays)
        out[name] = Recorded(tuple(v0.dims) if along else ("member", *v0.dims), data, dict(v0.attrs))
    ordered = {n: v for n, v in out.items() if n not in coord_names}
    ordered.update((n, v) for n, v in out.items() if n in coord_names)
    return Part(ordered, {}, tuple(n for n in ordered if n in coord_names and n not in indexes))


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


def pack_part(datasets: list[Member], keys: list[str]) -> Part:
    """Members' raw datasets (as stored; Datasets or :class:`Part` s) as one batch (see the
    module docstring), as its parts: plain arrays where the members stack in numpy (a sweep's
    members do), xarray's Variables where they need its alignment (:func:`stack`)."""
    each = [dict(ds.sizes) for ds in datasets]  # read once: a Part's sizes are derived
    ragged = ragged_dims(datasets, each)
    batch = _plain_stack(datasets, ragged, each)
    if batch is None:
        batch = Part.of(concat_stack([dataset(d) for d in datasets], ragged))
    variables = batch.variables
    coords = set(batch.coords)
    for d in ragged:
        variables[f"{SIZE_PREFIX}{d}"] = Recorded(
            ("member",), np.asarray([s.get(d, 0) for s in each], np.int64), {}
        )
        for name, var in variables.items():
            if name not in coords and d in var.dims:
                var.attrs[DTYPE_ATTR] = datasets[0].variables[name].dtype.str
    names = list(dict.fromkeys(k for ds in datasets for k in ds.attrs))
    attrs: dict[str, Any] = {}
    for name in names:
        values = [ds.attrs.get(name, _MISSING) for ds in datasets]
        if name != store.SHA_ATTR and _same(values):  # the batch file has a digest of its own
            attrs[name] = values[0]
        else:
            column, vattrs = _attr_column([None if v is _MISSING else v for v in values])
            variables[f"{RUN_PREFIX}{name}"] = Recorded(("member",), column, vattrs)
    variables[KEY_VAR] = Recorded(("member",), np.asarray(keys, dtype=str), {})
    batch.attrs = attrs
    return batch


def pack(datasets: list[Member], keys: list[str]) -> xr.Dataset:
    """:func:`pack_part`'s batch as a Dataset."""
    return pack_part(datasets, keys).dataset()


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


def unpack(batch: Member, i: int) -> xr.Dataset:
    """Member ``i`` of a batch (a Dataset or its parts): its raw dataset as it was stored."""
    batch = dataset(batch)
    sizes = {
        str(n)[len(SIZE_PREFIX) :]: int(batch[n].values[i])
        for n in batch.variables
        if str(n).startswith(SIZE_PREFIX)
    }
    # a member that records nothing has no variable along member: its dataset is empty
    ds = batch.drop_vars([n for n in batch.variables if _private(str(n))]).isel(
        member=i, missing_dims="ignore"
    )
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


def keys_of(batch: Member) -> list[str]:
    """The member keys a batch (a Dataset or its parts) holds, in member order (its
    ``member_key`` variable, covered by the file's content digest)."""
    return [str(k) for k in batch.variables[KEY_VAR].values]


def holds(batch: Member, keys: list[str]) -> bool:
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


def public(batch: Member) -> xr.Dataset:
    """A batch dataset (or its parts) without its bookkeeping (keys, sizes, per-member
    attributes, dtypes)."""
    batch = dataset(batch)
    out = batch.drop_vars([n for n in batch.variables if _private(str(n))])
    for var in out.variables.values():
        var.attrs.pop(DTYPE_ATTR, None)
    out.attrs = {}
    return out
