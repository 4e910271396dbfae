"""All figures with ``--force``: the baseline commit (before figures were made in worker
processes) against the current code, whole processes, side by side in one run.

    PYTHONPATH=. python benchmarks/bench_figures.py        (~3-4 min on 2 cores; git history needed)

The target: ``python -m pipeline figure 1 2 3 4 5 6 7 --force`` (every stage recomputed: the
runs, the analyses, the drawings) at least 2x faster than the baseline commit :data:`BASELINE`,
on a data folder made once first (numba and font caches warm).

* The baseline is a detached ``git worktree`` of :data:`BASELINE` in a scratch folder (removed
  afterwards), with its own data and figure folders and its own numba cache, warmed by one run
  first; it makes the figures one after the other (it has no ``--jobs``).  Where the commit is not
  in this clone's history (a shallow clone) or git is missing, its row says skipped.
* The current code runs with ``--jobs N``, N the CPUs (what the default picks on an idle machine;
  the default itself leaves out the CPUs the load average says are busy, so on a shared machine it
  could measure something else), and with ``--jobs 1`` (an extra row: what the worker processes
  gain).
* The rows are interleaved (every row once per round), medians and minima printed.  Beside them:
  how many CPUs two processes actually got just before (a fixed CPU task, two at once against one
  alone), and the load average: on a shared machine these bound what running figures at once can
  gain.
* Where the current code's time goes: one instrumented ``--jobs N`` process and its workers, each
  process's span and CPU time, each figure's span, and the time in each stage summed per process.
"""

from __future__ import annotations

import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from collections.abc import Callable
from pathlib import Path

from bench_startup import ROOT, interleaved, whole_process
from results import Results, process_env

BASELINE = "335720a"
"""The baseline commit: the code before figures were made in worker processes."""
TARGET = 2.0
"""Baseline time / current time, at least."""
FIGURES = [str(n) for n in range(1, 8)]
REPEATS = 3
"""Each round runs the baseline (~11 s), the current code with N and with 1 job (~6 and ~8 s)."""

TIMELINE = """
import time
t_start = time.perf_counter()
import json, os, sys
from pipeline import cli
from pipeline.workflow import stages
t_imports = time.perf_counter()
import matplotlib.figure
from numba.core import dispatcher
LOG = os.environ["BENCH_TIMELINE"]
figure = {"name": ""}
def log(what, t0, t1):
    with open(LOG, "a") as f:
        f.write(json.dumps({"pid": os.getpid(), "what": what, "figure": figure["name"], "t0": t0,
                            "t1": t1, "cpu": time.process_time()}) + "\\n")
def timed(what, f):
    def g(*a, **k):
        t = time.perf_counter()
        try:
            return f(*a, **k)
        finally:
            log(what(a) if callable(what) else what, t, time.perf_counter())
    return g
make_figure = stages.make_figure
def make(fig, *a, **k):
    figure["name"] = getattr(fig, "name", str(fig))
    return timed("figure", make_figure)(fig, *a, **k)
stages.make_figure = make
stages.simulate_scenario = timed("runs (numba load included)", stages.simulate_scenario)
stages._figure_call = timed(lambda a: "module " + a[1], stages._figure_call)
dispatcher.Dispatcher._compile_for_args = timed("numba load", dispatcher.Dispatcher._compile_for_args)
savefig = matplotlib.figure.Figure.savefig
matplotlib.figure.Figure.savefig = timed(lambda a: "savefig " + os.path.splitext(str(a[1]))[1], savefig)
log("imports", t_start, t_imports)
t0 = time.perf_counter()
try:
    cli.main(sys.argv[1:])
finally:
    log("command", t0, time.perf_counter())
"""
"""The figure command with its stages timed in every process (the workers are forked, so they
inherit the wrappers): each record a process id, the stage, the figure, its span (perf_counter:
one clock for every process) and the process's CPU time at its end.  The parent's imports are
those of the command line (matplotlib and numba, imported after them for the wrappers, are the
figure modules' and the runs' in a plain process)."""


def _spin(_: object = None) -> float:
    t0 = time.perf_counter()
    s = 0
    for i in range(3_000_000):
        s += i * i
    return time.perf_counter() - t0


def effective_cpus(n: int) -> float:
    """How many CPUs ``n`` processes get now: ``n`` x (one fixed CPU task alone) / (``n`` of them
    at once, each in its own process).  On a shared machine this is what a parallel run can use."""
    import multiprocessing

    one = min(_spin() for _ in range(2))
    with multiprocessing.get_context("fork").Pool(n) as pool:
        t0 = time.perf_counter()
        pool.map(_spin, range(n))
        many = time.perf_counter() - t0
    return n * one / many


def has_commit(commit: str) -> str | None:
    """None when ``commit`` is in this clone's history, else why not."""
    try:
        found = subprocess.run(
            ["git", "-C", str(ROOT), "cat-file", "-e", f"{commit}^{{commit}}"], capture_output=True, text=True
        )
    except OSError as exc:
        return f"no git ({exc})"
    if found.returncode != 0:
        shallow = (ROOT / ".git" / "shallow").exists() or "true" in subprocess.run(
            ["git", "-C", str(ROOT), "rev-parse", "--is-shallow-repository"], capture_output=True, text=True
        ).stdout
        return f"commit {commit} is not in this clone's history" + (" (a shallow clone)" if shallow else "")
    return None


def figure_command(code: Path, scratch: Path, *extra: str) -> list[str]:
    """``figure 1 ... 7`` of the code at ``code`` into its own data and figure folders."""
    return [
        sys.executable,
        "-m",
        "pipeline",
        "--data",
        str(scratch / "data"),
        "--out",
        str(scratch / "out"),
        "figure",
        *FIGURES,
        *extra,
    ]


