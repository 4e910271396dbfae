"""What a run ends with: a :class:`Recording` (arrays before they become a Dataset) or a
:class:`SimulationError` (why it cannot go on, and what to do).  Shared by the fixed-step loop
(``pipeline.engine.simulate``) and the adaptive reference (``pipeline.engine.reference``)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

import numpy as np

if TYPE_CHECKING:
    from pipeline.engine.chain import Bodies
    from pipeline.engine.record import RecordPlan
    from pipeline.scenes.model import Scene


class SimulationError(RuntimeError):
    """A run that cannot go on, with what went wrong and what to do."""


@dataclass
class Recording:
    """What a run produced before it becomes a Dataset."""

    out: np.ndarray
    base: np.ndarray
    peaks: tuple[np.ndarray, np.ndarray, np.ndarray] | None
    steps: int
    dt: float
    energy_drift: float
    momentum_drift: float
    stop_reason: str
    final: np.ndarray
    force_evals: int


class Runner(Protocol):
    """Another code that integrates a scene and fills the same :class:`Recording`
    (``pipeline.peers``); ``order`` is its method's order (for the suggested step)."""

    order: int

    def __call__(self, scene: Scene, bodies: Bodies, plan: RecordPlan, dt: float, nmax: int) -> Recording:
        """Integrate ``scene`` (``nmax`` steps at most of ``dt``) observing ``plan``."""
        ...


def front_not_reached(scene_name: str, front: int, t_end: float) -> SimulationError:
    """The error of a run whose front never reached its stop contact (the one wording for the
    fixed-step loop and the reference)."""
    return SimulationError(
        f"scene {scene_name!r}: the front did not reach contact {front} by t = {t_end:.4g}; "
        "raise stop.time or check the peak threshold"
    )
