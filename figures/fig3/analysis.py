"""Fig. 3's derived dataset: the tracks and speed tables of every primary soliton.

On (soliton, contact), contact 0 = impact point: ``peak_amplitude`` (grain
diameters), ``speed`` (grain diameters per time unit) and ``arrival_time`` of every primary
soliton; per soliton the speed table (late window of ``so.FIT_WINDOW`` contacts), with
``settled_contact`` (end of the transient) and ``speed_max_contact``.  Coordinates on soliton:
the label kq ("11", "21", ...: q-th generated of k strikers), ``strikers`` and ``generation``.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from pipeline.analysis import soliton_tables as st
from pipeline.analysis import solitons as so
from pipeline.analysis import speed_amplitude as sa
from pipeline.analysis.travelling_wave import speed_at_amplitude
from pipeline.store.variables import Variable, shared

VARIABLES = {
    **st.track_variables(("soliton", "contact")),
    **st.speed_variables(("soliton",)),
    "soliton": Variable(("soliton",), None, "soliton label kq (k strikers, q-th generated)"),
    **shared(
        "strikers", "generation", "contact", dims={"strikers": ("soliton",), "generation": ("soliton",)}
    ),
    "window_amplitude": Variable(
        ("soliton",), "grain diameters", "mean peak compression over the late fit window"
    ),
    "window_amplitude_std": Variable(
        ("soliton",),
        "grain diameters",
        "sample standard deviation of the peak compression over the late fit window",
    ),
    "travelling_wave_speed": Variable(
        ("soliton",),
        "grain diameters per time unit",
        "speed of the lattice's exact solitary wave of amplitude window_amplitude (Eq. 3)",
    ),
}


def analyse(raws: dict[str, xr.Dataset]) -> xr.Dataset:
    """Tracks and speed tables of the primary solitons of every k (see the module docstring)."""
    (ds,) = raws.values()
    members = so.members_of(ds)
    ks = [so.physics_of(ds, m).strikers for m in members]
    contacts = np.arange(0, max(so.physics_of(ds, m).grains for m in members), dtype=np.int32)
    tracks, labels, kk, qq, laws = [], [], [], [], []
    speeds = st.SpeedTable()
    for i in np.argsort(ks):
        m = members[i]
        phys = so.physics_of(ds, m)
        _, prim = so.primaries(ds, m, phys.strikers)
        for q, tr in enumerate(prim):
            tracks.append(tr)
            labels.append(so.soliton_label(phys.strikers, q + 1))
            kk.append(phys.strikers)
            qq.append(q + 1)
            laws.append(phys)
            speeds.add(tr, phys, so.FIT_WINDOW, 0, so.SETTLE_TOLERANCE)
    arrays = st.track_arrays(tracks, contacts)
    table = speeds.arrays()
    window = [
        sa.window_amplitude(
            arrays["peak_amplitude"][i], contacts, table["fit_first_contact"][i], table["fit_last_contact"][i]
        )
        for i in range(len(tracks))
    ]
    c_tw = [
        speed_at_amplitude(ph.law.n, ph.law.P, ph.grain_mass, a) if np.isfinite(a) else np.nan
        for ph, (a, _) in zip(laws, window)
    ]
    out = xr.Dataset(
        {
            **{k: (("soliton", "contact"), v) for k, v in arrays.items()},
            **{k: (("soliton",), v) for k, v in table.items()},
            "window_amplitude": (("soliton",), np.array([a for a, _ in window])),
            "window_amplitude_std": (("soliton",), np.array([s for _, s in window])),
            "travelling_wave_speed": (("soliton",), np.array(c_tw, dtype=float)),
        },
        coords={
            "soliton": ("soliton", labels),
            "strikers": ("soliton", np.array(kk, dtype=np.int32)),
            "generation": ("soliton", np.array(qq, dtype=np.int32)),
            "contact": ("contact", contacts),
        },
    )
    out.attrs.update({**so.common_attrs(so.FIT_WINDOW), **so.run_attrs(ds)})
    return out
