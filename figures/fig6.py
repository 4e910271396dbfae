"""(a) kinetic energy while one soliton propagates, inset one steady cycle with its
extrema a, b, c; (b) grain velocities at a, b, c.

Runs ``fig6.yaml``: one group, one striker, with the kinetic energy (energy_time), the compression
peaks and a ``velocity`` field (velocity_time, grain) over a short window holding one steady
cycle.  Derived: the KE series and its spectrum in the steady window; its frequency f, the
soliton speed c and lambda = c / f (the paper: 1 grain diameter); the KE at the extrema a, b, c
(cycle) of one steady cycle and the velocity profiles there (cycle, grain).

Units: m = 1, P = 10, grain diameter 2R = 1; time in the resulting unit; frequencies in cycles per
time unit; grains counted from 0 at the struck end (the paper counts from 1, so its grains 21 and
22 are our 20 and 21).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from pipeline.analysis import solitons as so
from pipeline.analysis import spectra as sp
from pipeline.analysis.travelling_wave import solitary_wave
from pipeline.publish.claims import (
    SIGMAS,
    Choice,
    Claim,
    Measurement,
    exceeds_lower,
    in_bounds,
    scalar,
    within_tolerance,
)
from pipeline.publish.plotting import TIME_LABEL, save_figure
from pipeline.publish.text import MISSING, fixed, index, num, pm, table, value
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


# ------------------------------------------------------------------------------ analysis


def travelling_wave_ke_peak_to_peak(raw: xr.Dataset, amplitude: float) -> float:
    """Peak-to-peak oscillation (energy units) of the lattice kinetic energy of the exact
    solitary wave of peak compression ``amplitude`` (grain diameters; no time stepping:
    :mod:`pipeline.analysis.travelling_wave`), over one phase period sampled at 64 phases.  The
    law and grain mass are those of the run's ``scene_json`` (P = 10, n = 3/2, m = 1 without it)."""
    law = json.loads(raw.attrs["scene_json"])["law"] if "scene_json" in raw.attrs else {"P": 10.0, "n": 1.5}
    mass = json.loads(raw.attrs["scene_json"])["chain"]["mass"] if "scene_json" in raw.attrs else 1.0
    wave = solitary_wave(float(law["n"]), float(law["P"]), float(mass), amplitude)
    ke = [wave.lattice_energies(p)[0] for p in np.linspace(0.0, 1.0, 64, endpoint=False)]
    return float(max(ke) - min(ke))


def effective_grains(profiles: np.ndarray) -> np.ndarray:
    """Evenness of each velocity profile (rows: profiles, columns: grains): the participation
    number (sum v+)^2 / sum v+^2 of its positive velocities v+, the number of grains that would
    carry them if shared evenly (1: one grain moves; k: k equal velocities).  For a fixed sum of
    velocities (momentum) the kinetic energy is least when this is largest."""
    pos = np.maximum(np.asarray(profiles, dtype=float), 0.0)
    return pos.sum(axis=-1) ** 2 / np.sum(pos**2, axis=-1)


def analyse(raws: dict[str, xr.Dataset]) -> xr.Dataset:
    """The KE oscillation of one soliton, its frequency, the soliton speed, lambda = c/f, and the
    velocity profiles at the KE maximum, minimum, maximum (a, b, c) of one steady cycle.

    The profiles are taken at the refined KE extrema by cubic interpolation in time of the
    recorded field (one pass: no second run at the extremum times is needed; Fig. 6 samples the
    field ~95 times per KE period)."""
    (raw,) = raws.values()
    t, ke = sp.energy_series(raw)
    tracks = so.primary_tracks(*so.member_peaks(raw), 1)
    w = sp.steady_window(tracks, sp.chain_grains(raw))
    ((c, c_se),) = sp.speeds_in_window(tracks, w)
    m = sp.in_window(t, w)
    (line,) = sp.measure_lines(t[m], ke[m], 1, (0.2 * c, 2.0 * c), harmonics=sp.HARMONICS)
    pe, total = (
        raw[k].values[np.isfinite(raw["kinetic_energy"].values)] for k in ("potential_energy", "total_energy")
    )
    (pe_line,) = sp.measure_lines(t[m], pe[m], 1, (0.2 * c, 2.0 * c), harmonics=sp.HARMONICS)
    f, df = line.frequency, line.uncertainty
    lam = c / f
    dlam = lam * float(np.hypot(df / f, c_se / c))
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
    tw_pp = travelling_wave_ke_peak_to_peak(raw, float(np.mean(amp_at)))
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
            "profile_effective_grains": (("cycle",), effective_grains(prof)),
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
            "analysis": "figures/fig6.py: analyse",
            "integrator": raw.attrs.get("integrator", ""),
            "dt": raw.attrs.get("dt", np.nan),
        }
    )
    return ds


