"""Generated sweep values are canonical: the same value written by two axis specs is the same
float, so the same cache key -- editing Fig. 5's ``linspace: [0.0, 1.6, 17]`` to
``[0.0, 1.7, 18]`` leaves 17 members cached and computes the new gap alone -- and a sweep never
names one member twice."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pipeline.cli import main
from pipeline.scenes.axes import GENERATED_DIGITS, canonical_linspace
from pipeline.scenes.issues import ScenarioError
from pipeline.scenes.loading import load_scenario
from pipeline.workflow import cache_keys

SCENE = """\
scenes:
  gap:
    chain: {{grains: 30}}
    strikers: {{count: 2}}
    method: {{integrator: bm4, dt_natural: 0.02}}
    stop: {{time: 3}}
    record: {{peaks: {{contacts: chain}}}}
    sweep:
      - {{dim: gap, path: strikers.gaps.0, {axis}}}
"""


def _scenario(tmp_path: Path, axis: str, name: str = "study.yaml"):
    f = tmp_path / name
    f.write_text(SCENE.format(axis=axis))
    return load_scenario(f)


def test_the_same_value_from_two_specs_is_the_same_float() -> None:
    # plain numpy disagrees in the last digit: the reason for the rounding
    assert float(np.linspace(0.0, 1.7, 18)[1]) != float(np.linspace(0.0, 1.6, 17)[1])
    assert canonical_linspace(0.0, 1.7, 18)[:17] == canonical_linspace(0.0, 1.6, 17)
    assert canonical_linspace(0.0, 1.6, 17)[3] == 0.3  # the float nearest 0.3, as written by hand
    assert canonical_linspace(-0.3, 0.3, 7)[3] == 0.0  # a point that should be 0 is 0 (not 5.6e-17)
    assert str(canonical_linspace(-0.3, 0.3, 7)[3]) == "0.0"  # and not -0.0 (a key of its own)


def test_rounding_keeps_the_points_of_a_fine_axis_distinct() -> None:
    points = canonical_linspace(1.0, 2.0, 10_000)  # the most points an axis may have
    assert len(set(points)) == 10_000
    # each moves by far less than the spacing: the digits kept are the spec's, not others
    exact = np.linspace(1.0, 2.0, 10_000)
    assert np.max(np.abs(np.array(points) - exact)) <= 0.5 * 10.0 ** (1 - GENERATED_DIGITS)


def test_logspace_values_are_rounded_too(tmp_path: Path) -> None:
    sc = _scenario(tmp_path, "logspace: [-2, 0, 5]")
    values = sc.groups["gap"].dims["gap"]
    assert values == [0.01, 0.0316227766017, 0.1, 0.316227766017, 1.0]


def test_extending_a_linspace_keeps_the_cache_keys_of_the_old_points(tmp_path: Path) -> None:
    old = _scenario(tmp_path, "linspace: [0.0, 1.6, 17]", "a.yaml").groups["gap"]
    new = _scenario(tmp_path, "linspace: [0.0, 1.7, 18]", "a.yaml").groups["gap"]
    old_keys = cache_keys.member_keys(old.members, None, old.base)
    new_keys = cache_keys.member_keys(new.members, None, new.base)
    assert new_keys[:17] == old_keys and new_keys[17] not in old_keys


def test_plan_after_the_edit_computes_the_new_gap_alone(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    f = tmp_path / "study.yaml"
    f.write_text(SCENE.format(axis="linspace: [0.0, 0.4, 5]"))
    data = ["--data", str(tmp_path / "data")]
    assert main([*data, "simulate", str(f)]) == 0
    f.write_text(SCENE.format(axis="linspace: [0.0, 0.5, 6]"))
    capsys.readouterr()
    assert main([*data, "plan", str(f)]) == 0
    lines = [line.split() for line in capsys.readouterr().out.splitlines() if "gap[" in line]
    labels = [words[0] for words in lines]
    assert len(labels) == len(set(labels)) == 6  # no label twice
    todo = [words[0] for words in lines if words[1] == "to"]
    assert todo == ["gap[gap=0.5]"]


def test_a_value_given_twice_is_refused(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match="must be distinct"):
        _scenario(tmp_path, "values: [0.1, 0.2, 0.1]")
    with pytest.raises(ScenarioError, match="must be distinct"):  # equal to 12 digits: one name
        _scenario(tmp_path, "values: [0.1, 0.10000000000000002]")
