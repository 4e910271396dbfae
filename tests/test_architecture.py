"""The package's shape: no import cycle anywhere, subpackages that import only the layers below
them, re-export-only package ``__init__`` files, and a library that knows nothing about the
paper's figures.  Imports are read from the source (``pipeline.store.codehash``), so imports
inside functions count."""

from __future__ import annotations

import ast
import re
from pathlib import Path

from pipeline.store import codehash

PACKAGE = Path(codehash.PACKAGE_DIR)

LAYERS = {
    "scenes": set(),
    "store": set(),
    "engine": {"scenes"},
    "analysis": {"engine", "scenes", "store"},
    "peers": {"engine", "scenes", "store"},
    "workflow": {"peers", "engine", "scenes", "store"},
    "publish": {"workflow", "peers", "engine", "scenes", "store", "analysis"},
}
"""Which subpackages each subpackage may import (besides itself).  The front door
(``pipeline/cli.py``, ``__main__``) may import any."""


def _modules() -> dict[str, Path]:
    out = {}
    for p in sorted(PACKAGE.rglob("*.py")):
        parts = p.relative_to(PACKAGE.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = p
    return out


def _graph() -> dict[str, set[str]]:
    return {name: codehash.imports_of(ast.parse(p.read_bytes())) for name, p in _modules().items()}


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle of the graph (as a path that returns to its start), or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(n: str) -> list[str] | None:
        state[n] = 1
        stack.append(n)
        for d in sorted(graph.get(n, ())):
            if state.get(d) == 1:
                return stack[stack.index(d) :] + [d]
            if d not in state and (found := visit(d)):
                return found
        stack.pop()
        state[n] = 2
        return None

    for n in sorted(graph):
        if n not in state and (found := visit(n)):
            return found
    return None


def test_cycle_finder_finds_a_cycle() -> None:
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None


def test_no_import_cycle() -> None:
    assert _cycle(_graph()) is None


def test_subpackages_import_only_the_layers_below() -> None:
    bad = []
    for name, deps in _graph().items():
        parts = name.split(".")
        if len(parts) < 3:
            continue  # the front door: pipeline.cli, pipeline.__main__
        layer = parts[1]
        for d in deps:
            other = d.split(".")[1]
            if other != layer and other not in LAYERS[layer]:
                bad.append(f"{name} imports {d}")
    assert not bad, bad


def test_package_inits_only_reexport() -> None:
    """Package ``__init__`` files are left out of every code closure, so none may compute:
    only a docstring, imports, ``__all__`` and (top level) the lazy re-export and the numba cache
    folder."""
    for name, path in _modules().items():
        if path.name != "__init__.py" or name == "pipeline":
            continue
        tree = ast.parse(path.read_bytes())
        kinds = {type(s).__name__ for s in tree.body} - {"Expr", "Import", "ImportFrom", "Assign"}
        assert not kinds, f"{path}: {kinds}"


def test_library_knows_no_figure() -> None:
    """No string in the package's code names a figure (``"fig4"``): figures are found, not listed."""
    hits = []
    for path in _modules().values():
        for node in ast.walk(ast.parse(path.read_bytes())):
            if (
                isinstance(node, ast.Constant)
                and isinstance(node.value, str)
                and re.fullmatch(r"(fig\d+|exponents|work_precision)", node.value)
            ):
                hits.append(f"{path.relative_to(PACKAGE.parent)}:{node.lineno}: {node.value!r}")
    assert not hits, hits


MODULE_LINES = 500
FIGURE_LINES = 300
"""A reader takes in a file at once: no library module over ``MODULE_LINES`` lines, no figure file
over ``FIGURE_LINES`` (a larger figure is a package, ``figures/<name>/``, split by job)."""


def test_modules_stay_small() -> None:
    """Every module of the package and every file of ``figures/`` within its size (see
    :data:`FIGURE_LINES`)."""
    figures = PACKAGE.parent / "figures"
    sizes = {p: len(p.read_text(encoding="utf-8").splitlines()) for p in _modules().values()}
    big = [f"{p.relative_to(PACKAGE.parent)}: {n} lines" for p, n in sizes.items() if n > MODULE_LINES]
    for p in sorted(figures.rglob("*.py")):
        n = len(p.read_text(encoding="utf-8").splitlines())
        if n > FIGURE_LINES:
            big.append(f"{p.relative_to(PACKAGE.parent)}: {n} lines")
    assert sizes and not big, big
