"""fig7: ``VARIABLES`` and ``analyse`` (see the package's docstring)."""

from __future__ import annotations

import numpy as np
import xarray as xr

from pipeline.analysis import energy_lines as el
from pipeline.analysis import solitons as so
from pipeline.analysis import spectra as sp
from pipeline.store import members
from pipeline.store.variables import Variable, shared

SPECTRUM_GRID = 5e-4
"""Frequency step (cycles per time unit) of the common grid the spectra are stored on."""
WAVELENGTH = 1.0
"""The paper's lambda (grain diameters), used to predict the lines from the speeds."""

_F = sp.FREQUENCY_UNITS
_C = sp.SPEED_UNITS
_E = sp.ENERGY_UNITS
_M = ("member",)

VARIABLES = {
    "kinetic_energy": Variable((*_M, "time"), _E, "kinetic energy (chain and strikers)"),
    "ke_envelope_upper": Variable(
        (*_M, "time"), _E, "KE trend + Hilbert envelope of its band-passed oscillation"
    ),
    "ke_envelope_lower": Variable(
        (*_M, "time"), _E, "KE trend - Hilbert envelope of its band-passed oscillation"
    ),
    "line_frequency": Variable((*_M, "line"), _F, "the two KE lines (least squares), line 1 the higher"),
    "line_frequency_uncertainty": Variable(
        (*_M, "line"), _F, "uncertainty of the lines: sqrt(fit se^2 + split^2)"
    ),
    "line_amplitude": Variable((*_M, "line"), _E, "amplitude of each KE line"),
    "line_frequency_resolution": Variable(_M, _F, "Rayleigh resolution 1/T of the window"),
    "soliton_speed": Variable((*_M, "soliton"), _C, "speed of soliton 1 (leading) and 2 in the window"),
    "soliton_speed_uncertainty": Variable((*_M, "soliton"), _C, "standard error of the speeds (line fit)"),
    "soliton_amplitude": Variable(
        (*_M, "soliton"), "grain diameters", "peak compression of each soliton in the window"
    ),
    "predicted_line_frequency": Variable((*_M, "soliton"), _F, "c_i / lambda with lambda = 1 grain diameter"),
    "line_wavelength": Variable((*_M, "line"), "grain diameters", "c_i / f_i (line i paired with soliton i)"),
    "line_wavelength_uncertainty": Variable((*_M, "line"), "grain diameters", "uncertainty of c_i / f_i"),
    "line_difference": Variable(_M, _F, "f1 - f2 from the two lines"),
    "line_difference_uncertainty": Variable(_M, _F, "uncertainty of f1 - f2"),
    "speed_difference_frequency": Variable(_M, _F, "(c1 - c2) / lambda, lambda = 1 grain diameter"),
    "speed_difference_frequency_uncertainty": Variable(_M, _F, "uncertainty of (c1 - c2) / lambda"),
    "beat_frequency": Variable(_M, _F, "beat frequency: fundamental of the Hilbert envelope of the KE"),
    "beat_frequency_uncertainty": Variable(_M, _F, "uncertainty of the beat frequency"),
    "beat_minus_line_difference": Variable(_M, _F, "beat frequency - (f1 - f2)"),
    "beat_period": Variable(_M, "time units", "1 / beat frequency"),
    "beats_in_window": Variable(_M, "1", "beat periods in the steady window"),
    "window_start": Variable(_M, "time units", "start of the steady window"),
    "window_end": Variable(_M, "time units", "end of the steady window"),
    "window_start_contact": Variable(_M, "1", "contact of the last soliton to settle at window start"),
    "window_end_contact": Variable(_M, "1", "contact of the leading soliton at window end"),
    "ke_spectrum": Variable(
        (*_M, "frequency"), _E, "amplitude spectrum of the detrended KE in the steady window (Hann)"
    ),
    **shared("gap", "time", "frequency", dims={"gap": _M}),
}
"""The coordinates ``line`` and ``soliton`` (labels 1, 2) carry only a long name, set by
:func:`analyse`; ``member`` (0, 1, ...) carries none."""


# ------------------------------------------------------------------------------ analysis


