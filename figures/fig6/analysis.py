"""Fig. 6's derived dataset: the energy exchange of one steady soliton.

The KE series and its spectrum in the steady window; its frequency f, the
soliton speed c and lambda = c / f (the paper: 1 grain diameter); the KE at the extrema a, b, c
(cycle) of one steady cycle and the velocity profiles there (cycle, grain).

Units: m = 1, P = 10, grain diameter 2R = 1; time in the resulting unit; frequencies in cycles per
time unit; grains counted from 0 at the struck end (the paper counts from 1, so its grains 21 and
22 are our 20 and 21).
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from pipeline.analysis import energy_lines as el
from pipeline.analysis import pulse_shape
from pipeline.analysis import solitons as so
from pipeline.analysis import spectra as sp
from pipeline.analysis.travelling_wave import solitary_wave
from pipeline.store import members
from pipeline.store.variables import Variable, shared

_F = sp.FREQUENCY_UNITS
_C = sp.SPEED_UNITS
_E = sp.ENERGY_UNITS

VARIABLES = {
    "kinetic_energy": Variable(("time",), _E, "kinetic energy (chain and striker)"),
    "ke_spectrum": Variable(
        ("frequency",), _E, "amplitude spectrum of the detrended KE in the steady window (Hann)"
    ),
    "ke_frequency": Variable((), _F, "KE oscillation frequency f (least-squares line)"),
    "ke_frequency_uncertainty": Variable((), _F, "uncertainty of f: sqrt(fit se^2 + half-window split^2)"),
    "ke_frequency_se": Variable((), _F, "formal least-squares standard error of f"),
    "ke_frequency_split": Variable((), _F, "half the difference of f on the two half-windows"),
    "ke_frequency_resolution": Variable((), _F, "Rayleigh resolution 1/T of the window"),
    "ke_frequency_periodogram": Variable((), _F, "interpolated periodogram peak of the KE"),
    "ke_oscillation_amplitude": Variable((), _E, "amplitude of the KE oscillation at f"),
    "ke_mean": Variable((), _E, "mean KE in the steady window"),
    "potential_energy": Variable(("time",), _E, "potential (elastic) energy of all contacts"),
    "pe_frequency": Variable((), _F, "PE oscillation frequency (least-squares line, steady window)"),
    "pe_frequency_uncertainty": Variable((), _F, "uncertainty of pe_frequency: sqrt(fit se^2 + split^2)"),
    "pe_oscillation_amplitude": Variable((), _E, "amplitude of the PE oscillation at pe_frequency"),
    "total_energy_mean": Variable((), _E, "mean total energy in the steady window"),
    "profile_effective_grains": Variable(
        ("cycle",), "1", "evenness of the positive velocities v+: (sum v+)^2 / sum v+^2 (grains sharing them)"
    ),
    "soliton_speed": Variable((), _C, "soliton speed c from peak arrival times in the window"),
    "soliton_speed_uncertainty": Variable((), _C, "standard error of c (line fit)"),
    "soliton_amplitude": Variable((), "grain diameters", "peak compression of the soliton in the window"),
    "wavelength": Variable((), "grain diameters", "lambda = c / f (paper: 1 grain diameter)"),
    "wavelength_uncertainty": Variable((), "grain diameters", "uncertainty of lambda (propagated)"),
    "window_start": Variable((), "time units", "start of the steady window"),
    "window_end": Variable((), "time units", "end of the steady window"),
    "window_start_contact": Variable((), "1", "contact of the soliton at window start"),
    "window_end_contact": Variable((), "1", "contact of the soliton at window end"),
    "cycle_time": Variable(("cycle",), "time units", "times a, b, c: KE maximum, minimum, maximum"),
    "cycle_kinetic_energy": Variable(("cycle",), _E, "KE at a, b, c (refined extrema)"),
    "velocity_profile": Variable(("cycle", "grain"), _C, "grain velocity at a, b, c"),
    "profile_kinetic_energy": Variable(("cycle",), _E, "KE of the recorded grains at a, b, c"),
    "profile_top2_fraction": Variable(
        ("cycle",), "1", "share of the positive velocity carried by the two fastest grains"
    ),
    "ke_peak_to_peak": Variable((), _E, "KE oscillation peak to peak: max(KE(a), KE(c)) - KE(b)"),
    "travelling_wave_ke_peak_to_peak": Variable(
        (),
        _E,
        "the same for the exact solitary wave of the measured amplitude "
        "(pipeline.analysis.travelling_wave, lattice sums)",
    ),
    "profile_top2_grains": Variable(
        ("cycle", "pair"), "1", "the two fastest grains at a, b, c (0 = struck end)"
    ),
    **shared("time", "frequency", "grain"),
}
"""The coordinate ``cycle`` (labels a, b, c) carries only a long name, set by :func:`analyse`."""


def analyse(raws: dict[str, xr.Dataset]) -> xr.Dataset:
    """The KE oscillation of one soliton, its frequency, the soliton speed, lambda = c/f, and the
    velocity profiles at the KE maximum, minimum, maximum (a, b, c) of one steady cycle.

    The profiles are taken at the refined KE extrema by cubic interpolation in time of the
    recorded field (one pass: no second run at the extremum times is needed; Fig. 6 samples the
    field ~95 times per KE period)."""
    (group,) = raws.values()
    raw = members.run(group)
    tracks = so.primary_tracks(*so.member_peaks(raw), 1)
    s = el.steady_lines(raw, tracks, sp.chain_grains(group), band=(0.2, 2.0))
    t, ke, w, m, (line,) = s.time, s.energy, s.window, s.steady, s.lines
    (c,), (c_se,) = s.speed, s.speed_uncertainty
    pe, total = (
        raw[k].values[np.isfinite(raw["kinetic_energy"].values)] for k in ("potential_energy", "total_energy")
    )
    (pe_line,) = sp.measure_lines(t[m], pe[m], 1, s.band, harmonics=sp.HARMONICS)
    f, df = line.frequency, line.uncertainty
    (lam,), (dlam,) = s.wavelength, s.wavelength_uncertainty
    freq, amp = sp.spectrum(t[m], ke[m])
    keep = freq <= 4.0 * f
    # the steady cycle inside the velocity field window
    vt = raw["velocity_time"].values
    grain = raw["grain"].values
    tc, kc = sp.cycle_extrema(t, ke, float(vt[0]), float(vt[-1]), 1.0 / f)
    if tc[0] < w.start or tc[-1] > w.end:
        raise ValueError(
            f"the cycle a-c ({tc[0]:.4g}..{tc[-1]:.4g}) is not in the steady window "
            f"[{w.start:.4g}, {w.end:.4g}]; move the velocity field window"
        )
    prof = sp.profiles_at(vt, raw["velocity"].values, tc)
    pos = np.maximum(prof, 0.0)
    top2 = np.sort(pos, axis=1)[:, -2:].sum(axis=1) / pos.sum(axis=1)
    top_grains = np.sort(grain[np.argsort(-prof, axis=1)[:, :2]], axis=1)
    lead = tracks[0]
    amp_at = lead.amplitude[(lead.contact >= w.start_contact) & (lead.contact <= w.end_contact)]
    # the exact solitary wave of the measured amplitude, with the run's law and grain mass
    scene = members.scene(group)
    law, mass = scene["law"], float(scene["chain"]["mass"])
    tw_pp = solitary_wave(
        float(law["n"]), float(law["P"]), mass, float(np.mean(amp_at))
    ).lattice_ke_peak_to_peak()
    ds = xr.Dataset(
        {
            "kinetic_energy": (("time",), ke),
            "ke_spectrum": (("frequency",), amp[keep]),
            "ke_frequency": ((), f),
            "ke_frequency_uncertainty": ((), df),
            "ke_frequency_se": ((), line.se),
            "ke_frequency_split": ((), line.split),
            "ke_frequency_resolution": ((), line.resolution),
            "ke_frequency_periodogram": ((), line.periodogram_frequency),
            "ke_oscillation_amplitude": ((), line.amplitude),
            "ke_mean": ((), float(np.mean(ke[m]))),
            "potential_energy": (("time",), pe),
            "pe_frequency": ((), pe_line.frequency),
            "pe_frequency_uncertainty": ((), pe_line.uncertainty),
            "pe_oscillation_amplitude": ((), abs(pe_line.amplitude)),
            "total_energy_mean": ((), float(np.mean(total[m]))),
            "profile_effective_grains": (("cycle",), pulse_shape.effective_grains(prof)),
            "soliton_speed": ((), c),
            "soliton_speed_uncertainty": ((), c_se),
            "soliton_amplitude": ((), float(np.mean(amp_at))),
            "wavelength": ((), lam),
            "wavelength_uncertainty": ((), dlam),
            "window_start": ((), w.start),
            "window_end": ((), w.end),
            "window_start_contact": ((), w.start_contact),
            "window_end_contact": ((), w.end_contact),
            "cycle_time": (("cycle",), tc),
            "cycle_kinetic_energy": (("cycle",), kc),
            "velocity_profile": (("cycle", "grain"), prof),
            "profile_kinetic_energy": (("cycle",), 0.5 * np.sum(prof**2, axis=1)),
            "profile_top2_fraction": (("cycle",), top2),
            "ke_peak_to_peak": ((), float(max(kc[0], kc[2]) - kc[1])),
            "travelling_wave_ke_peak_to_peak": ((), tw_pp),
            "profile_top2_grains": (("cycle", "pair"), top_grains.astype(np.int32)),
        },
        coords={
            "time": ("time", t),
            "frequency": ("frequency", freq[keep]),
            "cycle": ("cycle", np.array(["a", "b", "c"]), {"long_name": "point of the cycle"}),
            "grain": ("grain", grain.astype(np.int32)),
        },
    )
    ds.attrs.update(
        {
            "analysis": "figures/fig6/analysis.py: analyse",
            "integrator": raw.attrs.get("integrator", ""),
            "dt": raw.attrs.get("dt", np.nan),
        }
    )
    return ds
