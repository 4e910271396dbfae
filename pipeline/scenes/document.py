"""A scenario file's top level: its keys checked (``extends``, ``title``, ``figure``,
``defaults``, ``scenes``) and its ``extends`` chain followed (cycles refused), into a
:class:`Document` whose defaults are the merged defaults of the whole chain.  A file that another
extends and that is no scenario file (it may be any file: ``extends: /etc/passwd``) is refused
at the ``extends`` line, quoting nothing of it."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pipeline.scenes.issues import HIDDEN, MISSING, Issue, ScenarioError
from pipeline.scenes.merge import deep_merge
from pipeline.scenes.reading import Unreadable, read_source
from pipeline.scenes.yaml_source import Located, parse_located, to_plain

TOP_KEYS = ("extends", "title", "figure", "defaults", "scenes")


@dataclass(frozen=True)
class Document:
    """A checked scenario document: title, effective defaults (extends applied), scenes."""

    title: str
    defaults: Located | None
    scenes: Located | None
    figure: dict[str, Any] = field(default_factory=dict)


def _read(text: str, path: Path, file: str, seen: tuple[Path, ...], ext: Located, by: str) -> Document:
    """Check the text of a file that another one extends (``ext``, written in file ``by``).  A
    file that does not parse as a scenario file is refused at the ``extends`` line, quoting
    nothing of it (it may be any file: ``extends: /etc/passwd``)."""
    try:
        root = parse_located(text, file)
    except ScenarioError as exc:
        raise _not_a_scenario(ext, by, f"it is not valid YAML (line {exc.line or '?'})") from None
    if not _is_scenario(root):
        raise _not_a_scenario(ext, by, "it is not a YAML mapping with keys " + ", ".join(TOP_KEYS))
    return check_document(root, file, path.parent, seen, require_scenes=False)


def _is_scenario(root: Located | None) -> bool:
    """Whether a parsed document looks like a scenario file: a mapping with a top-level key."""
    return root is not None and isinstance(root.value, dict) and any(k in root.value for k in TOP_KEYS)


def _not_a_scenario(ext: Located, by: str, why: str) -> ScenarioError:
    return ScenarioError.single(
        by,
        "extends",
        ext.value,
        f"must name a scenario file; {why} (its contents are not shown)",
        ext.line,
    )


def check_document(
    root: Located | None, file: str, base_dir: Path, seen: tuple[Path, ...], require_scenes: bool
) -> Document:
    """Check the top level of a parsed scenario document, following ``extends``.  A document
    that is not a mapping with one of :data:`TOP_KEYS` is refused without quoting it."""
    if not _is_scenario(root):
        raise ScenarioError.single(
            file,
            "",
            HIDDEN,
            "the file must be a mapping with keys: " + ", ".join(TOP_KEYS) + " (its contents are not shown)",
            root.line if root else 1,
        )
    assert root is not None
    top: dict[str, Located] = root.value
    issues = [
        Issue(file, key, to_plain(y), "unknown key; allowed keys are: " + ", ".join(TOP_KEYS), y.line)
        for key, y in top.items()
        if key not in TOP_KEYS
    ]
    title = top.get("title")
    if title is not None and title.value is not None and not isinstance(title.value, str):
        issues.append(Issue(file, "title", to_plain(title), "must be a string", title.line))
    figure = top.get("figure")
    if figure is not None and not isinstance(figure.value, dict):
        issues.append(Issue(file, "figure", to_plain(figure), "must be a mapping", figure.line))
    defaults = top.get("defaults")
    if defaults is not None and defaults.value is not None and not isinstance(defaults.value, dict):
        issues.append(
            Issue(file, "defaults", to_plain(defaults), "must be a mapping of scene fields", defaults.line)
        )
    scenes = top.get("scenes")
    if require_scenes:
        issues.extend(_check_scenes(scenes, file, root))
    if issues:
        raise ScenarioError(issues)
    own = defaults if defaults is not None and isinstance(defaults.value, dict) else None
    base = _extends(top.get("extends"), file, base_dir, seen)
    merged = own if base is None else base if own is None else deep_merge(base, own)
    text_title = title.value if title is not None and isinstance(title.value, str) else ""
    return Document(text_title, merged, scenes, to_plain(figure) if figure is not None else {})


def _check_scenes(scenes: Located | None, file: str, root: Located) -> list[Issue]:
    if scenes is None:
        return [Issue(file, "scenes", MISSING, "required; give a mapping of scene name -> scene", root.line)]
    if not isinstance(scenes.value, dict):
        return [
            Issue(file, "scenes", to_plain(scenes), "must be a mapping of scene name -> scene", scenes.line)
        ]
    return []


def _extends(ext: Located | None, file: str, base_dir: Path, seen: tuple[Path, ...]) -> Located | None:
    """The effective defaults of the file named by ``extends`` (None without extends)."""
    if ext is None or ext.value is None:
        return None
    if not isinstance(ext.value, str) or not ext.value:
        raise ScenarioError.single(
            file, "extends", to_plain(ext), "must be a file name (relative to this file)", ext.line
        )
    try:
        path = (base_dir / ext.value).resolve()
    except (OSError, ValueError, RuntimeError):
        path = base_dir / ext.value
    shown = str(base_dir / ext.value)
    if path in seen:
        cycle = " -> ".join(str(p.name) for p in (*seen[seen.index(path) :], path))
        raise ScenarioError.single(
            file,
            "extends",
            ext.value,
            f"extends cycle ({cycle}); a file may not extend itself, directly or through others",
            ext.line,
        )
    try:
        text = read_source(path)
    except Unreadable as exc:
        raise ScenarioError.single(
            file, "extends", ext.value, f"must name a readable scenario file; {path}: {exc}", ext.line
        ) from None
    return _read(text, path, shown, (*seen, path), ext, file).defaults
