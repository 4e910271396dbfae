"""The committed snapshot (``docs/snapshot/``, what a reader sees on the repository page) agrees
with a fresh evaluation of the claims: the same claims, each with the same status and a measured
value within the claim's tolerance (for a bound, the margin the snapshot's value had to it).  A
stale snapshot fails here; ``nox -s snapshot`` regenerates it."""

from __future__ import annotations

import math

import pytest

from pipeline.publish.claims import ClaimResult
from pipeline.publish.claims_record import CLAIMS_NAME, read_claims
from pipeline.publish.snapshot import SNAPSHOT

STALE = "docs/snapshot/ is stale: regenerate it with `nox -s snapshot` and commit it"


@pytest.fixture(scope="module")
def snapshot() -> dict[str, dict]:
    path = SNAPSHOT / CLAIMS_NAME
    if not path.is_file():
        pytest.fail(f"no {path.name} in docs/snapshot/; {STALE}")
    return {c["id"]: c for c in read_claims(path)}


def test_same_claims(snapshot: dict[str, dict], claim_results: dict[str, ClaimResult]) -> None:
    assert set(snapshot) == set(claim_results), (
        f"claims only in the snapshot: {sorted(set(snapshot) - set(claim_results))}; "
        f"only in the fresh run: {sorted(set(claim_results) - set(snapshot))}; {STALE}"
    )


def test_snapshot_numbers_agree(snapshot: dict[str, dict], claim_results: dict[str, ClaimResult]) -> None:
    stale = []
    for claim_id, r in claim_results.items():
        snap = snapshot.get(claim_id)
        if snap is None:
            continue
        if snap["status"] != r.status:
            stale.append(f"{claim_id}: status {snap['status']} in the snapshot, {r.status} now")
            continue
        m = r.measurement
        if m is None or "value" not in snap:
            continue
        value, tolerance = float(snap["value"]), snap.get("tolerance")
        if tolerance is None or not (math.isfinite(value) and math.isfinite(m.value)):
            continue
        if abs(m.value - value) > float(tolerance):
            stale.append(
                f"{claim_id}: {value:.10g} in the snapshot, {m.value:.10g} now (tolerance {tolerance:.3g})"
            )
    assert not stale, "; ".join(stale) + f"; {STALE}"
