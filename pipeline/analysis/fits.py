"""Least-squares lines and the peak arrivals they are fitted to: one implementation each.

``fit_line`` is the ordinary least-squares line with the textbook standard errors (the power laws
of :mod:`pipeline.analysis.exponents` and the observed orders of
:mod:`pipeline.analysis.work_precision` call it); ``first_arrivals`` reads the arrival times of
the first peaks at each contact from a raw dataset's peak arrays (contact j between grain j-1 and
grain j, times in the run's time units; NaN padding of ragged sweeps is ignored).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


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
    xm, ym = x.mean(), y.mean()
    dx = x - xm
    sxx = float(dx @ dx)
    if sxx == 0.0:
        return LineFit(math.nan, math.nan, math.nan, math.nan, math.nan, n)
    slope = float(dx @ (y - ym)) / sxx
    intercept = float(ym - slope * xm)
    resid = y - (intercept + slope * x)
    rss = float(resid @ resid)
    if n > 2:
        s2 = rss / (n - 2)
        slope_se = math.sqrt(s2 / sxx)
        intercept_se = math.sqrt(s2 * (1.0 / n + xm * xm / sxx))
    else:
        slope_se = intercept_se = math.nan
    return LineFit(slope, slope_se, intercept, intercept_se, math.sqrt(rss / n), n)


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
