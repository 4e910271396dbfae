"""Tests of the adaptive reference (pipeline.engine.reference.run_dop853): it fills the same recording
as the fixed-step engine, agrees with it where the engine is converged, and refuses what it
cannot do well."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipeline.engine import chain as ch
from pipeline.engine import reference
from pipeline.engine import simulate as sim
from pipeline.engine.record import plan_record
from pipeline.scenes.model import (
    Chain,
    Energy,
    Field_,
    Method,
    Peaks,
    Profiles,
    Record,
    Scene,
    Span,
    Stop,
    Strikers,
    Tolerance,
)

RECORD = Record(
    peaks=Peaks(contacts="all", threshold=1e-3),
    fields=(
        Field_(quantity="compression", at=Span(first=-1, last=10), every=0.05),
        Field_(quantity="velocity", at="all", every=0.5, window=(2.0, 6.0)),
        Field_(quantity="displacement", at="all", every=0.25),
    ),  # velocity and displacement
    # share the "grain" dimension, so they must select the same grains (a limit of pipeline.engine.record)
    energy=Energy(every=0.1),
    profiles=Profiles(times=(0.0, 3.3, 9.0)),
    final_state=True,
)


def scene(integrator: str, **kw) -> Scene:
    method = {"dt_natural": 0.005} if integrator != "dop853" else {"dt_natural": 0.005, "rtol": 1e-12}
    return Scene(
        name=f"ref-{integrator}",
        chain=Chain(grains=20),
        strikers=Strikers(count=2, gaps=(0.1,)),
        method=Method(integrator=integrator, **method),
        stop=kw.pop("stop", Stop(time=10.0)),
        record=kw.pop("record", RECORD),
        tolerance=Tolerance(energy=1e-5),
        **kw,
    )


@pytest.fixture(scope="module")
def pair():
    return sim.simulate(scene("dop853")), sim.simulate(scene("bm4"))


def test_same_recording_as_the_engine(pair) -> None:
    ref, eng = pair
    assert set(ref.data_vars) == set(eng.data_vars)
    assert set(ref.coords) == set(eng.coords)
    for name in ref.variables:
        assert ref[name].dims == eng[name].dims, name
        assert ref[name].shape == eng[name].shape, name
        assert ref[name].attrs == eng[name].attrs, name
    for name in (
        "compression_time",
        "velocity_time",
        "displacement_time",
        "energy_time",
        "profile_time",
        "contact",
        "grain",
        "grain_all",
    ):
        np.testing.assert_array_equal(ref[name].values, eng[name].values, err_msg=name)
    assert ref.attrs["steps"] == eng.attrs["steps"]
    assert ref.attrs["stop_reason"] == eng.attrs["stop_reason"] == "time"
    assert ref.attrs["force_evaluations"] > 0


def test_agrees_with_converged_engine(pair) -> None:
    """bm4 at dt_natural 0.005 is converged to about 2e-8 here; the reference must agree to it
    (measured largest differences: compression 2.3e-8 A, displacement 1.8e-8 A, velocities 1.2e-9,
    energy 5e-9, peak times 2.3e-9, peak values 1.3e-9 A)."""
    ref, eng = pair
    A = ref.attrs["overlap_scale"]
    assert np.abs(ref.compression.values - eng.compression.values).max() / A < 1e-7
    assert np.abs(ref.velocity.values - eng.velocity.values).max() < 1e-7
    assert np.abs(ref.displacement.values - eng.displacement.values).max() / A < 1e-7
    assert np.abs(ref.velocity_profile.values - eng.velocity_profile.values).max() < 1e-7
    assert np.abs(ref.total_energy.values - eng.total_energy.values).max() < 1e-7
    assert np.abs(ref.final_velocity.values - eng.final_velocity.values).max() < 1e-7
    np.testing.assert_array_equal(ref.peak_contact.values, eng.peak_contact.values)
    assert np.abs(ref.peak_time.values - eng.peak_time.values).max() < 1e-6
    assert np.abs(ref.peak_compression.values - eng.peak_compression.values).max() / A < 1e-7
    assert ref.attrs["energy_rel_drift"] < 5e-10  # measured 5.2e-11 at rtol 1e-12 (not symplectic)
    assert ref.attrs["momentum_rel_drift"] < 1e-13


def test_front_stop_matches_the_engine() -> None:
    stop = Stop(front_contact=15, after=3.0, time=100.0)
    rec = Record(peaks=Peaks(contacts=[0, 5, 15]), energy=Energy(every=0.2), final_state=True)
    ref = sim.simulate(scene("dop853", stop=stop, record=rec))
    eng = sim.simulate(scene("bm4", stop=stop, record=rec))
    dt = ref.attrs["dt"]
    hit = ref.peak_time.values[ref.peak_contact.values == 15].min()
    assert ref.attrs["steps"] == math.ceil((hit + 3.0) / dt - 1e-9) == eng.attrs["steps"]
    assert ref.attrs["stop_reason"] == eng.attrs["stop_reason"] == "front reached contact 15"
    assert ref.peak_time.values.max() <= ref.attrs["end_time"]
    assert ref.energy_time.size == eng.energy_time.size
    assert np.abs(ref.final_displacement.values - eng.final_displacement.values).max() < 1e-7


def test_front_that_never_arrives_is_an_error() -> None:
    stop = Stop(front_contact=19, time=3.0)
    with pytest.raises(sim.SimulationError, match="did not reach contact 19"):
        sim.simulate(scene("dop853", stop=stop, record=Record(peaks=Peaks(contacts=[19]))))


def test_peaks_at_many_contacts() -> None:
    """Peaks at every contact of a 100-grain chain (one zero search per turned contact in the
    kernel): the same peaks as bm4 at a small step, to its accuracy."""

    def run(integrator: str, **method):
        return sim.simulate(
            Scene(
                name="many",
                chain=Chain(grains=100),
                method=Method(integrator=integrator, dt_natural=0.005, **method),
                stop=Stop(time=30.0),
                record=Record(peaks=Peaks(contacts="chain", threshold=1e-2)),
            )
        )

    ref, eng = run("dop853", rtol=1e-12), run("bm4")
    assert ref.peak_time.size == eng.peak_time.size > 60
    np.testing.assert_array_equal(ref.peak_contact.values, eng.peak_contact.values)
    # bm4 at dt_natural 0.005 is converged to about 1e-8 in peak times and values here
    assert np.abs(ref.peak_time.values - eng.peak_time.values).max() < 1e-6
    assert np.abs(ref.peak_compression.values - eng.peak_compression.values).max() < 1e-7


def test_force_evals_counts_derivative_calls(monkeypatch) -> None:
    """The kernel's count of derivative evaluations equals the calls, counted by running the
    stepping loop as plain Python (its ``py_func``) with a counting derivative; the plain-Python
    run also gives the compiled run's bits (no contraction or reordering by the compiler in the
    loop's own arithmetic)."""
    from pipeline.engine.kernels import dop853

    s = scene("dop853", record=Record(energy=Energy(every=1.0), final_state=True))
    compiled = sim.simulate(s)
    calls = [0]
    original = dop853._derivative

    def counting(*args):
        calls[0] += 1
        return original(*args)

    monkeypatch.setattr(dop853, "_derivative", counting)
    monkeypatch.setattr(dop853, "_first_step", dop853._first_step.py_func)
    monkeypatch.setattr(dop853, "integrate", dop853.integrate.py_func)
    plain = sim.simulate(s)
    assert plain.attrs["force_evaluations"] == calls[0] > 0
    assert compiled.attrs["force_evaluations"] == calls[0]
    for name in ("total_energy", "final_displacement", "final_velocity"):
        np.testing.assert_array_equal(plain[name].values, compiled[name].values, err_msg=name)


