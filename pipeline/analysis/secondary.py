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

from pipeline.analysis import soliton_tables as st
from pipeline.analysis import solitons as so
from pipeline.analysis.fits import fit_line, fit_speed
from pipeline.store.variables import Variable

SPEED_MIN_PEAKS = 5
"""Fewest peaks of the secondary after its detachment for its speed fit (else its whole track)."""


def _line(contacts: np.ndarray, times: np.ndarray) -> tuple[float, float]:
    """(intercept, slope) of t = a + b j by least squares."""
    line = fit_line(contacts, times)
    return line.intercept, line.slope


def generation_contact(secondary: so.Track, primary: so.Track, fit: int = 5) -> float:
    """Where the secondary soliton branches off ``primary`` (fractional contact).

    Straight lines t = a + b j are fitted to the first ``fit`` peaks of the secondary track and
    to the primary's peaks on the same contacts (or its nearest ``fit`` contacts); the contact
    where the two lines cross is returned (NaN if they do not cross ahead of the secondary's
    first resolved contact)."""
    n = min(fit, len(secondary))
    js = secondary.contact[:n]
    a_s, b_s = _line(js, secondary.time[:n])
    on = np.isin(primary.contact, js)
    if on.sum() < 2:
        near = np.argsort(np.abs(primary.contact - js.mean()))[:n]
        on = np.zeros(len(primary), bool)
        on[near] = True
    a_p, b_p = _line(primary.contact[on], primary.time[on])
    if b_s <= b_p:
        return math.nan
    j = (a_p - a_s) / (b_s - b_p)
    return float(j) if j <= secondary.first else math.nan


def find_secondary(
    tracks: list[so.Track], primaries: list[so.Track], max_lag: float = 6.0, fit: int = 5
) -> so.Track | None:
    """The secondary soliton (see docs/solitons.md), or None.

    Among tracks that are not primaries: its first peak lies 0 < t - t_last_primary <= max_lag
    (time units) behind the last primary at the same contact, it is slower there than that
    primary (larger arrival-time step), and :func:`generation_contact` lies inside the chain
    (>= 0).  The strongest (median amplitude) such track is returned."""
    if not primaries:
        return None
    last = primaries[-1]
    ids = {id(p) for p in primaries}
    best: so.Track | None = None
    for tr in tracks:
        if id(tr) in ids:
            continue
        lag = tr.time[0] - last.time_at(tr.first)
        if not (0.0 < lag <= max_lag):
            continue
        g = generation_contact(tr, last, fit)
        if not (math.isfinite(g) and g >= 0.0):
            continue
        if best is None or tr.strength > best.strength:
            best = tr
    return best


def trough_ratio(field: xr.DataArray, lead: so.Track, trail: so.Track) -> tuple[np.ndarray, np.ndarray]:
    """(contacts, ratio): at each contact of ``trail`` inside the field, the smallest
    compression between the two arrival times (lead's, trail's) divided by the trail's peak
    amplitude.  ``field`` is a compression field on (compression_time, contact)."""
    times = field["compression_time"].values
    have = {int(c) for c in field["contact"].values}
    js, ratios = [], []
    for j, t_trail, a_trail in zip(trail.contact, trail.time, trail.amplitude):
        t_lead = lead.time_at(int(j))
        if int(j) not in have or not math.isfinite(t_lead):
            continue
        inside = (times > t_lead) & (times < t_trail)
        if inside.sum() < 1 or t_trail > times[-1]:
            continue
        x = field.sel(contact=int(j)).values[inside]
        js.append(int(j))
        ratios.append(float(np.nanmin(x)) / float(a_trail))
    return np.array(js, dtype=np.int64), np.array(ratios)


def detachment_contact(contacts: np.ndarray, ratio: np.ndarray, fraction: float = 0.1) -> float:
    """First contact at which the trough ratio falls below ``fraction`` (fractional, by
    log-linear interpolation from the contact before; NaN if it never does)."""
    below = np.flatnonzero(ratio < fraction)
    if below.size == 0:
        return math.nan
    i = int(below[0])
    if i == 0 or ratio[i - 1] <= 0 or ratio[i] <= 0 or contacts[i] - contacts[i - 1] != 1:
        return float(contacts[i])
    l0, l1, lf = math.log(ratio[i - 1]), math.log(ratio[i]), math.log(fraction)
    return float(contacts[i - 1] + (l0 - lf) / (l0 - l1))


