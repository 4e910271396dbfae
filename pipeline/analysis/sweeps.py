"""Combined sweep datasets (``member`` dimension, one coordinate per swept quantity): a swept
coordinate as numbers, members matched across two sweeps, sweeps stacked into one, the window
of contacts with recorded peaks, the method label and force constant and mass of a sweep's runs,
per-member values laid out on the grid of the sweep coordinates, and per-run values of a run
attribute, the resolved scene of every run and a run's step in natural units."""

from __future__ import annotations

import json

import numpy as np
import xarray as xr

from pipeline.scenes.model import Law, natural_scales
from pipeline.store import members


def coordinate(ds: xr.Dataset, dim: str) -> np.ndarray:
    """The values of sweep coordinate ``dim`` as floats."""
    return np.asarray(ds[dim].values, dtype=float)


def match_members(main: xr.Dataset, other: xr.Dataset, dims: tuple[str, ...]) -> list[tuple[int, int]]:
    """(main member, other member) pairs with equal sweep coordinates ``dims`` (relative
    tolerance 1e-12), one per member of ``other``; ValueError naming the coordinates of a member
    of ``other`` that ``main`` lacks."""
    pairs = []
    for h in range(other.sizes["member"]):
        want = [float(other[d].values[h]) for d in dims]
        hit = [
            m
            for m in range(main.sizes["member"])
            if all(np.isclose(float(main[d].values[m]), w, rtol=1e-12, atol=0) for d, w in zip(dims, want))
        ]
        if not hit:
            raise ValueError(
                f"no member of the main sweep has {dict(zip(dims, want))} (needed for the step check)"
            )
        pairs.append((hit[0], h))
    return pairs


def stack(parts: list[xr.Dataset]) -> xr.Dataset:
    """Sweep datasets of the same kind as one (aligned on their coordinates), members renumbered."""
    if len(parts) == 1:
        return parts[0]
    ds = xr.concat(parts, dim="member", join="outer", data_vars="all", coords="different", compat="equals")
    return ds.assign_coords(member=("member", np.arange(ds.sizes["member"])))


def peak_window(ds: xr.Dataset) -> tuple[int, int]:
    """First and last contact with a recorded peak."""
    pc = np.asarray(ds["peak_contact"].values, dtype=float)
    pc = pc[np.isfinite(pc)]
    return int(pc.min()), int(pc.max())


def method_label(ds: xr.Dataset) -> str:
    """``"<integrator> dt=<dt_natural> A/v0"`` (or ``dt=<dt>``) of a group's runs (its first
    member's scene)."""
    scene = members.scene(ds)
    method = scene["method"]
    if method.get("dt_natural") is not None:
        return f"{method['integrator']} dt={method['dt_natural']:g} A/v0"
    return f"{method['integrator']} dt={method['dt']:g}"


def force_constant_and_mass(ds: xr.Dataset) -> tuple[float, float] | None:
    """(P, m) of the runs of a combined sweep, from the per-member scene JSON
    (``run_scene_json``); None when the dataset stores no scenes.  ValueError when the members
    differ."""
    if "run_scene_json" not in ds:
        return None
    scenes = [json.loads(str(s)) for s in np.atleast_1d(ds["run_scene_json"].values)]
    values = {(float(s["law"]["P"]), float(s["chain"]["mass"])) for s in scenes}
    if len(values) != 1:
        raise ValueError(f"the members of the sweep must share P and m, found {sorted(values)}")
    return values.pop()


def on_grid(
    ds: xr.Dataset, dims: tuple[str, ...], *values: np.ndarray
) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Per-member ``values`` of a sweep laid out on the grid of its sweep coordinates ``dims``:
    (the sorted distinct values of each coordinate, one array per ``values`` of shape
    (len(axis) for each dim), NaN where no member sits).  A later member at the same grid point
    overwrites an earlier one."""
    axes = [np.unique(coordinate(ds, d)) for d in dims]
    grids = [np.full(tuple(a.size for a in axes), np.nan) for _ in values]
    for m in range(ds.sizes["member"]):
        at = tuple(int(np.searchsorted(a, float(ds[d].values[m]))) for a, d in zip(axes, dims))
        for grid, v in zip(grids, values):
            grid[at] = v[m]
    return axes, grids


def natural_step(scene: dict, dt: float) -> tuple[str, float]:
    """(integrator, step in natural time units A/v0) of a run of ``scene`` at absolute step ``dt``."""
    law = Law(**scene["law"])
    scales = natural_scales(law, float(scene["strikers"]["mass"]), float(scene["strikers"]["velocity"]))
    return str(scene["method"]["integrator"]), dt / scales.time
