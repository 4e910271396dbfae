"""Fig. 4: two solitons and the secondary soliton of two strikers, Delta x12 = 0 and 0.3.

Drawing only.  (a), (c): compression in (time, contact) on the full colour scale; (b), (d):
magnified, both on one saturated colour scale (the primaries clip) so that the secondary waves
show, with the generation and detachment contacts of the analysis marked.  Reads
``compression`` (gap, compression_time, contact), ``arrival_time`` (gap, soliton, contact),
``generation_contact`` and ``detachment_contact`` (gap), attrs ``detach_fraction``.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.image
import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from pipeline.publish.plotting import save_figure

ZOOM_CONTACTS = 55
ZOOM_TIME = 55.0
ZOOM_VMAX_FACTOR = 1.2
"""Colour scale of (b) and (d): 0 .. this times the largest secondary amplitude at Delta x12 = 0."""
CMAP = "magma_r"


def _panel(ax: plt.Axes, derived: xr.Dataset, g: int, vmax: float, zoom: bool) -> matplotlib.image.AxesImage:
    comp = derived["compression"].isel(gap=g)
    t = derived["compression_time"].values
    j = derived["contact"].values
    dt_s = float(t[1] - t[0])
    extent = (t[0] - dt_s / 2, t[-1] + dt_s / 2, j[0] - 0.5, j[-1] + 0.5)
    mesh = ax.imshow(np.clip(comp.values.T, 0.0, None), origin="lower", extent=extent, aspect="auto",
                     interpolation="nearest", cmap=CMAP, vmin=0.0, vmax=vmax)
    ax.set_xlabel("time t (units: m = 1, P = 10, 2R = 1)")
    ax.set_ylabel("contact j (0 = impact point)")
    gap = float(derived["gap"].values[g])
    if zoom:
        ax.set_xlim(0, ZOOM_TIME)
        ax.set_ylim(0, ZOOM_CONTACTS)
        at = derived["arrival_time"].isel(gap=g).sel(soliton="secondary").values
        ok = np.isfinite(at)
        ax.plot(at[ok], j[ok], ":", color="c", lw=1.4, label="secondary soliton (its peaks)")
        for name, style, what in (("generation_contact", "--", "generation"),
                                  ("detachment_contact", "-.", "detachment")):
            v = float(derived[name].values[g])
            if np.isfinite(v):
                ax.axhline(v, color="C2" if what == "generation" else "C0", ls=style, lw=1.0)
                ax.text(ZOOM_TIME * 0.98, v + 0.6, f"{what}: j = {v:.1f}", ha="right", va="bottom",
                        fontsize=8, color="C2" if what == "generation" else "C0",
                        bbox={"fc": "white", "ec": "none", "alpha": 0.7, "pad": 1})
        ax.set_title(f"magnified, $\\Delta x_{{12}} = {gap:g}$", fontsize=9)
    else:
        ax.set_xlim(t[0], t[-1])
        ax.set_ylim(j[0], j[-1])
        ax.set_title(f"$\\Delta x_{{12}} = {gap:g}$", fontsize=9)
    return mesh


def plot(derived: xr.Dataset, stem_path: Path) -> list[Path]:
    """Write ``<stem_path>.png`` and ``.pdf``."""
    full = float(np.nanmax(derived["compression"].values))
    zoom = ZOOM_VMAX_FACTOR * float(derived["secondary_max_amplitude"].values[0])
    fig, axes = plt.subplots(2, 2, figsize=(10.5, 8.6))
    fig.subplots_adjust(left=0.07, right=0.9, bottom=0.07, top=0.92, wspace=0.45, hspace=0.3)
    for g in range(derived.sizes["gap"]):
        m_full = _panel(axes[g, 0], derived, g, full, zoom=False)
        m_zoom = _panel(axes[g, 1], derived, g, zoom, zoom=True)
    for ax, letter in zip(axes.ravel(), "abcd"):
        ax.text(0.02, 0.97, f"({letter})", transform=ax.transAxes, va="top", fontsize=11, fontweight="bold",
                bbox={"fc": "white", "ec": "none", "alpha": 0.8, "pad": 1})
    for col, mesh, label, ext in ((0, m_full, "compression (grain diameters)", "neither"),
                                  (1, m_zoom, "compression (grain diameters), saturated", "max")):
        box = axes[1, col].get_position()
        cax = fig.add_axes((box.x1 + 0.012, box.y0 + 0.2 * box.height, 0.012,
                            axes[0, col].get_position().y1 - box.y0 - 0.4 * box.height))
        fig.colorbar(mesh, cax=cax, label=label, extend=ext)
    axes[0, 1].legend(loc="lower right", fontsize=8)
    fig.suptitle(f"Two strikers, $v_0 = 1$, {derived.attrs.get('grains', '')} grains.  Detachment: trough "
                 f"between 22 and the secondary < {derived.attrs['detach_fraction']:g} of its peak", fontsize=10)
    return save_figure(fig, stem_path)
