"""Fig. 4 drawn, and its numbers on the page.

(a), (c): compression in (time, contact) on the full colour scale; (b), (d):
magnified, both on one saturated colour scale (the primaries clip) so that the secondary waves
show, with the generation and detachment contacts of the analysis marked.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.image
import matplotlib.pyplot as plt
import matplotlib.ticker
import numpy as np
import xarray as xr

from pipeline.publish.claims import NotEvaluated
from pipeline.publish.fields import field_image, panel_letters
from pipeline.publish.plotting import save_figure
from pipeline.publish.text import attr, fixed, index, num, table, value

from .measures import READINGS, paper_contact_bounds, reading_contact


def numbers(ds: xr.Dataset) -> list[str]:
    """Per gap: the secondary's generation, first resolved and detachment contacts, where 22
    starts to slow, the secondary's amplitude; the detachment for the other trough fractions."""
    rows = []
    for g in ds["gap"].values:
        rows.append(
            [
                f"{float(g):g}",
                fixed(value(ds, "generation_contact", gap=g), 2),
                index(value(ds, "first_resolved_contact", gap=g)),
                fixed(value(ds, "detachment_contact", gap=g), 2),
                index(value(ds, "speed_max_contact", gap=g, primary="22")),
                num(value(ds, "secondary_max_amplitude", gap=g), 3),
                num(value(ds, "secondary_amplitude_ratio", gap=g), 3),
            ]
        )
    lines = table(
        [
            "Δx12",
            "generation contact",
            "first resolved contact",
            "detachment contact",
            "soliton 22 starts to slow at contact",
            "secondary max compression (diam.)",
            "secondary / 22 amplitude",
        ],
        rows,
    )
    if "detachment_contact_by_fraction" in ds:
        fr = ds["trough_fraction"].values
        sens = "; ".join(
            f"Δx12 = {float(g):g}: "
            + ", ".join(
                f"{fixed(value(ds, 'detachment_contact_by_fraction', gap=g, trough_fraction=f), 1)} "
                f"({float(f):g})"
                for f in fr
            )
            for g in ds["gap"].values
        )
        lines += [
            "",
            f"Detachment contact for other trough/peak fractions (fraction in brackets; the table uses "
            f"{num(attr(ds, 'detach_fraction'), 2)}): {sens}.",
        ]
    lines += [
        "",
        "The paper: the secondary soliton is generated at about the eighth contact and detaches at "
        "around the 22nd (Δx12 = 0), where the second soliton starts to slow down; much smaller "
        "secondary waves at Δx12 = 0.3.",
    ]
    return lines


# ------------------------------------------------------------------------------ drawing

ZOOM_CONTACTS = 55
ZOOM_TIME = 55.0
ZOOM_VMAX_FACTOR = 1.2
"""Colour scale of (b) and (d): 0 .. this times the largest secondary amplitude at Delta x12 = 0."""
CMAP = "magma_r"


def _panel(ax: plt.Axes, derived: xr.Dataset, g: int, vmax: float, zoom: bool) -> matplotlib.image.AxesImage:
    comp = derived["compression"].isel(gap=g)
    t = derived["compression_time"].values
    j = derived["contact"].values
    mesh = field_image(ax, np.clip(comp.values, 0.0, None), t, j, cmap=CMAP, vmin=0.0, vmax=vmax)
    ax.set_xlabel("time t (units: m = 1, P = 10, 2R = 1)")
    ax.set_ylabel("contact j (0 = impact point)")
    gap = float(derived["gap"].values[g])
    if zoom:
        ax.set_xlim(0, ZOOM_TIME)
        ax.set_ylim(0, ZOOM_CONTACTS)
        at = derived["arrival_time"].isel(gap=g).sel(soliton="secondary").values
        ok = np.isfinite(at)
        ax.plot(at[ok], j[ok], ":", color="c", lw=1.4, label="secondary soliton (its peaks)")
        for name, style, what in (
            ("generation_contact", "--", "generation"),
            ("detachment_contact", "-.", "detachment"),
        ):
            v = float(derived[name].values[g])
            if np.isfinite(v):
                ax.axhline(v, color="C2" if what == "generation" else "C0", ls=style, lw=1.0)
                ax.text(
                    ZOOM_TIME * 0.98,
                    v + 0.6,
                    f"{what}: j = {v:.1f}",
                    ha="right",
                    va="bottom",
                    fontsize=8,
                    color="C2" if what == "generation" else "C0",
                    bbox={"fc": "white", "ec": "none", "alpha": 0.7, "pad": 1},
                )
        ax.set_title(f"magnified, $\\Delta x_{{12}} = {gap:g}$", fontsize=9)
    else:
        ax.set_xlim(t[0], t[-1])
        ax.set_ylim(j[0], j[-1])
        ax.set_title(f"$\\Delta x_{{12}} = {gap:g}$", fontsize=9)
    return mesh


