"""Fig. 1: compression-wave propagation in (time, contact) for two colliding spheres.

Drawing only: a waterfall of the compression (overlap) at contacts 0..48 against time, one
trace per contact offset by its index, with the two soliton ridges labelled 21 and 22.
Reads ``compression`` (compression_time, contact) and ``arrival_time`` (soliton, contact).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from pipeline.publish.plotting import save_figure

HEIGHT = 4.0
"""Height (in contact-index units) of a trace at the largest compression."""


def plot(derived: xr.Dataset, stem_path: Path) -> list[Path]:
    """Write ``<stem_path>.png`` and ``.pdf``."""
    comp = derived["compression"]
    t = derived["compression_time"].values
    contacts = derived["contact"].values
    vmax = float(np.nanmax(comp.values))
    scale = HEIGHT / vmax
    fig, ax = plt.subplots(figsize=(6.4, 5.6))
    for j in contacts[::-1]:  # back to front, each trace hides the ones behind it
        y = np.clip(comp.sel(contact=j).values, 0.0, None) * scale + j
        ax.fill_between(t, j, y, color="white", lw=0, zorder=2 * (contacts.size - j))
        ax.plot(t, y, color="k", lw=0.6, zorder=2 * (contacts.size - j) + 1)
    for s in derived["soliton"].values:
        at = derived["arrival_time"].sel(soliton=s).values
        ok = np.isfinite(at) & (derived["contact"].values <= contacts.max())
        j_lab = int(contacts.max() * 0.75)
        if ok[j_lab]:
            ax.annotate(str(s), xy=(at[j_lab], j_lab + HEIGHT * 0.8), xytext=(at[j_lab] - 3.5, j_lab + 7),
                        arrowprops={"arrowstyle": "->", "lw": 0.8}, fontsize=11, zorder=500)
    bar = HEIGHT * 0.1 / vmax  # 0.1 grain diameter of compression
    x0, y0 = t[0] + 0.06 * (t[-1] - t[0]), contacts.max() - 4
    ax.plot([x0, x0], [y0, y0 + bar], color="C3", lw=3, solid_capstyle="butt", zorder=600)
    ax.text(x0 + 0.4, y0 + bar / 2, "compression 0.1\n(grain diameters)", color="C3", va="center",
            fontsize=9, zorder=600, bbox={"fc": "white", "ec": "none", "pad": 1})
    ax.set_xlim(t[0], t[-1])
    ax.set_ylim(-1, contacts.max() + HEIGHT + 1)
    ax.set_xlabel("time t (units: m = 1, P = 10, 2R = 1)")
    ax.set_ylabel("contact j (0 = impact point); trace height = compression")
    ax.set_title(f"Two colliding spheres, $v_{{01}} = v_{{02}} = 1$, $\\Delta x_{{12}} = 0$, "
                 f"{derived.attrs.get('grains', '')} spheres", fontsize=10)
    fig.tight_layout()
    return save_figure(fig, stem_path)
