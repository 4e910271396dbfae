"""Stiff and extreme cases: each runs with a bounded energy error and the expected scaling, or is
refused before it starts with an error that names the cause and a safe step.

:func:`run_cases` runs every case and returns one :class:`Row` per case for the replication report
(:func:`markdown` renders them); ``tests/test_stiff.py`` asserts the same checks case by case.

Families (paper units unless said: m = 1, P = 10, 2R = 1, n = 3/2, v0 = 1; one striker):

* ``impact velocity``  v0 = 1e-6 ... 1e6 at the same dt_natural: the runs are images of each other
  under the scaling symmetry, so C0' = c / ((P/m)^(2/5) v0^(1/5)) is the same to rounding
  (c proportional to v0^(1/5));
* ``force constant``   P = 1e-3 ... 1e6, and steel beads in SI units (Y = 200 GPa, sigma = 0.3,
  R = 1 cm through Eq. (1), m = rho 4/3 pi R^3 with rho = 7800 kg/m^3, v0 = 1 m/s; lengths in
  metres, overlaps ~3e-5 m, times in microseconds): C0' the same (c proportional to (P/m)^(2/5));
  the paper's absolute step dt = 1e-4 copied into the SI scene is refused;
* ``mass ratio``       striker/grain mass 1e-2 ... 1e3: every soliton's speed equals the exact
  solitary wave's at its measured amplitude (``pipeline.analysis.travelling_wave``); a heavy striker makes
  a train of solitons of decreasing amplitude; dt_natural 0.02 of a heavy striker's (slow) time
  scale is refused by the step guard;
* ``exponent``         n = 1, 1.5, 2, 2.5, 3: C0' the same at v0 = 1 and v0 = 1e-3 (c proportional
  to v0^((n-1)/(n+1))); for n > 1 the speed equals the exact solitary wave's, for n = 1 (no
  solitary wave) the peak moves at about the long-wave sound speed sqrt(P/m);
* ``chain length``     up to 1e5 grains: the same peaks as on a short chain;
* ``large gap``        Delta x12 = 10 ... 1000 grain diameters: the first soliton is the one-striker
  soliton (striker 2 is still in free flight), over up to ~1e5 steps;
* ``long run``         1e7 steps of a small chain: round-off stays bounded;
* ``step guard``       every fixed-step integrator just under the guard's limit runs finite and
  bounded; just over it is refused up front.

Speeds are fitted as in ``pipeline.analysis.work_precision`` (``fits.first_arrivals``: first peaks
above 10% of A at each contact, least squares of arrival time against contact).
The cases' scenes and rows: :mod:`pipeline.analysis.stiff_scene`.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from pipeline.analysis.stiff_scene import (
    DT_NATURAL,
    ENERGY_BOUND,
    SCALING_RTOL,
    TRAIN,
    WAVE_RTOL,
    Row,
    c0_of,
    case_row,
    guarded,
    refusal,
    refused_row,
    scene,
    soliton_speeds,
    steel_beads,
)
from pipeline.analysis.travelling_wave import speed_at_amplitude
from pipeline.engine import chain as ch
from pipeline.engine.simulate import safe_dt, simulate
from pipeline.scenes.model import FIXED_STEP, Scene

# ------------------------------------------------------------------------------------------ families


def family_impact_velocity() -> list[Row]:
    """C0' at v0 = 1e-6 ... 1e6 equals its v0 = 1 value to rounding."""
    rows, runs = [], {}
    for v0 in (1.0, 1e-6, 1e-3, 1e3, 1e6):
        sc = scene(f"v0={v0:g}", strikers={"velocity": v0})
        ds = simulate(sc)
        runs[v0] = (sc, ds, c0_of(ds, sc))
    c_ref = runs[1.0][2]
    for v0, (sc, ds, c0) in runs.items():
        dev = abs(c0 / c_ref - 1.0)
        A = float(ds.attrs["overlap_scale"])
        rows.append(
            case_row(
                "impact velocity",
                f"v0 = {v0:g} (A = {A:.3g} diameters)",
                sc,
                ds,
                f"C0' = {c0:.9f}, c = {c0 * sc.law.P**0.4 * v0**0.2:.6g}; |C0'/C0'(v0=1) - 1| = {dev:.1e}",
                f"same C0' (c ~ v0^(1/5)) to {SCALING_RTOL:g}; energy <= {ENERGY_BOUND:g}",
                dev <= SCALING_RTOL and float(ds.attrs["energy_rel_drift"]) <= ENERGY_BOUND,
            )
        )
    return rows


