"""Where a run's inputs and outputs live: the repository's ``figures/``, ``data/`` and
``figures/out/`` by default.  Standard library only, so the command line can state its defaults
without importing the engine."""

from __future__ import annotations

import errno
import os
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
FIGURES = REPO / "figures"
DATA = REPO / "data"
OUT = FIGURES / "out"


@dataclass(frozen=True)
class Paths:
    """Where a run's data and figures go (``data/`` and ``figures/out/`` by default), and the
    folder the figures are found in (``figures/``)."""

    data: Path = DATA
    out: Path = OUT
    figures: Path = FIGURES


def options(paths: Paths) -> str:
    """The command-line options that name ``paths``' folders where they are not the defaults
    (`` --data D``, ...; empty for the defaults): what a command to run on them needs."""
    given = (("--data", paths.data, DATA), ("--out", paths.out, OUT), ("--figures", paths.figures, FIGURES))
    return "".join(
        f" {flag} {folder}" for flag, folder, default in given if Path(folder).resolve() != default
    )


def check_writable(folder: Path) -> None:
    """Raise the error a write into ``folder`` (made when missing) would meet, before any work
    starts: the nearest folder of it, or above it, that exists must take new files.  Creates
    nothing."""
    there = Path(folder).absolute()
    while not there.exists() and there != there.parent:
        there = there.parent
    if os.access(there, os.W_OK | os.X_OK):
        return
    read_only = bool(os.statvfs(there).f_flag & os.ST_RDONLY)
    code = errno.EROFS if read_only else errno.EACCES
    raise OSError(code, os.strerror(code), str(folder))
