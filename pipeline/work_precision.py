"""Work-precision study: the error of every integrator against its run time.

Scenario ``figures/work_precision.yaml``: two touching strikers hit a chain of 80 grains (paper
units: m = 1, P = 10, 2R = 1, n = 3/2, v0 = 1); both solitons reach the free end and eject the
last grains before every run stops at the same time T.  Groups:

* ``reference``       -- adaptive DOP853 at rtol 1e-13: the converged reference;
* ``reference_check`` -- bm4 at a small step: an independent check of the reference (its
  disagreement with the reference is the floor below which errors are not resolved);
* ``study`` -- the ladders of settings (dim ``setting``, labels ``"<integrator> dt_natural=<x>"``,
  ``"gear4 dt=1e-4 (paper)"`` or ``"dop853 rtol=<r>"``);
* ``long`` -- the energy drift of the coarser fixed-step settings over the run of Fig. 7(a)
  (200 grains, T = 95), where the secular drift of non-symplectic methods shows.

Timings are not read from the cached raw datasets (their wall_time_s is from whichever session made
them): the analysis reruns every scene of ``study`` ``REPEATS`` times, in interleaved passes after
a warm-up run per integrator, and takes the median of the runs' own wall_time_s, so that all
timings of the figure come from one process and one moment; the reruns are checked to reproduce
the raw data bit for bit.  The paper's setting and the recommended default are then timed again in
``PAIR_REPEATS`` interleaved pairs: their ratio of medians is the headline speed-up.

Errors, all dimensionless (against the reference):

* ``error_state``   -- (a) max over grains of |u - u_ref| / A and |v - v_ref| / v0 at T (A the
  overlap scale, v0 the striker velocity);
* ``error_energy``  -- (b) max over the run of |E(t) - E(0)| / E(0) (sampled series and the
  engine's own check, whichever is larger); ``error_energy_long`` the same over the ``long`` run,
  and check (b) takes the larger of the two;
* ``error_c0_1``, ``error_c0_2`` -- (c) |C0' - C0'_ref| / C0'_ref of soliton 1 (the first
  generated, leading) and soliton 2; ``error_c0`` is the larger;
* ``error_arrival`` -- (d) |t - t_ref| / t_ref, arrival of the leading soliton's peak at the last
  observed contact (the far contact).

Soliton speeds: at each observed contact the peaks above ``SOLITON_MIN_FRACTION`` x A are
taken in time order; the first is soliton 1, the second
soliton 2 (the two primary solitons, 0.81 A and 0.48 A, are the only maxima that large at the
observed contacts 30..70; secondary waves stay below 0.02 A).  The speed c (grain diameters per
time unit) is the inverse slope of the least-squares line through (contact, arrival time);
C0' = c / ((P/m)^(2/5) v0^(1/5)) (Eq. 5).  (The soliton tracker of ``pipeline.solitons`` follows
peaks from contact to contact; the study observes every 4th contact only, to keep the dop853
reference's per-contact peak events few, so it keeps this simpler fit.)

Defaults.  A check's tolerance (``TOLERANCES``) is met when the error is at or below it.  Errors
are not monotone in the step (cancellations, and the kink of the force at zero overlap), and
millisecond timings are noisy, so "the cheapest setting that meets a check" is chosen in two
steps: for each integrator, the coarsest setting of its ladder from which every finer setting
meets it too (its cost is then the smallest of the passing ones, deterministically: cost grows
with the number of steps); then, among integrators, the one of least modelled cost
(``cost_model_s``: a robust Theil-Sen line through the (steps, median wall time) points of the
integrator's whole ladder, so a decision does not hang on one noisy millisecond timing).  The
recommended default is that choice for all checks together.  The paper's own setting (gear4,
dt = 1e-4) is located and compared side by side: a speed-up is given both as the ratio of median
wall times measured in the same run and as the ratio of modelled costs.  ``observed_order`` is
the slope of log(error) against log(dt) of each fixed-step integrator, fitted where the error is
above 10x the reference floor.
"""

from __future__ import annotations

import json
import math
import re

import numpy as np
import xarray as xr

