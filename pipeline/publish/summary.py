"""What the command line prints about a figure it made: its numbers and its claims.

Read from the figure's stored derived dataset only (never computed here: ``figure`` has just
made it); a claim that needs another figure's data that is not stored is "not evaluated", with
the reason, as in the report.
"""

from __future__ import annotations

from pipeline.publish.claims import ClaimResult, evaluate_claims, found_claims
from pipeline.publish.report import deviation_text, expected_text, value_with_uncertainty
from pipeline.workflow import inventory, targets
from pipeline.workflow.figures import Figure
from pipeline.workflow.paths import Paths


def claim_line(r: ClaimResult) -> str:
    """One claim's result: status, id, the measured value, what was expected and the check
    against the tolerance (or why it was not evaluated)."""
    m = r.measurement
    head = f"{r.status}: {r.claim.id}"
    if m is None:
        return f"{head} ({r.reason})" if r.reason else head
    text = (
        f"{head}: {value_with_uncertainty(m)}, expected {expected_text(r.claim, m)}; "
        f"{deviation_text(m, r.claim.check)} ({r.claim.tolerance_text})"
    )
    return f"{text}; {r.reason}" if r.reason else text


def figure_summary(figure: Figure, paths: Paths) -> list[str]:
    """The figure's numbers (its ``numbers`` lines, Markdown) and one line per claim of its
    own, from its stored derived dataset."""
    ds = inventory.cached_derived(figure, paths)
    lines: list[str] = []
    if ds is not None and figure.numbers is not None:
        try:
            lines += [str(line) for line in figure.numbers(ds)]
        except Exception as exc:  # noqa: BLE001 -- a renamed variable must not hide the claims
            lines.append(f"could not read the numbers: {type(exc).__name__}: {exc}")
    own = [c for c in found_claims(targets.collection(paths)) if c.figure == figure.name]
    if own:
        lines += [claim_line(r) for r in evaluate_claims(paths, own, compute=False)]
    return lines
