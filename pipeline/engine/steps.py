"""How many steps a run takes and how large a step may be: the stability bound on the step and
the step count of a scene's stop (exact for a time stop, an upper bound for a front stop).  Read
by the run (``pipeline.engine.simulate``) and by its cost estimate (``pipeline.engine.budget``)
before it starts."""

from __future__ import annotations

import math

from pipeline.engine import chain as ch
from pipeline.scenes.model import Scene

STABLE_OMEGA_DT = 0.5
"""Largest allowed omega_max * dt, omega_max the bound of ``chain.fastest_angular_frequency``
(2 sqrt(n P a^(n-1) / m_min), a the overlap of one contact holding all the strikers' energy: by
Gershgorin's theorem no linearised vibration of the run is faster).  A stability guard, measured
(``pipeline.analysis.stiff_cases``, tests/test_stiff.py; 60 grains, 1 and 2 strikers, n = 1 and 3, striker
masses 0.01 and 100): the smallest omega_max * dt at which a run blew up (non-finite, or energy
drift > 0.5) was 1.5 for gear4 (on the linear chain n = 1, where the bound is tight; 1.75 for
Hertz), 2.5 for verlet and rkn4, 6 for bm4.  0.5 is 3x below the least stable method, so a step
the guard accepts does not end in NaN.  At the limit the energy drift is bounded but large (gear4
~1e-2, verlet and rkn4 ~1e-3, bm4 ~1e-5): accuracy is the business of the energy tolerance."""


def safe_dt(scene: Scene) -> float:
    """The largest step the guard accepts for this scene."""
    return STABLE_OMEGA_DT / ch.fastest_angular_frequency(scene)


def step_refusal(scene: Scene, dt: float) -> str | None:
    """Why the step ``dt`` is too large for the fastest contact vibration (the bound and a safe
    step, rounded down so that the value shown is accepted), or None; the adaptive integrator
    (dop853) picks its own steps."""
    if scene.method.integrator == "dop853":
        return None
    omega = ch.fastest_angular_frequency(scene)
    if omega * dt <= STABLE_OMEGA_DT:
        return None
    safe = safe_dt(scene)
    return (
        f"step dt = {dt:.4g} is too large for the contact vibration: omega_max*dt = {omega * dt:.4g} "
        f"> {STABLE_OMEGA_DT} (omega_max = {omega:.4g}, the fastest vibration if one contact held all "
        f"the strikers' energy); use dt <= {_round_down(safe):.4g} (dt_natural <= "
        f"{_round_down(safe / ch.scales_of(scene).time):.4g})"
    )


def _round_down(x: float, digits: int = 4) -> float:
    """``x`` rounded down to ``digits`` significant digits (a suggested step that is safe as shown)."""
    if not (math.isfinite(x) and x > 0.0):
        return x
    q = 10.0 ** (math.floor(math.log10(x)) - digits + 1)
    return math.floor(x * (1.0 - 1e-9) / q) * q


def max_steps(scene: Scene, dt: float) -> int:
    """Steps of the run (time stop) or an upper bound on them (front stop)."""
    if scene.stop.time is not None:
        return int(math.ceil(scene.stop.time / dt - 1e-9))
    bound = (
        4.0 * (scene.stop.front_contact + 10) / _speed_estimate(scene)
        + scene.stop.after
        + 20 * ch.scales_of(scene).time
    )
    return int(math.ceil(bound / dt))


def soliton_speed(scene: Scene, velocity: float) -> float:
    """(P/m)^(1/(n+1)) v^((n-1)/(n+1)) for a striker's velocity v: the single-soliton speed up
    to C0' (0.84 for Hertz) [grains per time unit]; the estimates of a run's length and cost."""
    law = scene.law
    return (law.P / scene.chain.mass) ** (1 / (law.n + 1)) * velocity ** ((law.n - 1) / (law.n + 1))


def _speed_estimate(scene: Scene) -> float:
    """:func:`soliton_speed` of the slowest striker's velocity."""
    return soliton_speed(scene, min(scene.strikers.velocities()))
