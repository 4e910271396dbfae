"""The small analysis modules of the supplementary figures: pulse width and oscillation
transients (``pulse_shape``), Eq. (3)'s constant on a track (``speed_amplitude``), and the
hierarchy helpers (``hierarchy``), on inputs whose answers are known in closed form."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipeline.analysis import pulse_shape as ps
from pipeline.analysis.hierarchy import neighbour_gaps, separation, strength_ratios
from pipeline.analysis.solitons import Track
from pipeline.analysis.speed_amplitude import amplitude_constant


def test_half_max_width_of_a_tent() -> None:
    """A tent of half-width 4 samples, sampled exactly: its half maximum lies at +-2, so the
    width is 4 (linear interpolation is exact on straight flanks), in units of the spacing."""
    y = np.maximum(0.0, 1.0 - np.abs(np.arange(-6, 7)) / 4.0)
    assert ps.half_max_width(y) == pytest.approx(4.0, abs=1e-12)
    assert ps.half_max_width(y, spacing=0.5) == pytest.approx(2.0, abs=1e-12)


def test_half_max_width_of_a_cut_pulse_is_nan() -> None:
    assert math.isnan(ps.half_max_width(np.array([1.0, 0.9, 0.8, 0.2])))


def test_sampled_widths_vary_with_the_phase_and_offsets_follow_it() -> None:
    """A Gaussian of FWHM 2 sampled once per unit at 16 phases: at phase 0 two samples sit on the
    half maximum (x = +-1), so the width is exactly 2; at other phases the interpolation between
    samples changes it (the estimator depends on the phase, which is why the claim compares at
    the same phase); the peak offsets are antisymmetric in the phase and stay within half a sample."""
    ppg = 16
    x = np.arange(-10 * ppg, 10 * ppg) / ppg
    sigma = 2.0 / (2.0 * math.sqrt(2.0 * math.log(2.0)))
    y = np.exp(-0.5 * (x / sigma) ** 2)
    w = ps.sampled_widths(y, ppg)
    off = ps.sampled_offsets(y, ppg)
    assert w[0] == pytest.approx(2.0, abs=1e-12)
    assert np.all(np.isfinite(w)) and np.ptp(w) > 0.05
    assert off[0] == pytest.approx(0.0, abs=1e-12) and np.max(np.abs(off)) <= 0.5 + 1e-12
    assert np.allclose(off[1 : ppg // 2], -off[: ppg // 2 : -1]) and np.all(np.diff(off[: ppg // 2]) < 0)


def test_effective_grains_count_the_grains_that_share_the_positive_velocities() -> None:
    profiles = np.array([[0.0, 2.0, 0.0, -1.0], [1.0, 1.0, 0.0, -5.0], [0.5, 0.5, 0.5, 0.5]])
    assert ps.effective_grains(profiles) == pytest.approx([1.0, 2.0, 4.0])  # negatives do not count
    assert ps.effective_grains(np.array([3.0, 1.0])) == pytest.approx(16.0 / 10.0)


def test_cycle_swings_and_settled_cycle_of_a_decaying_transient() -> None:
    """y = (1 + 3 e^{-t/2}) sin(2 pi t): swings 2 (1 + 3 e^{-t/2}) near each maximum; the swing is
    within 5 % of the steady 2 once 3 e^{-t/2} < 0.05, i.e. from t ~ 8.2 on."""
    t = np.arange(0.0, 30.0, 0.001)
    y = (1.0 + 3.0 * np.exp(-t / 2.0)) * np.sin(2.0 * np.pi * t)
    tm, s = ps.cycle_swings(t, y)
    assert tm[0] == pytest.approx(0.25, abs=0.02)
    steady = float(np.median(s[s.size // 2 :]))
    assert steady == pytest.approx(2.0, rel=1e-3)
    i = ps.settled_cycle(s, steady, 0.05)
    assert 7.5 < tm[i] < 9.0
    assert ps.settled_cycle(np.array([1.0, 1.0, 3.0]), 1.0, 0.05) == -1


def test_amplitude_constant_of_a_steady_track() -> None:
    """A track moving at c = C (P/m)^(1/2) A^((n-1)/2) with constant amplitude gives back C, with
    no settle terms."""
    n, P, m, A, C = 1.5, 10.0, 1.0, 0.3, 0.9
    c = C * math.sqrt(P / m) * A ** ((n - 1) / 2)
    j = np.arange(80)
    tr = Track(j, j / c, np.full(j.size, A))
    a = amplitude_constant(tr, 30, n, P, m)
    assert a.c0 == pytest.approx(C, rel=1e-12)
    assert a.rel_settle < 1e-12 and a.rel_amplitude == 0.0 and (a.first, a.last) == (50, 79)
    assert math.isnan(amplitude_constant(Track(j[:50], j[:50] / c, np.full(50, A)), 30, n, P, m).c0)


def test_neighbour_gaps_and_strength_ratios() -> None:
    c = np.array([[0.84, np.nan, np.nan], [0.88, 0.77, np.nan], [0.89, 0.83, 0.72]])
    g = neighbour_gaps(c)
    assert np.isnan(g[0, 0])
    assert g[1, 0] == pytest.approx(0.11) and g[2, 1] == pytest.approx(0.06)
    j = np.arange(10)
    tracks = [Track(j, j * 1.0, np.full(10, a)) for a in (0.4, 0.2, 0.01)]
    extra, step = strength_ratios(tracks, 2)
    assert extra == pytest.approx(0.05) and step == pytest.approx(0.5)
    assert strength_ratios(tracks[:1], 1) == (0.0, pytest.approx(math.nan, nan_ok=True))


def test_the_window_amplitude_is_the_mean_and_scatter_over_the_window() -> None:
    from pipeline.analysis.speed_amplitude import window_amplitude

    contacts = np.arange(10)
    amp = np.array([9.0, 9.0, 1.0, 2.0, np.nan, 3.0, 9.0, 9.0, 9.0, 9.0])  # NaN: no peak recorded
    assert window_amplitude(amp, contacts, 2, 5) == pytest.approx((2.0, 1.0))  # ddof = 1
    assert all(math.isnan(v) for v in window_amplitude(amp, contacts, 2, 4))  # two amplitudes only
    assert all(math.isnan(v) for v in window_amplitude(amp, contacts, 5, 2))


def test_the_separation_of_two_solitons_grows_with_their_speed_difference() -> None:
    contacts = np.arange(40)
    # soliton 1 at speed 2 from contact 0 at t = 0; soliton 2 at speed 1.5 from contact 0 at t = 1
    lead = Track(contacts, contacts / 2.0, np.ones(40))
    trail = Track(contacts[:30], 1.0 + contacts[:30] / 1.5, np.ones(30))
    sep = separation(lead, trail, contacts)
    j = np.arange(30)
    # lead is at 2 t when trail reaches j at t = 1 + j / 1.5; covered while 2 t <= 39
    covered = 2.0 * (1.0 + j / 1.5) <= 39.0
    np.testing.assert_allclose(sep[:30][covered], 2.0 * (1.0 + j[covered] / 1.5) - j[covered], rtol=1e-12)
    assert np.all(np.isnan(sep[:30][~covered])) and np.all(np.isnan(sep[30:]))
