"""Scenario files: one YAML file per figure, read into groups of validated :class:`Scene` objects.

File format::

    extends: paper.yaml        # optional; relative to this file; its `defaults` go under ours
    title: "Fig. 4"            # optional free text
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

YAML is read with a ``SafeLoader`` subclass that refuses duplicate keys and any tag other than
plain strings, numbers, booleans, null, lists and mappings, reads ``1e-4`` as a float (PyYAML's
YAML 1.1 resolver wants a dot) and keeps dates and ``=`` as strings.
"""

from __future__ import annotations

import itertools
import math
import re
import types
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Annotated, Any, Literal, Union, get_args, get_origin

import numpy as np
import yaml
from pydantic import BaseModel, ValidationError

from pipeline.scene import Scene

TOP_KEYS = ("extends", "title", "defaults", "scenes")
AXIS_KEYS = ("dim", "path", "values", "linspace", "logspace")
AXIS_SOURCES = ("values", "linspace", "logspace")
RESERVED_DIMS = ("time", "contact", "grain", "peak", "member")
SCENE_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_-]*")
MAX_MEMBERS = 100_000
MAX_AXIS_POINTS = 10_000
MAX_NODES = 200_000

Key = str | int
Loc = tuple[Key, ...]


# --------------------------------------------------------------------------------------------
# Errors
# --------------------------------------------------------------------------------------------


class _Missing:
    """The value of a required key that is absent."""

    def __repr__(self) -> str:
        return "<missing>"


MISSING: Any = _Missing()
"""``ScenarioError.value`` when a required key is absent."""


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
        subject = f"{self.path} = {_show(self.value)}" if self.path else _show(self.value)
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

    def __reduce__(self) -> tuple[Any, ...]:
        return (ScenarioError, (self.issues,))


def _render(issues: Sequence[Issue]) -> str:
    """One line for one issue; a summary line and one line per issue otherwise."""
    if len(issues) == 1:
        return str(issues[0])
    files = sorted({i.file for i in issues})
    head = f"{len(issues)} problems in {', '.join(files)}:"
    return "\n".join([head, *(f"  {i}" for i in issues)])


def _error(file: str, path: str, value: Any, allowed: str, line: int | None) -> ScenarioError:
    """A ScenarioError with a single issue."""
    return ScenarioError([Issue(file, path, value, allowed, line)])


