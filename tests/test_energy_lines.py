"""The KE lines and soliton speeds of a run's steady window, on a synthetic run with known
speeds and tones: a soliton of speed c passing a grain every 1/c makes the KE oscillate at
f = c / lambda with lambda = 1 grain diameter."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from pipeline.analysis.energy_lines import steady_lines
from pipeline.analysis.solitons import Track

GRAINS = 200


def _track(speed: float, delay: float) -> Track:
    contact = np.arange(GRAINS, dtype=np.int64)
    return Track(contact, delay + contact / speed, np.full(GRAINS, 0.3))


def _run(speeds: tuple[float, ...], wavelength: float) -> xr.Dataset:
    t = np.arange(0.0, 200.0, 0.01)
    ke = 1.0 + sum(0.01 / (q + 1) * np.cos(2 * np.pi * c / wavelength * t) for q, c in enumerate(speeds))
    ke[:5] = np.nan  # samples a sweep pads: left out
    return xr.Dataset({"kinetic_energy": ("energy_time", ke)}, coords={"energy_time": t})


@pytest.mark.parametrize("wavelength", [1.0, 0.8])
def test_lines_and_speeds_of_two_solitons_give_their_wavelength(wavelength: float) -> None:
    speeds = (1.3, 1.1)
    tracks = [_track(speeds[0], 0.0), _track(speeds[1], 2.0)]
    s = steady_lines(_run(speeds, wavelength), tracks, GRAINS, wavelength=wavelength)
    np.testing.assert_allclose(s.speed, speeds, rtol=1e-12)  # exact arrivals: the line fit is exact
    # least-squares lines of clean tones over ~150 periods: far below the 1/T resolution (~0.006)
    np.testing.assert_allclose(s.frequency, np.array(speeds) / wavelength, rtol=1e-6)
    np.testing.assert_allclose(s.wavelength, wavelength, rtol=1e-6)
    assert np.all(s.wavelength_uncertainty >= 0) and np.all(s.wavelength_uncertainty < 1e-3)
    mean = np.mean(speeds)
    assert s.band == pytest.approx((0.5 * mean / wavelength, 1.5 * mean / wavelength))
    assert s.time.size == s.energy.size == 20000 - 5 and np.all(np.isfinite(s.energy))
    assert np.all(s.time[s.steady] >= s.window.start) and np.all(s.time[s.steady] <= s.window.end)
    assert s.window.end == pytest.approx(tracks[0].time_at(GRAINS - 11))  # the leading soliton's end


def test_the_band_follows_the_mean_speed() -> None:
    s = steady_lines(_run((1.2,), 1.0), [_track(1.2, 0.0)], GRAINS, band=(0.2, 2.0))
    assert s.band == pytest.approx((0.24, 2.4))
    assert s.frequency == pytest.approx([1.2], rel=1e-6)


def test_the_speed_split_is_half_the_change_between_the_windows_halves() -> None:
    from pipeline.analysis.energy_lines import speed_split
    from pipeline.analysis.spectra import Window

    steady = _track(1.3, 0.0)
    # speed 1.0 up to contact 100 (t = 100), 1.2 beyond: each half of [0, 200] sees one speed
    contact = np.arange(GRAINS, dtype=np.int64)
    time = np.where(contact <= 100, contact / 1.0, 100.0 + (contact - 100) / 1.2)
    changing = Track(contact, time, np.full(GRAINS, 0.3))
    split = speed_split([steady, changing], Window(0.0, 200.0, 0, GRAINS - 1))
    assert split[0] == pytest.approx(0.0, abs=1e-12)
    assert split[1] == pytest.approx(0.1, rel=1e-9)  # half of |1.2 - 1.0|
