"""hierarchy200: ``plot`` (see the package's docstring)."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from pipeline.publish.plotting import save_figure


def plot(derived: xr.Dataset, stem_path: Path) -> list[Path]:
    """Write ``<stem_path>.png`` and ``.pdf``."""
    fig, (ax_a, ax_b) = plt.subplots(1, 2, figsize=(10, 4))
    k = derived["strikers"].values
    for q in derived["generation"].values:
        ax_a.plot(k, derived["c0_prime"].sel(generation=q).values, "o", ms=3, color="C0")
        ax_a.plot(k, derived["eq3_c0"].sel(generation=q).values, "s", ms=3, color="C1")
    ax_a.axhline(float(derived["c0_travelling_wave"]), color="C1", ls="--", lw=0.8)
    ax_a.plot([], [], "o", color="C0", label="C0' (Eq. 5)")
    ax_a.plot([], [], "s", color="C1", label="C0 (Eq. 3), each soliton")
    ax_a.legend(fontsize=8)
    ax_a.set_xlabel("number of colliding spheres k")
    ax_a.set_ylabel("coefficient")
    ax_b.semilogy(
        k, np.maximum(derived["extra_track_ratio"].values, 1e-4), "o-", label="(k+1)-th / k-th track"
    )
    ax_b.plot(k, derived["primary_step_ratio"].values, "s-", label="smallest primary step")
    ax_b.set_xlabel("k")
    ax_b.set_ylabel("strength ratio")
    ax_b.legend(fontsize=8)
    fig.tight_layout()
    return save_figure(fig, stem_path)