def _speed_panel(ax: plt.Axes, derived: xr.Dataset) -> None:
    """Supplementary (e): touching strikers, the speed of soliton 22 and of the secondary against
    contact, with the contact each reading of "the second soliton starts to slow" names."""
    g = derived.sel(gap=0.0)
    j = g["contact"].values
    last = int(np.asarray(g["fit_last_contact"].values).max())
    for label, colour, what in (("22", "C1", "soliton 22"), ("secondary", "c", "secondary")):
        c = g["speed"].sel(soliton=label).values
        keep = np.isfinite(c) & (j <= min(last, ZOOM_CONTACTS))
        ax.plot(
            j[keep], c[keep] / np.nanmax(c[keep]), "-", color=colour, lw=1.2, label=f"{what} (/ its maximum)"
        )
    for reading, style in zip(READINGS, ("-", "--", ":", "-.")):
        try:
            at = reading_contact(derived, reading)
        except NotEvaluated:
            continue
        ax.axvline(at, color="0.35", ls=style, lw=0.9, label=f"{reading}: j = {at:.0f}")
    det = float(g["detachment_contact"])
    ax.axvspan(
        *paper_contact_bounds(22.0),
        color="C0",
        alpha=0.12,
        lw=0,
        label=f"the paper's ~22nd (detachment {det:.1f})",
    )
    ax.set_xlabel("contact j")
    ax.set_ylabel("speed / its maximum")
    ax.legend(fontsize=6.5, loc="lower left")
    ax.set_title("supplementary: speeds, $\\Delta x_{12} = 0$", fontsize=9)


def _dilation_panel(ax: plt.Axes, derived: xr.Dataset) -> matplotlib.image.AxesImage:
    """Supplementary (f): touching strikers, the overlap with its sign (negative: dilation, the
    gaps the colour maps of (a)-(d) clip away), magnified as (b)."""
    comp = derived["compression"].isel(gap=0)
    t = derived["compression_time"].values
    j = derived["contact"].values
    limit = ZOOM_VMAX_FACTOR * float(derived["secondary_max_amplitude"].values[0])
    mesh = field_image(ax, comp.values, t, j, cmap="RdBu_r", vmin=-limit, vmax=limit)
    ax.set_xlim(0, ZOOM_TIME)
    ax.set_ylim(0, ZOOM_CONTACTS)
    ax.set_xlabel("time t (units: m = 1, P = 10, 2R = 1)")
    ax.set_ylabel("contact j (0 = impact point)")
    ax.set_title("supplementary: overlap with dilation (blue < 0), $\\Delta x_{12} = 0$", fontsize=9)
    return mesh


def plot(derived: xr.Dataset, stem_path: Path) -> list[Path]:
    """Write ``<stem_path>.png`` and ``.pdf``: (a)-(d) as the paper's Fig. 4, (e) and (f)
    supplementary (speeds, dilation)."""
    full = float(np.nanmax(derived["compression"].values))
    zoom = ZOOM_VMAX_FACTOR * float(derived["secondary_max_amplitude"].values[0])
    fig, axes = plt.subplots(2, 3, figsize=(15.5, 8.6))
    fig.subplots_adjust(left=0.05, right=0.905, bottom=0.07, top=0.92, wspace=0.5, hspace=0.3)
    for g in range(derived.sizes["gap"]):
        m_full = _panel(axes[g, 0], derived, g, full, zoom=False)
        m_zoom = _panel(axes[g, 1], derived, g, zoom, zoom=True)
    _speed_panel(axes[0, 2], derived)
    m_dil = _dilation_panel(axes[1, 2], derived)
    box = axes[1, 2].get_position()
    bar = fig.colorbar(
        m_dil,
        cax=fig.add_axes((box.x1 + 0.008, box.y0, 0.008, box.height)),
        label="overlap (grain diameters; < 0: a gap)",
        extend="both",
    )
    bar.ax.yaxis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%.3f"))  # -0.004, not -0.00
    panel_letters(axes[:, :2].ravel(), "abcd", boxed=True)
    for col, mesh, label, ext in (
        (0, m_full, "compression (grain diameters)", "neither"),
        (1, m_zoom, "compression (grain diameters), saturated", "max"),
    ):
        box = axes[1, col].get_position()
        cax = fig.add_axes(
            (
                box.x1 + 0.012,
                box.y0 + 0.2 * box.height,
                0.012,
                axes[0, col].get_position().y1 - box.y0 - 0.4 * box.height,
            )
        )
        fig.colorbar(mesh, cax=cax, label=label, extend=ext)
    panel_letters((axes[0, 2], axes[1, 2]), "ef")
    axes[0, 1].legend(loc="lower right", fontsize=8)
    fig.suptitle(
        f"Two strikers, $v_0 = 1$, {derived.attrs.get('grains', '')} grains.  Detachment: trough "
        f"between 22 and the secondary < {derived.attrs['detach_fraction']:g} of its peak",
        fontsize=10,
    )
    return save_figure(fig, stem_path)
