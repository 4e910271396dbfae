"""Benchmark: one sweep run serially and on a dask LocalCluster, side by side in one run.

    PYTHONPATH=. .venv/bin/python benchmarks/bench_sweep.py                       # built-in Fig. 5-like sweep
    PYTHONPATH=. .venv/bin/python benchmarks/bench_sweep.py --paper-method        # gear4 at dt = 1e-4
    PYTHONPATH=. .venv/bin/python benchmarks/bench_sweep.py --scenario figures/fig2.yaml --workers 2

Both runs start from an empty data folder (nothing cached) and a warm numba cache: the
benchmark process loads the kernels before timing, so the serial run pays no compilation, and
the dask run is timed twice -- ``dask total`` includes starting the cluster and loading the
kernels on every worker (what ``python -m pipeline figure --workers N`` pays once per
invocation), ``dask sweep`` is the sweep alone on the warm cluster.  Ratios are serial time over
dask time (above 1: dask is faster).  The load average is printed too: on a shared machine,
other processes take cores from the workers.
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import time
from pathlib import Path

from pipeline.scenes.loading import Member, Scenario, load_scenario, load_scenario_text
from pipeline.workflow import stages, sweep

# Both extend figures/paper.yaml: P, m, n, v0 and the default method are written once.
FIG5_LIKE = """\
extends: paper.yaml
title: "bench: Fig. 5-like gap sweep"
defaults:
  chain: {grains: 300}
  strikers: {count: 2}
  stop: {front_contact: 290, after: 0.0, time: 1000}
  record:
    peaks: {contacts: chain, threshold: 1.0e-3}
scenes:
  gap:
    description: "two strikers at v0 = 1 on 300 grains, gap Delta x12 swept (31 members)"
    sweep:
      - {dim: gap, path: strikers.gaps.0, linspace: [0.0, 1.5, 31]}
"""


PAPER_METHOD = """\
extends: paper.yaml
title: "bench: gap sweep with the paper's method (gear4, dt = 1e-4)"
defaults:
  chain: {grains: 100}
  strikers: {count: 2}
  method: {integrator: gear4, dt: 1.0e-4}
  stop: {front_contact: 90, after: 0.0, time: 1000}
  record:
    peaks: {contacts: chain, threshold: 1.0e-3}
scenes:
  gap:
    description: "two strikers at v0 = 1 on 100 grains, gap Delta x12 swept (8 members)"
    sweep:
      - {dim: gap, path: strikers.gaps.0, linspace: [0.0, 1.4, 8]}
"""


def load(arg: str | None, paper_method: bool = False) -> Scenario:
    if arg is not None:
        return load_scenario(arg)
    if paper_method:
        return load_scenario_text(PAPER_METHOD, file="bench_paper_method.yaml", base_dir=stages.FIGURES)
    return load_scenario_text(FIG5_LIKE, file="bench_fig5_like.yaml", base_dir=stages.FIGURES)


def members_of(sc: Scenario) -> list[Member]:
    return [m for g in sc.groups.values() for m in g.members]


def fresh(root: Path, name: str) -> stages.Paths:
    shutil.rmtree(root / name, ignore_errors=True)
    return stages.Paths(data=root / name / "data", out=root / name / "out")


def time_serial(sc: Scenario, members: list[Member], root: Path) -> float:
    paths = fresh(root, "serial")
    t0 = time.perf_counter()
    stages.run_members_serial(sc, members, paths, False)
    return time.perf_counter() - t0


def time_dask(sc: Scenario, members: list[Member], root: Path, workers: int) -> tuple[float, float]:
    """(total incl. cluster start and worker warm-up, sweep alone)."""
    from distributed import Client, LocalCluster

    paths = fresh(root, "dask")
    t0 = time.perf_counter()
    with (
        LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address="127.0.0.1:0"
        ) as cluster,
        Client(cluster) as client,
    ):
        client.run(sweep.warm_numba, ["fixed", "dop853"] if _needs_dop853(members) else ["fixed"])
        t1 = time.perf_counter()
        sweep.DaskRunner(client=client, local_below=0)(sc, members, paths, False)
        t2 = time.perf_counter()
    return t2 - t0, t2 - t1


def _needs_dop853(members: list[Member]) -> bool:
    return any(m.scene.method.integrator == "dop853" for m in members)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", help="a scenario file (default: a built-in Fig. 5-like sweep of 31 members)")
    p.add_argument(
        "--paper-method",
        action="store_true",
        help="built-in sweep with the paper's gear4 at dt = 1e-4 (8 dearer members)",
    )
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--repeat", type=int, default=1, help="alternate serial and dask this many times")
    args = p.parse_args()
    sc = load(args.scenario, args.paper_method)
    members = members_of(sc)
    print(f"sweep: {sc.title} -- {len(members)} members; {os.cpu_count()} CPUs; workers: {args.workers}")
    sweep.warm_numba(["fixed", "dop853"] if _needs_dop853(members) else ["fixed"])
    with tempfile.TemporaryDirectory(prefix="bench_sweep_") as tmp:
        root = Path(tmp)
        for r in range(args.repeat):
            load0 = os.getloadavg()[0]
            serial = time_serial(sc, members, root)
            total, alone = time_dask(sc, members, root, args.workers)
            load1 = os.getloadavg()[0]
            print(
                f"[{r + 1}] serial {serial:7.2f} s | dask {args.workers} workers: total {total:7.2f} s "
                f"(sweep alone {alone:7.2f} s) | ratio serial/dask: total {serial / total:5.2f}, "
                f"sweep alone {serial / alone:5.2f} | load average {load0:.1f} -> {load1:.1f}"
            )


if __name__ == "__main__":
    main()