def _show(value: Any, limit: int = 80) -> str:
    """A short repr of an offending value."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _dotted(path: Sequence[Key]) -> str:
    return ".".join(str(p) for p in path)


# --------------------------------------------------------------------------------------------
# YAML reading: located values
# --------------------------------------------------------------------------------------------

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


class _Loader(yaml.SafeLoader):
    """SafeLoader with the float fix (``1e-4`` is a float) and no date or ``=`` resolution."""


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
class _Y:
    """A YAML value and where it was written: ``value`` is a scalar, ``dict[str, _Y]`` or
    ``list[_Y]``; ``line`` is the line of its key (or list item)."""

    value: Any
    file: str
    line: int


def _plain(y: _Y | None) -> Any:
    """The plain Python value (dicts, lists, scalars) of a located value."""
    if y is None:
        return None
    if isinstance(y.value, dict):
        return {k: _plain(v) for k, v in y.value.items()}
    if isinstance(y.value, list):
        return [_plain(v) for v in y.value]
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

    def build(self, node: yaml.Node, path: Loc, line: int) -> _Y:
        """The located value of ``node`` found at ``path``, its key on ``line``."""
        self.count += 1
        if self.count > MAX_NODES:
            raise _error(
                self.file,
                _dotted(path),
                "...",
                f"document too large (more than {MAX_NODES} values after alias expansion)",
                line,
            )
        if id(node) in self.active:
            self._refuse(path, "*alias", "an alias may not refer to a value that contains it", line)
            return _Y(None, self.file, line)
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
        self.issues.append(Issue(self.file, _dotted(path), value, allowed, line))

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

    def _scalar(self, node: yaml.ScalarNode, path: Loc, line: int) -> _Y:
        if not self._tag_ok(node, _SCALAR_TAGS, path):
            return _Y(None, self.file, line)
        try:
            value = self.loader.construct_object(node)
        except (yaml.YAMLError, ValueError, OverflowError) as exc:
            self._refuse(path, node.value, f"not a valid {_tag_name(node.tag)} value ({exc})", line)
            value = None
        return _Y(value, self.file, line)

    def _sequence(self, node: yaml.SequenceNode, path: Loc, line: int) -> _Y:
        if not self._tag_ok(node, {_TAG + "seq"}, path):
            return _Y(None, self.file, line)
        items = [self.build(item, (*path, i), _line(item)) for i, item in enumerate(node.value)]
        return _Y(items, self.file, line)

    def _mapping(self, node: yaml.MappingNode, path: Loc, line: int) -> _Y:
        if not self._tag_ok(node, {_TAG + "map"}, path):
            return _Y(None, self.file, line)
        out: dict[str, _Y] = {}
        merged: dict[str, _Y] = {}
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
                    _plain(value),
                    f"duplicate key {key!r} (first given at line "
                    f"{out[key].line}); each key may appear only once",
                    _line(knode),
                )
                continue
            out[key] = value
        for key, value in merged.items():
            out.setdefault(key, value)
        return _Y(out, self.file, line)

    def _key(self, knode: yaml.Node, path: Loc) -> str | None:
        if isinstance(knode, yaml.ScalarNode) and knode.tag in _SCALAR_TAGS:
            return str(knode.value)
        self._refuse(path, f"<{type(knode).__name__}>", "mapping keys must be plain strings", _line(knode))
        return None

    def _merge_keys(self, merged: dict[str, _Y], vnode: yaml.Node, path: Loc) -> None:
        """YAML merge keys (``<<: *anchor``): earlier sources win, explicit keys win over all."""
        sources = vnode.value if isinstance(vnode, yaml.SequenceNode) else [vnode]
        for src in sources:
            y = self.build(src, path, _line(src))
            if not isinstance(y.value, dict):
                self._refuse(
                    (*path, "<<"), _plain(y), "a merge key takes a mapping or a list of mappings", _line(src)
                )
                continue
            for key, value in y.value.items():
                merged.setdefault(key, value)


def _parse(text: str, file: str) -> _Y | None:
    """Parse YAML text into a located value (None for an empty document)."""
    try:
        loader = _Loader(text)
    except yaml.YAMLError as exc:
        raise ScenarioError([_yaml_issue(exc, text, file)]) from None
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        builder = _Builder(loader, file)
        root = builder.build(node, (), _line(node))
    except yaml.YAMLError as exc:
        raise ScenarioError([_yaml_issue(exc, text, file)]) from None
    except RecursionError:
        raise _error(file, "", "...", "the document is nested too deeply", None) from None
    finally:
        loader.dispose()
    if builder.issues:
        raise ScenarioError(builder.issues)
    return root


def _yaml_issue(exc: yaml.YAMLError, text: str, file: str) -> Issue:
    """A YAML syntax (or reader) error as an issue pointing at its line."""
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
        line, problem = None, str(exc)
    lines = text.splitlines()
    shown = lines[line - 1].strip() if line and line <= len(lines) else ""
    return Issue(file, "", shown, f"must be valid YAML: {problem}", line)


# --------------------------------------------------------------------------------------------
# The Scene schema: types at key paths
# --------------------------------------------------------------------------------------------


def _strip(tp: Any) -> Any:
    """Remove ``Annotated`` and ``Optional`` wrappers."""
    while True:
        if get_origin(tp) is Annotated:
            tp = get_args(tp)[0]
        elif _is_union(tp) and len(_branches(tp)) == 1:
            tp = _branches(tp)[0]
        else:
            return tp


def _is_union(tp: Any) -> bool:
    return get_origin(tp) in (Union, types.UnionType)


def _branches(tp: Any) -> list[Any]:
    return [a for a in get_args(tp) if a is not type(None)]


def _is_model(tp: Any) -> bool:
    return isinstance(tp, type) and issubclass(tp, BaseModel)


def _is_scalar(tp: Any) -> bool:
    """A single value (number, string, boolean or literal), or a union with such a branch."""
    tp = _strip(tp)
    if _is_union(tp):
        return any(_is_scalar(b) for b in _branches(tp))
    return get_origin(tp) is Literal or tp in (int, float, str, bool)


def _fields(model: type[BaseModel]) -> list[str]:
    """The keys a mapping for ``model`` may have (a scene body: no name, plus sweep)."""
    if model is Scene:
        return [f for f in Scene.model_fields if f != "name"] + ["sweep"]
    return list(model.model_fields)


def _child(tp: Any, comp: Key) -> Any | None:
    """The type found under key or index ``comp`` of a value of type ``tp`` (None: nothing)."""
    tp = _strip(tp)
    if _is_model(tp):
        field = tp.model_fields.get(comp) if isinstance(comp, str) else None
        return field.annotation if field is not None else None
    origin, args = get_origin(tp), get_args(tp)
    if origin in (list, tuple) and isinstance(comp, int) and comp >= 0:
        if origin is list or (len(args) == 2 and args[1] is Ellipsis):
            return args[0]
        return args[comp] if comp < len(args) else None
    if _is_union(tp):
        for branch in _branches(tp):
            found = _child(branch, comp)
            if found is not None:
                return found
    return None


def _branch(tp: Any, tag: Key) -> Any | None:
    """The branch of union ``tp`` that pydantic labels ``tag`` in an error location."""
    if not isinstance(tag, str):
        return None
    for branch in _branches(tp):
        b = _strip(branch)
        if _is_model(b):
            if tag == b.__name__ or tag.endswith((f" {b.__name__}]", f"[{b.__name__}]")):
                return branch
        elif get_origin(b) is Literal:
            if tag.startswith("literal["):
                return branch
        elif get_origin(b) is not None:
            if tag.startswith(f"{get_origin(b).__name__}["):
                return branch
        elif isinstance(b, type) and tag == b.__name__:
            return branch
    return None


_PLURAL = {int: "integers", float: "numbers", str: "strings", bool: "booleans"}


def _describe(tp: Any) -> str:
    """What a value of type ``tp`` looks like, in plain words ("a list of integers")."""
    tp = _strip(tp)
    if _is_union(tp):
        return " or ".join(_describe(b) for b in _branches(tp))
    if get_origin(tp) is Literal:
        return "one of " + ", ".join(repr(a) for a in get_args(tp))
    if _is_model(tp):
        return f"a mapping with keys: {', '.join(_fields(tp))}"
    origin, args = get_origin(tp), get_args(tp)
    if origin in (list, tuple):
        if origin is list or (len(args) == 2 and args[1] is Ellipsis):
            return f"a list of {_plural(args[0])}"
        return f"a list of {len(args)} {_plural(args[0])}"
    return {int: "an integer", float: "a number", str: "a string", bool: "true or false"}.get(tp, str(tp))


def _plural(tp: Any) -> str:
    tp = _strip(tp)
    if _is_model(tp):
        return f"mappings ({', '.join(_fields(tp))})"
    return _PLURAL.get(tp, "values")


def _target_problem(comps: Loc) -> str | None:
    """None when ``comps`` leads to a scalar field of Scene; otherwise why it does not."""
    if comps and comps[0] in ("name", "sweep"):
        return f"{comps[0]} cannot be swept; the path must lead to a scalar field of a scene"
    tp: Any = Scene
    walked: list[str] = []
    for comp in comps:
        nxt = _child(tp, comp)
        where = ".".join(walked) or "a scene"
        if nxt is None:
            return f"{where} has no {'entry' if isinstance(comp, int) else 'field'} {comp}; {_hint(tp)}"
        walked.append(str(comp))
        tp = nxt
    if not _is_scalar(tp):
        return (
            f"{'.'.join(walked)} is {_describe(tp)}, not a single value; the path must end at a scalar field"
        )
    return None


def _hint(tp: Any) -> str:
    tp = _strip(tp)
    if _is_model(tp):
        return "its fields are: " + ", ".join(_fields(tp))
    if get_origin(tp) in (list, tuple):
        return "it is a list; use an index 0, 1, ..."
    return f"it is {_describe(tp)}"


def _is_int_field(comps: Loc) -> bool:
    tp: Any = Scene
    for comp in comps:
        tp = _child(tp, comp) if tp is not None else None
    return tp is not None and _strip(tp) is int


# --------------------------------------------------------------------------------------------
# Pydantic errors -> issues
# --------------------------------------------------------------------------------------------

_MISMATCH = {
    "int_type",
    "int_parsing",
    "float_type",
    "float_parsing",
    "string_type",
    "bool_type",
    "bool_parsing",
    "list_type",
    "tuple_type",
    "model_type",
    "model_attributes_type",
    "dict_type",
    "literal_error",
    "none_required",
    "iterable_type",
    "is_instance_of",
}
_BOUNDS = {
    "greater_than": ("gt", ">"),
    "greater_than_equal": ("ge", ">="),
    "less_than": ("lt", "<"),
    "less_than_equal": ("le", "<="),
}
_PATH_PREFIX = re.compile(r"([A-Za-z_]\w*(?:\.\w+)*)(:?)\s")


@dataclass(frozen=True)
class _Err:
    """One pydantic error, its location cleaned of union branch labels."""

    loc: Loc
    union_at: int | None
    tag: Key | None
    type: str
    value: Any
    allowed: str


def _split_loc(loc: Sequence[Key]) -> tuple[Loc, int | None, Key | None, Any, Any]:
    """Strip union branch labels from a pydantic ``loc``.  Returns the clean location, where the
    first union sits in it and its branch label, the expected type at the location and the type
    of the value holding the last key."""
    tp: Any = Scene
    parent: Any = None
    clean: list[Key] = []
    union_at: int | None = None
    tag: Key | None = None
    for comp in loc:
        stripped = _strip(tp) if tp is not None else None
        if stripped is not None and _is_union(stripped) and _branch(stripped, comp) is not None:
            if union_at is None:
                union_at, tag = len(clean), comp
            tp = _branch(stripped, comp)
            continue
        parent = tp
        clean.append(comp)
        tp = _child(tp, comp) if tp is not None else None
    return tuple(clean), union_at, tag, tp, parent


def _phrase(etype: str, ctx: dict[str, Any], msg: str, tp: Any, parent: Any) -> str:
    """What is allowed, in plain words, for a pydantic error of type ``etype``."""
    if etype in _BOUNDS:
        key, op = _BOUNDS[etype]
        return f"must be {op} {_num(ctx.get(key))}"
    if etype == "extra_forbidden":
        keys = _fields(_strip(parent)) if _is_model(_strip(parent)) else []
        return "unknown key; allowed keys are: " + ", ".join(keys)
    if etype == "missing":
        return "required; give " + (_describe(tp) if tp is not None else "a value")
    if etype == "literal_error":
        return f"must be one of {ctx.get('expected', '')}"
    if etype in ("int_from_float", "int_parsing_size"):
        return "must be a whole number"
    if etype == "finite_number":
        return "must be a finite number"
    if etype == "too_short":
        return f"must have at least {ctx.get('min_length')} entries"
    if etype == "too_long":
        return f"must have at most {ctx.get('max_length')} entries"
    if etype in _MISMATCH and tp is not None:
        return "must be " + _describe(tp)
    if etype in ("value_error", "assertion_error") and "error" in ctx:
        return str(ctx["error"])
    return msg.replace("Input should be", "must be")


def _num(x: Any) -> str:
    if isinstance(x, float) and x.is_integer() and abs(x) < 1e15:
        return str(int(x))
    return str(x)


def _to_err(raw: dict[str, Any], data: Any) -> _Err:
    """A pydantic error dict as an :class:`_Err` (model-level messages naming a path are
    moved to that path)."""
    loc, union_at, tag, tp, parent = _split_loc(raw["loc"])
    etype, ctx = raw["type"], raw.get("ctx") or {}
    allowed = _phrase(etype, ctx, raw.get("msg", ""), tp, parent)
    value = MISSING if etype == "missing" else raw.get("input")
    if etype in ("value_error", "assertion_error"):
        loc, value, allowed = _refine(loc, value, allowed, data)
    return _Err(loc, union_at, tag, etype, value, allowed)


def _refine(loc: Loc, value: Any, allowed: str, data: Any) -> tuple[Loc, Any, str]:
    """A validator message that starts with a key path existing under ``loc`` ("gaps has ...",
    "record.peaks.contacts: ...") is about that path: point there, drop a ``path:`` prefix."""
    m = _PATH_PREFIX.match(allowed)
    if m is None:
        return loc, value, allowed
    comps = tuple(_comp(c) for c in m.group(1).split("."))
    found, sub = _lookup(_lookup(data, loc)[1], comps)
    if not found:
        return loc, value, allowed
    if m.group(2):
        allowed = allowed[m.end() :]
    return (*loc, *comps), sub, allowed


def _lookup(data: Any, comps: Sequence[Key]) -> tuple[bool, Any]:
    """(found, value) of the key path ``comps`` in plain data."""
    for comp in comps:
        if not _has(data, comp):
            return False, None
        data = data[comp]
    return True, data


def _has(container: Any, comp: Key) -> bool:
    """Whether ``container[comp]`` exists (a dict key or a list index)."""
    if isinstance(container, dict):
        return comp in container
    return isinstance(container, list) and isinstance(comp, int) and 0 <= comp < len(container)


def _comp(text: str) -> Key:
    return int(text) if re.fullmatch(r"[0-9]+", text) else text


def _pick_unions(errs: list[_Err]) -> list[_Err]:
    """Keep the errors of the most relevant branch of each union (the branch the value looks
    like); when the value fits no branch, one error saying what the union accepts."""
    out: list[_Err] = []
    groups: dict[Loc, list[_Err]] = {}
    for e in errs:
        if e.union_at is None:
            out.append(e)
        else:
            groups.setdefault(e.loc[: e.union_at], []).append(e)
    for where, group in groups.items():
        by_tag: dict[Key | None, list[_Err]] = {}
        for e in group:
            by_tag.setdefault(e.tag, []).append(e)
        fitting = [
            es
            for es in by_tag.values()
            if any(len(e.loc) > len(where) or e.type not in _MISMATCH for e in es)
        ]
        if fitting:
            out.extend(max(fitting, key=lambda es: max(len(e.loc) for e in es)))
        else:
            tp = _split_loc(where)[3]
            out.append(replace(group[0], loc=where, union_at=None, allowed="must be " + _describe(tp)))
    return out


def _origin(y: _Y, loc: Loc) -> tuple[str, int]:
    """File and line of the deepest key of ``loc`` present in the located value ``y``."""
    best = (y.file, y.line)
    for comp in loc:
        if not _has(y.value, comp):
            break
        y = y.value[comp]
        best = (y.file, y.line)
    return best


def _validate(label: str, y: _Y) -> tuple[Scene | None, list[Issue]]:
    """Validate the located scene body ``y`` as a Scene named ``label``."""
    data = _plain(y)
    try:
        return Scene.model_validate({**data, "name": label}), []
    except ValidationError as exc:
        errs = _pick_unions([_to_err(raw, data) for raw in exc.errors()])
    issues = []
    for e in errs:
        file, line = _origin(y, e.loc)
        issues.append(Issue(file, _dotted(("scenes", label, *e.loc)), e.value, e.allowed, line))
    return None, issues


# --------------------------------------------------------------------------------------------
# Merging and setting located values
# --------------------------------------------------------------------------------------------


ALTERNATIVES = (frozenset({"dt", "dt_natural"}),)
"""Keys that say the same thing in two ways: a layer that sets one of them drops the others it
inherits (a scene's ``method: {dt: 1.0e-4}`` overrides the defaults' ``dt_natural``)."""


def _merge(base: _Y | None, over: _Y) -> _Y:
    """Deep merge: mappings key by key (see :data:`ALTERNATIVES`), anything else from ``over``."""
    if base is None or not isinstance(base.value, dict) or not isinstance(over.value, dict):
        return over
    out = dict(base.value)
    for group in ALTERNATIVES:
        if group & over.value.keys():
            for key in group - over.value.keys():
                out.pop(key, None)
    for key, value in over.value.items():
        out[key] = _merge(out.get(key), value)
    return _Y(out, over.file, over.line)


class _PathError(Exception):
    """A sweep path that cannot be set in a scene body (``axis``: the axis, once known)."""

    axis: Any = None


def _put(y: _Y | None, comps: Loc, leaf: _Y, walked: Loc = ()) -> _Y:
    """A copy of ``y`` with ``leaf`` at ``comps``: missing mappings are created, a list too
    short for a final index is filled with 0.0."""
    if not comps:
        return leaf
    head, rest = comps[0], comps[1:]
    here = (*walked, head)
    current = None if y is None else y.value
    where = (y.file, y.line) if y is not None else (leaf.file, leaf.line)
    if isinstance(head, int):
        if current is not None and not isinstance(current, list):
            raise _PathError(f"{_dotted(walked)} is {_show(_plain(y))}, not a list")
        items = list(current or [])
        if head >= len(items) and rest:
            raise _PathError(f"{_dotted(walked)} has no entry {head}")
        items.extend(_Y(0.0, leaf.file, leaf.line) for _ in range(head + 1 - len(items)))
        items[head] = _put(items[head], rest, leaf, here)
        return _Y(items, *where)
    if current is not None and not isinstance(current, dict):
        raise _PathError(f"{_dotted(walked)} is {_show(_plain(y))}, not a mapping")
    out = dict(current or {})
    out[head] = _put(out.get(head), rest, leaf, here)
    return _Y(out, *where)


def _pad_gaps(y: _Y) -> _Y:
    """Fill ``strikers.gaps`` with 0.0 up to ``strikers.count - 1`` entries."""
    strikers = y.value.get("strikers")
    if strikers is None or not isinstance(strikers.value, dict):
        return y
    count = _plain(strikers.value.get("count")) if "count" in strikers.value else 1
    gaps = strikers.value.get("gaps")
    if (
        not isinstance(count, int)
        or isinstance(count, bool)
        or gaps is None
        or not isinstance(gaps.value, list)
    ):
        return y
    missing = min(count - 1, MAX_AXIS_POINTS) - len(gaps.value)
    if missing <= 0:
        return y
    last = gaps.value[-1] if gaps.value else gaps
    padded = _Y([*gaps.value, *(_Y(0.0, last.file, last.line) for _ in range(missing))], gaps.file, gaps.line)
    return _put(y, ("strikers", "gaps"), padded)


# --------------------------------------------------------------------------------------------
# Sweeps
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Axis:
    """One parsed sweep axis."""

    dim: str
    comps: Loc
    values: list[Any]
    file: str
    line: int
    index: int


def _parse_axes(sweep: _Y, prefix: str) -> tuple[list[_Axis], list[Issue]]:
    """Parse a ``sweep`` list into axes; issues for anything malformed."""
    if sweep.value is None or sweep.value == []:
        return [], []
    if not isinstance(sweep.value, list):
        return [], [
            Issue(
                sweep.file,
                f"{prefix}.sweep",
                _plain(sweep),
                "must be a list of axes {dim, path, values | linspace | logspace}",
                sweep.line,
            )
        ]
    axes: list[_Axis] = []
    issues: list[Issue] = []
    for i, item in enumerate(sweep.value):
        axis = _parse_axis(item, i, f"{prefix}.sweep.{i}", issues)
        if axis is not None:
            axes.append(axis)
    issues.extend(_check_axes(axes, prefix))
    return axes, issues


def _parse_axis(item: _Y, index: int, where: str, issues: list[Issue]) -> _Axis | None:
    """One axis mapping; appends its problems to ``issues``."""

    def bad(key: str, value: Any, allowed: str, y: _Y = item) -> None:
        issues.append(Issue(y.file, f"{where}.{key}" if key else where, value, allowed, y.line))

    if not isinstance(item.value, dict):
        bad("", _plain(item), "an axis must be a mapping {dim, path, values | linspace | logspace}")
        return None
    body: dict[str, _Y] = item.value
    n0 = len(issues)
    for key, value in body.items():
        if key not in AXIS_KEYS:
            bad(key, _plain(value), "unknown key; allowed keys are: " + ", ".join(AXIS_KEYS), value)
    dim = _axis_dim(body, bad)
    comps = _axis_path(body, bad)
    sources = [k for k in AXIS_SOURCES if k in body]
    if len(sources) != 1:
        bad(
            sources[1] if sources else "values",
            {k: _plain(body[k]) for k in sources} if sources else MISSING,
            "give exactly one of values, linspace, logspace",
            body[sources[1]] if len(sources) > 1 else item,
        )
        return None
    values = _axis_values(sources[0], body[sources[0]], bad)
    if len(issues) > n0 or dim is None or comps is None or values is None:
        return None
    if _is_int_field(comps):
        values = [int(v) if isinstance(v, float) and v.is_integer() else v for v in values]
    return _Axis(dim, comps, values, item.file, item.line, index)


def _axis_dim(body: dict[str, _Y], bad: Any) -> str | None:
    y = body.get("dim")
    if y is None:
        bad("dim", MISSING, "required; give a dimension name (an identifier)")
        return None
    dim = y.value
    if not isinstance(dim, str) or not dim.isidentifier():
        bad("dim", dim, "must be an identifier (letters, digits, _)", y)
        return None
    if dim in RESERVED_DIMS:
        bad("dim", dim, "clashes with a physics dimension; do not use " + ", ".join(RESERVED_DIMS), y)
        return None
    return dim


def _axis_path(body: dict[str, _Y], bad: Any) -> Loc | None:
    y = body.get("path")
    if y is None:
        bad("path", MISSING, "required; give a dotted path to a scene field, e.g. strikers.gaps.0")
        return None
    if not isinstance(y.value, str) or not y.value:
        bad("path", y.value, "must be a dotted path to a scene field, e.g. strikers.gaps.0", y)
        return None
    comps = tuple(_comp(c) for c in y.value.split("."))
    problem = _target_problem(comps)
    if problem is not None:
        bad("path", y.value, problem, y)
        return None
    return comps


def _axis_values(source: str, y: _Y, bad: Any) -> list[Any] | None:
    """The coordinate values of an axis from ``values``, ``linspace`` or ``logspace``."""
    raw = _plain(y)
    if source == "values":
        ok = (
            isinstance(raw, list)
            and 0 < len(raw) <= MAX_AXIS_POINTS
            and all(isinstance(v, int | float | str) for v in raw)
        )
        if not ok:
            bad(
                source,
                raw,
                f"must be a non-empty list (at most {MAX_AXIS_POINTS}) of numbers, strings or booleans",
                y,
            )
            return None
        return raw
    spec = _space_spec(raw)
    if spec is None:
        bad(
            source,
            raw,
            f"must be [start, stop, num]: two finite numbers and an integer 1..{MAX_AXIS_POINTS}",
            y,
        )
        return None
    points = [float(x) for x in np.linspace(spec[0], spec[1], spec[2])]
    if source == "linspace":
        return points
    try:
        values = [10.0**x for x in points]
    except OverflowError:
        values = [math.inf]
    if not all(math.isfinite(v) for v in values):
        bad(source, raw, "10**start and 10**stop must be finite numbers", y)
        return None
    return values


def _space_spec(raw: Any) -> tuple[float, float, int] | None:
    """(start, stop, num) of a ``[start, stop, num]`` list, None when malformed."""
    if not isinstance(raw, list) or len(raw) != 3:
        return None
    start, stop, num = raw
    if any(isinstance(v, bool) or not isinstance(v, int | float) for v in (start, stop)):
        return None
    if isinstance(num, bool) or not isinstance(num, int) or not 1 <= num <= MAX_AXIS_POINTS:
        return None
    try:
        a, b = float(start), float(stop)
    except OverflowError:
        return None
    return (a, b, num) if math.isfinite(a) and math.isfinite(b) else None


def _check_axes(axes: list[_Axis], prefix: str) -> list[Issue]:
    """Zipped axes must match in length, a path may be swept once, coordinates must differ."""
    issues: list[Issue] = []
    first: dict[str, _Axis] = {}
    paths: dict[Loc, _Axis] = {}
    for ax in axes:
        where = f"{prefix}.sweep.{ax.index}"
        lead = first.setdefault(ax.dim, ax)
        if len(ax.values) != len(lead.values):
            issues.append(
                Issue(
                    ax.file,
                    where,
                    len(ax.values),
                    f"axes of dim {ax.dim!r} are zipped and must "
                    f"have equal lengths; sweep.{lead.index} has {len(lead.values)} values",
                    ax.line,
                )
            )
        if ax.comps in paths:
            issues.append(
                Issue(
                    ax.file,
                    f"{where}.path",
                    _dotted(ax.comps),
                    f"this path is already swept by sweep.{paths[ax.comps].index}",
                    ax.line,
                )
            )
        paths.setdefault(ax.comps, ax)
        if ax is lead and len({_fmt(v) for v in ax.values}) != len(ax.values):
            issues.append(
                Issue(
                    ax.file,
                    where,
                    ax.values,
                    "coordinate values must be distinct (they name the members)",
                    ax.line,
                )
            )
    return issues


def _fmt(v: Any) -> str:
    """A coordinate value as written in member names."""
    if isinstance(v, float):
        text = format(v, ".12g")
        return text + ".0" if re.fullmatch(r"-?[0-9]+", text) else text
    return str(v)


# --------------------------------------------------------------------------------------------
# Public results
# --------------------------------------------------------------------------------------------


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
    """A loaded scenario file: its title and scene groups in file order."""

    file: Path
    title: str
    groups: dict[str, SceneGroup]


# --------------------------------------------------------------------------------------------
# Groups
# --------------------------------------------------------------------------------------------


def _group(name: str, body: _Y, defaults: _Y | None) -> tuple[SceneGroup | None, list[Issue]]:
    """Build and validate one scene group."""
    where = f"scenes.{name}"
    if not SCENE_NAME.fullmatch(name):
        return None, [
            Issue(
                body.file,
                where,
                name,
                "a scene name must be letters, digits, _ and - (not starting with -)",
                body.line,
            )
        ]
    if not isinstance(body.value, dict):
        return None, [
            Issue(
                body.file,
                where,
                _plain(body),
                "a scene must be a mapping with keys: " + ", ".join(_fields(Scene)),
                body.line,
            )
        ]
    merged = _merge(defaults, body)
    fields = dict(merged.value)
    if "name" in fields:
        y = fields["name"]
        return None, [
            Issue(
                y.file,
                f"{where}.name",
                _plain(y),
                "unknown key; a scene's name is its key under scenes",
                y.line,
            )
        ]
    sweep = fields.pop("sweep", None)
    merged = _Y(fields, merged.file, merged.line)
    base, base_issues = _validate(name, merged)
    axes, issues = _parse_axes(sweep, where) if sweep is not None else ([], [])
    if issues:
        return None, issues
    if not axes:
        return (SceneGroup(name, {}, [Member({}, base)], base) if base else None), base_issues
    return _sweep_group(name, merged, axes, base, base_issues)


def _sweep_group(
    name: str, merged: _Y, axes: list[_Axis], base: Scene | None, base_issues: list[Issue]
) -> tuple[SceneGroup | None, list[Issue]]:
    """The members of a swept scene: zipped within a dim, crossed across dims."""
    by_dim: dict[str, list[_Axis]] = {}
    for ax in axes:
        by_dim.setdefault(ax.dim, []).append(ax)
    dims = {d: list(group[0].values) for d, group in by_dim.items()}
    total = math.prod(len(v) for v in dims.values())
    if total > MAX_MEMBERS:
        ax = axes[0]
        return None, [
            Issue(ax.file, f"scenes.{name}.sweep", total, f"too many members; at most {MAX_MEMBERS}", ax.line)
        ]
    members: list[Member] = []
    issues = _Dedup(name, base_issues, total)
    for idx in itertools.product(*(range(len(v)) for v in dims.values())):
        coords = {d: dims[d][i] for d, i in zip(dims, idx, strict=True)}
        label = f"{name}[{','.join(f'{d}={_fmt(v)}' for d, v in coords.items())}]"
        try:
            y = _member_body(merged, by_dim, dict(zip(dims, idx, strict=True)), axes)
        except _PathError as exc:  # the body's structure, the same for every member
            ax = exc.axis
            where = f"scenes.{name}.sweep.{ax.index}.path"
            return None, [Issue(ax.file, where, _dotted(ax.comps), f"cannot be set: {exc}", ax.line)]
        scene, errs = _validate(label, y)
        for issue in errs:
            issues.add(label, issue)
        if scene is not None:
            members.append(Member(coords, scene))
    if issues.items:
        return None, issues.result()
    return SceneGroup(name, dims, members, base), []


def _member_body(merged: _Y, by_dim: dict[str, list[_Axis]], idx: dict[str, int], axes: list[_Axis]) -> _Y:
    """The scene body of one member: every axis value set at its path."""
    y = merged
    for dim, group in by_dim.items():
        for ax in group:
            try:
                y = _put(y, ax.comps, _Y(ax.values[idx[dim]], ax.file, ax.line))
            except _PathError as exc:
                exc.axis = ax
                raise
    if any(ax.comps[:2] == ("strikers", "gaps") for ax in axes):
        y = _pad_gaps(y)
    return y


class _Dedup:
    """Member issues, each distinct problem once.  A problem every member shares with the
    unswept scene is the scene's own and keeps the scene's path; others name their first
    member and say how many more members have them."""

    def __init__(self, name: str, base_issues: list[Issue], total: int) -> None:
        self.name = name
        self.total = total
        self.base = {self._key(i.path, i): i for i in base_issues}
        self.items: dict[tuple[str, str, str], Issue] = {}
        self.counts: dict[tuple[str, str, str], int] = {}

    @staticmethod
    def _key(path: str, issue: Issue) -> tuple[str, str, str]:
        return (path, issue.allowed, repr(issue.value))

    def add(self, label: str, issue: Issue) -> None:
        """Record an issue of the member named ``label``."""
        key = self._key(issue.path.replace(f"scenes.{label}", f"scenes.{self.name}", 1), issue)
        self.items.setdefault(key, issue)
        self.counts[key] = self.counts.get(key, 0) + 1

    def result(self) -> list[Issue]:
        """The distinct issues, in the order first seen."""
        out = []
        for key, issue in self.items.items():
            more = self.counts[key] - 1
            if self.counts[key] == self.total and key in self.base:
                out.append(self.base[key])
            elif more:
                out.append(
                    replace(
                        issue, allowed=f"{issue.allowed} (and {more} more member{'s' if more > 1 else ''})"
                    )
                )
            else:
                out.append(issue)
        return out


# --------------------------------------------------------------------------------------------
# Files
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Doc:
    """A checked scenario document: title, effective defaults (extends applied), scenes."""

    title: str
    defaults: _Y | None
    scenes: _Y | None


def _read(path: Path, file: str, seen: tuple[Path, ...]) -> _Doc:
    """Read and check a file that another one extends."""
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise _error(file, "", file, f"must be a readable UTF-8 file ({exc})", None) from None
    return _document(text, file, path.parent, seen, require_scenes=False)


def _document(text: str, file: str, base_dir: Path, seen: tuple[Path, ...], require_scenes: bool) -> _Doc:
    """Parse and check the top level of a scenario document, following ``extends``."""
    root = _parse(text, file)
    if root is None or not isinstance(root.value, dict):
        raise _error(
            file,
            "",
            _plain(root),
            "the file must be a mapping with keys: " + ", ".join(TOP_KEYS),
            root.line if root else 1,
        )
    top: dict[str, _Y] = root.value
    issues = [
        Issue(file, key, _plain(y), "unknown key; allowed keys are: " + ", ".join(TOP_KEYS), y.line)
        for key, y in top.items()
        if key not in TOP_KEYS
    ]
    title = top.get("title")
    if title is not None and title.value is not None and not isinstance(title.value, str):
        issues.append(Issue(file, "title", title.value, "must be a string", title.line))
    defaults = top.get("defaults")
    if defaults is not None and defaults.value is not None and not isinstance(defaults.value, dict):
        issues.append(
            Issue(file, "defaults", _plain(defaults), "must be a mapping of scene fields", defaults.line)
        )
    scenes = top.get("scenes")
    if require_scenes:
        issues.extend(_check_scenes(scenes, file, root))
    if issues:
        raise ScenarioError(issues)
    own = defaults if defaults is not None and isinstance(defaults.value, dict) else None
    base = _extends(top.get("extends"), file, base_dir, seen)
    merged = own if base is None else base if own is None else _merge(base, own)
    text_title = title.value if title is not None and isinstance(title.value, str) else ""
    return _Doc(text_title, merged, scenes)


def _check_scenes(scenes: _Y | None, file: str, root: _Y) -> list[Issue]:
    if scenes is None:
        return [Issue(file, "scenes", MISSING, "required; give a mapping of scene name -> scene", root.line)]
    if not isinstance(scenes.value, dict):
        return [
            Issue(file, "scenes", _plain(scenes), "must be a mapping of scene name -> scene", scenes.line)
        ]
    return []


def _extends(ext: _Y | None, file: str, base_dir: Path, seen: tuple[Path, ...]) -> _Y | None:
    """The effective defaults of the file named by ``extends`` (None without extends)."""
    if ext is None or ext.value is None:
        return None
    if not isinstance(ext.value, str) or not ext.value:
        raise _error(file, "extends", ext.value, "must be a file name (relative to this file)", ext.line)
    try:
        path = (base_dir / ext.value).resolve()
        exists = path.is_file()
    except (OSError, ValueError):
        path, exists = base_dir / ext.value, False
    shown = str(base_dir / ext.value)
    if path in seen:
        cycle = " -> ".join(str(p.name) for p in (*seen[seen.index(path) :], path))
        raise _error(
            file,
            "extends",
            ext.value,
            f"extends cycle ({cycle}); a file may not extend itself, directly or through others",
            ext.line,
        )
    if not exists:
        raise _error(
            file, "extends", ext.value, f"must name an existing file; {path} does not exist", ext.line
        )
    return _read(path, shown, (*seen, path)).defaults


def _scenario(doc: _Doc, file: Path) -> Scenario:
    """Build all scene groups of a checked document; raise all their issues together."""
    groups: dict[str, SceneGroup] = {}
    issues: list[Issue] = []
    assert doc.scenes is not None
    for name, body in doc.scenes.value.items():
        group, errs = _group(name, body, doc.defaults)
        issues.extend(errs)
        if group is not None:
            groups[name] = group
    if issues:
        raise ScenarioError(issues)
    return Scenario(file, doc.title, groups)


def load_scenario(path: str | Path) -> Scenario:
    """Load a scenario file (see the module docstring); raise :class:`ScenarioError`."""
    path = Path(path)
    file = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise _error(file, "", file, f"must be a readable UTF-8 file ({exc})", None) from None
    doc = _document(text, file, path.parent, (path.resolve(),), require_scenes=True)
    return _scenario(doc, path)


def load_scenario_text(text: str, file: str = "<string>", base_dir: Path | None = None) -> Scenario:
    """Load a scenario from YAML text; ``file`` names it in messages, ``extends`` is relative to
    ``base_dir`` (default: the current directory)."""
    base = Path(base_dir) if base_dir is not None else Path(".")
    doc = _document(text, file, base, (), require_scenes=True)
    return _scenario(doc, Path(file))
