"""two_strikers: ``CLAIMS`` and their measures (see the package's docstring)."""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from pipeline.publish.claims import SIGMAS, Choice, Claim, Measurement, NotEvaluated, exceeds_lower, in_bounds

from .analysis import ORDERS


def unequal_speeds_measure(ds: xr.Dataset, *, sigmas: float) -> Measurement:
    """Two solitons with different speeds for unequal strikers, in both orders: the smaller,
    over the two orders, of (c1 - c2) / sqrt(u1^2 + u2^2) (c: late-window speed of the primary
    in generation order, u its uncertainty)."""
    z = {}
    for order in ORDERS:
        c = ds["unequal_speed"].sel(order=order).values
        u = ds["unequal_speed_uncertainty"].sel(order=order).values
        z[order] = float((c[0] - c[1]) / math.hypot(u[0], u[1]))
    worst = min(z.values())
    c = ds["unequal_speed"].values
    note = "; ".join(
        f"{o} (v01, v02 = {ds['unequal_velocity'].sel(order=o).values[0]:g}, "
        f"{ds['unequal_velocity'].sel(order=o).values[1]:g}): c1 = {c[i, 0]:.5g}, c2 = {c[i, 1]:.5g}, "
        f"{z[o]:.3g} sigma"
        for i, o in enumerate(ORDERS)
    )
    return Measurement(worst, 0.0, "sigma", lower=sigmas, note=note)


def unequal_beats_measure(ds: xr.Dataset, *, sigmas: float) -> Measurement:
    """The unequal strikers' kinetic energy, in both orders: a line at each soliton's
    f_i = c_i / lambda (lambda = 1 grain diameter) and beats at f1 - f2 (the Hilbert envelope's
    line): the largest departure in combined standard uncertainties."""
    z, parts = [], []
    for order in ORDERS:
        f = ds["unequal_line_frequency"].sel(order=order).values
        df = ds["unequal_line_frequency_uncertainty"].sel(order=order).values
        c = ds["unequal_window_speed"].sel(order=order).values
        dc = ds["unequal_window_speed_uncertainty"].sel(order=order).values
        b = float(ds["unequal_beat_frequency"].sel(order=order))
        db = float(ds["unequal_beat_frequency_uncertainty"].sel(order=order))
        z += list(np.abs(f - c) / np.hypot(df, dc))
        z.append(abs(b - (f[0] - f[1])) / math.sqrt(db**2 + df[0] ** 2 + df[1] ** 2))
        parts.append(
            f"{order}: f = {f[0]:.7f}, {f[1]:.7f} (c = {c[0]:.7f}, {c[1]:.7f}), beat {b:.6f} vs f1 - f2 = {f[0] - f[1]:.6f}"
        )
    return Measurement(float(max(z)), 0.0, "sigma", upper=sigmas, note="; ".join(parts))


def no_touching_measure(ds: xr.Dataset, *, factor: float) -> Measurement:
    """The secondary soliton needs the strikers to touch: the third track's strength ratio
    (to primary 2) at the largest gap (no touching), against ``factor`` times its ratio at
    Delta x12 = 0 (touching)."""
    gaps = ds["gap"].values
    touching = float(ds["third_track_ratio"].sel(gap=0.0))
    far = float(ds["third_track_ratio"].sel(gap=float(gaps.max())))
    if not touching > 0:
        raise NotEvaluated("no secondary soliton at Delta x12 = 0 to compare with")
    return Measurement(
        far,
        0.0,
        "1",
        upper=factor * touching,
        note=f"third-track ratio {touching:.3g} at Delta x12 = 0, {far:.3g} at Delta x12 = {gaps.max():g} "
        "(0: no third track of >= 6 contacts above the recording threshold 1e-4)",
    )


def separation_measure(ds: xr.Dataset, *, first: float) -> Measurement:
    """Over how many contacts the gapped solitons (Delta x12 = 0.3) are farther apart than the
    touching ones: the last contact j of the run of contacts from ``first`` on where
    separation(0.3) > separation(0) (the reversal is the next contact)."""
    s0 = ds["separation"].sel(gap=0.0).values
    s3 = ds["separation"].sel(gap=0.3).values
    j = np.asarray(ds["contact"].values)
    ok = np.isfinite(s0) & np.isfinite(s3) & (j >= first)
    js, d = j[ok], (s3 - s0)[ok]
    if js.size == 0 or d[0] <= 0:
        return Measurement(-1.0, 0.0, "contact", lower=first + 2, note="not larger at the first contact")
    stop = np.flatnonzero(d <= 0)
    last = int(js[stop[0] - 1]) if stop.size else int(js[-1])
    rev = int(js[stop[0]]) if stop.size else -1
    later = d[stop[0] :] if stop.size else np.array([])
    return Measurement(
        float(last),
        1.0,
        "contact",
        lower=first + 2,
        note=f"larger from contact {int(js[0])} to {last} (by at most {d.max():.3g} grains, at contact "
        f"{int(js[np.argmax(d)])}); reverses at contact {rev}, and from there the touching pair is "
        f"farther apart by up to {(-later.min() if later.size else 0):.3g} grains",
    )


