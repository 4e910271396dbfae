"""A field recorded on a (time, contact) grid drawn as an image: time across, contact up, each
sample a cell centred on its (t, j); and the letters that name a figure's panels."""

from __future__ import annotations

from collections.abc import Iterable

import matplotlib.image
import matplotlib.pyplot as plt
import numpy as np


def field_image(
    ax: plt.Axes, values: np.ndarray, times: np.ndarray, contacts: np.ndarray, **style: object
) -> matplotlib.image.AxesImage:
    """``values`` (time, contact), sampled at ``times`` (a uniform step) and ``contacts``, as an
    image on ``ax`` (nearest-sample cells, the axes' aspect); ``style``: ``imshow``'s colour
    arguments (``cmap``, ``vmin``, ``vmax``)."""
    dt = float(times[1] - times[0])
    extent = (times[0] - dt / 2, times[-1] + dt / 2, contacts[0] - 0.5, contacts[-1] + 0.5)
    return ax.imshow(
        np.asarray(values).T, origin="lower", extent=extent, aspect="auto", interpolation="nearest", **style
    )


def panel_letters(axes: Iterable[plt.Axes], letters: Iterable[str], boxed: bool = False) -> None:
    """``(a)``, ``(b)``, ... in bold at the top left corner of each panel (on a white box where
    ``boxed``, for panels whose image reaches the corner)."""
    box = {"bbox": {"fc": "white", "ec": "none", "alpha": 0.8, "pad": 1}} if boxed else {}
    for ax, letter in zip(axes, letters):
        ax.text(
            0.02, 0.97, f"({letter})", transform=ax.transAxes, va="top", fontsize=11, fontweight="bold", **box
        )
