"""docs/performance.md's tables, made from the benchmarks' results files (``<name>.json``, written
by ``benchmarks/results.py``): each table sits between two markers,

    <!-- bench engine: made from docs/benchmarks/engine.json by `nox -s bench`; do not edit -->
    ...
    <!-- end of bench engine -->

and is rewritten whole; the text around the markers is left as it is.

    python benchmarks/tables.py [FOLDER]     (FOLDER: docs/benchmarks; ``nox -s bench`` runs it last)

A table: one line on the run (its command, date, CPU, cores, load average at its start and end,
commit, wall time), then every number the benchmark recorded, its target and met or MISSED.
"""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "performance.md"
RESULTS = ROOT / "docs" / "benchmarks"
BLOCK = re.compile(r"^<!-- bench (\w+): [^\n]*-->\n.*?^<!-- end of bench \1 -->$", re.S | re.M)


def begin(name: str) -> str:
    return f"<!-- bench {name}: made from docs/benchmarks/{name}.json by `nox -s bench`; do not edit -->"


def end(name: str) -> str:
    return f"<!-- end of bench {name} -->"


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|")


def _load(values: list[float]) -> str:
    return f"{values[0]:.2f}" if values else "unknown"


def table(results: dict) -> str:
    """The Markdown of one benchmark's results: the line on the run, then the table."""
    m = results["machine"]
    commit = results["commit"][:10] + (" with uncommitted changes" if results.get("dirty") else "")
    head = (
        f"`{results['command']}`, {results['date'][:10]}: {m['cpu']}, {m['cores']} cores, load average "
        f"{_load(m['load_start'])} at the start and {_load(m['load_end'])} at the end; commit {commit}; "
        f"{results['wall_s']:.0f} s."
    )
    lines = [head, "", "| measured | value | target | |", "|---|---:|---|---|"]
    for r in results["records"]:
        cells = (r["label"], r["text"], r.get("target", ""), r.get("verdict", ""))
        lines.append("| " + " | ".join(_cell(c) for c in cells) + " |")
    return "\n".join(lines)


def block(name: str, results: dict | None) -> str:
    """The whole block of benchmark ``name``, markers included (no results: says so)."""
    body = table(results) if results is not None else f"Not measured yet: run `nox -s bench` ({name})."
    return f"{begin(name)}\n{body}\n{end(name)}"


def read_results(folder: Path) -> dict[str, dict]:
    """``{name: results}`` of every ``<name>.json`` in ``folder``."""
    return {p.stem: json.loads(p.read_text(encoding="utf-8")) for p in sorted(Path(folder).glob("*.json"))}


def blocks(text: str) -> list[str]:
    """The names of the benchmark blocks of ``text``, in order."""
    return [m.group(1) for m in BLOCK.finditer(text)]


def with_tables(text: str, results: dict[str, dict]) -> str:
    """``text`` with every benchmark block made from ``results``; the rest unchanged."""
    return BLOCK.sub(lambda m: block(m.group(1), results.get(m.group(1))), text)


def main(argv: list[str]) -> int:
    folder = Path(argv[0]) if argv else RESULTS
    results = read_results(folder)
    text = DOC.read_text(encoding="utf-8")
    missing = [name for name in results if name not in blocks(text)]
    new = with_tables(text, results)
    if new != text:
        DOC.write_text(new, encoding="utf-8")
    print(
        f"{DOC.relative_to(ROOT)}: {len(blocks(text))} tables from {folder}"
        + (" (changed)" if new != text else "")
    )
    if missing:
        print(f"no table in {DOC.name} for: {', '.join(missing)} (add its markers: {begin(missing[0])})")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
