"""numba: compile once per process, one writer at a time.

A process compiles (or loads from numba's disk cache) the kernels of the integrators it runs once,
in :func:`warm_numba`; a file lock on the cache folder (:mod:`pipeline.engine.numba_cache`, where
the folder is chosen) lets one process compile and write the cache while the others wait and then
load it.  The sweeps' workers (:mod:`pipeline.workflow.sweep`)
and the figure workers' parent (:func:`pipeline.workflow.stages.make_figures`, before it forks)
warm the families their runs use.
"""

from __future__ import annotations

import logging
import os
import socket
import sys
import threading
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from pipeline.engine.numba_cache import cache_lock, warm_marker

log = logging.getLogger(__name__)


REFERENCE = "dop853"
"""The family of the adaptive reference (its right-hand side and the samplers)."""
POW_WARMUP_N = 2.5
"""The exponent a warm-up run of the ``o**n`` force law uses (any n outside ``SPECIALISED``)."""

_warm_lock = threading.Lock()
_warmed: set[str] = set()


def family(integrator: str, n: float) -> str | None:
    """The kernel family of a run: ``"<integrator>/law<code>"`` for a fixed-step integrator (its
    stepping loop with its step for one force law, and the observers:
    ``kernels.advance.stepping_loop``; code from ``forces.law_code``, ``pow`` for ``o**n``),
    ``"dop853"`` for the reference; None for another code's runs (``PEERS``: nothing to warm)."""
    from pipeline.engine.integrators import INTEGRATORS
    from pipeline.engine.kernels.forces import law_code

    if integrator == REFERENCE:
        return REFERENCE
    if integrator not in INTEGRATORS:
        return None
    code = law_code(n)
    return f"{integrator}/law{code if code >= 0 else 'pow'}"


def families_of(scenes: Iterable[Any]) -> list[str]:
    """The kernel families the runs of ``scenes`` use (sorted)."""
    return sorted({f for s in scenes if (f := family(s.method.integrator, s.law.n)) is not None})


def _split(name: str) -> tuple[str, int | None]:
    """(integrator, law code) of a family name (None for the reference); a clear ValueError for
    a name that is none."""
    from pipeline.engine.integrators import INTEGRATORS
    from pipeline.engine.kernels.forces import LAW_CODES, POW

    if name == REFERENCE:
        return name, None
    integrator, _, law = name.partition("/law")
    code = POW if law == "pow" else int(law) if law.isdigit() else None
    if integrator not in INTEGRATORS or code not in LAW_CODES:
        known = ", ".join([REFERENCE, *(f"{i}/law<2n or pow>" for i in INTEGRATORS)])
        raise ValueError(f"unknown kernel family {name!r}; known: {known}")
    return integrator, code


def _warmup_scene(name: str) -> Any:
    """A 2-striker, 3-grain scene that records everything, so that one tiny run compiles every
    kernel (and every signature) the family's real runs use."""
    from pipeline.scenes.model import Scene

    integrator, code = _split(name)
    method = {"integrator": integrator} if code is None else {"integrator": integrator, "dt_natural": 0.02}
    n = 1.5 if code is None else code / 2 if code >= 0 else POW_WARMUP_N
    return Scene(
        name=f"numba-warmup-{name.replace('/', '-')}",
        law={"n": n},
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


def _dispatchers(families: Iterable[str]) -> dict[str, Any]:
    """The numba dispatchers of ``families`` (the kernels, the families' stepping loops; the
    reference for dop853), by ``module.name``."""
    import importlib
    import pkgutil

    from numba.core.registry import CPUDispatcher

    from pipeline.engine import kernels

    families = [_split(f) for f in families]
    names = [f"pipeline.engine.kernels.{m.name}" for m in pkgutil.iter_modules(kernels.__path__)]
    if (REFERENCE, None) in families:
        names.append("pipeline.engine.reference")
    found = {}
    for name in names:
        mod = importlib.import_module(name)
        for attr, obj in vars(mod).items():
            if isinstance(obj, CPUDispatcher) and obj.__module__ == name:
                found[f"{name}.{attr}"] = obj
    from pipeline.engine.integrators import INTEGRATORS

    for integrator, code in families:
        if code is not None:
            loop = INTEGRATORS[integrator].loops[code]
            found[f"{loop.__module__}.{loop.__qualname__}"] = loop
    return found


def numba_stats(families: Iterable[str]) -> dict[str, dict[str, int]]:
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


def _sources(family: str) -> set[Path]:
    """The source files of the family's kernels (what its warm marker is stamped with)."""
    return {Path(sys.modules[d.__module__].__file__) for d in _dispatchers([family]).values()}


def _misses(family: str) -> int:
    return sum(s["misses"] for s in numba_stats([family]).values())


def warm_numba(families: Iterable[str]) -> dict[str, str]:
    """Compile (or load from the disk cache) the kernels of ``families`` in this process, once.

    Returns ``{family: how}`` with ``how`` one of ``"in memory"`` (this process was warm),
    ``"loaded"`` (from the disk cache, under a shared lock) or ``"compiled"`` (and saved, under
    the exclusive lock).  Safe to call from many processes and threads at once.
    """
    from pipeline.engine.simulate import simulate

    done: dict[str, str] = {}
    with _warm_lock:
        for family in dict.fromkeys(families):
            _split(family)
            if family in _warmed:
                done[family] = "in memory"
                continue
            marker = warm_marker(family, _sources(family))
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
