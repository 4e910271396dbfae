"""The one catalogue of shared coordinates and variables (pipeline.store.variables.SHARED)."""

from __future__ import annotations

import pytest

from pipeline.store.variables import SHARED, Variable, shared
from pipeline.workflow import targets
from pipeline.workflow.paths import Paths


def test_shared_declarations_carry_the_catalogue_units_and_names() -> None:
    got = shared("contact", "gap", dims={"gap": ("member",)})
    assert got["contact"] == Variable(("contact",), "1", SHARED["contact"].long_name)
    assert got["gap"] == Variable(("member",), "grain diameters", SHARED["gap"].long_name)
    with pytest.raises(KeyError, match="not in the shared catalogue: speed"):
        shared("speed")


def test_no_figure_declares_a_shared_name_its_own_way() -> None:
    """Every figure that declares a catalogued name declares it with the catalogue's units and
    long name (the drift this catches: ``contact`` in units "1" in one figure, none in another)."""
    figures = targets.collection(Paths())
    seen = 0
    for f in figures.figures:
        for name, var in f.variables.items():
            if name in SHARED:
                seen += 1
                assert (var.units, var.long_name) == (SHARED[name].units, SHARED[name].long_name), (
                    f.name,
                    name,
                )
    assert seen >= 10
