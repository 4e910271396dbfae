"""Soliton tracks, speeds, C0' and the secondary soliton, from the recorded compression peaks.

Units: time in the paper's unit (m = 1, P = 10, 2R = 1), lengths in grain diameters, speeds in
grain diameters per time unit; contact j lies between grain j-1 and grain j, contact 0 is the
impact point.  Every term (peak, track, primary and secondary soliton, speed at a contact,
asymptotic speed and C0', generation, detachment, end of the transient, speed maximum) is
defined in docs/solitons.md; each function's docstring repeats the definition it implements.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import xarray as xr

from pipeline.analysis.fits import fit_line, fit_speed
from pipeline.engine.chain import c0_prime
from pipeline.scenes.model import Chain, Law, Strikers
from pipeline.store import members

# --------------------------------------------------------------------------------------------
# Tracks
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TrackParams:
    """Rules that link peaks at successive contacts into a track (see module docstring).

    ``max_step``: largest arrival-time step between consecutive contacts (time units; a pulse
    slower than 1/max_step grain diameters per time unit is not tracked).  ``step_tolerance``:
    largest relative change of the step from one link to the next.  ``amplitude_ratio``: largest
    factor by which the peak amplitude may change from one contact to the next.
    ``min_length``: tracks on fewer contacts are dropped."""

    max_step: float = 3.0
    step_tolerance: float = 0.25
    amplitude_ratio: float = 1.5
    min_length: int = 6


@dataclass(frozen=True)
class Track:
    """One pulse: ``contact`` consecutive indices, ``time`` arrival times of its peak (time
    units), ``amplitude`` peak compressions (grain diameters)."""

    contact: np.ndarray
    time: np.ndarray
    amplitude: np.ndarray

    @property
    def first(self) -> int:
        return int(self.contact[0])

    @property
    def last(self) -> int:
        return int(self.contact[-1])

    @property
    def strength(self) -> float:
        """Median peak amplitude (grain diameters)."""
        return float(np.median(self.amplitude))

    def __len__(self) -> int:
        return int(self.contact.size)

    def time_at(self, contact: int) -> float:
        """Arrival time at ``contact`` (NaN off the track)."""
        i = contact - self.first
        return float(self.time[i]) if 0 <= i < len(self) else math.nan

    def amplitude_at(self, contact: int) -> float:
        """Peak amplitude at ``contact`` (NaN off the track)."""
        i = contact - self.first
        return float(self.amplitude[i]) if 0 <= i < len(self) else math.nan


def _by_contact(contact: np.ndarray, time: np.ndarray, amplitude: np.ndarray) -> dict[int, np.ndarray]:
    """Peak indices per contact, each list sorted by time."""
    out: dict[int, np.ndarray] = {}
    order = np.lexsort((time, contact))
    c_sorted = contact[order]
    bounds = np.flatnonzero(np.diff(c_sorted)) + 1
    for chunk in np.split(order, bounds):
        if chunk.size:
            out[int(contact[chunk[0]])] = chunk
    return out


def _next_peak(
    cands: np.ndarray,
    used: np.ndarray,
    t_now: float,
    a_now: float,
    step_prev: float | None,
    direction: int,
    time: np.ndarray,
    amplitude: np.ndarray,
    p: TrackParams,
) -> int | None:
    """The peak among ``cands`` that continues a track now at (t_now, a_now), or None.

    ``direction`` +1 looks at the next contact (later arrival), -1 at the previous one (earlier
    arrival).  With a previous step the candidate whose step is closest to it wins; without one
    (the first link) the nearest in time wins."""
    best, best_cost = None, math.inf
    log_r = math.log(p.amplitude_ratio)
    for i in cands:
        if used[i]:
            continue
        step = (time[i] - t_now) * direction
        if not 0.0 < step <= p.max_step:
            continue
        if abs(math.log(amplitude[i] / a_now)) > log_r:
            continue
        if step_prev is not None:
            if abs(step - step_prev) > p.step_tolerance * step_prev:
                continue
            cost = abs(step - step_prev) / step_prev
        else:
            cost = step
        if cost < best_cost:
            best, best_cost = int(i), cost
    return best


def _grow(
    seed: int,
    direction: int,
    groups: dict[int, np.ndarray],
    used: np.ndarray,
    contact: np.ndarray,
    time: np.ndarray,
    amplitude: np.ndarray,
    p: TrackParams,
) -> list[int]:
    """Peaks that continue the track from ``seed`` in one direction (seed excluded)."""
    out: list[int] = []
    cur, step_prev = seed, None
    while True:
        cands = groups.get(int(contact[cur]) + direction)
        if cands is None:
            return out
        nxt = _next_peak(cands, used, time[cur], amplitude[cur], step_prev, direction, time, amplitude, p)
        if nxt is None:
            return out
        step_prev = (time[nxt] - time[cur]) * direction
        used[nxt] = True
        out.append(nxt)
        cur = nxt


def link_tracks(
    contact: np.ndarray, time: np.ndarray, amplitude: np.ndarray, params: TrackParams = TrackParams()
) -> list[Track]:
    """Link peaks into tracks, strongest first (see the module docstring, "track").

    ``contact``, ``time``, ``amplitude``: one entry per peak (NaN padding is ignored).  The
    strongest unused peak seeds a track, which grows forward (contact j+1, later) and backward
    (contact j-1, earlier) one contact at a time while a peak satisfies the step and amplitude
    rules; its peaks are then used up.  Returns tracks of at least ``min_length`` contacts,
    sorted by decreasing strength (median amplitude)."""
    contact = np.asarray(contact)
    time = np.asarray(time, dtype=float)
    amplitude = np.asarray(amplitude, dtype=float)
    ok = np.isfinite(time) & np.isfinite(amplitude) & (amplitude > 0)
    if contact.dtype.kind == "f":
        ok &= np.isfinite(contact)
    contact, time, amplitude = contact[ok].astype(np.int64), time[ok], amplitude[ok]
    groups = _by_contact(contact, time, amplitude)
    used = np.zeros(contact.size, dtype=bool)
    tracks: list[Track] = []
    for seed in np.argsort(-amplitude, kind="stable"):
        if used[seed]:
            continue
        used[seed] = True
        fwd = _grow(seed, +1, groups, used, contact, time, amplitude, params)
        bwd = _grow(seed, -1, groups, used, contact, time, amplitude, params)
        idx = np.array(bwd[::-1] + [int(seed)] + fwd, dtype=np.int64)
        if idx.size >= params.min_length:
            tracks.append(Track(contact[idx], time[idx], amplitude[idx]))
    tracks.sort(key=lambda tr: -tr.strength)
    return tracks


def track_speed(track: Track) -> np.ndarray:
    """Speed at each contact of the track, ``c_j = 2 / (t_{j+1} - t_{j-1})`` (grain diameters
    per time unit; central difference, NaN at the two ends)."""
    c = np.full(len(track), np.nan)
    if len(track) >= 3:
        c[1:-1] = 2.0 / (track.time[2:] - track.time[:-2])
    return c


# --------------------------------------------------------------------------------------------
# Primary solitons (the secondary soliton: pipeline.analysis.secondary)
# --------------------------------------------------------------------------------------------


def generation_order(tracks: list[Track]) -> list[Track]:
    """Tracks ordered by generation: by arrival time at the latest first-contact among them (a
    contact all of them reach when they overlap), else by arrival time extrapolated there."""
    if len(tracks) < 2:
        return list(tracks)
    ref = max(tr.first for tr in tracks)

    def arrival(tr: Track) -> float:
        t = tr.time_at(ref)
        if math.isfinite(t):
            return t
        last = fit_line(tr.contact[-min(len(tr), 10) :], tr.time[-min(len(tr), 10) :])
        return last.intercept + last.slope * ref

    return sorted(tracks, key=arrival)


def primary_solitons(tracks: list[Track], k: int) -> list[Track]:
    """The k strongest tracks (by median amplitude), in generation order (arrival order)."""
    strongest = sorted(tracks, key=lambda tr: -tr.strength)[:k]
    return generation_order(strongest)


# --------------------------------------------------------------------------------------------
# Speeds
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class SpeedFit:
    """A late-window speed (grain diameters per time unit): ``speed`` on contacts
    ``first..last``, its least-squares ``stderr``, ``settle`` = speed minus the speed of the
    adjacent earlier window, and ``uncertainty`` = sqrt(stderr^2 + settle^2)."""

    speed: float
    stderr: float
    settle: float
    uncertainty: float
    first: int
    last: int


def asymptotic_speed(track: Track, window: int, fit_end: int = 0) -> SpeedFit:
    """Speed over the late window: the last ``window`` contacts of the track, stopping
    ``fit_end`` contacts short of its end, with the settle term from the ``window`` contacts
    before it (see :class:`SpeedFit`).  NaN when the track is shorter than two windows."""
    end = len(track) - fit_end
    if end < 2 * window or window < 3:
        return SpeedFit(math.nan, math.nan, math.nan, math.nan, -1, -1)
    late = slice(end - window, end)
    early = slice(end - 2 * window, end - window)
    c, se = fit_speed(track.contact[late], track.time[late])
    c0, _ = fit_speed(track.contact[early], track.time[early])
    settle = c - c0
    return SpeedFit(
        c, se, settle, math.hypot(se, settle), int(track.contact[late][0]), int(track.contact[late][-1])
    )


def settled_contact(track: Track, speed: float, tolerance: float = 1e-3, last: int | None = None) -> int:
    """End of the transient: the first contact from which on the speed at every contact of the
    track (up to ``last``, default its end) stays within ``tolerance`` (relative) of ``speed``.
    -1 when it never does."""
    return settled_contact_of(track.contact, track_speed(track), speed, tolerance, last)


def settled_contact_of(
    contacts: np.ndarray, speeds: np.ndarray, speed: float, tolerance: float = 1e-3, last: int | None = None
) -> int:
    """:func:`settled_contact` of a stored speed series: ``speeds`` (grain diameters per time
    unit, NaN off the track) at ``contacts`` (increasing), e.g. a row of a derived ``speed``
    variable, so that a claim can recompute it at another ``tolerance`` without the track."""
    contacts, c = np.asarray(contacts), np.asarray(speeds, dtype=float)
    keep = np.isfinite(c)
    if last is not None:
        keep &= contacts <= last
    js, cs = contacts[keep], c[keep]
    if js.size == 0 or not math.isfinite(speed):
        return -1
    off = np.flatnonzero(np.abs(cs / speed - 1.0) > tolerance)
    if off.size == 0:
        return int(js[0])
    if off[-1] + 1 >= js.size:
        return -1
    return int(js[off[-1] + 1])


def speed_max_contact(track: Track, speed: float, tolerance: float = 1e-3, last: int | None = None) -> int:
    """Where a soliton that first speeds up starts to slow down: the contact of the largest
    speed on the track (up to ``last``) if it overshoots the asymptotic ``speed`` by more than
    ``tolerance`` (relative); -1 for a soliton that approaches its speed without overshoot."""
    c = track_speed(track)
    if last is not None:
        c = np.where(track.contact <= last, c, np.nan)
    if not np.isfinite(c).any() or not math.isfinite(speed):
        return -1
    i = int(np.nanargmax(c))
    return int(track.contact[i]) if c[i] > speed * (1.0 + tolerance) else -1


def truncated(track: Track, last: int) -> Track:
    """The part of ``track`` on contacts <= ``last``."""
    keep = track.contact <= last
    return Track(track.contact[keep], track.time[keep], track.amplitude[keep])


# --------------------------------------------------------------------------------------------
# Physics of a raw dataset
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Physics:
    """What C0' needs from a run's scene: the contact law, the grain mass m and the striker
    velocity v0, and the chain length and striker count."""

    law: Law
    grain_mass: float
    v0: float
    grains: int
    strikers: int

    def c0_prime(self, speed: float) -> float:
        """C0' = c / ((P/m)^(1/(n+1)) v0^((n-1)/(n+1))) (``pipeline.engine.chain.c0_prime``)."""
        return c0_prime(speed, self.law, self.grain_mass, self.v0)


