"""Benchmark: a large sweep of small scenes, end to end -- serial, on a dask LocalCluster, and
``plan`` -- against the physics it contains (the engine time summed over its members).

    PYTHONPATH=. .venv/bin/python benchmarks/bench_sweep.py                  # 1e4 members, 2 workers
    PYTHONPATH=. .venv/bin/python benchmarks/bench_sweep.py --members 1000 --plan-members 10000

The sweep: 2 strikers on 20 grains to t = 10, peaks at every contact, gap x v0 grid.  Each run
starts from an empty data folder with a warm numba cache (and, for a whole process, the
project's bytecode cached, as Python does by default).  Measured, in one run:

* ``serial``: ``stages.simulate_scenario`` (cache lookup, simulate, store, combine) with the
  serial runner, against ``engine``, the members' own ``wall_time_s`` summed (target <= 1.5x);
* ``whole process``: ``python -m pipeline simulate`` of the sweep in a fresh process (start,
  imports, kernels loaded, the runs, the files written, exit), against the engine time its
  members recorded (target <= 1.3x); ``floor``: the same process for a sweep of 4 such
  members (what any sweep's process costs before its members: start, imports, kernels loaded),
  against the large sweep's engine time (the least its ratio can be); ``beyond the floor, per
  member``: the whole process less the floor, per member, against the engine time per member
  (the ratio a sweep tends to as it grows);
* ``dask``: the same on a warm 2-worker LocalCluster (target <= 0.8x serial); ``with start``
  adds starting the cluster and loading the kernels on its workers; ``tasks' span`` is the
  workers' busy time alone (first task start to last task end), the steady state without the
  client's share (cache lookup, submitting, combining); ``a worker's time per member`` is the
  tasks' compute time summed, per member, against the serial runner's: above 1x the workers do
  not have a core each (other processes on the machine);
* ``plan``: ``python -m pipeline plan`` in-process (load, keys, cache lookup, budgets, the
  listing) on a sweep of ``--plan-members`` members, with nothing cached and then all cached
  (every batch file there by name: empty files, since ``plan`` reads none; the keys computed);
* disk: files and bytes left in ``data/raw`` per member.

It prints a Markdown table: each ratio with its target, ``met`` or ``MISSED``.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from results import Results, process_env

from pipeline import cli
from pipeline.scenes.loading import load_scenario
from pipeline.scenes.scenario import Scenario
from pipeline.workflow import cache_keys, runners, runs, stages, sweep, warm
from pipeline.workflow.paths import Paths

SCENARIO = """\
title: "bench: {n} small scenes, gap x v0"
defaults:
  chain: {{grains: 20, mass: 1.0, diameter: 1.0}}
  strikers: {{count: 2, mass: 1.0, velocity: 1.0, gaps: [0.0]}}
  law: {{P: 10.0, n: 1.5}}
  method: {{integrator: bm4, dt_natural: 0.025}}
  tolerance: {{energy: 1.0e-6}}
  stop: {{time: 10}}
  record:
    peaks: {{contacts: chain, threshold: 1.0e-3}}
scenes:
  grid:
    description: "2 strikers, 20 grains, gap x v0 swept"
    sweep:
      - {{dim: gap, path: strikers.gaps.0, linspace: [0.0, 1.5, {gaps}]}}
      - {{dim: v0, path: strikers.velocity, linspace: [0.5, 1.5, {v0s}]}}
