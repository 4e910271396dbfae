"""Fig. 6's claims: lambda = c / f = 1 grain diameter, two neighbouring grains carry most of
the positive velocity, and how kinetic and potential energy exchange over a cycle.

Units: m = 1, P = 10, grain diameter 2R = 1; time in the resulting unit; frequencies in cycles per
time unit; grains counted from 0 at the struck end (the paper counts from 1, so its grains 21 and
22 are our 20 and 21).
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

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
    a and c (effective grains, :func:`pipeline.analysis.pulse_shape.effective_grains`); lower
    bound: 3 x |a - c|, the spread of two profiles one period apart, which a steady wave makes
    equal (measurement noise)."""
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