from .chain import c0_prime
from .scene import Law, Scene
from .simulate import simulate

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
INTEGRATOR_ORDER = ("gear4", "verlet", "rkn4", "bm4", "dop853")
SOLITON_MIN_FRACTION = 0.1
"""Peaks below this fraction of the overlap scale A are not soliton peaks."""
SOLITONS = 2
REPEATS = 3
"""Timed reruns of each setting (the median is used)."""
PAIR_REPEATS = 5
"""Interleaved timed pairs (paper's setting, recommended default) behind the headline speed-up."""
PAPER_DT = 1e-4
"""The paper's step (time units); the study's paper point may differ from it by < 1e-5 relative."""
END_TIME_RTOL = 1e-9
"""Runs compared at the final time must end within this relative distance of the reference."""

_LABEL = re.compile(r"^(?P<integ>[a-z0-9]+) (?P<what>dt_natural|dt|rtol)=(?P<value>[-+.e0-9]+)")


# -------------------------------------------------------------------------------- soliton speeds


def soliton_arrivals(contact: np.ndarray, time: np.ndarray, value: np.ndarray, contacts: np.ndarray,
                     min_value: float, count: int = SOLITONS) -> np.ndarray:
    """Arrival times (count, len(contacts)) of the first ``count`` peaks above ``min_value`` at
    each contact; NaN where a contact has fewer.  ``contact``/``time``/``value`` are the peak
    arrays of a raw dataset (NaN padding allowed)."""
    ok = np.isfinite(time) & np.isfinite(contact) & (value > min_value)
    c, t = contact[ok].astype(np.int64), time[ok]
    out = np.full((count, contacts.size), np.nan)
    for k, j in enumerate(contacts):
        tj = np.sort(t[c == j])[:count]
        out[: tj.size, k] = tj
    return out


def fit_speed(contacts: np.ndarray, times: np.ndarray) -> float:
    """Speed (grain diameters per time unit) from a least-squares line t = t0 + j / c through the
    arrival times ``times`` at ``contacts``; NaN with fewer than 3 finite points."""
    ok = np.isfinite(times)
    if ok.sum() < 3:
        return math.nan
    slope = np.polyfit(contacts[ok].astype(float), times[ok], 1)[0]
    return 1.0 / slope if slope > 0 else math.nan


# -------------------------------------------------------------------------------- one run


def _peaks(ds: xr.Dataset) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return (np.asarray(ds["peak_contact"].values, float), np.asarray(ds["peak_time"].values, float),
            np.asarray(ds["peak_compression"].values, float))


def run_observables(ds: xr.Dataset, contacts: np.ndarray, law: dict, grain_mass: float, v0: float,
                    overlap: float) -> dict[str, np.ndarray | float]:
    """What the errors are made of, for one run: final state, energy drift, C0' of each soliton,
    arrival time of soliton 1 at the last contact of ``contacts``."""
    arrivals = soliton_arrivals(*_peaks(ds), contacts, SOLITON_MIN_FRACTION * overlap)
    lawm = Law(P=law["P"], n=law["n"])
    c0 = np.array([c0_prime(fit_speed(contacts, arrivals[q]), lawm, grain_mass, v0) for q in range(SOLITONS)])
    e = np.asarray(ds["total_energy"].values, float)
    e = e[np.isfinite(e)]
    drift = float(np.max(np.abs(e - e[0])) / abs(e[0])) if e.size else math.nan
    return {
        "u": np.asarray(ds["final_displacement"].values, float),
        "v": np.asarray(ds["final_velocity"].values, float),
        "energy": drift,
        "c0": c0,
        "arrival": float(arrivals[0, -1]),
    }


def _errors(run: dict, ref: dict, overlap: float, v0: float) -> dict[str, float]:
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


def parse_label(label: str) -> tuple[str, str, float]:
    """(integrator, kind, value) of a setting label: kind is dt_natural, dt or rtol."""
    m = _LABEL.match(label)
    if m is None:
        raise ValueError(f"setting label {label!r} is not '<integrator> dt_natural=<x>', "
                         "'<integrator> dt=<x> ...' or 'dop853 rtol=<r>'")
    return m["integ"], m["what"], float(m["value"])


# -------------------------------------------------------------------------------- the analysis


def time_settings(scenes: list[Scene], repeats: int = REPEATS) -> tuple[np.ndarray, list[xr.Dataset]]:
    """Wall times (repeats, len(scenes)) of fresh runs of ``scenes``: one untimed warm-up run per
    integrator (it loads the compiled kernels), then ``repeats`` interleaved passes over all scenes,
    each time the run's own ``wall_time_s``.  Also returns the datasets of the last pass."""
    for first in {sc.method.integrator: sc for sc in reversed(scenes)}.values():
        simulate(first)
    walls = np.full((repeats, len(scenes)), np.nan)
    last: list[xr.Dataset] = []
    for r in range(repeats):
        last = []
        for i, sc in enumerate(scenes):
            ds = simulate(sc)
            walls[r, i] = float(ds.attrs["wall_time_s"])
            last.append(ds)
    return walls, last


