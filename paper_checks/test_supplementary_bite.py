"""The physics claims of the supplementary figures ``two_strikers``, ``hierarchy200``,
``single_soliton`` and ``linear_springs`` bite: small variants of their scenes run through the
whole pipeline (simulate -> analyse -> claims) into a temporary folder, with the figures' own
modules, once with the model intact (the control: every claim passes) and once with the model
broken by a monkeypatch (the claim fails).  Where a wrong model cannot be made small, a derived
dataset holding what a wrong model gives is used instead (marked below).

What each breakage does (measured with these variants):

- force exponent n = 1.6 in the bodies while the scenes say 1.5: each soliton's constant of
  Eq. (3), computed with the scene's n, no longer equals the travelling wave's C0(1.5)
  (``hierarchy-one-c0``: off by ~7 %, its tolerances are <= 6e-3), and the soliton is narrower
  than the n = 1.5 wave of its amplitude (``single-width``: 1.801 against 1.875 grains, every
  profile 0.04 to 0.10 narrower; tolerance ~1e-3);
- bodies with n = 1.5 while the linear-springs scene says 1: the front is a soliton, keeps its
  amplitude and its speed grows as v0^(1/5) (``linear-disperses``, ``linear-speed-independent``);
- strikers 5 times as heavy as the scene says: the lattice wave of the measured amplitude
  carries 3.6 times the striker's 1/2 m v0^2 of the scene (the finding of
  ``single-eq4-amplitude`` fails, and with it the claim), and the heavy striker sheds a train of
  solitons whose beats keep the kinetic-energy swing from ever settling (``single-ke-transient``).
  At 1.5 times the mass the finding fails (1.49) but the swing settles at cycle 3: the KE
  transient's bound cannot see a mildly heavy striker.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from paper_checks.bites import CLAIMS, notes, run_variants, statuses, wrong_bodies
from pipeline.publish.claims import ClaimResult, Evidence, evaluate_claim

TWO_STRIKERS = """extends: paper.yaml
title: "two strikers, small"
figure: {caption: "a small variant for a bite test"}
defaults:
  chain: {grains: 100}
  stop: {time: 50}
  record:
    peaks: {contacts: chain, threshold: 1.0e-4}
scenes:
  gaps:
    description: "gap 0, 0.3, 3.0"
    strikers: {count: 2, gaps: [0.0]}
    sweep:
      - {dim: gap, path: strikers.gaps.0, values: [0.0, 0.3, 3.0]}
  faster_first:
    description: "1.0, 0.7"
    strikers: {count: 2, velocity: [1.0, 0.7]}
    record: {peaks: {contacts: chain, threshold: 1.0e-4}, energy: {every: 0.02}}
  faster_second:
    description: "0.7, 1.0"
    strikers: {count: 2, velocity: [0.7, 1.0]}
    record: {peaks: {contacts: chain, threshold: 1.0e-4}, energy: {every: 0.02}}
"""
HIERARCHY = """extends: paper.yaml
title: "k = 1..3, small"
figure: {caption: "a small variant for a bite test"}
scenes:
  strikers:
    description: "k = 1..3 on 100 grains"
    chain: {grains: 100}
    stop: {time: 40}
    record:
      peaks: {contacts: chain, threshold: 1.0e-4}
    sweep:
      - {dim: strikers, path: strikers.count, values: [1, 2, 3]}
"""
LINEAR = """extends: paper.yaml
title: "linear springs, small"
figure: {caption: "a small variant for a bite test"}
defaults:
  chain: {grains: 60}
  law: {n: 1.0}
  method: {dt_natural: 0.01}
  stop: {front_contact: 45, time: 1.0e9}
  record:
    peaks: {contacts: {first: 10, last: 45}, threshold: 1.0e-8}
  tolerance: {energy: 1.0}
scenes:
  velocity:
    description: "v0 over 2 decades"
    sweep:
      - {dim: v0, path: strikers.velocity, logspace: [-1, 1, 3]}
"""
SINGLE = """extends: paper.yaml
title: "one soliton, small"
figure: {caption: "a small variant for a bite test"}
scenes:
  one_striker:
    description: "one striker on 80 grains"
    chain: {grains: 80}
    stop: {time: 30}
    record:
      peaks: {contacts: chain, threshold: 1.0e-3}
      energy: {every: 0.005}
      fields: [{quantity: compression, at: {first: 0, last: 79}, every: 0.02, window: [15, 22]}]
