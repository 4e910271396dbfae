"""Tests for pipeline.analysis.spectra: the frequency, line and beat estimators on synthetic signals with
known answers, and two small real runs through the analyses of figures/fig6/ (one soliton:
f = c / 1 diameter) and figures/fig7/ (two solitons: lines at c1, c2 and beats at f1 - f2).

Accuracy stated (and asserted) here, for series sampled every 0.01 over T = 40-60 time units,
i.e. like the kinetic energy of Figs. 6 and 7:

* noise-free tone (+ harmonic + quadratic trend): frequency exact to 1e-9 (relative);
* tone in white noise, amplitude/noise = 6-60: error within 4 x the stated uncertainty, and the
  uncertainty is 100-10000 times finer than the Rayleigh resolution 1/T;
* two tones 2/T to 16/T apart, amplitude ratio 0.25-0.8: both lines within 4 x uncertainty;
* beat from the Hilbert envelope: |f1 - f2| within 4 x uncertainty, and within 1e-3 relative
  with 5 or more beats in the window (with 2 beats the uncertainty is ~5 %).
"""

from __future__ import annotations

import numpy as np
import pytest

from figure_modules import figure_module
from pipeline.analysis import solitons as sol
from pipeline.analysis import spectra as sp
from pipeline.engine.simulate import simulate
from pipeline.scenes.model import Scene
from pipeline.store import members
from pipeline.store.variables import apply_declared
from pipeline.workflow.combine import one_run

DT = 0.01


def _t(T: float) -> np.ndarray:
    return np.arange(0.0, T, DT)


# ---------------------------------------------------------------- one line
def test_noise_free_tone_with_harmonic_and_trend_is_exact():
    t = _t(40.0)
    f = 2.111262
    y = (
        0.28
        + 0.006 * np.cos(2 * np.pi * f * t + 0.3)
        + 5e-4 * np.cos(4 * np.pi * f * t + 1.0)
        - 2e-3 * t / 40
        + 1e-3 * (t / 40) ** 2
    )
    (line,) = sp.measure_lines(t, y, 1, (0.5, 5.0), harmonics=sp.HARMONICS)
    assert abs(line.frequency - f) < 1e-9 * f
    assert line.uncertainty < 1e-9
    assert abs(line.amplitude - 0.006) < 1e-9
    assert line.resolution == pytest.approx(1 / t[-1])
    # the interpolated periodogram peak alone is already good to a small fraction of a bin
    assert abs(line.periodogram_frequency - f) < 1e-3 * line.resolution


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("noise", [1e-4, 1e-3])
def test_noisy_tone_within_uncertainty(seed, noise):
    rng = np.random.default_rng(seed)
    t = _t(40.0)
    f = rng.uniform(1.5, 2.5)
    y = 0.006 * np.cos(2 * np.pi * f * t + rng.uniform(0, 2 * np.pi)) + noise * rng.standard_normal(t.size)
    (line,) = sp.measure_lines(t, y, 1, (0.5, 5.0))
    assert abs(line.frequency - f) < 4 * line.uncertainty
    assert 1e-4 * line.resolution < line.uncertainty < 1e-2 * line.resolution


def test_strong_trend_is_removed():
    t = _t(40.0)
    f = 2.0
    y = 0.5 - 0.05 * t / 40 + 0.03 * (t / 40) ** 2 + 0.002 * np.sin(2 * np.pi * f * t)
    (line,) = sp.measure_lines(t, y, 1, (0.5, 5.0))
    assert abs(line.frequency - f) < 1e-6
    detr = sp.detrend(t, y)
    assert abs(np.mean(detr)) < 1e-4 and abs(np.std(detr) - 0.002 / np.sqrt(2)) < 1e-5


def test_no_line_in_band_is_an_error():
    t = _t(20.0)
    with pytest.raises(ValueError, match="spectral line"):
        sp.measure_lines(t, np.cos(2 * np.pi * 2.0 * t), 2, (1.0, 3.0))


def test_bad_series_refused():
    t = _t(10.0)
    with pytest.raises(ValueError, match="uniformly"):
        sp.measure_lines(np.sort(np.random.default_rng(0).uniform(0, 10, 500)), np.zeros(500), 1, (1, 2))
    y = np.cos(t)
    y[3] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        sp.spectrum(t, y)


