"""What the cache holds, computing nothing: whether each member's raw dataset is stored, and a
figure's derived dataset when it is stored, valid and of its key."""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING

from pipeline.scenes.scenario import Scenario
from pipeline.store import netcdf as store
from pipeline.workflow import batches
from pipeline.workflow.cache_keys import (
    batch_path,
    derived_key,
    derived_path,
    engine_key,
    member_key,
    member_keys,
    member_path,
    raw_folder,
)
from pipeline.workflow.figures import Figure
from pipeline.workflow.paths import Paths
from pipeline.workflow.runs import scenario_batches

if TYPE_CHECKING:  # annotations only: xarray is imported where a Dataset is made
    import xarray as xr


def cached_members(scenario: Scenario, paths: Paths) -> list[bool]:
    """Whether each member's raw dataset is in the cache, in group order: a single run's file
    there and stored under its key (its ``store_key``, read alone), a sweep member's key in a
    batch file of its group (the batch file named after exactly the batch's keys, or the key
    variable of the group's files).  Keys are computed only for a group that has files, so a
    large sweep that never ran costs no keys."""
    folder = raw_folder(scenario, paths)
    try:
        names = os.listdir(folder)
    except OSError:
        names = []
    engine = engine_key() if names else ""
    out: list[bool] = []
    files = {g: batches.group_files(folder, g) for g in scenario.groups} if names else {}
    present = {p.name for fs in files.values() for p in fs}
    found: dict[str, dict[str, tuple[Path, int]]] = {}
    for b in scenario_batches(scenario):
        if not b.sweep:
            m = b.members[0]
            key = member_key(m, engine) if names else ""
            out.append(bool(names) and stored_key(member_path(scenario, m, paths, key=key)) == key)
            continue
        if not files.get(b.group):
            out += [False] * len(b.members)
            continue
        keys = member_keys(b.members, engine, scenario.groups[b.group].base)
        if batch_path(scenario, b, paths, keys).name in present:
            out += [True] * len(keys)
            continue
        if b.group not in found:
            found[b.group] = batches.index(files[b.group])
        out += [k in found[b.group] for k in keys]
    return out


def cached_derived(figure: Figure, paths: Paths) -> xr.Dataset | None:
    """The figure's derived dataset when it is cached, valid and of its key, else None
    (computes nothing; a missing file is no warning, a bad one is)."""
    key = derived_key(figure)
    path = derived_path(figure, paths, key)
    return store.read_dataset(path, key) if path.exists() else None


def stored_key(path: Path) -> str | None:
    """The ``store_key`` the file at ``path`` was stored under, that one attribute read alone
    (None when there is no file, it cannot be read or it carries no key): what tells which run
    or figure a cached file holds without reading its data, as the reader compares it first
    (``store.check_dataset``).  Never raises for a bad file."""
    import netCDF4

    try:
        with netCDF4.Dataset(path) as nc:
            stored = nc.getncattr(store.KEY_ATTR) if store.KEY_ATTR in nc.ncattrs() else None
    except Exception:  # noqa: BLE001 -- a missing or bad file is no cache: its run recomputes
        return None
    return stored if isinstance(stored, str) else None


def derived_stored(figure: Figure, paths: Paths) -> bool:
    """Whether the figure's derived dataset is there and stored under its key (its
    ``store_key``, read alone; the content is checked when it is read)."""
    key = derived_key(figure)
    return stored_key(derived_path(figure, paths, key)) == key


def not_stored(figures: Iterable[Figure], paths: Paths) -> list[Figure]:
    """The figures whose derived dataset is not stored intact under its key: what a reader
    that computes (:func:`load_derived`) computes.  Says nothing (the store says why a file it
    finds is not used when it recomputes it)."""
    out = []
    for f in figures:
        key = derived_key(f)
        if store.check_dataset(derived_path(f, paths, key), key)[0] is None:
            out.append(f)
    return out
