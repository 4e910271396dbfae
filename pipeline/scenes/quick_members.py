"""The fast way to build a sweep's members: from the validated base scene, validating again
only the top-level parts the axes touch and the checks across parts that read a swept value
(``model.rules_touching``), each once per distinct coordinates of the dims it reads.  Where
anything fails, the caller validates the member's whole body the pydantic way, which says what
and where; both ways give the same scenes (tests/test_quick_members.py)."""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, ValidationError

from pipeline.scenes.axes import Axis
from pipeline.scenes.issues import Loc
from pipeline.scenes.merge import pad_gaps
from pipeline.scenes.model import Scene, rules_touching
from pipeline.scenes.yaml_source import Located, to_plain


def swept_parts(merged: Located, axes: list[Axis]) -> dict[str, Any] | None:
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
        body = pad_gaps(body)  # a swept gap needs the list it indexes; otherwise keep it as written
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


def quick_member(
    base: Scene,
    parts: dict[str, Any],
    by_dim: dict[str, list[Axis]],
    at: dict[str, int],
    label: str,
    checks: MemberChecks,
) -> Scene | None:
    """A member from the validated base scene: only the parts its axes touch (``parts``, their
    plain values in the base) are validated again, then the checks across parts that read a
    swept value (:class:`MemberChecks`).  None when anything fails: the caller validates the whole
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


class MemberChecks:
    """The checks across parts a sweep's members need (``model.rules_touching``; the base
    passed every check, and the others read only what a member shares with it), each run once
    per distinct coordinates of the dims whose axes it reads (a v0 sweep's scale check: once
    per v0, not once per v0 x gap member)."""

    def __init__(self, by_dim: dict[str, list[Axis]]) -> None:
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