# ------------------------------------------------------------------------------ page


def numbers(ds: xr.Dataset) -> list[str]:
    """f, c, lambda, the steady window and the KE peak to peak; then the KE and the two fastest
    grains at a, b, c."""
    top = ds["profile_top2_grains"] if "profile_top2_grains" in ds else None
    cycles = []
    for c in ds["cycle"].values:
        pair = [int(x) for x in top.sel(cycle=c).values] if top is not None else []
        cycles.append(
            [
                str(c),
                fixed(value(ds, "cycle_time", cycle=c), 4),
                fixed(value(ds, "cycle_kinetic_energy", cycle=c), 6),
                f"{pair[0]}, {pair[1]} (paper: {pair[0] + 1}, {pair[1] + 1})" if len(pair) == 2 else MISSING,
                num(value(ds, "profile_top2_fraction", cycle=c), 3),
            ]
        )
    summary = [
        [
            "KE oscillation frequency f (cycles/time)",
            pm(value(ds, "ke_frequency"), value(ds, "ke_frequency_uncertainty")),
        ],
        [
            "soliton speed c (diam./time)",
            pm(value(ds, "soliton_speed"), value(ds, "soliton_speed_uncertainty")),
        ],
        [
            "wavelength λ = c / f (diameters; paper: 1)",
            pm(value(ds, "wavelength"), value(ds, "wavelength_uncertainty")),
        ],
        [
            "steady window",
            f"t = {fixed(value(ds, 'window_start'), 2)} – {fixed(value(ds, 'window_end'), 2)} "
            f"(contacts {index(value(ds, 'window_start_contact'))} – "
            f"{index(value(ds, 'window_end_contact'))})",
        ],
        [
            "KE peak to peak (exact solitary wave)",
            f"{num(value(ds, 'ke_peak_to_peak'), 4)} ({num(value(ds, 'travelling_wave_ke_peak_to_peak'), 4)})",
        ],
    ]
    return [
        *table(["quantity", "measured"], summary, align="lr"),
        "",
        *table(
            [
                "point",
                "time",
                "kinetic energy",
                "two fastest grains (ours, from 0)",
                "their share of the positive velocity",
            ],
            cycles,
        ),
        "",
        'a and c: KE maxima, b: the minimum between them, of one steady cycle. The paper: "two consecutive '
        'spheres indexed as 21 and 22 have most of the positive velocity"; we count grains from 0.',
    ]


# ------------------------------------------------------------------------------ claims


def wavelength_measure(ds: xr.Dataset, *, sigmas: float) -> Measurement:
    """lambda = c / f (grain diameters) with its uncertainty."""
    lam, dlam = scalar(ds, "wavelength"), scalar(ds, "wavelength_uncertainty")
    return Measurement(
        lam,
        dlam,
        "grain diameters",
        expected=1.0,
        tolerance=sigmas * dlam,
        note=f"c = {scalar(ds, 'soliton_speed'):.6g}, f = {scalar(ds, 'ke_frequency'):.6g}",
    )


