"""What a run will cost before it starts, and the budgets it must fit.

:func:`estimate` counts a scene's steps, grain-evaluations, estimated wall time and the bytes of
every array the run allocates (state, sampled fields, energy series, profiles, peak buffers and
the index lists that select them) by arithmetic alone: nothing is allocated.  :func:`check`
refuses, with a :class:`BudgetError` naming the estimate, the limit and what to change, a run
shorter than one step or beyond its budgets: by default half the memory available on the machine and
:data:`DEFAULT_WALL_TIME_S` of estimated wall time; a scene's ``limits`` (or the caller) can
raise them.  The workflow checks every member before it starts any.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

from pipeline.engine import chain as ch
from pipeline.engine.integrators import INTEGRATORS
from pipeline.engine.outcome import SimulationError
from pipeline.engine.steps import max_steps, soliton_speed, step_refusal
from pipeline.scenes.model import FIXED_STEP, PEERS, IndexSel, Scene, Span, resolve_dt

NS_PER_GRAIN_EVALUATION = 3.0
"""Cost of one force evaluation per grain with recording, measured by ``nox -s bench`` on a
2-core machine (2.3 ns bare, ~3 ns with peaks); the time estimate uses it."""
DOP853_EVALUATIONS = 12
"""Force evaluations per accepted step of the adaptive reference (about)."""
FRONT_SPEED_FACTOR = 1.25
FRONT_LEAD = 500
"""The part of the chain a fixed-step run computes (the bodies up to the last one not exactly at
rest, ``kernels.advance``) ends at most ``FRONT_LEAD`` grains plus ``FRONT_SPEED_FACTOR`` x c t
beyond the strikers, c = (P/m)^(1/(n+1)) v^((n-1)/(n+1)) the single-soliton speed up to C0' of
the fastest striker's velocity v [grains per time unit].  Measured (bm4, dt_natural 0.02, P = 10,
the last moving grain at t against c t): Hertz 0.84-0.90 (t = 400-2000, 1 and 3 strikers,
v0 = 0.01-5), n = 1.1 to 3 0.77-0.97, a striker 100x heavier 1.05; linear springs (n = 1),
whose tails ahead of the front decay only exponentially and reach ~(c t)^(1/3) x 60 grains
further, c t + 231 at t = 20 and c t + 789 at t = 1000.  Without the lead and the factor the
estimate would be the loop's own bound, one body per force evaluation, which for a long chain
counts the whole chain from the first steps (a 200000-grain run of 254 s estimated at 109
minutes)."""
DEFAULT_WALL_TIME_S = 1800.0
"""Default budget of estimated wall time per run: half an hour."""
MEMORY_FRACTION = 0.5
"""Default memory budget per run: this fraction of the memory available when it starts."""
_FLOAT = 8
_PY_INT = 36  # a Python int in a list: the object and the pointer to it
_STATE_ROWS = 12  # state (5 rows), work (3), masses, gaps, force constants, velocities


class BudgetError(SimulationError):
    """A run refused before it starts: it would not fit in memory or not finish in time."""


@dataclass(frozen=True)
class Estimate:
    """What one run costs: ``steps`` (an upper bound for a front stop), ``expected_steps`` (the
    front's arrival at the speed of a single soliton), ``grain_evaluations`` (for a fixed-step
    integrator: of the bodies the wave has reached, :data:`FRONT_SPEED_FACTOR`) and ``seconds`` of
    the expected run, ``arrays``: the bytes of each array it allocates (name -> bytes), and
    ``dt``: the step it was counted with (``resolve_dt``, time units)."""

    steps: int
    expected_steps: int
    grain_evaluations: float
    seconds: float
    arrays: dict[str, float]
    dt: float

    @property
    def memory_bytes(self) -> float:
        return sum(self.arrays.values())


@dataclass(frozen=True)
class Budget:
    """Largest memory (bytes) and estimated wall time (s) a run may take."""

    memory_bytes: float
    wall_time_s: float


def _count(sel: IndexSel, lo_all: int, hi: int) -> int:
    """Indices in a selection, without listing them."""
    if sel == "all":
        return hi - lo_all + 1
    if sel == "chain":
        return hi + 1
    if isinstance(sel, Span):
        return sel.last - sel.first + 1
    return len(set(sel))


def _rows(window: tuple[float, float] | None, every: float, dt: float, steps: int) -> int:
    """Samples of a quantity taken every ``every`` inside ``window`` (``record.plan_record``)."""
    stride = max(1, int(round(every / dt)))
    first, last = (0, steps) if window is None else (int(round(window[0] / dt)), int(round(window[1] / dt)))
    last = min(last, steps)
    return 0 if last < first else (last - first) // stride + 1


def _expected_steps(scene: Scene, dt: float, steps: int) -> int:
    """Steps until the front reaches its contact at the speed of one soliton (launched by
    striker 1, at its velocity), plus ``after``."""
    front = scene.stop.front_contact
    if front is None:
        return steps
    speed = soliton_speed(scene, scene.strikers.v0)  # striker 1's: the first to hit launches the front
    t = (front + 10) / (0.8 * speed) + scene.stop.after + 20 * ch.scales_of(scene).time
    return min(steps, int(math.ceil(t / dt)))


def estimate(scene: Scene) -> Estimate:
    """The cost of running ``scene`` (see the module docstring)."""
    dt = resolve_dt(scene)
    steps = max_steps(scene, dt)
    k, n = scene.strikers.count, scene.chain.grains
    bodies = k + n
    rec = scene.record
    arrays: dict[str, float] = {"state": float(_STATE_ROWS * _FLOAT * bodies)}
    sampled = 0.0
    for f in rec.fields:
        lo = -(k - 1) if f.quantity == "compression" else -k
        width = _count(f.at, lo, n - 1)
        rows = _rows(f.window, f.every, dt, steps)
        arrays[f"record.fields {f.quantity}"] = float(width) * rows * _FLOAT
        arrays[f"record.fields {f.quantity} index lists"] = 2.0 * width * _PY_INT
        sampled += float(width) * rows * _FLOAT
    if rec.energy is not None:
        rows = _rows(rec.energy.window, rec.energy.every, dt, steps)
        arrays["record.energy"] = 4.0 * rows * _FLOAT
        sampled += 4.0 * rows * _FLOAT
    if rec.profiles is not None:
        arrays["record.profiles"] = float(len(rec.profiles.times)) * bodies * (_FLOAT + 2 * _PY_INT)
    if sampled:
        arrays["the dataset of the samples (copied once when it is written)"] = sampled
    if rec.peaks is not None:
        observed = _count(rec.peaks.contacts, -(k - 1), n - 1)
        # 3 buffers of max(1024, 16 per contact) peaks, doubled once, sorted copies at the end;
        # the index list that selects the contacts; the previous overlap and rate per contact
        arrays["record.peaks buffers"] = 3.0 * max(1024, 16 * observed) * _FLOAT * 3
        arrays["record.peaks contact list"] = float(observed) * (_PY_INT + 3 * _FLOAT)
    integ = INTEGRATORS.get(scene.method.integrator)
    evals = (
        integ.force_evals
        if integ is not None
        else (1 if scene.method.integrator in PEERS else DOP853_EVALUATIONS)
    )
    expected = _expected_steps(scene, dt, steps)
    if integ is None:  # the reference and another code: the whole chain at every evaluation
        work = float(expected) * evals * bodies
    else:
        work = evals * _bodies_stepped(expected, bodies, k, evals, front_speed(scene) * dt)
    return Estimate(steps, expected, work, work * NS_PER_GRAIN_EVALUATION * 1e-9, arrays, dt)


def front_speed(scene: Scene) -> float:
    """``FRONT_SPEED_FACTOR`` x the single-soliton speed of the fastest striker [grains per time unit]."""
    return FRONT_SPEED_FACTOR * soliton_speed(scene, max(scene.strikers.velocities()))


def _bodies_stepped(steps: int, bodies: int, moving: int, evals: int, front: float) -> float:
    """Bodies a fixed-step run computes over ``steps`` steps, summed: the loop steps the part of
    the chain the wave has reached (``kernels.advance``).  Its front moves at most one body per
    force evaluation and, as measured, ``front`` bodies per step (:data:`FRONT_SPEED_FACTOR`)
    after a lead of :data:`FRONT_LEAD`, so step s (from 0) computes min(bodies, first + g s)
    bodies: g the lesser of the two, first = ``moving`` (the strikers) + evals + 1, plus the
    lead where the front's speed is the lesser."""
    growth = min(float(evals), front)
    first = moving + evals + 1 + (FRONT_LEAD if growth < evals else 0)
    if growth <= 0.0:
        return float(steps * min(bodies, first))
    ramp = min(steps, max(0, math.ceil((bodies - first) / growth)))  # steps before the whole chain
    return float(ramp * first + growth * ramp * (ramp - 1) / 2 + (steps - ramp) * bodies)


