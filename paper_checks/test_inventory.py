"""The inventory of the paper's assertions (``paper_checks/inventory.yaml``, shown in the
replication report) and the claims agree: every claim id it names is a claim the pipeline
finds, and every claim the pipeline finds checks some assertion of it."""

from __future__ import annotations

from pipeline.publish.claims import found_claims
from pipeline.publish.report import load_inventory
from pipeline.workflow import targets
from pipeline.workflow.paths import Paths

FIGURES = targets.collection(Paths())
ROWS = load_inventory(FIGURES.folder, FIGURES.inventory)
FOUND = {c.id for c in found_claims(FIGURES)}


def test_inventory_is_the_collections() -> None:
    assert FIGURES.inventory and ROWS, "figures/paper.py gives no INVENTORY"


def test_every_inventory_claim_exists() -> None:
    named = [(r["section"], i) for r in ROWS for i in r.get("claims", [])]
    unknown = [f"{section}: {i}" for section, i in named if i not in FOUND]
    assert not unknown, f"inventory names claims the pipeline does not find: {unknown}"


def test_every_claim_is_in_the_inventory() -> None:
    named = {i for r in ROWS for i in r.get("claims", [])}
    assert not FOUND - named, f"claims that check no assertion of the inventory: {sorted(FOUND - named)}"


def test_untestable_rows_say_why() -> None:
    assert all(str(r["not_testable"]).strip() for r in ROWS if "not_testable" in r)
