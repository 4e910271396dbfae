"""One claim measured and checked on its evidence: its status ("pass", "differs", "fail",
"not evaluated"), at its declared analysis choices or at others."""

from __future__ import annotations

from collections.abc import Mapping

from pipeline.publish.claims.model import (
    Choice,
    Claim,
    ClaimResult,
    Evidence,
    Measure,
    Measurement,
    NotEvaluated,
)


def _measure(
    measure: Measure, claim: Claim, choices: Mapping[str, Choice], evidence: Evidence
) -> Measurement:
    """Call a claim's (or its finding's) measure on its figure's derived dataset at its choices."""
    kwargs: dict[str, object] = {name: c.value for name, c in choices.items()}
    ds = evidence.get(claim.figure)
    if claim.needs:
        kwargs["evidence"] = evidence
    return measure(ds, **kwargs)


def evaluate_claim(
    claim: Claim,
    evidence: Evidence,
    missing: Mapping[str, str] | None = None,
    choices: Mapping[str, float] | None = None,
) -> ClaimResult:
    """Measure and check one claim on ``evidence``; ``missing``: figures that could not be
    loaded, with the reason; ``choices``: other values of its analysis choices (default: the
    declared ones)."""
    claim = claim.at(**choices) if choices else claim
    missing = missing or {}
    lacking = [s for s in claim.stems() if s in missing or s not in evidence]
    if lacking:
        why = "; ".join(f"{s}: {missing.get(s, 'no derived dataset')}" for s in lacking)
        return ClaimResult(claim, "not evaluated", None, why)
    try:
        m = _measure(claim.measure, claim, claim.choices, evidence)
    except (NotEvaluated, KeyError) as exc:
        return ClaimResult(claim, "not evaluated", None, str(exc).strip("'\""))
    except Exception as exc:  # noqa: BLE001 -- a broken measure must not hide the other claims
        return ClaimResult(claim, "not evaluated", None, f"measure failed: {type(exc).__name__}: {exc}")
    try:
        ok = bool(claim.check(m))
    except Exception as exc:  # noqa: BLE001
        return ClaimResult(claim, "not evaluated", m, f"check failed: {type(exc).__name__}: {exc}")
    if not claim.differs:
        return ClaimResult(claim, "pass" if ok else "fail", m, "")
    return _documented(claim, m, ok, evidence)


def _documented(claim: Claim, m: Measurement, ok: bool, evidence: Evidence) -> ClaimResult:
    """Status of a claim with a documented disagreement: "pass" when the paper's words hold
    after all (the documentation is then stale, said in the reason), "differs" when they fail
    and our own finding holds, "fail" when the finding fails too."""
    fm, fok, why = None, None, ""
    if claim.finding is not None:
        try:
            fm = _measure(claim.finding.measure, claim, claim.finding.choices, evidence)
            fok = bool(claim.finding.check(fm))
        except Exception as exc:  # noqa: BLE001 -- reported, never hides the claim
            why = f"our finding could not be measured: {type(exc).__name__}: {exc}"
    if ok:
        stale = "the paper's words hold on our data: the documented disagreement no longer applies"
        return ClaimResult(claim, "pass", m, stale, fm, fok)
    if claim.finding is None or fok:
        return ClaimResult(claim, "differs", m, "", fm, fok)
    if fok is None:
        return ClaimResult(claim, "not evaluated", m, why, fm, fok)
    return ClaimResult(
        claim,
        "fail",
        m,
        f"documented disagreement, but our own finding fails too: {claim.finding.text}",
        fm,
        fok,
    )
