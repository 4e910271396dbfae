"""What ``plan`` lists of a scene group: each member cached or to compute with its step and its
estimated cost (or why it would be refused), or for a large sweep one summary line, without
running anything."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:  # the engine is imported when a plan is made: ``--help`` reads LISTED alone
    from collections.abc import Callable

    from pipeline.engine.budget import Budget, Estimate
    from pipeline.scenes.model import Scene
    from pipeline.scenes.scenario import SceneGroup

LISTED = 20
"""``plan`` lists each member of a group of at most this many; a larger sweep gets a summary line
(and its refused members, the first :data:`REFUSED_SHOWN` of them), all with ``--members``."""
REFUSED_SHOWN = 10


def group_lines(
    g: SceneGroup, hits: list[bool], every: bool, budgets: Callable[[Scene], Budget]
) -> tuple[list[str], float, float, int]:
    """``plan``'s lines for one group (``hits``: whether each member is cached), the
    grain-evaluations and seconds left to compute and the members refused.  A line per member
    when ``every`` or the group is small; else one summary line, cached members not estimated,
    then the first refused members and how many more."""
    from pipeline.engine import budget

    listed = every or len(g.members) <= LISTED
    lines: list[str] = []
    work = seconds = memory = 0.0
    refused, dts, integrators = 0, [], set()
    for m, cached in zip(g.members, hits, strict=True):
        if cached and not listed:
            continue
        est = budget.estimate(m.scene)
        why = budget.refusal(m.scene, est, budgets(m.scene))
        if cached:
            lines.append(member_line(m.scene.name, cached, m.scene.method.integrator, est, why))
            continue
        work += est.grain_evaluations
        seconds += est.seconds
        refused += why is not None
        if listed or (why is not None and refused <= REFUSED_SHOWN):
            lines.append(member_line(m.scene.name, cached, m.scene.method.integrator, est, why))
        memory = max(memory, est.memory_bytes)
        dts.append(est.dt)
        integrators.add(m.scene.method.integrator)
    if listed:
        return lines, work, seconds, refused
    todo = len(dts)
    left = (
        f"; {'/'.join(sorted(integrators))} dt={min(dts):.3g}..{max(dts):.3g}, ~{work:.2g} "
        f"grain-evaluations, ~{budget.duration(seconds)}, ~{budget.size(memory)} each at most"
        if todo
        else ""
    )
    shape = " x ".join(f"{d} {len(v)}" for d, v in g.dims.items())
    head = (
        f"    {g.name}: {len(g.members)} members ({shape}): {len(g.members) - todo} cached, "
        f"{todo} to compute{left} (plan --members lists each)"
    )
    more = refused - min(refused, REFUSED_SHOWN)
    tail = [f"    ... and {more} more refused member(s) of {g.name}"] if more else []
    return [head, *lines, *tail], work, seconds, refused


def member_line(name: str, cached: bool, integrator: str, est: Estimate, why: str | None) -> str:
    """One member's line of ``plan``: cached or not, its step and its estimated cost."""
    from pipeline.engine import budget

    return (
        f"    {name:40s} {'cached' if cached else 'to compute':10s} {integrator:6s} dt={est.dt:.3g} "
        f"~{est.grain_evaluations:.2g} grain-evaluations, ~{budget.duration(est.seconds)}, "
        f"~{budget.size(est.memory_bytes)}" + ("" if why is None else f"  REFUSED: {why}")
    )
