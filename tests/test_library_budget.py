"""The library is guarded like the command line: ``simulate()`` checks the run's budgets before
it starts (a scene that would take days, or a record that cannot fit in memory, is refused at
once with what it would take), the caller may raise or lower them (``limits``), and a long run
shows progress and can be interrupted, leaving nothing behind."""

from __future__ import annotations

import math
import sys
import time

import numpy as np
import pytest
from tqdm import tqdm

from pipeline import simulate
from pipeline.engine import budget
from pipeline.engine import simulate as engine
from pipeline.engine.budget import BudgetError
from pipeline.scenes.model import Limits, Scene


def _scene(**over) -> Scene:
    body = {
        "name": "long",
        "chain": {"grains": 50},
        "method": {"integrator": "bm4", "dt_natural": 0.025},
        "stop": {"time": 30.0},
        "record": {"peaks": {"contacts": "chain"}},
    }
    body.update(over)
    return Scene(**body)


def test_a_run_of_days_is_refused_at_once() -> None:
    scene = _scene(stop={"time": 1e12})  # ~1e14 steps of 51 bodies
    t0 = time.perf_counter()
    with pytest.raises(
        BudgetError, match=r"refused before it starts: it would take ~[0-9.e+]+ (days|years)"
    ) as err:
        simulate(scene)
    assert time.perf_counter() - t0 < 5.0  # arithmetic only: nothing ran (generous for a busy CI)
    assert "limits=Limits(wall_time_s=math.inf)" in str(err.value)  # the way out, for Python


def test_a_record_that_cannot_fit_is_refused_at_once() -> None:
    scene = _scene(
        stop={"time": 1e6},
        record={"fields": [{"quantity": "compression", "every": 0.001}]},
    )
    t0 = time.perf_counter()
    with pytest.raises(BudgetError, match="of memory .* over the limit") as err:
        simulate(scene, limits=Limits(wall_time_s=math.inf))  # memory is checked on its own
    assert time.perf_counter() - t0 < 5.0
    assert "record.fields compression" in str(err.value)  # the largest array, named


def test_the_caller_raises_or_lowers_the_limits() -> None:
    tight = _scene(limits={"wall_time_s": 1e-9})  # the scene's own budget refuses it
    with pytest.raises(BudgetError, match="over the limit of"):
        simulate(tight)
    ds = simulate(tight, limits=Limits(wall_time_s=math.inf))  # the caller's limit wins
    assert ds.attrs["stop_reason"] and ds.attrs["steps"] > 0
    with pytest.raises(BudgetError, match="of memory"):
        simulate(_scene(), limits=Limits(memory_gb=1e-9))


def test_an_interrupted_run_shows_its_bar_and_leaves_nothing(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture
) -> None:
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)  # as on a terminal: the bar is shown
    calls = []
    real = engine._check_finite

    def interrupted(*args):
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt  # Ctrl-C after the second chunk
        return real(*args)

    monkeypatch.setattr(engine, "_check_finite", interrupted)
    monkeypatch.setattr(engine, "chunk_steps", lambda bodies, evals: 256)
    with pytest.raises(KeyboardInterrupt):
        simulate(_scene(), progress=True)
    err = capsys.readouterr().err
    assert "long:" in err and "step" in err  # the bar over the steps
    assert not tqdm._instances  # closed: no bar left behind


@pytest.mark.parametrize(
    ("law_n", "strikers", "dt_natural", "end"),
    [
        (1.5, {"count": 1}, 0.02, 400.0),
        (1.5, {"count": 1, "mass": 100.0}, 0.001, 200.0),  # a heavy striker: a faster front
        (1.5, {"count": 2, "velocity": [0.2, 3.0]}, 0.02, 200.0),  # the fastest striker's speed
        (1.1, {"count": 1}, 0.02, 400.0),
        (1.0, {"count": 1}, 0.02, 20.0),  # linear springs: exponential tails ahead of the front
        (1.0, {"count": 1}, 0.02, 400.0),
    ],
    ids=["hertz", "heavy striker", "two velocities", "n=1.1", "linear, early", "linear"],
)
def test_the_moving_part_of_the_chain_stays_inside_the_estimates_front(
    law_n: float, strikers: dict, dt_natural: float, end: float
) -> None:
    """The wall-time estimate counts the bodies a run computes as the part of the chain up to
    ``FRONT_LEAD`` + ``FRONT_SPEED_FACTOR`` x (single-soliton speed of the fastest striker) x t
    (``budget._front_speed``): the last grain not exactly at rest at the end of the run lies
    inside it, and not far inside (else the estimate refuses runs that would finish)."""
    from pipeline.engine.simulate import simulate

    scene = Scene.model_validate(
        {
            "name": "front",
            "chain": {"grains": 4000},
            "strikers": strikers,
            "law": {"P": 10.0, "n": law_n},
            "method": {"integrator": "bm4", "dt_natural": dt_natural},
            "stop": {"time": end},
            "record": {"final_state": True},
            "tolerance": {"energy": 1.0},
        }
    )
    ds = simulate(scene)
    moving = np.flatnonzero((ds["final_displacement"].values != 0) | (ds["final_velocity"].values != 0))
    front = int(moving[-1]) - scene.strikers.count  # the last moving grain's index in the chain
    bound = budget.FRONT_LEAD + budget.front_speed(scene) * end
    assert front < bound < 4000  # the chain is long enough that the bound is what is tested
    assert front > 0.5 * (bound - budget.FRONT_LEAD)  # the soliton itself is at ~0.85 c t
