"""The work-precision study assembled from :mod:`pipeline.analysis.work_precision`'s parts: the
errors of every setting (:func:`study_errors`, no timing), the timing plan a timing stage measures
(:func:`measure_timings`: the only code here that runs simulations), and, from the raw runs and
those timings, the table of settings (:func:`study_table`) and the choice with its speed-ups
(:func:`summary`, :func:`timing_attrs`).

Errors are dimensionless, times in seconds (wall clock) or the scenes' time units; dims
``setting`` (the study's sweep), ``long_case``, ``soliton``; timings (pass, setting).  The
scenario and the decision rule: docs/work_precision.md.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

import numpy as np
import xarray as xr

from pipeline.analysis import timing
from pipeline.analysis import work_precision as wp
from pipeline.scenes.model import Scene
from pipeline.store import members

REPEATS = 3
"""Timed reruns of each setting (the median is used)."""
PAIR_REPEATS = 5
"""Interleaved timed pairs (paper's setting, recommended default) behind the headline speed-up."""
FIGURE_REPEATS = 5
"""Interleaved timed passes of the candidates over the figures' own run (the median is used)."""
END_TIME_RTOL = 1e-9
"""Runs compared at the final time must end within this relative distance of the reference."""
STUDY_GROUP = "study"
"""The group of the ladders of settings (dim ``setting``)."""


@dataclass(frozen=True)
class StudyErrors:
    """The errors of every setting of the study against the reference (dimensionless; arrays on
    dim ``setting`` in the study's order), and what the table and summary need besides."""

    labels: list[str]
    errors: dict[str, np.ndarray]
    """``state``, ``energy``, ``c0_1``, ``c0_2``, ``c0``, ``arrival`` (:func:`wp.errors`)."""
    floor: dict[str, float]
    """The same errors of ``reference_check``: the floor below which errors are not resolved."""
    reference_c0: np.ndarray
    reference_arrival: float
    """Arrival of soliton 1 at the last contact of ``contacts`` (time units)."""
    contacts: np.ndarray
    cases: list[str]
    case_drift: np.ndarray
    """(long_case, setting): relative energy drift over each long case (NaN: not run)."""
    dt: np.ndarray
    steps: np.ndarray
    overlap: float
    time_scale: float
    end_time: float
    grains: int
    strikers: int
    figures: dict = field(default_factory=dict)
    """Attributes of the figures' own setting (:func:`wp.figures_setting`)."""

    @property
    def long_drift(self) -> np.ndarray:
        """The worst drift of the long cases per setting (NaN: not run in any)."""
        if not self.cases:
            return np.full(len(self.labels), np.nan)
        return np.fmax.reduce(self.case_drift, axis=0)


def _observables(ds: xr.Dataset, contacts: np.ndarray, scene: dict, overlap: float, drift: float) -> dict:
    law, v0, mass = scene["law"], float(scene["strikers"]["velocity"]), float(scene["chain"]["mass"])
    run = wp.run_observables(ds, contacts, law, mass, v0, overlap)
    run["energy"] = max(run["energy"], drift)
    return run


def study_errors(raws: dict[str, xr.Dataset]) -> StudyErrors:
    """The errors of every setting of group ``study`` against ``reference``, the floor from
    ``reference_check`` and the long cases' drifts.  Raises ``ValueError`` when the reference does
    not show both solitons, or a setting does not end at the reference's end time."""
    ref_ds = members.run(raws["reference"])
    scene = members.scene(raws["reference"])
    v0 = float(scene["strikers"]["velocity"])
    overlap, tscale = float(ref_ds.attrs["overlap_scale"]), float(ref_ds.attrs["time_scale"])
    t_end = float(ref_ds.attrs["end_time"])
    contacts = np.unique(np.asarray(ref_ds["peak_contact"].values, np.int64))
    ref = _observables(ref_ds, contacts, scene, overlap, float(ref_ds.attrs["energy_rel_drift"]))
    if not np.all(np.isfinite(ref["c0"])) or not math.isfinite(ref["arrival"]):
        raise ValueError("the reference run does not show two solitons at every observed contact")
    chk = members.run(raws["reference_check"])
    check = _observables(chk, contacts, scene, overlap, float(chk.attrs["energy_rel_drift"]))
    study = raws[STUDY_GROUP]
    labels = [str(x) for x in study["setting"].values]
    errs: dict[str, np.ndarray] = {}
    for i in range(study.sizes["member"]):
        m = study.isel(member=i)
        end = float(m["run_end_time"])
        if abs(end - t_end) > END_TIME_RTOL * t_end:
            raise ValueError(
                f"study[{labels[i]}] ends at t = {end!r}, not at the reference's {t_end!r}: "
                "its step does not divide the stop time"
            )
        run = _observables(m, contacts, scene, overlap, float(m["run_energy_rel_drift"]))
        for key, val in wp.errors(run, ref, overlap, v0).items():
            errs.setdefault(key, np.full(len(labels), np.nan))[i] = val
    cases, case_drift = wp.long_drifts(raws, labels)
    dt = np.asarray(study["run_dt"].values, float)
    integ = np.array([wp.parse_label(x)[0] for x in labels])
    return StudyErrors(
        labels=labels,
        errors=errs,
        floor=wp.errors(check, ref, overlap, v0),
        reference_c0=ref["c0"],
        reference_arrival=ref["arrival"],
        contacts=contacts,
        cases=cases,
        case_drift=case_drift,
        dt=dt,
        steps=np.asarray(study["run_steps"].values, float),
        overlap=overlap,
        time_scale=tscale,
        end_time=t_end,
        grains=int(scene["chain"]["grains"]),
        strikers=int(scene["strikers"]["count"]),
        figures=wp.figures_setting(raws, labels, integ, dt, cases),
    )


def study_table(err: StudyErrors, walls: np.ndarray, figure_walls: np.ndarray | None = None) -> xr.Dataset:
    """The settings on dim ``setting``: step, steps, wall times (median, min, max of ``walls``,
    (pass, setting)), modelled cost, errors and floors, the long cases, whether each meets each
    tolerance (energy: the worst run), the margin, the reference's C0' and arrival; with
    ``figure_walls`` (pass, setting; NaN: not timed there) their median as ``figure_wall_time_s``.
    Attributes: the figures' own setting."""
    labels = err.labels
    parsed = [wp.parse_label(x) for x in labels]
    out = xr.Dataset(coords={"setting": ("setting", labels)})
    out["integrator"] = ("setting", np.array([p[0] for p in parsed]))
    out["dt"] = ("setting", err.dt)
    out["dt_natural"] = ("setting", err.dt / err.time_scale)
    out["rtol"] = ("setting", np.array([p[2] if p[1] == "rtol" else np.nan for p in parsed]))
    out["steps"] = ("setting", err.steps)
    out["wall_time_s"] = ("setting", np.median(walls, axis=0), {"repeats": walls.shape[0]})
    out["wall_time_min_s"] = ("setting", walls.min(axis=0))
    out["wall_time_max_s"] = ("setting", walls.max(axis=0))
    out["cost_model_s"] = ("setting", wp.cost_model(out))
    for key, arr in err.errors.items():
        out[f"error_{key}"] = ("setting", arr)
        out[f"floor_{key}"] = ((), err.floor[key])
    long_drift = err.long_drift
    if err.cases:
        out = out.assign_coords(long_case=("long_case", err.cases))
        out["error_energy_case"] = (("long_case", "setting"), err.case_drift)
    out["error_energy_long"] = ("setting", long_drift)
    decisive = {**{k: err.errors[k] for k in wp.CHECKS}, "energy": np.fmax(err.errors["energy"], long_drift)}
    meets_all = np.ones(len(labels), bool)
    margin = np.full(len(labels), np.inf)
    for chk in wp.CHECKS:
        e = np.nan_to_num(decisive[chk], nan=np.inf)
        ok = e <= wp.TOLERANCES[chk]
        out[f"meets_{chk}"] = ("setting", ok.astype(np.int8))
        meets_all &= ok
        margin = np.minimum(margin, wp.TOLERANCES[chk] / np.maximum(e, 1e-300))
    out["meets_all"] = ("setting", meets_all.astype(np.int8))
    out["margin"] = ("setting", margin)
    out = out.assign_coords(soliton=("soliton", np.arange(1, wp.SOLITONS + 1, dtype=np.int32)))
    out["reference_c0_prime"] = (("soliton",), err.reference_c0)
    out["reference_arrival_time"] = ((), err.reference_arrival, {"contact": int(err.contacts[-1])})
    out.attrs.update(err.figures)
    if figure_walls is not None:
        out["figure_wall_time_s"] = (
            "setting",
            np.median(figure_walls, axis=0),
            {"repeats": figure_walls.shape[0]},
        )
        out.attrs["figure_repeats"] = figure_walls.shape[0]
    return out


def figure_run_settings(ds: xr.Dataset) -> list[int]:
    """The settings to time on the figures' run: the ``candidates``, and the figures' own setting
    unless its modelled cost is beyond ``CANDIDATE_COST_FACTOR`` of theirs."""
    timed = wp.candidates(ds, ds["meets_all"].values.astype(bool))
    labels = [str(x) for x in ds["setting"].values]
    fig = ds.attrs.get("figures_setting", "none")
    cost = ds["cost_model_s"].values
    if (
        fig in labels
        and labels.index(fig) not in timed
        and timed
        and cost[labels.index(fig)] <= wp.CANDIDATE_COST_FACTOR * cost[timed[0]]
    ):  # not a slow one
        timed.append(labels.index(fig))
    return timed


@dataclass(frozen=True)
class Recommendation:
    """The recommended setting (None: none meets every tolerance with the margin), the near-ties
    it was chosen from (cheapest first) and the cost that chose it."""

    index: int | None
    near: list[int]
    on_figure: bool
    """True: timed on the figures' run (``figure_wall_time_s``); False: modelled cost."""


def recommendation(ds: xr.Dataset) -> Recommendation:
    """:func:`wp.recommend` on the figures' run's timings where there are any, else on the model."""
    on_figure = "figure_wall_time_s" in ds and bool(np.isfinite(ds["figure_wall_time_s"].values).any())
    cost = ds["figure_wall_time_s"].values if on_figure else None
    i, near = wp.recommend(ds, ds["meets_all"].values.astype(bool), cost=cost)
    return Recommendation(i, near, on_figure)


def _seconds(what: str) -> dict[str, str]:
    return {"units": "s", "long_name": f"wall time: {what}"}


def measure_timings(
    raws: dict[str, xr.Dataset],
    repeats: int = REPEATS,
    figure_repeats: int = FIGURE_REPEATS,
    pair_repeats: int = PAIR_REPEATS,
) -> xr.Dataset:
    """The study's timings (s), in one process at one moment: every setting of ``study`` rerun
    (the energy series not recorded) in ``repeats`` interleaved passes after a warm-up run per
    integrator (``wall_time_s``, (repeat, setting)), each rerun checked against its raw final state
    bit for bit (attr ``reruns_reproduce_raw``); the candidates for the recommendation (and the
    figures' own setting) on the run of group ``figures_default`` in ``figure_repeats`` passes
    (``figure_wall_time_s``, (figure_repeat, setting), NaN: not timed there); then the paper's
    setting and the recommended default in ``pair_repeats`` interleaved pairs
    (``paired_wall_time_s``, (pair_repeat, pair))."""
    study = raws[STUDY_GROUP]
    err = study_errors(raws)
    scenes = [timing.timed_scene(sc) for sc in timing.member_scenes(study)]
    ladder = timing.time_scenes(scenes, repeats)
    out = xr.Dataset(coords={"setting": ("setting", err.labels)})
    out["wall_time_s"] = (("repeat", "setting"), ladder.walls, _seconds("each timed rerun of the setting"))
    out.attrs["reruns_reproduce_raw"] = int(timing.reproduce(ladder.last, study))
    figure_walls = None
    if wp.FIGURES_GROUP in raws and figure_repeats > 0:
        figure_walls = np.full((figure_repeats, len(err.labels)), np.nan)
        timed = figure_run_settings(study_table(err, ladder.walls))
        if timed:
            base = timing.timed_scene(Scene.model_validate(members.scene(raws[wp.FIGURES_GROUP])))
            runs = [base.model_copy(update={"method": scenes[i].method}) for i in timed]
            figure_walls[:, timed] = timing.time_scenes(runs, figure_repeats).walls
        out["figure_wall_time_s"] = (
            ("figure_repeat", "setting"),
            figure_walls,
            _seconds("the setting's method on the figures' run (NaN: not timed there)"),
        )
    table = study_table(err, ladder.walls, figure_walls)
    rec = recommendation(table).index
    if rec is not None and pair_repeats > 0:
        ip = wp.paper_index(table)
        pair = timing.time_scenes([scenes[ip], scenes[rec]], pair_repeats).walls
        out = out.assign_coords(pair=("pair", [err.labels[ip], err.labels[rec]]))
        out["paired_wall_time_s"] = (
            ("pair_repeat", "pair"),
            pair,
            _seconds("the paper's setting and the recommended default, in interleaved pairs"),
        )
    return out


def timings_of(ds: xr.Dataset, timings: xr.Dataset) -> tuple[np.ndarray, np.ndarray | None]:
    """The ladder's and the figures' run's timings (pass, setting) of :func:`measure_timings`'s
    dataset, checked to be of the settings of ``ds`` (a table or the study's raw dataset)."""
    want, got = [str(x) for x in ds["setting"].values], [str(x) for x in timings["setting"].values]
    if want != got:
        raise ValueError(f"the timings are of the settings {got}, not of the study's {want}")
    fig = timings["figure_wall_time_s"].values if "figure_wall_time_s" in timings else None
    return timings["wall_time_s"].values, fig


def summary(ds: xr.Dataset, err: StudyErrors) -> dict:
    """Attributes of :func:`study_table`'s ``ds``: what the study recommends and how it compares
    with the paper's setting (speed-ups from the ladder's timings and from the model)."""
    labels = ds["setting"].values
    wall = ds["wall_time_s"].values
    repeats = int(ds["wall_time_s"].attrs["repeats"])
    ip = wp.paper_index(ds)
    attrs: dict = {
        "overlap_scale": err.overlap,
        "time_scale": err.time_scale,
        "end_time": err.end_time,
        "fit_contacts": err.contacts.astype(np.int64),
        "far_contact": int(err.contacts[-1]),
        "repeats": repeats,
        "paper_setting": str(labels[ip]),
        "paper_wall_time_s": float(wall[ip]),
        **{f"tolerance_{c}": wp.TOLERANCES[c] for c in wp.CHECKS},
        "timing_note": (
            f"median of {repeats} fresh runs per setting, timed by the timing stage in interleaved "
            "passes after a warm-up run: every timing comes from one process and one moment"
        ),
        "grains": err.grains,
        "strikers": err.strikers,
    }
    for chk in wp.CHECKS:
        i = wp.cheapest(ds, ds[f"meets_{chk}"].values.astype(bool))
        attrs[f"cheapest_{chk}"] = str(labels[i]) if i is not None else "none"
        order = wp.observed_order(ds, chk, float(ds[f"floor_{chk}"]))
        attrs[f"observed_order_{chk}"] = json.dumps({k: round(v, 2) for k, v in order.items()})
    rec = recommendation(ds)
    i = rec.index
    attrs["recommendation_cost"] = "figure run" if rec.on_figure else "model"
    attrs["recommended"] = str(labels[i]) if i is not None else "none"
    attrs["cost_tie"] = wp.COST_TIE
    attrs["recommend_margin"] = wp.RECOMMEND_MARGIN
    j = wp.cheapest(ds, ds["meets_all"].values.astype(bool))
    attrs["cheapest_all"] = str(labels[j]) if j is not None else "none"
    if i is None:
        return attrs
    attrs["recommendation_ties"] = json.dumps([str(labels[j]) for j in rec.near])
    attrs["recommended_margin"] = float(ds["margin"].values[i])
    if "error_energy_case" in ds and np.isfinite(ds["error_energy_case"].values[:, i]).any():
        k = int(np.nanargmax(ds["error_energy_case"].values[:, i]))
        attrs["recommended_hardest_case"] = str(ds["long_case"].values[k])
        attrs["recommended_hardest_drift"] = float(ds["error_energy_case"].values[k, i])
    cost = ds["cost_model_s"].values

    def speedup(key: str, j: int) -> None:
        attrs[f"speedup_{key}_vs_paper"] = float(wall[ip] / wall[j])
        attrs[f"speedup_{key}_vs_paper_model"] = float(cost[ip] / cost[j])

    attrs.update(
        {
            "recommended_integrator": str(ds["integrator"].values[i]),
            "recommended_dt_natural": float(ds["dt_natural"].values[i]),
            "recommended_wall_time_s": float(wall[i]),
        }
    )
    speedup("recommended", i)
    speedup("c0_tolerance", wp.cheapest(ds, ds["meets_c0"].values.astype(bool)))
    # equal accuracy: the paper's C0' error, or the reference floor where that is below it
    target = max(float(ds["error_c0"].values[ip]), float(ds["floor_c0"]))
    eq = wp.cheapest(ds, np.nan_to_num(ds["error_c0"].values, nan=np.inf) <= target)
    attrs["equal_c0_accuracy_target"] = target
    attrs["equal_c0_accuracy_setting"] = str(labels[eq])
    speedup("equal_c0_accuracy", eq)
    ic5 = wp.cheapest(ds, np.nan_to_num(ds["error_c0"].values, nan=np.inf) <= 1e-5)
    if ic5 is not None:
        attrs["c0_1e-5_setting"] = str(labels[ic5])
    return attrs


def timing_attrs(ds: xr.Dataset, timings: xr.Dataset) -> dict:
    """Attributes from the timings: whether the reruns reproduced the raw runs, and the headline
    speed-up from the interleaved pairs (where timed).  Raises ``ValueError`` when the pair timed
    is not (the paper's setting, the recommended default) of ``ds``."""
    same = {"reruns_reproduce_raw": int(timings.attrs["reruns_reproduce_raw"])}
    if "paired_wall_time_s" not in timings:
        return same
    want = [str(ds["setting"].values[wp.paper_index(ds)]), ds.attrs.get("recommended", "none")]
    got = [str(x) for x in timings["pair"].values]
    if got != want:
        raise ValueError(
            f"the timings paired {got}, not the paper's setting and the recommended default {want}"
        )
    med = np.median(timings["paired_wall_time_s"].values, axis=0)
    return {
        "pair_repeats": int(timings.sizes["pair_repeat"]),
        "paired_paper_wall_time_s": float(med[0]),
        "paired_recommended_wall_time_s": float(med[1]),
        "speedup_recommended_vs_paper_paired": float(med[0] / med[1]),
        **same,
    }