def physics_of(ds: xr.Dataset, member: int = 0) -> Physics:
    """Physics of run ``member`` of a group's raw dataset (``pipeline.store.members``)."""
    scene = members.scene(ds, member)
    chain = Chain(**scene["chain"])
    strikers = Strikers(**{k: v for k, v in scene["strikers"].items() if k != "gaps"})
    return Physics(Law(**scene["law"]), chain.mass, strikers.v0, chain.grains, strikers.count)


def member_peaks(run: xr.Dataset) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(contact, time, amplitude) of the recorded peaks of one run (``members.run``, or a
    dataset without ``member`` of the same variables), NaN padding removed."""
    c = run["peak_contact"].values
    t = run["peak_time"].values
    a = run["peak_compression"].values
    ok = np.isfinite(t) & np.isfinite(a) & np.isfinite(c.astype(float))
    return c[ok].astype(np.int64), t[ok], a[ok]


# --------------------------------------------------------------------------------------------
# Derived-dataset building blocks
# --------------------------------------------------------------------------------------------

DEFINITIONS = {
    "track_definition": (
        "one peak of compression per contact on consecutive contacts; arrival-time step 0 < s <= "
        "max_step, each step within step_tolerance (relative) of the previous one, amplitude within a "
        "factor amplitude_ratio of the previous one; grown greedily from the strongest unused peak"
    ),
    "primary_definition": "the k strongest tracks (median amplitude) of a k-striker run, ordered by arrival",
    "speed_definition": "c_j = 2 / (t_{j+1} - t_{j-1}) in grain diameters per time unit (central difference)",
    "c0_prime_definition": (
        "C0' = c / ((P/m)^(1/(n+1)) v0^((n-1)/(n+1))), c the least-squares slope of contact vs arrival "
        "time over the late window (the last fit_window contacts of the track); uncertainty = "
        "sqrt(stderr^2 + settle^2), settle = c(late window) - c(adjacent earlier window)"
    ),
    "transient_definition": (
        "settled_contact: first contact from which the speed stays within settle_tolerance (relative) of "
        "the asymptotic speed"
    ),
}


# --------------------------------------------------------------------------------------------
# Analysis defaults and helpers shared by the figures
# --------------------------------------------------------------------------------------------

FIT_WINDOW = 30
"""Contacts in the late fit window (and in the adjacent window of the settle term)."""
SETTLE_TOLERANCE = 1e-3
"""Relative speed tolerance that ends a transient (``settled_contact``)."""
GENERATION_FIT = 5
"""Peaks of the secondary soliton (from its first resolved one) in its generation-line fit."""
DETACH_FRACTION = 0.1
"""Trough-to-peak ratio below which the secondary soliton counts as detached."""
MAX_LAG = 6.0
"""Largest delay (time units) of the secondary's first peak behind the last primary."""
END_MARGIN = 15
"""Contacts this close to the chain's far end are left out of speed fits (end effects)."""
PARAMS = TrackParams()


