"""What a benchmark measured, with its targets: one record per number, printed by the benchmark and
written at its end as one JSON file (``<benchmark>.json``) with the machine it ran on.

    results = Results("engine")
    r = results.add("force loop / floor", 1.05, ".2f", at_most=1.2)
    print(f"force loop / floor = {r.text}   {r.said}")        # 1.05   target <= 1.2: met
    results.write()

The file goes to the folder ``$BENCH_RESULTS`` names (``nox -s bench``: ``docs/benchmarks/``, from
which ``benchmarks/tables.py`` writes the tables of ``docs/performance.md``), else to
``benchmarks/out/`` (ignored by git).  The machine: the CPU's model, its cores, the load average
(1, 5 and 15 minutes) when the benchmark started and when it ended, the date (UTC), the commit
at the start (``pipeline.store.provenance.code_version``: ``dirty`` when the tree had uncommitted
changes),
the benchmark's command line and wall time.  A shared machine's load moves the timings; the
ratios measured side by side move much less.
"""

from __future__ import annotations

import json
import os
import sys
import time
from dataclasses import asdict, dataclass
from datetime import UTC, datetime
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from pipeline.store import atomic, provenance  # noqa: E402

RESULTS_ENV = "BENCH_RESULTS"
OUTPUTS = ("data", "docs/benchmarks", "docs/performance.md", "benchmarks/out")
"""What the benchmarks write (paths from the repository root), left out of the clean-tree check."""
DEFAULT_FOLDER = ROOT / "benchmarks" / "out"
MET, MISSED = "met", "MISSED"


def process_env(path: Path | None = ROOT, **extra: str) -> dict[str, str]:
    """The environment of a timed child process: this one's, with ``PYTHONPATH`` set to ``path``
    (removed when None) and ``extra`` added, and Python's default of caching bytecode restored.
    A machine that sets ``PYTHONDONTWRITEBYTECODE`` (some CI images do) would make every timed
    process compile the project's modules from source (~0.1 s), which a user's Python does not."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONDONTWRITEBYTECODE")}
    if path is not None:
        env["PYTHONPATH"] = str(path)
    return {**env, **extra}


@dataclass(frozen=True)
class Record:
    """One measured number (or a skip): ``value`` in ``unit``, ``text`` as printed, the target
    (``at_most`` / ``at_least``, in the same unit) and the verdict (``met``, ``MISSED``, or ``""``
    with no target or when skipped, ``skipped`` then saying why)."""

    label: str
    value: float | None
    text: str
    unit: str = ""
    at_most: float | None = None
    at_least: float | None = None
    verdict: str = ""
    skipped: str = ""

    @property
    def target(self) -> str:
        """The target as a reader reads it (``<= 1.2``), or ``""``."""
        if self.at_most is not None:
            return f"<= {self.at_most:g}{self.unit and ' ' + self.unit}"
        if self.at_least is not None:
            return f">= {self.at_least:g}{self.unit and ' ' + self.unit}"
        return ""

    @property
    def said(self) -> str:
        """``target <= 1.2: met`` (``""`` without a target)."""
        return f"target {self.target}: {self.verdict}" if self.target and self.verdict else ""


def verdict(value: float, at_most: float | None = None, at_least: float | None = None) -> str:
    """``met`` or ``MISSED`` for ``value`` against its bound (``""`` without one)."""
    if at_most is not None:
        return MET if value <= at_most else MISSED
    if at_least is not None:
        return MET if value >= at_least else MISSED
    return ""


def _compact(r: Record) -> dict:
    """A record as JSON: its fields that are set, ``value`` to 6 significant digits, the target."""
    d = {k: v for k, v in asdict(r).items() if v not in (None, "")}
    if r.value is not None:
        d["value"] = float(f"{r.value:.6g}")
    return {**d, **({"target": r.target} if r.target else {})}


class Results:
    """The records of one benchmark run, in the order measured, and the machine it ran on."""

    def __init__(self, benchmark: str, argv: list[str] | None = None) -> None:
        self.benchmark = benchmark
        self.argv = list(sys.argv[1:] if argv is None else argv)
        self.records: list[Record] = []
        self._t0 = time.perf_counter()
        self._started = datetime.now(UTC)
        self._load = os.getloadavg()
        # the code this run imported; the benchmarks' own outputs (results, tables) do not make
        # the tree unclean: a run of every benchmark writes them one after the other
        self._version = provenance.code_version(ROOT, outputs=OUTPUTS)

    def add(
        self,
        label: str,
        value: float,
        fmt: str = ".3g",
        unit: str = "",
        at_most: float | None = None,
        at_least: float | None = None,
    ) -> Record:
        """Record ``value`` (printed with ``fmt``, in ``unit``), with its target if it has one."""
        text = f"{value:{fmt}}" + (f" {unit}" if unit else "")
        r = Record(label, float(value), text, unit, at_most, at_least, verdict(value, at_most, at_least))
        self.records.append(r)
        return r

    def check(self, label: str, ok: bool, text: str) -> Record:
        """Record a yes/no target (``text`` says what was found), met when ``ok``."""
        r = Record(label, float(ok), text, verdict=MET if ok else MISSED)
        self.records.append(r)
        return r

    def skip(
        self, label: str, why: str, at_most: float | None = None, at_least: float | None = None
    ) -> Record:
        """Record a measurement that could not be made here, and why."""
        r = Record(label, None, f"skipped: {why}", at_most=at_most, at_least=at_least, skipped=why)
        self.records.append(r)
        return r

    def as_dict(self) -> dict:
        version, end = self._version, os.getloadavg()
        return {
            "benchmark": self.benchmark,
            "command": " ".join(["python", f"benchmarks/bench_{self.benchmark}.py", *self.argv]),
            "date": self._started.strftime("%Y-%m-%dT%H:%M:%SZ"),
            "wall_s": round(time.perf_counter() - self._t0, 1),
            "machine": {
                "cpu": provenance.cpu_model(),
                "cores": os.cpu_count(),
                "load_start": [round(x, 2) for x in self._load],
                "load_end": [round(x, 2) for x in end],
            },
            "commit": version["commit"],
            "dirty": bool(version["dirty"]),
            "records": [_compact(r) for r in self.records],
        }

    def write(self, folder: Path | None = None) -> Path:
        """Write ``<benchmark>.json`` into ``folder`` (default: ``$BENCH_RESULTS``, else
        ``benchmarks/out/``) and say where."""
        folder = Path(folder or os.environ.get(RESULTS_ENV) or DEFAULT_FOLDER)
        folder.mkdir(parents=True, exist_ok=True)
        path = atomic.write_text(folder / f"{self.benchmark}.json", _json(self.as_dict()))
        print(f"results: {path}")
        return path


def _json(d: dict) -> str:
    """``d`` as JSON, one record a line (a small file that diffs well)."""
    head = json.dumps({k: v for k, v in d.items() if k != "records"}, indent=1)
    rows = ",\n".join("  " + json.dumps(r) for r in d["records"])
    return head[:-2] + ',\n "records": [\n' + rows + "\n ]\n}\n"
