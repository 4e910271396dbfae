"""Tests of pipeline.analysis.solitons: track linking, speeds and C0' fits, the secondary soliton and its
generation/detachment contacts -- on hand-made peak sets whose answers are known -- and one
small real run (two touching strikers on 60 grains)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import xarray as xr

from figure_modules import figure_module
from pipeline.analysis import fits, secondary
from pipeline.analysis import solitons as so
from pipeline.engine.simulate import simulate
from pipeline.scenes.model import Law, Scene
from pipeline.store import members
from pipeline.workflow.combine import one_run

# ------------------------------------------------------------------ synthetic peak sets


def pulse(contacts: np.ndarray, t0: float, speed: float, amp: float) -> tuple[np.ndarray, ...]:
    """Peaks of a pulse at constant speed: t_j = t0 + (j - j0) / speed, amplitude amp."""
    c = np.asarray(contacts)
    return c, t0 + (c - c[0]) / speed, np.full(c.size, amp)


def merge(*pulses: tuple[np.ndarray, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Concatenate peak sets and sort them by time, as the recorder does."""
    c = np.concatenate([p[0] for p in pulses])
    t = np.concatenate([p[1] for p in pulses])
    a = np.concatenate([p[2] for p in pulses])
    o = np.argsort(t, kind="stable")
    return c[o], t[o], a[o]


J = np.arange(0, 60)


def test_two_pulses_are_linked_into_two_tracks_despite_clutter() -> None:
    rng = np.random.default_rng(1)
    fast = pulse(J, 0.5, 2.2, 0.35)
    slow = pulse(J, 1.6, 1.9, 0.21)
    # clutter: weak random peaks, and a pulse running backward (arrival times decrease with j)
    clutter = (rng.integers(0, 60, 200), rng.uniform(0, 40, 200), rng.uniform(1e-4, 5e-4, 200))
    backward = (J[::-1][:30], 20 + np.arange(30) / 2.0, np.full(30, 0.05))
    tracks = so.link_tracks(*merge(fast, slow, clutter, backward))
    prim = so.primary_solitons(tracks, 2)
    for tr, ref in zip(prim, (fast, slow)):
        np.testing.assert_array_equal(tr.contact, ref[0])
        np.testing.assert_allclose(tr.time, ref[1])
        np.testing.assert_allclose(tr.amplitude, ref[2])
    # the backward pulse is no track: its steps are negative
    assert all(not np.allclose(tr.amplitude, 0.05) for tr in tracks)


def test_tracks_need_amplitude_continuity_and_a_steady_step() -> None:
    # a pulse whose amplitude jumps x3 at contact 20, and one whose step doubles after contact 30
    c = np.arange(0, 40)
    jump_amp = (c, 1.0 + c / 2.0, np.where(c < 20, 0.1, 0.3))
    tracks = so.link_tracks(*jump_amp)
    assert sorted((tr.first, tr.last) for tr in tracks) == [(0, 19), (20, 39)]
    t = np.where(c < 30, c / 2.0, 15.0 + (c - 30) * 1.0)
    tracks = so.link_tracks(c, t, np.full(c.size, 0.2))
    assert sorted((tr.first, tr.last) for tr in tracks) == [(0, 30), (31, 39)]


def test_primaries_are_the_k_strongest_in_arrival_order() -> None:
    p1 = pulse(J, 0.5, 2.3, 0.30)  # first generated, weaker here on purpose
    p2 = pulse(J, 2.0, 2.1, 0.40)
    weak = pulse(J[10:], 9.0, 1.0, 0.01)
    tracks = so.link_tracks(*merge(p1, p2, weak))
    prim = so.primary_solitons(tracks, 2)
    assert [round(tr.strength, 2) for tr in prim] == [0.30, 0.40]  # ordered by arrival, not strength
    assert so.generation_order(prim[::-1])[0] is prim[0]


def test_speed_per_contact_is_the_central_difference() -> None:
    c = np.arange(10)
    t = 0.1 * c**2
    tr = so.Track(c, t, np.ones(10))
    speed = so.track_speed(tr)
    assert math.isnan(speed[0]) and math.isnan(speed[-1])
    np.testing.assert_allclose(speed[1:-1], 2.0 / (t[2:] - t[:-2]))
    np.testing.assert_allclose(speed[5], 1.0)  # 2 / (0.1 (36 - 16))


