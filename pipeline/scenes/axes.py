"""Sweep axes of a scenario file: each ``sweep`` entry parsed and checked into an :class:`Axis`
(its dim, the key path it sets and its coordinate values), ``linspace``/``logspace`` generated
canonically (one float per value, whatever the spec that made it), coordinates written as in
member names (``gap=0.1``)."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any

import numpy as np

from pipeline.scenes.issues import MISSING, Issue, Loc, dotted, parse_dotted
from pipeline.scenes.messages import is_int_field, sweep_target_problem
from pipeline.scenes.yaml_source import Located, to_plain

AXIS_KEYS = ("dim", "path", "values", "linspace", "logspace")
AXIS_SOURCES = ("values", "linspace", "logspace")
RESERVED_DIMS = ("time", "contact", "grain", "peak", "member")
MAX_AXIS_POINTS = 10_000


@dataclass(frozen=True)
class Axis:
    """One parsed sweep axis."""

    dim: str
    comps: Loc
    values: list[Any]
    file: str
    line: int
    index: int


def parse_axes(sweep: Located, prefix: str) -> tuple[list[Axis], list[Issue]]:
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
    axes: list[Axis] = []
    issues: list[Issue] = []
    for i, item in enumerate(sweep.value):
        axis = _parse_axis(item, i, f"{prefix}.sweep.{i}", issues)
        if axis is not None:
            axes.append(axis)
    issues.extend(_check_axes(axes, prefix))
    return axes, issues


def _parse_axis(item: Located, index: int, where: str, issues: list[Issue]) -> Axis | None:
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
    return Axis(dim, comps, values, item.file, item.line, index)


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


def _check_axes(axes: list[Axis], prefix: str) -> list[Issue]:
    """Zipped axes must match in length, a path may be swept once, coordinates must differ."""
    issues: list[Issue] = []
    first: dict[str, Axis] = {}
    paths: dict[Loc, Axis] = {}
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
        names, values = {coordinate_text(v) for v in ax.values}, {_as_value(v) for v in ax.values}
        if ax is lead and min(len(names), len(values)) != len(ax.values):
            issues.append(
                Issue(
                    ax.file,
                    where,
                    ax.values,
                    "coordinate values must be distinct (they name the members; 1 and 1.0 are one value)",
                    ax.line,
                )
            )
    return issues


def _as_value(v: Any) -> Any:
    """A coordinate value as a value: a number's (1 and 1.0 are one member), else its text."""
    if isinstance(v, int | float) and not isinstance(v, bool):
        return float(v)
    return coordinate_text(v)


def coordinate_text(v: Any) -> str:
    """A coordinate value as written in member names."""
    if isinstance(v, float):
        text = format(v, ".12g")
        return text + ".0" if re.fullmatch(r"-?[0-9]+", text) else text
    return str(v)
