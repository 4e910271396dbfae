"""fig2: ``VARIABLES`` and ``analyse`` (see the package's docstring)."""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from pipeline.analysis import soliton_tables as st
from pipeline.analysis import solitons as so
from pipeline.analysis.hierarchy import neighbour_gaps
from pipeline.analysis.travelling_wave import C0_prime_if_all_energy
from pipeline.store.variables import Variable, shared

SETTLE_TO_GAP_LIMIT = 0.05
"""A speed counts as settled when |settle| is below this fraction of the C0' gap to the
neighbouring hierarchy level(s)."""

VARIABLES = {
    **st.speed_variables(("strikers", "generation")),
    "settle_to_gap": Variable(
        ("strikers", "generation"), "1", "|settle| / C0' gap to the neighbouring level"
    ),
    "grains": Variable(("strikers",), "1", "chain length"),
    **shared("strikers", "generation"),
}


# ------------------------------------------------------------------------------ analysis


def analyse(raws: dict[str, xr.Dataset]) -> xr.Dataset:
    """C0' of every primary soliton of every k, and how well the speeds have settled (see the
    module docstring)."""
    (ds,) = raws.values()
    members = so.members_of(ds)
    ks = [so.physics_of(ds, m).strikers for m in members]
    kmax = max(ks)
    order = np.argsort(ks)
    speeds = st.SpeedTable()
    grains = []
    for i in order:
        m = members[i]
        phys = so.physics_of(ds, m)
        grains.append(phys.grains)
        _, prim = so.primaries(ds, m, phys.strikers)
        for q in range(kmax):
            speeds.add(prim[q] if q < len(prim) else None, phys, so.FIT_WINDOW, 0, so.SETTLE_TOLERANCE)
    arr = speeds.arrays((len(ks), kmax))
    gaps = neighbour_gaps(arr["c0_prime"])
    ratio = np.abs(arr["c0_prime_settle"]) / gaps
    n = so.physics_of(ds, members[0]).law.n
    c = arr["c0_prime"]
    ordered = all(np.all(np.diff(row[np.isfinite(row)]) < 0) for row in c)
    dims = ("strikers", "generation")
    out = xr.Dataset(
        {
            **{k: (dims, v) for k, v in arr.items()},
            "settle_to_gap": (dims, ratio),
            "grains": (("strikers",), np.array(grains, dtype=np.int32)),
        },
        coords={
            "strikers": ("strikers", np.array(sorted(ks), dtype=np.int32)),
            "generation": ("generation", np.arange(1, kmax + 1, dtype=np.int32)),
        },
    )
    max_ratio = float(np.nanmax(ratio)) if np.isfinite(ratio).any() else math.nan
    out.attrs.update(
        {
            **so.common_attrs(so.FIT_WINDOW),
            **so.run_attrs(ds),
            "c0_prime_travelling_wave": C0_prime_if_all_energy(n),
            "max_settle_to_gap": max_ratio,
            "max_abs_settle": float(np.nanmax(np.abs(arr["c0_prime_settle"]))),
            "settle_to_gap_limit": SETTLE_TO_GAP_LIMIT,
            "settled": int(max_ratio < SETTLE_TO_GAP_LIMIT),
            "hierarchy_ordered": int(ordered),
            "settle_note": (
                "speeds have settled: the change of C0' between the late window and the adjacent earlier "
                f"window ({so.FIT_WINDOW} contacts each) is at most max_settle_to_gap times the C0' gap between "
                "neighbouring hierarchy levels"
            ),
        }
    )
    return out
