"""Safe YAML reading with locations: every value comes back as a :class:`Located` that knows
the file and line it was written on, so that problems can point there.

Public API: :func:`parse_located` (text -> located value, None for an empty document),
:class:`Located` and :func:`to_plain` (located value -> plain dicts, lists and scalars).  Problems
are raised as :class:`~pipeline.scenes.issues.ScenarioError`, all of a document together.

YAML is read with libyaml's parser and composer (PyYAML's ``CSafeLoader``: a scenario file
composes in about a tenth of the pure-Python loader's time, and libyaml refuses nesting deeper
than 1000 levels) with PyYAML's safe resolver, changed to read ``1e-4`` as a float (its YAML 1.1
resolver wants a dot) and to keep dates and ``=`` as strings; the located values built from the
nodes refuse duplicate keys and any tag other than plain strings, numbers, booleans, null, lists
and mappings.  Merge keys (``<<: *a``) are honoured; an alias that refers to a value containing
it is refused, a document of more than :data:`MAX_WRITTEN_NODES` values as written is refused
before any is built, and one of more than :data:`MAX_NODES` values after alias expansion (an
"alias bomb") as soon as it has them.  Messages never quote the text of a line that is not valid
YAML (the file may be anything: a password file named by ``extends``).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

import yaml

from pipeline.scenes.issues import HIDDEN, Issue, Loc, ScenarioError, dotted

MAX_NODES = 200_000
"""The most values a document may hold, counted after alias expansion."""
MAX_WRITTEN_NODES = 50_000
"""The most values a document may have as written (counted while parsing; the largest paper
file has about 300, a sweep axis at most 10 000)."""

_TAG = "tag:yaml.org,2002:"
_SCALAR_TAGS = {_TAG + t for t in ("str", "int", "float", "bool", "null")}
_MERGE_TAG = _TAG + "merge"
_FLOAT_RE = re.compile(
    r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
    |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
    |[-+]?\.[0-9][0-9_]*(?:[eE][-+]?[0-9]+)?
    |[-+]?[0-9][0-9_]*(?::[0-5]?[0-9])+\.[0-9_]*
    |[-+]?\.(?:inf|Inf|INF)
    |\.(?:nan|NaN|NAN))$""",
    re.VERBOSE,
)


class _TooManyNodes(Exception):
    """A document of more than :data:`MAX_WRITTEN_NODES` nodes as written (:func:`_written`)."""

    def __init__(self, line: int) -> None:
        super().__init__(line)
        self.line = line


class _Loader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):  # type: ignore[misc]
    """libyaml's safe loader (PyYAML's pure-Python one where PyYAML was built without libyaml:
    the same values, slower) with the float fix (``1e-4`` is a float) and no date or ``=``
    resolution (:func:`_implicit_resolvers`)."""


def _written(root: yaml.Node) -> None:
    """Raise :class:`_TooManyNodes` (at the line of the first node past the limit, in document
    order) when the document holds more than :data:`MAX_WRITTEN_NODES` nodes as written: each
    node once, an alias's target not again."""
    seen: set[int] = set()
    stack = [root]
    while stack:
        node = stack.pop()
        if id(node) in seen:
            continue
        seen.add(id(node))
        if len(seen) > MAX_WRITTEN_NODES:
            raise _TooManyNodes(_line(node))
        if isinstance(node, yaml.MappingNode):  # children pushed last first: document order
            stack.extend(n for pair in reversed(node.value) for n in reversed(pair))
        elif isinstance(node, yaml.SequenceNode):
            stack.extend(reversed(node.value))


def _implicit_resolvers() -> dict[str, list[tuple[str, re.Pattern[str]]]]:
    """SafeLoader's implicit resolvers, float regex replaced, timestamp and value dropped."""
    dropped = {_TAG + "float", _TAG + "timestamp", _TAG + "value"}
    out = {
        ch: [(tag, rx) for tag, rx in pairs if tag not in dropped]
        for ch, pairs in yaml.SafeLoader.yaml_implicit_resolvers.items()
    }
    for ch in "-+0123456789.":
        out.setdefault(ch, []).append((_TAG + "float", _FLOAT_RE))
    return out


_Loader.yaml_implicit_resolvers = _implicit_resolvers()


@dataclass(frozen=True)
class Located:
    """A YAML value and where it was written: ``value`` is a scalar, ``dict[str, Located]`` or
    ``list[Located]``; ``line`` is the line of its key (or list item)."""

    value: Any
    file: str
    line: int


def to_plain(y: Located | None) -> Any:
    """The plain Python value (dicts, lists, scalars) of a located value."""
    if y is None:
        return None
    if isinstance(y.value, dict):
        return {k: to_plain(v) for k, v in y.value.items()}
    if isinstance(y.value, list):
        return [to_plain(v) for v in y.value]
    return y.value


def _line(node: yaml.Node) -> int:
    return node.start_mark.line + 1


def _tag_name(tag: str) -> str:
    return "!!" + tag[len(_TAG) :] if tag.startswith(_TAG) else tag


