"""Work-precision figure: error against run time, one line per integrator, panels (a)-(d).

Drawing only: every number comes from the derived dataset of ``pipeline.analysis.work_precision``; the
markdown table beside the figure is that module's ``markdown_table`` of the same dataset.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from pipeline.analysis.work_precision import CHECKS, INTEGRATOR_ORDER, case_short, markdown_table, paper_index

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
    for name in INTEGRATOR_ORDER:
        sel = integ == name
        if not sel.any():
            continue
        st = STYLE[name]
        ax.plot(wall[sel], _clip(ds[f"error_{chk}"].values[sel]), "-", color=st["color"], marker=st["marker"],
                ms=4.5, lw=1.3, label=st["label"])
        if chk == "energy" and np.isfinite(ds["error_energy_long"].values[sel]).any():
            ax.plot(wall[sel], _clip(ds["error_energy_long"].values[sel]), "--", color=st["color"],
                    marker=st["marker"], mfc="none", ms=5, lw=1.0)
    tol = ds.attrs[f"tolerance_{chk}"]
    ax.axhline(tol, color="k", ls="--", lw=0.9)
    ax.text(0.99, tol, f"tolerance {tol:g}", transform=ax.get_yaxis_transform(), ha="right", va="bottom",
            fontsize=8)
    floor = float(ds[f"floor_{chk}"])
    ax.axhline(max(floor, FLOOR), color="0.6", ls=":", lw=1.0)
    ax.text(0.01, max(floor, FLOOR), "reference floor", transform=ax.get_yaxis_transform(), ha="left",
            va="top", fontsize=7, color="0.4")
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
    ip = paper_index(ds)
    y = _clip(_error(ds, chk))
    ax.plot(wall[ip], y[ip], "*", ms=16, mfc="gold", mec="k", zorder=5)
    ax.annotate(f"paper: gear4, dt = 1e-4\n{wall[ip]:.2g} s, error {y[ip]:.1e}", (wall[ip], y[ip]),
                xytext=(-12, 16), textcoords="offset points", ha="right", fontsize=7.5, bbox=BOX,
                arrowprops={"arrowstyle": "-", "lw": 0.6})
    rec = ds.attrs.get("recommended", "none")
    fig = ds.attrs.get("figures_setting", "none")
    labels = [str(x) for x in ds["setting"].values]
    if rec in labels:
        i = labels.index(rec)
        used = " = paper.yaml's" if fig == rec else ""
        ax.plot(wall[i], y[i], "o", ms=15, mfc="none", mec="k", mew=1.6, zorder=5)
        ax.annotate(f"recommended{used}: {ds.attrs['recommended_integrator']}, dt_natural = "
                    f"{ds.attrs['recommended_dt_natural']:.3g}\n{wall[i] * 1e3:.2g} ms, error {y[i]:.1e}, "
                    f"{_speedup(ds):.0f}x faster than the paper's",
                    (wall[i], y[i]), xytext=(14, -34), textcoords="offset points", fontsize=7.5, bbox=BOX,
                    arrowprops={"arrowstyle": "-", "lw": 0.6})
    if fig in labels and fig != rec:
        i = labels.index(fig)
        ax.plot(wall[i], y[i], "s", ms=14, mfc="none", mec="m", mew=1.6, zorder=5)
        ax.annotate(f"used by the figures (paper.yaml): {fig}\n{wall[i] * 1e3:.2g} ms, error {y[i]:.1e}",
                    (wall[i], y[i]), xytext=(14, 22), textcoords="offset points", fontsize=7.5, bbox=BOX,
                    color="m", arrowprops={"arrowstyle": "-", "lw": 0.6, "color": "m"})


def _speedup(ds: xr.Dataset) -> float:
    """The headline speed-up: from the interleaved pair timings when the analysis made them."""
    return float(ds.attrs.get("speedup_recommended_vs_paper_paired", ds.attrs["speedup_recommended_vs_paper"]))


def plot(derived: xr.Dataset, stem_path: Path) -> list[Path]:
    """Draw the four panels; write <stem>.png, <stem>.pdf and the table <stem>.md."""
    fig, axes = plt.subplots(2, 2, figsize=(12.5, 9.5), constrained_layout=True)
    for ax, chk in zip(axes.ravel(), CHECKS):
        _panel(ax, derived, chk)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    cases = [case_short(str(c)) for c in derived["long_case"].values] if "long_case" in derived.coords else []
    handles += [plt.Line2D([], [], ls="--", color="k", marker="o", mfc="none", lw=1.0),
                plt.Line2D([], [], ls="", marker="*", ms=12, mfc="gold", mec="k"),
                plt.Line2D([], [], ls="", marker="o", ms=11, mfc="none", mec="k", mew=1.5)]
    labels += ["(b) dashed, open: worst of the figures' hardest energy runs\n(" + "; ".join(cases)
               + "; Fig. 5 on the finer settings only)",
               "the paper's setting (gear4, dt = 1e-4)",
               "recommended default" + (" (= paper.yaml's)" if derived.attrs.get("figures_setting")
                                        == derived.attrs.get("recommended") else "")]
    fig_setting = derived.attrs.get("figures_setting", "none")
    if fig_setting not in ("none", derived.attrs.get("recommended")):
        handles.append(plt.Line2D([], [], ls="", marker="s", ms=10, mfc="none", mec="m", mew=1.5))
        labels.append("the setting the figures use (paper.yaml)")
    fig.legend(handles, labels, loc="outside lower center", ncol=3, fontsize=8.5, frameon=False)
    at = derived.attrs
    fig.suptitle(f"Work-precision: {at['strikers']} touching strikers on {at['grains']} grains "
                 "(m = 1, P = 10, 2R = 1, v0 = 1), errors against DOP853 at rtol 1e-13", fontsize=12)
    stem_path = Path(stem_path)
    out = [stem_path.with_suffix(".png"), stem_path.with_suffix(".pdf")]
    fig.savefig(out[0], dpi=130)
    fig.savefig(out[1])
    plt.close(fig)
    table = stem_path.with_suffix(".md")
    table.write_text(markdown_table(derived), encoding="utf-8")
    return [*out, table]