def test_least_squares_helper_matches_lstsq():
    t = _t(60.0)
    X, _ = sp._design(t, np.array([2.2, 1.94]), 2, 3)
    y = np.random.default_rng(0).standard_normal(t.size)
    assert np.allclose(sp._lsq(X, y), np.linalg.lstsq(X, y, rcond=None)[0], rtol=1e-9, atol=1e-12)


# ---------------------------------------------------------------- two lines and beats
CASES = [  # f1, f2, a1, a2, T
    (2.2084, 1.9399, 0.0091, 0.0025, 60.0),  # like Fig. 7(a)
    (2.1538, 2.0577, 0.0071, 0.0045, 60.0),  # like Fig. 7(d)
    (2.10, 2.0667, 0.005, 0.004, 60.0),  # 2/T apart: 2 beats in the window
]


@pytest.mark.parametrize("f1, f2, a1, a2, T", CASES)
def test_two_lines_and_beat(f1, f2, a1, a2, T):
    rng = np.random.default_rng(7)
    t = _t(T)
    y = (
        0.56
        + a1 * np.cos(2 * np.pi * f1 * t + 0.4)
        + a2 * np.cos(2 * np.pi * f2 * t + 2.0)
        + 1e-4 * rng.standard_normal(t.size)
        + 1e-3 * t / T
    )
    lines = sp.measure_lines(t, y, 2, (1.0, 3.3), harmonics=sp.HARMONICS)
    assert lines[0].frequency > lines[1].frequency
    for line, f, a in zip(lines, (f1, f2), (a1, a2)):
        assert abs(line.frequency - f) < 4 * line.uncertainty
        assert line.amplitude == pytest.approx(a, rel=0.02)
    beat, te, env = sp.beat_frequency(t, y, (1.0, 3.3))
    assert abs(beat.frequency - (f1 - f2)) < 4 * beat.uncertainty
    if (f1 - f2) * T >= 5:
        assert abs(beat.frequency - (f1 - f2)) < 1e-3 * (f1 - f2)
    else:  # two beats: the uncertainty (mostly the half-window split) says so
        assert beat.uncertainty < 0.1 * (f1 - f2)
    # the envelope swings between |a1 - a2| and a1 + a2
    assert env.max() == pytest.approx(a1 + a2, rel=0.03)
    assert env.min() == pytest.approx(abs(a1 - a2), abs=0.03 * (a1 + a2))
    assert te[0] > t[0] and te[-1] < t[-1]


@pytest.mark.parametrize("seed", range(5))
def test_beat_uncertainty_is_honest(seed):
    rng = np.random.default_rng(seed)
    t = _t(60.0)
    f1, f2 = 2.154, 2.058
    y = (
        0.0059 * np.cos(2 * np.pi * f1 * t + rng.uniform(0, 6))
        + 0.0037 * np.cos(2 * np.pi * f2 * t + rng.uniform(0, 6))
        + 1e-4 * rng.standard_normal(t.size)
    )
    beat, _, _ = sp.beat_frequency(t, y, (1.0, 3.3))
    assert abs(beat.frequency - (f1 - f2)) < 4 * beat.uncertainty


# ---------------------------------------------------------------- soliton helpers
def test_primary_tracks_window_and_speeds_on_synthetic_peaks():
    """The solitons are pipeline.analysis.solitons' primaries (the weak slow secondary is not one), in
    generation order; the window starts when the later soliton passes MIN_START_CONTACT."""
    contacts = np.arange(0, 60)
    c1, c2, cs = 2.2, 1.9, 0.8
    rows = [(j, 1.0 + j / c1, 0.35) for j in contacts]
    rows += [(j, 2.0 + j / c2, 0.21) for j in contacts if j >= 4]
    rows += [(j, 5.0 + j / cs, 0.007) for j in contacts if j >= 20]  # a weak slow secondary
    rng = np.random.default_rng(3)
    rng.shuffle(rows)
    q, t, v = (np.array(x) for x in zip(*rows))
    tracks = sol.primary_tracks(q.astype(float), t, v, 2)
    assert np.array_equal(tracks[0].contact, contacts)
    assert np.array_equal(tracks[1].contact, contacts[4:])  # the second soliton exists from contact 4
    expected = sol.primary_solitons(sol.link_tracks(q, t, v, sol.PARAMS), 2)
    assert all(np.array_equal(a.time, b.time) for a, b in zip(tracks, expected))
    w = sp.steady_window(tracks, grains=60)
    assert w.end_contact == 60 - 1 - sp.END_MARGIN
    assert w.end == pytest.approx(1.0 + w.end_contact / c1)
    assert w.start == pytest.approx(2.0 + sp.MIN_START_CONTACT / c2)
    (s1, e1), (s2, e2) = sp.speeds_in_window(tracks, w)
    assert s1 == pytest.approx(c1, rel=1e-12) and s2 == pytest.approx(c2, rel=1e-12)
    assert e1 < 1e-9 and e2 < 1e-9
    with pytest.raises(ValueError, match="soliton track"):
        sol.primary_tracks(q.astype(float), t, v, 4)