def family_force_constant() -> list[Row]:
    """C0' at P = 1e-3 ... 1e6 and for steel beads in SI equals its paper-units value."""
    rows, runs = [], {}
    for P in (10.0, 1e-3, 1.0, 1e3, 1e6):
        sc = scene(f"P={P:g}", law={"P": P})
        ds = simulate(sc)
        runs[f"P = {P:g}"] = (sc, ds, c0_of(ds, sc), "")
    st = steel_beads()
    sc = scene(
        "steel",
        chain={"mass": st["mass"], "diameter": st["diameter"]},
        strikers={"mass": st["mass"], "velocity": 1.0},
        law={"P": st["P"]},
    )
    ds = simulate(sc)
    c0 = c0_of(ds, sc)
    c = c0 * (st["P"] / st["mass"]) ** 0.4
    note = (
        f"; A = {ds.attrs['overlap_scale']:.3g} m, A/v0 = {ds.attrs['time_scale'] * 1e6:.3g} us, "
        f"dt = {ds.attrs['dt'] * 1e9:.3g} ns, c = {c:.4g} grains/s = {c * st['diameter']:.4g} m/s"
    )
    case = f"steel beads, SI (P = {st['P']:.4g} N/m^1.5, m = {st['mass']:.4g} kg, v0 = 1 m/s)"
    runs[case] = (sc, ds, c0, note)
    c_ref = runs["P = 10"][2]
    for case, (sc, ds, c0, note) in runs.items():
        dev = abs(c0 / c_ref - 1.0)
        rows.append(
            case_row(
                "force constant",
                case,
                sc,
                ds,
                f"C0' = {c0:.9f}; deviation {dev:.1e}{note}",
                f"same C0' (c ~ (P/m)^(2/5)) to {SCALING_RTOL:g}; energy <= {ENERGY_BOUND:g}",
                dev <= SCALING_RTOL and float(ds.attrs["energy_rel_drift"]) <= ENERGY_BOUND,
            )
        )
    paper_dt = scene(
        "steel-dt1e-4",
        chain={"mass": st["mass"], "diameter": st["diameter"]},
        strikers={"mass": st["mass"], "velocity": 1.0},
        law={"P": st["P"]},
        dt=1e-4,
    )
    rows.append(refused_row("force constant", "steel beads, SI, with the paper's dt = 1e-4 (s)", paper_dt))
    return rows


def family_mass_ratio() -> list[Row]:
    """Soliton speeds against the exact solitary wave at each mass ratio; trains for heavy strikers."""
    rows = []
    for ratio in (1e-2, 1e-1, 1.0, 10.0, 100.0, 1e3):
        heavy = ratio > 1.0
        if heavy:  # a train: give it room to separate (300 grains, peaks from contact 150 on)
            base = scene(
                f"M/m={ratio:g}",
                grains=300,
                strikers={"mass": ratio},
                peaks=[150, 175, 200, 225, 250, 290],
                stop={"time": 150.0},
            )
        else:
            base = scene(f"M/m={ratio:g}", grains=70, strikers={"mass": ratio}, peaks=[20, 30, 40, 50, 60])
        if refusal(base)[0] is not None:
            rows.append(refused_row("mass ratio", f"M/m = {ratio:g} at dt_natural = {DT_NATURAL}", base))
        sc = guarded(base)
        ds = simulate(sc)
        count = TRAIN if heavy else 1
        speeds, amps = soliton_speeds(ds, count)
        wave = np.array(
            [
                speed_at_amplitude(sc.law.n, sc.law.P, sc.chain.mass, a) if np.isfinite(a) else np.nan
                for a in amps
            ]
        )
        dev = np.abs(speeds / wave - 1.0)
        ok = bool(np.all(dev <= WAVE_RTOL)) and float(ds.attrs["energy_rel_drift"]) <= ENERGY_BOUND
        measured = (
            f"amplitudes {np.array2string(amps, precision=4)} grain diameters, "
            f"|c/c_wave - 1| <= {np.max(dev):.1e}"
        )
        expected = f"c = exact solitary wave's at its amplitude (to {WAVE_RTOL:g})"
        if heavy:
            ok = ok and bool(np.all(np.diff(amps) < 0) and np.all(np.diff(speeds) < 0))
            expected += f"; the first {TRAIN} of a train, amplitude and speed decreasing"
        rows.append(
            case_row(
                "mass ratio",
                f"M/m = {ratio:g}" + (" (step: guard/10)" if sc is not base else ""),
                sc,
                ds,
                measured,
                expected,
                ok,
            )
        )
    return rows