class _Builder:
    """Turns a composed YAML node tree into located values, collecting duplicate keys and
    refused tags as issues."""

    def __init__(self, loader: _Loader, file: str) -> None:
        self.loader = loader
        self.file = file
        self.issues: list[Issue] = []
        self.count = 0
        self.active: set[int] = set()

    def build(self, node: yaml.Node, path: Loc, line: int) -> Located:
        """The located value of ``node`` found at ``path``, its key on ``line``."""
        self.count += 1
        if self.count > MAX_NODES:
            raise ScenarioError.single(
                self.file,
                dotted(path),
                "...",
                f"document too large (more than {MAX_NODES} values after alias expansion)",
                line,
            )
        if id(node) in self.active:
            self._refuse(path, "*alias", "an alias may not refer to a value that contains it", line)
            return Located(None, self.file, line)
        self.active.add(id(node))
        try:
            if isinstance(node, yaml.MappingNode):
                return self._mapping(node, path, line)
            if isinstance(node, yaml.SequenceNode):
                return self._sequence(node, path, line)
            return self._scalar(node, path, line)
        finally:
            self.active.discard(id(node))

    def _refuse(self, path: Loc, value: Any, allowed: str, line: int) -> None:
        self.issues.append(Issue(self.file, dotted(path), value, allowed, line))

    def _tag_ok(self, node: yaml.Node, wanted: set[str], path: Loc) -> bool:
        if node.tag in wanted:
            return True
        self._refuse(
            path,
            _tag_name(node.tag),
            "YAML tags are not allowed; use plain strings, numbers, booleans, null, lists and mappings",
            _line(node),
        )
        return False

    def _scalar(self, node: yaml.ScalarNode, path: Loc, line: int) -> Located:
        if not self._tag_ok(node, _SCALAR_TAGS, path):
            return Located(None, self.file, line)
        try:
            value = self.loader.construct_object(node)
        except (yaml.YAMLError, ValueError, OverflowError):
            self._refuse(path, HIDDEN, f"not a valid {_tag_name(node.tag)} value", line)
            value = None
        return Located(value, self.file, line)

    def _sequence(self, node: yaml.SequenceNode, path: Loc, line: int) -> Located:
        if not self._tag_ok(node, {_TAG + "seq"}, path):
            return Located(None, self.file, line)
        items = [self.build(item, (*path, i), _line(item)) for i, item in enumerate(node.value)]
        return Located(items, self.file, line)

    def _mapping(self, node: yaml.MappingNode, path: Loc, line: int) -> Located:
        if not self._tag_ok(node, {_TAG + "map"}, path):
            return Located(None, self.file, line)
        out: dict[str, Located] = {}
        merged: dict[str, Located] = {}
        for knode, vnode in node.value:
            if knode.tag == _MERGE_TAG:
                self._merge_keys(merged, vnode, path)
                continue
            key = self._key(knode, path)
            if key is None:
                continue
            value = self.build(vnode, (*path, key), _line(knode))
            if key in out:
                self._refuse(
                    (*path, key),
                    to_plain(value),
                    f"duplicate key {key!r} (first given at line "
                    f"{out[key].line}); each key may appear only once",
                    _line(knode),
                )
                continue
            out[key] = value
        for key, value in merged.items():
            out.setdefault(key, value)
        return Located(out, self.file, line)

    def _key(self, knode: yaml.Node, path: Loc) -> str | None:
        if isinstance(knode, yaml.ScalarNode) and knode.tag in _SCALAR_TAGS:
            return str(knode.value)
        self._refuse(path, f"<{type(knode).__name__}>", "mapping keys must be plain strings", _line(knode))
        return None

    def _merge_keys(self, merged: dict[str, Located], vnode: yaml.Node, path: Loc) -> None:
        """YAML merge keys (``<<: *anchor``): earlier sources win, explicit keys win over all."""
        sources = vnode.value if isinstance(vnode, yaml.SequenceNode) else [vnode]
        for src in sources:
            y = self.build(src, path, _line(src))
            if not isinstance(y.value, dict):
                self._refuse(
                    (*path, "<<"),
                    to_plain(y),
                    "a merge key takes a mapping or a list of mappings",
                    _line(src),
                )
                continue
            for key, value in y.value.items():
                merged.setdefault(key, value)


def parse_located(text: str, file: str) -> Located | None:
    """Parse YAML ``text`` into a located value (None for an empty document); ``file`` names
    it in the values and in messages.  Raises :class:`ScenarioError` for a syntax error, or
    with every refused tag, duplicate key and self-containing alias found."""
    try:
        loader = _Loader(text)
    except yaml.YAMLError as exc:
        raise ScenarioError([_yaml_issue(exc, text, file)]) from None
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _written(node)
        builder = _Builder(loader, file)
        root = builder.build(node, (), _line(node))
    except yaml.YAMLError as exc:
        raise ScenarioError([_yaml_issue(exc, text, file)]) from None
    except _TooManyNodes as exc:
        raise ScenarioError.single(
            file, "", HIDDEN, f"document too large (more than {MAX_WRITTEN_NODES} values)", exc.line
        ) from None
    except RecursionError:
        raise ScenarioError.single(file, "", "...", "the document is nested too deeply", None) from None
    finally:
        loader.dispose()
    if builder.issues:
        raise ScenarioError(builder.issues)
    return root


def _yaml_issue(exc: yaml.YAMLError, text: str, file: str) -> Issue:
    """A YAML syntax (or reader) error as an issue pointing at its line (its text not shown)."""
    if isinstance(exc, yaml.MarkedYAMLError) and exc.problem_mark is not None:
        line = exc.problem_mark.line + 1
        problem = exc.problem or exc.context or "invalid YAML"
    elif isinstance(exc, yaml.reader.ReaderError):
        line = text.count("\n", 0, max(exc.position, 0)) + 1
        problem = (
            f"unacceptable character #x{exc.character:04x}"
            if isinstance(exc.character, int)
            else str(exc.reason)
        )
    else:
        line, problem = None, "invalid YAML"
    return Issue(file, "", HIDDEN, f"must be valid YAML: {problem}", line)
