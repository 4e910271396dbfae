"""Sweeps on dask.distributed: the batches of a scenario file's members run as tasks, one each.

    runner = dask_runner(workers=2)                 # LocalCluster: 2 processes, 1 thread each
    runner = dask_runner(address="tcp://host:8786") # an existing scheduler

The cache is read in the client (only missing members are shipped), a failed member loses none
of the others (:class:`SweepError` lists them all), numba is warmed once per worker under a file
lock, and netCDF I/O is serialised per process.  Why each of these, and when a cluster pays:
docs/sweeps.md.
"""

from __future__ import annotations

import logging
import sys
import threading
import time
import uuid
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import xarray as xr

from pipeline.scenes.scenario import Scenario
from pipeline.store import atomic
from pipeline.store import netcdf as store
from pipeline.workflow import cache_keys, runners, runs
from pipeline.workflow.clusters import ClusterError, Session, close_all, default_workers, shared_session
from pipeline.workflow.paths import Paths
from pipeline.workflow.runners import MemberFailure, SweepError
from pipeline.workflow.sweep_tasks import (
    Landed,
    batch_task,
    compute_batch,
    expected_file,
    netcdf_io,
    read_file,
)
from pipeline.workflow.warm import families_of, warm_numba

log = logging.getLogger(__name__)

LOCAL_BELOW = 2
"""A call with fewer members than this to compute runs them in the client, not on the cluster."""
WORKERLESS_WAIT_S = 60.0
"""How long a sweep waits with no worker at all (all lost, none joining) before it fails."""
POLL_S = 1.0
"""How often a waiting sweep looks whether workers are left."""


# --------------------------------------------------------------------------------------------
# What the client ships to a task
# --------------------------------------------------------------------------------------------


def _shell(scenario: Scenario) -> Scenario:
    """The scenario without its groups: all a task needs (file stem and title), cheap to ship."""
    return Scenario(scenario.file, scenario.title, {})


def _stored(batch: runs.Batch, found: dict[str, tuple[Path, int]]) -> Iterator[tuple[str, tuple[Path, int]]]:
    """The entries of ``found`` for the members of ``batch`` (absolute paths, for a worker)."""
    for k in cache_keys.member_keys(batch.members, None, batch.base) if batch.sweep else []:
        if k in found:
            path, i = found[k]
            yield k, (Path(path).resolve(), i)


def _absolute(paths: Paths) -> Paths:
    return Paths(data=Path(paths.data).resolve(), out=Path(paths.out).resolve())


# --------------------------------------------------------------------------------------------
# The runner
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class SweepStats:
    """What the last call did: members read from the cache, computed in the client, computed
    on the cluster (submitted), and failed; ``tasks``: the batches sent to the cluster."""

    cached: int = 0
    local: int = 0
    submitted: int = 0
    failed: int = 0
    tasks: int = 0


