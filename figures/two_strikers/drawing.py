"""two_strikers: ``plot`` (see the package's docstring)."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import xarray as xr

from pipeline.publish.plotting import save_figure


def plot(derived: xr.Dataset, stem_path: Path) -> list[Path]:
    """Write ``<stem_path>.png`` and ``.pdf``."""
    j = derived["contact"].values
    fig, (ax_a, ax_b) = plt.subplots(1, 2, figsize=(10, 4))
    for g in derived["gap"].values:
        ax_a.plot(j, derived["separation"].sel(gap=g).values, label=f"Δx12 = {g:g}")
        for t, ls in ((1, "-"), (2, "--"), (3, ":")):
            ax_b.semilogy(
                j, derived["peak_amplitude"].sel(gap=g, track=t).values, ls, lw=1, label=f"{g:g}/{t}"
            )
    ax_a.set_xlabel("contact of soliton 2")
    ax_a.set_ylabel("distance to soliton 1 (grain diameters)")
    ax_a.legend(fontsize=8)
    ax_b.set_xlabel("contact j")
    ax_b.set_ylabel("peak compression (grain diameters)")
    ax_b.legend(title="Δx12 / track", fontsize=7, ncol=3)
    fig.tight_layout()
    return save_figure(fig, stem_path)