def run_of(code: Path, scratch: Path, *extra: str) -> Callable[[], float]:
    """A whole process of :func:`figure_command`, the code at ``code`` on the path, from its folder."""
    env = process_env(code)
    argv = figure_command(code, scratch, *extra)
    return lambda: whole_process(argv, env, cwd=code)


def timeline(scratch: Path, jobs: int) -> list[dict]:
    """The records of one instrumented ``--force --jobs`` process of the current code (:data:`TIMELINE`)."""
    log = scratch / "timeline.jsonl"
    argv = figure_command(ROOT, scratch, "--force", "--jobs", str(jobs))
    env = process_env(BENCH_TIMELINE=str(log))
    start = time.perf_counter()
    subprocess.run(
        [sys.executable, "-c", TIMELINE, *argv[3:]],
        check=True,
        cwd=ROOT,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    end = time.perf_counter()
    return [
        {"pid": 0, "what": "whole process", "figure": "", "t0": start, "t1": end, "cpu": 0.0},
        *(json.loads(line) for line in log.read_text().splitlines()),
    ]


def print_timeline(records: list[dict]) -> None:
    whole = records[0]
    start = whole["t0"]
    by_pid: dict[int, list[dict]] = defaultdict(list)
    for r in records[1:]:
        by_pid[r["pid"]].append(r)
    print(
        f"\nwhere the current code's time goes: one --force --jobs N process, {whole['t1'] - start:.2f} s "
        "from its start to its exit (s from its start; CPU: the process's own, at its last record):"
    )
    for pid, rs in sorted(by_pid.items(), key=lambda kv: min(r["t0"] for r in kv[1])):
        first, last = min(r["t0"] for r in rs) - start, max(r["t1"] for r in rs) - start
        role = "parent" if any(r["what"] == "command" for r in rs) else "worker"
        print(f"  {role} {pid}: {first:.2f} .. {last:.2f}, CPU {max(r['cpu'] for r in rs):.2f}")
        for r in sorted((r for r in rs if r["what"] == "figure"), key=lambda r: r["t0"]):
            print(
                f"    {r['figure']:8s} {r['t0'] - start:5.2f} .. {r['t1'] - start:5.2f}  ({r['t1'] - r['t0']:.2f})"
            )
        sums: dict[str, float] = defaultdict(float)
        for r in rs:
            if r["what"] != "figure":
                sums[r["what"]] += r["t1"] - r["t0"]
        if sums:
            print("    " + ", ".join(f"{k} {v:.2f}" for k, v in sorted(sums.items(), key=lambda kv: -kv[1])))


def main() -> int:
    from pipeline.workflow.clusters import default_workers

    results = Results("figures")
    jobs = default_workers()
    why_not = has_commit(BASELINE)
    scratch = Path(tempfile.mkdtemp(prefix="bench_figures_"))
    base = scratch / "baseline"
    try:
        rows: dict[str, Callable[[], float]] = {}
        if why_not is None:
            subprocess.run(
                ["git", "-C", str(ROOT), "worktree", "add", "--detach", "--quiet", str(base), BASELINE],
                check=True,
                capture_output=True,
            )
            rows[f"baseline commit {BASELINE}"] = run_of(base, scratch / "base", "--force")
        rows[f"current, --jobs {jobs}"] = run_of(ROOT, scratch / "current", "--force", "--jobs", str(jobs))
        rows["current, --jobs 1"] = run_of(ROOT, scratch / "current", "--force", "--jobs", "1")
        if why_not is None:
            run_of(base, scratch / "base")()  # its data folder made once, its numba cache warm
        run_of(ROOT, scratch / "current")()
        cpus = effective_cpus(jobs)
        times = interleaved(rows, REPEATS)
        records = timeline(scratch / "current", jobs)
    finally:
        if base.exists():
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(base)], check=False)
        shutil.rmtree(scratch, ignore_errors=True)
        subprocess.run(["git", "-C", str(ROOT), "worktree", "prune"], check=False, capture_output=True)

    med = {k: statistics.median(v) for k, v in times.items()}
    print(
        f"python -m pipeline figure {' '.join(FIGURES)} --force, whole processes, medians (minima) of "
        f"{REPEATS} interleaved repeats; {jobs} CPU(s), of which {cpus:.2f} were free for {jobs} processes "
        f"just before (1 = no parallel gain possible); load average {os.getloadavg()[0]:.2f} at the end"
    )
    free = results.add(f"CPUs free for {jobs} processes just before", cpus, ".2f")
    print("\n| process | median (s) | min (s) |\n|---|---:|---:|")
    for k, v in times.items():
        r = results.add(f"figures 1-7 --force, {k}", med[k], ".2f", "s")
        print(f"| {k} | {r.value:.3f} | {min(v):.3f} |")
    current = med[f"current, --jobs {jobs}"]
    if why_not is None:
        gain = results.add(
            f"baseline commit / current (--jobs {jobs})",
            med[f"baseline commit {BASELINE}"] / current,
            ".2f",
            at_least=TARGET,
        )
    else:
        gain = results.skip(f"baseline commit / current (--jobs {jobs})", why_not, at_least=TARGET)
    workers = results.add(f"current: --jobs 1 / --jobs {jobs}", med["current, --jobs 1"] / current, ".2f")
    print("\n| ratio (medians) | value | target | |\n|---|---:|---:|---|")
    for r in (gain, workers):
        print(f"| {r.label} | {r.text} | {r.target or '(no target)'} | {r.verdict} |")
    print(f"({free.text} of {jobs} CPUs were free for {jobs} processes just before)")
    print_timeline(records)
    results.write()
    return 0


if __name__ == "__main__":
    sys.exit(main())
