"""Engine benchmark: the force loop against the hardware floor, each integrator against its force
work, the cost of peak recording, the 1e5-grain chain with and without following the front, and
the time to a given accuracy on the reference scene.

    python benchmarks/bench_engine.py            (about two minutes on 2 cores)
    python benchmarks/bench_engine.py --cost     (sections 1-3 only)

Everything is measured in this one run, side by side, as medians of repeats after a warm-up
that compiles the numba kernels; each target is printed as met or MISSED:

1. the floor, a bare sqrt-bound loop f = P o sqrt(o) (o = max(x, 0), scalar P) over an array of
   the chain's length, and the project's force loop (``accelerations``, n = 3/2) on the state at
   t = 50: force loop / floor <= 1.2;
2. each integrator's run with the recording every run does (the energy watch), the whole chain
   computed, in ns per grain and step, divided by its force work (evaluations per step times the
   force loop): <= 1.25, but for gear4, whose predictor and corrector passes it prints beside;
   and peaks at every contact, the extra time per step in force evaluations.  gear4's ratio and
   the peaks' cost are accepted as measured floors (results independent of the CPU: no FMA
   contraction; one observer serves every integrator), so they are printed without a target;
3. the 1e5-grain case of ``pipeline.analysis.stiff_cases`` following the front and over the whole
   chain (the same dataset, bit for bit: tests/test_follow_front.py);
4. time to accuracy (below).

LAMMPS on the same scene is measured by ``benchmarks/bench_lammps.py``, which ``nox -s bench``
runs next (it says "skipped" without LAMMPS: ``nox -s peers``).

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

import pipeline  # noqa: F401  (first: it points numba's cache at a folder named after the kernels' sources)

# isort: split
import numpy as np
from numba import njit
from results import Results

from pipeline.engine import chain as ch
from pipeline.engine.integrators import INTEGRATORS
from pipeline.engine.kernels import gear4
from pipeline.engine.kernels.forces import accelerations, law_code
from pipeline.engine.simulate import safe_dt, simulate
from pipeline.scenes.model import FIXED_STEP, Chain, Method, Peaks, Record, Scene, Span, Stop, Tolerance

GRAINS = 200
T_END = 100.0
REPEATS = 5
COST_REPEATS = 7
LONG_REPEATS = 3
TARGET = 3e-7
FIT = (40, 180)
NAMES = FIXED_STEP
ACCURACY = f"{TARGET:g}".replace("e-0", "e-")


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
def sqrt_floor(x: np.ndarray, P: float, f: np.ndarray, reps: int) -> float:
    """The hardware floor: ``reps`` passes of f = P o sqrt(o), o = max(x, 0), scalar P."""
    s = 0.0
    for _ in range(reps):
        for i in range(x.shape[0]):
            o = max(x[i], 0.0)
            f[i] = P * o * np.sqrt(o)
        s += f[0]
    return s


@njit(cache=True)
def force_loop(
    u: np.ndarray,
    gap: np.ndarray,
    P: np.ndarray,
    inv_mass: np.ndarray,
    n: float,
    law: int,
    acc: np.ndarray,
    reps: int,
) -> float:
    """The project's force loop: ``reps`` evaluations of the accelerations on a fixed state."""
    s = 0.0
    m = u.shape[0]
    for _ in range(reps):
        accelerations(u, gap, P, inv_mass, n, law, acc, m)
        s += acc[0]
    return s


@njit(cache=True)
def predict_loop(y: np.ndarray, dt: float, reps: int) -> float:
    """``reps`` passes of gear4's predictor alone over the whole state."""
    for _ in range(reps):
        gear4.predict(y, dt, y.shape[1])
    return y[0, 0]


@njit(cache=True)
def correct_loop(y: np.ndarray, acc: np.ndarray, dt: float, corrector: np.ndarray, reps: int) -> float:
    """``reps`` passes of gear4's corrector alone over the whole state."""
    for _ in range(reps):
        gear4.correct(y, acc, dt, corrector, y.shape[1])
    return y[0, 0]


