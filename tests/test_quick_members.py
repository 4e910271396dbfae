"""Sweep members built the fast way (``pipeline.scenes.quick_members``: from the validated base
scene, only their swept parts and the rules those enter checked again) are the scenes a full
validation of each member gives, and a member that fails is reported as the full validation
reports it."""

from __future__ import annotations

from pathlib import Path

import pytest
from test_reliability import load_error, scene_file
from test_scenario import write

from pipeline.scenes import groups
from pipeline.scenes.loading import load_scenario
from pipeline.scenes.model import Scene
from pipeline.workflow.paths import FIGURES


@pytest.mark.parametrize("name", sorted(p.stem for p in FIGURES.glob("*.yaml")))
def test_sweep_members_built_from_the_base_equal_fully_validated_ones(
    name: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    quick = load_scenario(FIGURES / f"{name}.yaml")
    monkeypatch.setattr(groups, "swept_parts", lambda merged, axes: None)
    full = load_scenario(FIGURES / f"{name}.yaml")
    dumps = [[m.scene.model_dump(mode="json") for m in g.members] for g in quick.groups.values()]
    assert dumps == [[m.scene.model_dump(mode="json") for m in g.members] for g in full.groups.values()]


def test_a_bad_member_of_a_quick_sweep_is_reported_where_it_was_written(tmp_path: Path) -> None:
    f = scene_file(
        tmp_path,
        """\
        chain: {grains: 10}
        stop: {time: 1}
        sweep:
          - {dim: v, path: strikers.velocity, values: [1.0, -2.0, 1.0e-300]}
        """,
    )
    err = load_error(f)
    paths = {i.path for i in err.issues}
    assert paths == {"scenes.s[v=-2.0].strikers.velocity", "scenes.s[v=1e-300].strikers.velocity"}
    assert {i.line for i in err.issues} == {7}


def test_sweep_members_pass_every_rule_across_parts(tmp_path: Path) -> None:
    """Members built on the fast path (their swept parts validated, the rules they enter
    checked) are the scenes a full validation of each member gives."""
    f = write(
        tmp_path,
        """\
        scenes:
          s:
            chain: {grains: 12}
            strikers: {count: 2}
            method: {integrator: gear4, dt_natural: 1.0e-3}
            stop: {front_contact: 5, time: 50}
            record: {peaks: {contacts: chain}, profiles: {times: [1.0, 2.0]}}
            sweep:
              - {dim: gap, path: strikers.gaps.0, values: [0.0, 0.5]}
              - {dim: v0, path: strikers.velocity, logspace: [-1, 1, 3]}
              - {dim: front, path: stop.front_contact, values: [2, 11]}
              - {dim: T, path: stop.time, values: [30.0, 60.0]}
        """,
    )
    g = load_scenario(f).groups["s"]
    assert len(g.members) == 24
    for m in g.members:
        again = Scene.model_validate(m.scene.model_dump())  # every rule, on the whole scene
        assert again == m.scene and again.model_dump() == m.scene.model_dump()
