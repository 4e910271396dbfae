"""What each claim can detect: every claim has a kind; a claim true by construction says why;
a physics claim names the bite test that shows it failing on a wrong model (a test that exists
and evaluates that claim), or is listed here as still awaiting one."""

from __future__ import annotations

import ast
from pathlib import Path

from pipeline.publish.claims import KINDS, found_claims
from pipeline.workflow import targets
from pipeline.workflow.paths import REPO, Paths

CLAIMS = found_claims(targets.collection(Paths()))

AWAITING_BITE: set[str] = set()
"""Physics claims no test yet shows failing on a wrong model (the report says so for each);
a claim leaves this list when its bite test is written and named in its ``bite``."""


def test_every_claim_has_a_kind() -> None:
    for c in CLAIMS:
        assert c.kind in KINDS, c.id
        assert bool(c.construction) == (c.kind == "by construction"), c.id


def test_every_physics_claim_names_its_bite_test_or_awaits_one() -> None:
    physics = {c.id for c in CLAIMS if c.kind == "physics"}
    assert AWAITING_BITE <= physics, sorted(AWAITING_BITE - physics)
    for c in CLAIMS:
        if c.kind != "physics":
            continue
        assert bool(c.bite) != (c.id in AWAITING_BITE), c.id
        if not c.bite:
            continue
        path, _, name = c.bite.partition("::")
        source = (REPO / Path(path)).read_text(encoding="utf-8")
        tests = {n.name for n in ast.walk(ast.parse(source)) if isinstance(n, ast.FunctionDef)}
        assert name in tests, (c.id, c.bite)
        assert f'"{c.id}"' in source, f"{c.bite} never names {c.id}"
