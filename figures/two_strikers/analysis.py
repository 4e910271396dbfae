"""two_strikers: ``VARIABLES`` and ``analyse`` (see the package's docstring)."""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from pipeline.analysis import energy_lines as el
from pipeline.analysis import soliton_tables as st
from pipeline.analysis import solitons as so
from pipeline.analysis import spectra as sp
from pipeline.analysis.hierarchy import separation
from pipeline.scenes.model import Strikers
from pipeline.store import members
from pipeline.store.variables import Variable, shared

ORDERS = ("faster_first", "faster_second")
WINDOW = 30
"""Contacts of the late speed window of the unequal-velocity primaries (so.FIT_WINDOW)."""

VARIABLES = {
    **shared("gap", "contact"),
    "arrival_time": Variable(
        ("gap", "track", "contact"), "time units", "arrival time of the track's maximum"
    ),
    "peak_amplitude": Variable(
        ("gap", "track", "contact"), "grain diameters", "peak compression of the track"
    ),
    "third_track_ratio": Variable(
        ("gap",), "1", "median peak compression of the strongest non-primary track / that of primary 2"
    ),
    "separation": Variable(
        ("gap", "contact"),
        "grain diameters",
        "distance ahead from soliton 2 (at contact j) to soliton 1 when 2's maximum arrives at j",
    ),
    "unequal_speed": Variable(("order", "primary"), "grain diameters per time unit", "late-window speed"),
    "unequal_speed_uncertainty": Variable(
        ("order", "primary"), "grain diameters per time unit", "sqrt(stderr^2 + settle^2) of unequal_speed"
    ),
    "unequal_amplitude": Variable(
        ("order", "primary"), "grain diameters", "mean peak compression over the late speed window"
    ),
    "unequal_velocity": Variable(
        ("order", "striker"),
        "grain diameters per time unit",
        "initial striker velocity (striker 1 hits first)",
    ),
    "unequal_line_frequency": Variable(
        ("order", "primary"), "cycles per time unit", "KE lines in the steady window, decreasing"
    ),
    "unequal_line_frequency_uncertainty": Variable(
        ("order", "primary"), "cycles per time unit", "sqrt(fit se^2 + split^2) of the KE lines"
    ),
    "unequal_window_speed": Variable(
        ("order", "primary"), "grain diameters per time unit", "speeds in the steady window"
    ),
    "unequal_window_speed_uncertainty": Variable(
        ("order", "primary"),
        "grain diameters per time unit",
        "sqrt(se^2 + split^2) of unequal_window_speed (split: half the difference on the window's halves)",
    ),
    "unequal_beat_frequency": Variable(
        ("order",), "cycles per time unit", "line of the KE's Hilbert envelope"
    ),
    "unequal_beat_frequency_uncertainty": Variable(("order",), "cycles per time unit", "its uncertainty"),
    "track": Variable(("track",), "1", "1, 2: primaries in generation order; 3: strongest other track"),
    "order": Variable(("order",), None, "which striker is faster"),
    "primary": Variable(("primary",), "1", "primary soliton in generation order"),
    "striker": Variable(("striker",), "1", "striker (1 hits first)"),
}


# ------------------------------------------------------------------------------ analysis


def _gap_analysis(ds: xr.Dataset, contacts: np.ndarray) -> dict[str, np.ndarray]:
    members = so.members_of(ds)
    amp, arr, ratio, sep = [], [], [], []
    for m in members:
        tracks, prim = so.primaries(ds, m, 2)
        others = [tr for tr in tracks if not any(tr is p for p in prim)]
        third = others[0] if others else None
        rows = st.track_arrays([*prim, *([third] if third else [])], contacts)
        pad = np.full((3 - rows["arrival_time"].shape[0], contacts.size), np.nan)
        arr.append(np.vstack([rows["arrival_time"], pad]))
        amp.append(np.vstack([rows["peak_amplitude"], pad]))
        ratio.append(third.strength / prim[1].strength if third else 0.0)
        sep.append(separation(prim[0], prim[1], contacts))
    return {
        "arrival_time": np.array(arr),
        "peak_amplitude": np.array(amp),
        "third_track_ratio": np.array(ratio),
        "separation": np.array(sep),
    }