def _member_scenes(ds: xr.Dataset) -> list[Scene]:
    if "run_scene_json" not in ds:
        raise ValueError("the combined study dataset has no run_scene_json: its scenes cannot be rerun "
                         "for timing")
    return [Scene.model_validate(json.loads(str(x))) for x in ds["run_scene_json"].values]


def analyse(raws: dict[str, xr.Dataset], repeats: int = REPEATS,
            pair_repeats: int = PAIR_REPEATS) -> xr.Dataset:
    """Derived dataset of the study (see the module docstring): one entry per setting of ``study``;
    the paper's setting and the recommended default are then timed again in ``pair_repeats``
    interleaved pairs for the headline speed-up."""
    ref_ds = raws["reference"]
    scene = json.loads(ref_ds.attrs["scene_json"])
    law, v0 = scene["law"], float(scene["strikers"]["velocity"])
    grain_mass = float(scene["chain"]["mass"])
    overlap, tscale = float(ref_ds.attrs["overlap_scale"]), float(ref_ds.attrs["time_scale"])
    t_end = float(ref_ds.attrs["end_time"])
    contacts = np.unique(np.asarray(ref_ds["peak_contact"].values, np.int64))
    ref = run_observables(ref_ds, contacts, law, grain_mass, v0, overlap)
    if not np.all(np.isfinite(ref["c0"])) or not math.isfinite(ref["arrival"]):
        raise ValueError("the reference run does not show two solitons at every observed contact")
    ref["energy"] = max(ref["energy"], float(ref_ds.attrs["energy_rel_drift"]))
    check = run_observables(raws["reference_check"], contacts, law, grain_mass, v0, overlap)
    check["energy"] = max(check["energy"], float(raws["reference_check"].attrs["energy_rel_drift"]))
    floor = _errors(check, ref, overlap, v0)

    study = raws["study"]
    labels = [str(x) for x in study["setting"].values]
    errs: dict[str, np.ndarray] = {}
    for i in range(study.sizes["member"]):
        m = study.isel(member=i)
        end = float(m["run_end_time"])
        if abs(end - t_end) > END_TIME_RTOL * t_end:
            raise ValueError(f"study[{labels[i]}] ends at t = {end!r}, not at the reference's {t_end!r}: "
                             "its step does not divide the stop time")
        run = run_observables(m, contacts, law, grain_mass, v0, overlap)
        run["energy"] = max(run["energy"], float(m["run_energy_rel_drift"]))
        for key, val in _errors(run, ref, overlap, v0).items():
            errs.setdefault(key, np.full(len(labels), np.nan))[i] = val
    long_drift = np.full(len(labels), np.nan)
    if "long" in raws:
        lg = raws["long"]
        where = {lab: i for i, lab in enumerate(labels)}
        for j, lab in enumerate(str(x) for x in lg["setting"].values):
            if lab not in where:
                raise ValueError(f"long[{lab}] is not a setting of study")
            e = np.asarray(lg["total_energy"].isel(member=j).values, float)
            e = e[np.isfinite(e)]
            long_drift[where[lab]] = max(float(np.max(np.abs(e - e[0])) / abs(e[0])),
                                         float(lg["run_energy_rel_drift"].values[j]))

    scenes = _member_scenes(study)
    walls, reruns = time_settings(scenes, repeats)
    same = all(np.array_equal(r["final_velocity"].values, study["final_velocity"].isel(member=i).values
                              [: r.sizes["grain_all"]]) for i, r in enumerate(reruns))

    parsed = [parse_label(x) for x in labels]
    dt = np.asarray(study["run_dt"].values, float)
    rtol = np.array([p[2] if p[1] == "rtol" else np.nan for p in parsed])
    out = xr.Dataset(coords={"setting": ("setting", labels, {"long_name": "integrator and step (or rtol)"})})
    out["integrator"] = ("setting", np.array([p[0] for p in parsed]), {"long_name": "integrator"})
    out["dt"] = ("setting", dt, {"units": "time units", "long_name": "step (dop853: sampling grid)"})
    out["dt_natural"] = ("setting", dt / tscale, {"units": "A/v0", "long_name": "step in natural time units"})
    out["rtol"] = ("setting", rtol, {"units": "1", "long_name": "dop853 relative tolerance"})
    out["steps"] = ("setting", np.asarray(study["run_steps"].values, float),
                    {"units": "1", "long_name": "steps (dop853: sampling-grid points)"})
    out["wall_time_s"] = ("setting", np.median(walls, axis=0),
                          {"units": "s", "long_name": f"median wall time of {repeats} timed reruns"})
    out["wall_time_min_s"] = ("setting", walls.min(axis=0), {"units": "s", "long_name": "fastest rerun"})
    out["wall_time_max_s"] = ("setting", walls.max(axis=0), {"units": "s", "long_name": "slowest rerun"})
    out["cost_model_s"] = ("setting", cost_model(out), {"units": "s", "long_name":
                           "modelled wall time: robust line through the integrator's ladder"})
    long_names = {
        "state": "max |u-u_ref|/A, |v-v_ref|/v0 at the final time",
        "energy": "max |E(t)-E(0)|/E(0) in the study run",
        "c0_1": "relative error of C0' of soliton 1", "c0_2": "relative error of C0' of soliton 2",
        "c0": "relative error of C0', worse soliton",
        "arrival": "relative error of soliton 1's arrival time at the far contact"}
    for key, arr in errs.items():
        out[f"error_{key}"] = ("setting", arr, {"units": "1", "long_name": long_names[key]})
        out[f"floor_{key}"] = ((), floor[key], {"units": "1", "long_name": "reference_check against the "
                                                 "reference: " + long_names[key]})
    out["error_energy_long"] = ("setting", long_drift, {"units": "1", "long_name":
                                "max |E(t)-E(0)|/E(0) over the run of Fig. 7(a) (NaN: not run)"})
    decisive = {**{k: errs[k] for k in CHECKS}, "energy": np.fmax(errs["energy"], long_drift)}
    meets_all = np.ones(len(labels), bool)
    for chk in CHECKS:
        ok = np.nan_to_num(decisive[chk], nan=np.inf) <= TOLERANCES[chk]
        out[f"meets_{chk}"] = ("setting", ok.astype(np.int8),
                               {"units": "1", "long_name": f"error <= {TOLERANCES[chk]:g}"
                                + (" (energy: in both runs)" if chk == "energy" else "")})
        meets_all &= ok
    out["meets_all"] = ("setting", meets_all.astype(np.int8),
                        {"units": "1", "long_name": "meets every tolerance"})
    out = out.assign_coords(soliton=("soliton", np.arange(1, SOLITONS + 1, dtype=np.int32),
                                     {"long_name": "soliton (1: generated first)"}))
    out["reference_c0_prime"] = (("soliton",), ref["c0"], {"units": "1", "long_name": "C0' of the reference"})
    out["reference_arrival_time"] = ((), ref["arrival"], {"units": "time units", "long_name":
                                                         f"arrival of soliton 1 at contact {contacts[-1]}"})
    out.attrs.update(_summary(out, contacts, overlap, tscale, t_end, repeats))
    out.attrs.update({"grains": int(scene["chain"]["grains"]), "strikers": int(scene["strikers"]["count"]),
                      "reruns_reproduce_raw": int(same)})
    if out.attrs["recommended"] in labels and pair_repeats > 0:
        ip, ir = paper_index(out), labels.index(out.attrs["recommended"])
        pair, _ = time_settings([scenes[ip], scenes[ir]], pair_repeats)
        med = np.median(pair, axis=0)
        out.attrs.update({"pair_repeats": pair_repeats, "paired_paper_wall_time_s": float(med[0]),
                          "paired_recommended_wall_time_s": float(med[1]),
                          "speedup_recommended_vs_paper_paired": float(med[0] / med[1])})
    return out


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
            out[name] = float(np.polyfit(np.log(dt[ok]), np.log(err[ok]), 1)[0])
    return out


