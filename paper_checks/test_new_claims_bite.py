"""The checks of the claims added for issue 12 bite: each is evaluated on a small hand-made
derived dataset that holds what a wrong model (or a wrong analysis) would give, and fails; the
same dataset with the values we measure passes (the control), so each failure is the wrong
value's doing.  Datasets this small are used where a full run of the figure would cost more than
the whole test command may (the exponents of two strikers are bitten by a real wrong model in
``test_checks_bite.py``; the ejection claims here, on the figure's own small scenes, by strikers
heavier than the scene says).

The measured values the controls use (figures/out/replication_report.md, 2026-12): secondary
speed 0.840 / 0.825 (Δx12 = 0 / 0.3) against 1.940 / 2.058 for soliton 22; amplitude ratio 0.034 /
0.0067; settled contacts of Fig. 5 as in its note; PE amplitude 5.78e-3 of E = 0.5 at
f = 2.1112629; effective grains a, b, c = 2.29901, 2.39744, 2.29902; λ of three lines 1 ± 1e-7,
envelope lines at the differences within 5e-6.
"""

from __future__ import annotations

import dataclasses
import shutil
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from pipeline.engine import chain
from pipeline.publish.claims import ClaimResult, Evidence, evaluate_claim, evaluate_claims, found_claims
from pipeline.workflow import targets
from pipeline.workflow.paths import FIGURES, Paths

CLAIMS = {c.id: c for c in found_claims(targets.collection(Paths()))}


def _evaluate(claim_id: str, stem: str, ds: xr.Dataset) -> ClaimResult:
    return evaluate_claim(CLAIMS[claim_id], Evidence({stem: ds}))


# ------------------------------------------------------------------------------ Fig. 4


def fig4(secondary_speed: list[float], amplitude_ratio: list[float]) -> xr.Dataset:
    """Fig. 4's variables that the secondary's claims read, at gaps 0 and 0.3."""
    gap = ("gap",)
    return xr.Dataset(
        {
            "secondary_speed": (gap, np.array(secondary_speed)),
            "secondary_speed_se": (gap, np.array([1e-3, 1e-3])),
            "secondary_c0_prime": (gap, np.array(secondary_speed) / 10**0.4),
            "secondary_amplitude_ratio": (gap, np.array(amplitude_ratio)),
            "asymptotic_speed": (("gap", "primary"), np.array([[2.208, 1.940], [2.154, 2.058]])),
        },
        coords={"gap": ("gap", [0.0, 0.3]), "primary": ("primary", ["21", "22"])},
    )


@pytest.mark.parametrize(
    "speed, ratio, status",
    [
        ([0.840, 0.825], [0.034, 0.0067], ("pass", "pass")),  # measured
        ([1.93, 2.05], [0.034, 0.0067], ("fail", "pass")),  # as fast as 22: a pulse of a linear chain
        ([0.840, 0.825], [1.3, 0.0067], ("pass", "fail")),  # stronger than 22: a primary taken for it
        ([0.840, np.nan], [0.034, np.nan], ("fail", "fail")),  # not found at one gap
    ],
)
def test_secondary_slower_and_weaker(speed: list[float], ratio: list[float], status: tuple[str, str]) -> None:
    ds = fig4(speed, ratio)
    got = (
        _evaluate("fig4-secondary-slower", "fig4", ds).status,
        _evaluate("fig4-secondary-weaker", "fig4", ds).status,
    )
    assert got == status


# ------------------------------------------------------------------------------ Fig. 5

MEASURED_21 = [13, 17, 22, 27, 33, 41, 50, 58, 61, 34, 7, 6, 6, 6, 6, 6, 6]
MEASURED_22 = [22, 25, 29, 33, 35, 39, 45, 51, 52, 24, 10, 11, 11, 11, 11, 11, 11]


def fig5(s21: list[int], s22: list[int], reach: float = 0.966) -> xr.Dataset:
    gaps = np.round(np.linspace(0.0, 1.6, 17), 10)
    return xr.Dataset(
        {
            "settled_contact": (("gap", "generation"), np.array([s21, s22], dtype=np.int32).T),
            "settled_contact_single": ((), np.int32(6)),
            "reach_gap": ((), reach),
        },
        coords={"gap": ("gap", gaps), "generation": ("generation", [1, 2])},
    )