@dataclass(frozen=True)
class SecondaryCase:
    """What :func:`secondary_case` measures on one run; NaN (or -1 for a contact index) where
    no secondary soliton is found or a quantity is undefined.

    ``tracks``: ``arrival_time``, ``peak_amplitude``, ``speed`` arrays (soliton, contact) of the
    primaries then the secondary, NaN-padded to the rows asked for; ``speeds``: the primaries'
    late-window speed table; ``trough_ratio``: on the contacts asked for;
    ``detachment_by_fraction``: the detachment contact at each of the fractions asked for."""

    tracks: dict[str, np.ndarray]
    speeds: st.SpeedTable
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
    member: int,
    contacts: np.ndarray,
    fractions: Sequence[float],
    rows: int,
    fraction: float = so.DETACH_FRACTION,
) -> SecondaryCase:
    """The secondary soliton of run ``member`` of a group's raw dataset ``ds``,
    with its tracks and trough ratio on ``contacts``, its detachment at ``fraction`` and at each
    of ``fractions``, and ``rows`` track rows (see :class:`SecondaryCase`).  The primaries' speed
    table is fitted over a window of ``so.FIT_WINDOW // 2`` contacts ending ``so.END_MARGIN``
    contacts before the chain's end."""
    phys = so.physics_of(ds, member)
    tracks, prim = so.primaries(ds, member, phys.strikers)
    sec = find_secondary(tracks, prim, so.MAX_LAG, so.GENERATION_FIT)
    field_ = ds["compression"].isel(member=member)
    last = phys.grains - 1 - so.END_MARGIN
    speeds = st.SpeedTable()
    for tr in prim:
        speeds.add(so.truncated(tr, last), phys, so.FIT_WINDOW // 2, 0, so.SETTLE_TOLERANCE)
    arrays = st.track_arrays(prim + ([sec] if sec else []), contacts)
    if len(prim) < rows:
        for k in arrays:
            arrays[k] = np.vstack([arrays[k], np.full((rows - arrays[k].shape[0], contacts.size), np.nan)])
    ratio = np.full(contacts.size, np.nan)
    if sec is None:
        nan = math.nan
        return SecondaryCase(
            arrays, speeds, nan, -1, nan, -1, nan, nan, nan, nan, nan, (nan,) * len(fractions), ratio
        )
    js, r = trough_ratio(field_, prim[-1], sec)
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
        generation_contact=generation_contact(sec, prim[-1], so.GENERATION_FIT),
        first_resolved_contact=sec.first,
        detachment_contact=detachment_contact(js, r, fraction),
        detachment_first_contact=first_below,
        max_amplitude=float(np.max(sec.amplitude)),
        amplitude_ratio=float(np.max(sec.amplitude) / np.nanmedian(prim[-1].amplitude)),
        speed=c_sec,
        speed_se=c_se,
        c0_prime=phys.c0_prime(c_sec),
        detachment_by_fraction=tuple(detachment_contact(js, r, f) for f in fractions),
        trough_ratio=ratio,
    )


# ----------------------------------------------------------------------------- as variables

