"""LAMMPS against the engine on the reference scene, side by side in one run.

    python benchmarks/bench_lammps.py        (needs LAMMPS: Debian's lmp, or pip install -e .[peers]; ~1 min)

Reference scene: 1 striker + 200 grains, P = 10, v0 = 1, n = 3/2, to t = 100, peaks at every
contact.  Figure of merit: the leading soliton's C0' from the inverse slope of the first peak's
arrival time against the contact over contacts 40..180 (as ``bench_engine.py``), its error
against bm4 at dt_natural 0.001.

Which LAMMPS: every build found, each in its own rows -- Debian's ``lmp`` program (the
``lammps`` package) where it is on the PATH, and the Python module (the pinned PyPI wheel) where
it loads -- and the ratios against the faster one's loop (the row says which).

Loop times, medians of ``REPEATS`` interleaved repeats (every configuration once per round):
* LAMMPS: velocity Verlet (``fix nve``) at dt = 1e-3, the ``run`` alone, nothing observed (its
  own loop: the module's ``run`` timed here, the program's own "Loop time"), and, with the
  module, the peer as the pipeline runs it (``pipeline.peers.lammps``: LAMMPS plus the engine's
  peak finder called back every step);
* the engine at (a) velocity Verlet, dt = 1e-3 (same method and step), (b) the cheapest bm4 step
  of the ladder ``LADDER`` whose C0' error is at most LAMMPS's, (c) the default (bm4,
  dt_natural 0.025); the engine's loop time is the run's ``wall_time_s``.
Whole process: one run of each code in a fresh interpreter (imports, setup, the run; the numba
cache warm), medians of ``PROCESS_REPEATS``.
"""

from __future__ import annotations

import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np
from results import Results, process_env

from pipeline.engine import chain as ch
from pipeline.engine.simulate import simulate
from pipeline.peers import lammps
from pipeline.scenes.model import Chain, Method, Peaks, Record, Scene, Stop, Tolerance

ROOT = Path(__file__).resolve().parents[1]
GRAINS = 200
T_END = 100.0
DT = 1e-3
FIT = (40, 180)
REPEATS = 5
PROCESS_REPEATS = 3
LADDER = (0.16, 0.125, 0.1, 0.08, 0.0625, 0.05, 0.04, 0.032, 0.025)
"""bm4 steps tried for (b), dt_natural, largest first."""
DEFAULT = 0.025


def scene(integrator: str, **method: float) -> Scene:
    return Scene(
        name=f"bench-{integrator}",
        chain=Chain(grains=GRAINS),
        method=Method(integrator=integrator, **method),
        stop=Stop(time=T_END),
        record=Record(peaks=Peaks(contacts="chain")),
        tolerance=Tolerance(energy=1.0),
    )


def c0_prime(ds) -> float:
    """The leading soliton's C0' (P = 10, m = 1, v0 = 1: C0' = c / 10^(2/5))."""
    c, t = ds.peak_contact.values, ds.peak_time.values
    js = np.arange(FIT[0], FIT[1] + 1)
    first = np.array([t[c == j].min() for j in js])
    return float(1.0 / np.polyfit(js, first, 1)[0]) / 10.0**0.4


def lammps_loop(module) -> float:
    """Seconds of LAMMPS's ``run`` alone (setup excluded) on the reference scene."""
    s = scene("lammps", dt=DT)
    lmp = lammps.open_lammps(module)
    try:
        lmp.commands_list(lammps.commands(s, ch.build_bodies(s), DT, observe=False))
        lmp.command("run 0")
        t0 = time.perf_counter()
        lmp.command(f"run {round(T_END / DT)} pre no post no")
        return time.perf_counter() - t0
    finally:
        lmp.close()


def engine_loop(s: Scene) -> tuple[float, object]:
    ds = simulate(s)
    return float(ds.attrs["wall_time_s"]), ds


