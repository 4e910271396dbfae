"""Work-precision study: the error of every integrator against its run time, and the choice of
the default.  The functions the study is made of (errors against the reference, the cheapest
setting per check, the recommendation with its safety margin, the cost model, observed orders);
:mod:`pipeline.analysis.work_precision_study` assembles the study from them, and
:mod:`pipeline.analysis.timing` times the reruns.

Errors are dimensionless (state over A and v0, energy drift, C0', far arrival time); times in
seconds.  The scenario, the error definitions and the decision rule: docs/work_precision.md.
"""

from __future__ import annotations

import math
import re

import numpy as np
import xarray as xr

from pipeline.analysis.fits import first_arrivals, fit_line, fit_speed
from pipeline.engine.chain import c0_prime, relative_drift
from pipeline.scenes.model import Law
from pipeline.store import members

TOLERANCES: dict[str, float] = {
    "state": 1e-3,
    "energy": 1e-6,
    "c0": 1e-4,
    "arrival": 1e-4,
}
"""Tolerance of each paper check, as a relative error.

* state 1e-3: a field drawn in a figure (compression, velocity profile) is read to ~1e-3 of its
  scale (a few pixels in a 1000-pixel panel);
* energy 1e-6: the paper's tolerance on the energy drift (``figures/paper.yaml``), above which
  a run of the pipeline fails;
* c0 1e-4: the paper quotes C0' to about three digits (Fig. 2 separates the solitons by ~1e-2),
  so 1e-4 leaves a factor 10 below the last digit read;
* arrival 1e-4: the same relative accuracy for an arrival time (Figs. 1, 3, 4 read times to
  ~1e-3 of the run)."""

CHECKS = ("state", "energy", "c0", "arrival")
SOLITON_MIN_FRACTION = 0.1
"""Peaks below this fraction of the overlap scale A are not soliton peaks."""
SOLITONS = 2
PAPER_DT = 1e-4
"""The paper's step (time units); the study's paper point may differ from it by < 1e-5 relative."""
RECOMMEND_MARGIN = 1.5
"""The recommended default must meet every tolerance by this factor (error <= tolerance / 1.5).
The long cases are a sample of the figures' members, and a run's energy drift varies erratically
from member to member: in a scan of all 33 members of Figs. 2, 5 and 7 the worst member's drift
exceeds the next worst by up to 1.45x (bm4 at dt_natural 0.032: Fig. 5 gap 1.4, 1.28e-6, against
gap 0.8, 8.8e-7), and neighbouring gaps differ by up to 1.6x.  A default that passes the sampled
worst case by less than that would fail at a member (or a figure changed later) a little harder
than those sampled, and the engine aborts such a run.  Settings that meet the tolerances without
this margin are still marked (``meets_*``, ``cheapest_*``, ``cheapest_all``)."""
CANDIDATE_COST_FACTOR = 2.0
"""Candidates for the recommendation: within this factor of the least modelled cost (80 grains).
They are then timed on the figures' own run (``work_precision_study.measure_timings``), since the
80-grain costs rank settings differently from the figures' 300-grain runs by up to 1.3x (measured:
gear4 at dt_natural 0.00625 against bm4 at 0.025 costs 1.24x on 80 grains, 1.59x on the Fig. 5
run)."""
COST_TIE = 0.15
"""Modelled costs within this relative distance of the least count as equal in the recommendation.
Timings on a shared machine scatter by 10-30 % between reruns of one setting (the min-max of the
table), and the medians of whole passes drift by ~10 % with the load of the machine: a smaller
difference does not say which setting the figures run faster."""
LONG_PREFIX = "long_"
"""Groups named ``long_<case>`` are the long energy cases of check (b)."""
FIGURES_GROUP = "figures_default"
"""The group run with the figures' own method (paper.yaml's defaults)."""
DT_MATCH_RTOL = 1e-6
"""A step matches a ladder setting within this relative distance."""

_LABEL = re.compile(r"^(?P<integ>[a-z0-9]+) (?P<what>dt_natural|dt|rtol)=(?P<value>[-+.e0-9]+)")


# -------------------------------------------------------------------------------- one run


