"""single_soliton: ``VARIABLES`` and ``analyse`` (see the package's docstring)."""

from __future__ import annotations

import numpy as np
import xarray as xr

from pipeline.analysis import pulse_shape as ps
from pipeline.analysis import solitons as so
from pipeline.analysis import travelling_wave as tw
from pipeline.store import members
from pipeline.store.variables import Variable, shared

_E = "m (2R)^2 / time^2"
EXTENT_FRACTION = 1e-3
"""Compression above this fraction of the profile's maximum counts in the pulse's ``extent``."""

VARIABLES = {
    **shared("compression_time"),
    "amplitude": Variable((), "grain diameters", "mean peak compression over the late speed window"),
    "speed": Variable((), "grain diameters per time unit", "late-window speed of the soliton"),
    "speed_uncertainty": Variable((), "grain diameters per time unit", "sqrt(stderr^2 + settle^2) of speed"),
    "amplitude_eq4": Variable((), "grain diameters", "Eq. (4): ((n+1) m v0^2 / (2P))^(1/(n+1))"),
    "energy_fraction": Variable(
        (), "1", "energy of the solitary wave of the measured amplitude / the striker's 1/2 m v0^2"
    ),
    "c0_prime": Variable((), "1", "C0' of Eq. (5) from the late-window speed"),
    "c0_prime_eq6": Variable((), "1", "C0' of Eq. (6): C0 ((n+1)/2)^((n-1)/(2(n+1)))"),
    "c0_prime_all_energy": Variable((), "1", "C0' of the solitary wave carrying the striker's energy"),
    "width": Variable(
        ("compression_time",), "grain diameters", "half-maximum width of the compression profile"
    ),
    "width_offset": Variable(
        ("compression_time",), "grain diameters", "where the profile's maximum lies between two contacts"
    ),
    "width_travelling_wave": Variable(
        ("phase",), "grain diameters", "half-maximum width of the solitary wave sampled once per grain"
    ),
    "offset_travelling_wave": Variable(
        ("phase",), "grain diameters", "where the sampled solitary wave's maximum lies between two samples"
    ),
    "extent": Variable((), "1", "mean number of contacts with compression above 1e-3 of the maximum"),
    "ke_swing": Variable(("cycle",), _E, "peak-to-trough swing of the kinetic energy in each cycle"),
    "ke_swing_time": Variable(("cycle",), "time units", "time of the cycle's kinetic-energy maximum"),
    "ke_swing_contact": Variable(("cycle",), "1", "the soliton's contact at the cycle's maximum"),
    "ke_swing_steady": Variable((), _E, "median swing over the second half of the cycles"),
    "phase": Variable(("phase",), "grain diameters", "offset of the sampling grid (fraction of a grain)"),
    "cycle": Variable(("cycle",), "1", "kinetic-energy cycle (0: the first after the impact)"),
}


# ------------------------------------------------------------------------------ analysis


def analyse(raws: dict[str, xr.Dataset]) -> xr.Dataset:
    """Amplitude against Eq. (4), width, kinetic-energy swings (see the module docstring)."""
    (group,) = raws.values()
    ds = members.run(group)
    phys = so.physics_of(group)
    scene = members.scene(group)
    n, P = phys.law.n, phys.law.P
    m0 = float(scene["strikers"]["mass"])
    (tr,) = so.primaries(group, 0, 1)[1]
    fit = so.asymptotic_speed(tr, so.FIT_WINDOW, 0)
    keep = (tr.contact >= fit.first) & (tr.contact <= fit.last)
    A = float(np.mean(tr.amplitude[keep]))
    striker_energy = 0.5 * m0 * phys.v0**2
    wave = tw.solitary_wave(n, P, phys.grain_mass, A)
    comp = np.asarray(ds["compression"].values, dtype=float)
    peak = comp.max(axis=1, keepdims=True)
    t_e = np.asarray(ds["energy_time"].values, dtype=float)
    t_sw, swing = ps.cycle_swings(t_e, np.asarray(ds["kinetic_energy"].values, dtype=float))
    contact_sw = np.interp(t_sw, tr.time, tr.contact.astype(float), left=np.nan)
    out = xr.Dataset(
        {
            "amplitude": ((), A),
            "speed": ((), fit.speed),
            "speed_uncertainty": ((), fit.uncertainty),
            "amplitude_eq4": ((), ((n + 1.0) * m0 * phys.v0**2 / (2.0 * P)) ** (1.0 / (n + 1.0))),
            "energy_fraction": ((), tw.energy_constant(n) * P * A ** (n + 1.0) / striker_energy),
            "c0_prime": ((), phys.c0_prime(fit.speed)),
            "c0_prime_eq6": ((), tw.C0_prime_eq6(n)),
            "c0_prime_all_energy": ((), tw.C0_prime_if_all_energy(n)),
            "width": (("compression_time",), np.array([ps.half_max_width(r) for r in comp])),
            "width_offset": (("compression_time",), np.array([ps.peak_offset(r) for r in comp])),
            "width_travelling_wave": (("phase",), ps.sampled_widths(wave.profile, wave.points_per_grain)),
            "offset_travelling_wave": (("phase",), ps.sampled_offsets(wave.profile, wave.points_per_grain)),
            "extent": ((), float(np.mean(np.sum(comp > EXTENT_FRACTION * peak, axis=1)))),
            "ke_swing": (("cycle",), swing),
            "ke_swing_time": (("cycle",), t_sw),
            "ke_swing_contact": (("cycle",), contact_sw),
            "ke_swing_steady": ((), float(np.median(swing[swing.size // 2 :]))),
        },
        coords={
            "compression_time": ("compression_time", np.asarray(ds["compression_time"].values, dtype=float)),
            "phase": ("phase", np.arange(wave.points_per_grain) / wave.points_per_grain),
            "cycle": ("cycle", np.arange(swing.size, dtype=np.int32)),
        },
    )
    out.attrs.update(
        {**so.common_attrs(so.FIT_WINDOW), **so.run_attrs(group), "extent_fraction": EXTENT_FRACTION}
    )
    return out
