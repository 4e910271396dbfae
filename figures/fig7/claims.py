"""fig7: ``CLAIMS`` and their measures (see the package's docstring)."""

from __future__ import annotations

import numpy as np
import xarray as xr

from pipeline.publish.claims import SIGMAS, Claim, Measurement, within_tolerance, worst_agreement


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
