"""The work-precision study of the integrators, error against run time.

Runs ``work_precision.yaml``: ``reference`` (DOP853 at rtol 1e-13), ``reference_check`` (the floor
of the errors), ``study`` (the ladders of settings, dim ``setting``), the ``long_*`` energy cases
and ``figures_default`` (a Fig. 5 run with the figures' own method).  Its timing stage
(``time_runs``) reruns and times the settings before the analysis, the timings stored as raw
data; ``analyse`` reads the runs and the timings and runs nothing.  Derived on dim ``setting``:
the errors (a)-(d) (dimensionless), which tolerances each meets and its margin, the wall times
(s) and modelled cost; the attributes hold the choice and the speed-ups over the paper's setting
(rules: :mod:`pipeline.analysis.work_precision_study`).  The drawing: error against run time per
integrator, panels (a)-(d), the paper's, the recommended and the figures' settings marked, and
the table of every setting beside it (``work_precision.md``).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from pipeline.analysis import work_precision as wp
from pipeline.analysis import work_precision_study as study
from pipeline.publish.plotting import save_figure
from pipeline.publish.text import MISSING, attr, num, table
from pipeline.publish.work_precision_table import markdown_table
from pipeline.scenes.model import INTEGRATORS
from pipeline.store import atomic
from pipeline.store.variables import Variable

_ERRORS = {
    "state": "max |u-u_ref|/A, |v-v_ref|/v0 at the final time",
    "energy": "max |E(t)-E(0)|/E(0) in the study run",
    "c0_1": "relative error of C0' of soliton 1",
    "c0_2": "relative error of C0' of soliton 2",
    "c0": "relative error of C0', worse soliton",
    "arrival": "relative error of soliton 1's arrival time at the far contact",
}
"""Long names of the errors (``error_<key>``; ``floor_<key>``: the same of reference_check)."""


def _on_setting(units: str | None, long_name: str) -> Variable:
    return Variable(("setting",), units, long_name)


VARIABLES = {
    "integrator": _on_setting(None, "integrator"),
    "dt": _on_setting("time units", "step (dop853: sampling grid)"),
    "dt_natural": _on_setting("A/v0", "step in natural time units"),
    "rtol": _on_setting("1", "dop853 relative tolerance"),
    "steps": _on_setting("1", "steps (dop853: sampling-grid points)"),
    "wall_time_s": _on_setting("s", "median wall time of the timed reruns (their number: attr repeats)"),
    "wall_time_min_s": _on_setting("s", "fastest rerun"),
    "wall_time_max_s": _on_setting("s", "slowest rerun"),
    "cost_model_s": _on_setting("s", "modelled wall time: robust line through the integrator's ladder"),
    **{f"error_{key}": _on_setting("1", text) for key, text in _ERRORS.items()},
    **{
        f"floor_{key}": Variable((), "1", "reference_check against the reference: " + text)
        for key, text in _ERRORS.items()
    },
    "error_energy_case": Variable(
        ("long_case", "setting"), "1", "max |E(t)-E(0)|/E(0) over the long case (NaN: not run)"
    ),
    "error_energy_long": _on_setting("1", "max |E(t)-E(0)|/E(0), worst of the long cases (NaN: not run)"),
    **{
        f"meets_{chk}": _on_setting(
            "1",
            f"error <= {wp.TOLERANCES[chk]:g}"
            + (" (energy: in the study run and every long case)" if chk == "energy" else ""),
        )
        for chk in wp.CHECKS
    },
    "meets_all": _on_setting("1", "meets every tolerance"),
    "margin": _on_setting("1", "least over the checks of tolerance / error (energy: the worst run)"),
    "reference_c0_prime": Variable(("soliton",), "1", "C0' of the reference"),
    "reference_arrival_time": Variable(
        (), "time units", "arrival of soliton 1 at the last observed contact (attr contact)"
    ),
    "figure_wall_time_s": _on_setting(
        "s",
        "median wall time of the timed runs of the figures' run "
        "(candidates for the recommendation only; their number: attr repeats)",
    ),
    "setting": _on_setting(None, "integrator and step (or rtol)"),
    "long_case": Variable(("long_case",), None, "long energy case"),
    "soliton": Variable(("soliton",), None, "soliton (1: generated first)"),
}


# ------------------------------------------------------------------------------ timing, analysis, page


def time_runs(raws: dict[str, xr.Dataset]) -> xr.Dataset:
    """The timing stage's measurements (:func:`study.measure_timings`), stored as raw data."""
    return study.measure_timings(raws)


