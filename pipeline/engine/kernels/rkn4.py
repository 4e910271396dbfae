"""Classical 4th-order Runge-Kutta-Nystrom method for x'' = a(x) (3 force evaluations a step).

    k1 = a(x),  k2 = a(x + h/2 v + h^2/8 k1),  k3 = a(x + h v + h^2/2 k2)
    x <- x + h v + h^2/6 (k1 + 2 k2),   v <- v + h/6 (k1 + 4 k2 + k3)

Not symplectic: energy drifts secularly, unlike ``bm4``; kept for the work-precision study.
"""

import numpy as np
from numba import njit

from pipeline.engine.kernels.forces import accelerations


@njit(cache=True)
def rkn4_step(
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
    """Advance bodies 0..m-1 of ``y`` (rows x, v, a with a = a(x) on entry and exit);
    ``work[0:3]`` is scratch (the stepping loop's step signature: no coefficients read)."""
    xs, k2 = work[0], work[1]
    h2 = dt * dt
    for i in range(m):
        xs[i] = y[0, i] + 0.5 * dt * y[1, i] + h2 / 8.0 * y[2, i]
    # the three evaluations k2 = a(xs), k3 = a(xs), a = a(x) at one call site: one force pass
    # compiled, not three (and numba's inliner warns about a pass inlined three times)
    for stage in range(3):
        src = y[0] if stage == 2 else xs
        acc = k2 if stage == 0 else work[2] if stage == 1 else y[2]
        accelerations(src, gap, P, inv_mass, n, law, acc, m)
        if stage == 0:
            for i in range(m):
                xs[i] = y[0, i] + dt * y[1, i] + 0.5 * h2 * k2[i]
        elif stage == 1:
            for i in range(m):
                y[0, i] += dt * y[1, i] + h2 / 6.0 * (y[2, i] + 2.0 * k2[i])
                y[1, i] += dt / 6.0 * (y[2, i] + 4.0 * k2[i] + work[2, i])
