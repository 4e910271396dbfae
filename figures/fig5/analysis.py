"""Fig. 5's derived dataset: the speeds of both primaries at every gap.

On (gap, generation): the speed table of both primaries; the one-ball
C0'; ``deviation`` (gap) = max over both solitons of |C0'/C0'_11 - 1|; ``reach_gap``, the
smallest gap from which on the deviation stays within ``REACH_TOLERANCE``.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from pipeline.analysis import soliton_tables as st
from pipeline.analysis import solitons as so
from pipeline.analysis import speed_profiles as sp
from pipeline.analysis.travelling_wave import C0_prime_if_all_energy
from pipeline.store.variables import Variable, shared

REACH_TOLERANCE = 1e-3
"""A soliton has reached the one-ball value when |C0'/C0'_11 - 1| <= this."""

VARIABLES = {
    **st.speed_variables(("gap", "generation")),
    "speed": Variable(
        ("gap", "generation", "contact"),
        st.TRACK_ATTRS["speed"]["units"],
        st.TRACK_ATTRS["speed"]["long_name"] + " (NaN off the track)",
    ),
    "speed_single": Variable(
        ("contact",), st.TRACK_ATTRS["speed"]["units"], "speed of the one-ball soliton at the contact"
    ),
    "asymptotic_speed_single": Variable(
        (), "grain diameters per time unit", "late-window speed of the one-ball soliton"
    ),
    "fit_last_contact_single": Variable((), "1", "last contact of the one-ball soliton's late fit window"),
    "deviation": Variable(("gap",), "1", "max over both solitons of |C0'/C0'_11 - 1|"),
    "c0_prime_single": Variable((), "1", "C0' of the one-ball (single striker) soliton"),
    "c0_prime_single_uncertainty": Variable((), "1", "uncertainty of c0_prime_single"),
    "settled_contact_single": Variable(
        (), "1", "contact from which on the one-ball soliton's speed stays within settle_tolerance"
    ),
    "reach_gap": Variable(
        (),
        "grain diameters",
        "smallest Delta x12 from which on both solitons are within reach_tolerance of C0'_11",
    ),
    **shared("gap", "generation"),
}


def analyse(raws: dict[str, xr.Dataset]) -> xr.Dataset:
    """Speeds of both primaries at every gap and of the one-ball run (see the module docstring)."""
    sweep, single = raws["gap"], raws["single"]
    gaps = np.asarray(sweep["gap"].values, dtype=float)
    order = np.argsort(gaps)
    contacts = np.arange(0, max(so.physics_of(sweep, m).grains for m in so.members_of(sweep)), dtype=np.int32)
    two = sp.primary_speeds(sweep, 2, contacts, list(order))
    one = sp.primary_speeds(single, 1, contacts)
    c11 = one.table["c0_prime"][0, 0]
    dev = np.max(np.abs(two.table["c0_prime"] / c11 - 1.0), axis=1)
    dims = ("gap", "generation")
    out = xr.Dataset(
        {
            **{k: (dims, v) for k, v in two.table.items()},
            "deviation": (("gap",), dev),
            "c0_prime_single": ((), c11),
            "c0_prime_single_uncertainty": ((), one.table["c0_prime_uncertainty"][0, 0]),
            "settled_contact_single": ((), np.int32(one.table["settled_contact"][0, 0])),
            "speed": (("gap", "generation", "contact"), two.speed),
            "speed_single": (("contact",), one.speed[0, 0]),
            "asymptotic_speed_single": ((), float(one.table["asymptotic_speed"][0, 0])),
            "fit_last_contact_single": ((), np.int32(one.table["fit_last_contact"][0, 0])),
            "reach_gap": ((), sp.reach(gaps[order], dev, REACH_TOLERANCE)),
        },
        coords={
            "gap": ("gap", gaps[order]),
            "generation": ("generation", np.array([1, 2], dtype=np.int32)),
            "contact": ("contact", contacts),
        },
    )
    out.attrs.update(
        {
            **so.common_attrs(so.FIT_WINDOW),
            **so.run_attrs(sweep),
            "reach_tolerance": REACH_TOLERANCE,
            "c0_prime_travelling_wave": C0_prime_if_all_energy(one.physics[0].law.n),
            "grains": so.physics_of(sweep, 0).grains,
            "max_abs_settle": float(np.nanmax(np.abs(two.table["c0_prime_settle"]))),
        }
    )
    return out
