"""Beats of the kinetic energy when two solitons propagate, initial gap Delta x12 = 0, 0.1,
0.2, 0.3 (rows a-d).  Left: KE against time with the Hilbert envelope of its oscillation in the
steady window; right: the KE spectrum there, with the two lines and the speeds c1, c2 of the
solitons (expected at f = c / lambda, lambda = 1 grain diameter).

Runs ``fig7.yaml``: one group, two strikers, the gap swept (dim ``member``, coordinate ``gap``),
with the kinetic energy and the compression peaks.  Derived on ``member`` (first) and ``time``,
``frequency`` (a common grid), ``line`` (1 = higher frequency) or ``soliton`` (1 = first
generated): the KE with its envelope, its spectrum, the two lines f1 > f2, the speeds c1 > c2,
the beat frequency from the envelope, and the comparisons f_i vs c_i / lambda and beat vs
f1 - f2 vs (c1 - c2) / lambda.

Units: m = 1, P = 10, grain diameter 2R = 1; time in the resulting unit; frequencies in cycles per
time unit.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from pipeline.analysis import energy_lines as el
from pipeline.analysis import solitons as so
from pipeline.analysis import spectra as sp
from pipeline.publish.claims import SIGMAS, Claim, Measurement, within_tolerance, worst_agreement
from pipeline.publish.plotting import TIME_LABEL, save_figure
from pipeline.publish.text import PAREN_NOTE, fixed, paren, table, value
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
    ds.attrs.update({"analysis": "figures/fig7.py: analyse"})
    return ds


# ------------------------------------------------------------------------------ page


def numbers(ds: xr.Dataset) -> list[str]:
    """Per gap: the two lines, the beat frequency, f1 - f2, (c1 - c2)/lambda, the beat period and
    the beats in the window."""
    rows = []
    for i in range(ds.sizes["member"]):
        d = ds.isel(member=i)
        rows.append(
            [
                f"{float(d['gap'].values):g}",
                paren(value(d, "line_frequency", line=1), value(d, "line_frequency_uncertainty", line=1), 7),
                paren(value(d, "line_frequency", line=2), value(d, "line_frequency_uncertainty", line=2), 7),
                paren(value(d, "beat_frequency"), value(d, "beat_frequency_uncertainty"), 7),
                paren(value(d, "line_difference"), value(d, "line_difference_uncertainty"), 7),
                paren(
                    value(d, "speed_difference_frequency"),
                    value(d, "speed_difference_frequency_uncertainty"),
                    7,
                ),
                fixed(value(d, "beat_period"), 3),
                fixed(value(d, "beats_in_window"), 1),
            ]
        )
    return [
        *table(
            [
                "Δx12",
                "f1",
                "f2",
                "beat frequency",
                "f1 − f2",
                "(c1 − c2)/λ",
                "beat period",
                "beats in window",
            ],
            rows,
        ),
        "",
        "Frequencies in cycles per time unit: f1, f2 the two lines of the KE spectrum; the beat frequency "
        "from the Hilbert envelope of the KE (independent of the lines); c1, c2 the speeds of the two "
        "solitons from their peak arrival times, λ = 1 grain diameter. " + PAREN_NOTE,
    ]


# ------------------------------------------------------------------------------ claims


def beat_measure(ds: xr.Dataset, *, sigmas: float) -> Measurement:
    """Beat frequency vs f1 - f2 of the two KE lines (cycles per time unit), the run furthest from
    agreement (in units of its combined uncertainty)."""
    b = np.atleast_1d(ds["beat_frequency"].values).astype(float)
    db = np.atleast_1d(ds["beat_frequency_uncertainty"].values).astype(float)
    d = np.atleast_1d(ds["line_difference"].values).astype(float)
    dd = np.atleast_1d(ds["line_difference_uncertainty"].values).astype(float)
    sigma = np.hypot(db, dd)
    k, z = worst_agreement(b, d, sigma)
    gap = f"gap {float(ds['gap'].values[k]):g}" if "gap" in ds.coords else f"run {k}"
    return Measurement(
        float(b[k]),
        float(db[k]),
        "1 / time unit",
        expected=float(d[k]),
        tolerance=sigmas * float(sigma[k]),
        note=f"worst of {b.size} runs ({gap}, z = {z[k]:.2f})",
    )


CLAIMS = [
    Claim(
        id="fig7-beats",
        kind="by construction",
        construction="two (or three) steady pulses make spectral lines at their speeds (λ = 1), and two lines beat at their difference for any model of this form; what could fail -- the distinct speeds -- other claims check",
        paper_words="These different velocities will give rise to the oscillations of kinetic energy with different "
        "frequencies. Two neighboring frequency oscillations make beats as a function of the difference "
        "in frequencies.",
        measure=beat_measure,
        check=within_tolerance,
        tolerance_text="3 × the combined uncertainty of the beat frequency (Hilbert envelope) and of f1 − f2 (two-line "
        "fit) in the run that agrees worst: the two are measured independently from the same series",
        where="Sec. III C; Fig. 7",
        expected_text="f1 − f2",
        choices={"sigmas": SIGMAS},
    ),
]


# ------------------------------------------------------------------------------ drawing

ENERGY = "kinetic energy\n(m = 1, 2R = 1)"
LETTERS = "abcdefgh"


def _trace(ax: plt.Axes, d: xr.Dataset, i: int) -> None:
    t = d["time"].values
    ke = d["kinetic_energy"].values[i]
    ax.plot(t, ke, color="k", lw=0.35)
    ax.plot(t, d["ke_envelope_upper"].values[i], color="tab:red", lw=1.0, label="Hilbert envelope")
    ax.plot(t, d["ke_envelope_lower"].values[i], color="tab:red", lw=1.0)
    w0, w1 = float(d["window_start"][i]), float(d["window_end"][i])
    ax.axvspan(w0, w1, color="0.92", zorder=0, label="steady window")
    steady = ke[(t >= w0) & (t <= w1)]
    lo, hi = steady.min(), steady.max()
    ax.set_ylim(lo - 0.6 * (hi - lo), hi + 0.9 * (hi - lo))
    ax.set_xlim(0, t[-1])
    fb, dfb = float(d["beat_frequency"][i]), float(d["beat_frequency_uncertainty"][i])
    dl = float(d["line_difference"][i])
    ax.text(
        0.045,
        0.97,
        f"Δx12 = {float(d['gap'][i]):.1f}:  beat {fb:.5f} ± {dfb:.0e} "
        f"(period {float(d['beat_period'][i]):.2f}),  f1 − f2 = {dl:.5f}",
        transform=ax.transAxes,
        va="top",
        fontsize=8,
        bbox={"fc": "white", "ec": "none", "alpha": 0.8},
    )
    ax.set_ylabel(ENERGY, fontsize=8)


def _spectrum(ax: plt.Axes, d: xr.Dataset, i: int) -> None:
    f = d["frequency"].values
    ax.plot(f, d["ke_spectrum"].values[i], color="k", lw=0.8)
    for k, color in ((0, "tab:blue"), (1, "tab:orange")):
        ax.axvline(
            float(d["soliton_speed"][i, k]),
            color=color,
            ls="--",
            lw=0.8,
            label=f"c{k + 1} = {float(d['soliton_speed'][i, k]):.4f}",
        )
        fl = float(d["line_frequency"][i, k])
        ax.plot(fl, float(d["line_amplitude"][i, k]), "v", color=color, ms=5, label=f"f{k + 1} = {fl:.4f}")
    ax.legend(fontsize=6, loc="upper left", frameon=False, ncol=1)
    ax.set_ylabel("KE spectrum", fontsize=8)
    ax.set_ylim(0, 1.35 * float(d["ke_spectrum"].values[i].max()))
    ax.tick_params(labelsize=7)


def plot(derived: xr.Dataset, stem_path: Path) -> list[Path]:
    """Write ``<stem_path>.png`` and ``.pdf``; returns their paths."""
    n = derived.sizes["member"]
    fig, axes = plt.subplots(
        n, 2, figsize=(11, 2.1 * n + 0.6), sharex="col", gridspec_kw={"width_ratios": [3.3, 1]}, squeeze=False
    )
    for i in range(n):
        _trace(axes[i, 0], derived, i)
        _spectrum(axes[i, 1], derived, i)
        axes[i, 0].text(
            0.006,
            0.97,
            f"({LETTERS[i]})",
            transform=axes[i, 0].transAxes,
            fontsize=11,
            fontweight="bold",
            va="top",
        )
    axes[0, 0].legend(loc="upper right", fontsize=7, frameon=False)
    axes[-1, 0].set_xlabel(TIME_LABEL)
    axes[-1, 1].set_xlabel("frequency (cycles per time unit)\n(dashed: c / λ, λ = 1 diameter)", fontsize=8)
    fig.suptitle("Fig. 7: beats of the kinetic energy, two strikers (v01 = v02 = 1), 200 grains", fontsize=10)
    fig.tight_layout()
    return save_figure(fig, stem_path)
