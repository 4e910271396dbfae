"""The dask clients and clusters the sweeps share: one per scheduler address, or per shape of
LocalCluster (started on first need, kept for the rest of the interpreter, closed at exit), and
a clear :class:`ClusterError` for a scheduler that does not answer."""

from __future__ import annotations

import atexit
import contextlib
import logging
import os
import signal
import threading
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

CONNECT_TIMEOUT_S = 10.0
"""How long connecting to a scheduler may take before it is reported as unreachable."""


class ClusterError(RuntimeError):
    """The dask scheduler cannot be reached, or was lost, or every worker was: what happened,
    the address and what to do.  Members finished before are in the cache."""


def default_workers() -> int:
    """Worker processes of a default LocalCluster: the CPUs this process may run on."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not Linux
        return max(1, os.cpu_count() or 1)


@dataclass
class Session:
    """A client, the LocalCluster started for it (None for a scheduler's), and the kernel families
    its workers have warmed."""

    client: Any
    cluster: Any = None
    warmed: set[str] = field(default_factory=set)

    def close(self) -> None:
        with contextlib.suppress(Exception):
            self.client.close()
        if self.cluster is not None:
            with contextlib.suppress(Exception):
                self.cluster.close()


@contextlib.contextmanager
def _without_interrupts() -> Iterator[None]:
    """Ctrl-C (SIGINT) ignored inside, in the main thread (signals are only its to handle).
    Worker processes started inside inherit the ignoring: a terminal's Ctrl-C, which reaches
    every process of the group, then interrupts the command alone, which closes its cluster
    (workers stopped in the middle of a task print tracebacks and can leave a close waiting
    forever).  A cluster's close is not cut short either: it takes a few seconds.  The price: a
    Ctrl-C in the ~2 s a LocalCluster takes to start is lost (only an ignored SIGINT passes to a
    spawned process; blocking it as well does not keep it pending, measured)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    before = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, before)


_sessions: dict[tuple, Session] = {}


_sessions_lock = threading.Lock()


def close_all() -> None:
    """Close every client and LocalCluster this module started (also run at exit)."""
    with _sessions_lock, _without_interrupts():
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


def shared_session(address: str | None, workers: int | None, processes: bool) -> Session:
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
            s = Session(connect(address))
        else:
            n = workers or default_workers()
            with _without_interrupts():
                cluster = LocalCluster(
                    n_workers=n,
                    threads_per_worker=1,
                    processes=processes,
                    dashboard_address="127.0.0.1:0",
                    silence_logs=logging.CRITICAL,
                )
            s = Session(Client(cluster, set_as_default=False), cluster)
        _sessions[key] = s
        return s


def free_cpus(cpus: int) -> int:
    """The CPUs not already busy: ``cpus`` less the whole part of the 1-minute load average, at
    least 1 (on a machine other work keeps busy, figures made at once only share the same CPU)."""
    try:
        load = os.getloadavg()[0]
    except OSError:  # not available on this platform
        load = 0.0
    return max(1, cpus - int(load))
