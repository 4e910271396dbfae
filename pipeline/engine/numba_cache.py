"""numba's on-disk cache: one folder per version of the kernels, one writer at a time.

numba's cache checks only the source file of the function it compiled, not the files of the
kernels it calls, so an edited step function could be served stale from a cached loop.  The
cache therefore lives in a folder named after a hash of every kernel source
(:func:`kernel_cache_dir`: ``.cache/numba/<hash>``), which ``import pipeline`` sets as
``NUMBA_CACHE_DIR`` before numba is imported, unless the user set it
(:func:`use_kernel_cache_dir`).  :func:`numba_cache_dir` is the folder numba uses in this
process, whichever it is: the one :func:`cache_lock` locks and :func:`warm_marker` marks.

Each file of numba's cache is written atomically, but the index of a function is a
read-modify-write, so two processes must not write one folder at once: a process that warms a
kernel family (:func:`pipeline.workflow.warm.warm_numba`) compiles under the exclusive lock and
leaves the family's marker; a later process that finds the marker loads under a shared lock.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
from collections.abc import Iterable, Iterator
from pathlib import Path

KERNELS = Path(__file__).parent / "kernels"
"""The kernel sources whose hash names the cache folder."""


def kernel_cache_dir() -> Path:
    """``<repository>/.cache/numba/<hash>``: the hash (16 hex digits) of every kernel source
    file's name and bytes, in name order."""
    h = hashlib.sha256()
    for f in sorted(KERNELS.glob("*.py")):
        h.update(f.name.encode() + b"\0" + f.read_bytes())
    return Path(__file__).resolve().parents[2] / ".cache" / "numba" / h.hexdigest()[:16]


def use_kernel_cache_dir() -> None:
    """Set ``NUMBA_CACHE_DIR`` to :func:`kernel_cache_dir` unless it is set (before numba is
    imported: numba reads it once)."""
    os.environ.setdefault("NUMBA_CACHE_DIR", str(kernel_cache_dir()))


def numba_cache_dir() -> Path:
    """The folder numba caches compiled kernels in for this process."""
    from numba.core import config

    if config.CACHE_DIR:
        return Path(config.CACHE_DIR)
    return KERNELS.resolve() / "__pycache__"


@contextlib.contextmanager
def cache_lock(exclusive: bool) -> Iterator[None]:
    """An inter-process lock on this process's numba cache folder (``flock``; shared or
    exclusive).  Writers of the cache hold it exclusively."""
    import fcntl

    folder = numba_cache_dir()
    folder.mkdir(parents=True, exist_ok=True)
    with open(folder / "pipeline-warm.lock", "a+b") as fh:
        fcntl.flock(fh.fileno(), fcntl.LOCK_EX if exclusive else fcntl.LOCK_SH)
        try:
            yield
        finally:
            fcntl.flock(fh.fileno(), fcntl.LOCK_UN)


def _fingerprint(family: str, sources: Iterable[Path]) -> str:
    """What numba's cache keys depend on for this family: numba and Python versions, the CPU
    (numba's codegen magic tuple) and the stamp (mtime, size) of every source file of its
    kernels (``sources``)."""
    import json
    import socket
    import sys

    import numba
    from numba.core.registry import cpu_target

    stamps = [(p.name, p.stat().st_mtime_ns, p.stat().st_size) for p in sorted(set(sources))]
    try:
        cpu = list(cpu_target.target_context.codegen().magic_tuple())
    except Exception:  # noqa: BLE001 -- private numba API: fall back to the host name
        cpu = [socket.gethostname()]
    payload = json.dumps([family, numba.__version__, sys.version, cpu, stamps])
    return hashlib.sha256(payload.encode()).hexdigest()[:20]


def warm_marker(family: str, sources: Iterable[Path]) -> Path:
    """The file that says the cache folder holds ``family``'s kernels compiled from ``sources``
    by this numba and Python on this CPU: ``<cache>/pipeline-warm/<family>-<fingerprint>.ok``."""
    return (
        numba_cache_dir() / "pipeline-warm" / f"{family.replace('/', '-')}-{_fingerprint(family, sources)}.ok"
    )