def two_grains_measure(ds: xr.Dataset) -> Measurement:
    """Fig. 6(b): the smallest share, over the profiles a, b, c, of the positive velocity carried
    by the two fastest grains (which must be neighbours)."""
    frac = np.asarray(ds["profile_top2_fraction"].values, dtype=float)
    grains = np.asarray(ds["profile_top2_grains"].values)
    adjacent = bool(np.all(np.abs(np.diff(np.sort(grains, axis=-1), axis=-1)) == 1))
    share = float(np.min(frac)) if adjacent else math.nan
    return Measurement(
        share,
        0.0,
        "1",
        lower=0.5,
        note="fastest pairs (grain 0 = struck end): "
        + ", ".join(f"{a}-{b}" for a, b in np.sort(grains, axis=-1))
        + ("" if adjacent else " (not neighbours)"),
    )


PE_MIN_RELATIVE = 1e-4
"""Smallest PE oscillation amplitude, relative to the total energy, read as an oscillation:
100 x the project's energy tolerance (1e-6, figures/paper.yaml), so no integration error can
make it."""
PE_MIN = Choice(
    value=PE_MIN_RELATIVE,
    values=(1e-5, 1e-4, 1e-3),
    reason="100 x the project's energy tolerance (1e-6, figures/paper.yaml): no integration error can make it",
)


def potential_oscillates_measure(ds: xr.Dataset, *, sigmas: float, pe_min_relative: float) -> Measurement:
    """The PE oscillation amplitude over the mean total energy, in the steady window; NaN when
    its frequency is not the KE's within 3 combined uncertainties (then it is not the same
    oscillation)."""
    a, e = scalar(ds, "pe_oscillation_amplitude"), scalar(ds, "total_energy_mean")
    fp, dfp = scalar(ds, "pe_frequency"), scalar(ds, "pe_frequency_uncertainty")
    fk, dfk = scalar(ds, "ke_frequency"), scalar(ds, "ke_frequency_uncertainty")
    z = abs(fp - fk) / math.hypot(dfp, dfk) if math.hypot(dfp, dfk) > 0 else math.inf
    same = z <= sigmas
    return Measurement(
        a / e if same else math.nan,
        0.0,
        "1",
        lower=pe_min_relative,
        note=f"PE line at f = {fp:.7f} ± {dfp:.1g}, KE line at {fk:.7f} ± {dfk:.1g} ({z:.2f} σ apart); "
        f"PE amplitude {a:.4g}, KE amplitude {scalar(ds, 'ke_oscillation_amplitude'):.4g}, total energy {e:.6g}",
    )


def ke_min_evenest_measure(ds: xr.Dataset, *, sigmas: float) -> Measurement:
    """Fig. 6(b): how much more even the profile at the KE minimum b is than the more even of
    a and c (effective grains, :func:`effective_grains`); lower bound: 3 x |a - c|, the spread of
    two profiles one period apart, which a steady wave makes equal (measurement noise)."""
    n = np.asarray(ds["profile_effective_grains"].values, dtype=float)
    ke = np.asarray(ds["cycle_kinetic_energy"].values, dtype=float)
    labels = [str(x) for x in ds["cycle"].values]
    ia, ib, ic = (labels.index(x) for x in "abc")
    noise = abs(n[ia] - n[ic])
    is_min = ke[ib] < min(ke[ia], ke[ic])
    return Measurement(
        float(n[ib] - max(n[ia], n[ic])) if is_min else math.nan,
        noise,
        "grains",
        lower=sigmas * noise,
        note=f"effective grains a, b, c: {n[ia]:.5f}, {n[ib]:.5f}, {n[ic]:.5f}; KE {ke[ia]:.6f}, {ke[ib]:.6f}, "
        f"{ke[ic]:.6f}" + ("" if is_min else " (b is not the KE minimum)"),
    )


