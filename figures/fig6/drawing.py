"""Fig. 6 drawn, and its numbers on the page.

Units: m = 1, P = 10, grain diameter 2R = 1; time in the resulting unit; frequencies in cycles per
time unit; grains counted from 0 at the struck end (the paper counts from 1, so its grains 21 and
22 are our 20 and 21).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from pipeline.publish.plotting import TIME_LABEL, save_figure
from pipeline.publish.text import MISSING, fixed, index, num, pm, table, value


def numbers(ds: xr.Dataset) -> list[str]:
    """f, c, lambda, the steady window and the KE peak to peak; then the KE and the two fastest
    grains at a, b, c."""
    top = ds["profile_top2_grains"] if "profile_top2_grains" in ds else None
    cycles = []
    for c in ds["cycle"].values:
        pair = [int(x) for x in top.sel(cycle=c).values] if top is not None else []
        cycles.append(
            [
                str(c),
                fixed(value(ds, "cycle_time", cycle=c), 4),
                fixed(value(ds, "cycle_kinetic_energy", cycle=c), 6),
                f"{pair[0]}, {pair[1]} (paper: {pair[0] + 1}, {pair[1] + 1})" if len(pair) == 2 else MISSING,
                num(value(ds, "profile_top2_fraction", cycle=c), 3),
            ]
        )
    summary = [
        [
            "KE oscillation frequency f (cycles/time)",
            pm(value(ds, "ke_frequency"), value(ds, "ke_frequency_uncertainty")),
        ],
        [
            "soliton speed c (diam./time)",
            pm(value(ds, "soliton_speed"), value(ds, "soliton_speed_uncertainty")),
        ],
        [
            "wavelength λ = c / f (diameters; paper: 1)",
            pm(value(ds, "wavelength"), value(ds, "wavelength_uncertainty")),
        ],
        [
            "steady window",
            f"t = {fixed(value(ds, 'window_start'), 2)} – {fixed(value(ds, 'window_end'), 2)} "
            f"(contacts {index(value(ds, 'window_start_contact'))} – "
            f"{index(value(ds, 'window_end_contact'))})",
        ],
        [
            "KE peak to peak (exact solitary wave)",
            f"{num(value(ds, 'ke_peak_to_peak'), 4)} ({num(value(ds, 'travelling_wave_ke_peak_to_peak'), 4)})",
        ],
    ]
    return [
        *table(["quantity", "measured"], summary, align="lr"),
        "",
        *table(
            [
                "point",
                "time",
                "kinetic energy",
                "two fastest grains (ours, from 0)",
                "their share of the positive velocity",
            ],
            cycles,
        ),
        "",
        'a and c: KE maxima, b: the minimum between them, of one steady cycle. The paper: "two consecutive '
        'spheres indexed as 21 and 22 have most of the positive velocity"; we count grains from 0.',
    ]


# ------------------------------------------------------------------------------ drawing

ENERGY = "kinetic energy  (m = 1, 2R = 1)"
COLORS = {"a": "tab:red", "b": "tab:blue", "c": "tab:green"}
MARKERS = {"a": "o", "b": "s", "c": "^"}
NAMES = {"a": "KE max", "b": "KE min", "c": "KE max"}


def _panel_a(ax: plt.Axes, d: xr.Dataset) -> None:
    t, ke = d["time"].values, d["kinetic_energy"].values
    ax.plot(t, ke, color="k", lw=0.5)
    ax.axvspan(
        float(d["window_start"]),
        float(d["window_end"]),
        color="0.9",
        zorder=0,
        label="steady window (spectrum)",
    )
    f, df = float(d["ke_frequency"]), float(d["ke_frequency_uncertainty"])
    c, dc = float(d["soliton_speed"]), float(d["soliton_speed_uncertainty"])
    lam, dlam = float(d["wavelength"]), float(d["wavelength_uncertainty"])
    ax.text(
        0.97,
        0.42,
        f"f = {f:.6f} ± {df:.1g}\nc = {c:.6f} ± {dc:.1g}\nλ = c / f = {lam:.6f} ± {dlam:.1g} diameters",
        transform=ax.transAxes,
        ha="right",
        va="top",
        fontsize=8,
        bbox={"fc": "white", "ec": "0.7"},
    )
    tb, kmax = float(d["cycle_time"][1]), float(d["cycle_kinetic_energy"].max())
    ax.annotate(
        "inset",
        (tb, kmax),
        xytext=(tb, kmax + 0.04),
        ha="center",
        fontsize=8,
        arrowprops={"arrowstyle": "->", "lw": 0.8},
    )
    ax.set_xlabel(TIME_LABEL)
    ax.set_ylabel(ENERGY)
    ax.set_xlim(0, t[-1])
    ax.legend(loc="lower right", fontsize=8, frameon=False)
    _inset(ax, d)


def _inset(ax: plt.Axes, d: xr.Dataset) -> None:
    tc, kc = d["cycle_time"].values, d["cycle_kinetic_energy"].values
    period = 1.0 / float(d["ke_frequency"])
    t, ke = d["time"].values, d["kinetic_energy"].values
    m = (t >= tc[0] - 0.25 * period) & (t <= tc[-1] + 0.25 * period)
    ins = ax.inset_axes([0.42, 0.55, 0.55, 0.4])
    ins.plot(t[m], ke[m], color="k", lw=1)
    for lab, tt, kk in zip(d["cycle"].values, tc, kc):
        ins.plot(tt, kk, MARKERS[lab], color=COLORS[lab], ms=6)
        ins.annotate(
            lab,
            (tt, kk),
            xytext=(0, 6 if lab != "b" else -12),
            textcoords="offset points",
            ha="center",
            fontsize=9,
            color=COLORS[lab],
            fontweight="bold",
        )
    ins.set_title("one steady cycle", fontsize=8)
    ins.tick_params(labelsize=7)
    ins.set_xlabel("t", fontsize=7, labelpad=1)
    ins.set_ylabel("KE", fontsize=7, labelpad=1)
    lo, hi = kc.min(), kc.max()
    ins.set_ylim(lo - 0.25 * (hi - lo), hi + 0.3 * (hi - lo))


def _panel_b(ax: plt.Axes, d: xr.Dataset) -> None:
    g = d["grain"].values
    prof = d["velocity_profile"].values
    share = d["profile_top2_fraction"].values
    for i, lab in enumerate(d["cycle"].values):
        t = float(d["cycle_time"][i])
        ax.plot(
            g,
            prof[i],
            marker=MARKERS[lab],
            color=COLORS[lab],
            lw=1,
            ms=5,
            label=f"{lab}: t = {t:.3f} ({NAMES[lab]}); two fastest grains carry {100 * share[i]:.0f}%",
        )
    peak = int(np.argmax(prof.max(axis=0)))
    ax.set_xlim(g[peak] - 7.5, g[peak] + 7.5)
    ax.axhline(0, color="0.6", lw=0.5)
    ax.set_xlabel("grain index  (0 = struck end; paper's index = ours + 1)")
    ax.set_ylabel("grain velocity  (2R per time unit)")
    ax.legend(fontsize=7, loc="upper left", frameon=False)
    ax.set_ylim(prof.min() - 0.05, prof.max() * 1.3)


def plot(derived: xr.Dataset, stem_path: Path) -> list[Path]:
    """Write ``<stem_path>.png`` and ``.pdf``; returns their paths."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.3), gridspec_kw={"width_ratios": [1.25, 1]})
    _panel_a(a, derived)
    _panel_b(b, derived)
    for ax, letter in ((a, "(a)"), (b, "(b)")):
        ax.text(-0.1, 1.02, letter, transform=ax.transAxes, fontsize=12, fontweight="bold", va="bottom")
    fig.suptitle("Fig. 6: one soliton (one striker, v0 = 1); KE oscillates at f = c / λ", fontsize=10)
    fig.tight_layout()
    return save_figure(fig, stem_path)
