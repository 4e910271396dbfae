"""The scenario files' JSON Schema and their key reference, both generated from the models.

:func:`scenario_schema` is the JSON Schema of a scenario file (``python -m pipeline schema``,
committed as ``figures/scene.schema.json``), for editors to validate and complete the files
(the YAML language server reads a ``# yaml-language-server: $schema=scene.schema.json`` line).
Keys are types, ranges, defaults and descriptions of :mod:`pipeline.scenes.model` (each field's
docstring); nothing in it is *required*, because a scene's keys may come from the ``defaults``
of the file it ``extends`` -- the loader checks the merged scene and says what is missing.

:func:`scene_reference` is the same as Markdown: every key with its type, default, units,
allowed range and meaning (``docs/scenes.md``).  The keys around the scenes (``extends``,
``sweep``, ...) are described by :class:`ScenarioFile` and :class:`Axis` here; the loader
(:mod:`pipeline.scenes.loading`) reads them.
"""

from __future__ import annotations

import json
import re
from typing import Any

from pydantic import BaseModel, ConfigDict, Field

from pipeline.scenes.model import Scene

SCHEMA_FILE = "scene.schema.json"
"""Its name beside the scenario files (``figures/``)."""

_UNITS = re.compile(r"\s*\[([^\[\]]+)\]\.?$")


class Axis(BaseModel):
    """One axis of a sweep: the scene is run once per value.  Axes of one ``dim`` are zipped
    (same length), different dims crossed, in order of first appearance."""

    model_config = ConfigDict(extra="forbid", use_attribute_docstrings=True)

    dim: str
    """Name of the sweep dimension (a coordinate of the combined dataset; not time, contact,
    grain, peak or member)."""
    path: str
    """Dotted key path of the value set, e.g. ``strikers.gaps.0`` or ``strikers.velocity``."""
    values: list[float | int | str | bool] | None = None
    """The values, as written (each distinct); or give ``linspace`` or ``logspace``."""
    linspace: list[float] | None = Field(None, min_length=3, max_length=3)
    """[start, stop, num]: num evenly spaced values, rounded to 12 significant digits (so a
    value is the same key however the axis is written)."""
    logspace: list[float] | None = Field(None, min_length=3, max_length=3)
    """[start, stop, num]: 10**x for num evenly spaced x, rounded to 12 significant digits."""


class FigureBlock(BaseModel):
    """What a figure's scenario file declares about the figure (read without importing its
    module; the contract is :mod:`pipeline.workflow.figures`)."""

    model_config = ConfigDict(extra="forbid", use_attribute_docstrings=True)

    caption: str | None = None
    """The caption the figure stands beside (the paper's words for a paper figure); required of a
    figure."""
    paper: int | None = None
    """Its number in the paper (``figure 5`` then finds it); absent: supplementary."""
    every_run: bool | None = None
    """false: the collection's claims about every run leave its runs out (default true)."""
    peer: str | None = None
    """Another code its runs need (``lammps``): skipped, with a message, where it does not load;
    the page shows it only when its derived data is cached."""


class ScenarioFile(BaseModel):
    """A scenario file: named scenes, sharing ``defaults`` and those of the file it extends."""

    model_config = ConfigDict(extra="forbid", use_attribute_docstrings=True)

    extends: str | None = None
    """A scenario file (relative to this one) whose ``defaults`` go under this file's."""
    title: str | None = None
    """Free text: the heading of the figure or study."""
    figure: FigureBlock | None = None
    """The figure these scenes make: its caption, paper number and flags."""
    defaults: dict[str, Any] | None = None
    """A partial scene (any keys of a scene, ``sweep`` too), deep-merged under every scene."""
    scenes: dict[str, Any] = {}
    """Scene name -> scene: the keys below, merged over the defaults (a name of letters,
    digits, ``_`` and ``-``)."""


def _one_line(text: str) -> str:
    return " ".join(text.split())


def _clean(node: Any) -> Any:
    """A schema with nothing required, descriptions on one line and pydantic's titles dropped."""
    if isinstance(node, dict):
        out = {}
        for k, v in node.items():
            if k == "required" or (k == "title" and isinstance(v, str)):
                continue
            out[k] = _one_line(v) if k == "description" and isinstance(v, str) else _clean(v)
        return out
    if isinstance(node, list):
        return [_clean(v) for v in node]
    return node