"""


def scenario_file(folder: Path, members: int) -> Path:
    """A scenario file of about ``members`` members (gap x v0, 100 velocities at most)."""
    v0s = min(100, members)
    gaps = max(1, math.ceil(members / v0s))
    path = folder / f"bench_sweep_{gaps * v0s}.yaml"
    path.write_text(SCENARIO.format(n=gaps * v0s, gaps=gaps, v0s=v0s))
    return path


def fresh(root: Path, name: str) -> Paths:
    shutil.rmtree(root / name, ignore_errors=True)
    return Paths(data=root / name / "data", out=root / name / "out")


def disk(paths: Paths) -> tuple[int, int]:
    """(files, bytes) under ``data/raw``."""
    files = [p for p in (paths.data / "raw").rglob("*") if p.is_file()]
    return len(files), sum(p.stat().st_size for p in files)


def run(sc: Scenario, paths: Paths, runner: runners.MemberRunner) -> tuple[float, float]:
    """(end-to-end seconds, engine seconds summed over the members)."""
    t0 = time.perf_counter()
    raws = stages.simulate_scenario(sc, paths, runner=runner)
    wall = time.perf_counter() - t0
    engine = sum(float(np.nansum(ds["run_wall_time_s"].values)) for ds in raws.values())
    return wall, engine


def time_dask(sc: Scenario, root: Path, workers: int) -> tuple[float, float, float, float]:
    """(total incl. cluster start and worker warm-up, sweep alone, the workers' busy span: from
    the first task's start to the last one's end, the tasks' compute time summed over workers;
    both by dask's task stream)."""
    from distributed import Client, LocalCluster, get_task_stream

    paths = fresh(root, "dask")
    t0 = time.perf_counter()
    with (
        LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address="127.0.0.1:0"
        ) as cluster,
        Client(cluster) as client,
    ):
        client.run(warm.warm_numba, ["bm4/law3"])
        t1 = time.perf_counter()
        with get_task_stream(client) as ts:
            alone, _ = run(sc, paths, sweep.DaskRunner(client=client, local_below=0, progress=False))
    spans = [s for t in ts.data for s in t["startstops"] if s["action"] == "compute"]
    busy = max(s["stop"] for s in spans) - min(s["start"] for s in spans) if spans else math.nan
    return t1 - t0 + alone, alone, busy, sum(s["stop"] - s["start"] for s in spans)


def time_process(path: Path, root: Path) -> tuple[float, float]:
    """(whole-process seconds, engine seconds summed over the members) of ``python -m pipeline
    simulate path`` into an empty data folder (the engine time read back from what it stored)."""
    paths = fresh(root, "process")
    t0 = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "pipeline", "--data", str(paths.data), "simulate", str(path)],
        check=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,  # its progress bar
        env=process_env(),
    )
    wall = time.perf_counter() - t0
    raws = stages.simulate_scenario(load_scenario(path), paths, runner=runners.run_batches_serial)
    return wall, sum(float(np.nansum(ds["run_wall_time_s"].values)) for ds in raws.values())


def time_plan(path: Path, root: Path) -> tuple[float, float]:
    """(wall, CPU) seconds of ``python -m pipeline plan <path>`` in this process (output
    discarded); CPU time is what a shared machine's load does not inflate much."""
    t0, c0 = time.perf_counter(), time.process_time()
    with contextlib.redirect_stdout(io.StringIO()):
        code = cli.main(["--data", str(root / "plan"), "plan", str(path)])
    if code != 0:
        raise SystemExit(f"plan exited {code}")
    return time.perf_counter() - t0, time.process_time() - c0