def test_fit_speed_recovers_the_speed_and_its_standard_error() -> None:
    c = np.arange(50.0)
    t = 3.0 + c / 2.25
    v, se = fits.fit_speed(c, t)
    assert v == pytest.approx(2.25, rel=1e-12) and se < 1e-10
    # with a known residual pattern: slope error s_b from least squares, s_c = s_b c^2
    noise = 1e-3 * np.where(c % 2 == 0, 1.0, -1.0)
    v, se = fits.fit_speed(c, t + noise)
    b, _ = np.polyfit(c, t + noise, 1)
    resid = t + noise - np.polyval(np.polyfit(c, t + noise, 1), c)
    s_b = math.sqrt(resid @ resid / (c.size - 2) / np.sum((c - c.mean()) ** 2))
    assert v == pytest.approx(1.0 / b, rel=1e-12)
    assert se == pytest.approx(s_b / b**2, rel=1e-9)


def test_asymptotic_speed_settle_is_the_change_between_adjacent_windows() -> None:
    c = np.arange(200)
    speed = 2.0 - 0.3 * np.exp(-c / 15.0)  # a soliton speeding up towards 2
    t = np.concatenate([[0.0], np.cumsum(1.0 / speed[1:])])
    tr = so.Track(c, t, np.ones(c.size))
    f = so.asymptotic_speed(tr, 30)
    late, _ = fits.fit_speed(c[170:200], t[170:200])
    early, _ = fits.fit_speed(c[140:170], t[140:170])
    assert (f.first, f.last) == (170, 199)
    assert f.speed == pytest.approx(late) and f.settle == pytest.approx(late - early)
    assert f.settle > 0 and f.uncertainty == pytest.approx(math.hypot(f.stderr, f.settle))
    assert abs(f.speed - 2.0) < 1e-5
    # too short for two windows: NaN
    assert math.isnan(so.asymptotic_speed(so.Track(c[:50], t[:50], np.ones(50)), 30).speed)


def test_c0_prime_of_the_paper_units() -> None:
    phys = so.Physics(Law(P=10.0, n=1.5), 1.0, 1.0, 100, 1)
    assert phys.c0_prime(10.0**0.4) == pytest.approx(1.0)
    assert so.Physics(Law(P=10.0, n=1.5), 1.0, 32.0, 100, 1).c0_prime(10.0**0.4 * 2.0) == pytest.approx(1.0)


def test_settled_and_speed_max_contacts() -> None:
    c = np.arange(100)
    speed = 2.0 + 0.2 * (c / 10.0) * np.exp(1 - c / 10.0)  # overshoot peaking at contact 10
    t = np.concatenate([[0.0], np.cumsum(1.0 / speed[1:])])
    tr = so.Track(c, t, np.ones(c.size))
    cs = so.track_speed(tr)
    assert so.speed_max_contact(tr, 2.0) in (9, 10, 11)
    end = so.settled_contact(tr, 2.0, 1e-3)
    assert np.all(np.abs(cs[end:-1] / 2.0 - 1) <= 1e-3) and abs(cs[end - 1] / 2.0 - 1) > 1e-3
    mono = so.Track(c, c / 2.0, np.ones(c.size))
    assert so.speed_max_contact(mono, 2.0) == -1  # no overshoot


# ------------------------------------------------------------------ secondary soliton


def secondary_scene() -> tuple[so.Track, so.Track, list[so.Track], so.Track]:
    """Primaries as in a real run, a secondary branching off the 2nd primary's line at
    contact 8 (slower: 1 grain per time unit) and first resolved at contact 13, a later slow
    wave (far behind), and a stronger wave that does not come from the 2nd primary."""
    p1 = pulse(J, 0.5, 2.2, 0.35)
    p2 = pulse(J, 1.6, 1.95, 0.21)
    t_branch = p2[1][8]
    js = J[13:45]
    sec = (js, t_branch + (js - 8) / 1.0, np.full(js.size, 0.005))
    late = (J[7:30], 17.0 + (J[7:30] - 7) / 0.5, np.full(23, 0.001))
    stray = (J[30:50], 40.0 + (J[30:50] - 30) / 1.2, np.full(20, 0.008))
    tracks = so.link_tracks(*merge(p1, p2, sec, late, stray))
    prim = so.primary_solitons(tracks, 2)
    want = next(tr for tr in tracks if tr.first == 13)
    return prim[0], prim[1], tracks, want