def _peaks(ds: xr.Dataset) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return (
        np.asarray(ds["peak_contact"].values, float),
        np.asarray(ds["peak_time"].values, float),
        np.asarray(ds["peak_compression"].values, float),
    )


def run_observables(
    ds: xr.Dataset, contacts: np.ndarray, law: dict, grain_mass: float, v0: float, overlap: float
) -> dict[str, np.ndarray | float]:
    """What the errors are made of, for one run: final state, energy drift, C0' of each soliton,
    arrival time of soliton 1 at the last contact of ``contacts``."""
    contact, time, value = _peaks(ds)
    arrivals = first_arrivals(contact, time, contacts, SOLITONS, value, SOLITON_MIN_FRACTION * overlap)
    lawm = Law(P=law["P"], n=law["n"])
    c0 = np.array(
        [c0_prime(fit_speed(contacts, arrivals[q])[0], lawm, grain_mass, v0) for q in range(SOLITONS)]
    )
    drift = relative_drift(ds["total_energy"].values)
    return {
        "u": np.asarray(ds["final_displacement"].values, float),
        "v": np.asarray(ds["final_velocity"].values, float),
        "energy": drift,
        "c0": c0,
        "arrival": float(arrivals[0, -1]),
    }


def errors(run: dict, ref: dict, overlap: float, v0: float) -> dict[str, float]:
    """The relative errors of a run against the reference (both from ``run_observables``):
    state (a), energy (b), C0' of each soliton and the worse (c), arrival (d); see the module
    docstring."""
    du = np.max(np.abs(run["u"] - ref["u"])) / overlap
    dv = np.max(np.abs(run["v"] - ref["v"])) / v0
    c0 = np.abs(run["c0"] - ref["c0"]) / ref["c0"]
    return {
        "state": float(max(du, dv)),
        "energy": float(run["energy"]),
        "c0_1": float(c0[0]),
        "c0_2": float(c0[1]),
        "c0": float(np.max(c0)) if np.all(np.isfinite(c0)) else math.nan,
        "arrival": abs(run["arrival"] - ref["arrival"]) / ref["arrival"],
    }


def case_label(group: str, scene: dict, end_time: float) -> str:
    """A run in words, from its group name (``long_fig<N><panel>[_...]``) and its scene, e.g.
    ``"Fig. 5: 2 strikers, Δx12 = 1.4, 300 grains, T = 130"`` (gap in grain diameters, T in time
    units); without a figure in the group name, the part after the colon only."""
    m = re.fullmatch(r"long_fig(\d+)([a-z]?)(?:_.*)?", group)
    st = scene["strikers"]
    gaps = st.get("gaps") or [0.0]
    gap = f", Δx12 = {float(gaps[0]):.3g}" if int(st["count"]) > 1 else ""
    t = scene["stop"].get("time") or end_time
    what = f"{st['count']} strikers{gap}, {scene['chain']['grains']} grains, T = {float(t):g}"
    return f"Fig. {m[1]}" + (f"({m[2]})" if m[2] else "") + f": {what}" if m else what


def case_short(case: str) -> str:
    """The figure and the gap of a case label: ``"Fig. 5, Δx12 = 1.4"``."""
    fig, _, rest = case.partition(": ")
    gap = re.search(r"Δx12 = [^,]+", rest)
    return f"{fig}, {gap[0]}" if gap else fig


def long_drifts(raws: dict[str, xr.Dataset], labels: list[str]) -> tuple[list[str], np.ndarray]:
    """The long energy cases (groups ``long_*``, in file order): their labels and the relative drift
    (case, setting) of each setting of ``labels`` run there (NaN where not run), measured as the
    engine measures it: the larger of its ``energy_rel_drift`` (chunk ends and recorded series) and
    the recorded series itself."""
    where = {lab: i for i, lab in enumerate(labels)}
    names = [g for g in raws if g.startswith(LONG_PREFIX)]
    drift = np.full((len(names), len(labels)), np.nan)
    cases = []
    for k, name in enumerate(names):
        lg = raws[name]
        scene0 = members.scene(lg)
        cases.append(case_label(name, scene0, float(lg["run_end_time"].values[0])))
        for j, lab in enumerate(str(x) for x in lg["setting"].values):
            if lab not in where:
                raise ValueError(f"{name}[{lab}] is not a setting of study")
            drift[k, where[lab]] = max(
                relative_drift(lg["total_energy"].isel(member=j).values),
                float(lg["run_energy_rel_drift"].values[j]),
            )
    return cases, drift


