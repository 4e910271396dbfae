"""Errors of a scenario file: :class:`Issue` (file, line, key path, value, what is allowed) and
:class:`ScenarioError` (one or more issues), with the key-path helpers the loader and the
messages share.  Nothing here reads YAML or knows the Scene schema."""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

Key = str | int
"""One component of a key path: a mapping key or a list index."""
Loc = tuple[Key, ...]
"""A key path, outermost key first."""


# --------------------------------------------------------------------------------------------
# Errors
# --------------------------------------------------------------------------------------------


class _Missing:
    """The value of a required key that is absent."""

    def __repr__(self) -> str:
        return "<missing>"

    def __reduce__(self) -> str:
        return "MISSING"  # unpickles as the module's singleton, so ``is MISSING`` still holds


MISSING: Any = _Missing()
"""``ScenarioError.value`` when a required key is absent."""


class _Hidden:
    """The value of an issue whose text must not be shown (it came from a file that is not a
    scenario file, or from a line that is not valid YAML)."""

    def __repr__(self) -> str:
        return "<not shown>"

    def __reduce__(self) -> str:
        return "HIDDEN"


HIDDEN: Any = _Hidden()
"""``Issue.value`` when the offending text is not quoted (it may be any file's contents)."""


@dataclass(frozen=True)
class Issue:
    """One problem: where it is (``file``, 1-based ``line`` or None, dotted ``path``), the
    offending ``value`` and what is ``allowed`` instead, in plain words."""

    file: str
    path: str
    value: Any
    allowed: str
    line: int | None = None

    def __str__(self) -> str:
        where = f"{self.file}:{self.line}" if self.line else self.file
        if self.value is MISSING:
            return f"{where}: {self.path}: missing; {self.allowed}"
        if self.value is HIDDEN:
            return f"{where}: {self.path + ': ' if self.path else ''}not allowed; {self.allowed}"
        subject = f"{self.path} = {show(self.value)}" if self.path else show(self.value)
        return f"{where}: {subject}: not allowed; {self.allowed}"


class ScenarioError(ValueError):
    """A scenario file that cannot be used.  ``file``, ``path``, ``value``, ``allowed`` and
    ``line`` describe the first problem; ``issues`` holds all of them."""

    def __init__(self, issues: Sequence[Issue]) -> None:
        if not issues:
            raise TypeError("ScenarioError needs at least one Issue")
        self.issues: tuple[Issue, ...] = tuple(issues)
        first = self.issues[0]
        self.file: str = first.file
        self.path: str = first.path
        self.value: Any = first.value
        self.allowed: str = first.allowed
        self.line: int | None = first.line
        super().__init__(_render(self.issues))

    @classmethod
    def single(cls, file: str, path: str, value: Any, allowed: str, line: int | None) -> ScenarioError:
        """A ScenarioError with a single issue."""
        return cls([Issue(file, path, value, allowed, line)])

    def __reduce__(self) -> tuple[Any, ...]:
        return (ScenarioError, (self.issues,))


def _render(issues: Sequence[Issue]) -> str:
    """One line for one issue; a summary line and one line per issue otherwise."""
    if len(issues) == 1:
        return str(issues[0])
    files = sorted({i.file for i in issues})
    head = f"{len(issues)} problems in {', '.join(files)}:"
    return "\n".join([head, *(f"  {i}" for i in issues)])


def show(value: Any, limit: int = 80) -> str:
    """A short repr of an offending value."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def dotted(path: Sequence[Key]) -> str:
    """A key path as written in messages and sweep axes: ``strikers.gaps.0``."""
    return ".".join(str(p) for p in path)


def parse_dotted(text: str) -> Loc:
    """The key path written as ``text`` (inverse of :func:`dotted`): all-digit parts are indices."""
    return tuple(int(c) if re.fullmatch(r"[0-9]+", c) else c for c in text.split("."))
