"""What every figure script (figures/*.py) shares: the non-interactive backend, the time-axis
label in the paper's units, labels moved apart so they do not overlap, and saving one figure as
PNG and PDF."""

from __future__ import annotations

import itertools
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.layout_engine import PlaceHolderLayoutEngine  # noqa: E402

from pipeline.store import atomic  # noqa: E402

TIME_LABEL = "time t (m = 1, P = 10, 2R = 1)"
"""Time in the paper's units: grain mass 1, force constant P = 10, grain diameter 1."""


METADATA = {".png": {"Software": None}, ".pdf": {"CreationDate": None, "Producer": None, "Creator": None}}
"""Metadata written into the drawn files: none that varies (no creation date, no versions), so
a figure drawn twice from the same data is the same bytes."""


OPTIONS = {".png": {"pil_kwargs": {"compress_level": 3}}, ".pdf": {}}
"""Writer options per format.  PNG at zlib level 3: the same pixels as the default level 6, about
4 % more bytes, and encoded in 0.4 of the time (the encoding was ~10 % of a figure's drawing)."""


def spread_labels(ys: list[float], gap: float) -> list[float]:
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


_AUTO_LAYOUT = ("figure.autolayout", "figure.constrained_layout.use")
"""rcParams under which ``set_layout_engine(None)`` would choose a layout engine, not none."""


def save_figure(fig: plt.Figure, stem_path: Path, dpi: int = 150) -> list[Path]:
    """Write ``<stem_path>.png`` and ``<stem_path>.pdf``, close the figure, return both paths.
    Each file is drawn under a temporary name and renamed, so an interrupted drawing never
    leaves a half-written figure; the files are byte-reproducible (:data:`METADATA`)."""
    out = [Path(f"{stem_path}.png"), Path(f"{stem_path}.pdf")]
    placeholder = isinstance(fig.get_layout_engine(), PlaceHolderLayoutEngine)
    if placeholder and not any(matplotlib.rcParams[k] for k in _AUTO_LAYOUT):
        # what ``tight_layout`` leaves behind: with it, each savefig draws the figure twice (a
        # layout pass that lays out nothing, then the drawing); with none, once, the same bytes
        fig.set_layout_engine(None)
    try:
        for p in out:
            atomic.write_with(
                p, lambda tmp: fig.savefig(tmp, dpi=dpi, metadata=METADATA[tmp.suffix], **OPTIONS[tmp.suffix])
            )
    finally:
        plt.close(fig)
    return out