def member_numbers(raw: xr.Dataset, grains: int) -> dict[str, np.ndarray | float]:
    """Every derived number of one run with two strikers (see :func:`analyse`), keyed by the
    variable names of VARIABLES without the ``member`` dim, and ``"_spectrum"``: (frequency,
    amplitude) of the KE in the steady window on the FFT's own grid."""
    t_all = raw["energy_time"].values
    tracks = so.primary_tracks(*so.member_peaks(raw), 2)
    s = el.steady_lines(raw, tracks, grains, wavelength=WAVELENGTH)
    t, ke, w, m = s.time, s.energy, s.window, s.steady
    beat, te, env = sp.beat_frequency(t[m], ke[m], s.band)
    trend = ke[m] - sp.detrend(t[m], ke[m])
    at = np.searchsorted(t_all, te)
    upper, lower = np.full(t_all.size, np.nan), np.full(t_all.size, np.nan)
    base = np.interp(te, t[m], trend)
    upper[at], lower[at] = base + env, base - env
    f, df, c, dc = s.frequency, s.frequency_uncertainty, s.speed, s.speed_uncertainty
    amp = np.array([float(np.mean(tr.amplitude[sp.in_window(tr.time, w)])) for tr in tracks])
    freq, spec = sp.spectrum(t[m], ke[m])
    return {
        "kinetic_energy": raw["kinetic_energy"].values,
        "ke_envelope_upper": upper,
        "ke_envelope_lower": lower,
        "line_frequency": f,
        "line_frequency_uncertainty": df,
        "line_amplitude": np.array([ln.amplitude for ln in s.lines]),
        "line_frequency_resolution": s.lines[0].resolution,
        "soliton_speed": c,
        "soliton_speed_uncertainty": dc,
        "soliton_amplitude": amp,
        "predicted_line_frequency": c / WAVELENGTH,
        "line_wavelength": s.wavelength,
        "line_wavelength_uncertainty": s.wavelength_uncertainty,
        "line_difference": f[0] - f[1],
        "line_difference_uncertainty": float(np.hypot(*df)),
        "speed_difference_frequency": (c[0] - c[1]) / WAVELENGTH,
        "speed_difference_frequency_uncertainty": float(np.hypot(*dc)) / WAVELENGTH,
        "beat_frequency": beat.frequency,
        "beat_frequency_uncertainty": beat.uncertainty,
        "beat_minus_line_difference": beat.frequency - (f[0] - f[1]),
        "beat_period": 1.0 / beat.frequency,
        "beats_in_window": beat.frequency * (w.end - w.start),
        "window_start": w.start,
        "window_end": w.end,
        "window_start_contact": w.start_contact,
        "window_end_contact": w.end_contact,
        "_spectrum": (freq, spec),
    }


def analyse(raws: dict[str, xr.Dataset]) -> xr.Dataset:
    """For each initial gap Delta x12 (sweep dim ``gap`` on ``member``; a single run becomes one
    member at gap 0) the numbers of :func:`member_numbers`, the spectra interpolated onto one
    grid of step ``SPECTRUM_GRID`` from 0.9 f2 to 1.1 f1 (lowest and highest line of all runs)."""
    (raw,) = raws.values()
    grains = sp.chain_grains(raw)
    rows = [member_numbers(members.run(raw, i), grains) for i in range(members.count(raw))]
    t = raw["energy_time"].values
    data = {
        name: (VARIABLES[name].dims, np.array([row[name] for row in rows]))
        for name in rows[0]
        if name != "_spectrum"
    }
    f_lo = 0.9 * min(float(row["line_frequency"][1]) for row in rows)
    f_hi = 1.1 * max(float(row["line_frequency"][0]) for row in rows)
    grid = np.arange(f_lo, f_hi, SPECTRUM_GRID)
    data["ke_spectrum"] = (
        ("member", "frequency"),
        np.array([np.interp(grid, *row["_spectrum"]) for row in rows]),
    )
    gap = raw["gap"].values if "gap" in raw.coords else np.zeros(len(rows))
    ds = xr.Dataset(
        data,
        coords={
            "member": ("member", np.arange(len(rows), dtype=np.int32)),
            "gap": ("member", np.asarray(gap, float)),
            "time": ("time", t),
            "frequency": ("frequency", grid),
            "line": ("line", np.array([1, 2], np.int32), {"long_name": "KE line (1: higher frequency)"}),
            "soliton": ("soliton", np.array([1, 2], np.int32), {"long_name": "soliton (1: first generated)"}),
        },
    )
    ds.attrs.update({"analysis": "figures/fig7/analysis.py: analyse"})
    return ds