def family_exponent() -> list[Row]:
    """C0' independent of v0 for n = 1 ... 3; speeds against the exact wave (n > 1)."""
    rows = []
    for n in (1.0, 1.5, 2.0, 2.5, 3.0):
        runs = []
        for v0 in (1.0, 1e-3):
            sc = scene(f"n={n:g},v0={v0:g}", law={"n": n}, strikers={"velocity": v0})
            ds = simulate(sc)
            runs.append((sc, ds, c0_of(ds, sc)))
        (sc, ds, c0), (_, ds2, c0b) = runs
        dev = abs(c0b / c0 - 1.0)
        speeds, amps = soliton_speeds(ds, 1)
        if n > 1.0:
            ref = speed_at_amplitude(n, sc.law.P, sc.chain.mass, float(amps[0]))
            wave_dev, what = abs(speeds[0] / ref - 1.0), "exact solitary wave"
            tol = WAVE_RTOL
        else:
            ref = math.sqrt(sc.law.P / sc.chain.mass)
            wave_dev, what, tol = abs(speeds[0] / ref - 1.0), "sound speed sqrt(P/m)", 0.1
        drift = max(float(ds.attrs["energy_rel_drift"]), float(ds2.attrs["energy_rel_drift"]))
        ok = dev <= SCALING_RTOL and wave_dev <= tol and drift <= ENERGY_BOUND
        rows.append(
            case_row(
                "exponent",
                f"n = {n:g}",
                sc,
                ds,
                f"C0' = {c0:.7f}, at v0 = 1e-3 deviation {dev:.1e}; c/{what} - 1 = {wave_dev:.1e}",
                f"C0' independent of v0 (c ~ v0^((n-1)/(n+1))) to {SCALING_RTOL:g}; c = {what} to {tol:g}",
                ok,
            )
        )
    return rows


def family_chain_length(lengths: tuple[int, ...] = (1_000, 10_000, 100_000)) -> list[Row]:
    """Long chains give the short chain's peaks (the grains ahead of the front stay at rest)."""
    rows = []
    peaks = list(range(10, 41, 5))
    short = scene("N=60", grains=60, peaks=peaks)
    ref = simulate(short)
    t_ref = np.asarray(ref["peak_time"].values)
    for N in lengths:
        sc = scene(f"N={N}", grains=N, peaks=peaks)
        ds = simulate(sc)
        t = np.asarray(ds["peak_time"].values)
        same = t.shape == t_ref.shape and float(np.max(np.abs(t - t_ref))) <= 1e-12 * float(t_ref.max())
        ns = 1e9 * float(ds.attrs["wall_time_s"]) / (float(ds.attrs["force_evaluations"]) * (N + 1))
        rows.append(
            case_row(
                "chain length",
                f"N = {N:g}",
                sc,
                ds,
                f"peak times {'equal' if same else 'differ from'} the 60-grain chain's; "
                f"{ns:.2g} ns per grain and force evaluation",
                "the short chain's peaks (to 1e-12); energy <= 1e-6",
                same and float(ds.attrs["energy_rel_drift"]) <= ENERGY_BOUND,
            )
        )
    return rows


def family_large_gap(gaps: tuple[float, ...] = (10.0, 100.0, 1000.0)) -> list[Row]:
    """Two strikers far apart: the first soliton is the one-striker soliton."""
    rows = []
    one = scene("one striker", peaks=list(range(20, 51, 5)))
    c_one = c0_of(simulate(one), one)
    for g in gaps:
        sc = scene(f"gap={g:g}", strikers={"count": 2, "gaps": [g]}, stop={"time": g + 40.0})
        ds = simulate(sc)
        c0 = c0_of(ds, sc)
        dev = abs(c0 / c_one - 1.0)
        case = f"Delta x12 = {g:g} diameters ({g / ch.scales_of(sc).overlap:.3g} A)"
        rows.append(
            case_row(
                "large gap",
                case,
                sc,
                ds,
                f"soliton 1: C0' = {c0:.9f}, |C0'/C0'(one striker) - 1| = {dev:.1e}",
                f"the one-striker C0' to {SCALING_RTOL:g}; energy <= {ENERGY_BOUND:g}",
                dev <= SCALING_RTOL and float(ds.attrs["energy_rel_drift"]) <= ENERGY_BOUND,
            )
        )
    return rows


