"""LAMMPS as a second code (``pipeline.peers.lammps``): the translation and its refusals, the
engine's refusal to run another code's scene, the skip where LAMMPS does not load, and -- where
it does -- the same raw dataset as the engine's velocity Verlet."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipeline.engine import chain as ch
from pipeline.engine.outcome import SimulationError
from pipeline.engine.simulate import simulate
from pipeline.peers import lammps
from pipeline.publish.claims import PeerCheck, evaluate_peer
from pipeline.scenes.model import Scene
from pipeline.workflow import targets
from pipeline.workflow.figures import find_figures
from pipeline.workflow.paths import FIGURES, Paths

MISSING = lammps.available()
needs_lammps = pytest.mark.skipif(MISSING is not None, reason=f"LAMMPS not available: {MISSING}")


def scene(integrator: str = "lammps", n: float = 1.5, gaps: tuple[float, ...] = (), **kw) -> Scene:
    return Scene.model_validate(
        {
            "name": "peer",
            "chain": {"grains": 40},
            "law": {"P": 10.0, "n": n},
            "strikers": {"count": len(gaps) + 1, "gaps": list(gaps), **kw},
            "method": {"integrator": integrator, "dt": 1e-3},
            "stop": {"time": 8.0},
            "record": {"peaks": {"contacts": "chain"}, "energy": {"every": 0.1}},
        }
    )


def test_translation_places_and_pushes():
    s = scene(gaps=(0.25,), mass=[1.0, 2.0])
    b = ch.build_bodies(s)
    x = lammps.positions(b, 1.0)
    assert x[b.strikers] == 0.0 and x[-1] == 39.0  # grain 0 at 0, touching grains
    assert x[1] - x[0] == pytest.approx(1.25)  # striker 2 a diameter plus the gap behind striker 1
    text = "\n".join(lammps.commands(s, b, 1e-3))
    assert "pair_coeff * * hertz 20.0 0.0 tangential linear_nohistory 0.0 0.0" in text  # P / sqrt(1/4)
    assert "set atom 1 diameter 1.0 mass 2.0" in text  # the last striker first
    assert "fix observe all external pf/callback 1 1" in text
    assert "fix observe" not in "\n".join(lammps.commands(s, b, 1e-3, observe=False))
    assert "hooke 10.0" in "\n".join(lammps.commands(scene(n=1.0), ch.build_bodies(scene(n=1.0)), 1e-3))


def test_refuses_what_lammps_cannot_write():
    why = lammps.refusal(scene(n=2.0))
    assert why and "n = 2" in why and "hertz" in why
    with pytest.raises(SimulationError, match="n = 2"):
        lammps.simulate(scene(n=2.0))
    s = scene().model_copy(
        update={
            "record": scene().record.model_copy(update={"final_state": True}),
            "stop": scene().stop.model_copy(update={"front_contact": 10}),
        }
    )
    assert "final_state" in lammps.refusal(s)


def test_engine_refuses_another_codes_scene():
    with pytest.raises(SimulationError, match="another code's"):
        simulate(scene())


@pytest.mark.skipif(MISSING is None, reason="LAMMPS loads here")
def test_without_lammps_a_message_and_a_skip():
    assert "pip install" in MISSING
    names, skipped = targets.default_targets(Paths())
    assert "peers" not in names and "pip install" in skipped["peers"]
    with pytest.raises(SimulationError, match="pip install"):
        lammps.simulate(scene())


def test_peers_figure_declares_its_code():
    fig = find_figures(FIGURES).get("peers")
    assert fig.peer == "lammps" and not fig.page_computes and not fig.every_run and not fig.claims
    assert {p.claim for p in fig.peer_checks} <= {
        c.id for f in find_figures(FIGURES).figures for c in f.claims
    }


def test_peer_check_without_cached_data_is_not_run(tmp_path):
    from pipeline.publish.claims import DataSource

    paths = Paths(data=tmp_path / "data", out=tmp_path / "out")
    check = PeerCheck("fig6-wavelength", "LAMMPS", "peers", lambda e: None, "t")
    r = evaluate_peer(check, DataSource(paths, targets.collection(paths), compute=False))
    assert r.status == "not run" and r.ok


@needs_lammps
@pytest.mark.parametrize("gaps", [(), (0.1,)])
def test_lammps_is_the_engines_verlet(gaps):
    """Same method, same step: the peaks agree to round-off, the energy drifts alike."""
    a = lammps.simulate(scene(gaps=gaps))
    b = simulate(scene("verlet", gaps=gaps))
    assert set(a.data_vars) == set(b.data_vars)
    np.testing.assert_array_equal(a.peak_contact.values, b.peak_contact.values)
    assert float(np.max(np.abs(a.peak_time.values - b.peak_time.values))) < 1e-9
    assert float(np.max(np.abs(a.peak_compression.values - b.peak_compression.values))) < 1e-9
    assert math.isclose(a.attrs["energy_rel_drift"], b.attrs["energy_rel_drift"], rel_tol=1e-3)
    assert a.attrs["integrator"] == "lammps" and a.attrs["steps"] == b.attrs["steps"]


@needs_lammps
def test_lammps_front_stop_and_strikers_of_other_masses():
    s = scene(gaps=(0.0,), mass=[1.0, 0.5]).model_copy(
        update={"stop": Scene.model_fields["stop"].annotation(front_contact=20, after=1.0, time=50.0)}
    )
    a = lammps.simulate(s)
    b = simulate(s.model_copy(update={"method": s.method.model_copy(update={"integrator": "verlet"})}))
    assert a.attrs["stop_reason"] == b.attrs["stop_reason"] == "front reached contact 20"
    assert a.attrs["end_time"] == b.attrs["end_time"]
    assert float(np.max(np.abs(a.peak_time.values - b.peak_time.values))) < 1e-9
