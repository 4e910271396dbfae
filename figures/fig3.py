"""Fig. 3: traces of the maximum compression (a) and of the soliton speed (b) at each contact.

Drawing only.  Reads ``peak_amplitude`` and ``speed`` (soliton, contact), the ``soliton``
labels kq ("11", "21", "22", ...), ``strikers`` and ``generation`` on soliton, and
``settled_contact`` (end of the transient).  Colour: number of strikers k; line style:
generation q.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from pipeline.publish.plotting import save_figure

STYLES = ["-", "--", "-.", ":"]
SHOWN = 100
"""Contacts shown: the transients are over well before; the speeds stay flat beyond."""


def _spread(ys: list[float], gap: float) -> list[float]:
    """Label heights: ``ys`` moved apart (keeping their order) until neighbours are >= gap apart."""
    order = np.argsort(ys)
    out = np.array(ys, dtype=float)
    for _ in range(50):
        moved = False
        for a, b in itertools.pairwise(order):
            if out[b] - out[a] < gap:
                mid = 0.5 * (out[a] + out[b])
                out[a], out[b] = mid - gap / 2, mid + gap / 2
                moved = True
        if not moved:
            break
    return list(out)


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
        ys = _spread([lab[col_idx] for lab in labels], 0.035 * np.subtract(*ax.get_ylim()[::-1]))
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
    ax_a.set_title("kq: q-th soliton of k colliding spheres.  Ticks in (b): end of the transient\n"
                   f"(speed within {derived.attrs['settle_tolerance'] * 100:g} % of its final value from there on)",
                   fontsize=9)
    fig.tight_layout()
    return save_figure(fig, stem_path)