def test_settling_differs_as_documented() -> None:
    """The measured sweep: the literal reading fails, our finding holds."""
    assert _evaluate("fig5-settling-longer", "fig5", fig5(MEASURED_21, MEASURED_22)).status == "differs"


def test_settling_finding_fails_when_the_transient_stays_long() -> None:
    """A model whose two solitons keep interacting at every gap (the transient stays 'much
    longer' beyond the reach gap): the finding fails, and with it the claim."""
    stays = MEASURED_21[:9] + [40] * 8
    r = _evaluate("fig5-settling-longer", "fig5", fig5(stays, MEASURED_22))
    assert r.status == "fail" and r.finding_passed is False


def test_settling_finding_fails_without_the_rise() -> None:
    """A model with no longer transient at larger gaps (the distance falls from Δx12 = 0 on):
    the finding fails."""
    falls = [30, 25, 20, 15] + [6] * 13
    r = _evaluate("fig5-settling-longer", "fig5", fig5(falls, falls))
    assert r.status == "fail" and r.finding_passed is False


def test_settling_literal_reading_would_pass_if_it_held() -> None:
    """Should the distance grow over the whole sweep, the paper's words hold and the claim passes
    (with a note that the documentation is stale)."""
    grows = list(range(10, 27))
    r = _evaluate("fig5-settling-longer", "fig5", fig5(grows, grows))
    assert r.status == "pass" and "no longer applies" in r.reason


# ------------------------------------------------------------------------------ Fig. 6


def fig6(pe_amplitude: float, pe_frequency: float, effective: list[float]) -> xr.Dataset:
    return xr.Dataset(
        {
            "pe_oscillation_amplitude": ((), pe_amplitude),
            "total_energy_mean": ((), 0.5),
            "pe_frequency": ((), pe_frequency),
            "pe_frequency_uncertainty": ((), 6e-7),
            "ke_frequency": ((), 2.1112629),
            "ke_frequency_uncertainty": ((), 6e-7),
            "ke_oscillation_amplitude": ((), 5.78e-3),
            "profile_effective_grains": (("cycle",), np.array(effective)),
            "cycle_kinetic_energy": (("cycle",), np.array([0.284959, 0.273413, 0.284960])),
        },
        coords={"cycle": ("cycle", ["a", "b", "c"])},
    )


MEASURED_EVEN = [2.29901, 2.39744, 2.29902]


@pytest.mark.parametrize(
    "amplitude, frequency, status",
    [
        (5.78e-3, 2.1112629, "pass"),  # measured
        (1e-9, 2.1112629, "fail"),  # PE constant up to integration error (KE exchanged with nothing)
        (5.78e-3, 2.2, "fail"),  # a PE line that is not the KE's oscillation
    ],
)
def test_potential_oscillates(amplitude: float, frequency: float, status: str) -> None:
    assert (
        _evaluate("fig6-potential-oscillates", "fig6", fig6(amplitude, frequency, MEASURED_EVEN)).status
        == status
    )


@pytest.mark.parametrize(
    "effective, status",
    [
        (MEASURED_EVEN, "pass"),
        ([2.39744, 2.29901, 2.39744], "fail"),  # the KE minimum at the least even profile
        ([2.29901, 2.29905, 2.29902], "fail"),  # b more even only within the a-c noise
    ],
)
def test_ke_minimum_at_the_evenest_profile(effective: list[float], status: str) -> None:
    assert _evaluate("fig6-ke-min-evenest", "fig6", fig6(5.78e-3, 2.1112629, effective)).status == status


# ------------------------------------------------------------------------------ beats_generic


def beats(wavelength: list[float], envelope: list[float]) -> xr.Dataset:
    diff = [0.4254782, 0.2780559, 0.1474223]
    return xr.Dataset(
        {
            "three_wavelength": (("line_three",), np.array(wavelength)),
            "three_wavelength_uncertainty": (("line_three",), np.full(3, 1e-7)),
            "three_envelope_frequency": (("pair_three",), np.array(envelope)),
            "three_envelope_frequency_uncertainty": (("pair_three",), np.full(3, 1e-5)),
            "three_difference": (("pair_three",), np.array(diff)),
            "three_difference_uncertainty": (("pair_three",), np.full(3, 2e-7)),
        },
        coords={"line_three": ("line_three", [1, 2, 3]), "pair_three": ("pair_three", ["1-3", "2-3", "1-2"])},
    )


