"""Work that follows the wave (``pipeline.engine.kernels.advance``): a run that computes only
the bodies the front has reached gives the same dataset, bit for bit, as the run over the whole
chain -- every integrator, several strikers with gaps, peaks at every contact, probes ahead of
the front, the energy series, the final state and the run's attributes (all but its wall time);
and the active range falls back to the whole chain where the chain is not at rest ahead."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from pipeline.analysis.stiff_scene import scene as stiff_scene
from pipeline.engine import budget
from pipeline.engine import chain as ch
from pipeline.engine.integrators import INTEGRATORS
from pipeline.engine.kernels.advance import active_range
from pipeline.engine.kernels.forces import law_code
from pipeline.engine.kernels.observe import peak_memory
from pipeline.engine.record import plan_record
from pipeline.engine.simulate import resolve_dt, simulate
from pipeline.scenes.model import FIXED_STEP, Energy, Record, Scene, Stop

GRAINS = 40


def scene(integrator: str, stop_time: float, n: float = 1.5) -> Scene:
    """Three strikers with gaps on a chain of ``GRAINS``; every kind of recording, probes at
    grains and contacts the front reaches late or never."""
    far = [GRAINS - 3, GRAINS - 2, GRAINS - 1]
    return Scene.model_validate(
        {
            "name": f"front-{integrator}",
            "chain": {"grains": GRAINS},
            "strikers": {"count": 3, "gaps": [0.05, 0.2], "velocity": [1.0, 0.7, 1.3]},
            "law": {"n": n},
            "method": {"integrator": integrator, "dt_natural": 0.02},
            "stop": {"time": stop_time},
            "record": {
                "peaks": {"contacts": "all", "threshold": 1e-3},
                "fields": [
                    {"quantity": "compression", "at": [-2, 0, 5, *far], "every": 0.1},
                    {"quantity": "velocity", "at": far, "every": 0.5},
                    {"quantity": "displacement", "at": far, "every": 0.05, "window": [1.0, 6.0]},
                ],
                "energy": {"every": 0.05},
                "profiles": {"times": [0.5, 3.0]},
                "final_state": True,
            },
            "tolerance": {"energy": 1.0},
        }
    )


def _without_wall_time(ds: xr.Dataset) -> xr.Dataset:
    ds = ds.copy()
    del ds.attrs["wall_time_s"]
    return ds


@pytest.mark.parametrize("integrator", FIXED_STEP)
@pytest.mark.parametrize("stop_time", [8.0, 80.0], ids=["front-inside", "front-reaches-the-end"])
@pytest.mark.parametrize("n", [1.5, 1.0], ids=["hertz", "linear"])
def test_following_the_front_changes_no_bit(integrator: str, stop_time: float, n: float) -> None:
    """t = 8: the front is inside the chain; t = 80: it has reached the far end and the last
    grains fly off.  Every variable, coordinate and attribute equal (NaNs equal).  The linear
    law n = 1 is the sharp test of the range: ahead of a Hertz front the displacements underflow
    to 0 within a few grains, ahead of a linear one the state is non-zero (tiny) up to the bodies
    the evaluations can reach, so a range one body short changes the result."""
    sc = scene(integrator, stop_time, n)
    on, off = simulate(sc, follow_front=True), simulate(sc, follow_front=False)
    assert on["peak_time"].size > 0
    xr.testing.assert_identical(_without_wall_time(on), _without_wall_time(off))
    for name in on.variables:  # bit for bit, not only equal values (-0.0 is not 0.0)
        a, b = np.asarray(on[name].values), np.asarray(off[name].values)
        if a.dtype.kind == "f":
            assert np.array_equal(a.view(np.int64), b.view(np.int64)), name


@pytest.mark.parametrize("integrator", FIXED_STEP)
def test_the_first_steps_where_the_front_outruns_the_wave_are_bit_identical(integrator: str) -> None:
    """The first steps of a linear chain: the non-zero region grows by one body per force
    evaluation (the fastest the range must follow) with values far above underflow, so the
    final state after 1..4 steps checks the range bound itself (a range one body short fails)."""
    base = scene(integrator, 4.0, n=1.0)
    dt = resolve_dt(base)
    for steps in range(1, 5):
        sc = base.model_copy(
            update={
                "stop": Stop(time=steps * dt),
                "record": Record(final_state=True, energy=Energy(every=dt)),
            }
        )
        on, off = simulate(sc, follow_front=True), simulate(sc, follow_front=False)
        assert on.attrs["steps"] == steps
        xr.testing.assert_identical(_without_wall_time(on), _without_wall_time(off))
        assert np.count_nonzero(on["final_velocity"].values) > 3  # the front has left the strikers


def test_following_the_front_changes_no_bit_for_other_exponents() -> None:
    """n = 2 and 3 (multiplication) and n = 2.5 (``o**n``): the same identity."""
    for n in (2.0, 2.5, 3.0):
        sc = scene("gear4", 8.0, n=n)
        on, off = simulate(sc, follow_front=True), simulate(sc, follow_front=False)
        xr.testing.assert_identical(_without_wall_time(on), _without_wall_time(off))


def _kernel_front(name: str, steps: int, y: np.ndarray, bodies: ch.Bodies, dt: float) -> int:
    """The active range ``hi`` after ``steps`` steps of the stepping loop from the state ``y``."""
    integ = INTEGRATORS[name]
    plan = plan_record(
        scene(name, 4.0).record.model_copy(update={"fields": (), "energy": None}), bodies, dt, steps, 1.0
    )
    groups = plan.kernel_groups()
    pk = plan.peak_internal
    active = active_range(y, bodies.gap)
    cap = 1 << 16
    integ.loops[law_code(bodies.n)](
        integ.force_evals, y, np.zeros((3, bodies.size)), 0, steps, dt, bodies.gap, bodies.P, 1.0 / bodies.mass,
        bodies.mass, bodies.n, law_code(bodies.n), integ.coef_a, integ.coef_b,
        (pk, plan.peak_threshold, *peak_memory(y), np.zeros(cap, np.int64), np.zeros(cap), np.zeros(cap),
         np.zeros(1, np.int64)),
        tuple(groups), -1, 0, np.zeros(2), active,
    )  # fmt: skip
    return int(active[0])


@pytest.mark.parametrize("integrator", FIXED_STEP)
def test_the_active_range_grows_with_the_front_at_most_one_body_per_evaluation(integrator: str) -> None:
    """From rest with only the strikers moving, after s steps of K evaluations at most
    strikers + K s bodies may have moved: the range starts at the strikers and stays behind
    that bound (and behind the chain's end)."""
    sc = scene(integrator, 4.0)
    bodies = ch.build_bodies(sc)
    y = ch.initial_state(bodies)
    assert active_range(y, bodies.gap).tolist() == [bodies.strikers, 0]
    K = INTEGRATORS[integrator].force_evals
    for steps in (1, 3):
        hi = _kernel_front(integrator, steps, ch.initial_state(bodies), bodies, 0.01)
        assert bodies.strikers <= hi <= bodies.strikers + K * steps
    hi = _kernel_front(integrator, 100, ch.initial_state(bodies), bodies, 0.01)
    assert hi < bodies.size  # the front, ~1 grain per time unit, is far from the end at t = 1


def test_the_active_range_falls_back_to_the_whole_chain() -> None:
    """A moving last grain, or a contact compressed at rest (a negative gap, which no scene
    makes today), keeps the range at the whole chain; ``follow=False`` always does."""
    bodies = ch.build_bodies(scene("verlet", 4.0))
    m = bodies.size
    y = ch.initial_state(bodies)
    assert active_range(y, bodies.gap, follow=False).tolist() == [m, m]
    moving = y.copy()
    moving[1, m - 1] = 1e-300
    assert active_range(moving, bodies.gap)[0] == m
    signed = y.copy()
    signed[0, m - 5] = -0.0  # not +0.0: counts as moved
    assert active_range(signed, bodies.gap)[0] == m - 4
    pressed = bodies.gap.copy()
    pressed[m - 2] = -1e-3
    assert active_range(y, pressed).tolist() == [m, m]


def test_the_time_estimate_counts_the_bodies_the_wave_may_have_reached() -> None:
    """``budget`` sums min(bodies, first + g s) over the steps s in closed form: g the front's
    growth per step, the loop's own bound (K bodies a step, first = strikers + K + 1) or, where
    slower, the measured front's (first then adds ``FRONT_LEAD``); the 1e5-grain case's
    estimate is then under a hundredth of the whole chain's, and nowhere near a refusal."""
    for steps, bodies, moving, evals, front in [
        (0, 10, 1, 1, 5.0),
        (5, 3, 2, 1, 5.0),
        (100, 203, 3, 3, 5.0),
        (3859, 100_001, 1, 6, 9.0),
        (3859, 100_001, 1, 6, 0.05),
        (200, 10_000, 2, 4, 0.0),
    ]:
        growth = min(evals, front)
        first = moving + evals + 1 + (budget.FRONT_LEAD if growth < evals else 0)
        brute = sum(min(bodies, first + growth * s) for s in range(steps))
        assert budget._bodies_stepped(steps, bodies, moving, evals, front) == pytest.approx(brute, rel=1e-12)
    sc = stiff_scene("N=100000", grains=100_000, peaks=list(range(10, 41, 5)))
    est = budget.check(sc)
    evals = INTEGRATORS["bm4"].force_evals
    whole = est.expected_steps * evals * (100_000 + 1)
    reached = est.expected_steps * evals * (1 + 40)  # the run ends once the front passes contact 40
    assert reached < est.grain_evaluations < 0.01 * whole  # ~the lead's 500 bodies a step
    assert est.seconds < budget.DEFAULT_WALL_TIME_S / 100
