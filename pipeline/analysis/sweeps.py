"""Combined sweep datasets (``member`` dimension, one coordinate per swept quantity): a swept
coordinate as numbers, members matched across two sweeps, sweeps stacked into one, the window
of contacts with recorded peaks, and the method label of a sweep's runs."""

from __future__ import annotations

import json

import numpy as np
import xarray as xr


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
    """``"<integrator> dt=<dt_natural> A/v0"`` (or ``dt=<dt>``) of a combined sweep's runs (its
    first member's scene, ``run_scene_json``)."""
    scene = json.loads(str(np.atleast_1d(ds["run_scene_json"].values)[0]))
    method = scene["method"]
    if method.get("dt_natural") is not None:
        return f"{method['integrator']} dt={method['dt_natural']:g} A/v0"
    return f"{method['integrator']} dt={method['dt']:g}"
