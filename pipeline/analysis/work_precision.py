"""Work-precision study: the error of every integrator against its run time.

Scenario ``figures/work_precision.yaml``: two touching strikers hit a chain of 80 grains (paper
units: m = 1, P = 10, 2R = 1, n = 3/2, v0 = 1); both solitons reach the free end and eject the
last grains before every run stops at the same time T.  Groups:

* ``reference``       -- adaptive DOP853 at rtol 1e-13: the converged reference;
* ``reference_check`` -- bm4 at a small step: an independent check of the reference (its
  disagreement with the reference is the floor below which errors are not resolved);
* ``study`` -- the ladders of settings (dim ``setting``, labels ``"<integrator> dt_natural=<x>"``,
  ``"gear4 dt=1e-4 (paper)"`` or ``"dop853 rtol=<r>"``);
* ``long_<case>`` -- the energy drift of the coarser fixed-step settings over the paper
  figures' hardest energy cases (``LONG_PREFIX`` groups; in the study file Fig. 7(a), 200 grains to
  T = 95, where the secular drift of non-symplectic methods shows, and Fig. 5 at gaps 1.4 and 1.3,
  300 grains to T = 130, the worst members at dt_natural 0.032 and 0.025);
* ``figures_default`` -- the Fig. 5 gap-1.4 run (its own recording) with the method the figures
  use (paper.yaml's defaults): the analysis reads that setting from it and marks it beside its
  recommendation, and times the candidates for the recommendation on this run.

Timings are not read from the cached raw datasets (their wall_time_s is from whichever session made
them): the analysis reruns every scene of ``study`` ``REPEATS`` times, in interleaved passes after
a warm-up run per integrator, and takes the median of the runs' own wall_time_s, so that all
timings of the figure come from one process and one moment; the reruns are checked to reproduce
the raw data bit for bit.  The reruns do not record the energy series (``_timed_scene``): they time
the integration the figures pay for, not the study's diagnostics.  The paper's setting and the recommended default are then timed again in
``PAIR_REPEATS`` interleaved pairs: their ratio of medians is the headline speed-up.

Errors, all dimensionless (against the reference):

* ``error_state``   -- (a) max over grains of |u - u_ref| / A and |v - v_ref| / v0 at T (A the
  overlap scale, v0 the striker velocity);
* ``error_energy``  -- (b) max over the run of |E(t) - E(0)| / E(0), as the engine measures it
  (``pipeline.engine.simulate._energy_drift``: chunk ends and the recorded series, here sampled every 0.01
  time units); ``error_energy_case`` the same over each ``long_*`` run, ``error_energy_long`` the
  worst of them, and check (b) takes the worst of the study run and those;
* ``error_c0_1``, ``error_c0_2`` -- (c) |C0' - C0'_ref| / C0'_ref of soliton 1 (the first
  generated, leading) and soliton 2; ``error_c0`` is the larger;
* ``error_arrival`` -- (d) |t - t_ref| / t_ref, arrival of the leading soliton's peak at the last
  observed contact (the far contact).

Soliton speeds: at each observed contact the peaks above ``SOLITON_MIN_FRACTION`` x A are
taken in time order; the first is soliton 1, the second
soliton 2 (the two primary solitons, 0.81 A and 0.48 A, are the only maxima that large at the
observed contacts 30..70; secondary waves stay below 0.02 A).  The speed c (grain diameters per
time unit) is the inverse slope of the least-squares line through (contact, arrival time);
C0' = c / ((P/m)^(2/5) v0^(1/5)) (Eq. 5).  (The soliton tracker of ``pipeline.analysis.solitons`` follows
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
recommended default is that choice for all checks together, with two refinements (``recommend``):
it must meet every tolerance by the factor ``RECOMMEND_MARGIN`` (``margin``, the least over the
checks of tolerance / error, at least 1.5: the long cases only sample the figures' members); and
the candidates (``candidates``: per integrator the coarsest setting that meets it from there on,
within ``CANDIDATE_COST_FACTOR`` of the least modelled cost) are timed again on the figures' own run
(``time_on_figure_run``), whose costs rank them differently from the 80-grain study, and the least
median wins, costs within ``COST_TIE`` of the least counting as equal (the largest margin then
winning).  The figures' own setting (``figures_default``) is located on the ladders and reported
beside the recommendation.  The paper's own setting (gear4, dt = 1e-4) is located and compared
side by side: a speed-up is given both as the ratio of median wall times measured in the same run
and as the ratio of modelled costs.  ``observed_order`` is
the slope of log(error) against log(dt) of each fixed-step integrator, fitted where the error is
above 10x the reference floor.
"""