def _beats(raw: xr.Dataset, prim: list[so.Track]) -> tuple:
    """(KE line frequencies, their uncertainties, the two solitons' speeds in the steady window and
    their uncertainties sqrt(se^2 + split^2), the beat frequency of the KE's Hilbert envelope and its uncertainty) of a
    two-striker run with an energy series (``pipeline.analysis.spectra``; band 0.5..1.5 x the
    mean speed over lambda = 1)."""
    s = el.steady_lines(members.run(raw), prim, sp.chain_grains(raw))
    t, ke, w, m = s.time, s.energy, s.window, s.steady
    split = el.speed_split(prim, w)
    beat, _, _ = sp.beat_frequency(t[m], ke[m], s.band)
    return (
        list(s.frequency),
        list(s.frequency_uncertainty),
        list(s.speed),
        [math.hypot(e, d) for e, d in zip(s.speed_uncertainty, split)],
        beat.frequency,
        beat.uncertainty,
    )


def analyse(raws: dict[str, xr.Dataset]) -> xr.Dataset:
    """Tracks, third-track ratio and separation per gap; the unequal strikers' two speeds."""
    gaps_ds = raws["gaps"]
    contacts = np.arange(so.physics_of(gaps_ds, 0).grains, dtype=np.int32)
    gap = np.asarray(gaps_ds["gap"].values, dtype=float)
    g = _gap_analysis(gaps_ds, contacts)
    speed, unc, amp, vel = [], [], [], []
    beats: dict[str, list] = {k: [] for k in ("f", "df", "c", "dc", "beat", "dbeat")}
    for order in ORDERS:
        ds = raws[order]
        _, prim = so.primaries(ds, 0, 2)
        for k, v in zip(beats, _beats(ds, prim)):
            beats[k].append(v)
        row_c, row_u, row_a = [], [], []
        for tr in prim:
            f = so.asymptotic_speed(tr, WINDOW, 0)
            keep = (tr.contact >= f.first) & (tr.contact <= f.last)
            row_c.append(f.speed)
            row_u.append(f.uncertainty)
            row_a.append(float(np.mean(tr.amplitude[keep])) if keep.any() else math.nan)
        speed.append(row_c)
        unc.append(row_u)
        amp.append(row_a)
        vel.append(list(Strikers(**members.scene(ds)["strikers"]).velocities()))
    out = xr.Dataset(
        {
            "arrival_time": (("gap", "track", "contact"), g["arrival_time"]),
            "peak_amplitude": (("gap", "track", "contact"), g["peak_amplitude"]),
            "third_track_ratio": (("gap",), g["third_track_ratio"]),
            "separation": (("gap", "contact"), g["separation"]),
            "unequal_speed": (("order", "primary"), np.array(speed)),
            "unequal_speed_uncertainty": (("order", "primary"), np.array(unc)),
            "unequal_amplitude": (("order", "primary"), np.array(amp)),
            "unequal_velocity": (("order", "striker"), np.array(vel, dtype=float)),
            "unequal_line_frequency": (("order", "primary"), np.array(beats["f"])),
            "unequal_line_frequency_uncertainty": (("order", "primary"), np.array(beats["df"])),
            "unequal_window_speed": (("order", "primary"), np.array(beats["c"])),
            "unequal_window_speed_uncertainty": (("order", "primary"), np.array(beats["dc"])),
            "unequal_beat_frequency": (("order",), np.array(beats["beat"])),
            "unequal_beat_frequency_uncertainty": (("order",), np.array(beats["dbeat"])),
        },
        coords={
            "gap": ("gap", gap),
            "track": ("track", np.array([1, 2, 3], dtype=np.int32)),
            "contact": ("contact", contacts),
            "order": ("order", list(ORDERS)),
            "primary": ("primary", np.array([1, 2], dtype=np.int32)),
            "striker": ("striker", np.array([1, 2], dtype=np.int32)),
        },
    )
    out.attrs.update({**so.common_attrs(WINDOW), **so.run_attrs(gaps_ds)})
    return out
