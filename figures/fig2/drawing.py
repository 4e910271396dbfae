"""fig2: ``plot`` and ``numbers`` (see the package's docstring)."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from pipeline.publish.plotting import save_figure
from pipeline.publish.text import MISSING, PAREN_NOTE, attr, finite, num, paren, table, value, yes_no


def numbers(ds: xr.Dataset) -> list[str]:
    """The table C0'(k, q) and the checks of the settling and the hierarchy."""
    qs = [int(q) for q in ds["generation"].values]
    rows = []
    for k in ds["strikers"].values:
        row = [f"k = {int(k)}"]
        for q in qs:
            v = value(ds, "c0_prime", strikers=k, generation=q)
            row.append(
                paren(v, value(ds, "c0_prime_uncertainty", strikers=k, generation=q))
                if q <= k and finite(v)
                else ""
            )
        rows.append(row)
    return [
        *table(["C0'(3/2)", *(f"q = {q}" for q in qs)], rows),
        "",
        PAREN_NOTE + f" Speeds fitted over the last {int(ds.attrs.get('fit_window', 0)) or MISSING} contacts "
        "of each track; uncertainty = sqrt(fit error² + settle²).",
        "",
        *table(
            ["check", "value"],
            [
                ["speeds settled (max settle/gap ≤ limit)", yes_no(ds.attrs.get("settled"))],
                [
                    "max settle / gap to the neighbouring level",
                    f"{num(attr(ds, 'max_settle_to_gap'), 3)} (limit {num(attr(ds, 'settle_to_gap_limit'), 2)})",
                ],
                ["max abs settle of C0'", num(attr(ds, "max_abs_settle"), 2)],
                ["hierarchy ordered (earlier generated faster)", yes_no(ds.attrs.get("hierarchy_ordered"))],
                [
                    "C0' of one wave with all of one striker's energy",
                    num(attr(ds, "c0_prime_travelling_wave"), 6),
                ],
                ["chain", f"{int(ds['grains'].values[0])} grains" if "grains" in ds else MISSING],
            ],
            align="lr",
        ),
    ]


# ------------------------------------------------------------------------------ plot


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
    ax.axhline(
        ref, color="C3", ls="--", lw=1, label=f"one solitary wave with all\nof one ball's energy ({ref:.4f})"
    )
    ax.set_xlim(0.5, ks.max() + 0.5)
    ax.set_xticks(ks)
    ax.set_xlabel("number of colliding spheres k")
    ax.set_ylabel(r"$C_0'(3/2) = c\,/\,[(P/m)^{2/5} v_0^{1/5}]$")
    ax.legend(
        title="generation q (kq)",
        fontsize=7.5,
        title_fontsize=8,
        loc="center left",
        bbox_to_anchor=(1.02, 0.5),
        frameon=False,
    )
    ax.set_title(
        f"speeds fitted over the last {derived.attrs['fit_window']} contacts of each soliton's track\n"
        f"error bars (fit error and window-to-window change) at most {np.nanmax(u.values):.0e}",
        fontsize=8,
    )
    fig.tight_layout()
    return save_figure(fig, stem_path)
