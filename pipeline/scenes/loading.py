"""Scenario files: one YAML file per figure, read into groups of validated :class:`Scene` objects.

File format::

    extends: paper.yaml        # optional; relative to this file; its `defaults` go under ours
    title: "Fig. 4"            # optional free text (a figure's one title: its page heading)
    figure: {...}              # optional, not extended: what a figure module declares as data
    defaults: {...}            # optional; deep-merged under every scene of this file
    scenes:                    # required (may be {}); name -> scene body (Scene's fields but `name`)
      touching:
        chain: {grains: 50}
        ...
        sweep:                 # optional list of axes
          - {dim: gap, path: strikers.gaps.0, values: [0.0, 0.1]}
          - {dim: v0, path: strikers.velocity, logspace: [-4, 0, 9]}

Merging: mappings merge key by key, lists and scalars replace.  ``extends`` chains are followed
(cycles refused); only the ``defaults`` of an extended file are used.  Axes with the same ``dim``
are zipped, distinct dims are crossed in order of first appearance (members row-major).

Every problem is reported as a :class:`ScenarioError` naming file, line, dotted key path, the
offending value and what is allowed; all problems of a file are reported together.

This module composes the steps, each a module of its own: :mod:`~pipeline.scenes.reading`
(a file's text, hardened), :mod:`~pipeline.scenes.yaml_source` (safe YAML, located values),
:mod:`~pipeline.scenes.document` (the top level, ``extends``), :mod:`~pipeline.scenes.merge`,
:mod:`~pipeline.scenes.groups` (a scene and its members; :mod:`~pipeline.scenes.axes` parses the
sweep, :mod:`~pipeline.scenes.quick_members` builds members the fast way).  The results are
:mod:`pipeline.scenes.scenario`'s; errors are :mod:`pipeline.scenes.issues`' (pydantic's
translated by :mod:`pipeline.scenes.messages`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pipeline.scenes.document import Document, check_document
from pipeline.scenes.groups import build_group
from pipeline.scenes.issues import Issue, ScenarioError
from pipeline.scenes.reading import read_text
from pipeline.scenes.scenario import Scenario, SceneGroup
from pipeline.scenes.yaml_source import parse_located

__all__ = ["load_scenario", "load_scenario_text", "read_declarations"]


def _scenario(doc: Document, file: Path) -> Scenario:
    """Build all scene groups of a checked document; raise all their issues together."""
    groups: dict[str, SceneGroup] = {}
    issues: list[Issue] = []
    assert doc.scenes is not None
    for name, body in doc.scenes.value.items():
        group, errs = build_group(name, body, doc.defaults)
        issues.extend(errs)
        if group is not None:
            groups[name] = group
    if issues:
        raise ScenarioError(issues)
    return Scenario(file, doc.title, groups, doc.figure)


def load_scenario(path: str | Path) -> Scenario:
    """Load a scenario file (see the module docstring); raise :class:`ScenarioError`."""
    path = Path(path)
    file = str(path)
    root = parse_located(read_text(path, file), file)
    doc = check_document(root, file, path.parent, (path.resolve(),), require_scenes=True)
    return _scenario(doc, path)


def read_declarations(path: str | Path) -> tuple[str, dict[str, Any], bool]:
    """A scenario file's title, its ``figure`` block and whether it defines scenes, its top level
    checked but its scenes not built (what figure discovery reads); :class:`ScenarioError`."""
    path = Path(path)
    file = str(path)
    root = parse_located(read_text(path, file), file)
    doc = check_document(root, file, path.parent, (path.resolve(),), require_scenes=True)
    return doc.title, doc.figure, bool(doc.scenes is not None and doc.scenes.value)


def load_scenario_text(text: str, file: str = "<string>", base_dir: Path | None = None) -> Scenario:
    """Load a scenario from YAML text; ``file`` names it in messages, ``extends`` is relative to
    ``base_dir`` (default: the current directory)."""
    base = Path(base_dir) if base_dir is not None else Path(".")
    doc = check_document(parse_located(text, file), file, base, (), require_scenes=True)
    return _scenario(doc, Path(file))
