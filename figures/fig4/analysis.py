"""Fig. 4's derived dataset: the secondary soliton of every run of the gap sweep.

Derived: ``compression`` (gap, compression_time, contact);
``arrival_time``, ``peak_amplitude``, ``speed`` (gap, soliton, contact) for soliton "21", "22",
"secondary"; per gap ``generation_contact`` (fractional), ``first_resolved_contact``,
``detachment_contact`` (fractional), ``detachment_first_contact`` (integer),
``secondary_max_amplitude``, ``secondary_amplitude_ratio`` (to the 2nd primary's median
amplitude), ``trough_ratio`` (gap, contact), ``detachment_contact_by_fraction`` (gap,
trough_fraction); per (gap, primary) the speed table (``c0_prime``, ``settled_contact``,
``speed_max_contact``, ...) of the two primaries over a late window of FIT_WINDOW // 2 contacts
ending END_MARGIN contacts before the chain's end.  Contact j lies between grain j-1 and grain
j, contact 0 = impact point; lengths in grain diameters, times in time units.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from pipeline.analysis import secondary as sec
from pipeline.analysis import solitons as so
from pipeline.store.variables import Variable, shared

DETACH_FRACTIONS = (0.5, 0.25, 0.1, 0.05)
"""Other fractions reported for the detachment's sensitivity."""
LABELS = ("21", "22", "secondary")
"""Solitons of the track variables: the two primaries and the secondary soliton."""
PRIMARIES = ("21", "22")

VARIABLES = {
    **sec.case_variables("gap"),
    "compression": Variable(
        ("gap", "compression_time", "contact"), "grain diameters", "compression (overlap) at contact"
    ),
    **shared("gap", "contact", "compression_time"),
    "trough_fraction": Variable(
        ("trough_fraction",), "1", "trough-to-peak fraction of the detachment criterion"
    ),
}
"""The label coordinates ``soliton`` and ``primary`` carry a long name only (set in :func:`analyse`)."""


def analyse(raws: dict[str, xr.Dataset]) -> xr.Dataset:
    """The secondary soliton of every run of the gap sweep (see the module docstring)."""
    (ds,) = raws.values()
    members = so.members_of(ds)
    gaps = [float(ds["gap"].values[m]) for m in members]
    contacts = ds["contact"].values
    cases = [sec.secondary_case(ds, m, contacts, DETACH_FRACTIONS, len(LABELS)) for m in members]
    data = sec.case_data(cases, "gap")
    comp = ds["compression"]
    data["compression"] = (tuple("gap" if d == "member" else d for d in comp.dims), comp.values)
    out = xr.Dataset(
        data,
        coords={
            "gap": ("gap", np.array(gaps)),
            "soliton": ("soliton", list(LABELS), {"long_name": "soliton label"}),
            "primary": ("primary", list(PRIMARIES), {"long_name": "primary soliton label"}),
            "trough_fraction": ("trough_fraction", np.array(DETACH_FRACTIONS)),
            "contact": ("contact", contacts),
            "compression_time": ("compression_time", ds["compression_time"].values),
        },
    )
    out.attrs.update(
        {
            **so.common_attrs(so.FIT_WINDOW // 2),
            **so.run_attrs(ds),
            **sec.DEFINITIONS,
            "grains": so.physics_of(ds, members[0]).grains,
        }
    )
    return out
