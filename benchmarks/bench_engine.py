"""Engine benchmark: cost per grain and step of each integrator against the bare force loop,
the overhead of peak recording, and the time to a given accuracy on the reference scene.

    python benchmarks/bench_engine.py            (about a minute on 2 cores)

Everything is measured in this one run, side by side, as medians of ``REPEATS`` repeats after
a warm-up that compiles the numba kernels.  LAMMPS on the same scene is measured by
``benchmarks/bench_lammps.py`` (it needs LAMMPS: ``nox -s peers``).

Reference scene: 1 striker + 200 grains, P = 10, v0 = 1, n = 3/2, to t = 100.  Its figure of
merit is the speed of the leading soliton, the inverse slope of a linear fit of the first peak's
arrival time against the contact index over contacts 40..180.  For each integrator the step is
scanned down a geometric grid (ratio 2^(1/4)) from the stability guard's limit; the chosen step is
the largest after which three grid steps in a row give the speed to ``TARGET`` relative accuracy
against a converged value (bm4 at dt_natural 0.001, itself converged to ~1e-12), so that a lucky
cancellation of the kink errors is not taken for accuracy.
"""

from __future__ import annotations

import os
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np
from numba import njit

from pipeline.engine import chain as ch
from pipeline.engine.integrators import INTEGRATORS
from pipeline.engine.kernels.forces import accelerations
from pipeline.engine.simulate import safe_dt, simulate
from pipeline.scenes.model import FIXED_STEP, Chain, Method, Peaks, Record, Scene, Span, Stop, Tolerance

GRAINS = 200
T_END = 100.0
REPEATS = 5
TARGET = 3e-7
FIT = (40, 180)
NAMES = FIXED_STEP


def scene(integrator: str, record: Record | None = None, **method) -> Scene:
    return Scene(
        name=f"bench-{integrator}",
        chain=Chain(grains=GRAINS),
        method=Method(integrator=integrator, **method),
        stop=Stop(time=T_END),
        record=record or Record(),
        tolerance=Tolerance(energy=1.0),
    )


FIT_RECORD = Record(peaks=Peaks(contacts=Span(first=FIT[0], last=FIT[1])))


def run_wall(s: Scene, repeats: int = REPEATS):
    """(median and least wall time of the run proper, last dataset)."""
    walls, ds = [], None
    for _ in range(repeats):
        ds = simulate(s)
        walls.append(ds.attrs["wall_time_s"])
    return statistics.median(walls), min(walls), ds


def front_speed(ds) -> float:
    c, t = ds.peak_contact.values, ds.peak_time.values
    js = np.arange(FIT[0], FIT[1] + 1)
    first = np.array([t[c == j].min() for j in js])
    return float(1.0 / np.polyfit(js, first, 1)[0])


@njit(cache=True)
def force_loop(
    u: np.ndarray, gap: np.ndarray, P: np.ndarray, inv_mass: np.ndarray, n: float, acc: np.ndarray, reps: int
) -> float:
    """The floor: ``reps`` force evaluations on a fixed state, nothing else."""
    s = 0.0
    for _ in range(reps):
        accelerations(u, gap, P, inv_mass, n, acc)
        s += acc[0]
    return s


