"""The paper checks read the derived datasets through the pipeline: from the cache in data/
when it is valid, computed (and cached) when it is not.  One evaluation per session.

``PIPELINE_DATA`` (environment): another data folder, e.g. an empty one to time the checks from
scratch (``PIPELINE_DATA=/tmp/me/data python -m pytest paper_checks``); ``PIPELINE_OUT``: the
figure folder the report links to (default: figures/out/).  Unset, the repository's data/ is
used."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from pipeline.publish.claims import ClaimResult, evaluate_claims
from pipeline.workflow.paths import DATA, OUT, Paths


def pipeline_paths() -> Paths:
    """``Paths()``, with the folders from PIPELINE_DATA / PIPELINE_OUT where set."""
    data = os.environ.get("PIPELINE_DATA")
    out = os.environ.get("PIPELINE_OUT")
    return Paths(Path(data) if data else DATA, Path(out) if out else OUT)


@pytest.fixture(scope="session")
def claim_results() -> dict[str, ClaimResult]:
    return {r.claim.id: r for r in evaluate_claims(pipeline_paths())}