def analyse(raws: dict[str, xr.Dataset], timings: xr.Dataset) -> xr.Dataset:
    """Derived dataset of the study (see the module docstring) from its runs and its timings."""
    err = study.study_errors(raws)
    out = study.study_table(err, *study.timings_of(raws["study"], timings))
    out.attrs.update(study.summary(out, err))
    out.attrs.update(study.timing_attrs(out, timings))
    return out


def numbers(ds: xr.Dataset) -> list[str]:
    """The recommended default against the paper's setting, and the cheapest setting per check."""
    at = ds.attrs

    def ms(setting: str, wall: str) -> str:
        return f"{at.get(setting, MISSING)} ({num(1e3 * attr(ds, wall), 3)} ms)"

    def times(key: str) -> str:
        return f"{num(attr(ds, f'speedup_recommended_vs_paper{key}'), 3)}x"

    rows = [
        ["recommended default (meets every tolerance)", ms("recommended", "recommended_wall_time_s")],
        ["paper's setting", ms("paper_setting", "paper_wall_time_s")],
        [
            "speed-up of the default over the paper's setting",
            f"{times('')} (modelled cost: {times('_model')})",
        ],
    ]
    if "speedup_recommended_vs_paper_paired" in at:
        rows.append(["the same, timed in interleaved pairs", times("_paired")])
    for key, text in zip(wp.CHECKS, ("(a) final state", "(b) energy drift", "(c) C0'", "(d) arrival time")):
        tol = num(attr(ds, f"tolerance_{key}"), 2)
        rows.append([f"cheapest setting meeting {text} ≤ {tol}", str(at.get(f"cheapest_{key}", MISSING))])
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


def _line(ax: plt.Axes, y: float, text: str, style: dict, x: float, **where: object) -> None:
    """A horizontal line at ``y`` with its label at ``x`` (axes fraction)."""
    ax.axhline(y, **style)
    ax.text(x, y, text, transform=ax.get_yaxis_transform(), **where)


def _panel(ax: plt.Axes, ds: xr.Dataset, chk: str) -> None:
    wall = ds["wall_time_s"].values
    integ = ds["integrator"].values
    for name in INTEGRATORS:
        sel = integ == name
        if not sel.any():
            continue
        st = STYLE[name]
        kw = {"color": st["color"], "marker": st["marker"]}
        ax.plot(
            wall[sel], _clip(ds[f"error_{chk}"].values[sel]), "-", **kw, ms=4.5, lw=1.3, label=st["label"]
        )
        if chk == "energy" and np.isfinite(ds["error_energy_long"].values[sel]).any():
            ax.plot(
                wall[sel], _clip(ds["error_energy_long"].values[sel]), "--", **kw, mfc="none", ms=5, lw=1.0
            )
    tol = ds.attrs[f"tolerance_{chk}"]
    _line(
        ax,
        tol,
        f"tolerance {tol:g}",
        {"color": "k", "ls": "--", "lw": 0.9},
        0.99,
        ha="right",
        va="bottom",
        fontsize=8,
    )
    floor, grey = max(float(ds[f"floor_{chk}"]), FLOOR), {"color": "0.6", "ls": ":", "lw": 1.0}
    _line(ax, floor, "reference floor", grey, 0.01, ha="left", va="top", fontsize=7, color="0.4")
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


