"""A claim's robustness in words (the report's): its verdict across its analysis choices, where
it flips, and the status at every value tried (:mod:`pipeline.publish.claims.robustness` varies
them)."""

from __future__ import annotations

from pipeline.publish.claims import ClaimResult
from pipeline.publish.claims_record import all_choices
from pipeline.publish.text import number


def choice_text(v: float | str) -> str:
    """A choice's value as the report writes it."""
    return v if isinstance(v, str) else f"{v:g}"


def robustness_verdict(r: ClaimResult) -> str:
    """robust / fragile / ambiguous, or "not evaluated" (a claim that could not be measured)."""
    return r.robustness.verdict if r.robustness is not None else "not evaluated"


def robustness_text(r: ClaimResult) -> str:
    """A claim's verdict across its choices, with where it flips."""
    rob = r.robustness
    if rob is None:
        return "not evaluated"
    if not rob.trials:
        return "robust (no analysis choice to vary)"
    if not rob.flips:
        return f"robust ({len(rob.trials)} values of {len({t.choice for t in rob.trials})} choices tried, all {rob.status})"

    def why(t) -> str:
        return (
            " (the paper's words still fail; our own finding fails)"
            if rob.status == "differs" and t.status == "fail"
            else ""
        )

    flips = "; ".join(f"`{t.choice}` = {choice_text(t.value)}: {t.status}{why(t)}" for t in rob.flips)
    return f"{rob.verdict}: {rob.status} at the declared choices, but {flips}"


def robustness_table(r: ClaimResult) -> list[str]:
    """The status (and measured value) at each value of each choice of a claim."""
    lines = ["| Choice | Value | Measured | Status |", "|---|---|---|---|"]
    declared = all_choices(r.claim)
    for t in r.robustness.trials if r.robustness else ():
        mark = " (declared)" if declared[t.choice].value == t.value else ""
        measured = number(t.measured, 4) if t.measured is not None else "—"
        lines.append(f"| `{t.choice}` | {choice_text(t.value)}{mark} | {measured} | {t.status} |")
    return lines