from __future__ import annotations

import json
import math
import re

import numpy as np
import xarray as xr

from pipeline.analysis.solitons import fit_speed
from pipeline.engine.chain import c0_prime, relative_drift
from pipeline.engine.simulate import simulate
from pipeline.scenes.model import Law, Scene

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
They are then timed on the figures' own run (``FIGURE_REPEATS``), since the 80-grain costs rank
settings differently from the figures' 300-grain runs by up to 1.3x (measured: gear4 at dt_natural
0.00625 against bm4 at 0.025 costs 1.24x on 80 grains, 1.59x on the Fig. 5 run)."""
FIGURE_REPEATS = 5
"""Interleaved timed passes of the candidates over the figures' own run (the median is used)."""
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
    c0 = np.array([c0_prime(fit_speed(contacts, arrivals[q])[0], lawm, grain_mass, v0) for q in range(SOLITONS)])
    drift = relative_drift(ds["total_energy"].values)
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
        scene0 = json.loads(str(lg["run_scene_json"].values[0]))
        cases.append(case_label(name, scene0, float(lg["run_end_time"].values[0])))
        for j, lab in enumerate(str(x) for x in lg["setting"].values):
            if lab not in where:
                raise ValueError(f"{name}[{lab}] is not a setting of study")
            drift[k, where[lab]] = max(relative_drift(lg["total_energy"].isel(member=j).values),
                                       float(lg["run_energy_rel_drift"].values[j]))
    return cases, drift


def figures_setting(raws: dict[str, xr.Dataset], labels: list[str], integ: np.ndarray,
                    dt: np.ndarray, cases: list[str]) -> dict:
    """Attributes of the figures' own setting (group ``figures_default``, run with paper.yaml's
    method): ``figures_method`` in words, ``figures_integrator``, ``figures_dt_natural``, the study
    setting of the same integrator and step (``figures_setting``, "none" if not on the ladders), and
    the drift of that run (``figures_case``, ``figures_case_drift``).  Empty without the group."""
    ds = raws.get(FIGURES_GROUP)
    if ds is None:
        return {}
    scene = json.loads(ds.attrs["scene_json"])
    name, step = scene["method"]["integrator"], float(ds.attrs["dt"])
    hit = [i for i in range(len(labels)) if integ[i] == name and name != "dop853"
           and abs(dt[i] / step - 1.0) <= DT_MATCH_RTOL]
    method = (f"{name} rtol={scene['method']['rtol']:g}" if name == "dop853" else
              f"{name} dt_natural={float(ds.attrs['dt_natural']):.6g}" if scene["method"].get("dt_natural")
              else f"{name} dt={step:g}")
    drift = max(relative_drift(ds["total_energy"].values), float(ds.attrs["energy_rel_drift"]))
    what = case_label(FIGURES_GROUP, scene, float(ds.attrs["end_time"]))
    named = [c for c in cases if c.endswith(": " + what)]
    return {"figures_method": method, "figures_integrator": name,
            "figures_dt_natural": float(ds.attrs["dt_natural"]),
            "figures_setting": labels[hit[0]] if hit else "none",
            "figures_case": named[0] if named else what, "figures_case_drift": drift}


def parse_label(label: str) -> tuple[str, str, float]:
    """(integrator, kind, value) of a setting label: kind is dt_natural, dt or rtol."""
    m = _LABEL.match(label)
    if m is None:
        raise ValueError(f"setting label {label!r} is not '<integrator> dt_natural=<x>', "
                         "'<integrator> dt=<x> ...' or 'dop853 rtol=<r>'")
    return m["integ"], m["what"], float(m["value"])


# -------------------------------------------------------------------------------- the analysis


