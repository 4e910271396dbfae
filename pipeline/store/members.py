"""A scene group's raw data as every analysis reads it: its runs stacked along ``member``.

A sweep of N runs and a single run (a sweep of one) have the same shape: every variable that a
run records per grain, contact, time or peak gains a leading ``member`` dim (index 0..N-1, the
sweep's coordinates along it); what each run's file says about the run (its resolved scene, step,
drifts, ...: :data:`RUN_ATTRS`) is a ``run_<name>`` variable along ``member``; the attributes every
run shares (provenance) are the dataset's.  A member's scene is in one place, ``run_scene_json``,
and :func:`scene` reads it; :func:`run` gives one member as the run's own dataset."""

from __future__ import annotations

import json
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:  # annotations only: xarray is imported where a Dataset is made
    import xarray as xr

MEMBER = "member"
RUN_PREFIX = "run_"
RUN_ATTRS = (
    "wall_time_s",
    "energy_rel_drift",
    "momentum_rel_drift",
    "dt",
    "steps",
    "end_time",
    "scene_json",
)
"""Attributes of a run's file kept per member as ``run_<name>`` variables (its scene, step and
cost, how well it kept its invariants)."""
CODE_ATTRS = ("peer_version",)
"""Run attributes that only another code's runs carry (``pipeline.peers``: its version), kept
as ``run_<name>`` (an empty string for the engine's members) where any member has one."""


def count(ds: xr.Dataset) -> int:
    """Number of runs (members) of a group's dataset."""
    return int(ds.sizes[MEMBER])


def values(ds: xr.Dataset, name: str) -> np.ndarray:
    """Attribute ``name`` of every run (its ``run_<name>`` variable), in member order."""
    return np.asarray(ds[f"{RUN_PREFIX}{name}"].values)


def scene(ds: xr.Dataset, member: int = 0) -> dict[str, Any]:
    """The resolved scene (as JSON, without its limits) that run ``member`` simulated."""
    return json.loads(str(values(ds, "scene_json")[member]))


def scenes(ds: xr.Dataset) -> list[dict[str, Any]]:
    """:func:`scene` of every run, in member order."""
    return [json.loads(str(t)) for t in values(ds, "scene_json")]


def run(ds: xr.Dataset, member: int = 0) -> xr.Dataset:
    """Run ``member`` as its own dataset: no ``member`` dim (its sweep coordinates kept as
    scalars), NaN padding of ragged dims (peaks) left in place, and its ``run_<name>``
    variables back as attributes beside the shared ones -- but for its scene, which stays
    with :func:`scene`."""
    one = ds.isel({MEMBER: member}).drop_vars(MEMBER, errors="ignore")
    names = [n for n in map(str, one.data_vars) if n.startswith(RUN_PREFIX)]
    attrs = dict(ds.attrs)
    for n in names:
        attr = n[len(RUN_PREFIX) :]
        if attr != "scene_json":
            attrs[attr] = one[n].values.item()
    one = one.drop_vars(names)
    one.attrs = attrs
    return one