class DaskRunner:
    """A :data:`runners.MemberRunner` on dask.distributed (see the module docstring).

    Give ``client`` (an existing ``distributed.Client``), or ``address`` (a scheduler), or
    neither (a LocalCluster of ``workers`` processes, 1 thread each, started on first need).
    ``progress``: show the tqdm bar; ``local_below``: fewer members than this to compute run in
    the client; ``workerless_wait``: seconds with no worker at all before the sweep fails.
    ``last`` holds the :class:`SweepStats` of the latest call.
    """

    def __init__(
        self,
        address: str | None = None,
        workers: int | None = None,
        *,
        client: Any = None,
        processes: bool = True,
        progress: bool = True,
        local_below: int = LOCAL_BELOW,
        workerless_wait: float = WORKERLESS_WAIT_S,
    ) -> None:
        if workers is not None and workers < 1:
            raise ValueError(f"workers must be at least 1, not {workers}")
        self.address = address
        self.workers = workers
        self.processes = processes
        self.progress = progress
        self.local_below = local_below
        self.workerless_wait = workerless_wait
        self._given = Session(client) if client is not None else None
        self.last = SweepStats()

    def __repr__(self) -> str:
        if self._given is not None:
            return "DaskRunner(client)"
        return f"DaskRunner({self.address or f'LocalCluster({self.workers or default_workers()})'})"

    def _session(self) -> Session:
        return self._given or shared_session(self.address, self.workers, self.processes)

    def __call__(
        self, scenario: Scenario, batch_list: list[runs.Batch], paths: Paths, force: bool
    ) -> Iterator[xr.Dataset]:
        """Compute what is missing (on the cluster, or in the client below ``local_below``
        members), then return an iterator over the batches' datasets in batch order, each read
        from its file when it is asked for (so the caller holds one batch at a time)."""
        results: list[Landed | xr.Dataset | None] = [None] * len(batch_list)
        todo = []
        for i, b in enumerate(batch_list):
            file = None if force else expected_file(scenario, b, paths)
            if file is None or not Path(file.path).exists():
                todo.append(i)
            else:
                results[i] = file  # read (and checked) when the caller gets to it
        total = sum(len(b.members) for b in batch_list)
        missing = sum(len(batch_list[i].members) for i in todo)
        cached = total - missing
        failures: list[MemberFailure] = []
        bar = runners.member_bar(scenario, total, cached, disable=not self.progress)
        local = missing < self.local_below
        try:
            if not todo:
                landed: Iterable[tuple[int, Landed | xr.Dataset | None, list[MemberFailure]]] = ()
            elif local:
                landed = self._run_local(scenario, batch_list, todo, paths, force)
            else:
                landed = self._run_cluster(scenario, batch_list, todo, paths, force)
            for i, ds, failed in landed:
                results[i] = ds
                for f in failed:
                    bar.write(f"member failed: {f.line()}", file=sys.stderr)
                failures += failed
                bar.set_postfix(cached=cached, failed=len(failures), refresh=False)
                bar.update(len(batch_list[i].members))
        except KeyboardInterrupt:
            self._interrupted(scenario, paths)
            raise
        finally:
            bar.close()
        self.last = SweepStats(
            cached=cached,
            local=missing if local else 0,
            submitted=0 if local else missing,
            failed=len(failures),
            tasks=0 if local else len(todo),
        )
        if failures:
            order = {m.scene.name: n for n, m in enumerate(m for b in batch_list for m in b.members)}
            failures.sort(key=lambda f: order.get(f.name, 0))
            landed_at = [r is not None for r in results]
            datasets = self._datasets(scenario, batch_list, results, paths)
            raise SweepError(
                scenario.file.stem, failures, [next(datasets) if r else None for r in landed_at], total
            )
        return self._datasets(scenario, batch_list, results, paths)

    def _interrupted(self, scenario: Scenario, paths: Paths) -> None:
        """Ctrl-C: stop the LocalCluster this runner started (closing it kills workers that may be
        writing a file) and remove the temporary files they leave.  A scheduler's workers, or a
        given client's, are not stopped: a cancelled task finishes the write it is in."""
        if self._given is None and self.address is None:
            close_all()
            atomic.remove_stale_temps(cache_keys.raw_folder(scenario, paths))

    @staticmethod
    def _datasets(
        scenario: Scenario,
        batch_list: list[runs.Batch],
        results: list[Landed | xr.Dataset | None],
        paths: Paths,
    ) -> Iterator[xr.Dataset]:
        """Each batch's dataset, in order: read from the file its entry names (dropping the
        entry), or the entry itself; a cached file found invalid now (corrupt) is computed
        again here (its failures raise :class:`SweepError`).  Skips None (all failed)."""
        for i, b in enumerate(batch_list):
            entry, results[i] = results[i], None
            if entry is None:
                continue
            ds = read_file(entry.path, entry.keys, entry.key) if isinstance(entry, Landed) else entry
            if ds is None:
                ds, failed = compute_batch(scenario, b, paths, False, runs.files_index(scenario, paths))
                if failed or ds is None:
                    raise SweepError(scenario.file.stem, failed, [ds], len(b.members))
            yield ds

    def _run_local(
        self,
        scenario: Scenario,
        batch_list: list[runs.Batch],
        todo: list[int],
        paths: Paths,
        force: bool = False,
    ) -> Iterator[tuple[int, xr.Dataset | None, list[MemberFailure]]]:
        found = {} if force else runs.files_index(scenario, paths)
        for i in todo:
            yield i, *compute_batch(scenario, batch_list[i], paths, force, found)

    def _run_cluster(
        self,
        scenario: Scenario,
        batch_list: list[runs.Batch],
        todo: list[int],
        paths: Paths,
        force: bool = False,
    ) -> Iterator[tuple[int, xr.Dataset | None, list[MemberFailure]]]:
        session = self._session()
        client = session.client
        families = set(families_of(m.scene for i in todo for m in batch_list[i].members)) - session.warmed
        if families:
            # every worker now, in parallel; workers that join later warm in their first task
            client.run(warm_numba, sorted(families))
            session.warmed |= families
        shell, remote_paths = _shell(scenario), _absolute(paths)
        run_id = uuid.uuid4().hex[:8]
        found = {} if force else runs.files_index(scenario, paths)  # once here, not per task
        futures = {}
        for i in todo:
            b = batch_list[i]
            key = f"{scenario.file.stem}-{store.safe_name(b.stem)}-{run_id}"
            mine = {} if not found else dict(_stored(b, found))
            futures[client.submit(batch_task, shell, b, remote_paths, force, mine, key=key, pure=False)] = i
        done_before = sum(len(b.members) for b in batch_list) - sum(len(batch_list[i].members) for i in todo)
        idle_since: float | None = None
        news = threading.Event()
        for fut in futures:
            fut.add_done_callback(lambda _: news.set())
        try:
            while futures:
                news.wait(POLL_S)
                news.clear()
                landed = [f for f in futures if f.done()]
                if not landed:
                    left = sum(len(batch_list[j].members) for j in futures.values())
                    idle_since = self._alive(client, idle_since, left, done_before)
                    continue
                idle_since = None
                for fut in landed:
                    i = futures.pop(fut)
                    b = batch_list[i]
                    try:
                        summary, failed = fut.result()
                    except Exception as exc:  # noqa: BLE001 -- reported with the members, others go on
                        if fut.status == "cancelled":  # the scheduler is gone, not the batch
                            left = sum(len(batch_list[j].members) for j in [i, *futures.values()])
                            self._alive(client, None, left, done_before)
                        tb = fut.traceback()
                        yield i, None, [MemberFailure.of(m, exc, tb) for m in b.members]
                        continue
                    if summary is not None:
                        summary = self._keep(client, summary, remote_paths, paths)
                    done_before += len(b.members)
                    yield i, summary, failed
        finally:
            for fut in futures:  # interrupted: do not leave work behind on the cluster
                fut.cancel()

    @staticmethod
    def _keep(client: Any, summary: Landed, remote: Paths, paths: Paths) -> Landed:
        """The landed file as this client's disk has it: the worker's file when the client sees
        it in its cache (a shared disk), else the dataset read on the worker that wrote it and
        written into this client's cache at the same place under ``paths.data`` (a remote cluster
        without a shared disk: the one time a batch itself comes back)."""
        local = Path(paths.data).resolve() / Path(summary.path).relative_to(remote.data)
        if not local.exists():
            fut = client.submit(
                read_file, summary.path, summary.keys, summary.key, workers=summary.worker, pure=False
            )
            ds = fut.result()
            if ds is not None:
                with netcdf_io():
                    store.write_dataset(ds, local, key=summary.key)
        return Landed(str(local), summary.keys, None, summary.key)

    def _alive(self, client: Any, idle_since: float | None, left: int, done: int) -> float | None:
        """Raise :class:`ClusterError` when the scheduler is lost, or no worker has been there
        for ``workerless_wait`` seconds; returns since when there has been no worker."""
        where = self.address or "the local cluster"
        kept = f"{done} member(s) done are in the cache, {left} not run; run again to compute the rest"
        try:
            workers = len(client.nthreads()) if client.status == "running" else -1
        except Exception:  # noqa: BLE001 -- CommClosedError, OSError, TimeoutError: no scheduler
            workers = -1
        if workers < 0:
            raise ClusterError(f"lost the dask scheduler at {where}; {kept}")
        if workers:
            return None
        now = time.monotonic()
        if idle_since is not None and now - idle_since > self.workerless_wait:
            raise ClusterError(
                f"no dask worker left at {where} for {self.workerless_wait:g} s (all lost, none "
                f"joined); {kept}"
            )
        return idle_since if idle_since is not None else now


def dask_runner(address: str | None = None, workers: int | None = None, **options: Any) -> DaskRunner:
    """The CLI's entry point: a :class:`DaskRunner` for scheduler ``address`` or, when None, a
    LocalCluster of ``workers`` processes (default: :func:`default_workers`).  ``options`` go to
    :class:`DaskRunner` (``client``, ``processes``, ``progress``, ``local_below``)."""
    return DaskRunner(address=address, workers=workers, **options)
