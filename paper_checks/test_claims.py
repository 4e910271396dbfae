"""Every claim of the paper (defined once, in the figure modules ``figures/*.py``) must pass on the datasets
the pipeline produces, or -- where the claim documents a known disagreement with the paper
(``Claim.differs``) -- must differ as documented while our own finding (``Claim.finding``)
holds.  Each claim carries its tolerance and the reason for it; the replication report prints
the same list."""

from __future__ import annotations

import pytest

from pipeline.publish.claims import ClaimResult, found_claims
from pipeline.workflow import targets
from pipeline.workflow.paths import Paths

CLAIMS = found_claims(targets.collection(Paths()))


def _detail(r: ClaimResult) -> str:
    m = r.measurement
    measured = (
        f"measured {m.value:.6g} ± {m.uncertainty:.2g} {m.unit}; {m.note}"
        if m is not None
        else "not measured"
    )
    return f"{r.claim.paper_words!r} -> {measured}; {r.reason}; tolerance: {r.claim.tolerance_text}"


@pytest.mark.parametrize("claim_id", [c.id for c in CLAIMS if not c.differs])
def test_claim(claim_id: str, claim_results: dict[str, ClaimResult]) -> None:
    r = claim_results[claim_id]
    assert r.status == "pass", f"{claim_id} ({r.claim.figure}): {r.status}; {_detail(r)}"


@pytest.mark.parametrize("claim_id", [c.id for c in CLAIMS if c.differs])
def test_documented_difference(claim_id: str, claim_results: dict[str, ClaimResult]) -> None:
    """The paper's words fail on our data as documented, and what we find instead holds."""
    r = claim_results[claim_id]
    assert r.claim.finding is not None, f"{claim_id}: a documented difference must state our finding"
    assert r.status == "differs", f"{claim_id} ({r.claim.figure}): {r.status}; {_detail(r)}"
    f = r.finding
    assert r.finding_passed and f is not None, f"{claim_id}: our finding fails: {r.claim.finding.text}"