CLAIMS = [
    # kind: physics -- a model in which unequal strikers make one pulse (a merged striker) or two
    # of one speed fails it.
    Claim(
        id="two-unequal-velocities",
        kind="physics",
        bite="paper_checks/test_supplementary_bite.py::test_two_strikers_claims_bite",
        paper_words="when two solitons propagate they have two different velocities, whether they had the "
        "same initial value or not.",
        measure=unequal_speeds_measure,
        check=exceeds_lower,
        tolerance_text="in both orders (v01, v02 = 1.0, 0.7 and 0.7, 1.0) the first-generated soliton is "
        "faster than the second by more than 3 combined uncertainties (late-window fit SE and settle term)",
        where="Sec. III C",
        expected_text="c1 > c2 beyond 3 sigma, both orders",
        choices={"sigmas": SIGMAS},
    ),
    # kind: by construction -- a steady pulse on a lattice makes every lattice sum periodic at c / 1
    # grain, and two lines beat at their difference (see fig7, beats_generic); what could fail
    # is the two different speeds, which two-unequal-velocities checks.
    Claim(
        id="two-unequal-beats",
        kind="by construction",
        construction="two (or three) steady pulses make spectral lines at their speeds (λ = 1), and two lines beat at their difference for any model of this form; what could fail -- the distinct speeds -- other claims check",
        paper_words="These different velocities will give rise to the oscillations of kinetic energy with "
        "different frequencies. Two neighboring frequency oscillations make beats as a function of the "
        "difference in frequencies.",
        measure=unequal_beats_measure,
        check=in_bounds,
        tolerance_text="for unequal strikers in both orders: the kinetic energy's two lines at f_i = c_i / (1 grain "
        "diameter) and the line of its Hilbert envelope at f1 − f2, each within 3 combined standard "
        "uncertainties (line fits and speeds alike: SE and half-window split)",
        where="Sec. III C",
        expected_text="lines at c1, c2; beats at f1 − f2",
        choices={"sigmas": SIGMAS},
    ),
    # kind: physics -- a model whose secondary soliton comes from the impact itself (not from the
    # touching strikers' interaction) keeps it at any gap, and fails.
    Claim(
        id="two-secondary-needs-touching",
        kind="physics",
        bite="paper_checks/test_supplementary_bite.py::test_two_strikers_claims_bite",
        paper_words="Our results show that the generation of this secondary soliton is a general phenomenon "
        "which does not require two oppositely directed identical solitons. Only a slight touching of two "
        "propagating solitons is sufficient.",
        measure=no_touching_measure,
        check=in_bounds,
        tolerance_text="'sufficient' read with its converse tested: with Δx12 = 3.0 (striker 1 has stopped "
        "long before striker 2 reaches it, so they never push together) the third track's strength is "
        "below 1/10 of its strength at Δx12 = 0 (0.032 of primary 2): absent, not merely weaker",
        where="Sec. III B",
        expected_text="no secondary without touching",
        choices={
            "factor": Choice(
                value=0.1,
                values=(0.03, 0.1, 0.3),
                reason="an order of magnitude below the touching case: a secondary reduced by the gap "
                "(Δx12 = 0.3 gives 0.2 of it) does not count as absent",
            )
        },
    ),
    # kind: physics -- the extra delay of the second impact must show as a larger separation; a
    # model with no delay (the gap ignored) fails at the first contact.
    Claim(
        id="two-gap-separation",
        kind="physics",
        bite="paper_checks/test_supplementary_bite.py::test_two_strikers_claims_bite",
        paper_words="With finite Δx , the second impact is made with an additional time delay after the first "
        "one. Eventually, this additional time delay makes the two solitons have larger initial spatial "
        "distance as compared with the no-gap case.",
        measure=separation_measure,
        check=in_bounds,
        tolerance_text="'initial' read as the first contacts: the distance from soliton 2 ahead to soliton 1 "
        "is larger at Δx12 = 0.3 than at 0 on every contact from contact 1 (±1: the paper's contact index "
        "may start one earlier, docs/contact_index.md) to at least contact 3; where it reverses is reported",
        where="Sec. III B; Fig. 4 (c)",
        expected_text="larger over the first contacts",
        choices={
            "first": Choice(
                value=1.0,
                values=(1.0, 2.0, 3.0),
                reason="contact 1 is the first where both solitons have a maximum (contact 0 is the impact)",
            )
        },
    ),
]
