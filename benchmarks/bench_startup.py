"""Start-up: whole processes, side by side in one run, against their targets.

    PYTHONPATH=. python benchmarks/bench_startup.py            (~1.5 min on 2 cores)
    LAMMPS_PYTHON=/path/to/venv/bin/python ...                 (LAMMPS from another environment)

Each row is a fresh ``python`` process timed from start to exit, repeated ``REPEATS`` times with
the rows interleaved (every row once per round), medians and minima printed:

* ``import numpy`` (the yardstick), ``python -m pipeline --help`` (target <= 2.5x numpy) and
  ``python -m pipeline list`` (target <= 5x numpy);
* one run of the reference scene (``benchmarks/reference.yaml``: 1 striker + 200 grains, P = 10,
  v0 = 1, n = 3/2, to t = 100, peaks at every contact, velocity Verlet at dt = 1e-3) through
  ``python -m pipeline simulate --force`` into a scratch folder (numba cache warm), against
  LAMMPS's whole process on the same scene, every build found: Debian's ``lmp`` program where
  it is on the PATH (the input of ``bench_lammps.lammps_input``), and the Python module
  (``bench_lammps.lammps_process_code``: Python, ``import lammps``, setup and the run) in this
  interpreter when it loads here, else in ``$LAMMPS_PYTHON``.  Target: the pipeline at most
  ``LAMMPS_TARGET`` x the faster LAMMPS's time (the row says which); none found: skipped.
  Beside it the floors of a process (:data:`FLOORS`: numpy, netCDF4 and numba with its CPU
  target set up by one kernel loaded from the cache -- what a simulate process of one run
  imports; then with xarray, which imports pandas; then with dask.array, which xarray imports
  at its first Variable where dask is installed: what a process writing through xarray pays).
  Where the simulate process's time goes is printed from one instrumented process;
* the all-figures run against the baseline commit is ``bench_figures.py``.

The machine is shared: the ratios are what one run measured, and the load average is printed.
"""

from __future__ import annotations

import functools
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from results import Results, process_env

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = ROOT / "benchmarks" / "reference.yaml"
REPEATS = 9
LAMMPS_TARGET = 0.7
"""simulate's whole process / the faster LAMMPS's whole process, at most."""

BREAKDOWN = """
import gc, json, sys, time
collecting = [0.0, 0.0]
def count(phase, info):
    if phase == "start":
        collecting[1] = time.perf_counter()
    else:
        collecting[0] += time.perf_counter() - collecting[1]
gc.callbacks.append(count)
t0 = time.perf_counter()
from pipeline import cli
from pipeline.workflow import runs
t_imports = time.perf_counter() - t0
from numba.core import dispatcher
from pipeline.store import plain
parts = {"simulate_variables": 0.0, "  numba first calls": 0.0, "  the run": 0.0, "netCDF write": 0.0}
loaded = []
def timed(key, f):
    def g(*a, **k):
        t = time.perf_counter()
        try:
            return f(*a, **k)
        finally:
            parts[key] += time.perf_counter() - t
    return g
compile_for_args = dispatcher.Dispatcher._compile_for_args
def load(self, *a, **k):
    r = timed("  numba first calls", compile_for_args)(self, *a, **k)
    loaded.append((self.__name__, sum(self.stats.cache_misses.values())))
    return r
dispatcher.Dispatcher._compile_for_args = load
plain.write = timed("netCDF write", plain.write)
simulate_variables = timed("simulate_variables", runs.simulate_variables)
def simulate(*a, **k):
    variables, attrs = simulate_variables(*a, **k)
    parts["  the run"] += float(attrs["wall_time_s"])
    return variables, attrs
runs.simulate_variables = simulate
import runpy
try:
    runpy.run_module("pipeline", run_name="__main__")  # as python -m pipeline, its exit included
except SystemExit:
    pass
parts["  the run"] -= parts["  numba first calls"]
total = time.perf_counter() - t0
heavy = [m for m in ("xarray", "pandas", "dask", "dask.array", "distributed", "matplotlib") if m in sys.modules]
gc_s = collecting[0]
print(json.dumps({"imports": t_imports, **parts, "total in Python": total, "  of which garbage collection": gc_s, "loaded": loaded, "heavy": heavy}))
"""
"""The simulate command in one process with its parts timed: the imports, the engine's call
(numba's first call of each kernel -- a cache load: a compilation would count cache misses --
and the run, ``wall_time_s`` less those loads), the netCDF write, the time the cyclic garbage
collector ran in all of it; and which heavy libraries the process imported.  Whatever else ``main`` does (the scene, keys, provenance, xarray's own
first-use imports) is the rest of 'total in Python'."""