def test_secondary_soliton_found_and_its_generation_contact() -> None:
    p1, p2, tracks, want = secondary_scene()
    sec = secondary.find_secondary(tracks, [p1, p2])
    assert sec is want and sec.first == 13
    assert secondary.generation_contact(sec, p2) == pytest.approx(8.0, abs=1e-9)


def test_no_secondary_when_nothing_branches_off() -> None:
    p1 = pulse(J, 0.5, 2.2, 0.35)
    p2 = pulse(J, 1.6, 1.95, 0.21)
    tracks = so.link_tracks(*merge(p1, p2))
    assert secondary.find_secondary(tracks, so.primary_solitons(tracks, 2)) is None


def test_detachment_contact_interpolates_an_exponential_trough() -> None:
    js = np.arange(13, 40)
    ratio = np.exp(-(js - 13) / 4.0)
    d = secondary.detachment_contact(js, ratio, 0.1)
    assert d == pytest.approx(13 + 4 * math.log(10.0), abs=1e-9)
    assert math.isnan(secondary.detachment_contact(js, np.full(js.size, 0.5), 0.1))


def test_trough_ratio_reads_the_field_between_the_two_pulses() -> None:
    """A field of two Gaussian pulses in time at each contact: the minimum between their peaks
    over the trailing peak is known in closed form when both have the same width."""
    contacts = np.arange(0, 30)
    t = np.arange(0.0, 60.0, 0.01)
    lead = so.Track(contacts, 1.0 + contacts / 2.0, np.full(30, 0.2))
    trail = so.Track(contacts[10:], 4.0 + contacts[10:] / 1.0, np.full(20, 0.01))
    w = 0.5
    field = np.zeros((t.size, contacts.size))
    for j in contacts:
        field[:, j] += 0.2 * np.exp(-(((t - lead.time_at(j)) / w) ** 2))
        if j >= 10:
            field[:, j] += 0.01 * np.exp(-(((t - trail.time_at(j)) / w) ** 2))
    da = xr.DataArray(
        field, dims=("compression_time", "contact"), coords={"compression_time": t, "contact": contacts}
    )
    js, r = secondary.trough_ratio(da, lead, trail)
    np.testing.assert_array_equal(js, contacts[10:])
    assert np.all(np.diff(r) < 0)  # the pulses separate
    j = 25
    sep = trail.time_at(j) - lead.time_at(j)
    x = np.linspace(lead.time_at(j), trail.time_at(j), 200001)
    expect = (
        np.min(
            0.2 * np.exp(-(((x - lead.time_at(j)) / w) ** 2))
            + 0.01 * np.exp(-(((x - trail.time_at(j)) / w) ** 2))
        )
        / 0.01
    )
    assert sep > 0 and r[j - 10] == pytest.approx(expect, rel=1e-3)


# ------------------------------------------------------------------ one small real run


@pytest.fixture(scope="module")
def two_strikers() -> xr.Dataset:
    """Two touching strikers on 60 grains, bm4 at the project's step, peaks and a field."""
    scene = Scene.model_validate(
        {
            "name": "test_two",
            "chain": {"grains": 60},
            "strikers": {"count": 2, "gaps": [0.0]},
            "method": {"integrator": "bm4", "dt_natural": 0.02},
            "stop": {"time": 30.0},
            "record": {
                "peaks": {"contacts": "chain", "threshold": 1e-4},
                "fields": [{"quantity": "compression", "at": {"first": 0, "last": 40}, "every": 0.05}],
            },
        }
    )
    ds = simulate(scene)
    ds.attrs["scene_json"] = json.dumps(scene.model_dump(mode="json"))
    return one_run(ds)


