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

YAML is read by :mod:`pipeline.scenes.yaml_source` (safe, located values); errors and the translation of
pydantic's validation errors live in :mod:`pipeline.scenes.messages`.  ``ScenarioError``, ``Issue``
and ``MISSING`` are re-exported here.
"""

from __future__ import annotations

import contextlib
import gc
import itertools
import math
import os
import re
import stat
from collections.abc import Iterator
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import BaseModel, ValidationError

from pipeline.scenes.issues import HIDDEN, MISSING, Issue, Loc, ScenarioError, dotted, parse_dotted, show
from pipeline.scenes.messages import allowed_keys, is_int_field, sweep_target_problem, validation_issues
from pipeline.scenes.model import Scene, rules_touching
from pipeline.scenes.yaml_source import Located, parse_located, to_plain

__all__ = [
    "ALTERNATIVES",
    "MISSING",
    "Issue",
    "Member",
    "Scenario",
    "ScenarioError",
    "SceneGroup",
    "load_scenario",
    "load_scenario_text",
    "read_declarations",
]

TOP_KEYS = ("extends", "title", "figure", "defaults", "scenes")
AXIS_KEYS = ("dim", "path", "values", "linspace", "logspace")
AXIS_SOURCES = ("values", "linspace", "logspace")
RESERVED_DIMS = ("time", "contact", "grain", "peak", "member")
SCENE_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_-]*")
MAX_MEMBERS = 100_000
MAX_AXIS_POINTS = 10_000
MAX_FILE_BYTES = 1_000_000
"""The largest scenario file read (the paper's largest is ~4 kB)."""


# --------------------------------------------------------------------------------------------
# Merging and setting located values
# --------------------------------------------------------------------------------------------


ALTERNATIVES = (frozenset({"dt", "dt_natural"}),)
"""Keys that say the same thing in two ways: a layer that sets one of them drops the others it
inherits (a scene's ``method: {dt: 1.0e-4}`` overrides the defaults' ``dt_natural``)."""


def _merge(base: Located | None, over: Located) -> Located:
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
    return Located(out, over.file, over.line)


class _PathError(Exception):
    """A sweep path that cannot be set in a scene body (``axis``: the axis, once known)."""

    axis: Any = None


def _put(y: Located | None, comps: Loc, leaf: Located, walked: Loc = ()) -> Located:
    """A copy of ``y`` with ``leaf`` at ``comps``: missing mappings are created; an index must
    lie inside the list it indexes (``strikers.gaps`` is first filled to ``count - 1``
    entries: :func:`_pad_gaps`)."""
    if not comps:
        return leaf
    head, rest = comps[0], comps[1:]
    here = (*walked, head)
    current = None if y is None else y.value
    where = (y.file, y.line) if y is not None else (leaf.file, leaf.line)
    if isinstance(head, int):
        if current is not None and not isinstance(current, list):
            raise _PathError(f"{dotted(walked)} is {show(to_plain(y))}, not a list")
        items = list(current or [])
        if head >= len(items):
            raise _PathError(
                f"{dotted(walked)} has no entry {head}; it has {len(items)} entr"
                f"{'y' if len(items) == 1 else 'ies'}"
            )
        items[head] = _put(items[head], rest, leaf, here)
        return Located(items, *where)
    if current is not None and not isinstance(current, dict):
        raise _PathError(f"{dotted(walked)} is {show(to_plain(y))}, not a mapping")
    out = dict(current or {})
    out[head] = _put(out.get(head), rest, leaf, here)
    return Located(out, *where)


def _pad_gaps(y: Located) -> Located:
    """Fill ``strikers.gaps`` with 0.0 up to ``strikers.count - 1`` entries."""
    strikers = y.value.get("strikers")
    if strikers is None or not isinstance(strikers.value, dict):
        return y
    count = to_plain(strikers.value.get("count")) if "count" in strikers.value else 1
    gaps = strikers.value.get("gaps", Located([], strikers.file, strikers.line))
    if not isinstance(count, int) or isinstance(count, bool) or not isinstance(gaps.value, list):
        return y
    missing = min(count - 1, MAX_AXIS_POINTS) - len(gaps.value)
    if missing <= 0:
        return y
    last = gaps.value[-1] if gaps.value else gaps
    padded = Located(
        [*gaps.value, *(Located(0.0, last.file, last.line) for _ in range(missing))], gaps.file, gaps.line
    )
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


def _parse_axes(sweep: Located, prefix: str) -> tuple[list[_Axis], list[Issue]]:
    """Parse a ``sweep`` list into axes; issues for anything malformed."""
    if sweep.value is None or sweep.value == []:
        return [], []
    if not isinstance(sweep.value, list):
        return [], [
            Issue(
                sweep.file,
                f"{prefix}.sweep",
                to_plain(sweep),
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


def _parse_axis(item: Located, index: int, where: str, issues: list[Issue]) -> _Axis | None:
    """One axis mapping; appends its problems to ``issues``."""

    def bad(key: str, value: Any, allowed: str, y: Located = item) -> None:
        issues.append(Issue(y.file, f"{where}.{key}" if key else where, value, allowed, y.line))

    if not isinstance(item.value, dict):
        bad("", to_plain(item), "an axis must be a mapping {dim, path, values | linspace | logspace}")
        return None
    body: dict[str, Located] = item.value
    n0 = len(issues)
    for key, value in body.items():
        if key not in AXIS_KEYS:
            bad(key, to_plain(value), "unknown key; allowed keys are: " + ", ".join(AXIS_KEYS), value)
    dim = _axis_dim(body, bad)
    comps = _axis_path(body, bad)
    sources = [k for k in AXIS_SOURCES if k in body]
    if len(sources) != 1:
        bad(
            sources[1] if sources else "values",
            {k: to_plain(body[k]) for k in sources} if sources else MISSING,
            "give exactly one of values, linspace, logspace",
            body[sources[1]] if len(sources) > 1 else item,
        )
        return None
    values = _axis_values(sources[0], body[sources[0]], bad)
    if len(issues) > n0 or dim is None or comps is None or values is None:
        return None
    if is_int_field(comps):
        values = [int(v) if isinstance(v, float) and v.is_integer() else v for v in values]
    return _Axis(dim, comps, values, item.file, item.line, index)


def _axis_dim(body: dict[str, Located], bad: Any) -> str | None:
    y = body.get("dim")
    if y is None:
        bad("dim", MISSING, "required; give a dimension name (an identifier)")
        return None
    dim = y.value
    if not isinstance(dim, str) or not dim.isidentifier():
        bad("dim", to_plain(y), "must be an identifier (letters, digits, _)", y)
        return None
    if dim in RESERVED_DIMS:
        bad("dim", dim, "clashes with a physics dimension; do not use " + ", ".join(RESERVED_DIMS), y)
        return None
    return dim


def _axis_path(body: dict[str, Located], bad: Any) -> Loc | None:
    y = body.get("path")
    if y is None:
        bad("path", MISSING, "required; give a dotted path to a scene field, e.g. strikers.gaps.0")
        return None
    if not isinstance(y.value, str) or not y.value:
        bad("path", to_plain(y), "must be a dotted path to a scene field, e.g. strikers.gaps.0", y)
        return None
    comps = parse_dotted(y.value)
    problem = sweep_target_problem(comps)
    if problem is not None:
        bad("path", y.value, problem, y)
        return None
    return comps


def _axis_values(source: str, y: Located, bad: Any) -> list[Any] | None:
    """The coordinate values of an axis from ``values``, ``linspace`` or ``logspace``."""
    raw = to_plain(y)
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
    points = canonical_linspace(*spec)
    if source == "linspace":
        return points
    try:
        values = [10.0**x for x in points]
    except OverflowError:
        values = [math.inf]
    if not all(math.isfinite(v) for v in values):
        bad(source, raw, "10**start and 10**stop must be finite numbers", y)
        return None
    return [_significant(v) for v in values]


GENERATED_DIGITS = 12
"""Significant digits of a generated axis value (``linspace``, ``logspace``).  Float arithmetic
leaves errors in the 16th-17th digit (``linspace: [0, 1.7, 18]`` gives 0.09999999999999999 where
``[0, 1.6, 17]`` gives 0.1), which would make one value two cache keys; rounded, a value is the
float nearest its short decimal -- what ``values`` would hold written by hand -- whatever the
spec that made it.  12 digits keep every point of an axis of up to 10,000 points distinct and
match the member names (``gap=0.1``)."""


def _significant(x: float, digits: int = GENERATED_DIGITS) -> float:
    """``x`` rounded to ``digits`` significant digits (the float nearest that decimal)."""
    return float(f"{x:.{digits - 1}e}") + 0.0  # + 0.0: -0.0 becomes 0.0 (one key)


def canonical_linspace(start: float, stop: float, num: int) -> list[float]:
    """``num`` evenly spaced values from ``start`` to ``stop``, each rounded to
    :data:`GENERATED_DIGITS` significant digits of the axis's largest magnitude (so a point that
    should be 0 is 0, not 1e-17): the same value however the axis is written."""
    scale = max(abs(start), abs(stop))
    decimals = GENERATED_DIGITS - 1 - (math.floor(math.log10(scale)) if scale > 0 else 0)
    points = [float(x) for x in np.linspace(start, stop, num)]
    if decimals < 0:  # values of more than 12 digits before the point: keep 12 significant
        return [_significant(x) for x in points]
    return [float(f"{x:.{decimals}f}") + 0.0 for x in points]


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
                    dotted(ax.comps),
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
    """A loaded scenario file: its title and scene groups in file order, and its ``figure``
    block as plain data (checked by the figure contract, :mod:`pipeline.workflow.figures`)."""

    file: Path
    title: str
    groups: dict[str, SceneGroup]
    figure: dict[str, Any] = field(default_factory=dict)


# --------------------------------------------------------------------------------------------
# Groups
# --------------------------------------------------------------------------------------------


def _validate(label: str, y: Located) -> tuple[Scene | None, list[Issue]]:
    """Validate the located scene body ``y`` as a Scene named ``label``."""
    data = to_plain(y)
    try:
        return Scene.model_validate({**data, "name": label}), []
    except ValidationError as exc:
        return None, validation_issues(exc, data, y, ("scenes", label))


def _group(name: str, body: Located, defaults: Located | None) -> tuple[SceneGroup | None, list[Issue]]:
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
                to_plain(body),
                "a scene must be a mapping with keys: " + ", ".join(allowed_keys(Scene)),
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
                to_plain(y),
                "unknown key; a scene's name is its key under scenes",
                y.line,
            )
        ]
    sweep = fields.pop("sweep", None)
    merged = Located(fields, merged.file, merged.line)
    base, base_issues = _validate(name, merged)
    axes, issues = _parse_axes(sweep, where) if sweep is not None else ([], [])
    if issues:
        return None, issues
    if not axes:
        return (SceneGroup(name, {}, [Member({}, base)], base) if base else None), base_issues
    with _collector_paused():
        return _sweep_group(name, merged, axes, base, base_issues)


@contextlib.contextmanager
def _collector_paused() -> Iterator[None]:
    """Pause Python's cyclic garbage collector while a sweep's members are built, and restore
    it after.  The members are many small objects that all live on, so every collection the
    allocations trigger rescans the ones built so far, and they make no cycles to free: 1e5
    members (benchmarks/bench_sweep.py's plan sweep) took 4.0-4.5 s of CPU with it running,
    2.2-2.9 s paused (4 runs each, interleaved)."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()


def _sweep_group(
    name: str, merged: Located, axes: list[_Axis], base: Scene | None, base_issues: list[Issue]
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
    parts = _swept_parts(merged, axes) if base is not None else None
    checks = _Checks(by_dim)
    written = {d: [f"{d}={_fmt(v)}" for v in values] for d, values in dims.items()}
    for idx in itertools.product(*(range(len(v)) for v in dims.values())):
        coords = {d: dims[d][i] for d, i in zip(dims, idx, strict=True)}
        label = f"{name}[{','.join(written[d][i] for d, i in zip(dims, idx, strict=True))}]"
        at = dict(zip(dims, idx, strict=True))
        if base is not None and parts is not None:
            scene = _quick_member(base, parts, by_dim, at, label, checks)
            if scene is not None:
                members.append(Member(coords, scene))
                continue
        try:
            y = _member_body(merged, by_dim, at, axes)
        except _PathError as exc:  # the body's structure, the same for every member
            ax = exc.axis
            where = f"scenes.{name}.sweep.{ax.index}.path"
            return None, [Issue(ax.file, where, dotted(ax.comps), f"cannot be set: {exc}", ax.line)]
        scene, errs = _validate(label, y)
        for issue in errs:
            issues.add(label, issue)
        if scene is not None:
            members.append(Member(coords, scene))
    if issues.items:
        return None, issues.result()
    return SceneGroup(name, dims, members, base), []


def _swept_parts(merged: Located, axes: list[_Axis]) -> dict[str, Any] | None:
    """The plain values of the top-level parts of the scene body the axes touch, when each is
    a sub-model of Scene (``strikers``, ``record``, ...), the striker gaps filled to the
    striker count when a gap is swept (and the count is not); else None."""
    out: dict[str, Located] = {}
    for ax in axes:
        head = ax.comps[0]
        field = Scene.model_fields.get(head) if isinstance(head, str) else None
        if field is None or not (
            isinstance(field.annotation, type) and issubclass(field.annotation, BaseModel)
        ):
            return None
        out[head] = merged.value.get(head, Located({}, merged.file, merged.line))
    if any(ax.comps == ("strikers", "count") for ax in axes):
        return None  # the gaps to fill differ from member to member
    body = Located(out, merged.file, merged.line)
    if any(ax.comps[:2] == ("strikers", "gaps") for ax in axes):
        body = _pad_gaps(body)  # a swept gap needs the list it indexes; otherwise keep it as written
    plain = to_plain(body)
    return plain if all(isinstance(v, dict) for v in plain.values()) else None


def _set_plain(data: dict[str, Any], comps: Loc, value: Any) -> bool:
    """Set ``value`` at ``comps`` in plain ``data``, copying each container on the way (so the
    original is unchanged); False when an index is outside its list or a part is no container
    (the caller then builds the body the slow way, which says what is wrong)."""
    node: Any = data
    for i, comp in enumerate(comps):
        last = i == len(comps) - 1
        if isinstance(comp, int):
            if not isinstance(node, list) or not 0 <= comp < len(node):
                return False
        elif not isinstance(node, dict):
            return False
        child = node[comp] if isinstance(comp, int) or comp in node else {}
        if last:
            node[comp] = value
        else:
            node[comp] = child = child.copy() if isinstance(child, dict | list) else child
            node = child
    return True


def _quick_member(
    base: Scene,
    parts: dict[str, Any],
    by_dim: dict[str, list[_Axis]],
    at: dict[str, int],
    label: str,
    checks: _Checks,
) -> Scene | None:
    """A member from the validated base scene: only the parts its axes touch (``parts``, their
    plain values in the base) are validated again, then the checks across parts that read a
    swept value (:class:`_Checks`).  None when anything fails: the caller validates the whole
    body then, to say what and where."""
    data = dict(parts)
    for dim, group in by_dim.items():
        for ax in group:
            if not _set_plain(data, ax.comps, ax.values[at[dim]]):
                return None
    try:
        update: dict[str, Any] = {
            head: Scene.model_fields[head].annotation.model_validate(data.get(head, {})) for head in parts
        }
        scene = base.model_copy(update={**update, "name": label})
    except (ValidationError, ValueError):
        return None
    return scene if checks.pass_(scene, at) else None


class _Checks:
    """The checks across parts a sweep's members need (``model.rules_touching``; the base
    passed every check, and the others read only what a member shares with it), each run once
    per distinct coordinates of the dims whose axes it reads (a v0 sweep's scale check: once
    per v0, not once per v0 x gap member)."""

    def __init__(self, by_dim: dict[str, list[_Axis]]) -> None:
        every = {d: set(rules_touching(ax.comps for ax in group)) for d, group in by_dim.items()}
        self.rules = [
            (rule, tuple(d for d in by_dim if rule in every[d]))
            for rule in rules_touching(ax.comps for group in by_dim.values() for ax in group)
        ]
        self.passed: set[tuple[int, tuple[int, ...]]] = set()

    def pass_(self, scene: Scene, at: dict[str, int]) -> bool:
        """Whether the member ``scene`` at indices ``at`` (dim -> index) passes them."""
        for i, (rule, dims) in enumerate(self.rules):
            key = (i, tuple(at[d] for d in dims))
            if key not in self.passed:
                if rule.check(scene) is not None:
                    return False
                self.passed.add(key)
        return True


def _member_body(
    merged: Located, by_dim: dict[str, list[_Axis]], idx: dict[str, int], axes: list[_Axis]
) -> Located:
    """The scene body of one member: every axis value set at its path (the striker gaps last,
    once ``strikers.gaps`` is filled to the member's striker count)."""
    y = merged
    gaps = [ax for ax in axes if ax.comps[:2] == ("strikers", "gaps")]
    for late in (False, True):
        if late and gaps:
            y = _pad_gaps(y)
        for dim, group in by_dim.items():
            for ax in group:
                if (ax in gaps) != late:
                    continue
                try:
                    y = _put(y, ax.comps, Located(ax.values[idx[dim]], ax.file, ax.line))
                except _PathError as exc:
                    exc.axis = ax
                    raise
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
    defaults: Located | None
    scenes: Located | None
    figure: dict[str, Any] = field(default_factory=dict)


def _file_kind(mode: int) -> str:
    """What a non-regular file is, in words."""
    for test, word in (
        (stat.S_ISDIR, "a directory"),
        (stat.S_ISFIFO, "a named pipe"),
        (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"),
        (stat.S_ISSOCK, "a socket"),
    ):
        if test(mode):
            return word
    return "not a regular file"


class _Unreadable(Exception):
    """A file that is not read, and why (``str(exc)``: "it is a directory")."""


def _read_source(path: Path) -> str:
    """The text of the file at ``path``.  Only a regular file of at most
    :data:`MAX_FILE_BYTES` is read (checked before opening, so a named pipe cannot block the
    loader, and while reading, for files whose size the system does not know)."""
    try:
        info = os.stat(path)
    except FileNotFoundError:
        raise _Unreadable("it does not exist") from None
    except (OSError, ValueError) as exc:  # ValueError: NUL in the path
        raise _Unreadable(str(exc)) from None
    if not stat.S_ISREG(info.st_mode):
        raise _Unreadable(f"it is {_file_kind(info.st_mode)}")
    if info.st_size > MAX_FILE_BYTES:
        raise _Unreadable(f"it has {info.st_size} bytes; a scenario file has at most {MAX_FILE_BYTES}")
    try:
        with open(path, "rb") as fh:
            data = fh.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise _Unreadable(exc.strerror or str(exc)) from None
    if len(data) > MAX_FILE_BYTES:
        raise _Unreadable(f"it has more than {MAX_FILE_BYTES} bytes, the most a scenario file may have")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise _Unreadable(f"it is not UTF-8 text (byte {exc.start})") from None


def _read_text(path: Path, file: str) -> str:
    """The text of the scenario file at ``path`` (named ``file`` in messages)."""
    try:
        return _read_source(path)
    except _Unreadable as exc:
        raise ScenarioError.single(file, "", file, f"must be a readable UTF-8 file; {exc}", None) from None


def _read(text: str, path: Path, file: str, seen: tuple[Path, ...], ext: Located, by: str) -> _Doc:
    """Check the text of a file that another one extends (``ext``, written in file ``by``).  A
    file that does not parse as a scenario file is refused at the ``extends`` line, quoting
    nothing of it (it may be any file: ``extends: /etc/passwd``)."""
    try:
        root = parse_located(text, file)
    except ScenarioError as exc:
        raise _not_a_scenario(ext, by, f"it is not valid YAML (line {exc.line or '?'})") from None
    if not _is_scenario(root):
        raise _not_a_scenario(ext, by, "it is not a YAML mapping with keys " + ", ".join(TOP_KEYS))
    return _document(root, file, path.parent, seen, require_scenes=False)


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


def _document(
    root: Located | None, file: str, base_dir: Path, seen: tuple[Path, ...], require_scenes: bool
) -> _Doc:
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
    merged = own if base is None else base if own is None else _merge(base, own)
    text_title = title.value if title is not None and isinstance(title.value, str) else ""
    return _Doc(text_title, merged, scenes, to_plain(figure) if figure is not None else {})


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
        text = _read_source(path)
    except _Unreadable as exc:
        raise ScenarioError.single(
            file, "extends", ext.value, f"must name a readable scenario file; {path}: {exc}", ext.line
        ) from None
    return _read(text, path, shown, (*seen, path), ext, file).defaults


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
    return Scenario(file, doc.title, groups, doc.figure)


def load_scenario(path: str | Path) -> Scenario:
    """Load a scenario file (see the module docstring); raise :class:`ScenarioError`."""
    path = Path(path)
    file = str(path)
    root = parse_located(_read_text(path, file), file)
    doc = _document(root, file, path.parent, (path.resolve(),), require_scenes=True)
    return _scenario(doc, path)


def read_declarations(path: str | Path) -> tuple[str, dict[str, Any], bool]:
    """A scenario file's title, its ``figure`` block and whether it defines scenes, its top level
    checked but its scenes not built (what figure discovery reads); :class:`ScenarioError`."""
    path = Path(path)
    file = str(path)
    root = parse_located(_read_text(path, file), file)
    doc = _document(root, file, path.parent, (path.resolve(),), require_scenes=True)
    return doc.title, doc.figure, bool(doc.scenes is not None and doc.scenes.value)


def load_scenario_text(text: str, file: str = "<string>", base_dir: Path | None = None) -> Scenario:
    """Load a scenario from YAML text; ``file`` names it in messages, ``extends`` is relative to
    ``base_dir`` (default: the current directory)."""
    base = Path(base_dir) if base_dir is not None else Path(".")
    doc = _document(parse_located(text, file), file, base, (), require_scenes=True)
    return _scenario(doc, Path(file))
