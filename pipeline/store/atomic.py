"""Atomic file writes: a file is either its old self or complete, never half-written.

The data go to a hidden temporary file beside the target (``.<name>.<pid>.<random>.tmp``), are
fsync'ed and renamed over it; on any exception (KeyboardInterrupt included) the temporary file
is removed and the exception propagates.  The one implementation for datasets, figures, pages
and records.

A failure names the file: an ``OSError`` without a file name gets the target's, and a failure
of a writer that does not speak of space (netCDF's "HDF error") on a disk with (almost) no free
space becomes ``ENOSPC``, so the user reads that it is space, and where.
"""

from __future__ import annotations

import errno
import logging
import os
import re
import shutil
import time
import uuid
from collections.abc import Callable
from pathlib import Path

log = logging.getLogger(__name__)

FULL_BELOW = 16 * 2**20
"""A disk with less free space than this (bytes) after a failed write is taken to be full."""


def temp_path(path: Path) -> Path:
    """A unique hidden temporary name beside ``path``, keeping its suffix (matplotlib and
    netCDF choose the format by it)."""
    return path.with_name(f".{path.stem}.{os.getpid()}.{uuid.uuid4().hex[:12]}.tmp{path.suffix}")


_TEMP = re.compile(r"^\..+\.(?P<pid>[0-9]+)\.[0-9a-f]{12}\.tmp(\.[^.]*)?$")
STALE_AFTER_S = 86400.0
"""A temporary file this old is stale even when its writer's process id is alive (reused)."""


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # another user's process
        return True
    return True


def remove_stale_temps(folder: Path, before: float | None = None) -> list[Path]:
    """Remove the temporary files of writers killed before they could (``kill -9``): files named
    by :func:`temp_path` in ``folder``, last modified before ``before`` (default: now) whose
    writer is no longer running, or older than :data:`STALE_AFTER_S`.  Returns what it removed."""
    before = time.time() if before is None else before
    removed: list[Path] = []
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    for entry in entries:
        m = _TEMP.match(entry.name)
        if m is None or not entry.is_file(follow_symlinks=False):
            continue
        try:
            mtime = entry.stat(follow_symlinks=False).st_mtime
            if mtime < before and (not _alive(int(m["pid"])) or time.time() - mtime > STALE_AFTER_S):
                os.unlink(entry.path)
                removed.append(Path(entry.path))
        except OSError:
            continue
    if removed:
        log.info("removed %d stale temporary file(s) in %s", len(removed), folder)
    return removed


def fsync_file(path: Path) -> None:
    """Flush a written file's data to disk."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def fsync_dir(path: Path) -> None:
    """Flush a directory entry (the rename) to disk; best effort."""
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def write_with(path: Path, writer: Callable[[Path], None]) -> Path:
    """Let ``writer`` write a temporary file, then rename it to ``path`` (see the module
    docstring).  Creates the parent folder.  Returns ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = temp_path(path)
    try:
        writer(tmp)
        fsync_file(tmp)
        os.replace(tmp, path)
    except BaseException as exc:
        try:
            tmp.unlink(missing_ok=True)
        except OSError as err:  # pragma: no cover - nothing more can be done
            log.warning("could not remove temporary file %s: %s", tmp, err)
        if isinstance(exc, Exception):
            named = _named(exc, path)
            if named is not exc:
                raise named from exc
        raise
    fsync_dir(path.parent)
    return path


def _named(exc: Exception, path: Path) -> Exception:
    """``exc`` as an ``OSError`` naming ``path`` (see the module docstring), or ``exc`` itself."""
    if isinstance(exc, OSError):
        if exc.filename is None and exc.errno is not None:
            return OSError(exc.errno, exc.strerror or str(exc), str(path))
        return exc
    try:
        full = shutil.disk_usage(path.parent).free < FULL_BELOW
    except OSError:
        full = False
    return OSError(errno.ENOSPC, f"No space left on device ({exc})", str(path)) if full else exc


def write_text(path: Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    return write_with(path, lambda tmp: tmp.write_text(text, encoding="utf-8"))
