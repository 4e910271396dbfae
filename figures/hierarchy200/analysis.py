"""hierarchy200: ``VARIABLES`` and ``analyse`` (see the package's docstring)."""

from __future__ import annotations

import numpy as np
import xarray as xr

from pipeline.analysis import soliton_tables as st
from pipeline.analysis import solitons as so
from pipeline.analysis.hierarchy import neighbour_gaps, strength_ratios
from pipeline.analysis.speed_amplitude import amplitude_constant
from pipeline.analysis.travelling_wave import C0
from pipeline.store.variables import Variable, shared

SETTLE_TO_GAP_LIMIT = 0.05
"""A speed counts as settled when |settle| is below this fraction of the C0' gap to the
neighbouring hierarchy level(s) (the limit Fig. 2 uses)."""
NUMERIC_FLOOR = 1e-6
"""Relative error floor of a C0 comparison: the largest error budget the one-striker
travelling-wave comparison allows (``single-c0-travelling-wave``), covering step and rounding."""

_DIMS = ("strikers", "generation")
VARIABLES = {
    **shared("strikers", "generation"),
    **st.speed_variables(_DIMS),
    "settle_to_gap": Variable(_DIMS, "1", "|settle| / C0' gap to the neighbouring level"),
    "eq3_c0": Variable(_DIMS, "1", "c / ((P/m)^(1/2) A^((n-1)/2)), A the mean peak compression"),
    "eq3_amplitude": Variable(_DIMS, "grain diameters", "mean peak compression over the late window"),
    "eq3_rel_fit": Variable(_DIMS, "1", "relative standard error of the speed"),
    "eq3_rel_settle": Variable(_DIMS, "1", "relative change of the speed from the earlier window"),
    "eq3_rel_amplitude": Variable(_DIMS, "1", "(n-1)/2 x relative change of A from the earlier window"),
    "extra_track_ratio": Variable(("strikers",), "1", "strength of the (k+1)-th track / the k-th (0: none)"),
    "primary_step_ratio": Variable(("strikers",), "1", "smallest strength(q+1)/strength(q) of the primaries"),
    "c0_travelling_wave": Variable((), "1", "C0 of the lattice's exact solitary wave"),
}


# ------------------------------------------------------------------------------ analysis


def analyse(raws: dict[str, xr.Dataset]) -> xr.Dataset:
    """Speed table, Eq. (3)'s constant and track strengths of every k (module docstring)."""
    (ds,) = raws.values()
    members = so.members_of(ds)
    ks = [so.physics_of(ds, m).strikers for m in members]
    kmax = max(ks)
    speeds = st.SpeedTable()
    eq3 = {
        k: np.full((len(ks), kmax), np.nan)
        for k in ("c0", "amplitude", "rel_fit", "rel_settle", "rel_amplitude")
    }
    extra, step = [], []
    for row, i in enumerate(np.argsort(ks)):
        phys = so.physics_of(ds, members[i])
        tracks, prim = so.primaries(ds, members[i], phys.strikers)
        e, s = strength_ratios(tracks, phys.strikers)
        extra.append(e)
        step.append(s)
        for q in range(kmax):
            speeds.add(prim[q] if q < len(prim) else None, phys, so.FIT_WINDOW, 0, so.SETTLE_TOLERANCE)
            if q < len(prim):
                a = amplitude_constant(prim[q], so.FIT_WINDOW, phys.law.n, phys.law.P, phys.grain_mass)
                for k in eq3:
                    eq3[k][row, q] = getattr(a, k)
    arr = speeds.arrays((len(ks), kmax))
    n = so.physics_of(ds, members[0]).law.n
    out = xr.Dataset(
        {
            **{k: (_DIMS, v) for k, v in arr.items()},
            "settle_to_gap": (_DIMS, np.abs(arr["c0_prime_settle"]) / neighbour_gaps(arr["c0_prime"])),
            **{f"eq3_{k}": (_DIMS, v) for k, v in eq3.items()},
            "extra_track_ratio": (("strikers",), np.array(extra)),
            "primary_step_ratio": (("strikers",), np.array(step)),
            "c0_travelling_wave": ((), C0(n)),
        },
        coords={
            "strikers": ("strikers", np.array(sorted(ks), dtype=np.int32)),
            "generation": ("generation", np.arange(1, kmax + 1, dtype=np.int32)),
        },
    )
    out.attrs.update({**so.common_attrs(so.FIT_WINDOW), **so.run_attrs(ds)})
    return out
