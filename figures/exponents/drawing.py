"""The exponents figure drawn, and its numbers on the page.

(a) speed of the leading soliton c vs impact velocity v0, log-log, one series per force exponent
    n, with the fitted power law and its slope in the legend; the paper's method (gear4,
    dt = 1e-4) overlaid for n = 3/2.
(b) c vs P/m from the force-constant sweep (m = 1) and the mass sweep (P = 10), v0 = 1.
(c) |fitted exponent - law| of every fit against its fit standard error and the tolerance of
    the check; the exponent change a wrong n would make is marked for scale.

Units: speeds and v0 in grain diameters per time unit, P/m in the paper's units (m = 1, P = 10,
2R = 1); exponents are dimensionless.
"""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from pipeline.publish.plotting import save_figure
from pipeline.publish.text import fixed, num, table, value


def _law_cells(ds: xr.Dataset, table: str, f: object) -> list[str]:
    """Fitted exponent ± standard error, the law's exponent and the tolerance of fit row ``f``
    (``table``: "" for dim ``fit``, "_two" for ``fit_two``)."""
    at = {f"fit{table}": f}
    e = f"exponent{table}"
    return [
        f"{fixed(value(ds, e, **at), 10)} ± {num(value(ds, f'{e}_se', **at), 1)}",
        fixed(value(ds, f"{e}_expected", **at), 10),
        num(value(ds, f"{e}_tolerance", **at), 2),
    ]


def numbers(ds: xr.Dataset) -> list[str]:
    """Every fitted law against the paper's, C0'(n), the largest energy drift and the exponents
    of both solitons of two touching strikers."""
    rows = [
        [
            str(ds["fit_variable"].sel(fit=f).values),
            f"{value(ds, 'fit_n', fit=f):g}",
            str(ds["fit_method"].sel(fit=f).values),
            *_law_cells(ds, "", f),
            str(int(value(ds, "fit_points", fit=f))),
        ]
        for f in ds["fit"].values
    ]
    c0 = ", ".join(f"n = {float(n):g}: {fixed(value(ds, 'C0_prime', n=n), 6)}" for n in ds["n"].values)
    lines = [
        *table(
            ["swept", "n", "method", "fitted exponent p of c ~ x^p", "the law's p", "tolerance", "runs"],
            rows,
            align="lrlrrrr",
        ),
        "",
        f"C0'(n) at v0 = 1 from the fitted laws: {c0}. Largest energy drift of all runs: "
        f"{num(value(ds, 'energy_drift_max'), 2)}.",
    ]
    if "fit_two" not in ds.coords or not ds.sizes.get("fit_two"):
        return lines
    two = [
        [str(f), str(ds["fit_two_method"].sel(fit_two=f).values), *_law_cells(ds, "_two", f)]
        for f in ds["fit_two"].values
    ]
    return [
        *lines,
        "",
        "Two touching strikers, both solitons (21 first generated, 22 second):",
        "",
        *table(["fit", "method", "fitted exponent", "the one-striker law", "tolerance"], two, align="llrrr"),
    ]


# ------------------------------------------------------------------------------ drawing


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


def _law_line(ax: plt.Axes, row: xr.Dataset, x: np.ndarray, **style: object) -> None:
    """The fitted power law of fit row ``row`` over the range of ``x`` (50 points, log-spaced)."""
    fine = np.geomspace(x.min(), x.max(), 50)
    ax.plot(fine, float(row.fit_prefactor) * fine ** float(row.exponent), "-", lw=1, **style)


def _log_log(ax: plt.Axes, xlabel: str, title: str) -> None:
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("leading-soliton speed $c$ (grain diameters / time unit)")
    ax.set_title(title, loc="left")


def _panel_v0(ax: plt.Axes, d: xr.Dataset) -> None:
    v0 = d.v0.values
    for i, n in enumerate(d.n.values):
        row = _row(d, f"v0_n{n:g}")
        _law_line(ax, row, v0[np.isfinite(d.speed_v0.sel(n=n).values)], color=COLOURS[i])
        label = f"n = {_frac(n)}: {_slope_text(row)}"
        ax.plot(v0, d.speed_v0.sel(n=n), "o", color=COLOURS[i], ms=5, label=label)
    label = f"n = 3/2, gear4 dt = 1e-4 (paper): {_slope_text(_row(d, 'v0_n1.5_gear4'))}"
    ax.plot(d.v0_paper, d.speed_paper, "s", mfc="none", mec="k", ms=9, label=label)
    _log_log(
        ax,
        "impact velocity $v_0$ (grain diameters / time unit)",
        "(a)  $c \\propto v_0^{(n-1)/(n+1)}$   (P = 10, m = 1)",
    )
    ax.legend(fontsize=6.5, loc="lower right", title="fitted slope p of ln c vs ln $v_0$", title_fontsize=7)
    ax.grid(True, which="major", alpha=0.3)


def _panel_stiffness(ax: plt.Axes, d: xr.Dataset) -> None:
    p_row, m_row = _row(d, "P_n1.5"), _row(d, "mass_n1.5")
    x_p = d.P.values  # m = 1
    x_m = 10.0 / d.mass.values  # P = 10 (paper value of the mass sweep)
    _law_line(ax, p_row, np.concatenate([x_p, x_m]), color="k", label="fit to the P sweep")
    ax.plot(x_p, d.speed_P, "o", color=COLOURS[0], ms=6, label=f"P sweep (m = 1): {_slope_text(p_row)}")
    label = f"m sweep (P = 10), c ~ m^p: {_slope_text(m_row)}"
    ax.plot(x_m, d.speed_mass, "D", mfc="none", mec=COLOURS[3], ms=8, label=label)
    _log_log(ax, "$P/m$ (paper units: m = 1, 2R = 1)", "(b)  $c \\propto (P/m)^{2/5}$   (n = 3/2, $v_0$ = 1)")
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
