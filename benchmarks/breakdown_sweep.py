"""Where a small sweep member's time goes: ``bench_sweep.py``'s sweep simulated and stored in one
process (``stages.simulate_scenario`` with the serial runner, nothing combined: what ``python -m
pipeline simulate FILE`` does after its imports), with a timer around each step of a member.

    PYTHONPATH=. .venv/bin/python benchmarks/breakdown_sweep.py              # 1e4 members
    PYTHONPATH=. .venv/bin/python benchmarks/breakdown_sweep.py --members 1000

Each row is a function's time summed over the members (its callees included), per member: the
stepping loop (the numba kernel), the observers' start (``Observation.start``), the fixed-step
run (``_run_fixed_step``, what a member's ``wall_time_s`` holds), the member's run with its setup
and named arrays (``run_scene``), with its attributes (``compute_part``), its content digest and
attributes made safe (``prepare_in_place``, the batch's own among them), the batch's packing
(``pack_part``) and writing (``write_variables``), the member keys (``member_texts``) and the
budget checks.  A one-off measurement, not a benchmark with targets: the timers themselves cost
~1 us a call.
"""

from __future__ import annotations

import argparse
import functools
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from bench_sweep import scenario_file

from pipeline.engine import observation
from pipeline.engine import simulate as engine_simulate
from pipeline.engine.integrators import INTEGRATORS
from pipeline.scenes.loading import load_scenario
from pipeline.store import netcdf as store
from pipeline.workflow import batches, runs, stages, warm
from pipeline.workflow.paths import Paths


def timed(spent: dict[str, float], label: str, f: Callable[..., Any]) -> Callable[..., Any]:
    """``f`` adding its time to ``spent[label]``."""

    @functools.wraps(f)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        t0 = time.perf_counter()
        try:
            return f(*args, **kwargs)
        finally:
            spent[label] = spent.get(label, 0.0) + time.perf_counter() - t0

    return wrapper


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--members", type=int, default=10_000)
    args = p.parse_args()
    warm.warm_numba(["bm4/law3"])
    spent: dict[str, float] = {}
    loops = INTEGRATORS["bm4"].loops
    for law, loop in list(loops.items()):
        loops[law] = timed(spent, "stepping loop (numba)", loop)
    start = observation.Observation.start.__func__  # type: ignore[attr-defined]
    observation.Observation.start = classmethod(timed(spent, "observers' start", start))  # type: ignore[method-assign]
    for module, name, label in (
        (engine_simulate, "_run_fixed_step", "fixed-step run (wall_time_s)"),
        (runs, "run_scene", "run with setup and arrays"),
        (runs, "compute_part", "member with attributes"),
        (store, "prepare_in_place", "digest, attributes made safe"),
        (batches, "pack_part", "batch packing"),
        (store, "write_variables", "batch writing (its digest too)"),
        (runs, "member_texts", "member keys"),
        (stages, "check_budgets", "budget checks"),
    ):
        setattr(module, name, timed(spent, label, getattr(module, name)))
    with tempfile.TemporaryDirectory(prefix="breakdown_sweep_") as tmp:
        root = Path(tmp)
        t0 = time.perf_counter()
        sc = load_scenario(scenario_file(root, args.members))
        spent["scenario loading"] = time.perf_counter() - t0
        n = sum(len(g.members) for g in sc.groups.values())
        t0 = time.perf_counter()
        stages.simulate_scenario(sc, Paths(data=root / "data", out=root / "out"), combined=False)
        total = time.perf_counter() - t0
    print(f"{n} members: simulated and stored in {total:.2f} s ({1e6 * total / n:.0f} us a member)")
    print("| step (its callees included) | total | per member |\n|---|---|---|")
    for label, seconds in sorted(spent.items(), key=lambda kv: -kv[1]):
        print(f"| {label} | {seconds:.2f} s | {1e6 * seconds / n:.1f} us |")


if __name__ == "__main__":
    main()