def _timed_scene(scene: Scene) -> Scene:
    """``scene`` without its energy series: what a figure's run pays for (the diagnostics of the
    study do not change the trajectory, so the final state still compares bit for bit)."""
    return scene.model_copy(update={"record": scene.record.model_copy(update={"energy": None})})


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


def analyse(raws: dict[str, xr.Dataset], repeats: int = REPEATS, pair_repeats: int = PAIR_REPEATS,
            figure_repeats: int = FIGURE_REPEATS) -> xr.Dataset:
    """Derived dataset of the study (see the module docstring): one entry per setting of ``study``;
    the candidates for the recommendation (and the figures' own setting) are timed on the figures'
    run in ``figure_repeats`` interleaved passes; the paper's setting and the recommended default
    are then timed again in ``pair_repeats`` interleaved pairs for the headline speed-up."""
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
    cases, case_drift = long_drifts(raws, labels)
    long_drift = np.fmax.reduce(case_drift, axis=0) if cases else np.full(len(labels), np.nan)

    scenes = [_timed_scene(sc) for sc in _member_scenes(study)]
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
    if cases:
        out = out.assign_coords(long_case=("long_case", cases, {"long_name": "long energy case"}))
        out["error_energy_case"] = (("long_case", "setting"), case_drift, {"units": "1", "long_name":
                                    "max |E(t)-E(0)|/E(0) over the long case (NaN: not run)"})
    out["error_energy_long"] = ("setting", long_drift, {"units": "1", "long_name":
                                "max |E(t)-E(0)|/E(0), worst of the long cases (NaN: not run)"})
    decisive = {**{k: errs[k] for k in CHECKS}, "energy": np.fmax(errs["energy"], long_drift)}
    meets_all = np.ones(len(labels), bool)
    margin = np.full(len(labels), np.inf)
    for chk in CHECKS:
        err = np.nan_to_num(decisive[chk], nan=np.inf)
        ok = err <= TOLERANCES[chk]
        out[f"meets_{chk}"] = ("setting", ok.astype(np.int8),
                               {"units": "1", "long_name": f"error <= {TOLERANCES[chk]:g}"
                                + (" (energy: in the study run and every long case)" if chk == "energy" else "")})
        meets_all &= ok
        margin = np.minimum(margin, TOLERANCES[chk] / np.maximum(err, 1e-300))
    out["meets_all"] = ("setting", meets_all.astype(np.int8),
                        {"units": "1", "long_name": "meets every tolerance"})
    out["margin"] = ("setting", margin, {"units": "1", "long_name":
                     "least over the checks of tolerance / error (energy: the worst run)"})
    out = out.assign_coords(soliton=("soliton", np.arange(1, SOLITONS + 1, dtype=np.int32),
                                     {"long_name": "soliton (1: generated first)"}))
    out["reference_c0_prime"] = (("soliton",), ref["c0"], {"units": "1", "long_name": "C0' of the reference"})
    out["reference_arrival_time"] = ((), ref["arrival"], {"units": "time units", "long_name":
                                                         f"arrival of soliton 1 at contact {contacts[-1]}"})
    out.attrs.update(figures_setting(raws, labels, out["integrator"].values, dt, cases))
    if FIGURES_GROUP in raws and figure_repeats > 0:
        out = time_on_figure_run(out, raws[FIGURES_GROUP], scenes, figure_repeats)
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


def time_on_figure_run(out: xr.Dataset, fig_ds: xr.Dataset, scenes: list[Scene], repeats: int) -> xr.Dataset:
    """``out`` with ``figure_wall_time_s``: the median wall time of the ``candidates`` (and of the
    figures' own setting, unless its modelled cost is beyond ``CANDIDATE_COST_FACTOR`` of theirs)
    on the run of group ``figures_default`` (a figure's member with its own
    recording, the energy series left out), each with its study setting's method, in ``repeats``
    interleaved passes; NaN for the settings not timed there."""
    timed = candidates(out, out["meets_all"].values.astype(bool))
    labels = [str(x) for x in out["setting"].values]
    fig = out.attrs.get("figures_setting", "none")
    cost = out["cost_model_s"].values
    if (fig in labels and labels.index(fig) not in timed and timed
            and cost[labels.index(fig)] <= CANDIDATE_COST_FACTOR * cost[timed[0]]):  # not a slow one
        timed.append(labels.index(fig))
    wall = np.full(len(labels), np.nan)
    if timed:
        base = _timed_scene(Scene.model_validate(json.loads(fig_ds.attrs["scene_json"])))
        walls, _ = time_settings([base.model_copy(update={"method": scenes[i].method}) for i in timed], repeats)
        wall[timed] = np.median(walls, axis=0)
    out["figure_wall_time_s"] = ("setting", wall, {"units": "s", "long_name":
                                 f"median wall time of {repeats} timed runs of the figures' run "
                                 "(candidates for the recommendation only)"})
    out.attrs["figure_repeats"] = repeats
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


