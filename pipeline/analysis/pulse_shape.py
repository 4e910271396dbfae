"""The shape of a compression pulse on the chain: its width, how evenly grains share a velocity
profile, and how a periodic oscillation settles after a transient.

Units: lengths in grain diameters, times in the scene's time unit.  A compression profile is the
overlap at consecutive contacts (contact j between grain j-1 and grain j) at one time, so its
sample spacing is one grain diameter.
"""

from __future__ import annotations

import math

import numpy as np


def half_max_width(profile: np.ndarray, spacing: float = 1.0) -> float:
    """Full width at half maximum of a single-peaked sampled ``profile`` (``spacing`` between
    samples): the distance between the two half-maximum crossings on either side of the largest
    sample, each found by linear interpolation between the samples that straddle it.  NaN when
    either crossing lies outside the samples (the pulse is cut off) or the maximum is not
    positive."""
    y = np.asarray(profile, dtype=float)
    if y.size < 3 or not np.isfinite(y).all():
        return math.nan
    i = int(np.argmax(y))
    peak = y[i]
    if not peak > 0.0:
        return math.nan
    half = 0.5 * peak
    left = np.flatnonzero(y[:i] < half)
    right = np.flatnonzero(y[i + 1 :] < half)
    if left.size == 0 or right.size == 0:
        return math.nan
    a = int(left[-1])  # y[a] < half <= y[a + 1]
    b = i + 1 + int(right[0])  # y[b - 1] >= half > y[b]
    xa = a + (half - y[a]) / (y[a + 1] - y[a])
    xb = (b - 1) + (y[b - 1] - half) / (y[b - 1] - y[b])
    return float((xb - xa) * spacing)


def effective_grains(profiles: np.ndarray) -> np.ndarray:
    """Evenness of each velocity profile (rows: profiles, columns: grains): the participation
    number (sum v+)^2 / sum v+^2 of its positive velocities v+, the number of grains that would
    carry them if shared evenly (1: one grain moves; k: k equal velocities).  For a fixed sum of
    velocities (momentum) the kinetic energy is least when this is largest."""
    pos = np.maximum(np.asarray(profiles, dtype=float), 0.0)
    return pos.sum(axis=-1) ** 2 / np.sum(pos**2, axis=-1)


def peak_offset(profile: np.ndarray) -> float:
    """Where the maximum of a sampled single-peaked ``profile`` lies between samples: the vertex
    of the parabola through the largest sample and its two neighbours, relative to the largest
    sample, in samples (-0.5 .. 0.5); NaN at an edge."""
    y = np.asarray(profile, dtype=float)
    i = int(np.argmax(y))
    if i == 0 or i == y.size - 1:
        return math.nan
    den = y[i - 1] - 2.0 * y[i] + y[i + 1]
    return float(0.5 * (y[i - 1] - y[i + 1]) / den) if den != 0.0 else 0.0


def sampled_offsets(profile: np.ndarray, points_per_grain: int) -> np.ndarray:
    """:func:`peak_offset` of a continuous profile sampled once per grain at each of the
    ``points_per_grain`` phases (the companion of :func:`sampled_widths`)."""
    y = np.asarray(profile, dtype=float)
    return np.array([peak_offset(y[p::points_per_grain]) for p in range(points_per_grain)])


def sampled_widths(profile: np.ndarray, points_per_grain: int) -> np.ndarray:
    """:func:`half_max_width` of a continuous profile (``points_per_grain`` samples per grain
    diameter) sampled once per grain diameter, at each of the ``points_per_grain`` phases of the
    sampling grid: what the same estimator gives on a chain, where the pulse is seen only at the
    contacts, at every position of the pulse between two contacts (grain diameters)."""
    y = np.asarray(profile, dtype=float)
    return np.array([half_max_width(y[p::points_per_grain]) for p in range(points_per_grain)])


def refined_extrema(t: np.ndarray, y: np.ndarray, kind: str) -> tuple[np.ndarray, np.ndarray]:
    """(times, values) of the strict local maxima (``kind="max"``) or minima (``"min"``) of the
    sampled series ``y(t)``, each refined by the parabola through the sample and its two
    neighbours (uniform sampling assumed)."""
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    s = 1.0 if kind == "max" else -1.0
    if kind not in ("max", "min"):
        raise ValueError(f"kind must be 'max' or 'min', not {kind!r}")
    z = s * y
    i = np.flatnonzero((z[1:-1] > z[:-2]) & (z[1:-1] >= z[2:])) + 1
    ym, y0, yp = y[i - 1], y[i], y[i + 1]
    den = ym - 2.0 * y0 + yp
    with np.errstate(divide="ignore", invalid="ignore"):
        d = np.where(den != 0.0, 0.5 * (ym - yp) / den, 0.0)
    h = np.diff(t).mean() if t.size > 1 else 0.0
    return t[i] + d * h, y0 - 0.25 * (ym - yp) * d


def cycle_swings(t: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(times of the maxima, peak-to-trough swing of each cycle) of an oscillating series: for
    each refined local maximum, its value minus the refined minimum that follows it (same unit
    as ``y``); the last maximum, with no minimum after it, is dropped."""
    tmax, ymax = refined_extrema(t, y, "max")
    tmin, ymin = refined_extrema(t, y, "min")
    times, swings = [], []
    for tm, ym in zip(tmax, ymax):
        after = np.flatnonzero(tmin > tm)
        if after.size:
            times.append(tm)
            swings.append(ym - ymin[after[0]])
    return np.array(times), np.array(swings)


def settled_cycle(swings: np.ndarray, steady: float, tolerance: float) -> int:
    """End of an oscillation's transient: the index of the first cycle from which on every swing
    stays within ``tolerance`` (relative) of the ``steady`` swing; -1 when the last one does
    not."""
    s = np.asarray(swings, dtype=float)
    off = np.flatnonzero(~(np.abs(s / steady - 1.0) <= tolerance))
    if off.size == 0:
        return 0
    return -1 if off[-1] + 1 >= s.size else int(off[-1] + 1)
