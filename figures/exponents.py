"""Drawing of the exponent study (figures/exponents.yaml): drawing only, every number comes from
the derived dataset of :func:`pipeline.analysis.exponents.analyse_exponents`.

(a) speed of the leading soliton c vs impact velocity v0, log-log, one series per force exponent
    n, with the fitted power law and its slope in the legend; the paper's method (gear4,
    dt = 1e-4) overlaid for n = 3/2.
(b) c vs P/m from the force-constant sweep (m = 1) and the mass sweep (P = 10), v0 = 1.
(c) |fitted exponent - law| of every fit against its fit standard error and the tolerance of
    the check; the exponent change a wrong n would make is marked for scale.

Units: speeds in grain diameters per time unit, v0 in grain diameters per time unit, P/m in the
paper's units (m = 1, P = 10, 2R = 1).
"""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from pipeline.publish.plotting import save_figure

FLOOR = 1e-17
"""Values below this are drawn at it (|exponent error| exactly 0 in double precision)."""

COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown", "tab:gray")


def _frac(x: float) -> str:
    """A short fraction for a law exponent (1/5, 2/5, -2/5, 3/7...)."""
    return str(Fraction(float(x)).limit_denominator(20))


def _row(derived: xr.Dataset, label: str) -> xr.Dataset:
    return derived.sel(fit=label)


def _slope_text(row: xr.Dataset) -> str:
    p, se, law = float(row.exponent), float(row.exponent_se), float(row.exponent_expected)
    return f"p = {p:.6f} (law {_frac(law)}), p - law = {p - law:.1e} ± {se:.0e}"


def _panel_v0(ax: plt.Axes, d: xr.Dataset) -> None:
    v0 = d.v0.values
    for i, n in enumerate(d.n.values):
        row = _row(d, f"v0_n{n:g}")
        run = v0[np.isfinite(d.speed_v0.sel(n=n).values)]
        fine = np.geomspace(run.min(), run.max(), 50)
        ax.plot(fine, float(row.fit_prefactor) * fine ** float(row.exponent), "-", color=COLOURS[i], lw=1)
        ax.plot(
            v0, d.speed_v0.sel(n=n), "o", color=COLOURS[i], ms=5, label=f"n = {_frac(n)}: {_slope_text(row)}"
        )
    paper = _row(d, "v0_n1.5_gear4")
    ax.plot(
        d.v0_paper,
        d.speed_paper,
        "s",
        mfc="none",
        mec="k",
        ms=9,
        label=f"n = 3/2, gear4 dt = 1e-4 (paper): {_slope_text(paper)}",
    )
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("impact velocity $v_0$ (grain diameters / time unit)")
    ax.set_ylabel("leading-soliton speed $c$ (grain diameters / time unit)")
    ax.set_title("(a)  $c \\propto v_0^{(n-1)/(n+1)}$   (P = 10, m = 1)", loc="left")
    ax.legend(fontsize=6.5, loc="lower right", title="fitted slope p of ln c vs ln $v_0$", title_fontsize=7)
    ax.grid(True, which="major", alpha=0.3)


def _panel_stiffness(ax: plt.Axes, d: xr.Dataset) -> None:
    p_row, m_row = _row(d, "P_n1.5"), _row(d, "mass_n1.5")
    x_p = d.P.values  # m = 1
    x_m = 10.0 / d.mass.values  # P = 10 (paper value of the mass sweep)
    allx = np.concatenate([x_p, x_m])
    fine = np.geomspace(allx.min(), allx.max(), 50)
    ax.plot(
        fine,
        float(p_row.fit_prefactor) * fine ** float(p_row.exponent),
        "-",
        color="k",
        lw=1,
        label="fit to the P sweep",
    )
    ax.plot(x_p, d.speed_P, "o", color=COLOURS[0], ms=6, label=f"P sweep (m = 1): {_slope_text(p_row)}")
    ax.plot(
        x_m,
        d.speed_mass,
        "D",
        mfc="none",
        mec=COLOURS[3],
        ms=8,
        label=f"m sweep (P = 10), c ~ m^p: {_slope_text(m_row)}",
    )
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("$P/m$ (paper units: m = 1, 2R = 1)")
    ax.set_ylabel("leading-soliton speed $c$ (grain diameters / time unit)")
    ax.set_title("(b)  $c \\propto (P/m)^{2/5}$   (n = 3/2, $v_0$ = 1)", loc="left")
    ax.legend(fontsize=6.5, loc="upper left")
    ax.grid(True, which="major", alpha=0.3)


def _panel_check(ax: plt.Axes, d: xr.Dataset) -> None:
    labels = [str(f) for f in d.fit.values]
    x = np.arange(len(labels))
    err = np.abs(d.exponent.values - d.exponent_expected.values)
    ax.semilogy(x, np.maximum(err, FLOOR), "o", color="k", ms=7, label="|p - law|")
    ax.semilogy(
        x,
        np.maximum(d.exponent_se.values, FLOOR),
        "x",
        color="tab:blue",
        ms=7,
        label="fit standard error of p",
    )
    ax.scatter(
        x,
        d.exponent_tolerance.values,
        marker="_",
        s=600,
        color="tab:red",
        lw=2,
        zorder=3,
        label="tolerance: 3 eps / ln(range) + 3 SE",
    )
    ax.axhline(
        float(d.exponent_expected.sel(fit="v0_n2") - d.exponent_expected.sel(fit="v0_n1.5")),
        color="tab:gray",
        ls="--",
        lw=1,
        label="exponent change of a wrong n (2 instead of 3/2)",
    )
    ax.axhline(2.2e-16, color="tab:gray", ls=":", lw=1, label="double-precision rounding (2.2e-16)")
    names = [
        f"{d.fit_variable.values[i]}, n={float(d.fit_n.values[i]):g}"
        + (" gear4" if "gear4" in labels[i] else "")
        for i in range(len(labels))
    ]
    ax.set_xticks(x, names, rotation=35, ha="right", fontsize=7)
    ax.set_ylim(FLOOR / 3, 3.0)
    ax.set_ylabel("exponent error (dimensionless)")
    ax.set_title("(c)  fitted exponent vs law", loc="left")
    ax.legend(fontsize=6.5, loc="upper center", bbox_to_anchor=(0.5, 0.9))
    ax.grid(True, which="major", axis="y", alpha=0.3)


def plot(derived: xr.Dataset, stem_path: Path) -> list[Path]:
    """Write ``<stem_path>.png`` and ``<stem_path>.pdf``; return their paths."""
    fig, axes = plt.subplots(1, 3, figsize=(17, 5.6), gridspec_kw={"width_ratios": [1.25, 1.05, 0.8]})
    _panel_v0(axes[0], derived)
    _panel_stiffness(axes[1], derived)
    _panel_check(axes[2], derived)
    fig.suptitle(
        "Speed exponents of the solitary wave, one striker (paper Eq. 5, 7): "
        "runs at a fixed fraction of A/$v_0$ are scale-invariant, so the slopes match to rounding",
        fontsize=10,
    )
    # fixed margins instead of tight_layout: a layout pass costs a full draw of the log axes
    fig.subplots_adjust(left=0.045, right=0.995, bottom=0.15, top=0.88, wspace=0.2)
    return save_figure(fig, stem_path, dpi=130)