def candidates(ds: xr.Dataset, mask: np.ndarray, min_margin: float = RECOMMEND_MARGIN,
               factor: float = CANDIDATE_COST_FACTOR) -> list[int]:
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


def recommend(ds: xr.Dataset, mask: np.ndarray, tie: float = COST_TIE, min_margin: float = RECOMMEND_MARGIN,
              cost: np.ndarray | None = None) -> tuple[int | None, list[int]]:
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
    on_figure = "figure_wall_time_s" in ds and np.isfinite(ds["figure_wall_time_s"].values).any()
    cost_for_choice = ds["figure_wall_time_s"].values if on_figure else None
    i, near = recommend(ds, ds["meets_all"].values.astype(bool), cost=cost_for_choice)
    attrs["recommendation_cost"] = "figure run" if on_figure else "model"
    attrs["recommended"] = str(labels[i]) if i is not None else "none"
    attrs["cost_tie"] = COST_TIE
    attrs["recommend_margin"] = RECOMMEND_MARGIN
    j = cheapest(ds, ds["meets_all"].values.astype(bool))
    attrs["cheapest_all"] = str(labels[j]) if j is not None else "none"
    if i is None:
        return attrs
    attrs["recommendation_ties"] = json.dumps([str(labels[j]) for j in near])
    attrs["recommended_margin"] = float(ds["margin"].values[i])
    if "error_energy_case" in ds:
        k = int(np.nanargmax(ds["error_energy_case"].values[:, i])) if np.isfinite(
            ds["error_energy_case"].values[:, i]).any() else -1
        if k >= 0:
            attrs["recommended_hardest_case"] = str(ds["long_case"].values[k])
            attrs["recommended_hardest_drift"] = float(ds["error_energy_case"].values[k, i])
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


def setting_marks(ds: xr.Dataset) -> dict[str, str]:
    """What marks a setting in the figure and table: ``"recommended"`` (the study's choice),
    ``"paper.yaml"`` (the setting the figures use), or both joined by ``"; "``."""
    marks: dict[str, list[str]] = {}
    rec, fig = ds.attrs.get("recommended", "none"), ds.attrs.get("figures_setting", "none")
    if rec != "none":
        marks.setdefault(rec, []).append("recommended")
    if fig != "none":
        marks.setdefault(fig, []).append("used by the figures, paper.yaml" if fig != rec else "paper.yaml default")
    return {k: "; ".join(v) for k, v in marks.items()}


def _case_columns(ds: xr.Dataset) -> list[tuple[str, np.ndarray]]:
    if "error_energy_case" not in ds:
        return []
    return [(case_short(str(c)), ds["error_energy_case"].values[k]) for k, c in enumerate(ds["long_case"].values)]


