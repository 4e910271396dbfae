"""What loading a scenario file gives: a :class:`Scenario`, one :class:`SceneGroup` per scene
(the scene and its sweep members).  Only data, no loader code: what reads the results (the
combination of raw datasets, part of every derived dataset's key) does not depend on how a file
is read."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pipeline.scenes.model import Scene


@dataclass(frozen=True)
class Member:
    """One scene of a group: its sweep coordinates (dim -> value; empty without sweep)."""

    coords: dict[str, float | int]
    scene: Scene


@dataclass(frozen=True)
class SceneGroup:
    """A scene of the file and its sweep members (one member without sweep).

    ``dims``: dim -> coordinate values in order; ``members``: row-major over ``dims``;
    ``base``: the scene without sweep applied, when that validates (else None)."""

    name: str
    dims: dict[str, list[Any]]
    members: list[Member]
    base: Scene | None


@dataclass(frozen=True)
class Scenario:
    """A loaded scenario file: its title and scene groups in file order, and its ``figure``
    block as plain data (checked by the figure contract, :mod:`pipeline.workflow.figures`)."""

    file: Path
    title: str
    groups: dict[str, SceneGroup]
    figure: dict[str, Any] = field(default_factory=dict)
