"""The scene reference and the JSON Schema are generated from the models, and the committed
copies (docs/scenes.md, figures/scene.schema.json) are the generated ones: the test fails when a
key changes and they are not regenerated (``python -m pipeline schema [--reference]``)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from pydantic import BaseModel

from pipeline.cli import main
from pipeline.scenes import axes, document, model, schema
from pipeline.workflow import figures

REPO = Path(__file__).resolve().parents[1]
REGENERATE = "regenerate: python -m pipeline schema > figures/scene.schema.json; python -m pipeline schema --reference > docs/scenes.md"


def _models() -> list[type[BaseModel]]:
    found, todo = [], [model.Scene]
    while todo:
        m = todo.pop()
        if m in found:
            continue
        found.append(m)
        for f in m.model_fields.values():
            todo += [t for t in _types(f.annotation) if isinstance(t, type) and issubclass(t, BaseModel)]
    return found


def _types(tp: object) -> list[object]:
    from typing import get_args

    return [tp, *(t for a in get_args(tp) for t in _types(a))]


def test_the_committed_schema_is_the_generated_one() -> None:
    assert (REPO / "figures" / schema.SCHEMA_FILE).read_text() == schema.schema_text(), REGENERATE


def test_the_committed_reference_is_the_generated_one() -> None:
    assert (REPO / "docs" / "scenes.md").read_text() == schema.scene_reference(), REGENERATE


@pytest.mark.parametrize("m", [*_models(), schema.Axis, schema.ScenarioFile], ids=lambda m: m.__name__)
def test_every_key_says_what_it_means(m: type[BaseModel]) -> None:
    missing = [k for k, f in m.model_fields.items() if not (f.description or "").strip()]
    assert not missing, f"{m.__name__}: give each of {missing} a docstring under its field"


def test_every_model_key_is_in_the_schema_and_the_reference() -> None:
    defs = schema.scenario_schema()["$defs"]
    text = schema.scene_reference()
    for m in _models():
        name = "Scene" if m is model.Scene else m.__name__
        keys = set(m.model_fields) - ({"name"} if m is model.Scene else set())
        assert set(defs[name]["properties"]) == keys | ({"sweep"} if m is model.Scene else set())
        for k in keys:
            assert f"{k}` |" in text, (name, k)


def test_the_keys_around_the_scenes_are_the_loaders() -> None:
    assert tuple(schema.ScenarioFile.model_fields) == document.TOP_KEYS
    assert tuple(schema.Axis.model_fields) == axes.AXIS_KEYS
    assert tuple(schema.FigureBlock.model_fields) == tuple(figures.DECLARED)


def test_nothing_is_required_of_a_scene_in_a_file() -> None:
    """A scene's keys may come from the defaults of the file it extends (fig4.yaml has no method)."""
    text = schema.schema_text()
    assert json.loads(text)["$defs"]["Scene"].get("required") is None
    assert '"required": [\n        "dim",\n        "path"\n      ]' in text  # a sweep axis: both


def test_every_scenario_file_names_the_schema() -> None:
    for f in sorted((REPO / "figures").glob("*.yaml")):
        first = f.read_text().splitlines()[0]
        assert first == f"# yaml-language-server: $schema={schema.SCHEMA_FILE}", f.name


def test_the_command_prints_both(capsys: pytest.CaptureFixture) -> None:
    assert main(["schema"]) == 0
    assert json.loads(capsys.readouterr().out) == schema.scenario_schema()
    assert main(["schema", "--reference"]) == 0
    assert capsys.readouterr().out == schema.scene_reference()