def scenario_schema() -> dict[str, Any]:
    """The JSON Schema (draft 2020-12) of a scenario file (see the module docstring)."""
    scene = Scene.model_json_schema(ref_template="#/$defs/{model}")
    defs = scene.pop("$defs")
    body = {k: v for k, v in scene.items() if k not in ("title", "required")}
    body["properties"] = {k: v for k, v in body["properties"].items() if k != "name"}
    axis = Axis.model_json_schema()
    body["properties"]["sweep"] = {
        "description": "Axes of a sweep: the scene run once per value (per combination).",
        "type": "array",
        "items": {"$ref": "#/$defs/Axis"},
    }
    defs["Axis"] = {**axis, "required": ["dim", "path"]}
    defs["Scene"] = body
    top = ScenarioFile.model_json_schema()
    props = top["properties"]
    props["extends"] = {"type": "string", "description": props["extends"]["description"]}
    props["title"] = {"type": "string", "description": props["title"]["description"]}
    defs["FigureBlock"] = top["$defs"]["FigureBlock"]
    props["figure"] = {"$ref": "#/$defs/FigureBlock", "description": props["figure"]["description"]}
    props["defaults"] = {"$ref": "#/$defs/Scene", "description": props["defaults"]["description"]}
    props["scenes"] = {
        "type": "object",
        "description": props["scenes"]["description"],
        "propertyNames": {"pattern": "^[A-Za-z0-9_][A-Za-z0-9_-]*$"},
        "additionalProperties": {"$ref": "#/$defs/Scene"},
    }
    schema = {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "Scenario file of the granular-chain pipeline",
        "description": _one_line(ScenarioFile.__doc__ or ""),
        "type": "object",
        "additionalProperties": False,
        "properties": props,
        "$defs": defs,
    }
    cleaned = _clean(schema)
    cleaned["title"] = schema["title"]
    cleaned["$defs"]["Axis"]["required"] = ["dim", "path"]
    return cleaned


def schema_text() -> str:
    """:func:`scenario_schema` as the committed file's text."""
    return json.dumps(scenario_schema(), indent=2, ensure_ascii=False) + "\n"


# ------------------------------------------------------------------------------ the reference


def _type_text(prop: dict[str, Any], defs: dict[str, Any]) -> str:
    """A property's type in words: ``number > 0``, ``list of numbers``, ``chain | all | ...``."""
    if "$ref" in prop:
        name = prop["$ref"].rsplit("/", 1)[-1]
        return "{" + ", ".join(defs[name]["properties"]) + "}"
    if "enum" in prop:
        return " | ".join(f"`{v}`" for v in prop["enum"])
    if "const" in prop:
        return f"`{prop['const']}`"
    if "anyOf" in prop:
        parts = [_type_text(p, defs) for p in prop["anyOf"] if p.get("type") != "null"]
        return " or ".join(dict.fromkeys(parts))
    kind = prop.get("type")
    if kind == "object" and isinstance(prop.get("additionalProperties"), dict):
        return f"mapping of name -> {_type_text(prop['additionalProperties'], defs)}"
    if kind == "array":
        if "prefixItems" in prop:
            return "[" + ", ".join(_type_text(p, defs) for p in prop["prefixItems"]) + "]"
        return f"list of {_type_text(prop.get('items', {}), defs)}"
    words = {"integer": "integer", "number": "number", "string": "text", "boolean": "true/false"}
    return words.get(kind, "any") if isinstance(kind, str) else "any"


def _range_text(prop: dict[str, Any]) -> str:
    """The allowed range of a property (and of its numbers, when it is a list or a union)."""
    bounds = []
    for key, sign in (
        ("exclusiveMinimum", ">"),
        ("minimum", ">="),
        ("exclusiveMaximum", "<"),
        ("maximum", "<="),
    ):
        if key in prop:
            bounds.append(f"{sign} {prop[key]:g}")
    if "minItems" in prop and prop.get("type") == "array" and "prefixItems" not in prop:
        n = prop["minItems"]
        if prop.get("maxItems") == n:
            bounds.append(f"{n} entries")
        else:
            bounds.append(f"at least {n} entr{'y' if n == 1 else 'ies'}")
    if not bounds:
        for inner in [*prop.get("anyOf", []), prop.get("items", {}), *prop.get("prefixItems", [])]:
            if isinstance(inner, dict) and inner and (text := _range_text(inner)):
                return text
    return ", ".join(bounds)


def _default_text(prop: dict[str, Any], required: bool) -> str:
    if required:
        return "required"
    if "default" not in prop or prop["default"] is None:
        return "none"
    if isinstance(prop["default"], dict):
        return "its keys' defaults"
    return f"`{json.dumps(prop['default'])}`"


def _split_units(description: str) -> tuple[str, str]:
    m = _UNITS.search(description)
    if m is None:
        return description, ""
    return description[: m.start()].rstrip() + ".", m.group(1)