def paper_index(ds: xr.Dataset) -> int:
    """The setting closest to the paper's (gear4, dt = 1e-4)."""
    gear = ds["integrator"].values == "gear4"
    rel = np.where(gear, np.abs(ds["dt"].values / PAPER_DT - 1.0), np.inf)
    i = int(np.argmin(rel))
    if rel[i] > 1e-5:
        raise ValueError("the study has no gear4 setting at the paper's dt = 1e-4")
    return i


def _summary(ds: xr.Dataset, contacts: np.ndarray, overlap: float, tscale: float, t_end: float,
             repeats: int) -> dict:
    """Attributes: what the study recommends and how it compares with the paper's setting."""
    labels = ds["setting"].values
    wall = ds["wall_time_s"].values
    ip = paper_index(ds)
    attrs: dict = {
        "overlap_scale": overlap, "time_scale": tscale, "end_time": t_end,
        "fit_contacts": contacts.astype(np.int64), "far_contact": int(contacts[-1]),
        "repeats": repeats,
        "paper_setting": str(labels[ip]), "paper_wall_time_s": float(wall[ip]),
        **{f"tolerance_{c}": TOLERANCES[c] for c in CHECKS},
        "timing_note": (f"median of {repeats} fresh runs per setting, timed by the analysis in interleaved "
                        "passes after a warm-up run: every timing comes from one process and one moment"),
    }
    for chk in CHECKS:
        i = cheapest(ds, ds[f"meets_{chk}"].values.astype(bool))
        attrs[f"cheapest_{chk}"] = str(labels[i]) if i is not None else "none"
        order = observed_order(ds, chk, float(ds[f"floor_{chk}"]))
        attrs[f"observed_order_{chk}"] = json.dumps({k: round(v, 2) for k, v in order.items()})
    i = cheapest(ds, ds["meets_all"].values.astype(bool))
    attrs["recommended"] = str(labels[i]) if i is not None else "none"
    if i is None:
        return attrs
    cost = ds["cost_model_s"].values

    def speedup(key: str, j: int) -> None:
        attrs[f"speedup_{key}_vs_paper"] = float(wall[ip] / wall[j])
        attrs[f"speedup_{key}_vs_paper_model"] = float(cost[ip] / cost[j])

    attrs.update({
        "recommended_integrator": str(ds["integrator"].values[i]),
        "recommended_dt_natural": float(ds["dt_natural"].values[i]),
        "recommended_wall_time_s": float(wall[i]),
    })
    speedup("recommended", i)
    ic = cheapest(ds, ds["meets_c0"].values.astype(bool))
    speedup("c0_tolerance", ic)
    # equal accuracy: the paper's C0' error, or the reference floor where that is below it
    target = max(float(ds["error_c0"].values[ip]), float(ds["floor_c0"]))
    eq = cheapest(ds, np.nan_to_num(ds["error_c0"].values, nan=np.inf) <= target)
    attrs["equal_c0_accuracy_target"] = target
    attrs["equal_c0_accuracy_setting"] = str(labels[eq])
    speedup("equal_c0_accuracy", eq)
    ic5 = cheapest(ds, np.nan_to_num(ds["error_c0"].values, nan=np.inf) <= 1e-5)
    if ic5 is not None:
        attrs["c0_1e-5_setting"] = str(labels[ic5])
    return attrs