def lammps_input() -> str:
    """LAMMPS's input for the reference scene (the peer's one translation), nothing observed."""
    s = scene("lammps", dt=DT)
    return "\n".join(lammps.commands(s, ch.build_bodies(s), DT, observe=False) + [f"run {round(T_END / DT)}"])


def debian_lmp() -> str | None:
    """Debian's LAMMPS program (``apt-get install lammps``) where it is on the PATH."""
    return shutil.which("lmp")


def lmp_run(exe: str) -> tuple[float, float]:
    """(whole process s, LAMMPS's own loop time s) of the program ``exe`` on the reference scene."""
    with tempfile.NamedTemporaryFile("w", suffix=".in") as f:
        f.write(lammps_input() + "\n")
        f.flush()
        t0 = time.perf_counter()
        out = subprocess.run(
            [exe, "-in", f.name, "-log", "none", "-nocite"], check=True, capture_output=True, text=True
        ).stdout
        whole = time.perf_counter() - t0
    loop = re.search(r"Loop time of ([0-9.eE+-]+)", out)
    if loop is None:
        raise SystemExit(f"{exe}: no loop time in its output:\n{out[-2000:]}")
    return whole, float(loop.group(1))


def lammps_process_code() -> str:
    """A fresh interpreter's LAMMPS run of the reference scene: only ``lammps`` imported (the
    input written here, by the one translation), setup and run."""
    script = lammps_input()
    lib = lammps._mpi_libraries()[:1]
    return (
        "import ctypes\n"
        + (f"ctypes.CDLL({lib[0]!r}, mode=ctypes.RTLD_GLOBAL)\n" if lib else "")
        + "import lammps\n"
        + "lmp = lammps.lammps(cmdargs=['-log', 'none', '-screen', 'none', '-nocite'])\n"
        + f"lmp.commands_string({script!r})\n"
    )


ENGINE_PROCESS = (
    "from pipeline.engine.simulate import simulate\n"
    "from pipeline.scenes.model import Chain, Method, Peaks, Record, Scene, Stop, Tolerance\n"
    f"simulate(Scene(name='bench', chain=Chain(grains={GRAINS}), method=Method(integrator='bm4', "
    f"dt_natural={DEFAULT}), stop=Stop(time={T_END}), record=Record(peaks=Peaks(contacts='chain')), "
    "tolerance=Tolerance(energy=1.0)))\n"
)
"""A fresh interpreter's engine run of the reference scene at the default (numba cache warm)."""


def process_time(code: str) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT, env=process_env())
    return time.perf_counter() - t0


def _env() -> dict[str, str]:
    return process_env(None)