def figures_setting(
    raws: dict[str, xr.Dataset], labels: list[str], integ: np.ndarray, dt: np.ndarray, cases: list[str]
) -> dict:
    """Attributes of the figures' own setting (group ``figures_default``, run with paper.yaml's
    method): ``figures_method`` in words, ``figures_integrator``, ``figures_dt_natural``, the study
    setting of the same integrator and step (``figures_setting``, "none" if not on the ladders), and
    the drift of that run (``figures_case``, ``figures_case_drift``).  Empty without the group."""
    group = raws.get(FIGURES_GROUP)
    if group is None:
        return {}
    scene, ds = members.scene(group), members.run(group)
    name, step = scene["method"]["integrator"], float(ds.attrs["dt"])
    hit = [
        i
        for i in range(len(labels))
        if integ[i] == name and name != "dop853" and abs(dt[i] / step - 1.0) <= DT_MATCH_RTOL
    ]
    method = (
        f"{name} rtol={scene['method']['rtol']:g}"
        if name == "dop853"
        else f"{name} dt_natural={float(ds.attrs['dt_natural']):.6g}"
        if scene["method"].get("dt_natural")
        else f"{name} dt={step:g}"
    )
    drift = max(relative_drift(ds["total_energy"].values), float(ds.attrs["energy_rel_drift"]))
    what = case_label(FIGURES_GROUP, scene, float(ds.attrs["end_time"]))
    named = [c for c in cases if c.endswith(": " + what)]
    return {
        "figures_method": method,
        "figures_integrator": name,
        "figures_dt_natural": float(ds.attrs["dt_natural"]),
        "figures_setting": labels[hit[0]] if hit else "none",
        "figures_case": named[0] if named else what,
        "figures_case_drift": drift,
    }


def parse_label(label: str) -> tuple[str, str, float]:
    """(integrator, kind, value) of a setting label: kind is dt_natural, dt or rtol."""
    m = _LABEL.match(label)
    if m is None:
        raise ValueError(
            f"setting label {label!r} is not '<integrator> dt_natural=<x>', "
            "'<integrator> dt=<x> ...' or 'dop853 rtol=<r>'"
        )
    return m["integ"], m["what"], float(m["value"])


# -------------------------------------------------------------------------------- the choice


def _fineness(ds: xr.Dataset) -> np.ndarray:
    """A key that grows with the accuracy asked for: steps (fixed step), -log10(rtol) (dop853)."""
    rtol = ds["rtol"].values
    return np.where(np.isfinite(rtol), -np.log10(np.where(np.isfinite(rtol), rtol, 1.0)), ds["steps"].values)


def converged_from(ds: xr.Dataset, mask: np.ndarray, integrator: str) -> int | None:
    """The coarsest setting of ``integrator`` from which it and every finer one satisfy ``mask``."""
    idx = np.nonzero(ds["integrator"].values == integrator)[0]
    idx = idx[np.argsort(_fineness(ds)[idx], kind="stable")]
    best = None
    for i in idx[::-1]:  # finest first
        if not mask[i]:
            break
        best = int(i)
    return best


def cheapest(ds: xr.Dataset, mask: np.ndarray, integrators: tuple[str, ...] | None = None) -> int | None:
    """The cheapest setting meeting ``mask`` (see the module docstring): per integrator the coarsest
    setting converged from there on, then the least modelled cost (``cost_model_s``)."""
    names = integrators or tuple(dict.fromkeys(ds["integrator"].values.tolist()))
    picks = [i for i in (converged_from(ds, mask, n) for n in names) if i is not None]
    if not picks:
        return None
    cost = ds["cost_model_s"].values
    return min(picks, key=lambda i: cost[i])


