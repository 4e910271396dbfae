"""Contact forces F = P [overlap]_+^n and the accelerations they give.

The exponent is specialised at compile time through a *law code* (:func:`law_code`): n = 3/2 is
computed as o * sqrt(o), integer n (1, 2, 3) by multiplication, any other n by ``o**n``.  The
force pass is written once (:func:`_force_pass`); :func:`accelerations` calls it with the code
as a constant for each specialised law, so the compiler folds the exponent's branches out of
the loop (one branch per evaluation, none per contact) -- or, where the caller's law code is
itself a compile-time constant (the stepping loops'), with that one law only.  :func:`accelerations_kick` is the same
pass with the kick that follows a force evaluation (velocity Verlet, bm4) folded in.  Both are
inlined into their callers: a call to the separately compiled pass cost a verlet step about 0.4
force evaluations (201 bodies, measured side by side).
"""

import math

import numpy as np
from numba import njit, types
from numba.extending import overload

POW = -1
"""Law code of an exponent computed by ``o**n``."""
SPECIALISED = (1.0, 1.5, 2.0, 3.0)
"""Exponents with their own compiled force pass; their law code is 2n."""
LAW_CODES = (*(int(2 * n) for n in SPECIALISED), POW)
"""Every law code: those of ``SPECIALISED``, then ``POW``."""


def law_code(n: float) -> int:
    """The law code of exponent ``n``: 2n for the exponents of ``SPECIALISED``, else ``POW``."""
    return int(round(2.0 * n)) if float(n) in SPECIALISED else POW


@njit(cache=True, inline="always")
def contact_force(overlap: float, P: float, n: float, law: int) -> float:
    """P * overlap**n for overlap > 0, else 0 (grains apart feel nothing); ``law`` = 2n for the
    specialised exponents (law // 2 multiplications, times sqrt for a half-integer n), ``POW``
    for ``o**n``.  Written without a branch on the overlap (max, then the power of 0 is 0),
    which the compiler turns into a select.  n = 3/2 is (P o) sqrt(o), n = 2 is (P o) o.  One
    branch per code, no loop: an inlined loop here made numba warn (NumbaIRAssumptionWarning)
    where a step inlines several force passes."""
    o = max(overlap, 0.0)
    if law == 3:
        return (P * o) * math.sqrt(o)  # math, not np: the same sqrt, less to compile
    if law == 2:
        return P * o
    if law == 4:
        return (P * o) * o
    if law == 6:
        return ((P * o) * o) * o
    return P * o**n


@njit(cache=True, inline="always")
def _force_pass(
    u: np.ndarray,
    gap: np.ndarray,
    P: np.ndarray,
    inv_mass: np.ndarray,
    n: float,
    law: int,
    acc: np.ndarray,
    m: int,
    v: np.ndarray,
    h: float,
    kick: bool,
) -> None:
    """The force loop over bodies 0..m-1 (inlined with ``law`` and ``kick`` constants).  With
    ``kick``, body b's velocity takes its kick ``v[b] += h * acc[b]`` at iteration b, where its
    acceleration is final: the same operations as a kick pass of their own, in one pass."""
    f_behind = 0.0
    for b in range(m - 1):
        f = contact_force(u[b] - u[b + 1] - gap[b], P[b], n, law)
        a = (f_behind - f) * inv_mass[b]
        acc[b] = a
        if kick:
            v[b] += h * a
        f_behind = f
    a = f_behind * inv_mass[m - 1]
    acc[m - 1] = a
    if kick:
        v[m - 1] += h * a


@njit(cache=True, inline="always")
def _every_law(
    u: np.ndarray,
    gap: np.ndarray,
    P: np.ndarray,
    inv_mass: np.ndarray,
    n: float,
    law: int,
    acc: np.ndarray,
    m: int,
    v: np.ndarray,
    h: float,
    kick: bool,
) -> None:
    """:func:`_force_pass` with the law code as a constant for each specialised law."""
    if law == 3:
        _force_pass(u, gap, P, inv_mass, n, 3, acc, m, v, h, kick)
    elif law == 2:
        _force_pass(u, gap, P, inv_mass, n, 2, acc, m, v, h, kick)
    elif law == 4:
        _force_pass(u, gap, P, inv_mass, n, 4, acc, m, v, h, kick)
    elif law == 6:
        _force_pass(u, gap, P, inv_mass, n, 6, acc, m, v, h, kick)
    else:
        _force_pass(u, gap, P, inv_mass, n, POW, acc, m, v, h, kick)


def _by_law(
    u: np.ndarray,
    gap: np.ndarray,
    P: np.ndarray,
    inv_mass: np.ndarray,
    n: float,
    law: int,
    acc: np.ndarray,
    m: int,
    v: np.ndarray,
    h: float,
    kick: bool,
) -> None:
    """The force pass for law code ``law``: compiled by :func:`_by_law_typed`."""
    raise NotImplementedError("a numba kernel: called from compiled code only")


@overload(_by_law, inline="always", prefer_literal=True)
def _by_law_typed(u, gap, P, inv_mass, n, law, acc, m, v, h, kick):  # noqa: ANN001, ANN202 -- numba types
    """:func:`_by_law` chosen when it is typed: with ``law`` a compile-time constant (a caller's
    literal, as the stepping loops pass their step), the one :func:`_force_pass` of that law;
    else :func:`_every_law`, a branch to each specialised pass.  The constant compiles one pass
    instead of five (a bm4 step: ~2x less compile time)."""
    if isinstance(law, types.IntegerLiteral):
        code = law.literal_value if law.literal_value in LAW_CODES else POW

        def one_law(u, gap, P, inv_mass, n, law, acc, m, v, h, kick):  # noqa: ANN001, ANN202
            _force_pass(u, gap, P, inv_mass, n, code, acc, m, v, h, kick)

        return one_law

    def every_law(u, gap, P, inv_mass, n, law, acc, m, v, h, kick):  # noqa: ANN001, ANN202
        _every_law(u, gap, P, inv_mass, n, law, acc, m, v, h, kick)

    return every_law


@njit(cache=True, inline="always")
def accelerations(
    u: np.ndarray,
    gap: np.ndarray,
    P: np.ndarray,
    inv_mass: np.ndarray,
    n: float,
    law: int,
    acc: np.ndarray,
    m: int,
) -> None:
    """Write into ``acc[:m]`` the accelerations of bodies 0..m-1 with displacements ``u``, as if
    the chain ended at body m-1 (exact when contact m-1 is open: the caller's active range).

    Contact b joins body b and b+1 with overlap ``u[b] - u[b+1] - gap[b]``; a positive
    overlap pushes body b back and body b+1 forward.  One pass, no allocation.
    """
    _by_law(u, gap, P, inv_mass, n, law, acc, m, acc, 0.0, False)


@njit(cache=True, inline="always")
def accelerations_kick(
    u: np.ndarray,
    gap: np.ndarray,
    P: np.ndarray,
    inv_mass: np.ndarray,
    n: float,
    law: int,
    acc: np.ndarray,
    m: int,
    v: np.ndarray,
    h: float,
) -> None:
    """:func:`accelerations`, then the kick ``v[:m] += h * acc[:m]`` (velocities ``v``, step
    ``h`` in the time unit), in the same pass: bit for bit the two passes, at about the cost of
    the first (the force loop is bound by the square root, the kick's loads and stores ride
    along)."""
    _by_law(u, gap, P, inv_mass, n, law, acc, m, v, h, True)
