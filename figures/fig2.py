"""Fig. 2: C0'(3/2) against the number of colliding spheres, one point per generated soliton.

Drawing only.  Reads ``c0_prime`` and ``c0_prime_uncertainty`` on (strikers, generation) and
the attrs ``c0_prime_travelling_wave``, ``max_settle_to_gap``, ``fit_window``.  Points of the
same generation q are joined across k; the dashed line is the single solitary wave carrying
all of one striker's energy (the independent travelling-wave solution).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from pipeline.publish.plotting import save_figure


def plot(derived: xr.Dataset, stem_path: Path) -> list[Path]:
    """Write ``<stem_path>.png`` and ``.pdf``."""
    c = derived["c0_prime"]
    u = derived["c0_prime_uncertainty"]
    ks = derived["strikers"].values
    gens = derived["generation"].values
    cmap = plt.get_cmap("viridis")
    fig, ax = plt.subplots(figsize=(7.8, 4.8))
    for i, q in enumerate(gens):
        y = c.sel(generation=q).values
        e = u.sel(generation=q).values
        ok = np.isfinite(y)
        if not ok.any():
            continue
        col = cmap(i / max(1, len(gens) - 1))
        ax.plot(ks[ok], y[ok], "-", color=col, lw=0.8, alpha=0.6)
        ax.errorbar(ks[ok], y[ok], yerr=e[ok], fmt="o", ms=4.5, color=col, capsize=3, label=f"q = {q}")
    ref = derived.attrs["c0_prime_travelling_wave"]
    ax.axhline(ref, color="C3", ls="--", lw=1, label=f"one solitary wave with all\nof one ball's energy ({ref:.4f})")
    ax.set_xlim(0.5, ks.max() + 0.5)
    ax.set_xticks(ks)
    ax.set_xlabel("number of colliding spheres k")
    ax.set_ylabel(r"$C_0'(3/2) = c\,/\,[(P/m)^{2/5} v_0^{1/5}]$")
    ax.legend(title="generation q (kq)", fontsize=7.5, title_fontsize=8, loc="center left",
              bbox_to_anchor=(1.02, 0.5), frameon=False)
    ax.set_title(f"speeds fitted over the last {derived.attrs['fit_window']} contacts of each soliton's track\n"
                 f"error bars (fit error and window-to-window change) at most {np.nanmax(u.values):.0e}",
                 fontsize=8)
    fig.tight_layout()
    return save_figure(fig, stem_path)
