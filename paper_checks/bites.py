"""What the bite tests share: run a figure's claims on scenario variants in a temporary folder,
and break the model the engine builds while the scene still says it is intact."""

from __future__ import annotations

import dataclasses
import shutil
from collections.abc import Mapping
from pathlib import Path

import pytest

from pipeline.engine import chain
from pipeline.publish.claims import ClaimResult, evaluate_claims, found_claims
from pipeline.workflow import targets
from pipeline.workflow.figures import copy_module
from pipeline.workflow.paths import FIGURES, Paths

CLAIMS = {c.id: c for c in found_claims(targets.collection(Paths()))}
"""Every claim of the figures, by id."""


def run_variants(folder: Path, texts: Mapping[str, str], ids: tuple[str, ...]) -> dict[str, ClaimResult]:
    """The claims ``ids`` on the scenario ``texts`` ({figure stem: YAML}), each beside a copy of
    its figure module and the collection's files, in ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    for stem, text in texts.items():
        (folder / f"{stem}.yaml").write_text(text, encoding="utf-8")
        copy_module(FIGURES, stem, folder)
    for name in ("paper.py", "paper.yaml"):
        shutil.copy(FIGURES / name, folder / name)
    results = evaluate_claims(Paths(folder / "data", folder / "out", folder), [CLAIMS[i] for i in ids])
    return {r.claim.id: r for r in results}


def statuses(results: dict[str, ClaimResult]) -> dict[str, str]:
    return {i: r.status for i, r in results.items()}


def notes(results: dict[str, ClaimResult]) -> list[str]:
    """One line per claim: status, reason and the measurement's note (for assertion messages)."""
    return [
        f"{i}: {r.status} {r.reason} {r.measurement.note if r.measurement else ''}"
        for i, r in results.items()
    ]


def wrong_bodies(
    monkeypatch: pytest.MonkeyPatch,
    *,
    striker_gap: float | None = None,
    dn: float = 0.0,
    striker_mass: float = 1.0,
) -> None:
    """Break the model the engine builds: ``striker_gap`` the free distance between every two
    consecutive strikers (whatever the scene says), ``dn`` added to the force exponent,
    ``striker_mass`` multiplying the strikers' masses."""
    right = chain.build_bodies

    def wrong(scene):
        bodies = right(scene)
        gap = bodies.gap.copy()
        if striker_gap is not None:
            gap[: bodies.strikers - 1] = striker_gap  # internal contacts between strikers
        mass = bodies.mass.copy()
        mass[: bodies.strikers] *= striker_mass
        return dataclasses.replace(bodies, gap=gap, n=bodies.n + dn, mass=mass)

    monkeypatch.setattr(chain, "build_bodies", wrong)
