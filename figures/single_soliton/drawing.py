"""single_soliton: ``plot`` (see the package's docstring)."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from pipeline.publish.plotting import save_figure


def plot(derived: xr.Dataset, stem_path: Path) -> list[Path]:
    """Write ``<stem_path>.png`` and ``.pdf``."""
    fig, (ax_a, ax_b) = plt.subplots(1, 2, figsize=(10, 4))
    s = derived["ke_swing"].values / float(derived["ke_swing_steady"])
    ax_a.semilogy(derived["ke_swing_contact"].values, np.abs(s - 1.0) + 1e-6, "o-", ms=3)
    ax_a.axhline(0.05, color="gray", ls=":")
    ax_a.set_xlim(0, 40)
    ax_a.set_xlabel("soliton's contact")
    ax_a.set_ylabel("|swing / steady swing − 1|")
    A = float(derived["amplitude"])
    ax_b.text(
        0.02,
        0.95,
        f"A = {A:.4f}, half-max width {np.nanmean(derived['width'].values):.3f}",
        transform=ax_b.transAxes,
        va="top",
        fontsize=8,
    )
    ax_b.plot(derived["width"]["compression_time"].values, derived["width"].values, lw=0.8)
    ax_b.axhline(float(np.mean(derived["width_travelling_wave"].values)), color="k", ls="--", lw=0.8)
    ax_b.set_xlabel("time")
    ax_b.set_ylabel("half-maximum width (grain diameters)")
    fig.tight_layout()
    return save_figure(fig, stem_path)
