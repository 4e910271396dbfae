"""The raw datasets of one scene group as one dataset: a sweep stacked along ``member``.

Part of every derived dataset's key (an analysis reads what this returns)."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import xarray as xr

from pipeline.scenes.loading import SceneGroup
from pipeline.workflow import batches

RUN_ATTRS = ("wall_time_s", "energy_rel_drift", "momentum_rel_drift", "dt", "steps", "end_time", "scene_json")
"""Run attributes kept per member as ``run_<name>`` variables of a combined sweep."""
CODE_ATTRS = ("peer_version",)
"""Run attributes that only another code's runs carry (``pipeline.peers``: its version), kept
as ``run_<name>`` (an empty string for the engine's members) where any member has one."""


def combine(group: SceneGroup, parts: Iterable[xr.Dataset]) -> xr.Dataset:
    """One dataset per scene group: a sweep, stored in batch datasets
    (:func:`pipeline.workflow.batches.pack`, in member order), is stacked along ``member`` with
    each sweep dimension as a coordinate of it; ragged dims (peaks) are padded with NaN.  A group
    without sweep is its one run's dataset.  ``parts`` is read once, in order, and each batch is
    reduced to what the result keeps (its public variables, the ``RUN_ATTRS`` per member) before
    the next is taken, so a caller that hands them over one by one (``stages.simulate_scenario``)
    never holds every whole batch and the result at once."""
    public: list[xr.Dataset] = []
    runs: dict[str, list] = {name: [] for name in RUN_ATTRS + CODE_ATTRS}
    for p in parts:
        if not group.dims:
            return p
        public.append(batches.public(p))
        for name in runs:
            runs[name] += batches.member_attrs(p, name)
        del p  # the batch goes (but for what ``public`` keeps) before the next is asked for
    ds = batches.stack(public, batches.ragged_dims(public))
    del public
    ds = ds.assign_coords(member=("member", list(range(ds.sizes["member"]))))
    for dim in group.dims:
        ds = ds.assign_coords({dim: ("member", [m.coords[dim] for m in group.members])})
    for name in RUN_ATTRS:
        ds[f"run_{name}"] = ("member", _column(runs.pop(name)))
    for name, values in runs.items():
        if any(v is not None for v in values):
            ds[f"run_{name}"] = ("member", _column(["" if v is None else str(v) for v in values]))
    return ds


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
