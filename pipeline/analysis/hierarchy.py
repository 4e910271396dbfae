"""The hierarchy of the solitons of k strikers: gaps between neighbouring levels of a
coefficient table, how weak the tracks beyond the k primaries are, and how far apart two
solitons travel.

A table ``c[k_index, q_index]`` holds one value per soliton q of each striker count k (NaN where
q > k).  Tracks are :class:`pipeline.analysis.solitons.Track` sorted by decreasing strength
(median peak compression, grain diameters).
"""

from __future__ import annotations

import math

import numpy as np

from pipeline.analysis.solitons import Track


def neighbour_gaps(c: np.ndarray) -> np.ndarray:
    """For each finite ``c[i, q]``: the smallest |difference| to its neighbouring levels q-1, q+1
    of the same row (NaN where the row has no finite neighbour, e.g. k = 1)."""
    gaps = np.full_like(np.asarray(c, dtype=float), np.nan)
    for i, row in enumerate(np.asarray(c, dtype=float)):
        for q in range(row.size):
            if not math.isfinite(row[q]):
                continue
            near = [
                abs(row[q] - row[p]) for p in (q - 1, q + 1) if 0 <= p < row.size and math.isfinite(row[p])
            ]
            if near:
                gaps[i, q] = min(near)
    return gaps


def strength_ratios(tracks: list[Track], k: int) -> tuple[float, float]:
    """(strength of the (k+1)-th strongest track / that of the k-th, or 0 when there is none;
    the smallest ratio of consecutive primaries, strength(q+1) / strength(q) for q < k, or NaN
    for k = 1).  ``tracks`` sorted by decreasing strength, at least ``k`` of them."""
    s = [tr.strength for tr in tracks]
    if len(s) < k:
        raise ValueError(f"{len(s)} tracks, fewer than the {k} primaries")
    extra = s[k] / s[k - 1] if len(s) > k else 0.0
    steps = [s[q + 1] / s[q] for q in range(k - 1)]
    return extra, (min(steps) if steps else math.nan)


def separation(lead: Track, trail: Track, contacts: np.ndarray) -> np.ndarray:
    """At each contact j of ``trail``: contact of ``lead`` at the time trail's maximum reaches j
    (linear in arrival time along lead's track) minus j; NaN where lead's track does not cover it."""
    out = np.full(contacts.size, np.nan)
    for j, t in zip(trail.contact, trail.time):
        if lead.time[0] <= t <= lead.time[-1] and 0 <= j < contacts.size:
            out[int(j)] = float(np.interp(t, lead.time, lead.contact.astype(float))) - float(j)
    return out
