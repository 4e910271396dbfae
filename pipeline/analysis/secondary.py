"""The secondary soliton of a run of touching strikers, measured in one typed result.

:func:`secondary_case` finds the primaries and the secondary soliton of one run (a member of a
sweep, or a single run) and measures where the secondary is generated (the branch point of its
track off the last primary's), first resolved as a separate compression maximum and detached
(the trough between the last primary and the secondary below a fraction of the secondary's
peak), its largest amplitude (absolute and over the last primary's median), its speed and C0',
and the primaries' late-window speed table.  Contact j lies between grain j-1 and grain j,
contact 0 = impact point; lengths in grain diameters, times in time units.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import xarray as xr

from pipeline.analysis import solitons as so
from pipeline.analysis.fits import fit_speed

SPEED_MIN_PEAKS = 5
"""Fewest peaks of the secondary after its detachment for its speed fit (else its whole track)."""


@dataclass(frozen=True)
class SecondaryCase:
    """What :func:`secondary_case` measures on one run; NaN (or -1 for a contact index) where
    no secondary soliton is found or a quantity is undefined.

    ``tracks``: ``arrival_time``, ``peak_amplitude``, ``speed`` arrays (soliton, contact) of the
    primaries then the secondary, NaN-padded to the rows asked for; ``speeds``: the primaries'
    late-window speed table; ``trough_ratio``: on the contacts asked for;
    ``detachment_by_fraction``: the detachment contact at each of the fractions asked for."""

    tracks: dict[str, np.ndarray]
    speeds: so.SpeedTable
    generation_contact: float
    first_resolved_contact: int
    detachment_contact: float
    detachment_first_contact: int
    max_amplitude: float
    amplitude_ratio: float
    speed: float
    speed_se: float
    c0_prime: float
    detachment_by_fraction: tuple[float, ...]
    trough_ratio: np.ndarray


def secondary_speed(sec: so.Track, detached: int, min_peaks: int = SPEED_MIN_PEAKS) -> tuple[float, float]:
    """(speed, standard error) of the secondary soliton, grain diameters per time unit: a line
    fit of its arrival times on the contacts from ``detached`` (its first detached contact) on,
    or on its whole track when fewer than ``min_peaks`` peaks lie there."""
    keep = sec.contact >= detached if detached >= 0 else np.ones(len(sec), bool)
    if np.count_nonzero(keep) < min_peaks:
        keep = np.ones(len(sec), bool)
    return fit_speed(sec.contact[keep], sec.time[keep])


def secondary_case(
    ds: xr.Dataset,
    member: int | None,
    contacts: np.ndarray,
    fractions: Sequence[float],
    rows: int,
    fraction: float = so.DETACH_FRACTION,
) -> SecondaryCase:
    """The secondary soliton of member ``member`` of raw dataset ``ds`` (None: a single run),
    with its tracks and trough ratio on ``contacts``, its detachment at ``fraction`` and at each
    of ``fractions``, and ``rows`` track rows (see :class:`SecondaryCase`).  The primaries' speed
    table is fitted over a window of ``so.FIT_WINDOW // 2`` contacts ending ``so.END_MARGIN``
    contacts before the chain's end."""
    phys = so.physics_of(ds, member)
    tracks, prim = so.primaries(ds, member, phys.strikers)
    sec = so.find_secondary(tracks, prim, so.MAX_LAG, so.GENERATION_FIT)
    field_ = ds["compression"] if member is None else ds["compression"].isel(member=member)
    last = phys.grains - 1 - so.END_MARGIN
    speeds = so.SpeedTable()
    for tr in prim:
        speeds.add(so.truncated(tr, last), phys, so.FIT_WINDOW // 2, 0, so.SETTLE_TOLERANCE)
    arrays = so.track_arrays(prim + ([sec] if sec else []), contacts)
    if len(prim) < rows:
        for k in arrays:
            arrays[k] = np.vstack([arrays[k], np.full((rows - arrays[k].shape[0], contacts.size), np.nan)])
    ratio = np.full(contacts.size, np.nan)
    if sec is None:
        nan = math.nan
        return SecondaryCase(
            arrays, speeds, nan, -1, nan, -1, nan, nan, nan, nan, nan, (nan,) * len(fractions), ratio
        )
    js, r = so.trough_ratio(field_, prim[-1], sec)
    pos = {int(j): i for i, j in enumerate(contacts)}
    for j, v in zip(js, r):
        if int(j) in pos:
            ratio[pos[int(j)]] = v
    below = js[r < fraction]
    first_below = int(below[0]) if below.size else -1
    c_sec, c_se = secondary_speed(sec, first_below)
    return SecondaryCase(
        tracks=arrays,
        speeds=speeds,
        generation_contact=so.generation_contact(sec, prim[-1], so.GENERATION_FIT),
        first_resolved_contact=sec.first,
        detachment_contact=so.detachment_contact(js, r, fraction),
        detachment_first_contact=first_below,
        max_amplitude=float(np.max(sec.amplitude)),
        amplitude_ratio=float(np.max(sec.amplitude) / np.nanmedian(prim[-1].amplitude)),
        speed=c_sec,
        speed_se=c_se,
        c0_prime=phys.c0_prime(c_sec),
        detachment_by_fraction=tuple(so.detachment_contact(js, r, f) for f in fractions),
        trough_ratio=ratio,
    )
