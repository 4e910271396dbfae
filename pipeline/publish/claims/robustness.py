"""A claim's robustness: its status with each analysis choice varied over its declared values,
from the cached derived data alone."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

from pipeline.publish.claims.model import Claim, Evidence, Robustness, Status, Trial
from pipeline.publish.claims.verdict import evaluate_claim


def robustness(
    claim: Claim, evidence: Evidence, missing: Mapping[str, str] | None = None, status: Status | None = None
) -> Robustness:
    """Vary each analysis choice of ``claim`` (and of its finding) over its declared values, one
    at a time with the others at their declared values, on ``evidence`` (cached data: the
    measures select or recompute, they never run); ``status``: the claim's status at its declared
    choices (evaluated when not given).  A value that cannot be evaluated is listed, not counted
    as a flip.  "ambiguous": a documented difference ("differs") whose paper words hold ("pass")
    at some value; "fragile": any other change of status; "robust": none (also a claim without
    choices)."""
    if status is None:
        status = evaluate_claim(claim, evidence, missing).status
    names = {**claim.choices, **(claim.finding.choices if claim.finding else {})}
    trials = []
    for name, choice in names.items():
        for v in choice.values:
            r = evaluate_claim(claim, evidence, missing, choices={name: v})
            value = r.measurement.value if r.measurement is not None else None
            trials.append(Trial(name, v, r.status, value))
    got = Robustness("robust", status, tuple(trials))
    if not got.flips:
        return got
    if status == "differs" and any(t.status == "pass" for t in got.flips):
        return dataclasses.replace(got, verdict="ambiguous")
    return dataclasses.replace(got, verdict="fragile")
