"""The paper's integrator: Gear's 5-value predictor-corrector for second-order equations.

Allen & Tildesley, *Computer Simulation of Liquids*, Sec. 3.2 and App. E: the scaled derivatives
r_k = dt^k/k! d^k x/dt^k are predicted with Pascal's triangle, the acceleration is evaluated once
at the predicted position, and the difference Delta = (dt^2/2)(a - a_pred) corrects every r_k by
GEAR_CORRECTOR[k] * Delta.  Here the state keeps unscaled derivatives (x, v, a, x''', x''''),
so each coefficient is divided by the scaling dt^k/k!.  One force evaluation per step.

Subnormal numbers: on a grain that has left its neighbours the corrector makes the third and
fourth derivatives decay geometrically through the subnormal range, where arithmetic is ~50x
slower; they are set to zero below ``FLUSH`` (1e-280), as a processor's flush-to-zero mode
would do.  The change to the result is far below rounding.

Start-up: the third and fourth derivatives are 0 and a = a(x) at t = 0.  The strikers just
touch the chain, so the force and its first derivative vanish at t = 0; the higher
derivatives of F ~ t^(3/2) do not exist there, so the start-up error is confined to the first
contact (on smooth problems started with exact derivatives the method is order 4, see
tests/test_engine.py).
"""

import numpy as np
from numba import njit

from pipeline.engine.kernels.forces import accelerations

FLUSH = 1e-280
GEAR_CORRECTOR = np.array([19.0 / 120.0, 3.0 / 4.0, 1.0, 1.0 / 2.0, 1.0 / 12.0])


@njit(cache=True, inline="always")
def predict(y: np.ndarray, dt: float, m: int) -> None:
    """The predictor on bodies 0..m-1 of ``y`` (rows x, v, a, x''', x''''): the Taylor series
    (Pascal's triangle on the scaled derivatives), every value read once."""
    h2 = dt * dt / 2.0
    h3 = h2 * dt / 3.0
    h4 = h3 * dt / 4.0
    for i in range(m):
        v, a, j, s = y[1, i], y[2, i], y[3, i], y[4, i]  # read once: the stores cannot force reloads
        y[0, i] += dt * v + h2 * a + h3 * j + h4 * s
        y[1, i] = v + (dt * a + h2 * j + h3 * s)
        y[2, i] = a + (dt * j + h2 * s)
        y[3, i] = j + dt * s


@njit(cache=True, inline="always")
def correct(y: np.ndarray, acc: np.ndarray, dt: float, corrector: np.ndarray, m: int) -> None:
    """The corrector on bodies 0..m-1 of ``y``, from the accelerations ``acc`` at the predicted
    positions; third and fourth derivatives below ``FLUSH`` set to zero."""
    h2 = dt * dt / 2.0
    h3 = h2 * dt / 3.0
    h4 = h3 * dt / 4.0
    c0 = corrector[0] * h2
    c1 = corrector[1] * h2 / dt
    c3 = corrector[3] * h2 / h3
    c4 = corrector[4] * h2 / h4
    for i in range(m):
        da = acc[i] - y[2, i]
        y[0, i] += c0 * da
        y[1, i] += c1 * da
        y[2, i] += corrector[2] * da
        b3 = y[3, i] + c3 * da
        b4 = y[4, i] + c4 * da
        y[3, i] = b3 if abs(b3) > FLUSH else 0.0
        y[4, i] = b4 if abs(b4) > FLUSH else 0.0


@njit(cache=True)
def gear4_step(
    y: np.ndarray,
    work: np.ndarray,
    dt: float,
    gap: np.ndarray,
    P: np.ndarray,
    inv_mass: np.ndarray,
    n: float,
    law: int,
    corrector: np.ndarray,
    unused: np.ndarray,
    m: int,
) -> None:
    """Advance bodies 0..m-1 of ``y`` (rows x, v, a, x''', x'''') by one step; ``work[0]`` is
    scratch (the stepping loop's step signature: ``unused`` is not read).  Three passes: :func:`predict`, the force, :func:`correct` (why not fewer: README,
    Speed)."""
    predict(y, dt, m)
    acc = work[0]
    accelerations(y[0], gap, P, inv_mass, n, law, acc, m)
    correct(y, acc, dt, corrector, m)
