"""The lines of a run's kinetic energy in its steady window, beside the speeds of the solitons
there: the frequencies f_i (least squares, :func:`pipeline.analysis.spectra.measure_lines`) in a
band set by the mean soliton speed, the speeds c_i, and lambda_i = c_i / f_i.

Line i is paired with soliton i (1 = the highest frequency with the first generated, the
fastest).  Frequencies in cycles per time unit, speeds in grain diameters per time unit,
wavelengths in grain diameters; uncertainties are standard uncertainties, propagated in
quadrature.  A speed's split (:func:`speed_split`) is measured as a line's: from the two halves
of the window.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import xarray as xr

from pipeline.analysis import spectra as sp
from pipeline.analysis.solitons import Track

BAND = (0.5, 1.5)
"""The band searched for lines, in units of (mean soliton speed) / lambda."""


@dataclass(frozen=True)
class SteadyLines:
    """The KE lines and the soliton speeds of one run in its steady window.

    ``time``, ``energy``: the run's energy series (finite samples, :func:`~pipeline.analysis.
    spectra.energy_series`); ``steady``: the mask of ``time`` inside ``window``; ``band``: the
    frequency band searched (cycles per time unit); ``lines``: one per soliton, highest first;
    ``speed``, ``speed_uncertainty``: each soliton's speed in the window (line fit of its
    arrivals) and its standard error."""

    time: np.ndarray
    energy: np.ndarray
    window: sp.Window
    steady: np.ndarray
    band: tuple[float, float]
    lines: list[sp.Line]
    speed: np.ndarray
    speed_uncertainty: np.ndarray

    @property
    def frequency(self) -> np.ndarray:
        return np.array([ln.frequency for ln in self.lines])

    @property
    def frequency_uncertainty(self) -> np.ndarray:
        return np.array([ln.uncertainty for ln in self.lines])

    @property
    def wavelength(self) -> np.ndarray:
        """lambda_i = c_i / f_i (grain diameters)."""
        return self.speed / self.frequency

    @property
    def wavelength_uncertainty(self) -> np.ndarray:
        f, df = self.frequency, self.frequency_uncertainty
        return (self.speed / f) * np.hypot(df / f, self.speed_uncertainty / self.speed)


def steady_lines(
    raw: xr.Dataset,
    tracks: list[Track],
    grains: int,
    band: tuple[float, float] = BAND,
    wavelength: float = 1.0,
) -> SteadyLines:
    """The KE lines of one run (``raw``: its energy series) and the speeds of its primary
    solitons ``tracks`` (generation order) in the steady window of a chain of ``grains``; one
    line per track, searched in ``band`` x (mean speed) / ``wavelength``."""
    t, ke = sp.energy_series(raw)
    w = sp.steady_window(tracks, grains)
    speeds = sp.speeds_in_window(tracks, w)
    m = sp.in_window(t, w)
    c_mean = float(np.mean([s for s, _ in speeds]))
    searched = (band[0] * c_mean / wavelength, band[1] * c_mean / wavelength)
    lines = sp.measure_lines(t[m], ke[m], len(tracks), searched, harmonics=sp.HARMONICS)
    c = np.array([s for s, _ in speeds])
    dc = np.array([e for _, e in speeds])
    return SteadyLines(t, ke, w, m, searched, lines, c, dc)


def speed_split(tracks: list[Track], window: sp.Window) -> np.ndarray:
    """The split of each soliton's speed in ``window``, as a line's: half the difference of the
    speeds fitted on the window's two halves (in time), grain diameters per time unit."""
    mid = 0.5 * (window.start + window.end)
    halves = [
        sp.speeds_in_window(tracks, sp.Window(window.start, mid, window.start_contact, window.end_contact)),
        sp.speeds_in_window(tracks, sp.Window(mid, window.end, window.start_contact, window.end_contact)),
    ]
    return np.array([0.5 * abs(a[0] - b[0]) for a, b in zip(*halves)])
