"""Raw runs: a member simulated (the engine, or the other code its integrator names) with its
provenance, and stored -- a single run in a file of its own, a sweep's members in batch files
(sized to fit in memory; a batch file written again with what it lacks):

    data/raw/<scenario>/<member>-<key>.nc                          a single run
    data/raw/<scenario>/<group>.batch-<first>-<last>-<key>.nc      a sweep's batch
"""

from __future__ import annotations

import json
import logging
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pipeline.engine import budget
from pipeline.engine.simulate import simulate_variables
from pipeline.peers import lammps
from pipeline.scenes.model import Scene
from pipeline.scenes.scenario import Member, Scenario
from pipeline.store import netcdf as store
from pipeline.workflow import batches
from pipeline.workflow.cache_keys import (
    batch_path,
    member_key,
    member_path,
    member_texts,
    raw_folder,
    scene_json,
)
from pipeline.workflow.paths import REPO, Paths

if TYPE_CHECKING:  # annotations only: xarray is imported where a Dataset is made
    import xarray as xr

log = logging.getLogger(__name__)


def run_scene(scene: Scene, progress: bool = False) -> batches.Part:
    """The raw dataset of ``scene`` as its parts: the engine, or the other code its integrator
    names."""
    if scene.method.integrator == lammps.NAME:
        ds = lammps.simulate(scene, progress=progress)
        return batches.Part.of(ds)
    return batches.Part(*simulate_variables(scene, progress=progress))


def shared_attrs() -> dict[str, Any]:
    """The attributes every member run now shares (CF conventions and history stamp, code
    version, packages, lock status), in the order :func:`compute_member` writes them; the
    title, comment and scene are each member's.  A batch computes them once."""
    return {**store.cf_attrs("", comment=None), **store.provenance_attrs({}, REPO)}


def compute_member(scenario: Scenario, member: Member, progress: bool = False) -> xr.Dataset:
    """Simulate one member (the engine, or the other code its integrator names): its raw
    dataset with its provenance and sweep coordinates."""
    return compute_part(scenario, member, progress).dataset()


def compute_part(
    scenario: Scenario,
    member: Member,
    progress: bool = False,
    shared: dict[str, Any] | None = None,
    scene_text: str | None = None,
) -> batches.Part:
    """:func:`compute_member`'s dataset as its parts (what a batch stacks).  ``shared``:
    :func:`shared_attrs` when the caller has them for many members; ``scene_text``: the
    canonical JSON of the member's :func:`scene_json` when it has it (:func:`member_texts`)."""
    part = run_scene(member.scene, progress=progress)
    attrs = dict(shared_attrs() if shared is None else shared)
    attrs["title"] = f"{scenario.title or scenario.file.stem}: {member.scene.name}"
    attrs["comment"] = member.scene.description
    attrs["scene_json"] = store.canonical_json(scene_json(member)) if scene_text is None else scene_text
    attrs.update(part.attrs)
    attrs["sweep_coords"] = json.dumps(member.coords)
    part.attrs = attrs
    return part


def simulate_member(
    scenario: Scenario, member: Member, paths: Paths, force: bool = False, progress: bool = False
) -> tuple[batches.Member, bool]:
    """Raw dataset of a single run (a group without sweep), from its own cache file when its key
    is unchanged and the file holds the run of that key (``store_key``).  Returns (ds, hit):
    the Dataset read back, or the run as it was stored, as its parts (a process that stores a
    run and goes needs no Dataset: :func:`batches.dataset` makes one)."""
    key = member_key(member)
    path = member_path(scenario, member, paths, key=key)
    found = store.stored(path, key, force)
    if found is not None:
        return found, True
    part = compute_part(scenario, member, progress)
    part.attrs = store.write_variables(part.variables, part.attrs, path, key)
    return part, False


Batch = batches.Batch


BATCH_BYTES = 64 * 2**20
"""The memory a batch's members may take together (each as the larger budget estimate,
``budget.estimate(...).memory_bytes``, of the group's first and last member: a swept stop time or
record grows one way): a batch is built in memory before it is written, so a sweep of large
records gets smaller batches than ``batches.SIZE``."""