# ---------------------------------------------------------------- real runs
def _run(scene: dict) -> dict:
    s = Scene.model_validate(scene)
    ds = simulate(s)
    ds.attrs["scene_json"] = s.model_dump_json()
    return {"run": one_run(ds)}


def test_one_soliton_frequency_is_speed_over_one_diameter():
    raws = _run(
        {
            "name": "one",
            "chain": {"grains": 60},
            "method": {"integrator": "bm4", "dt_natural": 0.02},
            "stop": {"time": 25.0},
            "record": {
                "peaks": {"contacts": "chain", "threshold": 1e-2},
                "energy": {"every": 0.01},
                "fields": [
                    {
                        "quantity": "velocity",
                        "at": {"first": 12, "last": 30},
                        "every": 0.005,
                        "window": [10.0, 11.0],
                    }
                ],
            },
        }
    )
    d = figure_module("fig6").analyse(raws)
    apply_declared(d, figure_module("fig6").VARIABLES, "fig6")  # raises unless it matches VARIABLES
    f, df = float(d["ke_frequency"]), float(d["ke_frequency_uncertainty"])
    c, dc = float(d["soliton_speed"]), float(d["soliton_speed_uncertainty"])
    assert abs(f - c / 1.0) < 3 * np.hypot(df, dc)
    assert abs(float(d["wavelength"]) - 1.0) < 3 * float(d["wavelength_uncertainty"])
    assert float(d["wavelength_uncertainty"]) < 1e-4
    assert c == pytest.approx(2.1113, rel=1e-4)  # the exact solitary wave of this amplitude: 2.11126
    ke = d["cycle_kinetic_energy"].values  # a, b, c = max, min, max
    assert ke[1] < ke[0] and ke[1] < ke[2]
    assert np.diff(d["cycle_time"].values) == pytest.approx([0.5 / f, 0.5 / f], rel=0.02)
    # b (KE minimum) is the most even profile, shared by grains 20 and 21 (the paper's 21, 22)
    share = d["profile_top2_fraction"].values
    assert share[1] > share[0] and share[1] > share[2]
    assert list(d["profile_top2_grains"].values[1]) == [20, 21]
    assert float(d["ke_peak_to_peak"]) == pytest.approx(float(d["travelling_wave_ke_peak_to_peak"]), rel=0.01)
    assert members.scene(raws["run"])["chain"]["grains"] == 60


def test_two_solitons_lines_at_their_speeds_and_beats():
    raws = _run(
        {
            "name": "two",
            "chain": {"grains": 100},
            "strikers": {"count": 2},
            "method": {"integrator": "bm4", "dt_natural": 0.02},
            "stop": {"time": 47.0},
            "record": {"peaks": {"contacts": "chain", "threshold": 1e-2}, "energy": {"every": 0.02}},
        }
    )
    d = figure_module("fig7").analyse(raws)
    apply_declared(d, figure_module("fig7").VARIABLES, "fig7")  # raises unless it matches VARIABLES
    f = d["line_frequency"].values[0]
    df = d["line_frequency_uncertainty"].values[0]
    c = d["soliton_speed"].values[0]
    dc = d["soliton_speed_uncertainty"].values[0]
    assert c[0] > c[1]
    assert np.all(np.abs(f - c) < 4 * np.hypot(df, dc) + 1e-6 * c)
    fb, dfb = float(d["beat_frequency"][0]), float(d["beat_frequency_uncertainty"][0])
    assert abs(fb - (f[0] - f[1])) < 4 * np.hypot(dfb, float(d["line_difference_uncertainty"][0]))
    assert float(d["beats_in_window"][0]) > 4