def _figures_lines(ds: xr.Dataset) -> list[str]:
    """What the table says about the setting the figures use (paper.yaml's method)."""
    at = ds.attrs
    if "figures_method" not in at:
        return []
    labels = [str(x) for x in ds["setting"].values]
    fig, rec = at["figures_setting"], at.get("recommended", "none")
    run = (f"on {at['figures_case']} its energy drift is {_e(at['figures_case_drift'])} "
           f"(tolerance {at['tolerance_energy']:g})")
    if fig == rec:
        return ["", f"The figures use (figures/paper.yaml) {at['figures_method']}, the recommended default; {run}."]
    if fig == "none":
        return ["", f"**The figures use (figures/paper.yaml) {at['figures_method']}, which is not on the "
                f"ladders**; {run}."]
    i = labels.index(fig)
    failed = [f"({k})" for k, c in zip("abcd", CHECKS) if not ds[f"meets_{c}"].values[i]]
    verdict = ("meets every tolerance" if not failed else "**fails check " + ", ".join(failed) + "**")
    cost = f"modelled cost {1e3 * ds['cost_model_s'].values[i]:.3g} ms"
    if "figure_wall_time_s" in ds and rec in labels:
        fw = ds["figure_wall_time_s"].values
        ir = labels.index(rec)
        if np.isfinite(fw[i]) and np.isfinite(fw[ir]):
            cost += f", {1e3 * fw[i]:.3g} ms on the figures' run against {1e3 * fw[ir]:.3g} ms for {rec}"
    return ["", (f"**The figures use (figures/paper.yaml) {fig}, not the recommended default**: it "
                 f"{verdict}, margin {ds['margin'].values[i]:.2g}, {cost}; {run}.")]


def _without_margin(ds: xr.Dataset) -> str:
    """A sentence on the cheapest setting that meets every tolerance only without the margin."""
    at = ds.attrs
    cheap = at.get("cheapest_all", "none")
    if cheap in ("none", at.get("recommended")):
        return ""
    i = [str(x) for x in ds["setting"].values].index(cheap)
    return (f" Without the margin the cheapest setting meeting every tolerance would be {cheap} "
            f"(modelled {1e3 * ds['cost_model_s'].values[i]:.3g} ms, margin {ds['margin'].values[i]:.2g}).")


