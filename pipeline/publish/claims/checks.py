"""Checks that turn a :class:`~pipeline.publish.claims.model.Measurement` into pass or fail,
and what measures of any figure use: a scalar derived variable, the worst of several agreements
and the least significant of several differences in units of their uncertainty, a placeholder
for a measure not written yet, the conservation of every run."""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from pipeline.publish.claims.model import Evidence, Measure, Measurement, NotEvaluated
from pipeline.store import members


def within_tolerance(m: Measurement) -> bool:
    """Pass when ``|value - expected| <= tolerance`` (all three finite)."""
    if m.expected is None or m.tolerance is None:
        return False
    values = (m.value, m.expected, m.tolerance)
    return all(math.isfinite(v) for v in values) and abs(m.value - m.expected) <= m.tolerance


def in_bounds(m: Measurement) -> bool:
    """Pass when the finite value lies in [lower, upper] (a None bound is open; at least one
    bound must be given)."""
    if m.lower is None and m.upper is None:
        return False
    if not math.isfinite(m.value):
        return False
    return (m.lower is None or m.value >= m.lower) and (m.upper is None or m.value <= m.upper)


def pending(what: str) -> Measure:
    """The measure of a claim whose derived variables are not defined yet: always not
    evaluated, saying what it will read."""

    def measure(ds: xr.Dataset | None, **_: object) -> Measurement:
        raise NotEvaluated(f"measure not written yet: {what}")

    measure.pending = what  # type: ignore[attr-defined]  # evaluate_claims loads no data for it
    return measure


def exceeds_lower(m: Measurement) -> bool:
    """Pass when the finite value is strictly above ``lower`` (a margin that must be exceeded)."""
    return m.lower is not None and math.isfinite(m.value) and m.value > m.lower


def below_upper(m: Measurement) -> bool:
    """Pass when the finite value is strictly below ``upper`` (a limit that must not be reached)."""
    return m.upper is not None and math.isfinite(m.value) and m.value < m.upper


# ------------------------------------------------------------------------------ reading derived data


def scalar(ds: xr.Dataset, name: str) -> float:
    """A scalar derived variable (KeyError when absent, NotEvaluated when not a scalar)."""
    if name not in ds:
        raise KeyError(f"derived variable {name!r} is missing")
    if ds[name].size != 1:
        raise NotEvaluated(f"derived variable {name!r} has shape {ds[name].shape}, expected a scalar")
    return float(np.asarray(ds[name].values).reshape(-1)[0])


# ------------------------------------------------------------------------------ claims about every run


def worst_agreement(value: np.ndarray, expected: np.ndarray, sigma: np.ndarray) -> tuple[int, np.ndarray]:
    """(index of the largest |value - expected| / sigma, those ratios): the comparison furthest
    from agreement in units of its uncertainty (index 0 when no ratio is finite)."""
    z = np.abs(value - expected) / sigma
    return (int(np.nanargmax(z)) if np.any(np.isfinite(z)) else 0), z


def least_significant(
    d: np.ndarray, s: np.ndarray, labels: list[str], what: str, sigmas: float
) -> Measurement:
    """The smallest margin d / s (in sigma) over several differences ``d`` with uncertainties
    ``s`` (``labels`` name them, ``what`` says what they are); lower bound ``sigmas``.  A NaN
    difference (a quantity not found) makes the value NaN: the claim fails, never skips it."""
    z = d / s
    if not np.all(np.isfinite(z)):
        bad = [lab for lab, zz in zip(labels, z) if not np.isfinite(zz)]
        return Measurement(
            math.nan, math.nan, "σ", lower=sigmas, note=f"{what}: undefined for {', '.join(bad)}"
        )
    i = int(np.argmin(z))
    return Measurement(
        float(z[i]),
        0.0,
        "σ",
        lower=sigmas,
        note=f"{d.size} {what}; least significant {labels[i]}: difference {float(d[i]):.4g} = "
        f"{float(z[i]):.3g} σ (σ = {float(s[i]):.2g}); smallest difference {float(np.min(d)):.4g}",
    )


def conservation_measure(name: str, limit: float) -> Measure:
    """Largest relative drift ``name`` (energy_rel_drift, momentum_rel_drift) over every run of
    every figure the claim needs; passes at or below ``limit``."""

    def measure(ds: xr.Dataset | None, *, evidence: Evidence) -> Measurement:
        worst, where, runs = 0.0, "", 0
        for stem in evidence:
            for group, raw in evidence.raws(stem).items():
                values = np.asarray(members.values(raw, name), dtype=float)
                runs += values.size
                if not np.all(np.isfinite(values)):
                    return Measurement(
                        math.nan, math.nan, "1", upper=limit, note=f"non-finite drift in {stem}/{group}"
                    )
                if values.size and float(np.max(values)) >= worst:
                    worst, where = float(np.max(values)), f"{stem}/{group}"
        return Measurement(
            worst,
            0.0,
            "1",
            upper=limit,
            note=f"largest of {runs} runs in {len(evidence)} figures, in {where}",
        )

    return measure
