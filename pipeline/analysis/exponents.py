"""The power laws of the solitary-wave speed (paper Eq. 5 and 7): leading-soliton speeds of a
sweep, the fitted exponent with its standard error, its tolerance, and a table of fitted laws.

    c = C0'(n) (P/m)^(1/(n+1)) v0^((n-1)/(n+1))          (Eq. 5; Hertz n = 3/2: Eq. 7)

Speeds in grain diameters per time unit; contact j between grain j-1 and grain j.  Why a sweep
at a fixed fraction of A/v0 reproduces the law to rounding, and why the tolerance
``3 max(eps, EPS_FLOOR) / L + 3 SE`` can still fail: docs/exponents.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import xarray as xr

from pipeline.analysis import solitons as so
from pipeline.analysis.fits import first_arrivals, fit_line, fit_speed

EPS_FLOOR = 1e-13
"""Smallest relative speed error assumed: the rounding level of a speed fitted to arrival times
integrated over a few thousand steps (sqrt(steps) * 2.2e-16 ~ 1e-14, with margin)."""

SLOPE_BIAS_FACTOR = 3.0
"""Largest OLS slope (in ln x) of a relative error bounded by eps, in units of eps / L."""

SE_FACTOR = 3.0
"""Standard errors allowed on top of the step-error bound."""


# ------------------------------------------------------------------------------- fits


@dataclass(frozen=True)
class PowerLawFit:
    """``y = prefactor * x**exponent`` fitted as a line in (ln x, ln y)."""

    exponent: float
    exponent_se: float
    prefactor: float  # y at x = 1
    log_range: float  # ln(x_max / x_min) of the points used
    points: int


def fit_power_law(x: np.ndarray, y: np.ndarray) -> PowerLawFit:
    """Power law through the positive, finite (x, y) pairs (OLS on logarithms)."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    ok = np.isfinite(x) & np.isfinite(y) & (x > 0) & (y > 0)
    lx, ly = np.log(x[ok]), np.log(y[ok])
    line = fit_line(lx, ly)
    span = float(lx.max() - lx.min()) if lx.size else math.nan
    return PowerLawFit(line.slope, line.slope_se, math.exp(line.intercept), span, line.points)


def exponent_tolerance(step_error: float, log_range: float, exponent_se: float) -> float:
    """Allowed |measured - expected| exponent (see the module docstring):
    ``3 max(eps, EPS_FLOOR) / L + 3 SE``."""
    eps = max(float(step_error), EPS_FLOOR) if math.isfinite(step_error) else math.inf
    return SLOPE_BIAS_FACTOR * eps / log_range + SE_FACTOR * exponent_se


def step_error(speed: float, speed_half_step: float) -> float:
    """Bound on the relative speed error at a step, from the same run at half the step:
    ``2 |c(dt) / c(dt/2) - 1|`` (exact bound for monotone convergence of any order >= 1)."""
    return 2.0 * abs(speed / speed_half_step - 1.0)


def largest_step_error(speed: np.ndarray, speed_half_step: np.ndarray, pairs: list[tuple[int, int]]) -> float:
    """The largest :func:`step_error` over (member, half-step member) ``pairs`` of two sweeps
    (:func:`pipeline.analysis.sweeps.match_members`)."""
    return max(step_error(speed[m], speed_half_step[h]) for m, h in pairs)


@dataclass(frozen=True)
class FittedLaw:
    """One fitted law ``c ~ variable^expected`` at force exponent ``n`` with one ``method``:
    the fit and the measured relative speed error of the sweep's step (``step_error``), which
    sets the tolerance of the exponent (:func:`exponent_tolerance`)."""

    label: str
    variable: str
    n: float
    method: str
    expected: float
    fit: PowerLawFit
    step_error: float

    @property
    def tolerance(self) -> float:
        return exponent_tolerance(self.step_error, self.fit.log_range, self.fit.exponent_se)


def fit_columns(laws: list[FittedLaw]) -> dict[str, list]:
    """The columns of a table of fitted laws, one list per derived variable name (one row per
    law): exponent, its standard error, the law's exponent, tolerance, step error, ln-range,
    prefactor, points, n, swept variable and method."""
    return {
        "exponent": [r.fit.exponent for r in laws],
        "exponent_se": [r.fit.exponent_se for r in laws],
        "exponent_expected": [r.expected for r in laws],
        "exponent_tolerance": [r.tolerance for r in laws],
        "fit_step_error": [r.step_error for r in laws],
        "fit_log_range": [r.fit.log_range for r in laws],
        "fit_prefactor": [r.fit.prefactor for r in laws],
        "fit_points": [r.fit.points for r in laws],
        "fit_n": [r.n for r in laws],
        "fit_variable": [r.variable for r in laws],
        "fit_method": [r.method for r in laws],
    }


# ------------------------------------------------------------------------------- speeds


def leading_arrivals(peak_contact: np.ndarray, peak_time: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(contacts, times): every contact that has a recorded peak and the time of its FIRST peak
    (the leading soliton's arrival), contacts ascending.  NaN padding (ragged sweeps) is
    ignored."""
    pc = np.asarray(peak_contact, dtype=float)
    pt = np.asarray(peak_time, dtype=float)
    contacts = np.unique(pc[np.isfinite(pc) & np.isfinite(pt)].astype(np.int64))
    return contacts, first_arrivals(pc, pt, contacts)[0]


def member_speeds(ds: xr.Dataset) -> tuple[np.ndarray, np.ndarray]:
    """Leading-soliton speed and its fit standard error for every member of a combined sweep
    dataset (dims ``member`` x ``peak``); NaN where a member has fewer than 3 arrivals."""
    pc = np.atleast_2d(ds["peak_contact"].values)
    pt = np.atleast_2d(ds["peak_time"].values)
    c = np.full(pc.shape[0], np.nan)
    se = np.full(pc.shape[0], np.nan)
    for i in range(pc.shape[0]):
        j, t = leading_arrivals(pc[i], pt[i])
        if j.size >= 3:
            c[i], se[i] = fit_speed(j, t)
    return c, se


def primary_member_speeds(ds: xr.Dataset, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Speeds and fit standard errors, shape (members, k), of the k primary solitons of every
    member of a combined sweep of k-striker runs (:func:`pipeline.analysis.solitons.primaries`,
    column q - 1 = soliton kq, the q-th generated): each a line fit of its track's arrival times
    over every recorded contact it reaches; NaN where a member has fewer than k tracks."""
    members = so.members_of(ds)
    c = np.full((len(members), k), np.nan)
    se = np.full_like(c, np.nan)
    for i, m in enumerate(members):
        try:
            _, prim = so.primaries(ds, m, k)
        except ValueError:
            continue
        for q, tr in enumerate(prim):
            c[i, q], se[i, q] = fit_speed(tr.contact, tr.time)
    return c, se


def power_law_residuals(x: np.ndarray, y: np.ndarray, fit: PowerLawFit) -> np.ndarray:
    """Relative departure of each y from the fitted power law, y / (prefactor x^p) - 1."""
    return y / (fit.prefactor * x**fit.exponent) - 1.0