def _markdown(text: str) -> str:
    """A docstring's text in Markdown: reST's double backticks as single ones."""
    return text.replace("``", "`")


def _cell(text: str) -> str:
    return _markdown(text).replace("|", "\\|")


def _table(prefix: str, model: dict[str, Any], defs: dict[str, Any], required: set[str]) -> list[str]:
    lines = ["| key | type | default | units | range | meaning |", "|---|---|---|---|---|---|"]
    for key, prop in model["properties"].items():
        meaning, units = _split_units(_one_line(prop.get("description", "")))
        lines.append(
            f"| `{prefix}{key}` | {_cell(_type_text(prop, defs))} | {_cell(_default_text(prop, key in required))} "
            f"| {_cell(units)} | {_cell(_range_text(prop))} | {_cell(meaning)} |"
        )
    return lines


def _refs(prop: dict[str, Any]) -> list[tuple[str, bool]]:
    """The models a property holds (name, whether as a list), each once."""
    found: dict[str, bool] = {}
    for p in [prop, *prop.get("anyOf", [])]:
        if "$ref" in p:
            found.setdefault(p["$ref"].rsplit("/", 1)[-1], False)
        elif "$ref" in p.get("items", {}):
            found.setdefault(p["items"]["$ref"].rsplit("/", 1)[-1], True)
    return list(found.items())


def _sections(
    prefix: str, name: str, defs: dict[str, Any], raw: dict[str, Any], seen: set[str]
) -> list[tuple[str, str, list[str]]]:
    """(heading, model description, table lines) of a model and the models under it (an index
    range, shared by several keys, once)."""
    model = defs[name]
    table = _table(prefix, model, defs, set(raw[name].get("required", [])))
    out = [(prefix.rstrip(".") or name, _one_line(model.get("description", "")), table)]
    seen.add(name)
    for key, prop in model["properties"].items():
        for child, many in _refs(prop):
            if child == "Span":
                if child not in seen:
                    out += _sections("", child, defs, raw, seen)
                continue
            out += _sections(f"{prefix}{key}{'[]' if many else ''}.", child, defs, raw, seen)
    return out


def scene_reference() -> str:
    """``docs/scenes.md``: every key of a scenario file and of a scene (see the module docstring)."""
    raw_scene = Scene.model_json_schema(ref_template="#/$defs/{model}")
    raw = {**raw_scene.pop("$defs"), "Scene": raw_scene, "Axis": Axis.model_json_schema()}
    raw["Axis"]["required"] = ["dim", "path"]
    schema = scenario_schema()
    defs = schema["$defs"]
    lines = [
        "# Scene keys",
        "",
        "<!-- generated by `python -m pipeline schema --reference` from pipeline/scenes/model.py and recording.py; "
        "do not edit (tests/test_scene_schema.py checks it) -->",
        "",
        "Every key a scenario file (`figures/*.yaml`) may hold, with its type, default, units, allowed "
        "range and meaning. Units are the paper's: grain mass m = 1, grain diameter 1, force constant "
        "P, time in the unit they imply; *A* is the overlap scale of Eq. 4 and A/v0 the natural time "
        "scale. Contacts and grains are numbered from the struck end (contact 0 is the impact point, "
        "strikers are grains -1, -2, ...). "
        f"Editors validate and complete the files with the JSON Schema `figures/{SCHEMA_FILE}` "
        "(`python -m pipeline schema`).",
        "",
        "Nothing is required in the file itself: a scene's keys may come from the `defaults` of "
        "the file it `extends`; *required* below means the merged scene must have it.",
        "",
        "## The file",
        "",
        _markdown(_one_line(ScenarioFile.__doc__ or "")),
        "",
        *_table("", {"properties": schema["properties"]}, defs, set()),
        "",
        "## The figure (`figure`)",
        "",
        _markdown(_one_line(FigureBlock.__doc__ or "")),
        "",
        *_table("figure.", defs["FigureBlock"], defs, set()),
    ]
    titles = {
        "Scene": (
            "A scene (under `scenes.<name>`)",
            "One run: the physics (`chain`, `strikers`, "
            "`law`), the method (`method`, `stop`), what is kept (`record`) and its checks.",
        ),
        "Span": ("An index range `{first, last}`", ""),
        "sweep[]": ("A sweep axis (`sweep[]`)", ""),
    }
    for heading, text, table in _sections("", "Scene", defs, raw, set()):
        title, own = titles.get(heading, (f"`{heading}`", ""))
        lines += ["", f"## {title}", "", _markdown(own or text), "", *table]
    return "\n".join(lines) + "\n"