@pytest.mark.parametrize(
    "wavelength, envelope, status",
    [
        ([1.0, 0.99999998, 1.0000001], [0.4254794, 0.2780601, 0.1474224], ("pass", "pass")),  # measured
        # a continuum-like wave whose energy wiggles every two grains: lines at c / 2
        ([2.0, 2.0, 2.0], [0.4254794, 0.2780601, 0.1474224], ("fail", "pass")),
        # the envelope's harmonic 2 (f1 - f2) = 0.2948 taken for f2 - f3 (the |z| envelope does this)
        ([1.0, 0.99999998, 1.0000001], [0.4254794, 0.2948446, 0.1474224], ("pass", "fail")),
    ],
)
def test_three_strikers(wavelength: list[float], envelope: list[float], status: tuple[str, str]) -> None:
    ds = beats(wavelength, envelope)
    got = (
        _evaluate("beats-three-strikers-lines", "beats_generic", ds).status,
        _evaluate("beats-three-strikers-differences", "beats_generic", ds).status,
    )
    assert got == status


@pytest.mark.parametrize("beat, status", [(0.1949274, "pass"), (0.2100, "fail")])
def test_other_n_beat(beat: float, status: str) -> None:
    """n = 2: the beat at f1 - f2 (measured), and a beat that is not (fails)."""
    ds = xr.Dataset(
        {
            "n2_envelope_frequency": (("pair_n2",), np.array([beat])),
            "n2_envelope_frequency_uncertainty": (("pair_n2",), np.array([7e-7])),
            "n2_difference": (("pair_n2",), np.array([0.1949278])),
            "n2_difference_uncertainty": (("pair_n2",), np.array([3e-8])),
        },
        coords={"pair_n2": ("pair_n2", ["1-2"])},
    )
    assert _evaluate("beats-other-n", "beats_generic", ds).status == status


# ------------------------------------------------------------------------------ ejection


def _ejection_results(folder: Path) -> dict[str, ClaimResult]:
    """The ejection claims on the figure's own scenes and module, run into ``folder``."""
    for name in ("paper", "ejection"):
        shutil.copy(FIGURES / f"{name}.py", folder / f"{name}.py")
        shutil.copy(FIGURES / f"{name}.yaml", folder / f"{name}.yaml")
    chosen = [CLAIMS[i] for i in EJECTION]
    results = evaluate_claims(Paths(folder / "data", folder / "out", folder), chosen)
    return {r.claim.id: r for r in results}


EJECTION = ("ejection-one-striker", "ejection-two-strikers")


def test_ejection_control(tmp_path: Path) -> None:
    """The intact model passes both ejection claims (the figure's own scenes: 30 grains)."""
    assert {i: r.status for i, r in _ejection_results(tmp_path).items()} == dict.fromkeys(EJECTION, "pass")


def test_ejection_heavy_strikers(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Strikers five times as heavy as the scene says: a train of solitons reaches the far end
    and more grains share the energy, so both counts fail.  Measured effective numbers (one
    striker, two strikers) by mass factor: 1: 1.045, 1.578 (the intact model); 2: 1.13, 2.07
    (both pass: the check cannot see it, and the two-striker count even comes closer to 2);
    3: 1.35, 2.62 (only the two-striker claim fails); 5: 1.90, 3.80 (both fail)."""
    right = chain.build_bodies

    def heavy(scene):
        bodies = right(scene)
        mass = bodies.mass.copy()
        mass[: bodies.strikers] *= 5.0
        return dataclasses.replace(bodies, mass=mass)

    monkeypatch.setattr(chain, "build_bodies", heavy)
    results = _ejection_results(tmp_path)
    assert {i: r.status for i, r in results.items()} == dict.fromkeys(EJECTION, "fail"), [
        r.measurement.note for r in results.values() if r.measurement
    ]
