"""The work-precision study's table: one Markdown row per setting, the recommendation and the
speed-ups over the paper's setting below it (written beside the figure as ``<stem>.md``).

Reads the derived dataset of :mod:`pipeline.analysis.work_precision_study` (dim ``setting``;
errors dimensionless, printed to 2 digits; times in seconds, printed in ms).
"""

from __future__ import annotations

import json

import numpy as np
import xarray as xr

from pipeline.analysis import work_precision as wp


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
            f"(min-max) of {at['repeats']} fresh runs timed side by side by the timing stage."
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