CLAIMS = [
    Claim(
        id="fig6-wavelength",
        kind="by construction",
        construction="a steady pulse on a lattice of unit spacing repeats every grain, so every lattice sum it makes is periodic at c / 1 grain: λ = 1 for any steady pulse",
        paper_words="the frequency of the kinetic energy oscillation is related to the velocity of the soliton as "
        "c = fλ, where f is the frequency of the energy oscillation and λ is the effective wavelength of "
        "the soliton in the energy transfer process. From Fig. 6, we find λ to be one grain diameter "
        "length",
        measure=wavelength_measure,
        check=within_tolerance,
        tolerance_text="3 × the measurement uncertainty of λ = c/f (line-fit standard error and half-window split of f, "
        "standard error of c): a steady wave repeats after one grain and a time 1/c, so λ = 1 exactly and "
        "only the measurement limits the check",
        where="Sec. III C; Fig. 6",
        expected_text="1 grain diameter",
        choices={"sigmas": SIGMAS},
    ),
    Claim(
        id="fig6-two-grains",
        kind="physics",
        bite="paper_checks/test_figure_bites.py::test_fig6_nearly_linear_contacts",
        paper_words="Two consecutive spheres indexed as 21 and 22 have most of the positive velocity throughout the "
        "chain.",
        measure=two_grains_measure,
        check=in_bounds,
        tolerance_text="'most' read as more than half: the two fastest grains are neighbours and carry ≥ 0.5 of the "
        "positive velocity at each of a, b, c (the paper's grain labels are 1-based)",
        where="Sec. III C; Fig. 6(b)",
        expected_text="> 1/2",
    ),
    Claim(
        id="fig6-potential-oscillates",
        kind="by construction",
        construction="the potential energy is E − KE with E conserved, so it oscillates with the kinetic energy whatever the model",
        paper_words="We find, however, oscillations in both the kinetic and potential energies.",
        measure=potential_oscillates_measure,
        check=in_bounds,
        tolerance_text=f"the PE has a spectral line at the KE's frequency (within 3 combined uncertainties) whose amplitude is "
        f"≥ {PE_MIN_RELATIVE:g} of the total energy: 100 × the energy tolerance, so the integration error "
        "cannot make it",
        where="Sec. III C; Fig. 6",
        expected_text=f"≥ {PE_MIN_RELATIVE:g} of E",
        choices={"sigmas": SIGMAS, "pe_min_relative": PE_MIN},
    ),
    Claim(
        id="fig6-ke-min-evenest",
        kind="by construction",
        construction="the evenness measure is about momentum² / (2 KE) of the moving grains, so the kinetic energy's minimum at the evenest profile restates an identity",
        paper_words="The constraint of momentum conservation, … makes the kinetic energy have its minimum "
        "value when the velocities are evenly distributed. In our example of Fig. 6(b), the more evenly "
        "distributed velocity profile which has a label b makes the total kinetic energy a minimum. The most "
        "uneven distributions at points a and c correspond to the maximum kinetic energy.",
        measure=ke_min_evenest_measure,
        check=exceeds_lower,
        tolerance_text="evenness as the participation number (Σv+)²/Σv+² of the positive velocities; the profile at the KE "
        "minimum b must be more even than both a and c by more than 3 × |a − c| (a and c are one period "
        "apart, so their difference is the measurement's noise)",
        where="Sec. III C; Fig. 6(b)",
        expected_text="b the most even",
        choices={"sigmas": SIGMAS},
    ),
]


# ------------------------------------------------------------------------------ drawing

ENERGY = "kinetic energy  (m = 1, 2R = 1)"
COLORS = {"a": "tab:red", "b": "tab:blue", "c": "tab:green"}
MARKERS = {"a": "o", "b": "s", "c": "^"}
NAMES = {"a": "KE max", "b": "KE min", "c": "KE max"}


