"""Sweeps on dask.distributed: the batches of a scenario file's members run as tasks, one each.

    runner = dask_runner(workers=2)                 # LocalCluster: 2 processes, 1 thread each
    runner = dask_runner(address="tcp://host:8786") # an existing scheduler

The cache is read in the client (only missing members are shipped), a failed member loses none
of the others (:class:`SweepError` lists them all), numba is warmed once per worker under a file
lock, and netCDF I/O is serialised per process.  Why each of these, and when a cluster pays:
docs/sweeps.md.
"""

from __future__ import annotations

import atexit
import contextlib
import logging
import os
import sys
import threading
import time
import traceback
import uuid
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import xarray as xr

from pipeline.scenes.loading import Member, Scenario
from pipeline.store import netcdf as store
from pipeline.workflow import batches, stages
from pipeline.workflow.warm import families_of, warm_numba

log = logging.getLogger(__name__)

LOCAL_BELOW = 2
"""A call with fewer members than this to compute runs them in the client, not on the cluster."""
CONNECT_TIMEOUT_S = 10.0
"""How long connecting to a scheduler may take before it is reported as unreachable."""
WORKERLESS_WAIT_S = 60.0
"""How long a sweep waits with no worker at all (all lost, none joining) before it fails."""
POLL_S = 1.0
"""How often a waiting sweep looks whether workers are left."""


# --------------------------------------------------------------------------------------------
# Failures
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class MemberFailure:
    """One member that raised: its scene ``name``, sweep ``coords`` (dim -> value), the
    ``error`` as ``"<ExceptionType>: <message>"`` and the formatted (remote) ``traceback``."""

    name: str
    coords: dict[str, Any]
    error: str
    traceback: str = ""

    @classmethod
    def of(cls, member: Member, exc: BaseException, tb: Any = None) -> MemberFailure:
        tb = tb if tb is not None else exc.__traceback__
        text = "".join(traceback.format_exception(type(exc), exc, tb))
        return cls(member.scene.name, dict(member.coords), f"{type(exc).__name__}: {exc}", text)

    def line(self) -> str:
        coords = ", ".join(f"{k}={v!r}" for k, v in self.coords.items()) or "no sweep coordinates"
        return f"{self.name} ({coords}): {self.error}"


class ClusterError(RuntimeError):
    """The dask scheduler cannot be reached, or was lost, or every worker was: what happened,
    the address and what to do.  Members finished before are in the cache."""


class SweepError(RuntimeError):
    """Some members of a sweep failed; all the others were computed and cached.

    ``failures``: one :class:`MemberFailure` per failed member, in member order;
    ``results``: the batches' datasets in batch order (read from their files), ``None`` where
    every member of the batch failed;
    ``scenario``: the scenario file's stem.
    """

    def __init__(
        self, scenario: str, failures: list[MemberFailure], results: list[xr.Dataset | None]
    ) -> None:
        self.scenario = scenario
        self.failures = list(failures)
        self.results = list(results)
        head = f"{len(self.failures)} of {len(self.results)} member(s) of {scenario} failed:"
        super().__init__("\n".join([head, *(f"  {f.line()}" for f in self.failures)]))

    def __reduce__(self) -> tuple[Any, ...]:
        return (SweepError, (self.scenario, self.failures, self.results))


# --------------------------------------------------------------------------------------------
# Tasks
# --------------------------------------------------------------------------------------------


def _shell(scenario: Scenario) -> Scenario:
    """The scenario without its groups: all a task needs (file stem and title), cheap to ship."""
    return Scenario(scenario.file, scenario.title, {})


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
    batch: stages.Batch,
    paths: stages.Paths,
    force: bool,
    found: dict[str, tuple[Path, int]] | None = None,
) -> tuple[xr.Dataset | None, list[MemberFailure]]:
    """Warm numba (once per process), simulate a batch's missing members and write its file;
    returns the batch as stored (None when every member failed) and the failures.  ``found``:
    where its members are stored already, when the caller has looked."""
    warm_numba(families_of(m.scene for m in batch.members))
    failed: stages.Failures = []
    with netcdf_io():
        ds = stages.simulate_batch(scenario, batch, paths, force, failures=failed, found=found)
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
    batch: stages.Batch,
    paths: stages.Paths,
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


def stored_path(scenario: Scenario, batch: stages.Batch, paths: stages.Paths, keys: tuple[str, ...]) -> Path:
    """Where the dataset of ``batch`` as stored has its file: ``keys``, the members it holds (a
    sweep's; none for a single run)."""
    if batch.sweep:
        return stages.batch_path(scenario, batch, paths, list(keys))
    return stages.member_path(scenario, batch.members[0], paths)


def read_file(path: str | Path, keys: tuple[str, ...] = (), key: str | None = None) -> xr.Dataset | None:
    """The valid dataset at ``path`` (holding the members ``keys``, or stored under ``key``, when
    given), or None.  Says nothing: a file not used is computed again, and that says why."""
    with netcdf_io():
        ds, _ = store.check_dataset(Path(path), key)
    if ds is not None and keys and not batches.holds(ds, list(keys)):
        return None
    return ds


def expected_file(scenario: Scenario, batch: stages.Batch, paths: stages.Paths) -> Landed:
    """The file that holds exactly the batch's members when it is cached (it may not be there)."""
    if not batch.sweep:
        key = stages.member_key(batch.members[0])
        return Landed(str(stages.member_path(scenario, batch.members[0], paths, key=key)), (), None, key)
    keys = stages.member_keys(batch.members, None, batch.base)
    return Landed(str(stages.batch_path(scenario, batch, paths, keys)), tuple(keys), None)