# -------------------------------------------------------------------------------- the table


def _e(x: float) -> str:
    return "-" if not np.isfinite(x) else f"{x:.1e}"


def markdown_table(ds: xr.Dataset) -> str:
    """The study as a markdown table (one row per setting) with the recommendation below it."""
    ip = paper_index(ds)
    at = ds.attrs
    rec = at.get("recommended", "none")
    lines = [
        "# Work-precision study",
        "",
        (f"Case (figures/work_precision.yaml): {at['strikers']} touching strikers on {at['grains']} grains, "
        f"paper units (m = 1, P = 10, 2R = 1, n = 3/2, v0 = 1), every run to T = {at['end_time']:.6g} "
        "(100 A/v0), the free-end ejection included. Errors are relative, against DOP853 at rtol 1e-13: "
        "(a) final state, max |u-u_ref|/A and |v-v_ref|/v0; (b) max |E(t)-E(0)|/E(0); (c) C0' of each "
        f"soliton (fit over contacts {at['fit_contacts'][0]}..{at['fit_contacts'][-1]}); (d) arrival time "
        f"of soliton 1 at contact {at['far_contact']}; (b, long) the energy drift over the run of Fig. 7(a) "
        "(200 grains, T = 95; coarser settings only), check (b) taking the larger. Wall time: median "
        f"(min-max) of {at['repeats']} fresh runs timed side by side by the analysis."),
        "",
        "Tolerances: " + ", ".join(f"({k}) {at[f'tolerance_{c}']:g}" for k, c in zip("abcd", CHECKS)) + ".",
        "",
        ("| setting | dt_natural | steps | wall time ms | model ms | (a) state | (b) energy "
         "| (b) energy, long "
        "| (c) C0' sol. 1 | (c) C0' sol. 2 | (d) arrival | all met |"),
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|:---:|",
    ]
    for i, label in enumerate(ds["setting"].values):
        mark = " **(default)**" if str(label) == rec else ""
        w, lo, hi = (1e3 * ds[v].values[i] for v in ("wall_time_s", "wall_time_min_s", "wall_time_max_s"))
        dtn = "-" if ds["integrator"].values[i] == "dop853" else f"{ds['dt_natural'].values[i]:.4g}"
        lines.append(
            f"| {label}{mark} | {dtn} | {int(ds['steps'].values[i])} | {w:.3g} ({lo:.3g}-{hi:.3g}) | "
            f"{1e3 * ds['cost_model_s'].values[i]:.3g} | "
            f"{_e(ds['error_state'].values[i])} | {_e(ds['error_energy'].values[i])} | "
            f"{_e(ds['error_energy_long'].values[i])} | {_e(ds['error_c0_1'].values[i])} | "
            f"{_e(ds['error_c0_2'].values[i])} | "
            f"{_e(ds['error_arrival'].values[i])} | {'yes' if ds['meets_all'].values[i] else 'no'} |")
    c0 = ds["reference_c0_prime"].values
    lines += [
        "",
        (f"Reference: C0' = {c0[0]:.7f} (soliton 1), {c0[1]:.7f} (soliton 2); soliton 1 reaches contact "
        f"{at['far_contact']} at t = {float(ds['reference_arrival_time']):.8f}."),
        "Reference floor (reference_check, bm4 at dt_natural 0.002, against the reference): "
        + ", ".join(f"({k}) {_e(float(ds[f'floor_{c}']))}" for k, c in zip("abcd", CHECKS))
        + "; errors near it are not resolved.",
        "Observed order (slope of log error against log dt, above 10x the floor): "
        + "; ".join(f"({k}) {at[f'observed_order_{c}']}" for k, c in zip("abcd", CHECKS)) + ".",
        "",
        "Cheapest setting meeting each check (per integrator the coarsest step from which every finer "
        "one meets it, then the least modelled cost): "
        + "; ".join(f"({k}) {at[f'cheapest_{c}']}" for k, c in zip("abcd", CHECKS)) + ".",
    ]
    if rec != "none":
        wp = at["paper_wall_time_s"]
        paired = []
        if "speedup_recommended_vs_paper_paired" in at:
            paired = [(f"- the recommended default, timed in {at['pair_repeats']} interleaved pairs with it: "
                      f"**{at['speedup_recommended_vs_paper_paired']:.0f}x** "
                      f"({1e3 * at['paired_paper_wall_time_s']:.3g} ms against "
                      f"{1e3 * at['paired_recommended_wall_time_s']:.3g} ms, medians);")]
        lines += [
            "",
            (f"**Recommended default: {at['recommended_integrator']} at dt_natural = "
            f"{at['recommended_dt_natural']:.4g}**, the cheapest setting meeting every tolerance "
            f"({1e3 * at['recommended_wall_time_s']:.3g} ms)."),
            "",
            (f"The paper's setting (gear4, dt = 1e-4): {1e3 * wp:.3g} ms, C0' error "
            f"{_e(float(ds['error_c0'].values[ip]))}, energy drift "
            f"{_e(float(ds['error_energy'].values[ip]))}. "
            "Speed-up over it, as the ratio of median wall times measured side by side in this run "
            "(in brackets: of modelled costs), of"),
            *paired,
            (f"- the recommended default, from the ladder's timings: "
             f"{at['speedup_recommended_vs_paper']:.0f}x ({at['speedup_recommended_vs_paper_model']:.0f}x);"),
            (f"- the cheapest setting meeting the C0' tolerance ({at['cheapest_c0']}): "
             f"{at['speedup_c0_tolerance_vs_paper']:.0f}x "
             f"({at['speedup_c0_tolerance_vs_paper_model']:.0f}x);"),
            (f"- the cheapest setting with a C0' error at or below the paper's "
             f"(max of its error and the reference floor, {at['equal_c0_accuracy_target']:.1e}; "
             f"{at['equal_c0_accuracy_setting']}): {at['speedup_equal_c0_accuracy_vs_paper']:.1f}x "
             f"({at['speedup_equal_c0_accuracy_vs_paper_model']:.1f}x)."),
        ]
    if not at.get("reruns_reproduce_raw", 1):
        lines += ["", "Warning: the timed reruns did not reproduce the raw datasets bit for bit."]
    return "\n".join(lines) + "\n"


ANALYSES = {"work_precision": analyse}
