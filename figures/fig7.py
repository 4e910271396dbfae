"""Fig. 7: beats of the kinetic energy when two solitons propagate, initial gap Delta x12 = 0, 0.1,
0.2, 0.3 (rows a-d).  Left: KE against time with the Hilbert envelope of its oscillation in the
steady window; right: the KE spectrum there, with the two lines and the speeds c1, c2 of the
solitons (expected at f = c / lambda, lambda = 1 grain diameter).  Drawing only: every number
comes from the derived dataset of ``pipeline.analysis.spectra.analyse_fig7``.

Units: m = 1, P = 10, grain diameter 2R = 1; time in the resulting unit.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import xarray as xr

from pipeline.publish.plotting import TIME_LABEL, save_figure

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
    ax.text(0.045, 0.97, f"Δx12 = {float(d['gap'][i]):.1f}:  beat {fb:.5f} ± {dfb:.0e} "
            f"(period {float(d['beat_period'][i]):.2f}),  f1 − f2 = {dl:.5f}",
            transform=ax.transAxes, va="top", fontsize=8, bbox={"fc": "white", "ec": "none", "alpha": 0.8})
    ax.set_ylabel(ENERGY, fontsize=8)


def _spectrum(ax: plt.Axes, d: xr.Dataset, i: int) -> None:
    f = d["frequency"].values
    ax.plot(f, d["ke_spectrum"].values[i], color="k", lw=0.8)
    for k, color in ((0, "tab:blue"), (1, "tab:orange")):
        ax.axvline(float(d["soliton_speed"][i, k]), color=color, ls="--", lw=0.8,
                   label=f"c{k + 1} = {float(d['soliton_speed'][i, k]):.4f}")
        fl = float(d["line_frequency"][i, k])
        ax.plot(fl, float(d["line_amplitude"][i, k]), "v", color=color, ms=5,
                label=f"f{k + 1} = {fl:.4f}")
    ax.legend(fontsize=6, loc="upper left", frameon=False, ncol=1)
    ax.set_ylabel("KE spectrum", fontsize=8)
    ax.set_ylim(0, 1.35 * float(d["ke_spectrum"].values[i].max()))
    ax.tick_params(labelsize=7)


def plot(derived: xr.Dataset, stem_path: Path) -> list[Path]:
    """Write ``<stem_path>.png`` and ``.pdf``; returns their paths."""
    n = derived.sizes["member"]
    fig, axes = plt.subplots(n, 2, figsize=(11, 2.1 * n + 0.6), sharex="col",
                             gridspec_kw={"width_ratios": [3.3, 1]}, squeeze=False)
    for i in range(n):
        _trace(axes[i, 0], derived, i)
        _spectrum(axes[i, 1], derived, i)
        axes[i, 0].text(0.006, 0.97, f"({LETTERS[i]})", transform=axes[i, 0].transAxes,
                        fontsize=11, fontweight="bold", va="top")
    axes[0, 0].legend(loc="upper right", fontsize=7, frameon=False)
    axes[-1, 0].set_xlabel(TIME_LABEL)
    axes[-1, 1].set_xlabel("frequency (cycles per time unit)\n(dashed: c / λ, λ = 1 diameter)", fontsize=8)
    fig.suptitle("Fig. 7: beats of the kinetic energy, two strikers (v01 = v02 = 1), 200 grains", fontsize=10)
    fig.tight_layout()
    return save_figure(fig, stem_path)
