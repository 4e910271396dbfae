"""Scene -> raw xarray Dataset: the run, its stop condition and its stability guards.

The fixed-step integrators run in chunks of the numba loop (``kernels.advance``); between
chunks Python checks the state is finite, measures the energy drift, watches for the front
and moves the progress bar.  The adaptive reference (dop853) lives in ``pipeline.engine.reference``
and fills the same recording.
"""

from __future__ import annotations

import math
import time as _time
from typing import TYPE_CHECKING

import numpy as np
from tqdm import tqdm

from pipeline.engine import budget
from pipeline.engine import chain as ch
from pipeline.engine.integrators import INTEGRATORS
from pipeline.engine.kernels.advance import active_range
from pipeline.engine.observation import Observation
from pipeline.engine.outcome import Recording, Runner, SimulationError
from pipeline.engine.record import Recorded, RecordPlan, plan_record, recorded_variables, variable
from pipeline.engine.reference import run_dop853
from pipeline.engine.steps import STABLE_OMEGA_DT as STABLE_OMEGA_DT
from pipeline.engine.steps import max_steps as max_steps
from pipeline.engine.steps import safe_dt as safe_dt
from pipeline.engine.steps import step_refusal
from pipeline.scenes.model import PEERS, Limits, Scene
from pipeline.scenes.model import resolve_dt as resolve_dt

if TYPE_CHECKING:  # annotations only: a run that is only stored needs no xarray
    import xarray as xr

ENERGY_WATCH_EVERY = 32
"""The loop measures the total energy every this many steps (one pass over the bodies, about a
fifth of a force evaluation spread over 32 steps: ~1 % of a one-evaluation step), so the drift
stored with every run does not depend on what the scene records."""


CHUNK_MIN_STEPS = 256
"""Fewest steps of a chunk: each chunk costs a call of the stepping loop and the checks between
chunks (over the bodies the wave has reached, like the steps), so a chunk is never short."""