def _mark(ax: plt.Axes, x: float, y: float, text: str, marker: dict, offset: tuple, **kw: object) -> None:
    """One marked setting: its marker and its note, ``offset`` points away."""
    ax.plot(x, y, ls="", **marker, zorder=5)
    arrow = {"arrowstyle": "-", "lw": 0.6, **({"color": kw["color"]} if "color" in kw else {})}
    ax.annotate(
        text,
        (x, y),
        xytext=offset,
        textcoords="offset points",
        fontsize=7.5,
        bbox=BOX,
        arrowprops=arrow,
        **kw,
    )


def _marks(ax: plt.Axes, ds: xr.Dataset, chk: str) -> None:
    """The paper's setting (star), the recommended default (ring) and, where it differs, the setting
    the figures use (square, from paper.yaml), with what each buys and costs; in (b) the marks sit
    at the decisive error (the worst run)."""
    wall = ds["wall_time_s"].values
    ip = wp.paper_index(ds)
    y = _clip(_error(ds, chk))
    star = {"marker": "*", "ms": 16, "mfc": "gold", "mec": "k"}
    note = f"paper: gear4, dt = 1e-4\n{wall[ip]:.2g} s, error {y[ip]:.1e}"
    _mark(ax, wall[ip], y[ip], note, star, (-12, 16), ha="right")
    rec = ds.attrs.get("recommended", "none")
    fig = ds.attrs.get("figures_setting", "none")
    labels = [str(x) for x in ds["setting"].values]
    if rec in labels:
        i = labels.index(rec)
        used = " = paper.yaml's" if fig == rec else ""
        note = (
            f"recommended{used}: {ds.attrs['recommended_integrator']}, dt_natural = "
            f"{ds.attrs['recommended_dt_natural']:.3g}\n{wall[i] * 1e3:.2g} ms, error {y[i]:.1e}, "
            f"{_speedup(ds):.0f}x faster than the paper's"
        )
        ring = {"marker": "o", "ms": 15, "mfc": "none", "mec": "k", "mew": 1.6}
        _mark(ax, wall[i], y[i], note, ring, (14, -34))
    if fig in labels and fig != rec:
        i = labels.index(fig)
        note = f"used by the figures (paper.yaml): {fig}\n{wall[i] * 1e3:.2g} ms, error {y[i]:.1e}"
        square = {"marker": "s", "ms": 14, "mfc": "none", "mec": "m", "mew": 1.6}
        _mark(ax, wall[i], y[i], note, square, (14, 22), color="m")


def _speedup(ds: xr.Dataset) -> float:
    """The headline speed-up: from the interleaved pair timings where they were made."""
    at = ds.attrs
    return float(at.get("speedup_recommended_vs_paper_paired", at["speedup_recommended_vs_paper"]))


def plot(derived: xr.Dataset, stem_path: Path) -> list[Path]:
    """Draw the four panels; write <stem>.png, <stem>.pdf and the table <stem>.md."""
    fig, axes = plt.subplots(2, 2, figsize=(12.5, 9.5), constrained_layout=True)
    for ax, chk in zip(axes.ravel(), wp.CHECKS):
        _panel(ax, derived, chk)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    at = derived.attrs
    cases = [wp.case_short(str(c)) for c in derived.coords.get("long_case", xr.DataArray([])).values]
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
        + (" (= paper.yaml's)" if at.get("figures_setting") == at.get("recommended") else ""),
    ]
    if at.get("figures_setting", "none") not in ("none", at.get("recommended")):
        handles.append(plt.Line2D([], [], ls="", marker="s", ms=10, mfc="none", mec="m", mew=1.5))
        labels.append("the setting the figures use (paper.yaml)")
    fig.legend(handles, labels, loc="outside lower center", ncol=3, fontsize=8.5, frameon=False)
    fig.suptitle(
        f"Work-precision: {at['strikers']} touching strikers on {at['grains']} grains "
        "(m = 1, P = 10, 2R = 1, v0 = 1), errors against DOP853 at rtol 1e-13",
        fontsize=12,
    )
    stem_path = Path(stem_path)
    out = save_figure(fig, stem_path, dpi=130)
    table_path = atomic.write_text(stem_path.with_suffix(".md"), markdown_table(derived))
    return [*out, table_path]
