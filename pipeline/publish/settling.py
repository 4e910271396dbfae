"""How the speed of a soliton settles, shown: a table of settled contacts at several settle
tolerances, and a panel of |c_j / c_late - 1| against contact j with those tolerances marked
(where a curve last crosses a tolerance is its settled contact).  Speeds in grain diameters per
time unit, NaN off the track; contact j between grain j-1 and grain j."""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib.pyplot as plt
import numpy as np

from pipeline.publish.text import table


def settled_table(
    corner: str,
    rows: Sequence[str],
    columns: Sequence[str],
    settled: dict[float, np.ndarray],
) -> list[str]:
    """A Markdown table of settled contacts: one line per ``rows`` label, one column per
    (tolerance, ``columns`` label) with header ``"<column> at <tolerance>"``; ``settled[tol]``
    of shape (rows, columns), -1 where a soliton never settles."""
    tolerances = list(settled)
    head = [corner, *(f"{c} at {t:g}" for t in tolerances for c in columns)]
    body = [
        [label, *(f"{settled[t][i, q]:.0f}" for t in tolerances for q in range(len(columns)))]
        for i, label in enumerate(rows)
    ]
    return table(head, body)


def settling_panel(
    ax: plt.Axes,
    contacts: np.ndarray,
    curves: Sequence[tuple[str, np.ndarray, float, int]],
    tolerances: Sequence[float],
) -> None:
    """|c_j / c_late - 1| on a log scale of each curve (label, speed at ``contacts``, its late
    speed c_late, last contact of its fit window), coloured along viridis, with a dotted line
    at each of ``tolerances``."""
    colours = plt.cm.viridis(np.linspace(0.0, 0.9, len(curves)))
    for (label, speed, late, last), colour in zip(curves, colours):
        dev = np.abs(np.asarray(speed) / late - 1.0)
        keep = np.isfinite(dev) & (contacts <= last) & (dev > 0)
        ax.semilogy(contacts[keep], dev[keep], "-", lw=1, color=colour, label=label)
    for t in tolerances:
        ax.axhline(t, color="0.4", ls=":", lw=0.8)
        ax.text(contacts.max() * 0.99, t * 1.1, f"{t:g}", ha="right", va="bottom", fontsize=7, color="0.3")
    ax.set_xlabel("contact j")
