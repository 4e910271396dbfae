"""Fig. 5 drawn (upper curve: the first generated soliton, 21; lower: the second, 22), and its
numbers on the page."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from pipeline.publish.plotting import save_figure
from pipeline.publish.settling import settled_table, settling_panel
from pipeline.publish.text import PAREN_NOTE, attr, fixed, num, paren, pm, table, value

from .settling import settled_contacts, settled_single


def numbers(ds: xr.Dataset) -> list[str]:
    """The one-ball value, the reach gap and C0' of both solitons at every gap."""
    rows = [
        [
            f"{float(g):.1f}",
            paren(
                value(ds, "c0_prime", gap=g, generation=1),
                value(ds, "c0_prime_uncertainty", gap=g, generation=1),
            ),
            paren(
                value(ds, "c0_prime", gap=g, generation=2),
                value(ds, "c0_prime_uncertainty", gap=g, generation=2),
            ),
            num(value(ds, "deviation", gap=g), 3),
        ]
        for g in ds["gap"].values
    ]
    summary = [
        [
            "C0' of one striker (one-ball value)",
            pm(value(ds, "c0_prime_single"), value(ds, "c0_prime_single_uncertainty")),
        ],
        [
            f"reach gap: both within {num(100 * attr(ds, 'reach_tolerance'), 2)} % of it from Δx12 =",
            f"{fixed(value(ds, 'reach_gap'), 3)} diameters",
        ],
        ["C0' of one wave with all of one striker's energy", num(attr(ds, "c0_prime_travelling_wave"), 6)],
    ]
    return [
        *table(["check", "value"], summary, align="lr"),
        "",
        *table(
            ["Δx12", "C0' first generated (21)", "C0' second generated (22)", "max |C0'/C0'_11 − 1|"], rows
        ),
        "",
        PAREN_NOTE,
        *settling_lines(ds),
    ]


SHOWN_TOLERANCES = (1e-3, 3e-4, 1e-4)
"""Settle tolerances of the page's settling table (the analysis's, and two tighter)."""


def settling_lines(ds: xr.Dataset) -> list[str]:
    """Settled contact of 21 and 22 against the gap at each of SHOWN_TOLERANCES, recomputed
    from the stored speeds (empty for a dataset without them)."""
    if "speed" not in ds:
        return []
    by = {t: np.vstack([settled_contacts(ds, t), [settled_single(ds, t)] * 2]) for t in SHOWN_TOLERANCES}
    rows = [f"{float(g):.1f}" for g in ds["gap"].values] + ["one ball"]
    return [
        "",
        "Settled contact (speed within the settle tolerance of its late-window value from there on) against "
        "the gap, at three settle tolerances: the rise and the collapse are there at each, the gap of the "
        "collapse moves with the tolerance.",
        "",
        *settled_table("Δx12", rows, ("21", "22"), by),
    ]


# ------------------------------------------------------------------------------ drawing


SPEED_PANEL_GAPS = (0.0, 0.3, 0.6, 0.8, 0.9, 1.0, 1.2, 1.6)
"""The gaps whose speed against contact the supplementary panel shows."""


def _speed_panel(ax: plt.Axes, derived: xr.Dataset) -> None:
    """Supplementary: |c_j / c_late - 1| of soliton 21 against contact at several gaps, with the
    settle tolerances of the page's table: where each curve last crosses a tolerance is its settled
    contact (the paper's "distance required")."""
    gaps = [x for x in SPEED_PANEL_GAPS if np.any(np.isclose(derived["gap"].values, x))]
    rows = [(x, derived.sel(gap=x, method="nearest").sel(generation=1)) for x in gaps]
    curves = [
        (f"Δx12 = {x:g}", r["speed"].values, float(r["asymptotic_speed"]), int(r["fit_last_contact"]))
        for x, r in rows
    ]
    settling_panel(ax, derived["contact"].values, curves, SHOWN_TOLERANCES)
    ax.set_ylabel(r"$|c_j / c_{\mathrm{late}} - 1|$, first generated soliton (21)")
    ax.set_ylim(1e-6, 1e-1)
    ax.legend(fontsize=7, ncol=2, loc="upper right")
    ax.set_title(
        "supplementary: speed against contact, per gap (settled where it stays below a tolerance)", fontsize=8
    )


def plot(derived: xr.Dataset, stem_path: Path) -> list[Path]:
    """Write ``<stem_path>.png`` and ``.pdf``."""
    g = derived["gap"].values
    with_speeds = "speed" in derived
    fig, axes = plt.subplots(
        1, 2 if with_speeds else 1, figsize=(12.4 if with_speeds else 6.4, 4.6), squeeze=False
    )
    ax = axes[0, 0]
    if with_speeds:
        _speed_panel(axes[0, 1], derived)
    for q, mk, name in ((1, "o", "first generated soliton (21)"), (2, "s", "second generated soliton (22)")):
        y = derived["c0_prime"].sel(generation=q).values
        e = derived["c0_prime_uncertainty"].sel(generation=q).values
        ax.errorbar(g, y, yerr=e, fmt=mk + "-", ms=4, lw=1, capsize=2, color=f"C{q - 1}", label=name)
    c11 = float(derived["c0_prime_single"])
    tol = derived.attrs["reach_tolerance"]
    ax.axhline(c11, color="k", lw=1, label=f"one-ball collision (11): {c11:.4f}")
    ax.axhspan(
        c11 * (1 - tol),
        c11 * (1 + tol),
        color="k",
        alpha=0.12,
        lw=0,
        label=f"within {tol * 100:g} % of the one-ball value",
    )
    tw = derived.attrs["c0_prime_travelling_wave"]
    ax.axhline(tw, color="C3", ls=":", lw=1, label=f"solitary wave with all the energy: {tw:.4f}")
    reach = float(derived["reach_gap"])
    if np.isfinite(reach):
        ax.axvline(reach, color="0.4", ls="--", lw=0.8)
        ax.text(
            reach + 0.02,
            ax.get_ylim()[0] + 0.1 * np.ptp(ax.get_ylim()),
            f"both within {tol * 100:g} %\nfrom $\\Delta x_{{12}}$ = {reach:.2f}",
            fontsize=8,
            color="0.3",
        )
    ax.set_xlabel(r"initial gap $\Delta x_{12}(t=0)$ (grain diameters)")
    ax.set_ylabel(r"$C_0'(3/2) = c\,/\,[(P/m)^{2/5} v_0^{1/5}]$")
    ax.set_xlim(g.min() - 0.03, g.max() + 0.03)
    ax.legend(fontsize=7.5, loc="upper right")
    ax.set_title(
        f"two strikers, $v_{{01}} = v_{{02}} = 1$, {derived.attrs.get('grains', '')} grains; "
        f"error bars < {np.nanmax(derived['c0_prime_uncertainty'].values):.0e}",
        fontsize=9,
    )
    fig.tight_layout()
    return save_figure(fig, stem_path)
