"""What the engine knows about each integrator: order, cost, and the coefficients it needs."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba.core.dispatcher import Dispatcher

from pipeline.engine.kernels.advance import stepping_loop
from pipeline.engine.kernels.bm4 import BM4_DRIFTS, BM4_KICKS, bm4_step
from pipeline.engine.kernels.gear4 import GEAR_CORRECTOR, gear4_step
from pipeline.engine.kernels.rkn4 import rkn4_step
from pipeline.engine.kernels.verlet import verlet_step


@dataclass(frozen=True)
class Integrator:
    name: str
    order: int  # formal order on smooth problems
    force_evals: int  # per step
    symplectic: bool
    coef_a: np.ndarray
    coef_b: np.ndarray
    description: str
    loop: Dispatcher  # the stepping loop with this integrator's step (kernels.advance.stepping_loop)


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
        stepping_loop(gear4_step, "gear4"),
    ),
    "verlet": Integrator(
        "verlet", 2, 1, True, _EMPTY, _EMPTY, "velocity Verlet", stepping_loop(verlet_step, "verlet")
    ),
    "rkn4": Integrator(
        "rkn4",
        4,
        3,
        False,
        _EMPTY,
        _EMPTY,
        "classical Runge-Kutta-Nystrom, order 4",
        stepping_loop(rkn4_step, "rkn4"),
    ),
    "bm4": Integrator(
        "bm4",
        4,
        6,
        True,
        BM4_DRIFTS,
        BM4_KICKS,
        "Blanes-Moan SRKN6b, symplectic, order 4",
        stepping_loop(bm4_step, "bm4"),
    ),
}