def _panel_a(ax: plt.Axes, d: xr.Dataset) -> None:
    t, ke = d["time"].values, d["kinetic_energy"].values
    ax.plot(t, ke, color="k", lw=0.5)
    ax.axvspan(
        float(d["window_start"]),
        float(d["window_end"]),
        color="0.9",
        zorder=0,
        label="steady window (spectrum)",
    )
    f, df = float(d["ke_frequency"]), float(d["ke_frequency_uncertainty"])
    c, dc = float(d["soliton_speed"]), float(d["soliton_speed_uncertainty"])
    lam, dlam = float(d["wavelength"]), float(d["wavelength_uncertainty"])
    ax.text(
        0.97,
        0.42,
        f"f = {f:.6f} ± {df:.1g}\nc = {c:.6f} ± {dc:.1g}\nλ = c / f = {lam:.6f} ± {dlam:.1g} diameters",
        transform=ax.transAxes,
        ha="right",
        va="top",
        fontsize=8,
        bbox={"fc": "white", "ec": "0.7"},
    )
    tb, kmax = float(d["cycle_time"][1]), float(d["cycle_kinetic_energy"].max())
    ax.annotate(
        "inset",
        (tb, kmax),
        xytext=(tb, kmax + 0.04),
        ha="center",
        fontsize=8,
        arrowprops={"arrowstyle": "->", "lw": 0.8},
    )
    ax.set_xlabel(TIME_LABEL)
    ax.set_ylabel(ENERGY)
    ax.set_xlim(0, t[-1])
    ax.legend(loc="lower right", fontsize=8, frameon=False)
    _inset(ax, d)


def _inset(ax: plt.Axes, d: xr.Dataset) -> None:
    tc, kc = d["cycle_time"].values, d["cycle_kinetic_energy"].values
    period = 1.0 / float(d["ke_frequency"])
    t, ke = d["time"].values, d["kinetic_energy"].values
    m = (t >= tc[0] - 0.25 * period) & (t <= tc[-1] + 0.25 * period)
    ins = ax.inset_axes([0.42, 0.55, 0.55, 0.4])
    ins.plot(t[m], ke[m], color="k", lw=1)
    for lab, tt, kk in zip(d["cycle"].values, tc, kc):
        ins.plot(tt, kk, MARKERS[lab], color=COLORS[lab], ms=6)
        ins.annotate(
            lab,
            (tt, kk),
            xytext=(0, 6 if lab != "b" else -12),
            textcoords="offset points",
            ha="center",
            fontsize=9,
            color=COLORS[lab],
            fontweight="bold",
        )
    ins.set_title("one steady cycle", fontsize=8)
    ins.tick_params(labelsize=7)
    ins.set_xlabel("t", fontsize=7, labelpad=1)
    ins.set_ylabel("KE", fontsize=7, labelpad=1)
    lo, hi = kc.min(), kc.max()
    ins.set_ylim(lo - 0.25 * (hi - lo), hi + 0.3 * (hi - lo))


def _panel_b(ax: plt.Axes, d: xr.Dataset) -> None:
    g = d["grain"].values
    prof = d["velocity_profile"].values
    share = d["profile_top2_fraction"].values
    for i, lab in enumerate(d["cycle"].values):
        t = float(d["cycle_time"][i])
        ax.plot(
            g,
            prof[i],
            marker=MARKERS[lab],
            color=COLORS[lab],
            lw=1,
            ms=5,
            label=f"{lab}: t = {t:.3f} ({NAMES[lab]}); two fastest grains carry {100 * share[i]:.0f}%",
        )
    peak = int(np.argmax(prof.max(axis=0)))
    ax.set_xlim(g[peak] - 7.5, g[peak] + 7.5)
    ax.axhline(0, color="0.6", lw=0.5)
    ax.set_xlabel("grain index  (0 = struck end; paper's index = ours + 1)")
    ax.set_ylabel("grain velocity  (2R per time unit)")
    ax.legend(fontsize=7, loc="upper left", frameon=False)
    ax.set_ylim(prof.min() - 0.05, prof.max() * 1.3)


def plot(derived: xr.Dataset, stem_path: Path) -> list[Path]:
    """Write ``<stem_path>.png`` and ``.pdf``; returns their paths."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.3), gridspec_kw={"width_ratios": [1.25, 1]})
    _panel_a(a, derived)
    _panel_b(b, derived)
    for ax, letter in ((a, "(a)"), (b, "(b)")):
        ax.text(-0.1, 1.02, letter, transform=ax.transAxes, fontsize=12, fontweight="bold", va="bottom")
    fig.suptitle("Fig. 6: one soliton (one striker, v0 = 1); KE oscillates at f = c / λ", fontsize=10)
    fig.tight_layout()
    return save_figure(fig, stem_path)
