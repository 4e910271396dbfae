"""Speed profiles: the speed of each primary soliton at every contact, of every run of a group,
and what a claim reads from a stored profile without its track (where it is fastest, where it
has slowed half-way, where it has settled at any tolerance), so that a claim can be re-evaluated
at other values of its choices from the derived dataset alone.

Contact j lies between grain j-1 and grain j (contact 0: the impact point); speeds in grain
diameters per time unit, NaN at contacts off the track."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import xarray as xr

from pipeline.analysis import soliton_tables as st
from pipeline.analysis import solitons as so


@dataclass(frozen=True)
class PrimarySpeeds:
    """The k primaries of each of the runs ``members`` (in that order): ``table`` the speed
    table (:class:`~pipeline.analysis.st.SpeedTable` arrays, shape (runs, k)) over the
    late window of ``so.FIT_WINDOW`` contacts, ``speed`` (runs, k, contact) the speed at each of
    ``contacts``, ``physics`` each run's :class:`~pipeline.analysis.solitons.Physics`."""

    members: list[int]
    table: dict[str, np.ndarray]
    speed: np.ndarray
    physics: list[so.Physics]


def primary_speeds(
    ds: xr.Dataset, k: int, contacts: np.ndarray, members: list[int] | None = None
) -> PrimarySpeeds:
    """:class:`PrimarySpeeds` of the first ``k`` primaries of the runs ``members`` (default:
    all, in member order) of a group's raw dataset ``ds``; speeds settled at
    ``so.SETTLE_TOLERANCE``."""
    members = so.members_of(ds) if members is None else list(members)
    table = st.SpeedTable()
    speed, physics = [], []
    for m in members:
        phys = so.physics_of(ds, m)
        _, prim = so.primaries(ds, m, k)
        for tr in prim[:k]:
            table.add(tr, phys, so.FIT_WINDOW, 0, so.SETTLE_TOLERANCE)
        speed.append(st.track_arrays(list(prim[:k]), contacts)["speed"])
        physics.append(phys)
    return PrimarySpeeds(members, table.arrays((len(members), k)), np.stack(speed), physics)


def settled_contacts(
    contacts: np.ndarray,
    speed: np.ndarray,
    asymptotic_speed: np.ndarray,
    last_contact: np.ndarray,
    tolerance: float,
) -> np.ndarray:
    """:func:`~pipeline.analysis.solitons.settled_contact_of` of every profile: ``speed`` (...,
    contact) at ``contacts``, each profile's asymptotic speed and the last contact of its fit
    window (shape ...); -1 where a soliton never settles.  Float array of shape ...."""
    speed = np.asarray(speed, dtype=float)
    asymptotic_speed = np.asarray(asymptotic_speed, dtype=float)
    last_contact = np.asarray(last_contact)
    out = np.empty(speed.shape[:-1])
    for i in np.ndindex(out.shape):
        out[i] = so.settled_contact_of(
            contacts, speed[i], float(asymptotic_speed[i]), tolerance, int(last_contact[i])
        )
    return out


def fastest_contact(contacts: np.ndarray, speed: np.ndarray, last_contact: int) -> int | None:
    """The contact of the largest finite speed at or before ``last_contact`` (near the chain's
    far end the speeds feel the wall); None where there is none."""
    top = _fastest(np.asarray(contacts), np.asarray(speed, dtype=float), last_contact)
    return None if top is None else int(np.asarray(contacts)[top])


def halfway_contact(
    contacts: np.ndarray, speed: np.ndarray, asymptotic_speed: float, last_contact: int
) -> int | None:
    """First contact after the speed maximum (:func:`fastest_contact`) where the speed has
    dropped half-way from it to ``asymptotic_speed``; None where it never does (or no maximum)."""
    contacts, c = np.asarray(contacts), np.asarray(speed, dtype=float)
    top = _fastest(contacts, c, last_contact)
    if top is None:
        return None
    half = 0.5 * (c[top] + asymptotic_speed)
    below = np.flatnonzero(_kept(contacts, c, last_contact) & (contacts > contacts[top]) & (c <= half))
    return int(contacts[below[0]]) if below.size else None


def _kept(contacts: np.ndarray, c: np.ndarray, last_contact: int) -> np.ndarray:
    return np.isfinite(c) & (contacts <= last_contact)


def _fastest(contacts: np.ndarray, c: np.ndarray, last_contact: int) -> int | None:
    keep = _kept(contacts, c, last_contact)
    return int(np.argmax(np.where(keep, c, -np.inf))) if keep.any() else None


def reach(x: np.ndarray, deviation: np.ndarray, tolerance: float) -> float:
    """Smallest sweep value ``x`` (increasing) from which on ``deviation`` stays <= ``tolerance``,
    linearly interpolated between the last sweep point above it and the first below (``x[0]``
    when none is above, NaN when the last point is above)."""
    above = np.flatnonzero(~(deviation <= tolerance))
    if above.size == 0:
        return float(x[0])
    i = int(above[-1])
    if i + 1 >= x.size:
        return math.nan
    d0, d1 = deviation[i], deviation[i + 1]
    return float(x[i] + (d0 - tolerance) / (d0 - d1) * (x[i + 1] - x[i]))
