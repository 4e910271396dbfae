"""``claims.json``: every claim's result as data -- id, figure, status, measurement, analysis
choices, robustness trials and the other codes' checks -- written beside the report
(:func:`pipeline.publish.report.write_results`), read by the page, the snapshot and the tests."""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path

from pipeline.publish.claims import Choice, Claim, ClaimResult, Measurement, PeerResult

CLAIMS_NAME = "claims.json"
"""Every claim's status and measurement, machine-readable (:func:`claims_record`)."""


def claims_record(results: Sequence[ClaimResult]) -> list[dict]:
    """Each claim's id, figure, status and measurement (value, uncertainty, unit, expected, and
    ``tolerance``: the claim's own, or for a bound the margin of the value to it), for the
    snapshot and the page's status colours."""
    out = []
    for r in results:
        m = r.measurement
        entry: dict = {"id": r.claim.id, "figure": r.claim.figure, "status": r.status}
        if m is not None:
            entry.update(value=m.value, uncertainty=m.uncertainty, unit=m.unit, tolerance=_tolerance(m))
            entry.update(expected=m.expected, lower=m.lower, upper=m.upper)
        entry = {k: _json_number(v) for k, v in entry.items()}
        entry["kind"] = r.claim.kind
        if r.claim.bite:
            entry["bite"] = r.claim.bite
        if r.claim.construction:
            entry["construction"] = r.claim.construction
        if choices := all_choices(r.claim):
            entry["choices"] = {
                n: {"value": c.value, "values": list(c.values), "reason": c.reason}
                for n, c in choices.items()
            }
        entry["robustness"] = _robustness_record(r)
        if r.peers:
            entry["peers"] = [_peer_record(p) for p in r.peers]
        out.append(entry)
    return out


def _robustness_record(r: ClaimResult) -> dict:
    rob = r.robustness
    if rob is None:
        return {"verdict": "not evaluated", "trials": []}
    return {
        "verdict": rob.verdict,
        "trials": [
            {"choice": t.choice, "value": t.value, "status": t.status, "measured": _json_number(t.measured)}
            for t in rob.trials
        ],
        "flips": [{"choice": t.choice, "value": t.value, "status": t.status} for t in rob.flips],
    }


def all_choices(claim: Claim) -> dict[str, Choice]:
    """The analysis choices of a claim and of its finding, by name."""
    return {**claim.choices, **(claim.finding.choices if claim.finding else {})}


def _peer_record(p: PeerResult) -> dict:
    m = p.measurement
    entry: dict = {"code": p.check.code, "status": p.status}
    if m is not None:
        entry.update(value=m.value, uncertainty=m.uncertainty, expected=m.expected, tolerance=m.tolerance)
    return {k: _json_number(v) for k, v in entry.items()}


def _tolerance(m: Measurement) -> float | None:
    if m.tolerance is not None:
        return m.tolerance
    margins = [abs(m.value - b) for b in (m.lower, m.upper) if b is not None and math.isfinite(b)]
    return min(margins) if margins and math.isfinite(m.value) else None


def _json_number(v: object) -> object:
    """NaN and infinities as strings (JSON has none); numpy scalars as Python floats."""
    if isinstance(v, str) or v is None:
        return v
    x = float(v)  # type: ignore[arg-type]
    return x if math.isfinite(x) else str(x)


def read_claims(path: Path) -> list[dict]:
    """The entries of a ``claims.json`` written by :func:`pipeline.publish.report.write_results`."""
    return json.loads(Path(path).read_text(encoding="utf-8"))["claims"]
