"""The raw datasets of one scene group as one dataset: a sweep stacked along ``member``.

Part of every derived dataset's key (an analysis reads what this returns)."""

from __future__ import annotations

import xarray as xr

from pipeline.scenes.loading import SceneGroup
from pipeline.workflow import batches

RUN_ATTRS = ("wall_time_s", "energy_rel_drift", "momentum_rel_drift", "dt", "steps", "end_time", "scene_json")
"""Run attributes kept per member as ``run_<name>`` variables of a combined sweep."""


def combine(group: SceneGroup, parts: list[xr.Dataset]) -> xr.Dataset:
    """One dataset per scene group: a sweep, stored in batch datasets
    (:func:`pipeline.workflow.batches.pack`, in member order), is stacked along ``member`` with
    each sweep dimension as a coordinate of it; ragged dims (peaks) are padded with NaN.  A group
    without sweep is its one run's dataset."""
    if not group.dims:
        return parts[0]
    public = [batches.public(p) for p in parts]
    ds = batches.stack(public, batches.ragged_dims(public))
    ds = ds.assign_coords(member=("member", list(range(ds.sizes["member"]))))
    for dim in group.dims:
        ds = ds.assign_coords({dim: ("member", [m.coords[dim] for m in group.members])})
    for name in RUN_ATTRS:
        ds[f"run_{name}"] = ("member", [v for p in parts for v in batches.member_attrs(p, name)])
    return ds