def mark_cached(path: Path, root: Path) -> None:
    """Make every member of the scenario at ``path`` count as cached for ``plan`` in
    ``root / "plan"``: an empty file of each batch's expected name (``plan`` looks the batches
    up by name and reads none; simulating 1e5 members would take minutes)."""
    sc = load_scenario(path)
    paths = Paths(data=root / "plan", out=root / "plan-out")
    engine = cache_keys.engine_key()
    for b in runs.scenario_batches(sc):
        keys = cache_keys.member_keys(b.members, engine, sc.groups[b.group].base)
        target = cache_keys.batch_path(sc, b, paths, keys)
        target.parent.mkdir(parents=True, exist_ok=True)
        target.touch()


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--members", type=int, default=10_000)
    p.add_argument("--plan-members", type=int, default=100_000)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--no-dask", action="store_true", help="leave out the cluster run")
    args = p.parse_args()
    results = Results("sweep")
    add = results.add
    warm.warm_numba(["bm4/law3"])
    with tempfile.TemporaryDirectory(prefix="bench_sweep_") as tmp:
        root = Path(tmp)
        sc = load_scenario(scenario_file(root, args.members))
        n = sum(len(g.members) for g in sc.groups.values())
        print(f"sweep: {sc.title}; {os.cpu_count()} CPUs; load average {os.getloadavg()[0]:.1f}")
        paths = fresh(root, "serial")
        serial, engine = run(sc, paths, runners.run_batches_serial)
        files, size = disk(paths)
        time_process(scenario_file(root, 4), root)  # warm: the project's bytecode
        whole, whole_engine = time_process(scenario_file(root, args.members), root)
        floor = min(time_process(scenario_file(root, 4), root)[0] for _ in range(3))
        # (measure, ratio or None): each a record; the target is the ratio's, else the measure's
        rows = [
            (
                add("engine time, summed over members", engine, ".2f", "s"),
                add("engine time per member", 1e3 * engine / n, ".3f", "ms"),
            ),
            (
                add("serial, end to end", serial, ".2f", "s"),
                add("serial / engine", serial / engine, ".2f", at_most=1.5),
            ),
            (
                add("whole process (python -m pipeline simulate)", whole, ".2f", "s"),
                add("whole process / its engine time", whole / whole_engine, ".2f", at_most=1.3),
            ),
            (
                add("floor: whole process of a 4-member sweep", floor, ".2f", "s"),
                add("floor / the large sweep's engine time", floor / whole_engine, ".2f"),
            ),
            (
                add("whole process beyond the floor, per member", 1e3 * (whole - floor) / n, ".3f", "ms"),
                add("beyond the floor / engine, per member", (whole - floor) / whole_engine, ".2f"),
            ),
        ]
        if not args.no_dask:
            total, alone, busy, computing = time_dask(sc, root, args.workers)
            w = f"dask {args.workers} workers"
            rows += [
                (
                    add(f"{w}, sweep", alone, ".2f", "s"),
                    add(f"{w}, sweep / serial", alone / serial, ".2f", at_most=0.8),
                ),
                (
                    add(f"{w}, with start", total, ".2f", "s"),
                    add(f"{w}, with start / serial", total / serial, ".2f"),
                ),
                (
                    add(f"{w}, tasks' span (steady state)", busy, ".2f", "s"),
                    add(f"{w}, tasks' span / serial", busy / serial, ".2f"),
                ),
                (
                    add("dask, a worker's time per member", 1e3 * computing / n, ".3f", "ms"),
                    add("dask, a worker's time / serial's (1: a core each)", computing / serial, ".2f"),
                ),
            ]
        plan_file = scenario_file(root, args.plan_members)
        plan, plan_cpu = time_plan(plan_file, root)
        mark_cached(plan_file, root)
        cached, cached_cpu = time_plan(plan_file, root)
        m = args.plan_members
        rows += [
            (add(f"plan, {m} members", plan, ".2f", "s", at_most=5.0), None),
            (add(f"plan, {m} members, CPU time", plan_cpu, ".2f", "s"), None),
            (add(f"plan, {m} members cached", cached, ".2f", "s", at_most=5.0), None),
            (add(f"plan, {m} members cached, CPU time", cached_cpu, ".2f", "s"), None),
            (add("data/raw files", files, "d"), add("data/raw files per member", files / n, ".4f")),
            (
                add("data/raw bytes", size / 2**20, ".1f", "MiB"),
                add("data/raw bytes per member", size / n / 1024, ".2f", "KiB"),
            ),
        ]
        print(f"{n} members; load average now {os.getloadavg()[0]:.1f}")
        print("| measure | value | ratio | target | |\n|---|---|---|---|---|")
        for measure, ratio in rows:
            judged = ratio if ratio is not None and ratio.target else measure
            cells = (measure.label, measure.text, ratio.text if ratio else "", judged.target, judged.verdict)
            print("| " + " | ".join(cells) + " |")
    results.write()


if __name__ == "__main__":
    main()
