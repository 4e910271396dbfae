"""The raw datasets of one scene group as one dataset: a sweep stacked along ``member``.

Part of every derived dataset's key (an analysis reads what this returns)."""

from __future__ import annotations

import xarray as xr

from pipeline.scenes.loading import SceneGroup

RUN_ATTRS = ("wall_time_s", "energy_rel_drift", "momentum_rel_drift", "dt", "steps", "end_time", "scene_json")
"""Run attributes kept per member as ``run_<name>`` variables of a combined sweep."""


def combine(group: SceneGroup, datasets: list[xr.Dataset]) -> xr.Dataset:
    """One dataset per scene group: a sweep is stacked along ``member`` with each sweep
    dimension as a coordinate of it; ragged dims (peaks) are padded with NaN."""
    if not group.dims:
        return datasets[0]
    parts = [d.copy() for d in datasets]
    for p in parts:
        p.attrs = {}
    # dims without an index whose length differs between members (peaks) cannot be aligned:
    # index them 0..len-1 so the outer join pads them with NaN, and drop that index afterwards
    ragged = sorted(
        {
            str(d)
            for p in parts
            for d in p.dims
            if d not in p.indexes and len({q.sizes.get(d) for q in parts}) > 1
        }
    )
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
    ds = ds.drop_vars(ragged)
    ds = ds.assign_coords(member=("member", list(range(len(datasets)))))
    for dim in group.dims:
        ds = ds.assign_coords({dim: ("member", [m.coords[dim] for m in group.members])})
    for name in RUN_ATTRS:
        ds[f"run_{name}"] = ("member", [d.attrs.get(name) for d in datasets])
    return ds