def _stored(
    batch: stages.Batch, found: dict[str, tuple[Path, int]]
) -> Iterator[tuple[str, tuple[Path, int]]]:
    """The entries of ``found`` for the members of ``batch`` (absolute paths, for a worker)."""
    for k in stages.member_keys(batch.members, None, batch.base) if batch.sweep else []:
        if k in found:
            path, i = found[k]
            yield k, (Path(path).resolve(), i)


def _absolute(paths: stages.Paths) -> stages.Paths:
    return stages.Paths(data=Path(paths.data).resolve(), out=Path(paths.out).resolve())


# --------------------------------------------------------------------------------------------
# Clusters
# --------------------------------------------------------------------------------------------


def default_workers() -> int:
    """Worker processes of a default LocalCluster: the CPUs this process may run on."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not Linux
        return max(1, os.cpu_count() or 1)


@dataclass
class _Session:
    client: Any
    cluster: Any = None
    warmed: set[str] = field(default_factory=set)

    def close(self) -> None:
        with contextlib.suppress(Exception):
            self.client.close()
        if self.cluster is not None:
            with contextlib.suppress(Exception):
                self.cluster.close()


_sessions: dict[tuple, _Session] = {}
_sessions_lock = threading.Lock()


def close_all() -> None:
    """Close every client and LocalCluster this module started (also run at exit)."""
    with _sessions_lock:
        for s in _sessions.values():
            s.close()
        _sessions.clear()


atexit.register(close_all)


def connect(address: str, timeout: float = CONNECT_TIMEOUT_S) -> Any:
    """A client of the scheduler at ``address``; :class:`ClusterError` naming it when it does
    not answer within ``timeout`` seconds (or is no address at all)."""
    from distributed import Client
    from distributed.comm import get_address_host_port, parse_address

    try:
        if parse_address(address)[0] in ("tcp", "tls", "ws", "wss"):
            get_address_host_port(address)  # a malformed address: refused before a Client exists
        return Client(address, timeout=timeout, set_as_default=False)
    except Exception as exc:  # noqa: BLE001 -- OSError, TimeoutError, ValueError for a bad address
        why = (str(exc).splitlines() or [type(exc).__name__])[0]
        raise ClusterError(
            f"cannot reach a dask scheduler at {address!r} within {timeout:g} s ({why}); start one "
            "(`dask scheduler`) and give its address, or leave out --scheduler and "
            "$DASK_SCHEDULER_ADDRESS to run serially"
        ) from None


def _session(address: str | None, workers: int | None, processes: bool) -> _Session:
    """The shared client for a scheduler address, or for a LocalCluster of that shape."""
    key = (address, workers if address is None else None, processes if address is None else None)
    with _sessions_lock:
        s = _sessions.get(key)
        if s is not None and s.client.status == "running":
            return s
        from distributed import Client, LocalCluster

        # set_as_default=False: the user's dask default stays as it was (and xarray in this
        # process keeps its local netCDF locks)
        if address is not None:
            s = _Session(connect(address))
        else:
            n = workers or default_workers()
            cluster = LocalCluster(
                n_workers=n,
                threads_per_worker=1,
                processes=processes,
                dashboard_address="127.0.0.1:0",
                silence_logs=logging.CRITICAL,
            )
            s = _Session(Client(cluster, set_as_default=False), cluster)
        _sessions[key] = s
        return s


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
    """A :data:`stages.MemberRunner` on dask.distributed (see the module docstring).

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
        self._given = _Session(client) if client is not None else None
        self.last = SweepStats()

    def __repr__(self) -> str:
        if self._given is not None:
            return "DaskRunner(client)"
        return f"DaskRunner({self.address or f'LocalCluster({self.workers or default_workers()})'})"

    def _session(self) -> _Session:
        return self._given or _session(self.address, self.workers, self.processes)

    def __call__(
        self, scenario: Scenario, batch_list: list[stages.Batch], paths: stages.Paths, force: bool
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
        bar = stages.member_bar(scenario, total, cached, disable=not self.progress)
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
            raise SweepError(scenario.file.stem, failures, [next(datasets) if r else None for r in landed_at])
        return self._datasets(scenario, batch_list, results, paths)

    @staticmethod
    def _datasets(
        scenario: Scenario,
        batch_list: list[stages.Batch],
        results: list[Landed | xr.Dataset | None],
        paths: stages.Paths,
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
                ds, failed = compute_batch(scenario, b, paths, False, stages.files_index(scenario, paths))
                if failed or ds is None:
                    raise SweepError(scenario.file.stem, failed, [ds])
            yield ds

    def _run_local(
        self,
        scenario: Scenario,
        batch_list: list[stages.Batch],
        todo: list[int],
        paths: stages.Paths,
        force: bool = False,
    ) -> Iterator[tuple[int, xr.Dataset | None, list[MemberFailure]]]:
        found = {} if force else stages.files_index(scenario, paths)
        for i in todo:
            yield i, *compute_batch(scenario, batch_list[i], paths, force, found)

    def _run_cluster(
        self,
        scenario: Scenario,
        batch_list: list[stages.Batch],
        todo: list[int],
        paths: stages.Paths,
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
        found = {} if force else stages.files_index(scenario, paths)  # once here, not per task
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
    def _keep(client: Any, summary: Landed, remote: stages.Paths, paths: stages.Paths) -> Landed:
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
