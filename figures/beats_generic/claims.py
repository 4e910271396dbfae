"""beats_generic: ``CLAIMS`` and their measures (see the package's docstring)."""

from __future__ import annotations

import numpy as np
import xarray as xr

from pipeline.publish.claims import SIGMAS, Claim, Measure, Measurement, within_tolerance, worst_agreement

from .analysis import WAVELENGTH


def lines_measure(case: str) -> Measure:
    """lambda_i = c_i / f_i of the case's lines, the one furthest from 1 grain diameter in units
    of its uncertainty; tolerance 3 x that uncertainty."""

    def measure(ds: xr.Dataset, *, sigmas: float) -> Measurement:
        lam = np.asarray(ds[f"{case}_wavelength"].values, dtype=float)
        dlam = np.asarray(ds[f"{case}_wavelength_uncertainty"].values, dtype=float)
        k, _ = worst_agreement(lam, np.full(lam.size, WAVELENGTH), dlam)
        return Measurement(
            float(lam[k]),
            float(dlam[k]),
            "grain diameters",
            expected=WAVELENGTH,
            tolerance=sigmas * float(dlam[k]),
            note=f"{lam.size} lines; λ_i = " + ", ".join(f"{x:.8f}" for x in lam) + f"; worst: line {k + 1}",
        )

    return measure


def differences_measure(case: str) -> Measure:
    """The power envelope's lines against the differences f_i - f_j of the KE lines (both in
    decreasing order), the pair furthest from agreement in units of the combined uncertainty;
    tolerance 3 x that combined uncertainty."""

    def measure(ds: xr.Dataset, *, sigmas: float) -> Measurement:
        env = np.asarray(ds[f"{case}_envelope_frequency"].values, dtype=float)
        denv = np.asarray(ds[f"{case}_envelope_frequency_uncertainty"].values, dtype=float)
        d = np.asarray(ds[f"{case}_difference"].values, dtype=float)
        dd = np.asarray(ds[f"{case}_difference_uncertainty"].values, dtype=float)
        sigma = np.hypot(denv, dd)
        k, _ = worst_agreement(env, d, sigma)
        pairs = [str(p) for p in ds[f"pair_{case}"].values]
        return Measurement(
            float(env[k]),
            float(denv[k]),
            "1 / time unit",
            expected=float(d[k]),
            tolerance=sigmas * float(sigma[k]),
            note=f"{env.size} envelope lines vs f_i − f_j: "
            + ", ".join(f"{p}: {e:.7f} vs {x:.7f}" for p, e, x in zip(pairs, env, d))
            + f"; worst: pair {pairs[k]}",
        )

    return measure


_GENERIC = "These oscillations and beats are generic to a granular chain."
_THREE_SIGMA = (
    "3 × the combined uncertainty (least-squares standard error and half-window split of each line; "
    "standard error of the speeds) in the worst {what}: the quantities compared are measured independently "
    "from the same run"
)

_BEATS_CONSTRUCTION = (
    "two (or three) steady pulses make spectral lines at their speeds (λ = 1), and two lines beat at their "
    "difference for any model of this form; what could fail -- the distinct speeds -- other claims check"
)
_BEATS_WORDS = f"{_GENERIC} … Two neighboring frequency oscillations make beats as a function of the difference in frequencies."

CLAIMS = [
    Claim(
        id="beats-three-strikers-lines",
        kind="by construction",
        construction="a steady pulse on a lattice of unit spacing repeats every grain, so every lattice sum it makes is periodic at c / 1 grain: λ = 1 for any steady pulse",
        paper_words=f"{_GENERIC} … When m grains hit a linear Hertzian chain of identical grains, m solitons are generated. "
        "… the frequency of the kinetic energy oscillation is related to the velocity of the soliton as c = fλ",
        measure=lines_measure("three"),
        check=within_tolerance,
        tolerance_text=_THREE_SIGMA.format(what="line")
        + "; three lines, each at c_i / λ with λ = 1 grain diameter",
        where="Sec. III C and IV; three touching strikers, n = 3/2",
        expected_text="λ = 1 for each of 3 lines",
        choices={"sigmas": SIGMAS},
    ),
    Claim(
        id="beats-three-strikers-differences",
        kind="by construction",
        construction=_BEATS_CONSTRUCTION,
        paper_words=_BEATS_WORDS,
        measure=differences_measure("three"),
        check=within_tolerance,
        tolerance_text=_THREE_SIGMA.format(what="pair")
        + "; the three lines of the power envelope at the three differences f_i − f_j of the KE lines",
        where="Sec. III C and IV; three touching strikers, n = 3/2",
        expected_text="f1 − f2, f1 − f3, f2 − f3",
        choices={"sigmas": SIGMAS},
    ),
    Claim(
        id="beats-other-n",
        kind="by construction",
        construction=_BEATS_CONSTRUCTION,
        paper_words=_BEATS_WORDS,
        measure=differences_measure("n2"),
        check=within_tolerance,
        tolerance_text=_THREE_SIGMA.format(what="pair")
        + "; two touching strikers with F = P δ^2: the beat at f1 − f2",
        where="Sec. III C and IV; two touching strikers, n = 2",
        expected_text="f1 − f2",
        choices={"sigmas": SIGMAS},
    ),
]