def main() -> int:
    results = Results("lammps")
    why = lammps.available()
    program = debian_lmp()
    if why and program is None:
        r = results.skip("LAMMPS against the engine", f"no Debian lmp on the PATH, and {why.splitlines()[0]}")
        print(f"bench_lammps: {r.text}")
        results.write()
        return 0
    module = None if why else lammps.load()
    ref = c0_prime(simulate(scene("bm4", dt_natural=0.001)))
    # warm-up (numba compilation) and accuracy; LAMMPS's C0' from the peer's run where the module
    # loads, else from the engine's verlet at the same step (the same method: bit-near results)
    verlet = simulate(scene("verlet", dt=DT))
    err_verlet = abs(c0_prime(verlet) / ref - 1.0)
    err_lammps = abs(c0_prime(lammps.simulate(scene("lammps", dt=DT))) / ref - 1.0) if module else err_verlet
    cheapest, err_cheap = DEFAULT, abs(c0_prime(simulate(scene("bm4", dt_natural=DEFAULT))) / ref - 1.0)
    for h in LADDER:
        e = abs(c0_prime(simulate(scene("bm4", dt_natural=h))) / ref - 1.0)
        if e <= err_lammps:
            cheapest, err_cheap = h, e
            break
    configs: dict[str, tuple[float, object]] = {}
    if program is not None:
        configs["LAMMPS (Debian lmp) verlet dt=1e-3, run alone"] = (err_lammps, lambda: lmp_run(program)[1])
    if module is not None:
        configs["LAMMPS (PyPI wheel) verlet dt=1e-3, run alone"] = (err_lammps, lambda: lammps_loop(module))
        configs["LAMMPS (PyPI wheel) verlet dt=1e-3, as the peer (+ peaks)"] = (
            err_lammps,
            lambda: float(lammps.simulate(scene("lammps", dt=DT)).attrs["wall_time_s"]),
        )
    configs["(a) engine verlet dt=1e-3"] = (err_verlet, lambda: engine_loop(scene("verlet", dt=DT))[0])
    configs[f"(b) engine bm4 dt_natural={cheapest:g}"] = (
        err_cheap,
        lambda: engine_loop(scene("bm4", dt_natural=cheapest))[0],
    )
    configs[f"(c) engine bm4 dt_natural={DEFAULT:g} (default)"] = (
        abs(c0_prime(simulate(scene("bm4", dt_natural=DEFAULT))) / ref - 1),
        lambda: engine_loop(scene("bm4", dt_natural=DEFAULT))[0],
    )
    times: dict[str, list[float]] = {k: [] for k in configs}
    for _ in range(REPEATS):  # interleaved: every configuration once per round
        for k, (_, f) in configs.items():
            times[k].append(f())
    med = {k: statistics.median(v) for k, v in times.items()}
    alone = {k: t for k, t in med.items() if k.endswith("run alone")}
    fastest = min(alone, key=alone.get)
    base = alone[fastest]
    print(
        f"reference scene: 1 striker + {GRAINS} grains, P = 10, v0 = 1, t = {T_END:g}, peaks at every contact; "
        f"C0' of the leading soliton against bm4 dt_natural 0.001 (C0' = {ref:.9f}); medians of {REPEATS} "
        f"interleaved repeats; load average {os.getloadavg()[0]:.2f}"
    )
    if not module:
        print(
            f"(the PyPI wheel does not load here: {why.splitlines()[0]}; LAMMPS's C0' error is the engine's verlet's)"
        )
    print(f"ratios against the faster LAMMPS: {fastest.split(' verlet')[0]}")
    print(
        "\n| setting | C0' error | loop time (s) | faster LAMMPS (run alone) / this |\n|---|---:|---:|---:|"
    )
    for k, t in med.items():
        err = results.add(f"{k}: C0' error", configs[k][0], ".1e")
        loop = results.add(f"{k}: loop time", t, ".4f", "s")
        gain = results.add(f"{k}: faster LAMMPS's loop / this", base / t, ".2g" if base / t < 10 else ".0f")
        print(f"| {k} | {err.text} | {loop.value:.4f} | {gain.text} |")
    process: dict[str, object] = {}
    if program is not None:
        process["LAMMPS (Debian lmp, verlet dt=1e-3, nothing observed)"] = lambda: lmp_run(program)[0]
    if module is not None:
        code = lammps_process_code()
        process["LAMMPS (PyPI wheel, verlet dt=1e-3, nothing observed)"] = lambda: process_time(code)
    process["engine (default, peaks)"] = lambda: process_time(ENGINE_PROCESS)
    proc: dict[str, list[float]] = {k: [] for k in process}
    for _ in range(PROCESS_REPEATS):
        for k, f in process.items():
            proc[k].append(f())
    pm = {k: statistics.median(v) for k, v in proc.items()}
    print("\n| whole process, one run | seconds |\n|---|---:|")
    for k, t in pm.items():
        r = results.add(f"whole process, one run: {k}", t, ".2f", "s")
        print(f"| {k} | {r.value:.2f} |")
    engine = pm.pop("engine (default, peaks)")
    faster = min(pm, key=pm.get)
    name = faster.split(",")[0].removeprefix("LAMMPS (")
    r = results.add(f"whole process: faster LAMMPS ({name}) / engine", pm[faster] / engine, ".2f")
    print(f"\n{r.label}: {r.text}")
    results.write()
    return 0


if __name__ == "__main__":
    sys.exit(main())