def main() -> None:
    t_start = time.perf_counter()
    load0 = os.getloadavg()
    base = scene("bm4", dt_natural=0.01)
    bodies = ch.build_bodies(base)
    M = bodies.size
    T_nat = ch.scales_of(base).time
    print(
        f"reference scene: 1 striker + {GRAINS} grains, P = 10, v0 = 1, n = 3/2, t = {T_END:g}; "
        f"A/v0 = {T_nat:.4f}, stability limit dt_natural <= {safe_dt(base) / T_nat:.4f}; "
        f"median of {REPEATS} repeats"
    )

    # warm-up: compile (or load) every kernel once
    for name in NAMES:
        simulate(scene(name, record=FIT_RECORD, dt_natural=0.05 if name != "verlet" else 0.02))
    mid = simulate(
        scene("bm4", record=Record(final_state=True), dt_natural=0.01).model_copy(
            update={"stop": Stop(time=T_END / 2)}
        )
    )
    u_mid = np.ascontiguousarray(mid.final_displacement.values)
    acc = np.zeros(M)
    force_loop(u_mid, bodies.gap, bodies.P, 1.0 / bodies.mass, bodies.n, acc, 10)

    # 1.+2. the floor (bare force evaluations on the state at t = 50, one soliton inside the chain)
    #    and the cost per grain and step of each integrator, with and without peaks at every
    #    contact.  On a shared machine the load changes from second to second, so each repeat
    #    measures the floor, the bare run and the run with peaks back to back, and the ratios are
    #    medians of the per-repeat ratios.
    dt_cost = 0.002
    reps = 200_000
    inv_mass = 1.0 / bodies.mass

    def floor_ns() -> float:
        t0 = time.perf_counter()
        force_loop(u_mid, bodies.gap, bodies.P, inv_mass, bodies.n, acc, reps)
        return (time.perf_counter() - t0) / (reps * M) * 1e9

    print(
        f"\ncost per grain and step (whole run, dt_natural = {dt_cost}: no recording / peaks at all "
        f"{M - 1} contacts), against the bare force loop (numba, fixed state at t = {T_END / 2:g})"
    )
    print("(medians; in brackets: from the fastest repeats)")
    print(
        f"{'integrator':>10} {'evals/step':>10} {'floor ns':>9} {'ns/grain/step':>16} {'ns/grain/eval':>14} "
        f"{'x floor':>8} {'peaks: +ns/grain/step':>22} {'= x one eval':>12}"
    )
    floors = []
    for name in NAMES:
        ev = INTEGRATORS[name].force_evals
        bare = scene(name, dt_natural=dt_cost)
        peaks = scene(name, record=Record(peaks=Peaks(contacts="all")), dt_natural=dt_cost)
        fl, per, with_pk = [], [], []
        for _ in range(REPEATS):
            fl.append(floor_ns())
            ds = simulate(bare)
            gs = ds.attrs["steps"] * M
            per.append(ds.attrs["wall_time_s"] / gs * 1e9)
            with_pk.append(simulate(peaks).attrs["wall_time_s"] / gs * 1e9)
        floors += fl
        over = [b - a for a, b in zip(per, with_pk)]
        f, p = statistics.median(fl), statistics.median(per)
        ratio = statistics.median([x / ev / y for x, y in zip(per, fl)])
        o_ratio = statistics.median([x / y for x, y in zip(over, fl)])
        o_least = min(with_pk) - min(per)
        print(
            f"{name:>10} {ev:>10d} {f:>9.3f} {p:>7.3f} ({min(per):>6.3f}) {p / ev:>14.3f} {ratio:>8.2f} "
            f"{statistics.median(over):>12.3f} ({o_least:>7.3f}) {o_ratio:>6.2f} ({o_least / min(fl):>4.2f})"
        )
    print(
        f"bare force loop over all repeats: median {statistics.median(floors):.3f}, "
        f"least {min(floors):.3f} ns per grain per evaluation"
    )

    # 3. time to the target accuracy of the leading soliton's speed
    c_ref = front_speed(simulate(scene("bm4", record=FIT_RECORD, dt_natural=0.001)))
    limit = safe_dt(base) / T_nat
    grid = limit * 2.0 ** (-0.25 * np.arange(0, 40))
    print(
        f"\ntime to the leading soliton's speed (contacts {FIT[0]}..{FIT[1]}) within {TARGET:g} relative "
        f"(converged c = {c_ref:.12f}, C0' = {c_ref / 10**0.4:.6f})"
    )
    print(
        f"{'integrator':>10} {'dt_natural':>10} {'dt':>9} {'steps':>7} {'rel. error':>10} {'wall s':>8} {'min s':>8} "
        f"{'our verlet dt=1e-3 /':>20}"
    )
    chosen: dict[str, tuple[float, float]] = {}
    scan: dict[str, list[str]] = {}
    for name in NAMES:
        run_of_passes, first_pass, scan[name] = 0, None, []
        for dtn in grid:
            err = front_speed(simulate(scene(name, record=FIT_RECORD, dt_natural=float(dtn)))) / c_ref - 1
            scan[name].append(f"{dtn:.3g}:{err:+.1e}")
            if abs(err) <= TARGET:
                if run_of_passes == 0:
                    first_pass = (float(dtn), err)
                run_of_passes += 1
                if run_of_passes == 3:
                    chosen[name] = first_pass
                    break
            else:
                run_of_passes, first_pass = 0, None
    # the timed runs, interleaved round by round with our verlet at dt = 1e-3
    timed = {name: scene(name, record=FIT_RECORD, dt_natural=dtn) for name, (dtn, _) in chosen.items()}
    timed["verlet@1e-3"] = scene("verlet", record=FIT_RECORD, dt=1e-3)
    walls: dict[str, list[float]] = {k: [] for k in timed}
    last = {}
    for _ in range(REPEATS):
        for key, sc in timed.items():
            last[key] = simulate(sc)
            walls[key].append(last[key].attrs["wall_time_s"])
    w_v = statistics.median(walls["verlet@1e-3"])
    for key, ds in last.items():
        w, w_min = statistics.median(walls[key]), min(walls[key])
        err = front_speed(ds) / c_ref - 1
        note = "   (our verlet at LAMMPS's step)" if key == "verlet@1e-3" else ""
        print(
            f"{key.split('@')[0]:>10} {ds.attrs['dt_natural']:>10.4g} {ds.attrs['dt']:>9.3g} {ds.attrs['steps']:>7d} "
            f"{err:>10.2e} {w:>8.4f} {w_min:>8.4f} {w_v / w:>20.1f}{note}"
        )
    for name in NAMES:
        if name not in chosen:
            print(f"{name:>10}   no step on the grid reaches {TARGET:g}")
    print("\nscan (dt_natural: relative speed error), from the stability limit down:")
    for name in NAMES:
        print(f"  {name:>6}: " + "  ".join(scan[name]))
    print("\nLAMMPS on this scene: benchmarks/bench_lammps.py (nox -s peers).")
    print(f"our runs include peak recording at contacts {FIT[0]}..{FIT[1]} (the figure of merit needs it).")
    print(
        "ratios use the medians; 'min s' is the fastest repeat (the machine may be shared: load averages "
        f"{load0[0]:.2f} at the start, {os.getloadavg()[0]:.2f} at the end, on {os.cpu_count()} cores)"
    )
    print(f"benchmark wall time: {time.perf_counter() - t_start:.1f} s")


if __name__ == "__main__":
    main()
