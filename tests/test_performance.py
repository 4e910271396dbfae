"""docs/performance.md's tables are the ones made from the committed benchmark results
(docs/benchmarks/*.json), so nothing hand-edited drifts from what a benchmark measured, and the
benchmarks' shared record says met and MISSED right.  (That the prose around the tables quotes
none of their numbers is not tested: a hand-written number would match a regenerated one by
chance often enough to fail a correct page.)"""

from __future__ import annotations

import importlib.util
import json
import re
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
DOC = REPO / "docs" / "performance.md"


def _module(name: str):
    spec = importlib.util.spec_from_file_location(f"bench_{name}_module", REPO / "benchmarks" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up by name
    spec.loader.exec_module(module)
    return module


tables = _module("tables")
results = _module("results")


def _noxfile_benchmarks() -> list[str]:
    text = (REPO / "noxfile.py").read_text(encoding="utf-8")
    return re.findall(r'"(\w+)"', re.search(r"^BENCHMARKS = \((.*?)\)", text, re.M).group(1))


def test_the_tables_are_the_committed_results() -> None:
    committed = tables.read_results(REPO / "docs" / "benchmarks")
    text = DOC.read_text(encoding="utf-8")
    assert tables.blocks(text) and set(tables.blocks(text)) == set(committed) == set(_noxfile_benchmarks())
    assert tables.with_tables(text, committed) == text, (
        "run `python benchmarks/tables.py` (or `nox -s bench`)"
    )


def _results(**records) -> dict:
    return {
        "benchmark": "x",
        "command": "python benchmarks/bench_x.py",
        "date": "2026-01-02T03:04:05Z",
        "wall_s": 12.3,
        "machine": {"cpu": "a CPU", "cores": 2, "load_start": [0.5, 0.4, 0.3], "load_end": [1.5, 1, 1]},
        "commit": "0123456789abcdef",
        "dirty": True,
        "records": [{"label": k, **v} for k, v in records.items()],
    }


def test_with_tables_rewrites_only_the_blocks_it_has_results_for() -> None:
    text = (
        f"before 1.23\n{tables.begin('x')}\nSTALE\n{tables.end('x')}\nmiddle\n"
        f"{tables.begin('y')}\nOLD\n{tables.end('y')}\nafter\n"
    )
    new = tables.with_tables(text, {"x": _results(a={"text": "1.5 s", "target": "<= 2 s", "verdict": "met"})})
    assert new.startswith("before 1.23\n") and new.endswith(f"{tables.end('y')}\nafter\n")
    assert "STALE" not in new and "OLD" not in new and "\nmiddle\n" in new
    assert "| a | 1.5 s | <= 2 s | met |" in new
    assert (
        "load average 0.50 at the start and 1.50 at the end; commit 0123456789 with uncommitted changes"
        in new
    )
    assert "Not measured yet: run `nox -s bench` (y)." in new
    assert tables.with_tables(new, {}) != new and tables.with_tables("no block\n", {}) == "no block\n"


@pytest.mark.parametrize(
    ("value", "bounds", "verdict", "target"),
    [
        (1.2, {"at_most": 1.2}, "met", "<= 1.2 s"),
        (1.3, {"at_most": 1.2}, "MISSED", "<= 1.2 s"),
        (2.0, {"at_least": 2.0}, "met", ">= 2 s"),
        (1.9, {"at_least": 2.0}, "MISSED", ">= 2 s"),
        (5.0, {}, "", ""),
    ],
)
def test_a_record_judges_its_target(value: float, bounds: dict, verdict: str, target: str) -> None:
    r = results.Results("x", argv=[]).add("t", value, ".2f", "s", **bounds)
    assert (r.verdict, r.target, r.text) == (verdict, target, f"{value:.2f} s")
    assert r.said == (f"target {target}: {verdict}" if target else "")


def test_results_write_what_was_recorded_and_the_machine(tmp_path: Path) -> None:
    res = results.Results("x", argv=["--quick"])
    res.add("ratio", 1.0 / 3.0, ".2f", at_most=0.5)
    res.check("compiles nothing", False, "3 kernels")
    res.skip("against LAMMPS", "no LAMMPS here", at_most=0.7)
    data = json.loads(res.write(tmp_path).read_text(encoding="utf-8"))
    assert data["command"] == "python benchmarks/bench_x.py --quick"
    assert data["machine"]["cores"] >= 1 and len(data["machine"]["load_start"]) == 3
    assert len(data["commit"]) == 40 or data["commit"] == "unknown"
    ratio, check, skip = data["records"]
    assert (ratio["value"], ratio["text"], ratio["verdict"], ratio["target"]) == (
        0.333333,
        "0.33",
        "met",
        "<= 0.5",
    )
    assert (check["verdict"], check["text"]) == ("MISSED", "3 kernels")
    assert "value" not in skip and "verdict" not in skip and skip["text"] == "skipped: no LAMMPS here"
    assert "| against LAMMPS | skipped: no LAMMPS here | <= 0.7 |  |" in tables.table(data)