def batch_size(members: list[Member]) -> int:
    """Members per batch of a sweep: ``batches.SIZE``, fewer when they would take more than
    ``BATCH_BYTES`` together."""
    ends = [members[0], members[-1]] if members else []
    each = max((budget.estimate(m.scene).memory_bytes for m in ends), default=0.0)
    return max(1, min(batches.SIZE, int(BATCH_BYTES // max(each, 1.0))))


def scenario_batches(scenario: Scenario, size: int | None = None) -> list[Batch]:
    """The scenario's members as batches in group order: a sweep cut into batches of ``size``
    (default :func:`batch_size`), a single run one batch of its own (stored in a file of its
    own)."""
    out: list[Batch] = []
    for name, g in scenario.groups.items():
        if g.dims:
            out += batches.batches(name, g.members, size or batch_size(g.members), g.base)
        else:
            out.append(Batch(name, 0, g.members, False))
    return out


Progress = Callable[[int], object]
"""Called with the number of members just done."""


Failures = list[tuple[Member, BaseException]]


def simulate_batch(
    scenario: Scenario,
    batch: Batch,
    paths: Paths,
    force: bool = False,
    progress: Progress | None = None,
    failures: Failures | None = None,
    engine_progress: bool = False,
    found: dict[str, tuple[Path, int]] | None = None,
) -> batches.Member | None:
    """A batch's dataset as stored: its file when it holds exactly these members (read back);
    else each member from any batch file of its group that holds its key, the others simulated,
    and the batch written again (atomically; other files of its range are removed) and returned
    as its parts (:func:`batches.dataset` makes a Dataset of them).  A member that raises
    propagates, the members done before it written first -- or, given ``failures``, is
    appended there and left out (None when no member is left).  A single run is :func:`simulate_member` (``engine_progress``: its own bar).
    ``found``: :func:`batches.index` of the group's files when the caller has it (else read)."""
    tick = progress or (lambda n: None)
    if not batch.sweep:
        ds = simulate_member(scenario, batch.members[0], paths, force, progress=engine_progress)[0]
        tick(1)
        return ds
    texts = member_texts(batch.members, None, batch.base)
    keys = [k for k, _ in texts]
    folder = raw_folder(scenario, paths)
    expected = batch_path(scenario, batch, paths, keys)
    opened: dict[Path, xr.Dataset | None] = {}  # each file read once (and said once if bad)
    if not force and expected.exists():
        ds = opened[expected] = store.read_dataset(expected)
        if ds is not None and batches.holds(ds, keys):
            tick(len(keys))
            return ds
        if ds is not None:
            log.warning("recomputing %s: %s", expected, batches.other_members(ds, keys))
    if force:
        found = {}
    elif found is None:
        found = batches.index(batches.group_files(folder, batch.group))
    done: list[batches.Member] = []
    done_keys: list[str] = []
    shared = shared_attrs()
    for m, (k, text) in zip(batch.members, texts, strict=True):
        ds: batches.Member | None = None
        if k in found:
            file, i = found[k]
            if file not in opened:
                opened[file] = store.read_dataset(file)
            if opened[file] is not None and batches.keys_of(opened[file])[i] == k:
                ds = batches.unpack(opened[file], i)
        if ds is None:
            try:
                ds = compute_part(scenario, m, shared=shared, scene_text=text)
                ds.attrs = store.prepare_in_place(ds.variables, ds.attrs)
            except Exception as exc:
                if failures is None:
                    _store_batch(scenario, batch, paths, done, done_keys)  # keep what finished
                    raise
                failures.append((m, exc))
                tick(1)
                continue
            except KeyboardInterrupt:
                _store_batch(scenario, batch, paths, done, done_keys)
                raise
        done.append(ds)
        done_keys.append(k)
        tick(1)
    return _store_batch(scenario, batch, paths, done, done_keys)


def _store_batch(
    scenario: Scenario, batch: Batch, paths: Paths, done: list[batches.Member], keys: list[str]
) -> batches.Part | None:
    """Write the members ``done`` of ``batch`` as its file (atomically; the other files of its
    range are removed) and return the batch as stored, as its parts; None when there are none."""
    if not done:
        return None
    path = batch_path(scenario, batch, paths, keys)
    stored = batches.pack_part(done, keys)
    stored.attrs = store.write_variables(stored.variables, stored.attrs, path, coords=stored.other_coords)
    for old in batches.group_files(raw_folder(scenario, paths), batch.group):
        if old != path and old.name.startswith(f"{store.safe_name(batch.stem)}-"):
            old.unlink(missing_ok=True)
    return stored


def files_index(scenario: Scenario, paths: Paths) -> dict[str, tuple[Path, int]]:
    """Member key -> (batch file, position) over every batch file of the scenario, read once."""
    folder = raw_folder(scenario, paths)
    return batches.index([p for g in scenario.groups for p in batches.group_files(folder, g)])
