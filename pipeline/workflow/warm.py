"""numba: compile once per process, one writer at a time.

A process compiles (or loads from numba's disk cache) the kernels of the integrators it runs once,
in :func:`warm_numba`; a file lock on the cache folder lets one process compile and write the
cache while the others wait and then load it.  The sweeps' workers (:mod:`pipeline.workflow.sweep`)
and the figure workers' parent (:func:`pipeline.workflow.stages.make_figures`, before it forks)
warm the families their runs use.
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import json
import logging
import os
import socket
import sys
import threading
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any

log = logging.getLogger(__name__)


FAMILIES = ("gear4", "verlet", "rkn4", "bm4", "dop853")
"""Kernel families, one per integrator: a fixed-step integrator's stepping loop with its step and
the observers (``kernels.advance.stepping_loop``), or ``dop853`` (the reference's right-hand side
and the samplers).  Another code's runs (``PEERS``) have none to warm."""

_warm_lock = threading.Lock()
_warmed: set[str] = set()


def families_of(integrators: Iterable[str]) -> list[str]:
    """The kernel families the runs of ``integrators`` use (sorted; none for another code's)."""
    return sorted(set(integrators) & set(FAMILIES))


def _warmup_scene(family: str) -> Any:
    """A 2-striker, 3-grain scene that records everything, so that one tiny run compiles every
    kernel (and every signature) the family's real runs use."""
    from pipeline.scenes.model import Scene

    method = {"integrator": "dop853"} if family == "dop853" else {"integrator": family, "dt_natural": 0.02}
    return Scene(
        name=f"numba-warmup-{family}",
        chain={"grains": 3},
        strikers={"count": 2, "gaps": [0.01]},
        method=method,
        stop={"time": 0.5},
        tolerance={"energy": 1.0},
        record={
            "peaks": {"contacts": "all"},
            "fields": [
                {"quantity": q, "at": "all", "every": 0.1}
                for q in ("compression", "velocity", "displacement")
            ],
            "energy": {"every": 0.1},
            "profiles": {"times": [0.2]},
            "final_state": True,
        },
    )


def _dispatchers(families: Iterable[str] = FAMILIES) -> dict[str, Any]:
    """The numba dispatchers of ``families`` (the kernels, the stepping loops of the families'
    integrators; the reference for dop853), by ``module.name``."""
    import importlib
    import pkgutil

    from numba.core.registry import CPUDispatcher

    from pipeline.engine import kernels

    names = [f"pipeline.engine.kernels.{m.name}" for m in pkgutil.iter_modules(kernels.__path__)]
    if "dop853" in families:
        names.append("pipeline.engine.reference")
    found = {}
    for name in names:
        mod = importlib.import_module(name)
        for attr, obj in vars(mod).items():
            if isinstance(obj, CPUDispatcher) and obj.__module__ == name:
                found[f"{name}.{attr}"] = obj
    from pipeline.engine.integrators import INTEGRATORS

    for integ in INTEGRATORS.values():
        if integ.name in families:
            found[f"{integ.loop.__module__}.{integ.loop.__qualname__}"] = integ.loop
    return found


def numba_stats(families: Iterable[str] = FAMILIES) -> dict[str, dict[str, int]]:
    """This process's numba state per dispatcher: ``overloads`` compiled or loaded in memory,
    ``hits`` (loaded from the disk cache) and ``misses`` (compiled here).  For tests and
    diagnostics: run it on workers with ``client.run(numba_stats)``."""
    return {
        name: {
            "overloads": len(d.overloads),
            "hits": sum(d.stats.cache_hits.values()),
            "misses": sum(d.stats.cache_misses.values()),
        }
        for name, d in _dispatchers(families).items()
    }


def numba_cache_dir() -> Path:
    """The folder numba caches compiled kernels in for this process."""
    from numba.core import config

    if config.CACHE_DIR:
        return Path(config.CACHE_DIR)
    return Path(__file__).resolve().parents[1] / "engine" / "kernels" / "__pycache__"


def _fingerprint(family: str) -> str:
    """What numba's cache keys depend on for this family: numba and Python versions, the CPU
    (numba's codegen magic tuple) and the stamp (mtime, size) of every kernel source file."""
    import numba
    from numba.core.registry import cpu_target

    sources = sorted({Path(sys.modules[d.__module__].__file__) for d in _dispatchers([family]).values()})
    stamps = [(p.name, p.stat().st_mtime_ns, p.stat().st_size) for p in sources]
    try:
        cpu = list(cpu_target.target_context.codegen().magic_tuple())
    except Exception:  # noqa: BLE001 -- private numba API: fall back to the host name
        cpu = [socket.gethostname()]
    payload = json.dumps([family, numba.__version__, sys.version, cpu, stamps])
    return hashlib.sha256(payload.encode()).hexdigest()[:20]


@contextlib.contextmanager
def cache_lock(exclusive: bool) -> Iterator[None]:
    """An inter-process lock on this process's numba cache folder (``flock``; shared or
    exclusive).  Writers of the cache hold it exclusively."""
    folder = numba_cache_dir()
    folder.mkdir(parents=True, exist_ok=True)
    with open(folder / "pipeline-warm.lock", "a+b") as fh:
        fcntl.flock(fh.fileno(), fcntl.LOCK_EX if exclusive else fcntl.LOCK_SH)
        try:
            yield
        finally:
            fcntl.flock(fh.fileno(), fcntl.LOCK_UN)


def _misses(family: str) -> int:
    return sum(s["misses"] for s in numba_stats([family]).values())


def warm_numba(families: Iterable[str] = ("bm4",)) -> dict[str, str]:
    """Compile (or load from the disk cache) the kernels of ``families`` in this process, once.

    Returns ``{family: how}`` with ``how`` one of ``"in memory"`` (this process was warm),
    ``"loaded"`` (from the disk cache, under a shared lock) or ``"compiled"`` (and saved, under
    the exclusive lock).  Safe to call from many processes and threads at once.
    """
    from pipeline.engine.simulate import simulate

    done: dict[str, str] = {}
    with _warm_lock:
        for family in dict.fromkeys(families):
            if family not in FAMILIES:
                raise ValueError(f"unknown kernel family {family!r}; known: {', '.join(FAMILIES)}")
            if family in _warmed:
                done[family] = "in memory"
                continue
            marker = numba_cache_dir() / "pipeline-warm" / f"{family}-{_fingerprint(family)}.ok"
            how = "loaded"
            if marker.exists():
                with cache_lock(exclusive=False):
                    before = _misses(family)
                    simulate(_warmup_scene(family))
                    if _misses(family) > before:
                        # the marker outlived cache files someone removed: this process compiled
                        # under the shared lock; drop the marker so the next one takes the
                        # exclusive lock and rewrites the cache alone
                        log.warning(
                            "numba cache in %s was incomplete; compiled %s", marker.parent.parent, family
                        )
                        marker.unlink(missing_ok=True)
                        how = "compiled"
            else:
                with cache_lock(exclusive=True):
                    before = _misses(family)
                    simulate(_warmup_scene(family))
                    how = "compiled" if _misses(family) > before else "loaded"
                    marker.parent.mkdir(parents=True, exist_ok=True)
                    marker.write_text(f"warmed by pid {os.getpid()} on {socket.gethostname()}\n")
            _warmed.add(family)
            done[family] = how
    return done