def cost_table(u_mid: np.ndarray, bodies: ch.Bodies, results: Results) -> None:
    """Floor, force loop, each integrator's recorded run against its force work, and the cost of
    peaks at every contact; every repeat measures all of them back to back (the load of a shared
    machine changes from second to second), ratios are medians of the per-repeat ratios."""
    M = bodies.size
    inv_mass = 1.0 / bodies.mass
    law = law_code(bodies.n)
    acc = np.zeros(M)
    x = np.append(u_mid[:-1] - u_mid[1:] - bodies.gap, 0.0)  # the overlaps, one per body
    f = np.zeros(M)
    P = float(bodies.P[0])
    reps = 100_000
    sqrt_floor(x, P, f, 10)
    force_loop(u_mid, bodies.gap, bodies.P, inv_mass, bodies.n, law, acc, 10)
    # a gear4 state: the displacements at t = 50 and small higher rows (normal numbers, no flush)
    y5 = np.vstack([u_mid, 1e-3 * np.random.default_rng(1).standard_normal((4, M))])
    acc5 = np.ascontiguousarray(y5[2] + 1e-6)
    dt5 = 1e-3
    predict_loop(y5.copy(), dt5, 10)
    correct_loop(y5.copy(), acc5, dt5, gear4.GEAR_CORRECTOR, 10)

    def per_grain(fn, *args) -> float:
        t0 = time.perf_counter()
        fn(*args, reps)
        return (time.perf_counter() - t0) / (reps * M) * 1e9

    dt_cost = 0.002
    one = Record(peaks=Peaks(contacts=Span(first=GRAINS // 2, last=GRAINS // 2)))
    runs = {
        name: (
            scene(name, dt_natural=dt_cost),
            scene(name, record=Record(peaks=Peaks(contacts="all")), dt_natural=dt_cost),
            scene(name, record=one, dt_natural=dt_cost),
        )
        for name in NAMES
    }
    fl, fo, pr, co = [], [], [], []
    per: dict[str, list[float]] = {name: [] for name in NAMES}
    pk: dict[str, list[float]] = {name: [] for name in NAMES}
    pk1: dict[str, list[float]] = {name: [] for name in NAMES}
    force_at: dict[str, list[float]] = {name: [] for name in NAMES}
    for _ in range(COST_REPEATS):
        for name in NAMES:
            fl.append(per_grain(sqrt_floor, x, P, f))
            fo.append(per_grain(force_loop, u_mid, bodies.gap, bodies.P, inv_mass, bodies.n, law, acc))
            force_at[name].append(fo[-1])
            bare, peaks, peak1 = runs[name]
            ds = simulate(bare, follow_front=False)
            gs = ds.attrs["steps"] * M
            per[name].append(ds.attrs["wall_time_s"] / gs * 1e9)
            pk[name].append(simulate(peaks, follow_front=False).attrs["wall_time_s"] / gs * 1e9)
            pk1[name].append(simulate(peak1, follow_front=False).attrs["wall_time_s"] / gs * 1e9)
        pr.append(per_grain(predict_loop, y5.copy(), dt5) / fo[-1])
        co.append(per_grain(correct_loop, y5.copy(), acc5, dt5, gear4.GEAR_CORRECTOR) / fo[-1])
    floor = results.add("floor: bare sqrt-bound loop, ns per grain", statistics.median(fl), ".3f")
    loop = results.add("the project's force loop (n = 3/2), ns per grain", statistics.median(fo), ".3f")
    force_ratio = results.add(
        "force loop / floor", statistics.median([b / a for a, b in zip(fl, fo)]), ".2f", at_most=1.2
    )
    print(
        f"\n1. force loop ({M} bodies, the state at t = {T_END / 2:g}: one soliton inside): ns per grain "
        f"and evaluation (median, least) of {len(fl)} repeats"
    )
    print(f"   bare sqrt-bound loop f = P o sqrt(o) (the floor): {floor.text} ({min(fl):.3f})")
    print(f"   the project's force loop (accelerations, n = 3/2):  {loop.text} ({min(fo):.3f})")
    print(f"   force loop / floor = {force_ratio.text}   {force_ratio.said}")
    print(
        f"\n2. whole runs, dt_natural = {dt_cost}, t = {T_END:g}, the whole chain computed (follow_front=False); "
        "'recorded': the recording every run does\n   (the energy watch every 32 steps); "
        "force work: evals/step x the force loop measured in the same repeat"
    )
    print(
        f"{'integrator':>10} {'evals/step':>10} {'ns/grain/step':>16} {'run / force work':>17} {'target':>22} "
        f"{'peaks at all contacts: evals/step':>34} {'target':>22} {'at one contact':>15}"
    )
    for name in NAMES:
        ev = INTEGRATORS[name].force_evals
        step = results.add(f"{name}: ns per grain and step", statistics.median(per[name]), ".3f")
        ratio = results.add(
            f"{name}: run / its force work ({ev} force evaluation{'s' if ev > 1 else ''} a step)",
            statistics.median([r / (ev * fw) for r, fw in zip(per[name], force_at[name])]),
            ".2f",
            at_most=None if name == "gear4" else 1.25,  # gear4: a measured floor
        )
        peak = results.add(
            f"{name}: peaks at every contact, extra force evaluations a step",
            statistics.median([(b - a) / fw for a, b, fw in zip(per[name], pk[name], force_at[name])]),
            ".2f",  # a measured floor: no target
        )
        peak1 = results.add(
            f"{name}: peaks at one contact, extra force evaluations a step",
            statistics.median([(b - a) / fw for a, b, fw in zip(per[name], pk1[name], force_at[name])]),
            ".2f",
        )
        print(
            f"{name:>10} {ev:>10d} {step.text:>7} ({min(per[name]):>6.3f}) {ratio.text:>17} "
            f"{ratio.said:>22} {peak.text:>34} {peak.said:>22} {peak1.text:>15}"
        )
    predictor = results.add("gear4's predictor alone, in force evaluations", statistics.median(pr), ".2f")
    corrector = results.add("gear4's corrector alone, in force evaluations", statistics.median(co), ".2f")
    print(
        f"   gear4's passes alone, in force evaluations (what its run adds to the force work): predictor "
        f"{predictor.text}, corrector {corrector.text}; peaks 'at one contact': the "
        "observer's cost per call, whatever the number of contacts"
    )


def long_chain(results: Results) -> None:
    """The 1e5-grain case of ``pipeline.analysis.stiff_cases`` (front stop at contact 40, bm4),
    with the work following the front and over the whole chain; the datasets are identical."""
    from pipeline.analysis.stiff_scene import scene as case

    sc = case("N=100000", grains=100_000, peaks=list(range(10, 41, 5)))
    simulate(sc)
    on, off = [], []
    for _ in range(LONG_REPEATS):
        on.append(simulate(sc).attrs["wall_time_s"])
        ds = simulate(sc, follow_front=False)
        off.append(ds.attrs["wall_time_s"])
    front = results.add("1e5-grain chain, following the front", statistics.median(on), ".3f", "s")
    whole = results.add("1e5-grain chain, the whole chain computed", statistics.median(off), ".3f", "s")
    gain = results.add("1e5-grain chain: whole chain / following the front", whole.value / front.value, ".0f")
    print(
        f"\n3. the 1e5-grain chain (stiff_cases 'chain length', bm4, {ds.attrs['steps']} steps): following the "
        f"front {front.text} (least {min(on):.3f}), the whole chain {whole.text} "
        f"(least {min(off):.3f}): {gain.text}x faster"
    )


def main() -> None:
    t_start = time.perf_counter()
    results = Results("engine")
    load0 = os.getloadavg()
    base = scene("bm4", dt_natural=0.01)
    bodies = ch.build_bodies(base)
    T_nat = ch.scales_of(base).time
    print(
        f"reference scene: 1 striker + {GRAINS} grains, P = 10, v0 = 1, n = 3/2, t = {T_END:g}; "
        f"A/v0 = {T_nat:.4f}, stability limit dt_natural <= {safe_dt(base) / T_nat:.4f}; "
        f"medians of repeats"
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
    cost_table(u_mid, bodies, results)
    long_chain(results)
    if "--cost" in sys.argv[1:]:
        print(f"benchmark wall time: {time.perf_counter() - t_start:.1f} s")
        results.write()
        return

    # 4. time to the target accuracy of the leading soliton's speed
    c_ref = front_speed(simulate(scene("bm4", record=FIT_RECORD, dt_natural=0.001)))
    limit = safe_dt(base) / T_nat
    grid = limit * 2.0 ** (-0.25 * np.arange(0, 40))
    print(
        f"\n4. time to the leading soliton's speed (contacts {FIT[0]}..{FIT[1]}) within {TARGET:g} relative "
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
        what = (
            "verlet at dt = 1e-3"
            if key == "verlet@1e-3"
            else f"{key} at dt_natural {ds.attrs['dt_natural']:.4g}"
        )
        wall = results.add(f"to {ACCURACY}: {what}, run time", 1e3 * w, ".3g", "ms")
        results.add(f"to {ACCURACY}: {what}, relative speed error", err, ".1e")
        if key == "verlet@1e-3":
            gain = f"{w_v / w:.1f}"
        else:
            gain = results.add(f"to {ACCURACY}: {what}, verlet at dt = 1e-3 / this", w_v / w, ".1f").text
        print(
            f"{key.split('@')[0]:>10} {ds.attrs['dt_natural']:>10.4g} {ds.attrs['dt']:>9.3g} {ds.attrs['steps']:>7d} "
            f"{err:>10.2e} {wall.value / 1e3:>8.4f} {w_min:>8.4f} {gain:>20}{note}"
        )
    for name in NAMES:
        if name not in chosen:
            results.skip(f"to {ACCURACY}: {name}", f"no step on the grid reaches {TARGET:g}")
            print(f"{name:>10}   no step on the grid reaches {TARGET:g}")
    print("\nscan (dt_natural: relative speed error), from the stability limit down:")
    for name in NAMES:
        print(f"  {name:>6}: " + "  ".join(scan[name]))
    print(
        "\nLAMMPS on this scene: benchmarks/bench_lammps.py (nox -s bench runs it next; needs nox -s peers)."
    )
    print(f"our runs include peak recording at contacts {FIT[0]}..{FIT[1]} (the figure of merit needs it).")
    print(
        "ratios use the medians; 'min s' is the fastest repeat (the machine may be shared: load averages "
        f"{load0[0]:.2f} at the start, {os.getloadavg()[0]:.2f} at the end, on {os.cpu_count()} cores)"
    )
    print(f"benchmark wall time: {time.perf_counter() - t_start:.1f} s")
    results.write()


if __name__ == "__main__":
    main()
