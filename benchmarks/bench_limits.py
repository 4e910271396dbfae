"""How long the runs and refusals that must be quick take: the time expectations the unit tests
leave to a benchmark (they assert the behaviour: a run finishes, a run is refused before it
starts, an unreachable cluster is an error).

    python benchmarks/bench_limits.py            (about half a minute on 2 cores)

Each row is measured in this run, as the median of a few repeats after a warm-up call (numba
kernels compiled, modules imported), beside its target, and printed as met or MISSED:

* 1e7 steps of the paper's integrator (gear4) on 10 grains: <= 15 s;
* a step just over the stability guard, on a scene of about 1e13 steps: refused in <= 0.5 s
  (before any stepping or allocation);
* a run that would take years or not fit in memory, refused by the budget: <= 2 s;
* the command line refusing such a run: <= 10 s;
* planning a 300 x 300 sweep (90000 members, nothing computed): <= 10 s;
* an unreachable dask scheduler (1 s connect timeout, two addresses): <= 15 s.
"""

from __future__ import annotations

import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import pipeline  # noqa: F401  (first: it points numba's cache at a folder named after the kernels' sources)

# isort: split
import contextlib
import io

from results import Results

from pipeline.analysis import stiff_cases as sc
from pipeline.cli import main
from pipeline.engine import budget
from pipeline.engine.outcome import SimulationError
from pipeline.engine.simulate import simulate
from pipeline.scenes.loading import load_scenario
from pipeline.workflow.clusters import ClusterError, connect
from pipeline.workflow.paths import FIGURES

REPEATS = 3


def median_time(fn: Callable[[], object], repeats: int = REPEATS) -> float:
    """Median wall time of ``fn`` over ``repeats`` calls after one untimed call."""
    fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def long_run() -> None:
    rows = sc.family_long_run(10_000_000, ("gear4",))
    assert all(r.ok for r in rows), [r.measured for r in rows]


def guard_refusal() -> None:
    scene = sc.guard_scene("gear4", sc.GUARD_OVER, 2)
    huge = scene.model_copy(update={"stop": scene.stop.model_copy(update={"time": 1e12})})
    try:
        simulate(huge)
    except SimulationError:
        return
    raise AssertionError("not refused")


def _scene_file(folder: Path, body: str, name: str) -> Path:
    path = folder / name
    path.write_text(f"extends: {FIGURES / 'paper.yaml'}\nscenes:\n  s:\n" + body)
    return path


def budget_refusal(folder: Path) -> Callable[[], None]:
    scene = (
        load_scenario(
            _scene_file(folder, "    chain: {grains: 10}\n    stop: {time: 1.0e+9}\n", "budget.yaml")
        )
        .groups["s"]
        .members[0]
        .scene
    )

    def run() -> None:
        try:
            budget.check(scene, budget.Budget(memory_bytes=3e9, wall_time_s=budget.DEFAULT_WALL_TIME_S))
        except budget.BudgetError:
            return
        raise AssertionError("not refused")

    return run


def cli_refusal(folder: Path) -> Callable[[], None]:
    f = _scene_file(
        folder, "    chain: {grains: 10}\n    method: {dt: 1.0e-30}\n    stop: {time: 5}\n", "cli.yaml"
    )

    def run() -> None:
        with contextlib.redirect_stderr(io.StringIO()):
            code = main(["--data", str(folder / "data"), "--out", str(folder / "out"), "simulate", str(f)])
        assert code == 1

    return run


def sweep_plan(folder: Path) -> Callable[[], None]:
    f = _scene_file(
        folder,
        "    chain: {grains: 20}\n    strikers: {count: 2}\n    stop: {time: 5}\n"
        "    record: {peaks: {contacts: chain}}\n    sweep:\n"
        "      - {dim: v, path: strikers.velocity, logspace: [-2, 2, 300]}\n"
        "      - {dim: g, path: strikers.gaps.0, linspace: [0, 1, 300]}\n",
        "sweep.yaml",
    )

    def run() -> None:
        with contextlib.redirect_stdout(io.StringIO()):
            assert main(["--data", str(folder / "data"), "plan", str(f)]) == 0

    return run


def unreachable_scheduler() -> None:
    for address in ("tcp://127.0.0.1:9", "not a url"):
        try:
            connect(address, timeout=1)
        except ClusterError:
            continue
        raise AssertionError(f"{address} reached")


def main_bench() -> int:
    results = Results("limits")
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        rows = [
            ("1e7 gear4 steps, 10 grains", long_run, 15.0, 1),
            ("step over the guard, ~1e13 steps: refused", guard_refusal, 0.5, REPEATS),
            ("run of years refused by the budget", budget_refusal(folder), 2.0, REPEATS),
            ("the command line refusing it", cli_refusal(folder), 10.0, REPEATS),
            ("plan of a 300 x 300 sweep", sweep_plan(folder), 10.0, 1),
            ("unreachable scheduler (1 s timeout, x2)", unreachable_scheduler, 15.0, 1),
        ]
        print(f"{'case':45s} {'median s':>10s} {'target s':>10s}")
        for label, fn, target, repeats in rows:
            r = results.add(label, median_time(fn, repeats), ".3g", "s", at_most=target)
            print(f"{label:45s} {r.value:10.3g} {target:10.3g}  {r.verdict}")
    results.write()
    return 0


if __name__ == "__main__":
    sys.exit(main_bench())
