"""Strikers with their own velocities and masses (the paper's v01, v02, ...): a list of
``count`` entries, striker 1 (the first to hit) first; one number still means all alike."""

from __future__ import annotations

import json

import numpy as np
import pytest
from pydantic import ValidationError

from pipeline import simulate
from pipeline.engine.chain import build_bodies, fastest_angular_frequency
from pipeline.scenes.model import Scene, Strikers


def _scene(**strikers) -> Scene:
    return Scene(
        name="t",
        chain={"grains": 20},
        strikers=strikers,
        method={"integrator": "bm4", "dt_natural": 0.025},
        stop={"time": 12.0},
        record={"energy": {"every": 0.1}},
    )


def test_defaults_unchanged() -> None:
    s = Strikers(count=3)
    assert s.velocity == 1.0 and s.mass == 1.0
    assert s.velocities() == (1.0, 1.0, 1.0) and s.masses() == (1.0, 1.0, 1.0)
    assert s.v0 == 1.0 and s.m0 == 1.0


@pytest.mark.parametrize("name", ["velocity", "mass"])
def test_a_list_of_the_wrong_length_is_refused(name: str) -> None:
    with pytest.raises(ValidationError, match=f"{name} has 3 entries but there are 2 strikers"):
        Strikers(count=2, **{name: [1.0, 0.5, 0.2]})


def test_bodies_take_each_striker_its_own() -> None:
    """Striker s is body k - s (grain -s): striker 1, the first to hit, sits next to the chain."""
    bodies = build_bodies(_scene(count=2, velocity=[1.0, 0.5], mass=[1.0, 2.0]))
    assert bodies.v_init[:2].tolist() == [0.5, 1.0]
    assert bodies.mass[:2].tolist() == [2.0, 1.0]
    assert np.all(bodies.v_init[2:] == 0) and np.all(bodies.mass[2:] == 1.0)


def test_a_run_with_two_velocities_conserves_their_energy() -> None:
    scene = _scene(count=2, velocity=[1.0, 0.5], mass=[1.0, 2.0])
    ds = simulate(scene)
    assert float(ds["total_energy"].values[0]) == pytest.approx(0.5 * 1.0 + 0.5 * 2.0 * 0.25, rel=1e-9)
    assert ds.attrs["energy_rel_drift"] < 1e-6
    # the step guard sees the energy of both
    assert fastest_angular_frequency(scene) > fastest_angular_frequency(_scene(count=1))


# ---------------------------------------------------------------- lists with every stop rule

STOPS = {
    "time": {"time": 12.0},
    "front": {"front_contact": 15, "after": 1.0},
    "front within a time": {"front_contact": 15, "after": 1.0, "time": 60.0},
}
VELOCITIES = {"one number": 0.7, "a list": [1.0, 0.7, 0.5], "slowest first": [0.5, 0.7, 1.0]}


def _three(velocity, stop) -> Scene:
    return Scene(
        name="three",
        chain={"grains": 20},
        strikers={"count": 3, "gaps": [0.0, 0.2], "velocity": velocity},
        method={"integrator": "bm4", "dt_natural": 0.02},
        stop=stop,
        record={"peaks": {"contacts": "chain"}},
    )


@pytest.mark.parametrize("stop", STOPS, ids=str)
@pytest.mark.parametrize("velocity", VELOCITIES, ids=str)
def test_lists_work_with_every_stop_rule_budget_and_page(velocity: str, stop: str, tmp_path) -> None:
    from pipeline.cli import main
    from pipeline.engine import budget
    from pipeline.publish.page import scene_lines
    from pipeline.scenes.loading import load_scenario

    scene = _three(VELOCITIES[velocity], STOPS[stop])
    est = budget.check(scene)  # the budget of a front stop takes striker 1's velocity
    ds = simulate(scene)
    assert ds.attrs["steps"] <= est.steps  # the estimate's bound holds
    if "front" in stop:
        assert ds.attrs["stop_reason"].startswith("front")
        # the expected length counts from striker 1's speed: within a factor 3 of the run
        assert est.expected_steps / 3 <= ds.attrs["steps"] <= est.expected_steps * 3
    # the command line: plan estimates it, simulate runs it
    f = tmp_path / "three.yaml"
    body = scene.model_dump(mode="json", exclude={"name"}, exclude_none=True)
    f.write_text(json.dumps({"scenes": {"three": body}}))  # JSON is YAML
    assert main(["plan", str(f), "--data", str(tmp_path / "d")]) == 0
    assert main(["simulate", str(f), "--data", str(tmp_path / "d")]) == 0
    # the page: the velocities in striker order, striker 1 first
    text = "\n".join(scene_lines(load_scenario(f)))
    v = VELOCITIES[velocity]
    shown = f"{v:g}" if isinstance(v, float) else ", ".join(f"{x:g}" for x in v) + " (striker 1 first)"
    assert f"3 striker(s) at v0 = {shown};" in text