def available_memory() -> float:
    """Bytes of memory available now (``MemAvailable`` of /proc/meminfo; else free pages)."""
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return float(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return float(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (OSError, ValueError):
        return math.inf


def budget_of(
    scene: Scene,
    memory_gb: float | None = None,
    wall_time_s: float | None = None,
    available: float | None = None,
) -> Budget:
    """A run's budget: the caller's limits, else the scene's ``limits``, else the defaults
    (``available``: the bytes of memory available, when the caller has read them already)."""
    mem = memory_gb if memory_gb is not None else scene.limits.memory_gb
    wall = wall_time_s if wall_time_s is not None else scene.limits.wall_time_s
    if mem is not None:
        memory = mem * 1e9
    else:
        memory = MEMORY_FRACTION * (available if available is not None else available_memory())
    return Budget(memory, wall if wall is not None else DEFAULT_WALL_TIME_S)


def refusal(scene: Scene, est: Estimate, budget: Budget) -> str | None:
    """Why a run of cost ``est`` may not start under ``budget`` (what it needs, the limit and
    what to change), or None: a run shorter than one step, or over a budget."""
    dt = est.dt
    too_large = step_refusal(scene, dt)
    if too_large is not None:
        return too_large
    if scene.stop.time is not None and scene.stop.time < dt:  # dop853's dt: its sampling grid
        step = "one step" if scene.method.integrator in FIXED_STEP + PEERS else "one sampling interval"
        return (
            f"stop.time {scene.stop.time:g} is shorter than {step} (dt = {dt:.3g}: the natural time "
            f"scale is {ch.scales_of(scene).time:.3g}); raise stop.time or lower the step"
        )
    if est.memory_bytes > budget.memory_bytes:
        largest = max(est.arrays, key=est.arrays.__getitem__)
        return (
            f"it would need ~{size(est.memory_bytes)} of memory (largest: {largest}, "
            f"~{size(est.arrays[largest])}; {est.steps:.3g} steps), over the limit of "
            f"{size(budget.memory_bytes)}; record less (a coarser `every`, a `window`, fewer contacts "
            "or grains), or raise limits.memory_gb in the scene (command line: --max-memory-gb; "
            "Python: simulate(scene, limits=Limits(memory_gb=...)))"
        )
    if est.seconds > budget.wall_time_s:
        return (
            f"it would take ~{duration(est.seconds)} ({est.expected_steps:.3g} steps of "
            f"{scene.chain.grains + scene.strikers.count} bodies), over the limit of "
            f"{duration(budget.wall_time_s)}; shorten stop.time or front_contact, take a larger step, "
            "or raise limits.wall_time_s in the scene (command line: --allow-long; Python: "
            "simulate(scene, limits=Limits(wall_time_s=math.inf)))"
        )
    return None


def check(scene: Scene, budget: Budget | None = None) -> Estimate:
    """The scene's :func:`estimate`; :class:`BudgetError` when it may not start (:func:`refusal`)
    under ``budget`` (default: :func:`budget_of` the scene)."""
    est = estimate(scene)
    why = refusal(scene, est, budget or budget_of(scene))
    if why is not None:
        raise BudgetError(f"scene {scene.name!r}: refused before it starts: {why}")
    return est


def duration(seconds: float) -> str:
    """A duration in words a reader can take in: ``0.4 ms``, ``12 s``, ``3.2 h``, ``2e+17 years``."""
    if not math.isfinite(seconds):
        return "forever"
    for unit, length in (("years", 3.156e7), ("days", 86400.0), ("h", 3600.0), ("min", 60.0)):
        if seconds >= 2 * length:
            return f"{seconds / length:.3g} {unit}"
    if seconds >= 1:
        return f"{seconds:.3g} s"
    return f"{seconds * 1e3:.2g} ms"


def size(nbytes: float) -> str:
    """A number of bytes in binary units: ``512 B``, ``13.7 GiB``."""
    value = float(nbytes)
    for unit in ("B", "KiB", "MiB", "GiB", "TiB"):
        if value < 1024 or unit == "TiB":
            return f"{value:.3g} {unit}" if unit != "B" else f"{value:.0f} B"
        value /= 1024
    return f"{value:.3g} TiB"
