"""Two stores' derived datasets compared variable by variable: what a redesign must leave alone.

For each figure found in both ``derived/`` folders (the newest valid dataset of each), every
common variable is compared: the largest absolute difference of numeric values (NaN patterns
must match), equality of the others, and the variables' attributes; dataset attributes that
record when, where and how long (dates, commits, provenance, wall times) are left out.

Each numeric variable's largest relative difference is kept too (:attr:`Comparison.relative`),
except for variables measured in wall-clock seconds (:data:`WALL_CLOCK_UNITS`): a stopwatch
reading is this machine's, not a result, so two runs may differ in it by any amount.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from pipeline.store.netcdf import KEY_ATTR, read_dataset
from pipeline.store.provenance import MACHINE_ATTRS

if TYPE_CHECKING:  # annotations only: xarray is imported where a Dataset is made
    import xarray as xr

VOLATILE_ATTRS = frozenset(
    {
        "history",
        "date_created",
        "content_sha256",
        "analysis_wall_time_s",
        "code_commit",
        "code_dirty",
        "scene_json",
        "packages",
        "package_versions",
        "environment_matches_lock",
        "project_version",
        *MACHINE_ATTRS,
        KEY_ATTR,
    }
)
"""Dataset attributes that say when, where (on which machine) and with which code a dataset was made
(and the key it was stored under, which follows the code)."""


WALL_CLOCK_UNITS = "s"
"""The ``units`` of a variable that is a wall-clock time of this machine.  The engine's own time
is in the scenes' units (``"time units"``, ``"A/v0"``), never in SI seconds, so ``"s"`` marks a
stopwatch reading (the work-precision figure's timings, its cost model fitted to them)."""


def is_wall_clock(variable: xr.DataArray) -> bool:
    """Whether ``variable`` is a wall-clock measurement (:data:`WALL_CLOCK_UNITS`)."""
    return str(variable.attrs.get("units", "")) == WALL_CLOCK_UNITS


def relative_difference(x: np.ndarray, y: np.ndarray) -> float:
    """Largest elementwise ``|x - y| / max(|x|, |y|)`` over the values finite in both (0 where
    both are 0); 0.0 when there are none."""
    ok = np.isfinite(x) & np.isfinite(y)
    if not ok.any():
        return 0.0
    a, b = x[ok], y[ok]
    scale = np.maximum(np.abs(a), np.abs(b))
    d = np.abs(a - b)
    return float(np.max(np.where(scale > 0, d / np.where(scale > 0, scale, 1.0), 0.0)))


@dataclass
class Comparison:
    """The differences between one figure's derived datasets in two stores."""

    name: str
    common: int = 0
    identical: int = 0
    largest: float = 0.0
    largest_at: str = ""
    only_before: list[str] = field(default_factory=list)
    only_after: list[str] = field(default_factory=list)
    mismatched: list[str] = field(default_factory=list)
    """Variables whose shape, NaN pattern or non-numeric values differ."""
    attrs: list[str] = field(default_factory=list)
    """Dataset attributes that differ (volatile ones left out)."""
    variable_attrs: list[str] = field(default_factory=list)
    relative: dict[str, float] = field(default_factory=dict)
    """Largest relative difference of each common numeric variable (wall-clock ones left out)."""
    wall_clock: list[str] = field(default_factory=list)
    """Common variables measured in wall-clock seconds (not in :attr:`relative`)."""
    exact: list[str] = field(default_factory=list)
    """Common variables that are not floating point (counts, flags, labels): compared exactly."""

    def line(self) -> str:
        return (
            f"{self.name}: {self.common} common variables ({self.identical} identical); largest |diff| "
            f"{self.largest:.3g}{f' ({self.largest_at})' if self.largest_at else ''}; only before "
            f"{self.only_before}, only after {self.only_after}; mismatched {self.mismatched}; attrs "
            f"differing {self.attrs}; variables whose attrs differ {self.variable_attrs}"
        )


def _newest(folder: Path) -> xr.Dataset | None:
    for path in sorted(folder.glob("*.nc"), key=lambda p: p.stat().st_mtime, reverse=True):
        ds = read_dataset(path)
        if ds is not None:
            return ds
    return None


def compare_datasets(name: str, before: xr.Dataset, after: xr.Dataset) -> Comparison:
    """Variable-by-variable differences of two derived datasets of figure ``name``."""
    out = Comparison(name)
    vb, va = set(map(str, before.variables)), set(map(str, after.variables))
    out.only_before, out.only_after = sorted(vb - va), sorted(va - vb)
    for v in sorted(vb & va):
        out.common += 1
        x, y = before[v].values, after[v].values
        same = x.shape == y.shape
        if same and (x.dtype.kind in "fc" or y.dtype.kind in "fc"):
            x, y = x.astype(float), y.astype(float)
            same = bool(np.array_equal(np.isnan(x), np.isnan(y)))
            ok = np.isfinite(x) & np.isfinite(y)
            d = float(np.max(np.abs(x[ok] - y[ok]))) if ok.any() else 0.0
            if d > out.largest:
                out.largest, out.largest_at = d, v
            if is_wall_clock(before[v]) or is_wall_clock(after[v]):
                out.wall_clock.append(v)
            else:
                out.relative[v] = relative_difference(x, y)
            out.identical += same and d == 0.0
        elif same:
            out.exact.append(v)
            same = bool(np.array_equal(x, y))
            out.identical += same
        if not same:
            out.mismatched.append(v)
        if {k: str(a) for k, a in before[v].attrs.items()} != {k: str(a) for k, a in after[v].attrs.items()}:
            out.variable_attrs.append(v)
    keys = (set(before.attrs) | set(after.attrs)) - VOLATILE_ATTRS
    out.attrs = sorted(k for k in keys if str(before.attrs.get(k)) != str(after.attrs.get(k)))
    return out


def figures_held(before: Path, after: Path) -> list[str]:
    """The figures either data folder has derived datasets of (their ``derived/`` folders), sorted."""
    return sorted({p.name for folder in (before, after) for p in (Path(folder) / "derived").glob("*/")})


def compare_stores(before: Path, after: Path, figures: list[str] | None = None) -> list[Comparison | str]:
    """Every figure of ``before/derived`` and ``after/derived`` (or those named in ``figures``):
    a :class:`Comparison`, or a line saying which side lacks a valid dataset."""
    out: list[Comparison | str] = []
    names = figures or figures_held(before, after)
    for name in names:
        b, a = _newest(before / "derived" / name), _newest(after / "derived" / name)
        if b is None or a is None:
            out.append(f"{name}: no valid derived dataset {'before' if b is None else 'after'}")
            continue
        out.append(compare_datasets(name, b, a))
    return out
