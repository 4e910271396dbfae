"""A sweep's batch as a task: where it runs, its missing members simulated and its file written
(numba warmed first, netCDF I/O one thread at a time), and what goes back instead of the batch
(:class:`Landed`: the file and the keys in it) with the members that failed
(``runners.MemberFailure``).  The tasks of the dask runner
(:mod:`pipeline.workflow.sweep`), also run in the client for a few members.
"""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import xarray as xr

from pipeline.scenes.scenario import Scenario
from pipeline.store import netcdf as store
from pipeline.workflow import batches, cache_keys, runs
from pipeline.workflow.paths import Paths
from pipeline.workflow.runners import MemberFailure
from pipeline.workflow.warm import families_of, warm_numba

_io_lock = threading.RLock()


@contextlib.contextmanager
def netcdf_io() -> Iterator[None]:
    """Hold while reading or writing cache files in a process that runs dask tasks.

    netCDF I/O here (xarray + netCDF4 1.7 + HDF5 2.2) is not safe from two threads of one
    process at once, xarray's own locks notwithstanding: three threads looping over
    ``store.write_dataset``/``read_dataset`` segfault within seconds (measured).  So one thread
    of a process does cache I/O at a time.  Worker processes have one thread each (the default),
    so this never waits there; thread workers (``processes=False``) run whole members one at a
    time, which costs them nothing as the numba loop holds the GIL anyway.  (The write lock is
    the store's own process-local one, whatever the dask scheduler: see
    ``pipeline.store.netcdf._write_netcdf``.)
    """
    with _io_lock:
        yield


def compute_batch(
    scenario: Scenario,
    batch: runs.Batch,
    paths: Paths,
    force: bool,
    found: dict[str, tuple[Path, int]] | None = None,
) -> tuple[batches.Member | None, list[MemberFailure]]:
    """Warm numba (once per process), simulate a batch's missing members and write its file;
    returns the batch as stored (None when every member failed) and the failures.  ``found``:
    where its members are stored already, when the caller has looked."""
    warm_numba(families_of(m.scene for m in batch.members))
    failed: runs.Failures = []
    with netcdf_io():
        ds = runs.simulate_batch(scenario, batch, paths, force, failures=failed, found=found)
    return ds, [MemberFailure.of(m, exc) for m, exc in failed]


@dataclass(frozen=True)
class Landed:
    """What a task sends back instead of its batch: the file it wrote (an absolute path on the
    worker's disk), the member keys it holds (in member order; fewer than the batch's when some
    failed) and the worker's address (to read the file there when the client's disk is not the
    worker's).  A few hundred bytes, where the batch would be ~1-2 MB."""

    path: str
    keys: tuple[str, ...]
    worker: str | None
    key: str | None = None
    """A single run's key (its file's ``store_key``); None for a batch, whose ``keys`` say it."""


def batch_task(
    scenario: Scenario,
    batch: runs.Batch,
    paths: Paths,
    force: bool,
    found: dict[str, tuple[Path, int]] | None = None,
) -> tuple[Landed | None, list[MemberFailure]]:
    """The task: :func:`compute_batch`, returning a :class:`Landed` summary of the file it
    wrote (None when every member failed) and the failures."""
    ds, failures = compute_batch(scenario, batch, paths, force, found)
    if ds is None:
        return None, failures
    keys = tuple(batches.keys_of(ds)) if batch.sweep else ()
    key = None if batch.sweep else ds.attrs.get(store.KEY_ATTR)
    try:
        from distributed import get_worker

        worker: str | None = get_worker().address
    except (ImportError, ValueError):  # not in a worker
        worker = None
    return Landed(str(stored_path(scenario, batch, paths, keys)), keys, worker, key), failures


def stored_path(scenario: Scenario, batch: runs.Batch, paths: Paths, keys: tuple[str, ...]) -> Path:
    """Where the dataset of ``batch`` as stored has its file: ``keys``, the members it holds (a
    sweep's; none for a single run)."""
    if batch.sweep:
        return cache_keys.batch_path(scenario, batch, paths, list(keys))
    return cache_keys.member_path(scenario, batch.members[0], paths)


def read_file(path: str | Path, keys: tuple[str, ...] = (), key: str | None = None) -> xr.Dataset | None:
    """The valid dataset at ``path`` (holding the members ``keys``, or stored under ``key``, when
    given), or None.  Says nothing: a file not used is computed again, and that says why."""
    with netcdf_io():
        ds, _ = store.check_dataset(Path(path), key)
    if ds is not None and keys and not batches.holds(ds, list(keys)):
        return None
    return ds


def expected_file(scenario: Scenario, batch: runs.Batch, paths: Paths) -> Landed:
    """The file that holds exactly the batch's members when it is cached (it may not be there)."""
    if not batch.sweep:
        key = cache_keys.member_key(batch.members[0])
        return Landed(str(cache_keys.member_path(scenario, batch.members[0], paths, key=key)), (), None, key)
    keys = cache_keys.member_keys(batch.members, None, batch.base)
    return Landed(str(cache_keys.batch_path(scenario, batch, paths, keys)), tuple(keys), None)
