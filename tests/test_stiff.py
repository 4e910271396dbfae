"""Stiff and extreme cases (``pipeline.analysis.stiff_cases``): each runs with a bounded energy error and the
expected scaling, or is refused before it starts with an error naming the cause and a safe step.

The checks are those of the replication report's table (the same functions build both).  Tests
marked ``slow`` (1e7 bm4 steps: ~4 s) are skipped unless the run selects
them (``pytest -m slow``) or ``RUN_SLOW=1`` is set (the ``slow`` fixture does the skipping, so the
default run skips them whatever the pytest configuration).
"""

from __future__ import annotations

import math
import os
import re

import numpy as np
import pytest

from pipeline.analysis import stiff_cases as sc
from pipeline.analysis import stiff_scene as ss
from pipeline.engine import chain as ch
from pipeline.engine.outcome import SimulationError
from pipeline.engine.simulate import check_step, resolve_dt, safe_dt, simulate
from pipeline.scenes.model import FIXED_STEP


def _run_slow(config: pytest.Config) -> bool:
    expr = (config.getoption("markexpr", "") or "").replace(" ", "")
    return os.environ.get("RUN_SLOW") == "1" or ("slow" in expr and "notslow" not in expr)


@pytest.fixture
def slow(request: pytest.FixtureRequest) -> None:
    if not _run_slow(request.config):
        pytest.skip("slow: select with -m slow or RUN_SLOW=1")


def _assert_rows(rows: list[ss.Row]) -> None:
    bad = [f"{r.family} / {r.case}: measured {r.measured}; expected {r.expected}" for r in rows if not r.ok]
    assert not bad, "\n".join(bad)


# ------------------------------------------------------------------------------- scaling families


def test_impact_velocity_1em6_to_1e6_gives_one_c0_prime() -> None:
    """c ~ v0^(1/5): at one dt_natural the runs are scaled images, C0' equal to rounding."""
    rows = sc.family_impact_velocity()
    _assert_rows(rows)
    assert {r.steps for r in rows} == {rows[0].steps}  # the same run, scaled: the same step count


def test_force_constant_and_steel_beads_in_si_give_one_c0_prime() -> None:
    """c ~ (P/m)^(2/5) from P = 1e-3 to steel beads in SI units; the paper's dt = 1e-4 copied into
    the SI scene is refused, naming a step of microseconds."""
    rows = sc.family_force_constant()
    _assert_rows(rows)
    steel = next(r for r in rows if r.case.startswith("steel beads, SI (P"))
    assert 1e-7 < steel.dt < 1e-6  # sub-microsecond step for a ~30 microsecond contact
    assert "670 m/s" in steel.measured or "m/s" in steel.measured


def test_steel_beads_engine_handles_si_units() -> None:
    """Overlaps of tens of micrometres, times of microseconds: the run is the paper-units run scaled."""
    st = ss.steel_beads()
    assert st["P"] == pytest.approx(1.03605e10, rel=1e-4)  # Eq. (1): 2Y/(3(1-s^2)) sqrt(R/2)
    assert st["mass"] == pytest.approx(0.032673, rel=1e-4)  # 7800 kg/m^3 x 4/3 pi (1 cm)^3
    steel = ss.scene(
        "steel",
        chain={"mass": st["mass"], "diameter": st["diameter"]},
        strikers={"mass": st["mass"]},
        law={"P": st["P"]},
    )
    paper = ss.scene("paper")
    a, b = simulate(steel), simulate(paper)
    A_s, A_p = a.attrs["overlap_scale"], b.attrs["overlap_scale"]
    T_s, T_p = a.attrs["time_scale"], b.attrs["time_scale"]
    assert 1e-5 < A_s < 1e-4 and 1e-5 < T_s < 1e-4  # metres, seconds
    assert np.allclose(a.peak_time.values / T_s, b.peak_time.values / T_p, rtol=1e-12, atol=0)
    assert np.allclose(a.peak_compression.values / A_s, b.peak_compression.values / A_p, rtol=1e-12, atol=0)


def test_exponents_1_to_3_scale_with_v0_and_match_the_solitary_wave() -> None:
    """c ~ v0^((n-1)/(n+1)) for n = 1, 1.5, 2, 2.5, 3; the exact wave's speed for n > 1."""
    _assert_rows(sc.family_exponent())


# ------------------------------------------------------------------------------- mass ratio


def test_mass_ratio_1em2_to_1e3_speeds_and_heavy_striker_trains() -> None:
    """Every soliton moves at the exact solitary wave's speed for its amplitude; a heavy striker
    makes a train of solitons of decreasing amplitude (and speed); dt_natural 0.02 of a heavy
    striker's slow time scale is refused up front."""
    rows = sc.family_mass_ratio()
    _assert_rows(rows)
    refused = [r for r in rows if r.case.endswith(f"dt_natural = {ss.DT_NATURAL}")]
    assert {r.case.split()[2] for r in refused} == {"100", "1000"}
    trains = [r for r in rows if "train" in r.expected]
    assert len(trains) == 3


def test_heavy_striker_train_amplitudes_decrease() -> None:
    base = ss.scene(
        "M=30", grains=300, strikers={"mass": 30.0}, peaks=[150, 200, 250, 290], stop={"time": 150.0}
    )
    ds = simulate(ss.guarded(base))
    speeds, amps = ss.soliton_speeds(ds, 4)
    assert np.all(np.isfinite(amps)) and np.all(np.diff(amps) < 0)
    assert np.all(np.diff(speeds) < 0)


