"""beats_generic: ``plot`` and ``numbers`` (see the package's docstring)."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from pipeline.publish.plotting import TIME_LABEL, save_figure
from pipeline.publish.text import PAREN_NOTE, paren, table, value


def _cell(ds: xr.Dataset, case: str, name: str, dim: str, at: object) -> str:
    """``<case>_<name>`` with its uncertainty at entry ``at`` of dim ``<dim>_<case>``."""
    where = {f"{dim}_{case}": at}
    return paren(value(ds, f"{case}_{name}", **where), value(ds, f"{case}_{name}_uncertainty", **where), 7)


def numbers(ds: xr.Dataset) -> list[str]:
    """Per case: the KE lines with lambda = c/f; the line differences against the power
    envelope's lines."""
    out: list[str] = []
    for case, title in (("three", "Three strikers, n = 3/2"), ("n2", "Two strikers, n = 2")):
        lines = [
            [
                str(int(i)),
                _cell(ds, case, "line_frequency", "line", i),
                _cell(ds, case, "wavelength", "line", i),
            ]
            for i in ds[f"line_{case}"].values
        ]
        pairs = [
            [
                str(p),
                _cell(ds, case, "difference", "pair", p),
                _cell(ds, case, "envelope_frequency", "pair", p),
            ]
            for p in ds[f"pair_{case}"].values
        ]
        out += [
            f"**{title}.**",
            "",
            *table(["line", "f (cycles per time unit)", "λ = c / f (diameters)"], lines),
            "",
            *table(["pair", "f_i − f_j of the KE lines", "line of the power envelope"], pairs),
            "",
        ]
    return [*out, PAREN_NOTE]


# ------------------------------------------------------------------------------ plot


def _trace(ax: plt.Axes, d: xr.Dataset, case: str, title: str) -> None:
    t = d[f"time_{case}"].values
    ke = d[f"{case}_kinetic_energy"].values
    env = d[f"{case}_envelope"].values
    ax.plot(t, ke, color="k", lw=0.4)
    ok = np.isfinite(env)
    base = float(np.nanmean(ke[ok]))
    ax.plot(t[ok], base + env[ok], color="C3", lw=0.8, label="mean ± envelope |z|")
    ax.plot(t[ok], base - env[ok], color="C3", lw=0.8)
    ax.axvspan(float(d[f"{case}_window_start"]), float(d[f"{case}_window_end"]), color="0.92", zorder=0)
    ax.set_xlabel(TIME_LABEL)
    ax.set_ylabel("kinetic energy (m = 1, 2R = 1)")
    ax.set_title(title, fontsize=9, loc="left")
    ax.legend(fontsize=7, loc="upper right", frameon=False)


def _spectrum(ax: plt.Axes, d: xr.Dataset, case: str) -> None:
    f = d[f"frequency_{case}"].values
    ax.semilogy(f, d[f"{case}_envelope_spectrum"].values, color="k", lw=0.8)
    for p, x in zip(d[f"pair_{case}"].values, d[f"{case}_difference"].values):
        ax.axvline(float(x), color="C0", ls="--", lw=0.8)
        ax.text(
            float(x),
            1.0,
            f" f{p.replace('-', ' − f')}",
            transform=ax.get_xaxis_transform(),
            fontsize=7,
            va="top",
            color="C0",
        )
    ax.set_xlabel("frequency (cycles per time unit)")
    ax.set_ylabel("spectrum of |z|²")


def plot(derived: xr.Dataset, stem_path: Path) -> list[Path]:
    """Write ``<stem_path>.png`` and ``.pdf``."""
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), gridspec_kw={"width_ratios": [1.4, 1]})
    for row, (case, title) in enumerate(
        (("three", "three strikers, n = 3/2 (solitons 31, 32, 33)"), ("n2", "two strikers, n = 2 (21, 22)"))
    ):
        _trace(axes[row, 0], derived, case, title)
        _spectrum(axes[row, 1], derived, case)
    fig.suptitle(
        "KE beats beyond Fig. 7: power-envelope lines at the differences of the KE lines", fontsize=10
    )
    fig.tight_layout()
    return save_figure(fig, stem_path)
