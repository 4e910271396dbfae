"""Where a run's inputs and outputs live: the repository's ``figures/``, ``data/`` and
``figures/out/`` by default.  Standard library only, so the command line can state its defaults
without importing the engine."""

from __future__ import annotations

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