def test_real_run_two_primaries_and_the_secondary(two_strikers: xr.Dataset) -> None:
    ds = two_strikers
    phys = so.physics_of(ds)
    assert (phys.strikers, phys.grains) == (2, 60)
    run = members.run(ds)
    tracks = so.link_tracks(*so.member_peaks(run))
    prim = so.primary_solitons(tracks, 2)
    c21, c22 = (phys.c0_prime(so.asymptotic_speed(so.truncated(tr, 45), 10).speed) for tr in prim)
    assert c21 > c22
    assert c21 == pytest.approx(0.879, abs=0.003) and c22 == pytest.approx(0.772, abs=0.003)
    sec = secondary.find_secondary(tracks, prim)
    assert sec is not None and sec.strength < 0.05 * prim[1].strength
    gen = secondary.generation_contact(sec, prim[1])
    assert 4 <= gen <= 14
    js, r = secondary.trough_ratio(run["compression"], prim[1], sec)
    assert 15 <= secondary.detachment_contact(js, r, 0.1) <= 30


def test_real_run_fig4_analysis(two_strikers: xr.Dataset) -> None:
    """The Fig. 4 analysis on the run (as a one-member sweep over the gap)."""
    ds = two_strikers.assign_coords(gap=("member", [0.0]))
    out = figure_module("fig4").analyse({"two_strikers": ds})
    assert 4 <= float(out["generation_contact"][0]) <= 14
    assert 15 <= float(out["detachment_contact"][0]) <= 30
    assert int(out["first_resolved_contact"][0]) > float(out["generation_contact"][0])
    assert list(out["soliton"].values) == ["21", "22", "secondary"]


def test_secondary_case_is_one_typed_result(two_strikers: xr.Dataset) -> None:
    """pipeline.analysis.secondary on the real run: the same numbers as the library's pieces,
    the detachment at other fractions ordered (a deeper trough is reached later), the secondary
    slower and weaker than the 2nd primary."""
    from pipeline.analysis.secondary import SecondaryCase, secondary_case

    contacts = two_strikers["contact"].values
    case = secondary_case(two_strikers, 0, contacts, (0.5, 0.1, 0.05), rows=3)
    assert isinstance(case, SecondaryCase)
    run = members.run(two_strikers)
    tracks = so.link_tracks(*so.member_peaks(run))
    prim = so.primary_solitons(tracks, 2)
    sec = secondary.find_secondary(tracks, prim)
    js, r = secondary.trough_ratio(run["compression"], prim[1], sec)
    assert (
        case.detachment_contact == secondary.detachment_contact(js, r, 0.1) == case.detachment_by_fraction[1]
    )
    assert case.generation_contact == secondary.generation_contact(sec, prim[1])
    assert case.first_resolved_contact == sec.first > case.generation_contact
    by = case.detachment_by_fraction
    assert by[0] < by[1] < by[2]
    assert case.detachment_first_contact == int(js[r < 0.1][0])
    assert case.tracks["arrival_time"].shape == (3, contacts.size)
    c22 = case.speeds.arrays()["asymptotic_speed"][1]
    assert 0 < case.speed < c22 and 0 < case.amplitude_ratio < 1
    assert np.isfinite(case.trough_ratio).sum() == np.isin(contacts, js).sum()


def test_fit_speed_is_the_inverse_slope_and_skips_what_is_not_a_line() -> None:
    """The project's one speed fit (also used by the exponent, spectra and work-precision
    analyses): exact on a line, NaN padding dropped, NaN below 3 points or for a non-positive
    slope."""
    j = np.arange(30, 71, 4)
    assert fits.fit_speed(j, 3.0 + j / 2.2)[0] == pytest.approx(2.2, rel=1e-12)
    t = 3.0 + j / 2.2
    t[[1, 4]] = np.nan
    assert fits.fit_speed(j, t)[0] == pytest.approx(2.2, rel=1e-12)
    assert np.isnan(fits.fit_speed(j[:2], j[:2] / 2.0)[0])
    assert np.isnan(fits.fit_speed(j, 5.0 - j / 2.2)[0])


def test_fit_speed_recovers_speed_and_its_standard_error() -> None:
    rng = np.random.default_rng(7)
    j = np.arange(15, 31)
    c_true, s = 2.1112, 1e-4
    results = np.array(
        [fits.fit_speed(j, 3.0 + j / c_true + s * rng.standard_normal(j.size)) for _ in range(2000)]
    )
    c, se = results[:, 0], results[:, 1]
    assert c.mean() == pytest.approx(c_true, rel=1e-6)
    assert np.std(c, ddof=1) == pytest.approx(math.sqrt(np.mean(se**2)), rel=0.06)
