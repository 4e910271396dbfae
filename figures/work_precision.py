"""The work-precision study of the integrators, error against run time.

Runs ``work_precision.yaml`` (two touching strikers on 80 grains, every run to T = 100 A/v0):
``reference`` (DOP853 at rtol 1e-13), ``reference_check`` (bm4 at a small step, the floor of the
errors), ``study`` (the ladders of settings, dim ``setting``), the ``long_*`` energy cases (the
paper figures' hardest runs) and ``figures_default`` (the Fig. 5 gap-1.4 run with the figures' own
method).  Derived on dim ``setting``: the relative errors (a) final state, (b) energy drift (the
study run, each long case on dim ``long_case``, the worst of them), (c) C0' of each soliton,
(d) arrival at the far contact; whether each meets its tolerance and the margin; the median wall
time of fresh reruns timed by this analysis, the modelled cost and the time on the figures' run.
The dataset's attributes hold the choice: the cheapest setting per check, the recommended default,
the paper's setting (gear4, dt = 1e-4) and the speed-ups over it.  Errors are dimensionless, times
in seconds (wall clock) or the paper's time units; see :mod:`pipeline.analysis.work_precision` for
the errors, the timing and the rules of the choice.

The drawing: error against run time, one line per integrator, panels (a)-(d), with the paper's
setting, the recommended default and the figures' setting marked; the table of every setting
(:func:`markdown_table`) is written beside the figure as ``work_precision.md``.

Its analysis reruns and times every setting (tens of seconds), so the page shows it only when its
derived dataset is cached, and its coarse steps leave it out of the claims about every run.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from pipeline.analysis import work_precision as wp
from pipeline.publish.plotting import save_figure
from pipeline.publish.text import MISSING, attr, num, table
from pipeline.scenes.model import INTEGRATORS, Scene
from pipeline.store import atomic
from pipeline.store.variables import Variable

PAIR_REPEATS = 5
"""Interleaved timed pairs (paper's setting, recommended default) behind the headline speed-up."""
FIGURE_REPEATS = 5
"""Interleaved timed passes of the candidates over the figures' own run (the median is used)."""
END_TIME_RTOL = 1e-9
"""Runs compared at the final time must end within this relative distance of the reference."""

_ERRORS = {
    "state": "max |u-u_ref|/A, |v-v_ref|/v0 at the final time",
    "energy": "max |E(t)-E(0)|/E(0) in the study run",
    "c0_1": "relative error of C0' of soliton 1",
    "c0_2": "relative error of C0' of soliton 2",
    "c0": "relative error of C0', worse soliton",
    "arrival": "relative error of soliton 1's arrival time at the far contact",
}
"""Long names of the errors (``error_<key>``; ``floor_<key>``: the same of reference_check)."""

VARIABLES = {
    "integrator": Variable(("setting",), None, "integrator"),
    "dt": Variable(("setting",), "time units", "step (dop853: sampling grid)"),
    "dt_natural": Variable(("setting",), "A/v0", "step in natural time units"),
    "rtol": Variable(("setting",), "1", "dop853 relative tolerance"),
    "steps": Variable(("setting",), "1", "steps (dop853: sampling-grid points)"),
    "wall_time_s": Variable(
        ("setting",), "s", "median wall time of the timed reruns (their number: attr repeats)"
    ),
    "wall_time_min_s": Variable(("setting",), "s", "fastest rerun"),
    "wall_time_max_s": Variable(("setting",), "s", "slowest rerun"),
    "cost_model_s": Variable(
        ("setting",), "s", "modelled wall time: robust line through the integrator's ladder"
    ),
    **{f"error_{key}": Variable(("setting",), "1", text) for key, text in _ERRORS.items()},
    **{
        f"floor_{key}": Variable((), "1", "reference_check against the reference: " + text)
        for key, text in _ERRORS.items()
    },
    "error_energy_case": Variable(
        ("long_case", "setting"), "1", "max |E(t)-E(0)|/E(0) over the long case (NaN: not run)"
    ),
    "error_energy_long": Variable(
        ("setting",), "1", "max |E(t)-E(0)|/E(0), worst of the long cases (NaN: not run)"
    ),
    **{
        f"meets_{chk}": Variable(
            ("setting",),
            "1",
            f"error <= {wp.TOLERANCES[chk]:g}"
            + (" (energy: in the study run and every long case)" if chk == "energy" else ""),
        )
        for chk in wp.CHECKS
    },
    "meets_all": Variable(("setting",), "1", "meets every tolerance"),
    "margin": Variable(
        ("setting",), "1", "least over the checks of tolerance / error (energy: the worst run)"
    ),
    "reference_c0_prime": Variable(("soliton",), "1", "C0' of the reference"),
    "reference_arrival_time": Variable(
        (), "time units", "arrival of soliton 1 at the last observed contact (attr contact)"
    ),
    "figure_wall_time_s": Variable(
        ("setting",),
        "s",
        "median wall time of the timed runs of the figures' run "
        "(candidates for the recommendation only; their number: attr repeats)",
    ),
    "setting": Variable(("setting",), None, "integrator and step (or rtol)"),
    "long_case": Variable(("long_case",), None, "long energy case"),
    "soliton": Variable(("soliton",), None, "soliton (1: generated first)"),
}


# ------------------------------------------------------------------------------ analysis


def analyse(
    raws: dict[str, xr.Dataset],
    repeats: int = wp.REPEATS,
    pair_repeats: int = PAIR_REPEATS,
    figure_repeats: int = FIGURE_REPEATS,
) -> xr.Dataset:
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
    ref = wp.run_observables(ref_ds, contacts, law, grain_mass, v0, overlap)
    if not np.all(np.isfinite(ref["c0"])) or not math.isfinite(ref["arrival"]):
        raise ValueError("the reference run does not show two solitons at every observed contact")
    ref["energy"] = max(ref["energy"], float(ref_ds.attrs["energy_rel_drift"]))
    check = wp.run_observables(raws["reference_check"], contacts, law, grain_mass, v0, overlap)
    check["energy"] = max(check["energy"], float(raws["reference_check"].attrs["energy_rel_drift"]))
    floor = wp.errors(check, ref, overlap, v0)

    study = raws["study"]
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
        run = wp.run_observables(m, contacts, law, grain_mass, v0, overlap)
        run["energy"] = max(run["energy"], float(m["run_energy_rel_drift"]))
        for key, val in wp.errors(run, ref, overlap, v0).items():
            errs.setdefault(key, np.full(len(labels), np.nan))[i] = val
    cases, case_drift = wp.long_drifts(raws, labels)
    long_drift = np.fmax.reduce(case_drift, axis=0) if cases else np.full(len(labels), np.nan)

    scenes = [wp.timed_scene(sc) for sc in wp.member_scenes(study)]
    walls, reruns = wp.time_settings(scenes, repeats)
    same = all(
        np.array_equal(
            r["final_velocity"].values, study["final_velocity"].isel(member=i).values[: r.sizes["grain_all"]]
        )
        for i, r in enumerate(reruns)
    )

    parsed = [wp.parse_label(x) for x in labels]
    dt = np.asarray(study["run_dt"].values, float)
    rtol = np.array([p[2] if p[1] == "rtol" else np.nan for p in parsed])
    out = xr.Dataset(coords={"setting": ("setting", labels)})
    out["integrator"] = ("setting", np.array([p[0] for p in parsed]))
    out["dt"] = ("setting", dt)
    out["dt_natural"] = ("setting", dt / tscale)
    out["rtol"] = ("setting", rtol)
    out["steps"] = ("setting", np.asarray(study["run_steps"].values, float))
    out["wall_time_s"] = ("setting", np.median(walls, axis=0), {"repeats": repeats})
    out["wall_time_min_s"] = ("setting", walls.min(axis=0))
    out["wall_time_max_s"] = ("setting", walls.max(axis=0))
    out["cost_model_s"] = ("setting", wp.cost_model(out))
    for key, arr in errs.items():
        out[f"error_{key}"] = ("setting", arr)
        out[f"floor_{key}"] = ((), floor[key])
    if cases:
        out = out.assign_coords(long_case=("long_case", cases))
        out["error_energy_case"] = (("long_case", "setting"), case_drift)
    out["error_energy_long"] = ("setting", long_drift)
    decisive = {**{k: errs[k] for k in wp.CHECKS}, "energy": np.fmax(errs["energy"], long_drift)}
    meets_all = np.ones(len(labels), bool)
    margin = np.full(len(labels), np.inf)
    for chk in wp.CHECKS:
        err = np.nan_to_num(decisive[chk], nan=np.inf)
        ok = err <= wp.TOLERANCES[chk]
        out[f"meets_{chk}"] = ("setting", ok.astype(np.int8))
        meets_all &= ok
        margin = np.minimum(margin, wp.TOLERANCES[chk] / np.maximum(err, 1e-300))
    out["meets_all"] = ("setting", meets_all.astype(np.int8))
    out["margin"] = ("setting", margin)
    out = out.assign_coords(soliton=("soliton", np.arange(1, wp.SOLITONS + 1, dtype=np.int32)))
    out["reference_c0_prime"] = (("soliton",), ref["c0"])
    out["reference_arrival_time"] = ((), ref["arrival"], {"contact": int(contacts[-1])})
    out.attrs.update(wp.figures_setting(raws, labels, out["integrator"].values, dt, cases))
    if wp.FIGURES_GROUP in raws and figure_repeats > 0:
        out = time_on_figure_run(out, raws[wp.FIGURES_GROUP], scenes, figure_repeats)
    out.attrs.update(_summary(out, contacts, overlap, tscale, t_end, repeats))
    out.attrs.update(
        {
            "grains": int(scene["chain"]["grains"]),
            "strikers": int(scene["strikers"]["count"]),
            "reruns_reproduce_raw": int(same),
        }
    )
    if out.attrs["recommended"] in labels and pair_repeats > 0:
        ip, ir = wp.paper_index(out), labels.index(out.attrs["recommended"])
        pair, _ = wp.time_settings([scenes[ip], scenes[ir]], pair_repeats)
        med = np.median(pair, axis=0)
        out.attrs.update(
            {
                "pair_repeats": pair_repeats,
                "paired_paper_wall_time_s": float(med[0]),
                "paired_recommended_wall_time_s": float(med[1]),
                "speedup_recommended_vs_paper_paired": float(med[0] / med[1]),
            }
        )
    return out


def time_on_figure_run(out: xr.Dataset, fig_ds: xr.Dataset, scenes: list[Scene], repeats: int) -> xr.Dataset:
    """``out`` with ``figure_wall_time_s``: the median wall time of the ``candidates`` (and of the
    figures' own setting, unless its modelled cost is beyond ``CANDIDATE_COST_FACTOR`` of theirs)
    on the run of group ``figures_default`` (a figure's member with its own
    recording, the energy series left out), each with its study setting's method, in ``repeats``
    interleaved passes; NaN for the settings not timed there."""
    timed = wp.candidates(out, out["meets_all"].values.astype(bool))
    labels = [str(x) for x in out["setting"].values]
    fig = out.attrs.get("figures_setting", "none")
    cost = out["cost_model_s"].values
    if (
        fig in labels
        and labels.index(fig) not in timed
        and timed
        and cost[labels.index(fig)] <= wp.CANDIDATE_COST_FACTOR * cost[timed[0]]
    ):  # not a slow one
        timed.append(labels.index(fig))
    wall = np.full(len(labels), np.nan)
    if timed:
        base = wp.timed_scene(Scene.model_validate(json.loads(fig_ds.attrs["scene_json"])))
        walls, _ = wp.time_settings(
            [base.model_copy(update={"method": scenes[i].method}) for i in timed], repeats
        )
        wall[timed] = np.median(walls, axis=0)
    out["figure_wall_time_s"] = ("setting", wall, {"repeats": repeats})
    out.attrs["figure_repeats"] = repeats
    return out


def _summary(
    ds: xr.Dataset, contacts: np.ndarray, overlap: float, tscale: float, t_end: float, repeats: int
) -> dict:
    """Attributes: what the study recommends and how it compares with the paper's setting."""
    labels = ds["setting"].values
    wall = ds["wall_time_s"].values
    ip = wp.paper_index(ds)
    attrs: dict = {
        "overlap_scale": overlap,
        "time_scale": tscale,
        "end_time": t_end,
        "fit_contacts": contacts.astype(np.int64),
        "far_contact": int(contacts[-1]),
        "repeats": repeats,
        "paper_setting": str(labels[ip]),
        "paper_wall_time_s": float(wall[ip]),
        **{f"tolerance_{c}": wp.TOLERANCES[c] for c in wp.CHECKS},
        "timing_note": (
            f"median of {repeats} fresh runs per setting, timed by the analysis in interleaved "
            "passes after a warm-up run: every timing comes from one process and one moment"
        ),
    }
    for chk in wp.CHECKS:
        i = wp.cheapest(ds, ds[f"meets_{chk}"].values.astype(bool))
        attrs[f"cheapest_{chk}"] = str(labels[i]) if i is not None else "none"
        order = wp.observed_order(ds, chk, float(ds[f"floor_{chk}"]))
        attrs[f"observed_order_{chk}"] = json.dumps({k: round(v, 2) for k, v in order.items()})
    on_figure = "figure_wall_time_s" in ds and np.isfinite(ds["figure_wall_time_s"].values).any()
    cost_for_choice = ds["figure_wall_time_s"].values if on_figure else None
    i, near = wp.recommend(ds, ds["meets_all"].values.astype(bool), cost=cost_for_choice)
    attrs["recommendation_cost"] = "figure run" if on_figure else "model"
    attrs["recommended"] = str(labels[i]) if i is not None else "none"
    attrs["cost_tie"] = wp.COST_TIE
    attrs["recommend_margin"] = wp.RECOMMEND_MARGIN
    j = wp.cheapest(ds, ds["meets_all"].values.astype(bool))
    attrs["cheapest_all"] = str(labels[j]) if j is not None else "none"
    if i is None:
        return attrs
    attrs["recommendation_ties"] = json.dumps([str(labels[j]) for j in near])
    attrs["recommended_margin"] = float(ds["margin"].values[i])
    if "error_energy_case" in ds:
        k = (
            int(np.nanargmax(ds["error_energy_case"].values[:, i]))
            if np.isfinite(ds["error_energy_case"].values[:, i]).any()
            else -1
        )
        if k >= 0:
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
    ic = wp.cheapest(ds, ds["meets_c0"].values.astype(bool))
    speedup("c0_tolerance", ic)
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


# ------------------------------------------------------------------------------ page


def numbers(ds: xr.Dataset) -> list[str]:
    """The recommended default against the paper's setting, and the cheapest setting per check."""
    at = ds.attrs
    rows = [
        [
            "recommended default (meets every tolerance)",
            f"{at.get('recommended', MISSING)} ({num(1e3 * attr(ds, 'recommended_wall_time_s'), 3)} ms)",
        ],
        [
            "paper's setting",
            f"{at.get('paper_setting', MISSING)} ({num(1e3 * attr(ds, 'paper_wall_time_s'), 3)} ms)",
        ],
        [
            "speed-up of the default over the paper's setting",
            f"{num(attr(ds, 'speedup_recommended_vs_paper'), 3)}x (modelled cost: "
            f"{num(attr(ds, 'speedup_recommended_vs_paper_model'), 3)}x)",
        ],
    ]
    if "speedup_recommended_vs_paper_paired" in at:
        rows.append(
            [
                "the same, timed in interleaved pairs",
                f"{num(attr(ds, 'speedup_recommended_vs_paper_paired'), 3)}x",
            ]
        )
    for key, text in (
        ("state", "(a) final state"),
        ("energy", "(b) energy drift"),
        ("c0", "(c) C0'"),
        ("arrival", "(d) arrival time"),
    ):
        rows.append(
            [
                f"cheapest setting meeting {text} ≤ {num(attr(ds, f'tolerance_{key}'), 2)}",
                str(at.get(f"cheapest_{key}", MISSING)),
            ]
        )
    return [
        *table(["result", "value"], rows, align="lr"),
        "",
        "The full table of settings is `work_precision.md` beside the figure.",
    ]


# ------------------------------------------------------------------------------ drawing


STYLE = {
    "gear4": {"color": "#1f77b4", "marker": "s", "label": "gear4 (Gear predictor-corrector, the paper's)"},
    "verlet": {"color": "#2ca02c", "marker": "^", "label": "verlet (velocity Verlet, order 2)"},
    "rkn4": {"color": "#ff7f0e", "marker": "D", "label": "rkn4 (Runge-Kutta-Nystrom, order 4)"},
    "bm4": {"color": "#d62728", "marker": "o", "label": "bm4 (Blanes-Moan symplectic, order 4)"},
    "dop853": {"color": "#7f7f7f", "marker": "v", "label": "dop853 (adaptive, rtol 1e-5 ... 1e-12)"},
}
PANELS = {
    "state": ("(a)", "state at T = 100 A/v0", "max(|Δu|/A, |Δv|/v0)"),
    "energy": ("(b)", "energy conservation", "max |E(t) − E(0)| / E(0)"),
    "c0": ("(c)", "soliton speed coefficient C0′", "relative error of C0′ (worse soliton)"),
    "arrival": ("(d)", "arrival time at the far contact (70)", "relative error of arrival time"),
}
BOX = {"boxstyle": "round,pad=0.25", "fc": "white", "ec": "0.7", "lw": 0.5, "alpha": 0.9}
FLOOR = 1e-16


def _clip(y: np.ndarray) -> np.ndarray:
    return np.where(np.isfinite(y), np.maximum(y, FLOOR), np.nan)


def _panel(ax: plt.Axes, ds: xr.Dataset, chk: str) -> None:
    wall = ds["wall_time_s"].values
    integ = ds["integrator"].values
    for name in INTEGRATORS:
        sel = integ == name
        if not sel.any():
            continue
        st = STYLE[name]
        ax.plot(
            wall[sel],
            _clip(ds[f"error_{chk}"].values[sel]),
            "-",
            color=st["color"],
            marker=st["marker"],
            ms=4.5,
            lw=1.3,
            label=st["label"],
        )
        if chk == "energy" and np.isfinite(ds["error_energy_long"].values[sel]).any():
            ax.plot(
                wall[sel],
                _clip(ds["error_energy_long"].values[sel]),
                "--",
                color=st["color"],
                marker=st["marker"],
                mfc="none",
                ms=5,
                lw=1.0,
            )
    tol = ds.attrs[f"tolerance_{chk}"]
    ax.axhline(tol, color="k", ls="--", lw=0.9)
    ax.text(
        0.99,
        tol,
        f"tolerance {tol:g}",
        transform=ax.get_yaxis_transform(),
        ha="right",
        va="bottom",
        fontsize=8,
    )
    floor = float(ds[f"floor_{chk}"])
    ax.axhline(max(floor, FLOOR), color="0.6", ls=":", lw=1.0)
    ax.text(
        0.01,
        max(floor, FLOOR),
        "reference floor",
        transform=ax.get_yaxis_transform(),
        ha="left",
        va="top",
        fontsize=7,
        color="0.4",
    )
    _marks(ax, ds, chk)
    letter, title, ylabel = PANELS[chk]
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("run time (s): median of 3 timed runs, 82 bodies to T = 100 A/v0 = 43.5")
    ax.set_ylabel(ylabel)
    ax.set_title(f"{letter} {title}", loc="left", fontsize=11, fontweight="bold")
    ax.grid(True, which="major", alpha=0.3)


def _error(ds: xr.Dataset, chk: str) -> np.ndarray:
    """The decisive error of a check: for (b) the worst of the study run and the long cases."""
    y = ds[f"error_{chk}"].values
    return np.fmax(y, ds["error_energy_long"].values) if chk == "energy" else y


def _marks(ax: plt.Axes, ds: xr.Dataset, chk: str) -> None:
    """The paper's setting (star), the recommended default (ring) and, where it differs, the setting
    the figures use (square, from paper.yaml), with what each buys and costs; in (b) the marks sit
    at the decisive error (the worst run)."""
    wall = ds["wall_time_s"].values
    ip = wp.paper_index(ds)
    y = _clip(_error(ds, chk))
    ax.plot(wall[ip], y[ip], "*", ms=16, mfc="gold", mec="k", zorder=5)
    ax.annotate(
        f"paper: gear4, dt = 1e-4\n{wall[ip]:.2g} s, error {y[ip]:.1e}",
        (wall[ip], y[ip]),
        xytext=(-12, 16),
        textcoords="offset points",
        ha="right",
        fontsize=7.5,
        bbox=BOX,
        arrowprops={"arrowstyle": "-", "lw": 0.6},
    )
    rec = ds.attrs.get("recommended", "none")
    fig = ds.attrs.get("figures_setting", "none")
    labels = [str(x) for x in ds["setting"].values]
    if rec in labels:
        i = labels.index(rec)
        used = " = paper.yaml's" if fig == rec else ""
        ax.plot(wall[i], y[i], "o", ms=15, mfc="none", mec="k", mew=1.6, zorder=5)
        ax.annotate(
            f"recommended{used}: {ds.attrs['recommended_integrator']}, dt_natural = "
            f"{ds.attrs['recommended_dt_natural']:.3g}\n{wall[i] * 1e3:.2g} ms, error {y[i]:.1e}, "
            f"{_speedup(ds):.0f}x faster than the paper's",
            (wall[i], y[i]),
            xytext=(14, -34),
            textcoords="offset points",
            fontsize=7.5,
            bbox=BOX,
            arrowprops={"arrowstyle": "-", "lw": 0.6},
        )
    if fig in labels and fig != rec:
        i = labels.index(fig)
        ax.plot(wall[i], y[i], "s", ms=14, mfc="none", mec="m", mew=1.6, zorder=5)
        ax.annotate(
            f"used by the figures (paper.yaml): {fig}\n{wall[i] * 1e3:.2g} ms, error {y[i]:.1e}",
            (wall[i], y[i]),
            xytext=(14, 22),
            textcoords="offset points",
            fontsize=7.5,
            bbox=BOX,
            color="m",
            arrowprops={"arrowstyle": "-", "lw": 0.6, "color": "m"},
        )


def _speedup(ds: xr.Dataset) -> float:
    """The headline speed-up: from the interleaved pair timings when the analysis made them."""
    return float(
        ds.attrs.get("speedup_recommended_vs_paper_paired", ds.attrs["speedup_recommended_vs_paper"])
    )


def plot(derived: xr.Dataset, stem_path: Path) -> list[Path]:
    """Draw the four panels; write <stem>.png, <stem>.pdf and the table <stem>.md."""
    fig, axes = plt.subplots(2, 2, figsize=(12.5, 9.5), constrained_layout=True)
    for ax, chk in zip(axes.ravel(), wp.CHECKS):
        _panel(ax, derived, chk)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    cases = (
        [wp.case_short(str(c)) for c in derived["long_case"].values] if "long_case" in derived.coords else []
    )
    handles += [
        plt.Line2D([], [], ls="--", color="k", marker="o", mfc="none", lw=1.0),
        plt.Line2D([], [], ls="", marker="*", ms=12, mfc="gold", mec="k"),
        plt.Line2D([], [], ls="", marker="o", ms=11, mfc="none", mec="k", mew=1.5),
    ]
    labels += [
        "(b) dashed, open: worst of the figures' hardest energy runs\n("
        + "; ".join(cases)
        + "; Fig. 5 on the finer settings only)",
        "the paper's setting (gear4, dt = 1e-4)",
        "recommended default"
        + (
            " (= paper.yaml's)"
            if derived.attrs.get("figures_setting") == derived.attrs.get("recommended")
            else ""
        ),
    ]
    fig_setting = derived.attrs.get("figures_setting", "none")
    if fig_setting not in ("none", derived.attrs.get("recommended")):
        handles.append(plt.Line2D([], [], ls="", marker="s", ms=10, mfc="none", mec="m", mew=1.5))
        labels.append("the setting the figures use (paper.yaml)")
    fig.legend(handles, labels, loc="outside lower center", ncol=3, fontsize=8.5, frameon=False)
    at = derived.attrs
    fig.suptitle(
        f"Work-precision: {at['strikers']} touching strikers on {at['grains']} grains "
        "(m = 1, P = 10, 2R = 1, v0 = 1), errors against DOP853 at rtol 1e-13",
        fontsize=12,
    )
    stem_path = Path(stem_path)
    out = save_figure(fig, stem_path, dpi=130)
    table_path = atomic.write_text(stem_path.with_suffix(".md"), markdown_table(derived))
    return [*out, table_path]


# the table beside the figure (``<stem>.md``, written by ``plot``)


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
        marks.setdefault(fig, []).append(
            "used by the figures, paper.yaml" if fig != rec else "paper.yaml default"
        )
    return {k: "; ".join(v) for k, v in marks.items()}


def _case_columns(ds: xr.Dataset) -> list[tuple[str, np.ndarray]]:
    if "error_energy_case" not in ds:
        return []
    return [
        (wp.case_short(str(c)), ds["error_energy_case"].values[k])
        for k, c in enumerate(ds["long_case"].values)
    ]


def _figures_lines(ds: xr.Dataset) -> list[str]:
    """What the table says about the setting the figures use (paper.yaml's method)."""
    at = ds.attrs
    if "figures_method" not in at:
        return []
    labels = [str(x) for x in ds["setting"].values]
    fig, rec = at["figures_setting"], at.get("recommended", "none")
    run = (
        f"on {at['figures_case']} its energy drift is {_e(at['figures_case_drift'])} "
        f"(tolerance {at['tolerance_energy']:g})"
    )
    if fig == rec:
        return [
            "",
            f"The figures use (figures/paper.yaml) {at['figures_method']}, the recommended default; {run}.",
        ]
    if fig == "none":
        return [
            "",
            f"**The figures use (figures/paper.yaml) {at['figures_method']}, which is not on the "
            f"ladders**; {run}.",
        ]
    i = labels.index(fig)
    failed = [f"({k})" for k, c in zip("abcd", wp.CHECKS) if not ds[f"meets_{c}"].values[i]]
    verdict = "meets every tolerance" if not failed else "**fails check " + ", ".join(failed) + "**"
    cost = f"modelled cost {1e3 * ds['cost_model_s'].values[i]:.3g} ms"
    if "figure_wall_time_s" in ds and rec in labels:
        fw = ds["figure_wall_time_s"].values
        ir = labels.index(rec)
        if np.isfinite(fw[i]) and np.isfinite(fw[ir]):
            cost += f", {1e3 * fw[i]:.3g} ms on the figures' run against {1e3 * fw[ir]:.3g} ms for {rec}"
    return [
        "",
        (
            f"**The figures use (figures/paper.yaml) {fig}, not the recommended default**: it "
            f"{verdict}, margin {ds['margin'].values[i]:.2g}, {cost}; {run}."
        ),
    ]


def _without_margin(ds: xr.Dataset) -> str:
    """A sentence on the cheapest setting that meets every tolerance only without the margin."""
    at = ds.attrs
    cheap = at.get("cheapest_all", "none")
    if cheap in ("none", at.get("recommended")):
        return ""
    i = [str(x) for x in ds["setting"].values].index(cheap)
    return (
        f" Without the margin the cheapest setting meeting every tolerance would be {cheap} "
        f"(modelled {1e3 * ds['cost_model_s'].values[i]:.3g} ms, margin {ds['margin'].values[i]:.2g})."
    )


def markdown_table(ds: xr.Dataset) -> str:
    """The study as a markdown table (one row per setting) with the recommendation below it."""
    ip = wp.paper_index(ds)
    at = ds.attrs
    rec = at.get("recommended", "none")
    marks = setting_marks(ds)
    cols = _case_columns(ds)
    cases = [str(c) for c in ds["long_case"].values] if "long_case" in ds.coords else []
    lines = [
        "# Work-precision study",
        "",
        (
            f"Case (figures/work_precision.yaml): {at['strikers']} touching strikers on {at['grains']} grains, "
            f"paper units (m = 1, P = 10, 2R = 1, n = 3/2, v0 = 1), every run to T = {at['end_time']:.6g} "
            "(100 A/v0), the free-end ejection included. Errors are relative, against DOP853 at rtol 1e-13: "
            "(a) final state, max |u-u_ref|/A and |v-v_ref|/v0; (b) max |E(t)-E(0)|/E(0), measured as the "
            "engine does (chunk ends and the energy series, sampled every 0.01); (c) C0' of each "
            f"soliton (fit over contacts {at['fit_contacts'][0]}..{at['fit_contacts'][-1]}); (d) arrival time "
            f"of soliton 1 at contact {at['far_contact']}; (b, long) the same energy drift over the paper "
            "figures' hardest energy runs (coarser settings only; the Fig. 5 cases from near the "
            "tolerance down): "
            + "; ".join(cases)
            + ". Check (b) takes the worst of the study run and those. Wall time: median "
            f"(min-max) of {at['repeats']} fresh runs timed side by side by the analysis."
        ),
        "",
        "Tolerances: "
        + ", ".join(f"({k}) {at[f'tolerance_{c}']:g}" for k, c in zip("abcd", wp.CHECKS))
        + ".",
        "",
        (
            "| setting | dt_natural | steps | wall time ms | model ms | figure run ms | (a) state | (b) energy "
            + "".join(f"| (b) {name} " for name, _ in cols)
            + "| (c) C0' sol. 1 | (c) C0' sol. 2 | (d) arrival | all met | margin |"
        ),
        "|---|---:|---:|---:|---:|---:|---:|---:|" + "---:|" * len(cols) + "---:|---:|---:|:---:|---:|",
    ]
    fig_wall = (
        ds["figure_wall_time_s"].values
        if "figure_wall_time_s" in ds
        else np.full(ds.sizes["setting"], np.nan)
    )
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
            f"{ds['margin'].values[i]:.2g} |"
        )
    c0 = ds["reference_c0_prime"].values
    lines += [
        "",
        (
            f"Reference: C0' = {c0[0]:.7f} (soliton 1), {c0[1]:.7f} (soliton 2); soliton 1 reaches contact "
            f"{at['far_contact']} at t = {float(ds['reference_arrival_time']):.8f}."
        ),
        "Reference floor (reference_check, bm4 at dt_natural 0.002, against the reference): "
        + ", ".join(f"({k}) {_e(float(ds[f'floor_{c}']))}" for k, c in zip("abcd", wp.CHECKS))
        + "; errors near it are not resolved.",
        "Observed order (slope of log error against log dt, above 10x the floor): "
        + "; ".join(f"({k}) {at[f'observed_order_{c}']}" for k, c in zip("abcd", wp.CHECKS))
        + ".",
        "",
        "Cheapest setting meeting each check (per integrator the coarsest step from which every finer "
        "one meets it, then the least modelled cost): "
        + "; ".join(f"({k}) {at[f'cheapest_{c}']}" for k, c in zip("abcd", wp.CHECKS))
        + ".",
        "Margin: the least, over the four checks, of tolerance / error (energy: the worst run).",
    ]
    if rec != "none":
        paper_wall = at["paper_wall_time_s"]
        ties = json.loads(at["recommendation_ties"])
        irec = [str(x) for x in ds["setting"].values].index(rec)
        on_figure = at.get("recommendation_cost") == "figure run"
        used = fig_wall if on_figure else ds["cost_model_s"].values
        cost = {str(lab): 1e3 * c for lab, c in zip(ds["setting"].values, used)}
        marg = {str(lab): m for lab, m in zip(ds["setting"].values, ds["margin"].values)}
        cands = (
            [str(lab) for lab, c in zip(ds["setting"].values, used) if np.isfinite(c)] if on_figure else ties
        )
        where = (
            f"on the figures' run ({at.get('figures_case', '?')}, its own recording, the energy series "
            f"left out; median of {at.get('figure_repeats')} interleaved passes)"
            if on_figure
            else "by modelled cost"
        )
        why = (
            f" Candidates (per integrator the coarsest setting meeting every check with the margin from "
            f"there on, within {wp.CANDIDATE_COST_FACTOR:g}x of the least modelled cost), timed {where}: "
            + ", ".join(
                f"{t} ({cost[t]:.3g} ms, margin {marg[t]:.2g})" for t in sorted(cands, key=lambda t: cost[t])
            )
            + "."
        )
        if len(ties) > 1:
            why += (
                f" Within {100 * at['cost_tie']:.0f} % of the least, i.e. equal within the timing noise: "
                + ", ".join(ties)
                + "; the one of largest margin is recommended."
            )
        hard = ""
        if "recommended_hardest_case" in at:
            hard = (
                f" Its worst energy drift over the long cases: {_e(at['recommended_hardest_drift'])} "
                f"({at['recommended_hardest_case']})."
            )
        paired = []
        if "speedup_recommended_vs_paper_paired" in at:
            paired = [
                (
                    f"- the recommended default, timed in {at['pair_repeats']} interleaved pairs with it: "
                    f"**{at['speedup_recommended_vs_paper_paired']:.0f}x** "
                    f"({1e3 * at['paired_paper_wall_time_s']:.3g} ms against "
                    f"{1e3 * at['paired_recommended_wall_time_s']:.3g} ms, medians);"
                )
            ]
        lines += [
            "",
            (
                f"**Recommended default: {at['recommended_integrator']} at dt_natural = "
                f"{at['recommended_dt_natural']:.4g}**, the cheapest setting meeting every tolerance with a "
                f"margin of at least {at['recommend_margin']:g} ({1e3 * at['recommended_wall_time_s']:.3g} ms, "
                f"modelled {1e3 * ds['cost_model_s'].values[irec]:.3g} ms, margin "
                f"{at['recommended_margin']:.2g}).{why}{hard}{_without_margin(ds)}"
            ),
            *_figures_lines(ds),
            "",
            (
                f"The paper's setting (gear4, dt = 1e-4): {1e3 * paper_wall:.3g} ms, C0' error "
                f"{_e(float(ds['error_c0'].values[ip]))}, energy drift "
                f"{_e(float(ds['error_energy'].values[ip]))}. "
                "Speed-up over it, as the ratio of median wall times measured side by side in this run "
                "(in brackets: of modelled costs), of"
            ),
            *paired,
            (
                f"- the recommended default, from the ladder's timings: "
                f"{at['speedup_recommended_vs_paper']:.0f}x ({at['speedup_recommended_vs_paper_model']:.0f}x);"
            ),
            (
                f"- the cheapest setting meeting the C0' tolerance ({at['cheapest_c0']}): "
                f"{at['speedup_c0_tolerance_vs_paper']:.0f}x "
                f"({at['speedup_c0_tolerance_vs_paper_model']:.0f}x);"
            ),
            (
                f"- the cheapest setting with a C0' error at or below the paper's "
                f"(max of its error and the reference floor, {at['equal_c0_accuracy_target']:.1e}; "
                f"{at['equal_c0_accuracy_setting']}): {at['speedup_equal_c0_accuracy_vs_paper']:.1f}x "
                f"({at['speedup_equal_c0_accuracy_vs_paper_model']:.1f}x)."
            ),
        ]
    else:
        lines += [*_figures_lines(ds)]
    if not at.get("reruns_reproduce_raw", 1):
        lines += ["", "Warning: the timed reruns did not reproduce the raw datasets bit for bit."]
    return "\n".join(lines) + "\n"
