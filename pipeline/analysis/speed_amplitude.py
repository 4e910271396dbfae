"""The speed-amplitude relation of a solitary wave, c = C0 (P/m)^(1/2) A^((n-1)/2), measured on
a soliton track: the constant C0 from the track's late-window speed and mean peak compression,
and the mean and scatter of the peak compressions over a window of contacts.

Units: speeds in grain diameters per time unit, amplitudes (peak compressions) in grain
diameters, P in force per grain diameter^n, m the grain mass; C0 is dimensionless.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pipeline.analysis.fits import fit_speed
from pipeline.analysis.solitons import Track


@dataclass(frozen=True)
class AmplitudeConstant:
    """C0 of one track over its late window (contacts ``first..last``): ``speed`` (least-squares
    slope of contact against arrival time), ``amplitude`` (mean peak compression), and the
    relative uncertainties of C0: ``rel_fit`` (the speed's standard error), ``rel_settle`` (the
    speed's change from the adjacent earlier window), ``rel_amplitude`` ((n-1)/2 times the
    relative change of the mean amplitude from that window)."""

    c0: float
    speed: float
    amplitude: float
    rel_fit: float
    rel_settle: float
    rel_amplitude: float
    first: int
    last: int

    @property
    def rel_uncertainty(self) -> float:
        """Quadrature of the three relative uncertainties."""
        return math.sqrt(self.rel_fit**2 + self.rel_settle**2 + self.rel_amplitude**2)


def amplitude_constant(track: Track, window: int, n: float, P: float, m: float) -> AmplitudeConstant:
    """C0 = c / ((P/m)^(1/2) A^((n-1)/2)) over the last ``window`` contacts of ``track``, with
    the settle terms from the ``window`` contacts before them (see :class:`AmplitudeConstant`).
    NaN when the track is shorter than two windows."""
    end = len(track)
    if end < 2 * window or window < 3:
        nan = math.nan
        return AmplitudeConstant(nan, nan, nan, nan, nan, nan, -1, -1)
    late, early = slice(end - window, end), slice(end - 2 * window, end - window)
    c, se = fit_speed(track.contact[late], track.time[late])
    c_early, _ = fit_speed(track.contact[early], track.time[early])
    a, a_early = float(np.mean(track.amplitude[late])), float(np.mean(track.amplitude[early]))
    c0 = c / (math.sqrt(P / m) * a ** ((n - 1.0) / 2.0))
    return AmplitudeConstant(
        c0,
        c,
        a,
        se / c,
        abs(c - c_early) / c,
        0.5 * (n - 1.0) * abs(a - a_early) / a,
        int(track.contact[late][0]),
        int(track.contact[late][-1]),
    )


def window_amplitude(
    amplitude: np.ndarray, contacts: np.ndarray, first: int, last: int
) -> tuple[float, float]:
    """(mean, sample standard deviation) of a soliton's peak compressions over the contacts
    ``first``..``last`` of its late fit window (grain diameters); NaN with fewer than 3."""
    amp = np.asarray(amplitude, dtype=float)[(contacts >= first) & (contacts <= last)]
    amp = amp[np.isfinite(amp)]
    if first < 0 or last < first or amp.size < 3:
        return np.nan, np.nan
    return float(np.mean(amp)), float(np.std(amp, ddof=1))
