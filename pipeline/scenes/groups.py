"""A scene of a scenario file as a :class:`SceneGroup`: its body merged over the file's
defaults and validated, and, when it has a ``sweep``, its members (axes with one dim zipped,
distinct dims crossed, members row-major), each named by its coordinates (``s[gap=0.1]``).
Members are built the fast way where they can be (:mod:`pipeline.scenes.quick_members`), else
validated whole; a problem many members share is reported once."""

from __future__ import annotations

import contextlib
import gc
import itertools
import math
import re
from collections.abc import Iterator
from dataclasses import replace

from pydantic import ValidationError

from pipeline.scenes.axes import Axis, coordinate_text, parse_axes
from pipeline.scenes.issues import Issue, dotted
from pipeline.scenes.merge import PathError, deep_merge, pad_gaps, put
from pipeline.scenes.messages import allowed_keys, validation_issues
from pipeline.scenes.model import Scene
from pipeline.scenes.quick_members import MemberChecks, quick_member, swept_parts
from pipeline.scenes.scenario import Member, SceneGroup
from pipeline.scenes.yaml_source import Located, to_plain

SCENE_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_-]*")
MAX_MEMBERS = 100_000


def _validate(label: str, y: Located) -> tuple[Scene | None, list[Issue]]:
    """Validate the located scene body ``y`` as a Scene named ``label``."""
    data = to_plain(y)
    try:
        return Scene.model_validate({**data, "name": label}), []
    except ValidationError as exc:
        return None, validation_issues(exc, data, y, ("scenes", label))


def build_group(name: str, body: Located, defaults: Located | None) -> tuple[SceneGroup | None, list[Issue]]:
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
    merged = deep_merge(defaults, body)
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
    axes, issues = parse_axes(sweep, where) if sweep is not None else ([], [])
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
    name: str, merged: Located, axes: list[Axis], base: Scene | None, base_issues: list[Issue]
) -> tuple[SceneGroup | None, list[Issue]]:
    """The members of a swept scene: zipped within a dim, crossed across dims."""
    by_dim: dict[str, list[Axis]] = {}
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
    parts = swept_parts(merged, axes) if base is not None else None
    checks = MemberChecks(by_dim)
    written = {d: [f"{d}={coordinate_text(v)}" for v in values] for d, values in dims.items()}
    for idx in itertools.product(*(range(len(v)) for v in dims.values())):
        coords = {d: dims[d][i] for d, i in zip(dims, idx, strict=True)}
        label = f"{name}[{','.join(written[d][i] for d, i in zip(dims, idx, strict=True))}]"
        at = dict(zip(dims, idx, strict=True))
        if base is not None and parts is not None:
            scene = quick_member(base, parts, by_dim, at, label, checks)
            if scene is not None:
                members.append(Member(coords, scene))
                continue
        try:
            y = _member_body(merged, by_dim, at, axes)
        except PathError as exc:  # the body's structure, the same for every member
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


def _member_body(
    merged: Located, by_dim: dict[str, list[Axis]], idx: dict[str, int], axes: list[Axis]
) -> Located:
    """The scene body of one member: every axis value set at its path (the striker gaps last,
    once ``strikers.gaps`` is filled to the member's striker count)."""
    y = merged
    gaps = [ax for ax in axes if ax.comps[:2] == ("strikers", "gaps")]
    for late in (False, True):
        if late and gaps:
            y = pad_gaps(y)
        for dim, group in by_dim.items():
            for ax in group:
                if (ax in gaps) != late:
                    continue
                try:
                    y = put(y, ax.comps, Located(ax.values[idx[dim]], ax.file, ax.line))
                except PathError as exc:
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
