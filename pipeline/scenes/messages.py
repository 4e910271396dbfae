"""What is wrong with a scenario file, in plain words: :class:`ScenarioError` and its
:class:`Issue` s, and the translation of pydantic ``ValidationError`` s of a :class:`Scene` into
issues.

An issue names the file, the 1-based line, the dotted key path (``scenes.<name>.chain.grains``;
list indices are numbers), the offending value (:data:`MISSING` for an absent required key) and
what is allowed instead.  Translating a ``ValidationError`` walks the Scene schema along each
error's location: union branch labels are stripped and the errors of the branch the value looks
like are kept, pydantic's messages become phrases such as "must be >= 1" or "must be a list of
numbers", a validator message that starts with a key path is moved to that path, and each issue
gets the file and line where the deepest key of its path was written.

The schema walk also answers, for sweep axes, whether a key path leads to a single value of a
scene (:func:`sweep_target_problem`) and whether that value is an integer (:func:`is_int_field`).
"""

from __future__ import annotations

import re
import types
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Annotated, Any, Literal, Union, get_args, get_origin

from pydantic import BaseModel, ValidationError

from pipeline.scenes.issues import MISSING, Issue, Key, Loc, dotted, parse_dotted
from pipeline.scenes.model import Scene
from pipeline.scenes.yaml_source import Located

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


def allowed_keys(model: type[BaseModel]) -> list[str]:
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
        elif isinstance(b, type) and tag in (b.__name__, f"constrained-{b.__name__}"):
            return branch  # pydantic labels a constrained scalar (PositiveFloat) "constrained-float"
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
        return f"a mapping with keys: {', '.join(allowed_keys(tp))}"
    origin, args = get_origin(tp), get_args(tp)
    if origin in (list, tuple):
        if origin is list or (len(args) == 2 and args[1] is Ellipsis):
            return f"a list of {_plural(args[0])}"
        return f"a list of {len(args)} {_plural(args[0])}"
    return {int: "an integer", float: "a number", str: "a string", bool: "true or false"}.get(tp, str(tp))


def _plural(tp: Any) -> str:
    tp = _strip(tp)
    if _is_model(tp):
        return f"mappings ({', '.join(allowed_keys(tp))})"
    return _PLURAL.get(tp, "values")


def sweep_target_problem(comps: Loc) -> str | None:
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
        return "its fields are: " + ", ".join(allowed_keys(tp))
    if get_origin(tp) in (list, tuple):
        return "it is a list; use an index 0, 1, ..."
    return f"it is {_describe(tp)}"


def is_int_field(comps: Loc) -> bool:
    """Whether the key path ``comps`` of a scene leads to an integer field."""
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
        keys = allowed_keys(_strip(parent)) if _is_model(_strip(parent)) else []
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
    comps = parse_dotted(m.group(1))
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


def _origin(y: Located, loc: Loc) -> tuple[str, int]:
    """File and line of the deepest key of ``loc`` present in the located value ``y``."""
    best = (y.file, y.line)
    for comp in loc:
        if not _has(y.value, comp):
            break
        y = y.value[comp]
        best = (y.file, y.line)
    return best


def validation_issues(exc: ValidationError, data: Any, y: Located, prefix: Loc) -> list[Issue]:
    """The issues of ``exc``, raised validating ``data`` (the plain value of the located scene
    body ``y``) as a Scene; ``prefix`` is the key path of the body in its file."""
    errs = _pick_unions([_to_err(raw, data) for raw in exc.errors()])
    issues = []
    for e in errs:
        file, line = _origin(y, e.loc)
        issues.append(Issue(file, dotted((*prefix, *e.loc)), e.value, e.allowed, line))
    return issues
