"""Fig. 3 drawn (colour is k, line style q), and its numbers on the page."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from pipeline.publish.plotting import save_figure, spread_labels
from pipeline.publish.text import PAREN_NOTE, attr, finite, fixed, index, num, paren, table, value


def numbers(ds: xr.Dataset) -> list[str]:
    """Asymptotic speed, C0', end of the transient and speed maximum of every soliton."""
    rows = []
    for s in ds["soliton"].values:
        jmax = value(ds, "speed_max_contact", soliton=s)
        vmax = (
            value(ds, "speed", soliton=s, contact=int(jmax)) if finite(jmax) and jmax >= 0 else float("nan")
        )
        rows.append(
            [
                str(s),
                fixed(value(ds, "asymptotic_speed", soliton=s), 5),
                paren(value(ds, "c0_prime", soliton=s), value(ds, "c0_prime_uncertainty", soliton=s)),
                index(value(ds, "settled_contact", soliton=s)),
                f"{fixed(vmax, 4)} at contact {index(jmax)}" if finite(vmax) else "none (no overshoot)",
            ]
        )
    return [
        *table(
            [
                "soliton kq",
                "asymptotic speed c",
                "C0'(3/2)",
                "transient ends at contact",
                "speed maximum (overshoot)",
            ],
            rows,
        ),
        "",
        "Transient: the first contact from which the speed stays within "
        f"{num(100 * attr(ds, 'settle_tolerance'), 2)} % of its asymptotic value (the paper: five or six "
        "grains for soliton 11, much longer for multisolitons). Speed maximum: where a soliton that "
        "overshoots its asymptotic speed by more than that starts to slow down. " + PAREN_NOTE,
    ]


# ------------------------------------------------------------------------------ drawing

STYLES = ["-", "--", "-.", ":"]
SHOWN = 100
"""Contacts shown: the transients are over well before; the speeds stay flat beyond."""


def plot(derived: xr.Dataset, stem_path: Path) -> list[Path]:
    """Write ``<stem_path>.png`` and ``.pdf``."""
    j = derived["contact"].values
    fig, (ax_a, ax_b) = plt.subplots(2, 1, figsize=(6.4, 7.2), sharex=True)
    last = 0
    labels: list[tuple[str, str, float, float]] = []
    for s in derived["soliton"].values:
        row = derived.sel(soliton=s)
        k, q = int(row["strikers"]), int(row["generation"])
        col, ls = f"C{k - 1}", STYLES[(q - 1) % len(STYLES)]
        amp, c = row["peak_amplitude"].values, row["speed"].values
        ok = np.isfinite(amp)
        last = max(last, int(j[ok].max()))
        amp, c = np.where(j <= SHOWN, amp, np.nan), np.where(j <= SHOWN, c, np.nan)
        ax_a.plot(j[ok], amp[ok], ls, color=col, lw=1.2)
        ax_b.plot(j, c, ls, color=col, lw=1.2, label=str(s))
        end = int(row["settled_contact"])
        if end >= 0:
            ax_b.plot([end], [c[end]], "|", color=col, ms=9, mew=1.5)
        i = min(int(np.flatnonzero(ok)[-1]), SHOWN)
        labels.append((str(s), col, amp[i], c[i]))
    x_lab = min(last, SHOWN) + 1.5
    for col_idx, ax in ((2, ax_a), (3, ax_b)):
        ys = spread_labels([lab[col_idx] for lab in labels], 0.035 * np.subtract(*ax.get_ylim()[::-1]))
        for lab, y in zip(labels, ys):
            ax.text(x_lab, y, lab[0], color=lab[1], va="center", fontsize=8)
    for ax, letter in ((ax_a, "(a)"), (ax_b, "(b)")):
        ax.text(0.015, 0.96, letter, transform=ax.transAxes, va="top", fontsize=11, fontweight="bold")
        ax.grid(alpha=0.3)
    ax_a.set_ylabel("maximum compression (grain diameters)")
    ax_b.set_ylabel("soliton speed (grain diameters per time unit)")
    ax_b.set_xlabel("contact j (0 = impact point)")
    ax_b.set_xlim(0, min(last, SHOWN) + 7)
    ax_b.legend(title="kq", ncol=5, fontsize=8, title_fontsize=8, loc="lower right")
    ax_a.set_title(
        "kq: q-th soliton of k colliding spheres.  Ticks in (b): end of the transient\n"
        f"(speed within {derived.attrs['settle_tolerance'] * 100:g} % of its final value from there on)",
        fontsize=9,
    )
    fig.tight_layout()
    return save_figure(fig, stem_path)
