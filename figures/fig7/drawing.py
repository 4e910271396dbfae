"""fig7: ``plot`` and ``numbers`` (see the package's docstring)."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import xarray as xr

from pipeline.publish.fields import panel_letters
from pipeline.publish.plotting import TIME_LABEL, save_figure
from pipeline.publish.text import PAREN_NOTE, fixed, paren, table, value


def numbers(ds: xr.Dataset) -> list[str]:
    """Per gap: the two lines, the beat frequency, f1 - f2, (c1 - c2)/lambda, the beat period and
    the beats in the window."""
    rows = []
    for i in range(ds.sizes["member"]):
        d = ds.isel(member=i)
        rows.append(
            [
                f"{float(d['gap'].values):g}",
                paren(value(d, "line_frequency", line=1), value(d, "line_frequency_uncertainty", line=1), 7),
                paren(value(d, "line_frequency", line=2), value(d, "line_frequency_uncertainty", line=2), 7),
                paren(value(d, "beat_frequency"), value(d, "beat_frequency_uncertainty"), 7),
                paren(value(d, "line_difference"), value(d, "line_difference_uncertainty"), 7),
                paren(
                    value(d, "speed_difference_frequency"),
                    value(d, "speed_difference_frequency_uncertainty"),
                    7,
                ),
                fixed(value(d, "beat_period"), 3),
                fixed(value(d, "beats_in_window"), 1),
            ]
        )
    return [
        *table(
            [
                "Δx12",
                "f1",
                "f2",
                "beat frequency",
                "f1 − f2",
                "(c1 − c2)/λ",
                "beat period",
                "beats in window",
            ],
            rows,
        ),
        "",
        "Frequencies in cycles per time unit: f1, f2 the two lines of the KE spectrum; the beat frequency "
        "from the Hilbert envelope of the KE (independent of the lines); c1, c2 the speeds of the two "
        "solitons from their peak arrival times, λ = 1 grain diameter. " + PAREN_NOTE,
    ]


# ------------------------------------------------------------------------------ plot


ENERGY = "kinetic energy\n(m = 1, 2R = 1)"
LETTERS = "abcdefgh"


def _trace(ax: plt.Axes, d: xr.Dataset, i: int) -> None:
    t = d["time"].values
    ke = d["kinetic_energy"].values[i]
    ax.plot(t, ke, color="k", lw=0.35)
    ax.plot(t, d["ke_envelope_upper"].values[i], color="tab:red", lw=1.0, label="Hilbert envelope")
    ax.plot(t, d["ke_envelope_lower"].values[i], color="tab:red", lw=1.0)
    w0, w1 = float(d["window_start"][i]), float(d["window_end"][i])
    ax.axvspan(w0, w1, color="0.92", zorder=0, label="steady window")
    steady = ke[(t >= w0) & (t <= w1)]
    lo, hi = steady.min(), steady.max()
    ax.set_ylim(lo - 0.6 * (hi - lo), hi + 0.9 * (hi - lo))
    ax.set_xlim(0, t[-1])
    fb, dfb = float(d["beat_frequency"][i]), float(d["beat_frequency_uncertainty"][i])
    dl = float(d["line_difference"][i])
    ax.text(
        0.065,
        0.97,
        f"Δx12 = {float(d['gap'][i]):.1f}:  beat {fb:.5f} ± {dfb:.0e} "
        f"(period {float(d['beat_period'][i]):.2f}),  f1 − f2 = {dl:.5f}",
        transform=ax.transAxes,
        va="top",
        fontsize=8,
        bbox={"fc": "white", "ec": "none", "alpha": 0.8},
    )
    ax.set_ylabel(ENERGY, fontsize=8)


def _spectrum(ax: plt.Axes, d: xr.Dataset, i: int) -> None:
    f = d["frequency"].values
    ax.plot(f, d["ke_spectrum"].values[i], color="k", lw=0.8)
    for k, color in ((0, "tab:blue"), (1, "tab:orange")):
        ax.axvline(
            float(d["soliton_speed"][i, k]),
            color=color,
            ls="--",
            lw=0.8,
            label=f"c{k + 1} = {float(d['soliton_speed'][i, k]):.4f}",
        )
        fl = float(d["line_frequency"][i, k])
        ax.plot(fl, float(d["line_amplitude"][i, k]), "v", color=color, ms=5, label=f"f{k + 1} = {fl:.4f}")
    ax.legend(fontsize=6, loc="upper left", frameon=False, ncol=1)
    ax.set_ylabel("KE amplitude spectrum\n(energy units)", fontsize=8)
    ax.set_ylim(0, 1.35 * float(d["ke_spectrum"].values[i].max()))
    ax.tick_params(labelsize=7)


def plot(derived: xr.Dataset, stem_path: Path) -> list[Path]:
    """Write ``<stem_path>.png`` and ``.pdf``; returns their paths."""
    n = derived.sizes["member"]
    fig, axes = plt.subplots(
        n, 2, figsize=(11, 2.1 * n + 0.6), sharex="col", gridspec_kw={"width_ratios": [3.3, 1]}, squeeze=False
    )
    for i in range(n):
        _trace(axes[i, 0], derived, i)
        _spectrum(axes[i, 1], derived, i)
    panel_letters(axes[:, 0], LETTERS, boxed=True)  # on a white box: the trace reaches the corner
    axes[0, 0].legend(loc="upper right", fontsize=7, frameon=False)
    axes[-1, 0].set_xlabel(TIME_LABEL)
    axes[-1, 1].set_xlabel("frequency (cycles per time unit)\n(dashed: c / λ, λ = 1 diameter)", fontsize=8)
    fig.suptitle("Fig. 7: beats of the kinetic energy, two strikers (v01 = v02 = 1), 200 grains", fontsize=10)
    fig.tight_layout()
    return save_figure(fig, stem_path)
