"""The exponents figure's claims: every fitted exponent against the paper's law (Eq. 5, 7),
within the tolerance derived in :mod:`pipeline.analysis.exponents`."""

from __future__ import annotations

import xarray as xr

from pipeline.publish.claims import Claim, Measure, Measurement, within_tolerance

from .analysis import TWO_LABELS


def exponent_measure(fit: str, table: str = "") -> Measure:
    """Measured exponent of fit row ``fit`` of the exponents dataset, with its fit standard
    error, the law's value and the tolerance derived in :mod:`pipeline.analysis.exponents`;
    ``table``: "" for the one-striker fits (dim ``fit``), "_two" for those of two strikers (dim
    ``fit_two``, variables ``exponent_two``, ``fit_two_points``, ...)."""

    def measure(ds: xr.Dataset) -> Measurement:
        dim, e = f"fit{table}", f"exponent{table}"
        if dim not in ds.coords or fit not in [str(f) for f in ds[dim].values]:
            raise KeyError(f"fit row {fit!r} missing from the exponents dataset")
        row = ds.sel({dim: fit})
        return Measurement(
            value=float(row[e]),
            uncertainty=float(row[f"{e}_se"]),
            unit="1",
            expected=float(row[f"{e}_expected"]),
            tolerance=float(row[f"{e}_tolerance"]),
            note=(
                f"{int(row[f'{dim}_points'])} runs over ln-range {float(row[f'{dim}_log_range']):.2f} "
                f"({row[f'{dim}_method'].values!s}); speed error of the step eps = "
                f"{float(row[f'{dim}_step_error']):.2e}"
            ),
        )

    return measure


EXPONENT_TOLERANCE = (
    "3·max(eps, 1e-13)/L + 3·SE, eps = 2|c(dt)/c(dt/2) − 1| the measured speed error of the "
    "sweep's step, L = ln(x_max/x_min). With the step a fixed fraction of A/v0 every member of the "
    "sweep is the same dimensionless run: the exponent matches to rounding and SE ~ 1e-16 says "
    "nothing about accuracy. The tolerance is the most a speed error of size eps could tilt the "
    "log-log line if it did not cancel, so the check fails for a wrong n (Δp ~ 0.1), a force not "
    "homogeneous in the overlap, or a step whose error varies across the sweep by more than eps."
)

_PAPER_METHOD_TOLERANCE = EXPONENT_TOLERANCE.replace(
    "With the step a fixed fraction",
    "(Here the step is absolute, so the method breaks the scaling and the fit carries the genuine "
    "numerical error; eps is measured at the fastest impact.) With the step a fixed fraction",
)

_EQ7 = (
    "we found that the generated solitary wave has the same power exponents with respect to the "
    "impact velocity and the material constant as the continuum theory predicted"
)
_EQ7_FORMULA = "c = C0(3/2)(P/m)^{1/2} A^{1/4} = C'0(3/2)(P/m)^{2/5} v0^{1/5}"
_EQ5_FORMULA = "c = C'0(n)(P/m)^{1/(n+1)} v0^{(n-1)/(n+1)}"

BY_SCALING = "the exponents follow from the chain's scaling symmetry: with F = P [overlap]^n, time, length and velocity rescale so that every speed is a power of v0, P and m fixed by n alone (Eq. 5), for any model of this form"
"""Why the exponents hold by construction."""

CLAIMS = [
    *(
        Claim(
            id=f"exponent-{name}-hertz",
            kind="by construction",
            construction=BY_SCALING,
            paper_words=f"{_EQ7} … {_EQ7_FORMULA} (7)",
            measure=exponent_measure(f"{row}_n1.5"),
            check=within_tolerance,
            tolerance_text=EXPONENT_TOLERANCE,
            where=f"Sec. III A; Eq. (7){where}",
            expected_text=law,
        )
        for name, row, where, law in (
            ("v0", "v0", "", "1/5"),
            ("P", "P", ", P swept at m = 1", "2/5"),
            ("m", "mass", ", m swept at P = 10", "-2/5"),
        )
    ),
    *(
        Claim(
            id=f"exponent-v0-n{n}",
            kind="by construction",
            construction=BY_SCALING,
            paper_words=f"If we express the amplitude A in terms of the impact velocity v0 … we get the impact velocity "
            f"dependence as {_EQ5_FORMULA} (5)",
            measure=exponent_measure(f"v0_n{n}"),
            check=within_tolerance,
            tolerance_text=EXPONENT_TOLERANCE,
            where=f"Sec. II; Eq. (5) at n = {n}",
            expected_text=frac,
        )
        for n, frac in (("2", "1/3"), ("2.5", "3/7"), ("3", "1/2"))
    ),
    Claim(
        id="exponent-v0-hertz-paper-method",
        kind="by construction",
        construction=BY_SCALING,
        paper_words=f"{_EQ7} … We applied the fourth-order Gear predictor-corrector algorithm … The infinitesimal "
        "integration time is set to 10^{-4}.",
        measure=exponent_measure("v0_n1.5_gear4"),
        check=within_tolerance,
        tolerance_text=_PAPER_METHOD_TOLERANCE,
        where="Sec. II and III A; Eq. (7), gear4 at dt = 1e-4",
        expected_text="1/5",
    ),
    *(
        Claim(
            id=f"exponent-{name}-{label}",
            kind="by construction",
            construction=BY_SCALING,
            paper_words="When two spheres collide, two solitons are generated … These two solitons have the same power "
            "dependence on the impact velocity and the material constants as in the case of one colliding "
            f"sphere. … {_EQ7_FORMULA} (7)",
            measure=exponent_measure(f"{row}_{label}", "_two"),
            check=within_tolerance,
            tolerance_text=EXPONENT_TOLERANCE if "gear4" not in row else _PAPER_METHOD_TOLERANCE,
            where=f"Sec. III A; Eq. (7), soliton {label} of two touching strikers{where}",
            expected_text=law,
        )
        for name, row, law, where in (
            ("v0-hertz", "v0_n1.5", "1/5", ""),
            ("P-hertz", "P_n1.5", "2/5", ", P swept at m = 1, v0 = 1"),
            ("v0-hertz-paper-method", "v0_n1.5_gear4", "1/5", ", gear4 at dt = 1e-4"),
        )
        for label in TWO_LABELS
    ),
]