def primary_tracks(
    peak_contact: np.ndarray, peak_time: np.ndarray, peak_value: np.ndarray, count: int
) -> list[Track]:
    """The ``count`` primary solitons of a run: peaks linked into tracks (:func:`link_tracks`
    with :data:`PARAMS`), the ``count`` strongest in generation order (:func:`primary_solitons`),
    so element 0 is soliton 1, the first generated (leading, fastest) one.  Peaks: contact index, time (time units), compression (grain
    diameters); NaN padding (a combined sweep) is ignored.  Raises ValueError when fewer than
    ``count`` tracks are found."""
    tracks = link_tracks(peak_contact, peak_time, peak_value, PARAMS)
    prim = primary_solitons(tracks, count)
    if len(prim) < count:
        raise ValueError(f"found {len(prim)} soliton track(s), wanted {count}")
    return prim


def common_attrs(window: int) -> dict[str, object]:
    return {
        **DEFINITIONS,
        "fit_window": window,
        "settle_tolerance": SETTLE_TOLERANCE,
        "track_max_step": PARAMS.max_step,
        "track_step_tolerance": PARAMS.step_tolerance,
        "track_amplitude_ratio": PARAMS.amplitude_ratio,
        "track_min_length": PARAMS.min_length,
        "units": "time: paper units (m = 1, P = 10, 2R = 1); lengths: grain diameters; contact j "
        "between grain j-1 and grain j, contact 0 = impact point",
    }


def primaries(ds: xr.Dataset, member: int, k: int) -> tuple[list[Track], list[Track]]:
    """(all tracks, the k primaries in generation order) of run ``member`` of a group's raw
    dataset."""
    tracks = link_tracks(*member_peaks(ds.isel({members.MEMBER: member})), PARAMS)
    prim = primary_solitons(tracks, k)
    if len(prim) < k:
        raise ValueError(f"found {len(prim)} soliton tracks in a {k}-striker run, expected at least {k}")
    return tracks, prim


def members_of(ds: xr.Dataset) -> list[int]:
    return list(range(members.count(ds)))


def soliton_label(k: int, q: int) -> str:
    return f"{k}{q}"


def run_attrs(ds: xr.Dataset) -> dict[str, object]:
    """Integrator(s), largest step (time units) and largest relative energy drift of the runs
    of a group's raw dataset."""
    methods = {s["method"]["integrator"] for s in members.scenes(ds)}
    return {
        "integrator": ", ".join(sorted(methods)),
        "dt": float(np.max(ds["run_dt"].values)),
        "max_energy_rel_drift": float(np.max(ds["run_energy_rel_drift"].values)),
    }
