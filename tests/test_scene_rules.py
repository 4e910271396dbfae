"""Every cross-field rule of a scene declares every value it reads.

The loader checks a sweep's members by running only the rules whose declared ``inputs`` a swept
key path touches (:func:`pipeline.scenes.model.rules_touching`).  A rule that reads a value it
does not declare would be skipped on members whose sweep changes that value, and a broken member
could run.  Here each rule runs on a scene seen through a proxy that notes the key path of every
value read (the scene's parts and their fields; a method of a part runs with the proxy as
``self``, so what it reads is noted too), over every scene of the paper's scenario files and a
few edge cases, and every path read must lie at or under one of the rule's inputs.
"""

from __future__ import annotations

import functools
import inspect
from pathlib import Path
from typing import Any

import pytest
from pydantic import BaseModel

from pipeline.scenes.loading import load_scenario
from pipeline.scenes.model import (
    RULES,
    Chain,
    Field_,
    Method,
    Peaks,
    Profiles,
    Record,
    Rule,
    Scene,
    Stop,
    Strikers,
)

FIGURES = Path(__file__).resolve().parents[1] / "figures"


class Reads:
    """``obj`` seen at key path ``path``: attribute reads are noted in ``log``.  The scene and
    its parts (depth 0 and 1) are proxied; a part's field is noted and returned as it is."""

    def __init__(self, obj: BaseModel, path: tuple[str, ...], log: set[tuple[str, ...]]) -> None:
        object.__setattr__(self, "_obj", obj)
        object.__setattr__(self, "_path", path)
        object.__setattr__(self, "_log", log)

    def __getattr__(self, name: str) -> Any:
        obj, path, log = self._obj, self._path, self._log
        on_class = inspect.getattr_static(type(obj), name, None)
        if isinstance(on_class, property):
            return on_class.fget(self)  # what the property reads is noted
        if inspect.isfunction(on_class):
            return on_class.__get__(self)  # a method runs with the proxy as self
        value = getattr(obj, name)
        if isinstance(value, BaseModel) and len(path) == 0:
            return Reads(value, (name,), log)
        log.add((*path, name))
        return value


def _covered(path: tuple[str, ...], rule: Rule) -> bool:
    return any(path[: len(i)] == i for i in rule.inputs)


def _scenes() -> list[Scene]:
    scenes: list[Scene] = []
    for f in sorted(FIGURES.glob("*.yaml")):
        scenario = load_scenario(f)
        for group in scenario.groups.values():
            scenes.extend(m.scene for m in group.members)
    return scenes


EDGES = (
    Scene(  # profiles and a time stop: what no paper scene records together
        name="profiles",
        chain=Chain(grains=20),
        strikers=Strikers(count=2, gaps=(0.1,)),
        method=Method(integrator="bm4", dt_natural=0.025),
        stop=Stop(time=5.0, front_contact=10),
        record=Record(
            peaks=Peaks(contacts="all"),
            fields=(
                Field_(quantity="velocity", at=[0, 3], every=0.5),
                Field_(quantity="compression", every=1.0),
            ),
            profiles=Profiles(times=(1.0, 2.0)),
        ),
    ),
)
"""Scenes that take the branches the paper's files do not."""


@functools.cache
def _all_scenes() -> list[Scene]:
    found = _scenes()
    assert len(found) > 50, "the paper's scenario files should give their scenes"
    return [*found, *EDGES]


def _undeclared(rule: Rule) -> set[tuple[str, ...]]:
    out: set[tuple[str, ...]] = set()
    for scene in _all_scenes():
        log: set[tuple[str, ...]] = set()
        rule.check(Reads(scene, (), log))  # type: ignore[arg-type]
        out |= {p for p in log if not _covered(p, rule)}
    return out


@pytest.mark.parametrize("rule", RULES, ids=lambda r: r.check.__name__)
def test_a_rule_reads_only_its_declared_inputs(rule: Rule) -> None:
    assert not (missing := _undeclared(rule)), f"{rule.check.__name__} reads undeclared values: {missing}"


def test_the_proxy_notes_what_a_part_method_reads() -> None:
    """The check above can fail: a method of a part (strikers.velocities) is seen reading its fields."""
    scene = _all_scenes()[0]
    log: set[tuple[str, ...]] = set()
    Reads(scene, (), log).strikers.velocities()  # type: ignore[attr-defined]
    assert ("strikers", "velocity") in log


@pytest.mark.parametrize("rule", RULES, ids=lambda r: r.check.__name__)
def test_every_declared_input_is_read_by_some_scene(rule: Rule) -> None:
    """So the scenes above exercise each rule's every input: leaving one out is caught."""
    for drop in rule.inputs:
        weaker = Rule(rule.check, tuple(i for i in rule.inputs if i != drop))
        assert _undeclared(weaker), f"{rule.check.__name__}: no scene reads {drop}"
