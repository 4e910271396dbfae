"""numba compile time: what a first run compiles, kernel by kernel, and what it costs a figure.

    PYTHONPATH=. python benchmarks/bench_compile.py            (~2-3 min on 2 cores)

* For each integrator, one fresh process runs the reference scene (``benchmarks/reference.yaml``,
  peaks at every contact) with that integrator on an empty numba cache, with a
  ``numba.core.event.Listener`` on ``"numba:compile"``: each kernel compiled, its own CPU
  seconds (nested compilations of its callees left out) and its CPU seconds in all (callees
  included).  CPU time, not wall time: on a shared machine the wall time grows with the load.  The
  target: a run compiles its integrator's stepping loop and step, the observers and the force
  law, and nothing of another integrator.  A second process on the now warm cache must compile
  nothing.
* ``figure 4`` whole process, cold (an empty numba cache and an empty data folder) against warm
  (the cache that run left, an empty data folder), interleaved; target: cold / warm <= 2, in
  wall time and in CPU time (on a shared machine the wall time also waits for the CPU).

The machine may be shared: the ratios are what one run measured, and the load average is printed.
"""

from __future__ import annotations

import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench_startup import ROOT
from results import Results, process_env

INTEGRATORS = ("bm4", "gear4", "verlet", "rkn4")
COLD_WARM_TARGET = 2.0
ROUNDS = 2
"""Cold and warm ``figure 4`` runs, interleaved (a cold one is ~10-40 s)."""

COMPILES = """
import json, sys, time
t0 = time.perf_counter()
from numba.core import event
spans, stack = {}, []
class Compiles(event.Listener):
    def on_start(self, ev):
        stack.append([ev.data["dispatcher"].py_func.__qualname__, time.process_time(), 0.0])
    def on_end(self, ev):
        name, t, inner = stack.pop()
        took = time.process_time() - t
        if stack:
            stack[-1][2] += took
        own, total = spans.get(name, (0.0, 0.0))
        spans[name] = (own + took - inner, total + took)
event.register("numba:compile", Compiles())
from pipeline import load_scenario, simulate
scene = load_scenario(sys.argv[1]).groups["reference"].members[0].scene
scene = scene.model_copy(update={"method": scene.method.model_copy(update={"integrator": sys.argv[2]})})
simulate(scene)
print(json.dumps({"spans": spans, "seconds": time.perf_counter() - t0, "cpu": time.process_time()}))
"""

FIGURE = """
import sys
from pathlib import Path
from pipeline import Paths, find_figures, make_figure
out = Path(sys.argv[1])
make_figure(find_figures(Path("figures")).get(sys.argv[2]), Paths(data=out / "data", out=out / "out"))
"""


def compiles(integrator: str, cache: Path) -> dict:
    """One fresh process's run of the reference scene with ``integrator`` on the numba cache
    ``cache``: the kernels compiled (qualname -> (own s, in all s)) and the process's seconds."""
    env = process_env(NUMBA_CACHE_DIR=str(cache))
    res = subprocess.run(
        [sys.executable, "-c", COMPILES, str(ROOT / "benchmarks" / "reference.yaml"), integrator],
        env=env,
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(res.stdout.strip().splitlines()[-1])


def figure_seconds(name: str, cache: Path) -> tuple[float, float]:
    """(wall s, CPU s) of ``figure name`` made in a fresh process into an empty data folder, on
    the numba cache ``cache``."""
    env = process_env(NUMBA_CACHE_DIR=str(cache))
    with tempfile.TemporaryDirectory() as out:
        t, c = time.perf_counter(), _children_cpu()
        subprocess.run(
            [sys.executable, "-c", FIGURE, out, name], env=env, cwd=ROOT, check=True, capture_output=True
        )
        return time.perf_counter() - t, _children_cpu() - c


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def main() -> None:
    results = Results("compile")
    print(f"load average before: {os.getloadavg()[0]:.2f}")
    print("\nkernels compiled by a first run of the reference scene (empty numba cache), CPU seconds:")
    for integ in INTEGRATORS:
        with tempfile.TemporaryDirectory() as cache:
            cold = compiles(integ, Path(cache))
            warm = compiles(integ, Path(cache))
        spans = sorted(cold["spans"].items(), key=lambda kv: -kv[1][1])
        others = [k for k in cold["spans"] if any(o in k for o in INTEGRATORS if o != integ)]
        cpu_cold = results.add(f"{integ}: a run's process, empty numba cache, CPU", cold["cpu"], ".1f", "s")
        cpu_warm = results.add(f"{integ}: a run's process, warm numba cache, CPU", warm["cpu"], ".1f", "s")
        loop_name, (_, loop_s) = spans[0] if spans else ("", (0.0, 0.0))
        loop = results.add(
            f"{integ}: its costliest kernel ({loop_name}) with its callees, CPU", loop_s, ".1f", "s"
        )
        print(
            f"  {integ}: process {cold['seconds']:.1f} s cold ({cpu_cold.text} CPU), "
            f"{warm['seconds']:.1f} s warm ({cpu_warm.text} CPU); {loop_name} in all {loop.text}"
        )
        for name, (own, total) in spans:
            print(f"    {name:<24} own {own:6.2f}  in all {total:6.2f}")
        alone = results.check(
            f"{integ}: compiles no other integrator's kernel", not others, ", ".join(others) or "none"
        )
        print(f"  {alone.verdict}: {alone.label} ({alone.text})")
        again = results.check(
            f"{integ}: a second process compiles nothing", not warm["spans"], f"{len(warm['spans'])} kernels"
        )
        print(f"  {again.verdict}: {again.label} ({again.text})")
    cold_s, warm_s = [], []
    for _ in range(ROUNDS):
        cache = Path(tempfile.mkdtemp())
        try:
            cold_s.append(figure_seconds("fig4", cache))
            warm_s.append(figure_seconds("fig4", cache))
        finally:
            shutil.rmtree(cache, ignore_errors=True)
    print("\nfigure 4, empty data folder, medians of the interleaved runs:")
    for i, what in ((0, "wall"), (1, "CPU")):
        cold, warm = statistics.median(c[i] for c in cold_s), statistics.median(w[i] for w in warm_s)
        c = results.add(f"figure 4, empty numba cache ({what})", cold, ".1f", "s")
        w = results.add(f"figure 4, warm numba cache ({what})", warm, ".1f", "s")
        ratio = results.add(f"figure 4 cold / warm ({what})", cold / warm, ".2f", at_most=COLD_WARM_TARGET)
        print(f"  {what}: cold cache {c.text}, warm {w.text}")
        print(f"  {ratio.verdict}: {ratio.label} = {ratio.text} ({ratio.said})")
    print(f"load average after: {os.getloadavg()[0]:.2f}")
    results.write()


if __name__ == "__main__":
    main()
