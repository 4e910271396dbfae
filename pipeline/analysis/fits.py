"""Least-squares lines and the peak arrivals they are fitted to: one implementation each.

``fit_line`` is the ordinary least-squares line with the textbook standard errors (every line of
the project: power laws, observed orders, soliton tracks); ``fit_speed`` is a pulse's speed from
its arrival times; ``first_arrivals`` reads the arrival times of
the first peaks at each contact from a raw dataset's peak arrays (contact j between grain j-1 and
grain j, times in the run's time units; NaN padding of ragged sweeps is ignored).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pipeline.analysis.exact_sums import dot, mean


@dataclass(frozen=True)
class LineFit:
    """``y = intercept + slope x`` by ordinary least squares, with standard errors and the RMS
    residual."""

    slope: float
    slope_se: float
    intercept: float
    intercept_se: float
    rms_residual: float
    points: int


def fit_line(x: np.ndarray, y: np.ndarray) -> LineFit:
    """OLS line through finite (x, y) pairs; standard errors from the residuals with N - 2
    degrees of freedom (NaN with fewer than 3 points)."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    n = x.size
    if n < 2:
        return LineFit(math.nan, math.nan, math.nan, math.nan, math.nan, n)
    xm, ym = mean(x), mean(y)  # exactly rounded sums: the same on every CPU (see exact_sums)
    dx = x - xm
    sxx = dot(dx, dx)
    if sxx == 0.0:
        return LineFit(math.nan, math.nan, math.nan, math.nan, math.nan, n)
    slope = dot(dx, y - ym) / sxx
    intercept = ym - slope * xm
    resid = (y - ym) - slope * dx  # about the centroid: no cancellation against the intercept
    rss = dot(resid, resid)
    if n > 2:
        s2 = rss / (n - 2)
        slope_se = math.sqrt(s2 / sxx)
        intercept_se = math.sqrt(s2 * (1.0 / n + xm * xm / sxx))
    else:
        slope_se = intercept_se = math.nan
    return LineFit(slope, slope_se, intercept, intercept_se, math.sqrt(rss / n), n)


def fit_speed(contacts: np.ndarray, times: np.ndarray) -> tuple[float, float]:
    """(speed, standard error) of a pulse: t = a + j / c fitted by :func:`fit_line` over the
    finite (contact, arrival time) points, in grain diameters per time unit.  The slope's
    standard error s_b gives s_c = s_b c^2.  NaN with fewer than 3 points or a slope that is not
    positive (no travelling pulse).  The one speed fit of the project."""
    line = fit_line(contacts, times)
    if line.points < 3 or not line.slope > 0.0:
        return math.nan, math.nan
    c = 1.0 / line.slope
    return c, line.slope_se * c * c


def first_arrivals(
    contact: np.ndarray,
    time: np.ndarray,
    contacts: np.ndarray,
    count: int = 1,
    value: np.ndarray | None = None,
    min_value: float = -math.inf,
) -> np.ndarray:
    """Arrival times (count, len(contacts)) of the first ``count`` peaks at each contact of
    ``contacts``, in time order; with ``value`` (the peaks' compressions) only peaks above
    ``min_value`` count.  NaN where a contact has fewer.  ``contact``/``time``/``value`` are the
    peak arrays of a raw dataset (NaN padding allowed)."""
    contact = np.asarray(contact, dtype=float)
    time = np.asarray(time, dtype=float)
    ok = np.isfinite(time) & np.isfinite(contact)
    if value is not None:
        ok &= np.asarray(value, dtype=float) > min_value
    c, t = contact[ok].astype(np.int64), time[ok]
    contacts = np.asarray(contacts)
    out = np.full((count, contacts.size), np.nan)
    for k, j in enumerate(contacts):
        tj = np.sort(t[c == j])[:count]
        out[: tj.size, k] = tj
    return out