# ------------------------------------------------------------------------------- sizes and lengths


def test_long_chains_give_the_short_chain_peaks() -> None:
    """Up to 1e5 grains: the run computes only the part of the chain the wave has reached
    (``kernels.advance``), so the 1e5-grain chain costs about what a short one does (~0.03 s)."""
    _assert_rows(sc.family_chain_length((1_000, 10_000, 100_000)))


def test_large_gaps_leave_the_first_soliton_alone() -> None:
    rows = sc.family_large_gap()
    _assert_rows(rows)
    assert max(r.steps for r in rows) > 100_000


def test_1e7_steps_of_the_paper_integrator_keep_round_off_bounded() -> None:
    """1e7 gear4 steps: energy drift at round-off level, exact end time (how long they take:
    benchmarks/bench_limits.py)."""
    _assert_rows(sc.family_long_run(10_000_000, ("gear4",)))


@pytest.mark.slow
def test_1e7_steps_of_bm4(slow: None) -> None:
    _assert_rows(sc.family_long_run(10_000_000, ("bm4",)))


# ------------------------------------------------------------------------------- the step guard


@pytest.mark.parametrize("integrator", FIXED_STEP)
@pytest.mark.parametrize("strikers", [1, 2])
def test_step_just_under_the_guard_is_finite_and_bounded(integrator: str, strikers: int) -> None:
    scene = sc.guard_scene(integrator, sc.GUARD_UNDER, strikers)
    ds = simulate(scene)
    assert np.all(np.isfinite(ds.peak_time.values)) and ds.peak_time.size > 0
    assert ds.attrs["energy_rel_drift"] <= sc.GUARD_BOUND


@pytest.mark.parametrize("integrator", FIXED_STEP)
def test_step_just_over_the_guard_is_refused_up_front(
    integrator: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Refused before any stepping or allocation: the recording's plan (which allocates) and the
    stepping loop must not be reached (how quickly: benchmarks/bench_limits.py)."""
    from pipeline.engine import simulate as sim

    def reached(*args: object, **kwargs: object) -> None:
        raise AssertionError("the run went past the guard")

    monkeypatch.setattr(sim, "plan_record", reached)
    monkeypatch.setattr(sim, "_run_fixed_step", reached)
    scene = sc.guard_scene(integrator, sc.GUARD_OVER, 2)
    huge = scene.model_copy(update={"stop": scene.stop.model_copy(update={"time": 1e12})})  # ~1e13 steps
    with pytest.raises(SimulationError, match="too large for the contact vibration") as err:
        simulate(huge)
    assert "use dt <=" in str(err.value) and "dt_natural <=" in str(err.value)


CASES_REFUSED = {
    "paper dt_natural 0.5": {"dt_natural": 0.5},
    "steel with dt = 1e-4 s": "steel",
    "striker 1000x heavier": {"strikers": {"mass": 1e3}},
    "ten strikers at dt_natural 0.2": {"strikers": {"count": 10}, "dt_natural": 0.2},
    "n = 3, v0 = 1e6, dt_natural 0.3": {"law": {"n": 3.0}, "strikers": {"velocity": 1e6}, "dt_natural": 0.3},
}


@pytest.mark.parametrize("case", list(CASES_REFUSED))
def test_refusal_names_a_safe_step_that_is_accepted_and_runs(case: str) -> None:
    """The step and dt_natural the message suggests are accepted as printed, and a run at the
    suggested dt_natural stays finite and within the energy tolerance."""
    kw = CASES_REFUSED[case]
    if kw == "steel":
        st = ss.steel_beads()
        scene = ss.scene(
            "steel",
            chain={"mass": st["mass"], "diameter": st["diameter"]},
            strikers={"mass": st["mass"]},
            law={"P": st["P"]},
            dt=1e-4,
        )
    else:
        scene = ss.scene(case.replace(" ", "_").replace(",", ""), **kw)
    with pytest.raises(SimulationError) as err:
        check_step(scene, resolve_dt(scene))
    msg = str(err.value)
    assert f"dt = {resolve_dt(scene):.4g}" in msg and "omega_max" in msg
    dt = float(re.search(r"use dt <= ([0-9.eE+-]+)", msg).group(1))
    dtn = float(re.search(r"dt_natural <= ([0-9.eE+-]+)", msg).group(1))
    assert dt <= safe_dt(scene) and dt == pytest.approx(safe_dt(scene), rel=1e-3)
    check_step(scene, dt)
    check_step(scene, dtn * ch.scales_of(scene).time)
    ok = scene.model_copy(
        update={
            "method": scene.method.model_copy(update={"dt": None, "dt_natural": dtn}),
            "tolerance": scene.tolerance.model_copy(update={"energy": sc.GUARD_BOUND}),
        }
    )
    ds = simulate(ok)
    assert math.isfinite(ds.attrs["energy_rel_drift"]) and ds.attrs["energy_rel_drift"] <= sc.GUARD_BOUND


def test_table_renders() -> None:
    rows = sc.family_step_guard()
    text = sc.markdown(rows)
    assert text.count("\n") == len(rows) + 2 and "| step guard |" in text
    _assert_rows(rows)
