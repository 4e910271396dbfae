"""pipeline.store.codehash: the code behind a result, found by reading the source."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest

from pipeline.store import codehash


def _package(root: Path) -> Path:
    """A small package named ``pipeline`` under ``root`` (codehash reads ``pipeline.*``)."""
    pkg = root / "pipeline"
    files = {
        "__init__.py": "from pipeline.a import f\n",
        "a.py": "from pipeline import b\n\ndef f():\n    return b.g()\n",
        "b.py": "def g():\n    from pipeline.sub import c\n    return c.h()\n",
        "sub/__init__.py": "",
        "sub/c.py": "import numpy\n\ndef h():\n    return 1\n",
        "lone.py": "X = 1\n",
    }
    for rel, text in files.items():
        (pkg / rel).parent.mkdir(parents=True, exist_ok=True)
        (pkg / rel).write_text(text)
    return pkg


def test_module_closure_follows_imports_inside_functions(tmp_path: Path) -> None:
    pkg = _package(tmp_path)
    assert codehash.module_closure(["pipeline.a"], pkg) == ["pipeline.a", "pipeline.b", "pipeline.sub.c"]
    assert codehash.module_closure(["pipeline.lone"], pkg) == ["pipeline.lone"]
    assert codehash.module_closure(["pipeline.sub"], pkg) == ["pipeline.sub.c"]  # a package: its modules
    with pytest.raises(ModuleNotFoundError):
        codehash.module_closure(["pipeline.nothing"], pkg)


def test_digest_changes_with_the_closure_only(tmp_path: Path) -> None:
    pkg = _package(tmp_path)
    a = codehash.modules_digest(["pipeline.a"], pkg)
    lone = codehash.modules_digest(["pipeline.lone"], pkg)
    (pkg / "sub" / "c.py").write_text("import numpy\n\ndef h():\n    return 2\n")
    assert codehash.modules_digest(["pipeline.a"], pkg) != a
    assert codehash.modules_digest(["pipeline.lone"], pkg) == lone
    # the current_* variants see edits made within one process
    before = codehash.current_modules_digest(["pipeline.a"], pkg)
    (pkg / "b.py").write_text("def g():\n    from pipeline.sub import c\n    return c.h() + 1\n")
    assert codehash.current_modules_digest(["pipeline.a"], pkg) != before


def test_definition_closure_keeps_what_the_roots_reach(tmp_path: Path) -> None:
    pkg = _package(tmp_path)
    fig = tmp_path / "fig.py"
    fig.write_text(
        textwrap.dedent("""
        from pipeline import a
        from pipeline import lone
        K = 3
        CAPTION = "words"

        def helper(x):
            return x * K

        def analyse(raws):
            return helper(a.f())

        def plot(ds):
            return lone.X
    """)
    )
    c = codehash.definition_closure(fig, ["analyse"], pkg)
    assert c.modules == ("pipeline.a", "pipeline.b", "pipeline.sub.c")
    assert any("def helper" in s for s in c.segments) and any(s.startswith("K = 3") for s in c.segments)
    assert not any("CAPTION" in s or "def plot" in s for s in c.segments)
    key = codehash.definitions_digest(fig, ["analyse"], pkg)
    fig.write_text(fig.read_text().replace('"words"', '"other words"').replace("lone.X", "lone.X + 1"))
    assert codehash.definitions_digest(fig, ["analyse"], pkg) == key
    fig.write_text(fig.read_text().replace("K = 3", "K = 4"))
    assert codehash.definitions_digest(fig, ["analyse"], pkg) != key
    with pytest.raises(NameError, match="defines no missing"):
        codehash.definition_closure(fig, ["missing"], pkg)


def test_digest_labels_matter() -> None:
    assert codehash.digest([("a", b"x")]) != codehash.digest([("b", b"x")])
    assert codehash.digest([("a", b"xy")]) != codehash.digest([("a", b"x"), ("a", b"y")])
