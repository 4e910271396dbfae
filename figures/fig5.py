"""Fig. 5: C0' of the two solitons of two strikers against the initial gap Delta x12.

Drawing only.  Reads ``c0_prime`` and ``c0_prime_uncertainty`` (gap, generation),
``c0_prime_single`` (one-ball value from the single-striker run), ``reach_gap`` and the attrs
``reach_tolerance`` and ``c0_prime_travelling_wave``.  Upper curve: first generated soliton
(21); lower: second (22).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from pipeline.publish.plotting import save_figure


def plot(derived: xr.Dataset, stem_path: Path) -> list[Path]:
    """Write ``<stem_path>.png`` and ``.pdf``."""
    g = derived["gap"].values
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    for q, mk, name in ((1, "o", "first generated soliton (21)"), (2, "s", "second generated soliton (22)")):
        y = derived["c0_prime"].sel(generation=q).values
        e = derived["c0_prime_uncertainty"].sel(generation=q).values
        ax.errorbar(g, y, yerr=e, fmt=mk + "-", ms=4, lw=1, capsize=2, color=f"C{q - 1}", label=name)
    c11 = float(derived["c0_prime_single"])
    tol = derived.attrs["reach_tolerance"]
    ax.axhline(c11, color="k", lw=1, label=f"one-ball collision (11): {c11:.4f}")
    ax.axhspan(c11 * (1 - tol), c11 * (1 + tol), color="k", alpha=0.12, lw=0,
               label=f"within {tol * 100:g} % of the one-ball value")
    tw = derived.attrs["c0_prime_travelling_wave"]
    ax.axhline(tw, color="C3", ls=":", lw=1, label=f"solitary wave with all the energy: {tw:.4f}")
    reach = float(derived["reach_gap"])
    if np.isfinite(reach):
        ax.axvline(reach, color="0.4", ls="--", lw=0.8)
        ax.text(reach + 0.02, ax.get_ylim()[0] + 0.1 * np.ptp(ax.get_ylim()),
                f"both within {tol * 100:g} %\nfrom $\\Delta x_{{12}}$ = {reach:.2f}", fontsize=8, color="0.3")
    ax.set_xlabel(r"initial gap $\Delta x_{12}(t=0)$ (grain diameters)")
    ax.set_ylabel(r"$C_0'(3/2) = c\,/\,[(P/m)^{2/5} v_0^{1/5}]$")
    ax.set_xlim(g.min() - 0.03, g.max() + 0.03)
    ax.legend(fontsize=7.5, loc="upper right")
    ax.set_title(f"two strikers, $v_{{01}} = v_{{02}} = 1$, {derived.attrs.get('grains', '')} grains; "
                 f"error bars < {np.nanmax(derived['c0_prime_uncertainty'].values):.0e}", fontsize=9)
    fig.tight_layout()
    return save_figure(fig, stem_path)
