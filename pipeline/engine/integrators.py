"""What the engine knows about each integrator: order, cost, and the coefficients it needs."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.engine.kernels.advance import METHOD_CODES
from pipeline.engine.kernels.bm4 import BM4_DRIFTS, BM4_KICKS
from pipeline.engine.kernels.gear4 import GEAR_CORRECTOR


@dataclass(frozen=True)
class Integrator:
    name: str
    order: int  # formal order on smooth problems
    force_evals: int  # per step
    symplectic: bool
    coef_a: np.ndarray
    coef_b: np.ndarray
    description: str

    @property
    def code(self) -> int:
        return METHOD_CODES[self.name]


_EMPTY = np.zeros(0)

INTEGRATORS: dict[str, Integrator] = {
    "gear4": Integrator(
        "gear4", 4, 1, False, GEAR_CORRECTOR, _EMPTY, "Gear 5-value predictor-corrector (the paper's method)"
    ),
    "verlet": Integrator("verlet", 2, 1, True, _EMPTY, _EMPTY, "velocity Verlet"),
    "rkn4": Integrator("rkn4", 4, 3, False, _EMPTY, _EMPTY, "classical Runge-Kutta-Nystrom, order 4"),
    "bm4": Integrator("bm4", 4, 6, True, BM4_DRIFTS, BM4_KICKS, "Blanes-Moan SRKN6b, symplectic, order 4"),
}