def test_precompressed_bodies() -> None:
    """The reference takes any Bodies, here three grains squeezed together (negative gaps):
    energy and momentum are conserved to the tolerance."""
    bodies = ch.Bodies(
        0, 3, np.ones(3), np.array([-0.05, -0.05]), np.full(2, 10.0), 1.5, np.array([0.6, 0.0, -0.3])
    )
    s = Scene(
        name="squeezed",
        chain=Chain(grains=3),
        method=Method(integrator="dop853", rtol=1e-12),
        stop=Stop(time=5.0),
    )
    dt = 1e-2
    plan = plan_record(Record(energy=Energy(every=dt)), bodies, dt, 500, 1.0)
    rec = reference.run_dop853(s, bodies, plan, dt, 500)
    e = rec.out.reshape(-1, 4)[:, 2]
    assert np.abs(e / e[0] - 1).max() < 1e-10
    assert rec.energy_drift < 1e-10
    assert rec.momentum_drift < 1e-13
    assert rec.steps == 500


def test_field_sampled_every_step() -> None:
    """A field sampled at every grid step (thousands of samples, several inside each of the
    integrator's own steps) lands on the same grid as the engine's and agrees with it."""
    rec = Record(fields=(Field_(quantity="compression", at=[0, 7], every=1e-9),))
    ref = sim.simulate(
        scene("dop853", record=rec).model_copy(
            update={"method": Method(integrator="dop853", dt_natural=0.002, rtol=1e-12)}
        )
    )
    eng = sim.simulate(
        scene("bm4", record=rec).model_copy(update={"method": Method(integrator="bm4", dt_natural=0.002)})
    )
    assert ref.compression.shape == eng.compression.shape == (ref.attrs["steps"] + 1, 2)
    assert ref.attrs["steps"] > 4096
    assert ref.attrs["force_evaluations"] < ref.attrs["steps"]  # fewer integrator steps than samples
    np.testing.assert_array_equal(ref.compression_time.values, eng.compression_time.values)
    assert np.abs(ref.compression.values - eng.compression.values).max() / ref.attrs["overlap_scale"] < 1e-8


def test_peak_buffer_growth_changes_nothing(pair, monkeypatch) -> None:
    """Peak buffers that fill up many times (the kernel returns, they grow, it goes on) give
    the run of buffers big enough from the start, bit for bit."""
    ref, _ = pair
    monkeypatch.setattr(reference, "PEAK_BUFFER", 1)  # the least: room for two steps' peaks
    small = sim.simulate(scene("dop853"))
    # 21 observed contacts: the kernel returns for growth once more than 2 * 21 - 21 peaks are in
    assert ref.peak_time.size > 21
    for name in ref.data_vars:
        np.testing.assert_array_equal(small[name].values, ref[name].values, err_msg=name)
    assert small.attrs["force_evaluations"] == ref.attrs["force_evaluations"]
