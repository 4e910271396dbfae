"""The stiff and extreme cases' scenes and rows (:mod:`pipeline.analysis.stiff_cases` runs the
families): a case's scene (paper units, one striker unless said), its step kept clear of the
guard, the speeds and C0' measured on it, and the report's row of a case that runs or is
refused.  ``SAFE_FRACTION``: a run that should not test the guard uses dt = min(dt_natural * A/v0,
SAFE_FRACTION * safe_dt), because dt_natural is a fraction of the *striker's* time scale, which
for a heavy striker is much slower than the chain's contacts."""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass

import numpy as np
import xarray as xr

from pipeline.analysis.fits import first_arrivals, fit_speed
from pipeline.engine import chain as ch
from pipeline.engine.outcome import SimulationError
from pipeline.engine.simulate import check_step, resolve_dt, safe_dt
from pipeline.scenes.model import Scene

DT_NATURAL = 0.02
"""Step of the cases, in natural time units (the paper.yaml default when written; every check
compares runs at one dt_natural, so the checks hold for any step the guard accepts)."""
SAFE_FRACTION = 0.1
ENERGY_BOUND = 1e-6
"""Energy tolerance of the cases that must run (the paper's)."""
SCALING_RTOL = 1e-9
"""Invariance under the scaling symmetry: equal C0' to this relative accuracy (rounding only)."""
WAVE_RTOL = 2e-3
"""A soliton's speed against the exact solitary wave's at its measured amplitude (a lone soliton
agrees to ~1e-8; the third of a heavy striker's train, still separating, to ~1e-3)."""
TRAIN = 3
"""Solitons of a heavy striker's train that are checked."""

STEEL_Y, STEEL_SIGMA, STEEL_RADIUS, STEEL_RHO = 200e9, 0.3, 0.01, 7800.0


@dataclass(frozen=True)
class Row:
    """One case of the table: what ran (or was refused) and what was checked."""

    family: str
    case: str
    integrator: str
    dt: float
    dt_natural: float
    steps: int
    wall_s: float
    energy_drift: float
    measured: str
    expected: str
    ok: bool

    def as_dict(self) -> dict:
        return asdict(self)


# ------------------------------------------------------------------------------------------ helpers


def steel_beads() -> dict[str, float]:
    """Steel beads in SI units: P from Eq. (1), P = 2Y/(3(1-sigma^2)) sqrt(R/2) (N/m^1.5), mass
    rho 4/3 pi R^3 (kg), diameter 2R (m)."""
    P = 2.0 * STEEL_Y / (3.0 * (1.0 - STEEL_SIGMA**2)) * math.sqrt(STEEL_RADIUS / 2.0)
    m = STEEL_RHO * 4.0 / 3.0 * math.pi * STEEL_RADIUS**3
    return {"P": P, "mass": m, "diameter": 2.0 * STEEL_RADIUS}


def scene(
    name: str,
    grains: int = 60,
    strikers: dict | None = None,
    law: dict | None = None,
    chain: dict | None = None,
    integrator: str = "bm4",
    dt_natural: float | None = DT_NATURAL,
    dt: float | None = None,
    stop: dict | None = None,
    peaks: list[int] | None = None,
    energy_every: float | None = None,
    tolerance: float = ENERGY_BOUND,
) -> Scene:
    """A case scene: ``peaks`` are the observed contacts (threshold 1e-3 A), the stop defaults to
    the front reaching the last of them."""
    peaks = peaks if peaks is not None else list(range(20, 51, 5))
    record: dict = {"peaks": {"contacts": peaks, "threshold": 1e-3}}
    if energy_every is not None:
        record["energy"] = {"every": energy_every}
    method = {"integrator": integrator, "dt": dt, "dt_natural": None if dt is not None else dt_natural}
    return Scene.model_validate(
        {
            "name": name,
            "chain": {"grains": grains, **(chain or {})},
            "strikers": strikers or {},
            "law": law or {},
            "method": method,
            "stop": stop or {"front_contact": peaks[-1], "after": 0.0},
            "record": record,
            "tolerance": {"energy": tolerance},
        }
    )


def guarded(sc: Scene) -> Scene:
    """``sc`` with its step lowered to SAFE_FRACTION of the guard's limit where it is above it."""
    dt = resolve_dt(sc)
    limit = SAFE_FRACTION * safe_dt(sc)
    if dt <= limit:
        return sc
    return sc.model_copy(update={"method": sc.method.model_copy(update={"dt": limit, "dt_natural": None})})


def soliton_speeds(ds: xr.Dataset, count: int = 1, rel: float = 0.2) -> tuple[np.ndarray, np.ndarray]:
    """(speeds, amplitudes at the last observed contact) of the first ``count`` peaks above ``rel``
    times the largest peak at the last observed contact, at every observed contact, in order of
    arrival; speeds in contacts per time unit, amplitudes in the scene's length unit (NaN where
    fewer peaks arrived)."""
    contact = np.asarray(ds["peak_contact"].values, float)
    t, v = np.asarray(ds["peak_time"].values, float), np.asarray(ds["peak_compression"].values, float)
    contacts = np.unique(contact[np.isfinite(contact)].astype(np.int64))
    last = contact == contacts[-1]
    big = rel * float(np.max(v[last]))
    arr = first_arrivals(contact, t, contacts, count, v, big)
    speeds = np.array([fit_speed(contacts, arr[q])[0] for q in range(count)])
    keep = last & (v > big)
    amps = v[keep][np.argsort(t[keep])][:count]
    return speeds, np.pad(amps, (0, count - amps.size), constant_values=np.nan)


def c0_of(ds: xr.Dataset, sc: Scene, q: int = 0) -> float:
    """C0' of the q-th soliton of a run (Eq. 5, with the chain's grain mass)."""
    speeds, _ = soliton_speeds(ds, q + 1)
    return ch.c0_prime(float(speeds[q]), sc.law, sc.chain.mass, sc.strikers.v0)


def case_row(
    family: str,
    case: str,
    sc: Scene,
    ds: xr.Dataset | None,
    measured: str,
    expected: str,
    ok: bool,
    wall: float | None = None,
) -> Row:
    if ds is None:
        dt = resolve_dt(sc)
        return Row(
            family,
            case,
            sc.method.integrator,
            dt,
            dt / ch.scales_of(sc).time,
            0,
            wall or 0.0,
            math.nan,
            measured,
            expected,
            ok,
        )
    return Row(
        family,
        case,
        sc.method.integrator,
        float(ds.attrs["dt"]),
        float(ds.attrs["dt_natural"]),
        int(ds.attrs["steps"]),
        float(ds.attrs["wall_time_s"]),
        float(ds.attrs["energy_rel_drift"]),
        measured,
        expected,
        ok,
    )


def refusal(sc: Scene) -> tuple[str | None, float]:
    """(the guard's message or None, seconds it took): the step check alone, before any run."""
    t0 = time.perf_counter()
    try:
        check_step(sc, resolve_dt(sc))
    except SimulationError as exc:
        return str(exc), time.perf_counter() - t0
    return None, time.perf_counter() - t0


def refused_row(family: str, case: str, sc: Scene) -> Row:
    """A case that must be refused up front, naming the step and a safe one."""
    msg, took = refusal(sc)
    ok = msg is not None and "too large" in msg and f"{resolve_dt(sc):.4g}" in msg and "use dt <=" in msg
    shown = msg.split(": ", 1)[1] if msg else "not refused"
    return case_row(
        family,
        case,
        sc,
        None,
        f"refused in {took * 1e3:.2f} ms: {shown}",
        "refused up front, with the cause and a safe step",
        ok,
        took,
    )
