"""Benchmark: a large sweep of small scenes, end to end -- serial, on a dask LocalCluster, and
``plan`` -- against the physics it contains (the engine time summed over its members).

    PYTHONPATH=. .venv/bin/python benchmarks/bench_sweep.py                  # 1e4 members, 2 workers
    PYTHONPATH=. .venv/bin/python benchmarks/bench_sweep.py --members 1000 --plan-members 10000

The sweep: 2 strikers on 20 grains to t = 10, peaks at every contact, gap x v0 grid.  Each run
starts from an empty data folder with a warm numba cache.  Measured, in one run:

* ``serial``: ``stages.simulate_scenario`` (cache lookup, simulate, store, combine) with the
  serial runner, against ``engine``, the members' own ``wall_time_s`` summed (target <= 1.5x);
* ``whole process``: ``python -m pipeline simulate`` of the sweep in a fresh process (start,
  imports, kernels loaded, the runs, the files written, exit), against the engine time its
  members recorded (target <= 1.3x);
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

from pipeline import cli
from pipeline.scenes.loading import Scenario, load_scenario
from pipeline.workflow import stages, sweep, warm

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


def fresh(root: Path, name: str) -> stages.Paths:
    shutil.rmtree(root / name, ignore_errors=True)
    return stages.Paths(data=root / name / "data", out=root / name / "out")


def disk(paths: stages.Paths) -> tuple[int, int]:
    """(files, bytes) under ``data/raw``."""
    files = [p for p in (paths.data / "raw").rglob("*") if p.is_file()]
    return len(files), sum(p.stat().st_size for p in files)


def run(sc: Scenario, paths: stages.Paths, runner: stages.MemberRunner) -> tuple[float, float]:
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
        env={**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1])},
    )
    wall = time.perf_counter() - t0
    raws = stages.simulate_scenario(load_scenario(path), paths, runner=stages.run_batches_serial)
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
    paths = stages.Paths(data=root / "plan", out=root / "plan-out")
    engine = stages.engine_key()
    for b in stages.scenario_batches(sc):
        keys = stages.member_keys(b.members, engine, sc.groups[b.group].base)
        target = stages.batch_path(sc, b, paths, keys)
        target.parent.mkdir(parents=True, exist_ok=True)
        target.touch()


def verdict(value: float, target: float) -> str:
    return "met" if value <= target else "MISSED"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--members", type=int, default=10_000)
    p.add_argument("--plan-members", type=int, default=100_000)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--no-dask", action="store_true", help="leave out the cluster run")
    args = p.parse_args()
    warm.warm_numba(["bm4/law3"])
    with tempfile.TemporaryDirectory(prefix="bench_sweep_") as tmp:
        root = Path(tmp)
        sc = load_scenario(scenario_file(root, args.members))
        n = sum(len(g.members) for g in sc.groups.values())
        print(f"sweep: {sc.title}; {os.cpu_count()} CPUs; load average {os.getloadavg()[0]:.1f}")
        paths = fresh(root, "serial")
        serial, engine = run(sc, paths, stages.run_batches_serial)
        files, size = disk(paths)
        whole, whole_engine = time_process(scenario_file(root, args.members), root)
        # (measure, value, ratio, target, verdict)
        rows = [
            (
                "engine time, summed over members",
                f"{engine:.2f} s",
                f"{1e3 * engine / n:.3f} ms/member",
                "",
                "",
            ),
            (
                "serial, end to end",
                f"{serial:.2f} s",
                f"{serial / engine:.2f}x engine",
                "<= 1.5x engine",
                verdict(serial / engine, 1.5),
            ),
            (
                "whole process (python -m pipeline simulate)",
                f"{whole:.2f} s",
                f"{whole / whole_engine:.2f}x its engine time ({whole_engine:.2f} s)",
                "<= 1.3x engine",
                verdict(whole / whole_engine, 1.3),
            ),
        ]
        if not args.no_dask:
            total, alone, busy, computing = time_dask(sc, root, args.workers)
            rows += [
                (
                    f"dask {args.workers} workers, sweep",
                    f"{alone:.2f} s",
                    f"{alone / serial:.2f}x serial",
                    "<= 0.8x serial",
                    verdict(alone / serial, 0.8),
                ),
                (
                    f"dask {args.workers} workers, with start",
                    f"{total:.2f} s",
                    f"{total / serial:.2f}x serial",
                    "",
                    "",
                ),
                (
                    f"dask {args.workers} workers, tasks' span",
                    f"{busy:.2f} s",
                    f"{busy / serial:.2f}x serial",
                    "(steady state)",
                    "",
                ),
                (
                    "dask, a worker's time per member",
                    f"{1e3 * computing / n:.3f} ms",
                    f"{computing / serial:.2f}x serial's",
                    "(1x: a core each)",
                    "",
                ),
            ]
        plan_file = scenario_file(root, args.plan_members)
        plan, plan_cpu = time_plan(plan_file, root)
        mark_cached(plan_file, root)
        cached, cached_cpu = time_plan(plan_file, root)
        rows += [
            (f"plan, {args.plan_members} members", f"{plan:.2f} s", "", "<= 5 s", verdict(plan, 5.0)),
            (f"plan, {args.plan_members} members, CPU time", f"{plan_cpu:.2f} s", "", "", ""),
            (
                f"plan, {args.plan_members} members cached",
                f"{cached:.2f} s",
                "",
                "<= 5 s",
                verdict(cached, 5.0),
            ),
            (f"plan, {args.plan_members} members cached, CPU time", f"{cached_cpu:.2f} s", "", "", ""),
            ("data/raw files", f"{files}", f"{files / n:.4f} per member", "", ""),
            ("data/raw bytes", f"{size / 2**20:.1f} MiB", f"{size / n / 1024:.2f} KiB per member", "", ""),
        ]
        print(f"{n} members; load average now {os.getloadavg()[0]:.1f}")
        print("| measure | value | ratio | target | |\n|---|---|---|---|---|")
        for row in rows:
            print("| " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
