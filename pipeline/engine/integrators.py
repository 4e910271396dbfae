"""What the engine knows about each integrator: order, cost, and the coefficients it needs."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba.core.dispatcher import Dispatcher

from pipeline.engine.kernels.advance import LOOPS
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
    loops: dict[int, Dispatcher]  # law code -> the stepping loop with this step (kernels.advance.LOOPS)


_EMPTY = np.zeros(0)

INTEGRATORS: dict[str, Integrator] = {
    "gear4": Integrator(
        "gear4",
        4,
        1,
        False,
        GEAR_CORRECTOR,
        _EMPTY,
        "Gear 5-value predictor-corrector (the paper's method)",
        LOOPS["gear4"],
    ),
    "verlet": Integrator("verlet", 2, 1, True, _EMPTY, _EMPTY, "velocity Verlet", LOOPS["verlet"]),
    "rkn4": Integrator(
        "rkn4",
        4,
        3,
        False,
        _EMPTY,
        _EMPTY,
        "classical Runge-Kutta-Nystrom, order 4",
        LOOPS["rkn4"],
    ),
    "bm4": Integrator(
        "bm4",
        4,
        6,
        True,
        BM4_DRIFTS,
        BM4_KICKS,
        "Blanes-Moan SRKN6b, symplectic, order 4",
        LOOPS["bm4"],
    ),
}
