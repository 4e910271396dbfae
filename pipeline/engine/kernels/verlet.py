"""Velocity Verlet: kick-drift-kick, second order, symplectic, one force evaluation per step."""

import numpy as np
from numba import njit

from pipeline.engine.kernels.forces import accelerations_kick


@njit(cache=True)
def verlet_step(
    y: np.ndarray,
    work: np.ndarray,
    dt: float,
    gap: np.ndarray,
    P: np.ndarray,
    inv_mass: np.ndarray,
    n: float,
    law: int,
    coef_a: np.ndarray,
    coef_b: np.ndarray,
    m: int,
) -> None:
    """Advance bodies 0..m-1 of ``y`` (rows x, v, a with a = a(x) on entry and exit) by one step
    (the stepping loop's step signature: ``work`` and the coefficients are not used)."""
    half = 0.5 * dt
    for i in range(m):
        v = y[1, i] + half * y[2, i]  # kept, not reloaded after its store
        y[1, i] = v
        y[0, i] += dt * v
    accelerations_kick(y[0], gap, P, inv_mass, n, law, y[2], m, y[1], half)  # and the closing half-kick