"""
VARIANTS = {
    "two_strikers": TWO_STRIKERS,
    "hierarchy200": HIERARCHY,
    "linear_springs": LINEAR,
    "single_soliton": SINGLE,
}


def _results(folder: Path, stems: tuple[str, ...], ids: tuple[str, ...]) -> dict[str, ClaimResult]:
    """The claims ``ids`` on the small variants of ``stems`` (with the figures' own modules)."""
    return run_variants(folder, {name: VARIANTS[name] for name in stems}, ids)


def _scaled(monkeypatch: pytest.MonkeyPatch, *, dn: float = 0.0, striker_mass: float = 1.0) -> None:
    wrong_bodies(monkeypatch, dn=dn, striker_mass=striker_mass)


TWO = ("two-unequal-velocities", "two-secondary-needs-touching", "two-gap-separation", "two-unequal-beats")
ONE_C0 = ("hierarchy-one-c0", "hierarchy-m-solitons")
LINEAR_IDS = ("linear-speed-independent", "linear-disperses")
SINGLE_IDS = ("single-width", "single-ke-transient")


def test_control_the_intact_model_passes(tmp_path: Path) -> None:
    """The small variants with the model intact: every claim passes (the Eq. (4) claim differs,
    as documented, with its finding holding)."""
    r = _results(tmp_path / "two", ("two_strikers", "hierarchy200"), (*TWO, *ONE_C0))
    r |= _results(tmp_path / "lin", ("linear_springs",), LINEAR_IDS)
    r |= _results(tmp_path / "one", ("single_soliton",), (*SINGLE_IDS, "single-eq4-amplitude"))
    expected = dict.fromkeys((*TWO, *ONE_C0, *LINEAR_IDS, *SINGLE_IDS), "pass") | {
        "single-eq4-amplitude": "differs"
    }
    assert statuses(r) == expected, notes(r)


def test_wrong_force_exponent(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Bodies with n = 1.6, scenes with 1.5: every soliton's Eq. (3) constant misses C0(1.5), and
    the soliton's width is not the n = 1.5 wave's."""
    _scaled(monkeypatch, dn=0.1)
    r = _results(tmp_path / "two", ("two_strikers", "hierarchy200"), ("hierarchy-one-c0",))
    r |= _results(tmp_path / "one", ("single_soliton",), ("single-width",))
    assert statuses(r) == {"hierarchy-one-c0": "fail", "single-width": "fail"}, notes(r)


def test_hertz_bodies_in_a_linear_scene(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Bodies with n = 1.5 where the scene says linear springs: a soliton, no dispersion, and a
    speed that grows with v0."""
    _scaled(monkeypatch, dn=0.5)
    r = _results(tmp_path, ("linear_springs",), LINEAR_IDS)
    assert statuses(r) == dict.fromkeys(LINEAR_IDS, "fail"), notes(r)


def test_heavy_striker(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A striker 5 times as heavy as the scene says: the soliton carries more than the scene's
    striker energy (the Eq. (4) claim's finding fails, so the claim fails), and the kinetic
    energy's swing never settles."""
    _scaled(monkeypatch, striker_mass=5.0)
    r = _results(tmp_path, ("single_soliton",), ("single-eq4-amplitude", "single-ke-transient"))
    assert statuses(r) == {"single-eq4-amplitude": "fail", "single-ke-transient": "fail"}, notes(r)


# ------------------------------------------------------------------------------ derived datasets


def _two(c_second: float, far_ratio: float, sep_gap: float, beat: float = 0.180845) -> xr.Dataset:
    """``two_strikers`` variables: the measured values (c1, c2 per order; third-track ratios
    0.0318 / 0.0064 / 0 at gaps 0 / 0.3 / 3; separations) except where a wrong model is put in:
    ``c_second`` the second soliton's speed in the faster-second order, ``far_ratio`` the
    third-track ratio without touching, ``sep_gap`` the extra separation of the gapped pair."""
    j = np.arange(20)
    s0 = 1.0 + 0.5 * j
    return xr.Dataset(
        {
            "unequal_speed": (("order", "primary"), np.array([[2.1224, 1.9415], [2.1722, c_second]])),
            "unequal_speed_uncertainty": (("order", "primary"), np.full((2, 2), 1e-6)),
            "unequal_velocity": (("order", "striker"), np.array([[1.0, 0.7], [0.7, 1.0]])),
            "third_track_ratio": (("gap",), np.array([0.0318, 0.0064, far_ratio])),
            "separation": (("gap", "contact"), np.array([s0, s0 + sep_gap - 0.2 * np.maximum(j - 5, 0), s0])),
            "unequal_line_frequency": (
                ("order", "primary"),
                np.array([[2.1223942, 1.9415466], [2.1721646, 1.7620595]]),
            ),
            "unequal_line_frequency_uncertainty": (("order", "primary"), np.full((2, 2), 5e-7)),
            "unequal_window_speed": (
                ("order", "primary"),
                np.array([[2.1223941, 1.9415470], [2.1721646, 1.7620601]]),
            ),
            "unequal_window_speed_uncertainty": (("order", "primary"), np.full((2, 2), 5e-7)),
            "unequal_beat_frequency": (("order",), np.array([beat, 0.410092])),
            "unequal_beat_frequency_uncertainty": (("order",), np.array([3e-6, 7e-5])),
        },
        coords={
            "order": ("order", ["faster_first", "faster_second"]),
            "primary": ("primary", [1, 2]),
            "striker": ("striker", [1, 2]),
            "gap": ("gap", [0.0, 0.3, 3.0]),
            "contact": ("contact", j),
        },
    )


@pytest.mark.parametrize(
    "c_second, far_ratio, sep_gap, beat, status",
    [
        (1.7621, 0.0, 0.45, 0.180845, ("pass", "pass", "pass", "pass")),  # measured
        (2.1722, 0.0, 0.45, 0.180845, ("fail", "pass", "pass", "pass")),  # one speed: a merged striker
        (1.7621, 0.03, 0.45, 0.180845, ("pass", "fail", "pass", "pass")),  # a secondary without touching
        (1.7621, 0.0, 0.0, 0.180845, ("pass", "pass", "fail", "pass")),  # the gap's delay ignored
        (1.7621, 0.0, 0.45, 0.2, ("pass", "pass", "pass", "fail")),  # an envelope not at f1 - f2
    ],
)
def test_two_strikers_claims_bite(
    c_second: float, far_ratio: float, sep_gap: float, beat: float, status: tuple
) -> None:
    """The two-striker claims on a derived dataset holding what a wrong model gives (the scenes'
    wrong models -- a merged striker, an impact-made secondary, an ignored gap -- are not
    monkeypatches of one engine function)."""
    ds = _two(c_second, far_ratio, sep_gap, beat)
    got = tuple(evaluate_claim(CLAIMS[i], Evidence({"two_strikers": ds})).status for i in TWO)
    assert got == status


@pytest.mark.parametrize(
    "extra, status",
    [
        ([0.0, 0.0334, 0.0525, 0.182], "pass"),  # measured (k = 1, 2, 3, 10)
        ([0.0, 0.0334, 0.6, 0.182], "fail"),  # a fourth soliton of three strikers (or a split primary)
        ([0.7, 0.0334, 0.0525, 0.182], "fail"),  # two strong tracks from one striker
    ],
)
def test_m_solitons_bites(extra: list[float], status: str) -> None:
    """``hierarchy-m-solitons`` on a derived dataset: the measured strength ratios pass; a
    (k+1)-th track as strong as a primary (what a model making more solitons than strikers, or a
    tracker splitting a primary, gives) fails.  A real wrong model that adds a soliton is not one
    monkeypatch of the engine."""
    ds = xr.Dataset(
        {
            "extra_track_ratio": (("strikers",), np.array(extra)),
            "primary_step_ratio": (("strikers",), np.array([np.nan, 0.595, 0.566, 0.72])),
        },
        coords={"strikers": ("strikers", [1, 2, 3, 10])},
    )
    assert evaluate_claim(CLAIMS["hierarchy-m-solitons"], Evidence({"hierarchy200": ds})).status == status
