"""Merging located scene bodies (a file's defaults under its scenes, an extended file's under
its own) and setting a located value at a key path (a sweep axis's value in a member's body)."""

from __future__ import annotations

from typing import Any

from pipeline.scenes.axes import MAX_AXIS_POINTS
from pipeline.scenes.issues import Loc, dotted, show
from pipeline.scenes.yaml_source import Located, to_plain

ALTERNATIVES = (frozenset({"dt", "dt_natural"}),)
"""Keys that say the same thing in two ways: a layer that sets one of them drops the others it
inherits (a scene's ``method: {dt: 1.0e-4}`` overrides the defaults' ``dt_natural``)."""


def deep_merge(base: Located | None, over: Located) -> Located:
    """Deep merge: mappings key by key (see :data:`ALTERNATIVES`), anything else from ``over``."""
    if base is None or not isinstance(base.value, dict) or not isinstance(over.value, dict):
        return over
    out = dict(base.value)
    for group in ALTERNATIVES:
        if group & over.value.keys():
            for key in group - over.value.keys():
                out.pop(key, None)
    for key, value in over.value.items():
        out[key] = deep_merge(out.get(key), value)
    return Located(out, over.file, over.line)


class PathError(Exception):
    """A sweep path that cannot be set in a scene body (``axis``: the axis, once known)."""

    axis: Any = None


def put(y: Located | None, comps: Loc, leaf: Located, walked: Loc = ()) -> Located:
    """A copy of ``y`` with ``leaf`` at ``comps``: missing mappings are created; an index must
    lie inside the list it indexes (``strikers.gaps`` is first filled to ``count - 1``
    entries: :func:`pad_gaps`)."""
    if not comps:
        return leaf
    head, rest = comps[0], comps[1:]
    here = (*walked, head)
    current = None if y is None else y.value
    where = (y.file, y.line) if y is not None else (leaf.file, leaf.line)
    if isinstance(head, int):
        if current is not None and not isinstance(current, list):
            raise PathError(f"{dotted(walked)} is {show(to_plain(y))}, not a list")
        items = list(current or [])
        if head >= len(items):
            raise PathError(
                f"{dotted(walked)} has no entry {head}; it has {len(items)} entr"
                f"{'y' if len(items) == 1 else 'ies'}"
            )
        items[head] = put(items[head], rest, leaf, here)
        return Located(items, *where)
    if current is not None and not isinstance(current, dict):
        raise PathError(f"{dotted(walked)} is {show(to_plain(y))}, not a mapping")
    out = dict(current or {})
    out[head] = put(out.get(head), rest, leaf, here)
    return Located(out, *where)


def pad_gaps(y: Located) -> Located:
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
    return put(y, ("strikers", "gaps"), padded)