def markdown_table(ds: xr.Dataset) -> str:
    """The study as a markdown table (one row per setting) with the recommendation below it."""
    ip = paper_index(ds)
    at = ds.attrs
    rec = at.get("recommended", "none")
    marks = setting_marks(ds)
    cols = _case_columns(ds)
    cases = [str(c) for c in ds["long_case"].values] if "long_case" in ds.coords else []
    lines = [
        "# Work-precision study",
        "",
        (f"Case (figures/work_precision.yaml): {at['strikers']} touching strikers on {at['grains']} grains, "
        f"paper units (m = 1, P = 10, 2R = 1, n = 3/2, v0 = 1), every run to T = {at['end_time']:.6g} "
        "(100 A/v0), the free-end ejection included. Errors are relative, against DOP853 at rtol 1e-13: "
        "(a) final state, max |u-u_ref|/A and |v-v_ref|/v0; (b) max |E(t)-E(0)|/E(0), measured as the "
        "engine does (chunk ends and the energy series, sampled every 0.01); (c) C0' of each "
        f"soliton (fit over contacts {at['fit_contacts'][0]}..{at['fit_contacts'][-1]}); (d) arrival time "
        f"of soliton 1 at contact {at['far_contact']}; (b, long) the same energy drift over the paper "
        "figures' hardest energy runs (coarser settings only; the Fig. 5 cases from near the "
        "tolerance down): "
        + "; ".join(cases) + ". Check (b) takes the worst of the study run and those. Wall time: median "
        f"(min-max) of {at['repeats']} fresh runs timed side by side by the analysis."),
        "",
        "Tolerances: " + ", ".join(f"({k}) {at[f'tolerance_{c}']:g}" for k, c in zip("abcd", CHECKS)) + ".",
        "",
        ("| setting | dt_natural | steps | wall time ms | model ms | figure run ms | (a) state | (b) energy "
         + "".join(f"| (b) {name} " for name, _ in cols)
         + "| (c) C0' sol. 1 | (c) C0' sol. 2 | (d) arrival | all met | margin |"),
        "|---|---:|---:|---:|---:|---:|---:|---:|" + "---:|" * len(cols) + "---:|---:|---:|:---:|---:|",
    ]
    fig_wall = ds["figure_wall_time_s"].values if "figure_wall_time_s" in ds else np.full(ds.sizes["setting"], np.nan)
    for i, label in enumerate(ds["setting"].values):
        mark = f" **({marks[str(label)]})**" if str(label) in marks else ""
        w, lo, hi = (1e3 * ds[v].values[i] for v in ("wall_time_s", "wall_time_min_s", "wall_time_max_s"))
        dtn = "-" if ds["integrator"].values[i] == "dop853" else f"{ds['dt_natural'].values[i]:.4g}"
        lines.append(
            f"| {label}{mark} | {dtn} | {int(ds['steps'].values[i])} | {w:.3g} ({lo:.3g}-{hi:.3g}) | "
            f"{1e3 * ds['cost_model_s'].values[i]:.3g} | "
            + (f"{1e3 * fig_wall[i]:.3g} | " if np.isfinite(fig_wall[i]) else "- | ")
            + f"{_e(ds['error_state'].values[i])} | {_e(ds['error_energy'].values[i])} | "
            + "".join(f"{_e(col[i])} | " for _, col in cols)
            + f"{_e(ds['error_c0_1'].values[i])} | {_e(ds['error_c0_2'].values[i])} | "
            f"{_e(ds['error_arrival'].values[i])} | {'yes' if ds['meets_all'].values[i] else 'no'} | "
            f"{ds['margin'].values[i]:.2g} |")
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
        "Margin: the least, over the four checks, of tolerance / error (energy: the worst run).",
    ]
    if rec != "none":
        wp = at["paper_wall_time_s"]
        ties = json.loads(at["recommendation_ties"])
        irec = [str(x) for x in ds["setting"].values].index(rec)
        on_figure = at.get("recommendation_cost") == "figure run"
        used = fig_wall if on_figure else ds["cost_model_s"].values
        cost = {str(lab): 1e3 * c for lab, c in zip(ds["setting"].values, used)}
        marg = {str(lab): m for lab, m in zip(ds["setting"].values, ds["margin"].values)}
        cands = [str(lab) for lab, c in zip(ds["setting"].values, used) if np.isfinite(c)] if on_figure else ties
        where = (f"on the figures' run ({at.get('figures_case', '?')}, its own recording, the energy series "
                 f"left out; median of {at.get('figure_repeats')} interleaved passes)" if on_figure
                 else "by modelled cost")
        why = (f" Candidates (per integrator the coarsest setting meeting every check with the margin from "
               f"there on, within {CANDIDATE_COST_FACTOR:g}x of the least modelled cost), timed {where}: "
               + ", ".join(f"{t} ({cost[t]:.3g} ms, margin {marg[t]:.2g})"
                           for t in sorted(cands, key=lambda t: cost[t])) + ".")
        if len(ties) > 1:
            why += (f" Within {100 * at['cost_tie']:.0f} % of the least, i.e. equal within the timing noise: "
                    + ", ".join(ties) + "; the one of largest margin is recommended.")
        hard = ""
        if "recommended_hardest_case" in at:
            hard = (f" Its worst energy drift over the long cases: {_e(at['recommended_hardest_drift'])} "
                    f"({at['recommended_hardest_case']}).")
        paired = []
        if "speedup_recommended_vs_paper_paired" in at:
            paired = [(f"- the recommended default, timed in {at['pair_repeats']} interleaved pairs with it: "
                      f"**{at['speedup_recommended_vs_paper_paired']:.0f}x** "
                      f"({1e3 * at['paired_paper_wall_time_s']:.3g} ms against "
                      f"{1e3 * at['paired_recommended_wall_time_s']:.3g} ms, medians);")]
        lines += [
            "",
            (f"**Recommended default: {at['recommended_integrator']} at dt_natural = "
            f"{at['recommended_dt_natural']:.4g}**, the cheapest setting meeting every tolerance with a "
            f"margin of at least {at['recommend_margin']:g} ({1e3 * at['recommended_wall_time_s']:.3g} ms, "
            f"modelled {1e3 * ds['cost_model_s'].values[irec]:.3g} ms, margin "
            f"{at['recommended_margin']:.2g}).{why}{hard}{_without_margin(ds)}"),
            *_figures_lines(ds),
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
    else:
        lines += [*_figures_lines(ds)]
    if not at.get("reruns_reproduce_raw", 1):
        lines += ["", "Warning: the timed reruns did not reproduce the raw datasets bit for bit."]
    return "\n".join(lines) + "\n"


ANALYSES = {"work_precision": analyse}
