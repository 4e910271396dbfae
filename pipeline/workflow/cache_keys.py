"""Cache keys, and the files they name.  Keys come from the code that computes
(``pipeline.store.codehash``), found by reading it:

* a raw dataset: its resolved scene and the engine, ``pipeline.engine.simulate`` with every
  package module it imports (a scene run by another code: that code's module, ``PEER_CODE``);
* a derived dataset: the keys of its raw inputs, what the figure module's ``analyse`` and
  ``VARIABLES`` reach (top-level definitions and their imports), and the code that hands the
  raws over (``pipeline.workflow.combine``) and checks the result (``pipeline.store.variables``);
* a drawing: the derived dataset's key and what the module's ``plot`` reaches.

So editing one figure's analysis recomputes that figure's derived data; editing a kernel
recomputes the runs; editing a caption, the page, the report or the CLI recomputes nothing.
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any

from pydantic import BaseModel

from pipeline.scenes.model import Scene
from pipeline.scenes.scenario import Member, Scenario
from pipeline.store import codehash
from pipeline.store import netcdf as store
from pipeline.workflow import batches, timing
from pipeline.workflow.figures import ANALYSIS_ROOTS, DRAWING_ROOTS, Figure
from pipeline.workflow.paths import Paths

ENGINE = ("pipeline.engine.simulate",)
"""Where a raw dataset is computed; its key follows this module's import closure."""


PEER_CODE = {"lammps": "pipeline.peers.lammps"}
"""Where a raw dataset of a scene run by another code is computed (by integrator name)."""


HANDOVER = ("pipeline.workflow.combine", "pipeline.store.members", "pipeline.store.variables")
"""What stands between the raw datasets and a figure's analysis, and checks its result."""


# ----------------------------------------------------------------------------- raw runs


def engine_key(integrator: str | None = None) -> str:
    """Digest of the code that runs a scene: the engine's source (``ENGINE`` and its import
    closure), or, for another code's integrator, its module's (``PEER_CODE``)."""
    if integrator in PEER_CODE:
        return codehash.current_modules_digest((PEER_CODE[integrator],))
    return codehash.current_modules_digest(ENGINE)


def member_key(member: Member, engine: str | None = None) -> str:
    """Key of a member's raw dataset: its resolved scene and the engine's digest (``engine``,
    when the caller has it already for many members; ignored for another code's scene)."""
    integrator = member.scene.method.integrator
    if integrator in PEER_CODE:
        return store.scene_hash(scene_json(member), engine_key(integrator))
    return store.scene_hash(scene_json(member), engine or engine_key())


def member_keys(members: list[Member], engine: str | None = None, base: Scene | None = None) -> list[str]:
    """:func:`member_key` of each member, the same strings, computed by parts
    (:func:`member_texts`)."""
    return [k for k, _ in member_texts(members, engine, base)]


def member_texts(
    members: list[Member], engine: str | None = None, base: Scene | None = None
) -> list[tuple[str, str]]:
    """(:func:`member_key`, canonical JSON of :func:`scene_json`) of each member, computed by
    parts: a top-level part of a member's scene that *is* the ``base`` scene's (a sweep member
    shares the parts its axes do not touch with its group's base) is serialised once, the others
    per member.  The key is SHA-256 of the canonical JSON ``{"code": engine, "scene":
    scene_json}``, and canonical JSON of a mapping is its sorted items' canonical JSON joined,
    so joining the parts' canonical JSON gives the same text (``tests/test_sweep.py`` checks
    it)."""
    head = '{"code":' + store.canonical_json(engine or engine_key()) + ',"scene":'
    names = [(f, store.canonical_json(f) + ":") for f in sorted(Scene.model_fields) if f != "limits"]
    shared = (
        [(getattr(base, f), label + store.canonical_json(_dump(getattr(base, f)))) for f, label in names]
        if base
        else []
    )
    out = []
    for m in members:
        items = []
        for i, (name, label) in enumerate(names):
            value = getattr(m.scene, name)
            if shared and value is shared[i][0]:
                items.append(shared[i][1])
            else:
                items.append(label + store.canonical_json(_dump(value)))
        text = "{" + ",".join(items) + "}"
        out.append((hashlib.sha256((head + text + "}").encode("utf-8")).hexdigest(), text))
    return out


def _dump(value: Any) -> Any:
    """A scene part as ``Scene.model_dump(mode="json")`` gives it."""
    return value.model_dump(mode="json") if isinstance(value, BaseModel) else value


def scene_json(member: Member) -> dict:
    """The member's resolved scene as JSON, without its ``limits`` (which change nothing a run
    computes): its cache key and its provenance."""
    return member.scene.model_dump(mode="json", exclude={"limits"})


def member_path(
    scenario: Scenario, member: Member, paths: Paths, engine: str | None = None, key: str | None = None
) -> Path:
    """Where a single run's raw dataset is stored (``key``: its :func:`member_key`, when the
    caller has it)."""
    return store.dataset_path(
        paths.data, "raw", scenario.file.stem, member.scene.name, key or member_key(member, engine)
    )


def raw_folder(scenario: Scenario, paths: Paths) -> Path:
    """``data/raw/<scenario>``: where a scenario file's raw datasets are."""
    return store.dataset_path(paths.data, "raw", scenario.file.stem, "_", "0" * 12).parent


def batch_path(scenario: Scenario, batch: batches.Batch, paths: Paths, keys: list[str]) -> Path:
    """The batch file holding exactly the members of ``keys``."""
    return batches.batch_path(raw_folder(scenario, paths), batch, keys)


# ----------------------------------------------------------------------------- derived data, drawings


def analysis_key(figure: Figure) -> str:
    """Digest of the code behind a figure's derived dataset (see the module docstring)."""
    return codehash.digest(
        [
            ("analysis", codehash.current_definitions_digest(figure.source, ANALYSIS_ROOTS).encode()),
            ("handover", codehash.current_modules_digest(HANDOVER).encode()),
        ]
    )


def raw_keys(figure: Figure) -> list[str]:
    """The keys of a figure's runs, in group order."""
    engine = engine_key()
    return [k for g in figure.scenario.groups.values() for k in member_keys(g.members, engine, g.base)]


def derived_key(figure: Figure, runs: list[str] | None = None) -> str:
    """Key of a figure's derived dataset: its raw inputs' keys (its runs' -- ``runs``, its
    :func:`raw_keys` when the caller has them -- and its timings' where it has a timing stage),
    its name and :func:`analysis_key`."""
    runs = raw_keys(figure) if runs is None else runs
    keys = [*runs, *timing.input_keys(figure, runs)]
    return store.scene_hash({"inputs": keys, "figure": figure.name}, analysis_key(figure))


def derived_path(figure: Figure, paths: Paths, key: str | None = None) -> Path:
    """Where a figure's derived dataset is stored (``key``: its :func:`derived_key`, when the
    caller has it)."""
    key = key or derived_key(figure)
    return store.dataset_path(paths.data, "derived", figure.name, figure.name, key)


def drawing_key(figure: Figure, paths: Paths, derived: str | None = None) -> str:
    """What a figure's files depend on: its derived dataset (by key; ``derived``: its
    :func:`derived_key`, when the caller has it) and what ``plot`` reaches."""
    return store.scene_hash(
        {"derived": derived_path(figure, paths, derived).name},
        codehash.current_definitions_digest(figure.source, DRAWING_ROOTS),
    )