def family_long_run(steps: int = 10_000_000, integrators: tuple[str, ...] = ("gear4",)) -> list[Row]:
    """``steps`` steps of one striker on 10 grains (the soliton crosses, ejects the last grain, the
    chain flies apart): round-off must stay bounded and the end time exact."""
    rows = []
    for integ in integrators:
        probe = scene("long", grains=10, integrator=integ, peaks=[5], stop={"time": 1.0})
        dt_nat = 1e-5
        T = steps * dt_nat * ch.scales_of(probe).time
        sc = scene(
            f"long-{integ}",
            grains=10,
            integrator=integ,
            dt_natural=dt_nat,
            peaks=[5],
            stop={"time": T},
            tolerance=1e-8,
        )
        ds = simulate(sc)
        exact = int(ds.attrs["steps"]) == steps and abs(float(ds.attrs["end_time"]) - T) <= 1e-12 * T
        ns = 1e9 * float(ds.attrs["wall_time_s"]) / steps
        rows.append(
            case_row(
                "long run",
                f"{steps:.0e} steps, 10 grains",
                sc,
                ds,
                f"{ds.attrs['steps']} steps to t = {ds.attrs['end_time']:.10g}, energy drift "
                f"{ds.attrs['energy_rel_drift']:.1e}; {ns:.0f} ns per step",
                "energy drift <= 1e-8 (round-off), exact step count and end time",
                exact and float(ds.attrs["energy_rel_drift"]) <= 1e-8,
            )
        )
    return rows


GUARD_UNDER, GUARD_OVER = 0.999, 1.001
GUARD_BOUND = 0.05
"""Energy drift that counts as bounded for a run at the guard's limit (accuracy there is the
energy tolerance's business: the largest measured is gear4's, ~1e-2)."""


def guard_scene(integrator: str, factor: float, strikers: int = 1) -> Scene:
    """The paper case (60 grains, to t = 60: the front crosses, ejects the last grains and the chain
    flies apart) at ``factor`` times the guard's limit."""
    sc = scene(
        f"guard-{integrator}-{factor}",
        integrator=integrator,
        strikers={"count": strikers},
        stop={"time": 60.0},
        tolerance=1.0,
    )
    return sc.model_copy(
        update={"method": sc.method.model_copy(update={"dt": factor * safe_dt(sc), "dt_natural": None})}
    )


def family_step_guard() -> list[Row]:
    """Every fixed-step integrator just under the guard's limit runs; just over it is refused."""
    rows = []
    for integ in FIXED_STEP:
        sc = guard_scene(integ, GUARD_UNDER, strikers=2)
        ds = simulate(sc)
        drift = float(ds.attrs["energy_rel_drift"])
        finite = bool(np.all(np.isfinite(ds["peak_time"].values)))
        rows.append(
            case_row(
                "step guard",
                f"{integ} at {GUARD_UNDER} x the limit (omega_max dt = {GUARD_UNDER * 0.5:.4g}), 2 strikers",
                sc,
                ds,
                f"finite, energy drift {drift:.1e}",
                f"finite, energy drift <= {GUARD_BOUND:g}",
                finite and drift <= GUARD_BOUND,
            )
        )
        rows.append(
            refused_row(
                "step guard", f"{integ} at {GUARD_OVER} x the limit", guard_scene(integ, GUARD_OVER, 2)
            )
        )
    return rows


FAMILIES: dict[str, Callable[[], list[Row]]] = {
    "impact velocity": family_impact_velocity,
    "force constant": family_force_constant,
    "mass ratio": family_mass_ratio,
    "exponent": family_exponent,
    "chain length": family_chain_length,
    "large gap": family_large_gap,
    "long run": family_long_run,
    "step guard": family_step_guard,
}


def run_cases(families: tuple[str, ...] | None = None) -> list[Row]:
    """Run the named families (default: all) and return their rows in order."""
    rows: list[Row] = []
    for name in families or tuple(FAMILIES):
        rows.extend(FAMILIES[name]())
    return rows


def markdown(rows: list[Row]) -> str:
    """The rows as a markdown table."""
    head = (
        "| family | case | integrator | dt_natural | steps | wall s | energy drift | measured | expected "
        "| ok |"
    )
    lines = [head, "|---|---|---|---:|---:|---:|---:|---|---|:---:|"]
    for r in rows:
        drift = "-" if not math.isfinite(r.energy_drift) else f"{r.energy_drift:.1e}"
        lines.append(
            f"| {r.family} | {r.case} | {r.integrator} | {r.dt_natural:.3g} | {r.steps} | "
            f"{r.wall_s:.3g} | {drift} | {r.measured} | {r.expected} | {'yes' if r.ok else 'NO'} |"
        )
    return "\n".join(lines) + "\n"
