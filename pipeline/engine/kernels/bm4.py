"""Blanes & Moan's optimised 4th-order symplectic Runge-Kutta-Nystrom method SRKN_6^b.

S. Blanes and P. C. Moan, J. Comput. Appl. Math. 142, 313 (2002), Table 3: the symmetric
kick-drift sequence  B(b1) A(a1) B(b2) A(a2) B(b3) A(a3) B(b4) A(a3) B(b3) A(a2) B(b2) A(a1) B(b1),
with kicks B(b): v += b h a(x) and drifts A(a): x += a h v.  Seven kicks, the last of one step
and the first of the next share one force (6 evaluations a step).  Its error constant is about
two orders of magnitude below the Forest-Ruth/Yoshida triple jump at equal work.
"""

import numpy as np
from numba import njit

from pipeline.engine.kernels.forces import accelerations_kick

_A1, _A2 = 0.245298957184271, 0.604872665711080
_A3 = 0.5 - _A1 - _A2
_B1, _B2, _B3 = 0.0829844064174052, 0.396309801498368, -0.0390563049223486
_B4 = 1.0 - 2.0 * (_B1 + _B2 + _B3)
BM4_DRIFTS = np.array([_A1, _A2, _A3, _A3, _A2, _A1])
BM4_KICKS = np.array([_B1, _B2, _B3, _B4, _B3, _B2, _B1])


@njit(cache=True)
def bm4_step(
    y: np.ndarray,
    work: np.ndarray,
    dt: float,
    gap: np.ndarray,
    P: np.ndarray,
    inv_mass: np.ndarray,
    n: float,
    law: int,
    drifts: np.ndarray,
    kicks: np.ndarray,
    m: int,
) -> None:
    """Advance bodies 0..m-1 of ``y`` (rows x, v, a with a = a(x) on entry and exit) by one step
    (the stepping loop's step signature: ``work`` is not used)."""
    kb = kicks[0] * dt
    da = drifts[0] * dt
    for i in range(m):
        v = y[1, i] + kb * y[2, i]  # kept, not reloaded after its store
        y[1, i] = v
        y[0, i] += da * v
    for s in range(6):  # each force evaluation takes the kick that follows it in the same pass
        accelerations_kick(y[0], gap, P, inv_mass, n, law, y[2], m, y[1], kicks[s + 1] * dt)
        if s < 5:
            da = drifts[s + 1] * dt
            for i in range(m):
                y[0, i] += da * y[1, i]