def chunk_steps(bodies: int, force_evals: int) -> int:
    """Steps of one call of the stepping loop: ~4e6 grain-evaluations, at least ``CHUNK_MIN_STEPS``."""
    return max(CHUNK_MIN_STEPS, int(4e6 // (bodies * force_evals)))


def check_step(scene: Scene, dt: float) -> None:
    """Refuse, before the run, a step too large for the fastest contact vibration
    (:func:`~pipeline.engine.steps.step_refusal`)."""
    why = step_refusal(scene, dt)
    if why is not None:
        raise SimulationError(f"scene {scene.name!r}: {why}")


def simulate(
    scene: Scene,
    progress: bool = False,
    runner: Runner | None = None,
    follow_front: bool = True,
    limits: Limits | None = None,
) -> xr.Dataset:
    """Run ``scene`` and return its raw dataset (recorded variables and run attributes); a
    scene whose integrator is another code's (``PEERS``) runs through that code's ``runner``.

    Before it starts, the run must fit its budgets (``pipeline.engine.budget``, as on the command
    line): else a ``BudgetError`` says what it would take.  ``limits`` raise or lower them for
    this call (``Limits(wall_time_s=math.inf)``: no time limit; fields left None: the scene's
    ``limits``, else the defaults).  ``progress`` shows a bar over the steps; an interrupted run
    (KeyboardInterrupt) raises it with nothing kept.  ``follow_front=False`` computes the whole
    chain at every step instead of the part the wave has reached (``kernels.advance``); the
    results are the same, bit for bit."""
    over = limits or Limits()  # the budget's first refusal: a step too large
    budget.check(scene, budget.budget_of(scene, over.memory_gb, over.wall_time_s))
    import xarray as xr

    variables, attrs = simulate_variables(scene, progress, runner, follow_front)
    return xr.Dataset({name: v.to_xarray() for name, v in variables.items()}, attrs=attrs)


def simulate_variables(
    scene: Scene, progress: bool = False, runner: Runner | None = None, follow_front: bool = True
) -> tuple[dict[str, Recorded], dict[str, object]]:
    """:func:`simulate`'s dataset as its parts, (variables, attributes): a variable named after
    its one dim is an index coordinate once in a Dataset.  What a run's file is written from and
    a sweep's batch stacks, without building a Dataset per member."""
    if (scene.method.integrator in PEERS) != (runner is not None):
        raise SimulationError(
            f"scene {scene.name!r}: integrator {scene.method.integrator!r} "
            + ("is another code's: run it through pipeline.peers" if runner is None else "is the engine's")
        )
    dt = resolve_dt(scene)
    check_step(scene, dt)
    bodies = ch.build_bodies(scene)
    scales = ch.scales_of(scene)
    nmax = max_steps(scene, dt)
    plan = plan_record(scene.record, bodies, dt, nmax, scales.overlap)
    t0 = _time.perf_counter()
    if runner is not None:
        rec = runner(scene, bodies, plan, dt, nmax)
    elif scene.method.integrator == "dop853":
        rec = run_dop853(scene, bodies, plan, dt, nmax)
    else:
        rec = _run_fixed_step(scene, bodies, plan, dt, nmax, progress, follow_front)
    wall = _time.perf_counter() - t0
    _check_sampled(scene, plan, rec, dt)
    data = recorded_variables(plan, rec.out, rec.base, rec.steps, dt, rec.peaks)
    drift = _energy_drift(rec, data)
    _check_drift(scene, drift, dt, runner.order if runner is not None else None)
    if scene.record.final_state:
        labels = np.arange(-bodies.strikers, bodies.grains, dtype=np.int32)
        data["final_displacement"] = variable(
            ("grain_all",),
            rec.final[0],
            {"units": "grain diameters", "long_name": "displacement at the end of the run"},
        )
        data["final_velocity"] = variable(
            ("grain_all",),
            rec.final[1],
            {"units": "grain diameters per time unit", "long_name": "velocity at the end of the run"},
        )
        data.pop("grain_all", None)  # the profiles' labels give way to these, placed last
        data["grain_all"] = variable(("grain_all",), labels, {"units": "1", "long_name": "grain index"})
    attrs = {
        "integrator": scene.method.integrator,
        "dt": dt,
        "dt_natural": dt / scales.time,
        "overlap_scale": scales.overlap,
        "time_scale": scales.time,
        "steps": rec.steps,
        "force_evaluations": rec.force_evals,
        "end_time": rec.steps * dt,
        "stop_reason": rec.stop_reason,
        "energy_rel_drift": drift,
        "momentum_rel_drift": rec.momentum_drift,
        "wall_time_s": wall,
    }
    return data, attrs


def _check_sampled(scene: Scene, plan: RecordPlan, rec: Recording, dt: float) -> None:
    """Fail a run that ended (a front stop) before a window or profile time its record asks for:
    nothing was recorded there.  (After a time stop, the scene's validation refuses them.)"""
    missed = [g for g in plan.groups if g.rows(rec.steps) == 0]
    if not missed:
        return
    times = ", ".join(f"{g.first * dt:.4g}" for g in missed if g.name == "profile")  # as asked, to the step
    asked = [
        f"record.{'energy' if g.energy else f'fields ({g.name})'}.window starts at t = {g.first * dt:.4g}"
        for g in missed
        if g.name != "profile"
    ] + ([f"record.profiles.times [{times}] lie"] if times else [])
    raise SimulationError(
        f"scene {scene.name!r}: {'; '.join(asked)} after the end of the run (t = {rec.steps * dt:.6g}, "
        f"{rec.stop_reason}): nothing was recorded there"
    )


def _energy_drift(rec: Recording, data: dict[str, Recorded]) -> float:
    """Largest relative deviation of the total energy: every ``ENERGY_WATCH_EVERY`` steps and at
    every chunk end (fixed-step runs; the reference: at its samples and segment ends) and, when
    the scene records the energy series, at every sample of it."""
    drift = rec.energy_drift
    if "total_energy" in data and data["total_energy"].size:
        drift = max(drift, ch.relative_drift(data["total_energy"].values))
    return drift


def _check_drift(scene: Scene, drift: float, dt: float, order: int | None = None) -> None:
    scales = ch.scales_of(scene)
    if not math.isfinite(drift):
        raise SimulationError(
            f"scene {scene.name!r}: the total energy overflowed (state finite but huge) with "
            f"{scene.method.integrator} at dt = {dt:.4g}; reduce the step below dt = {safe_dt(scene):.4g}"
        )
    if drift > scene.tolerance.energy:
        if order is None:
            order = (
                INTEGRATORS[scene.method.integrator].order if scene.method.integrator in INTEGRATORS else 8
            )
        suggest = 0.5 * dt * (scene.tolerance.energy / drift) ** (1.0 / order)
        raise SimulationError(
            f"scene {scene.name!r}: relative energy drift {drift:.3g} exceeds the tolerance "
            f"{scene.tolerance.energy:.3g} with {scene.method.integrator} at dt = {dt:.4g}; "
            f"try dt <= {suggest:.3g} (dt_natural <= {suggest / scales.time:.3g})"
        )


def _run_fixed_step(
    scene: Scene,
    bodies: ch.Bodies,
    plan: RecordPlan,
    dt: float,
    nmax: int,
    progress: bool,
    follow_front: bool = True,
) -> Recording:
    integ = INTEGRATORS[scene.method.integrator]
    obs = Observation.start(scene, bodies, plan)
    y = obs.y
    work = np.zeros((3, bodies.size))
    inv_mass = 1.0 / bodies.mass
    active = active_range(y, bodies.gap, follow_front)
    chunk = chunk_steps(bodies.size, integ.force_evals)
    target = nmax
    step = 0
    # a bar only when asked for: a disabled tqdm still costs ~30 us (measured), against ~100 us
    # of Python around a small sweep member's run (disable=None: shown on a terminal only)
    bar = (
        tqdm(
            total=target,
            desc=scene.name,
            unit="step",
            unit_scale=True,
            disable=None,
            mininterval=0.5,
            leave=False,
        )
        if progress
        else None
    )
    try:
        while step < target:
            # the loop returns right after the step that completes the first peak at the front contact
            done = integ.loops[obs.law](
                integ.force_evals, y, work, step, min(chunk, target - step), dt, bodies.gap, bodies.P, inv_mass,
                bodies.mass, bodies.n, obs.law, integ.coef_a, integ.coef_b, obs.peak_arguments(), tuple(obs.groups),
                -1 if obs.arrived else obs.front_q, ENERGY_WATCH_EVERY, obs.e_watch, active,
            )  # fmt: skip
            step += done
            if bar is not None:
                bar.update(done)
            obs.make_room()
            # bodies beyond the front (and the one just past it) are at rest: exact zeros
            moved = min(bodies.size, int(active[0]) + 1)
            _check_finite(scene, y[:, :moved], step, dt, bodies)
            obs.check_energy(moved)
            target = obs.front_stop(target, dt)
            if bar is not None:
                bar.total = target
    finally:
        if bar is not None:
            bar.close()
    return obs.recording(step, dt, step * integ.force_evals)


def _check_finite(scene: Scene, y: np.ndarray, step: int, dt: float, bodies: ch.Bodies) -> None:
    if np.isfinite(y[:2]).all():
        return
    bad = np.nonzero(~np.isfinite(y[:2]).all(axis=0))[0]
    grain = int(bodies.grain_of_body(int(bad[0])))
    raise SimulationError(
        f"scene {scene.name!r}: non-finite state at step {step} (t = {step * dt:.6g}), first at grain "
        f"{grain} ({bad.size} grains affected); reduce the step below dt = {safe_dt(scene):.4g}"
    )