_KERNEL = """
from pipeline.engine.kernels.observe import energies
energies(np.zeros((5, 2)), 2, np.zeros(1), np.ones(1), np.ones(2), 1.5, 3)
"""
FLOORS = {
    "floor: numpy, netCDF4, one cached kernel": "import numpy as np, netCDF4" + _KERNEL,
    "floor: the same + xarray (pandas)": "import numpy as np, netCDF4, xarray" + _KERNEL,
    "floor: the same + dask.array": "import numpy as np, netCDF4, xarray, dask.array" + _KERNEL,
}
"""What a process pays before its own work: the libraries imported, numba imported and its CPU
target set up by loading one kernel from the disk cache; each row adds a library that a process
writing its dataset through xarray imports (a simulate process of one run imports neither: it
writes its file with netCDF4 alone, ``pipeline.store.plain``)."""
FLOOR = "floor: numpy, netCDF4, one cached kernel"
"""The floor of :data:`FLOORS` that a simulate process stands on (what it imports)."""


def whole_process(argv: list[str], env: dict[str, str] | None = None, cwd: Path = ROOT) -> float:
    """Seconds from start to exit of one process run in ``cwd`` (its output discarded; a failure
    raises)."""
    t0 = time.perf_counter()
    subprocess.run(
        argv, check=True, cwd=cwd, env=env or _env(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE
    )
    return time.perf_counter() - t0


def _env() -> dict[str, str]:
    return process_env()


def lammps_python() -> tuple[str | None, str]:
    """An interpreter where LAMMPS loads (this one, else ``$LAMMPS_PYTHON``), or None and why not."""
    from pipeline.peers import lammps

    why = lammps.available()
    if why is None:
        return sys.executable, ""
    other = os.environ.get("LAMMPS_PYTHON")
    if other:
        return other, ""
    return None, f"no LAMMPS ({why.splitlines()[0]}; or set LAMMPS_PYTHON)"


def lammps_code(python: str) -> str:
    """``bench_lammps.lammps_process_code()`` as written by ``python`` (its MPI library path)."""
    code = "import sys; sys.path.insert(0, 'benchmarks'); import bench_lammps; print(bench_lammps.lammps_process_code())"
    return subprocess.run(
        [python, "-c", code], check=True, cwd=ROOT, env=_env(), capture_output=True, text=True
    ).stdout


def interleaved(rows: dict[str, Callable[[], float]], repeats: int) -> dict[str, list[float]]:
    times: dict[str, list[float]] = {k: [] for k in rows}
    for _ in range(repeats):
        for k, f in rows.items():
            times[k].append(f())
    return times


def main() -> int:
    results = Results("startup")
    py = sys.executable
    scratch = Path(tempfile.mkdtemp(prefix="bench_startup_"))
    try:
        sim_data = scratch / "sim"
        simulate = [py, "-m", "pipeline", "--data", str(sim_data), "simulate", str(REFERENCE), "--force"]
        whole_process(simulate)  # warm: numba cache, bytecode, the data folder
        rows: dict[str, Callable[[], float]] = {
            "import numpy": lambda: whole_process([py, "-c", "import numpy"]),
            "--help": lambda: whole_process([py, "-m", "pipeline", "--help"]),
            "list": lambda: whole_process([py, "-m", "pipeline", "list"]),
            "simulate (reference scene)": lambda: whole_process(simulate),
            **{name: functools.partial(whole_process, [py, "-c", code]) for name, code in FLOORS.items()},
        }
        lmp, why = lammps_python()
        program = shutil.which("lmp")
        if program is not None:
            sys.path.insert(0, str(ROOT / "benchmarks"))
            from bench_lammps import lammps_input

            script = scratch / "reference.in"
            script.write_text(lammps_input() + "\n")
            rows["LAMMPS whole process (Debian lmp)"] = lambda: whole_process(
                [program, "-in", str(script), "-log", "none", "-screen", "none", "-nocite"]
            )
        if lmp is not None:
            code = lammps_code(lmp)
            env = process_env(None)
            rows["LAMMPS whole process (PyPI wheel)"] = lambda: whole_process([lmp, "-c", code], env)
        start = interleaved(rows, REPEATS)
        t0 = time.perf_counter()
        traced = subprocess.run(
            [py, "-c", BREAKDOWN, *simulate[3:]],
            check=True,
            cwd=ROOT,
            env=_env(),
            capture_output=True,
            text=True,
        )
        breakdown = json.loads(traced.stdout.splitlines()[-1])
        breakdown["interpreter start and exit"] = time.perf_counter() - t0 - breakdown["total in Python"]
    finally:
        shutil.rmtree(scratch, ignore_errors=True)

    med = {k: statistics.median(v) for k, v in start.items()}
    low = {k: min(v) for k, v in start.items()}
    print(
        f"whole processes, medians (minima) of {REPEATS} interleaved repeats; load average "
        f"{os.getloadavg()[0]:.2f} at the end"
    )
    print("\n| process | median (s) | min (s) |\n|---|---:|---:|")
    for k in med:
        r = results.add(f"whole process: {k.replace('LAMMPS whole process', 'LAMMPS')}", med[k], ".3f", "s")
        print(f"| {k} | {r.value:.3f} | {low[k]:.3f} |")
    numpy_s = med["import numpy"]
    ratios = [
        results.add("--help / import numpy", med["--help"] / numpy_s, ".2f", at_most=2.5),
        results.add("list / import numpy", med["list"] / numpy_s, ".2f", at_most=5.0),
        results.add(
            "simulate / the floor",
            med["simulate (reference scene)"] / med[FLOOR],
            ".2f",
        ),
    ]
    builds = [k for k in med if k.startswith("LAMMPS whole process")]
    if builds:
        faster = min(builds, key=med.get)
        name = faster.removeprefix("LAMMPS whole process ")
        for k in ("simulate (reference scene)", *FLOORS):
            ratios.append(
                results.add(
                    f"{k.removesuffix(' (reference scene)')} / LAMMPS {name}, whole process",
                    med[k] / med[faster],
                    ".2f",
                    at_most=LAMMPS_TARGET if k.startswith("simulate") else None,
                )
            )
    else:
        ratios.append(
            results.skip(
                "simulate / LAMMPS, whole process", f"no lmp on the PATH, {why}", at_most=LAMMPS_TARGET
            )
        )
    print("\n| ratio (medians) | value | target | |\n|---|---:|---:|---|")
    for r in ratios:
        print(f"| {r.label} | {r.text} | {r.target} | {r.verdict} |")

    loaded = breakdown.pop("loaded")
    heavy = breakdown.pop("heavy")
    misses = sum(m for _, m in loaded)
    print(
        "\nwhere one simulate process's time goes (s; 'interpreter start and exit': the process's "
        "whole time less 'total in Python' -- the interpreter's start, the module teardown at exit):"
    )
    for k, v in breakdown.items():
        r = results.add(f"one simulate process: {k.strip()}", v, ".2f", "s")
        print(f"  {k:28s} {r.value:.3f}")
    print(f"  heavy libraries imported: {', '.join(heavy) or 'none'}")
    print(
        f"  numba: {len(loaded)} kernel(s) loaded from the on-disk cache, {misses} compilation(s)"
        + ("" if misses == 0 else "  <-- a fresh process compiled: the cache is cold or stale")
    )
    results.write()
    return 0


if __name__ == "__main__":
    sys.exit(main())
