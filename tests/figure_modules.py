"""A figure module of figures/, loaded the way the pipeline loads it, for tests that call a
figure's analysis, numbers or claims directly."""

from __future__ import annotations

import functools
import types

from pipeline.workflow.figures import check_contract, find_figures, load_module
from pipeline.workflow.paths import FIGURES


@functools.cache
def figure_module(name: str) -> types.ModuleType:
    """The module of figure ``name`` (``"fig4"``), loaded once per test session and checked
    against the figure contract."""
    source = find_figures(FIGURES).get(name).source  # <name>.py or <name>/__init__.py
    module = load_module(source, f"_tested_figure_{name}")
    check_contract(module, source)
    return module