def candidates(
    ds: xr.Dataset,
    mask: np.ndarray,
    min_margin: float = RECOMMEND_MARGIN,
    factor: float = CANDIDATE_COST_FACTOR,
) -> list[int]:
    """The settings the recommendation chooses from, cheapest (modelled cost) first: per integrator
    the coarsest setting from which every finer one meets ``mask`` with ``margin >= min_margin``
    (``converged_from``), if its modelled cost is within ``factor`` of the least of those."""
    mask = np.asarray(mask, bool) & (ds["margin"].values >= min_margin)
    names = tuple(dict.fromkeys(ds["integrator"].values.tolist()))
    picks = [i for i in (converged_from(ds, mask, n) for n in names) if i is not None]
    if not picks:
        return []
    cost = ds["cost_model_s"].values
    least = min(cost[i] for i in picks)
    return sorted((i for i in picks if cost[i] <= factor * least), key=lambda i: cost[i])


def recommend(
    ds: xr.Dataset,
    mask: np.ndarray,
    tie: float = COST_TIE,
    min_margin: float = RECOMMEND_MARGIN,
    cost: np.ndarray | None = None,
) -> tuple[int | None, list[int]]:
    """The recommended setting among the ``candidates`` (those meeting ``mask`` with the margin),
    and the near-ties it was chosen from (cheapest first): the candidates whose ``cost`` (default
    ``cost_model_s``; NaN: not a candidate) is within ``tie`` (relative) of the least; of those,
    the one with the largest ``margin`` (then the cheaper)."""
    cost = ds["cost_model_s"].values if cost is None else np.asarray(cost, float)
    picks = [i for i in candidates(ds, mask, min_margin, math.inf) if np.isfinite(cost[i])]
    if not picks:
        return None, []
    margin = ds["margin"].values
    least = min(cost[i] for i in picks)
    near = sorted((i for i in picks if cost[i] <= (1.0 + tie) * least), key=lambda i: cost[i])
    return max(near, key=lambda i: (margin[i], -cost[i])), near


def theil_sen(x: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """Robust line y = a + b x: b the median of the pairwise slopes, a the median of y - b x."""
    i, j = np.triu_indices(x.size, k=1)
    keep = x[j] != x[i]
    b = float(np.median((y[j] - y[i])[keep] / (x[j] - x[i])[keep])) if keep.any() else 0.0
    return float(np.median(y - b * x)), b


def cost_model(ds: xr.Dataset) -> np.ndarray:
    """Modelled wall time of each setting: per fixed-step integrator a robust line through (steps,
    median wall time) of its whole ladder, which pools a dozen measurements against the noise of
    millisecond timings on a shared machine; dop853 (whose cost is not set by its grid) keeps its
    median."""
    wall, steps = ds["wall_time_s"].values, ds["steps"].values
    out = wall.copy()
    for name in dict.fromkeys(ds["integrator"].values.tolist()):
        sel = ds["integrator"].values == name
        if name == "dop853" or sel.sum() < 3:
            continue
        a, b = theil_sen(steps[sel], wall[sel])
        out[sel] = np.maximum(a, 0.0) + b * steps[sel]
    return out


def observed_order(ds: xr.Dataset, key: str, floor: float) -> dict[str, float]:
    """Slope of log(error_<key>) against log(dt) per fixed-step integrator, on errors > 10 floor."""
    out = {}
    for name in dict.fromkeys(ds["integrator"].values.tolist()):
        if name == "dop853":
            continue
        sel = ds["integrator"].values == name
        err, dt = ds[f"error_{key}"].values[sel], ds["dt"].values[sel]
        ok = np.isfinite(err) & (err > 10 * floor)
        if ok.sum() >= 3:
            out[name] = fit_line(np.log(dt[ok]), np.log(err[ok])).slope
    return out


def paper_index(ds: xr.Dataset) -> int:
    """The setting closest to the paper's (gear4, dt = 1e-4)."""
    gear = ds["integrator"].values == "gear4"
    rel = np.where(gear, np.abs(ds["dt"].values / PAPER_DT - 1.0), np.inf)
    i = int(np.argmin(rel))
    if rel[i] > 1e-5:
        raise ValueError("the study has no gear4 setting at the paper's dt = 1e-4")
    return i
