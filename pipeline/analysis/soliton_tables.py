"""The soliton variables of a derived dataset: tracks on (..., contact) -- arrival time, peak
amplitude, speed -- and per soliton the speed table (asymptotic speed and C0' over the late
window, the end of the transient, the speed maximum), with their units and long names.  Terms as
in :mod:`pipeline.analysis.solitons` (docs/solitons.md)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from pipeline.analysis import solitons as so
from pipeline.store.variables import Variable


def track_arrays(tracks: list[so.Track], contacts: np.ndarray) -> dict[str, np.ndarray]:
    """(soliton, contact) arrays of arrival time, peak amplitude and speed (NaN off-track)."""
    shape = (len(tracks), contacts.size)
    out = {name: np.full(shape, np.nan) for name in ("arrival_time", "peak_amplitude", "speed")}
    pos = {int(j): i for i, j in enumerate(contacts)}
    for s, tr in enumerate(tracks):
        speed = so.track_speed(tr)
        for i, j in enumerate(tr.contact):
            col = pos.get(int(j))
            if col is None:
                continue
            out["arrival_time"][s, col] = tr.time[i]
            out["peak_amplitude"][s, col] = tr.amplitude[i]
            out["speed"][s, col] = speed[i]
    return out


TRACK_ATTRS = {
    "arrival_time": {"units": "time units", "long_name": "arrival time of the soliton's compression maximum"},
    "peak_amplitude": {
        "units": "grain diameters",
        "long_name": "maximum compression of the soliton at the contact",
    },
    "speed": {
        "units": "grain diameters per time unit",
        "long_name": "soliton speed at the contact, 2 / (t_{j+1} - t_{j-1})",
    },
}

SPEED_ATTRS = {
    "asymptotic_speed": {
        "units": "grain diameters per time unit",
        "long_name": "late-window soliton speed",
    },
    "c0_prime": {"units": "1", "long_name": "C0'(n) of Eq. (5) from the late-window speed"},
    "c0_prime_uncertainty": {"units": "1", "long_name": "sqrt(stderr^2 + settle^2) of C0'"},
    "c0_prime_stderr": {"units": "1", "long_name": "least-squares standard error of C0'"},
    "c0_prime_settle": {
        "units": "1",
        "long_name": "C0' of the late window minus C0' of the adjacent earlier window",
    },
    "fit_first_contact": {"units": "1", "long_name": "first contact of the late fit window"},
    "fit_last_contact": {"units": "1", "long_name": "last contact of the late fit window"},
    "settled_contact": {
        "units": "1",
        "long_name": "first contact from which the speed stays within settle_tolerance of "
        "the asymptotic speed (end of the transient)",
    },
    "speed_max_contact": {
        "units": "1",
        "long_name": (
            "contact of the soliton's largest speed when it overshoots the asymptotic speed by more than "
            "settle_tolerance (where it starts to slow down); -1: no overshoot"
        ),
    },
}


def track_variables(dims: tuple[str, ...]) -> dict[str, Variable]:
    """Declarations of the per-contact track variables (:data:`TRACK_ATTRS`) on ``dims``."""
    return {k: Variable(dims, a["units"], a["long_name"]) for k, a in TRACK_ATTRS.items()}


def speed_variables(dims: tuple[str, ...]) -> dict[str, Variable]:
    """Declarations of the speed-table variables (:data:`SPEED_ATTRS`) on ``dims``."""
    return {k: Variable(dims, a["units"], a["long_name"]) for k, a in SPEED_ATTRS.items()}


@dataclass
class SpeedTable:
    """Per-soliton late-window results, filled by :func:`measure`."""

    values: dict[str, list[float]] = field(default_factory=lambda: {k: [] for k in SPEED_ATTRS})

    def add(
        self, tr: so.Track | None, phys: so.Physics, window: int, fit_end: int, settle_tolerance: float
    ) -> None:
        v = self.values
        if tr is None:
            for k in v:
                v[k].append(math.nan if not k.endswith("contact") else -1)
            return
        f = so.asymptotic_speed(tr, window, fit_end)
        scale = phys.c0_prime(1.0)
        v["asymptotic_speed"].append(f.speed)
        v["c0_prime"].append(f.speed * scale)
        v["c0_prime_uncertainty"].append(f.uncertainty * scale)
        v["c0_prime_stderr"].append(f.stderr * scale)
        v["c0_prime_settle"].append(f.settle * scale)
        v["fit_first_contact"].append(f.first)
        v["fit_last_contact"].append(f.last)
        v["settled_contact"].append(so.settled_contact(tr, f.speed, settle_tolerance, f.last))
        v["speed_max_contact"].append(so.speed_max_contact(tr, f.speed, settle_tolerance, f.last))

    def arrays(self, shape: tuple[int, ...] | None = None) -> dict[str, np.ndarray]:
        out = {}
        for k, vals in self.values.items():
            a = np.array(vals, dtype=np.int32 if k.endswith("contact") else float)
            out[k] = a.reshape(shape) if shape is not None else a
        return out