_FIELDS: dict[str, tuple[str, type, str, str]] = {
    "generation_contact": (
        "generation_contact",
        float,
        "1",
        "contact where the line through the secondary's first peaks meets the 2nd primary's line",
    ),
    "first_resolved_contact": (
        "first_resolved_contact",
        np.int32,
        "1",
        "first contact where the secondary soliton is a separate compression maximum",
    ),
    "detachment_contact": (
        "detachment_contact",
        float,
        "1",
        "contact where trough/secondary peak first falls below detach_fraction (log-interpolated)",
    ),
    "detachment_first_contact": (
        "detachment_first_contact",
        np.int32,
        "1",
        "first whole contact with trough/secondary peak below detach_fraction",
    ),
    "secondary_max_amplitude": (
        "max_amplitude",
        float,
        "grain diameters",
        "largest peak compression of the secondary soliton in the recorded window",
    ),
    "secondary_amplitude_ratio": (
        "amplitude_ratio",
        float,
        "1",
        "secondary_max_amplitude / median peak compression of the 2nd primary",
    ),
    "secondary_speed": (
        "speed",
        float,
        "grain diameters per time unit",
        "speed of the secondary soliton: line fit of its arrival times from its detachment on",
    ),
    "secondary_speed_se": (
        "speed_se",
        float,
        "grain diameters per time unit",
        "standard error of secondary_speed",
    ),
    "secondary_c0_prime": ("c0_prime", float, "1", "C0' of the secondary soliton (Eq. 5 with its speed)"),
}
"""Per-run variables: the field of :class:`SecondaryCase`, its dtype, units and long name."""


def case_variables(dim: str) -> dict[str, Variable]:
    """Declarations of the variables of :func:`case_data` over runs along ``dim``: per run,
    (``dim``, soliton, contact) for the tracks, (``dim``, primary) for the speed table,
    (``dim``, trough_fraction) and (``dim``, contact) for the detachment and the trough ratio."""
    return {
        **{name: Variable((dim,), units, long) for name, (_, _, units, long) in _FIELDS.items()},
        **st.track_variables((dim, "soliton", "contact")),
        **st.speed_variables((dim, "primary")),
        "detachment_contact_by_fraction": Variable(
            (dim, "trough_fraction"),
            "1",
            "detachment contact for other trough-to-peak fractions (sensitivity)",
        ),
        "trough_ratio": Variable(
            (dim, "contact"), "1", "smallest compression between 2nd primary and secondary / secondary peak"
        ),
    }


def case_data(cases: Sequence[SecondaryCase], dim: str) -> dict[str, tuple[tuple[str, ...], np.ndarray]]:
    """The :class:`SecondaryCase` s of runs along ``dim`` as (dims, array) per variable of
    :func:`case_variables`."""
    data = {
        name: ((dim,), np.array([getattr(c, key) for c in cases], dtype=dtype))
        for name, (key, dtype, _, _) in _FIELDS.items()
    }
    for k in st.TRACK_ATTRS:
        data[k] = ((dim, "soliton", "contact"), np.stack([c.tracks[k] for c in cases]))
    tables = [c.speeds.arrays() for c in cases]
    for k in st.SPEED_ATTRS:
        data[k] = ((dim, "primary"), np.stack([t[k] for t in tables]))
    data["detachment_contact_by_fraction"] = (
        (dim, "trough_fraction"),
        np.array([c.detachment_by_fraction for c in cases], dtype=float),
    )
    data["trough_ratio"] = ((dim, "contact"), np.stack([c.trough_ratio for c in cases]))
    return data


DEFINITIONS = {
    "secondary_definition": (
        "strongest non-primary track whose first peak lies 0 < lag <= max_lag behind the 2nd primary and "
        "whose generation contact is >= 0"
    ),
    "generation_definition": (
        f"intersection of straight lines t = a + b j fitted to the first {so.GENERATION_FIT} peaks of the "
        "secondary and to the 2nd primary on the same contacts"
    ),
    "detachment_definition": (
        "first contact where min(compression between the 2nd primary's and the secondary's arrival) / "
        f"secondary peak < {so.DETACH_FRACTION}, log-linearly interpolated"
    ),
    "detach_fraction": so.DETACH_FRACTION,
    "generation_fit": so.GENERATION_FIT,
    "max_lag": so.MAX_LAG,
    "end_margin": so.END_MARGIN,
}
"""Attributes of a derived dataset of secondary solitons: how each is defined, with its parameters."""


def first_below(contacts: np.ndarray, trough_ratio: np.ndarray, fraction: float) -> int:
    """The first of ``contacts`` where a stored trough ratio is below ``fraction`` (-1: never)."""
    ratio = np.asarray(trough_ratio, dtype=float)
    below = np.asarray(contacts)[np.isfinite(ratio) & (ratio < fraction)]
    return int(below[0]) if below.size else -1
