"""The raw datasets of one scene group as one dataset: its runs stacked along ``member``, a
single run as a sweep of one (the shape ``pipeline.store.members`` describes and reads).

Part of every derived dataset's key (an analysis reads what this returns)."""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING

import numpy as np

from pipeline.scenes.scenario import SceneGroup
from pipeline.store import netcdf
from pipeline.store.compare import VOLATILE_ATTRS
from pipeline.store.members import CODE_ATTRS, MEMBER, RUN_ATTRS
from pipeline.workflow import batches

if TYPE_CHECKING:  # annotations only: xarray is imported where a Dataset is made
    import xarray as xr

NOT_SHARED = frozenset({netcdf.SHA_ATTR, netcdf.COMPLETE_ATTR, netcdf.KEY_ATTR, *VOLATILE_ATTRS})
"""Attributes of a stored file about the file -- its digest, completeness and key; when, where and
with which code it was written -- not about its runs: not kept on the combined dataset (the same
runs read from two files combine to the same dataset)."""


def combine(group: SceneGroup, parts: Iterable[batches.Member]) -> xr.Dataset:
    """One dataset per scene group (``pipeline.store.members``): a sweep, stored in batch
    datasets (:func:`pipeline.workflow.batches.pack`, in member order), or a single run, stored
    as its own dataset, is stacked along ``member`` with each sweep dimension as a coordinate of
    it; ragged dims (peaks) are padded with NaN; the ``RUN_ATTRS`` become ``run_<name>`` per
    member and the attributes all parts share (but for those about the files, ``NOT_SHARED``) stay.
    ``parts`` is read once, in order, and each batch is reduced to what the result keeps (its
    public variables, the ``RUN_ATTRS`` per member) before the next is taken, so a caller that
    hands them over one by one (``stages.simulate_scenario``) never holds every whole batch and
    the result at once."""
    if not group.dims:  # a single run's own file: a batch of one
        parts = (batches.pack([p], [""]) for p in parts)
    coords = {dim: [m.coords[dim] for m in group.members] for dim in group.dims}
    return stacked(parts, coords)


def one_run(ds: xr.Dataset) -> xr.Dataset:
    """A single run's own dataset (as simulated or stored) as its group's dataset: a sweep of
    one (what :func:`combine` gives for a group without sweep)."""
    return stacked([batches.pack([ds], [""])], {})


def stacked(parts: Iterable[batches.Member], coords: dict[str, list]) -> xr.Dataset:
    """Batch datasets (or their parts) stacked along ``member`` (see :func:`combine`),
    ``coords`` (sweep dim -> value per member) as coordinates along it."""
    public: list[xr.Dataset] = []
    runs: dict[str, list] = {name: [] for name in RUN_ATTRS + CODE_ATTRS}
    shared: dict | None = None
    for p in map(batches.dataset, parts):
        attrs = {k: v for k, v in p.attrs.items() if k not in NOT_SHARED and k not in runs}
        shared = attrs if shared is None else {k: v for k, v in shared.items() if _same(attrs.get(k), v)}
        public.append(batches.public(p))
        for name in runs:
            runs[name] += batches.member_attrs(p, name)
        del p  # the batch goes (but for what ``public`` keeps) before the next is asked for
    ds = batches.stack(public, batches.ragged_dims(public))
    del public
    n = len(runs[RUN_ATTRS[0]])  # members (a run may record nothing along member: no field, no peak)
    ds = ds.assign_coords({MEMBER: (MEMBER, list(range(n)))})
    for dim, values in coords.items():
        ds = ds.assign_coords({dim: (MEMBER, values)})
    for name in RUN_ATTRS:
        ds[f"run_{name}"] = (MEMBER, _column(runs.pop(name)))
    for name, values in runs.items():
        if any(v is not None for v in values):
            ds[f"run_{name}"] = (MEMBER, _column(["" if v is None else str(v) for v in values]))
    ds.attrs = shared or {}
    return ds


def _same(a: object, b: object) -> bool:
    try:
        return type(a) is type(b) and bool(np.all(a == b))
    except (TypeError, ValueError):
        return False


_CHUNK = 4096
"""Members per copy of :func:`_column`."""


def _column(values: list) -> np.ndarray | list:
    """``values`` as the array ``np.asarray`` makes of them; strings (each member's scene JSON:
    ~200 MiB for 1e5 members) are copied in chunks into the array, so the conversion does not
    hold a second copy of it."""
    if not values or not all(type(v) is str for v in values):
        return values
    out = np.empty(len(values), dtype=f"<U{max(1, max(map(len, values)))}")
    for i in range(0, len(values), _CHUNK):
        out[i : i + _CHUNK] = values[i : i + _CHUNK]
    return out
