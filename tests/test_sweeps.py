"""Combined sweep datasets: matching members, stacking sweeps, the peak window, the method label, per-run values."""

from __future__ import annotations

import json

import numpy as np
import pytest
import xarray as xr

from pipeline.analysis import sweeps as sw


def _sweep(v0: list[float], n: list[float], peaks: int = 3) -> xr.Dataset:
    m = len(v0)
    contact = np.arange(m * peaks, dtype=float).reshape(m, peaks)
    return xr.Dataset(
        {"peak_contact": (("member", "peak"), contact)},
        coords={"member": np.arange(m), "v0": ("member", v0), "n": ("member", n)},
    )


def test_members_match_on_their_coordinates() -> None:
    main = _sweep([0.1, 1.0, 10.0, 0.1], [1.5, 1.5, 1.5, 2.0])
    other = _sweep([10.0, 0.1], [1.5, 2.0])
    assert sw.match_members(main, other, ("v0", "n")) == [(2, 0), (3, 1)]
    assert sw.match_members(main, other, ("v0",)) == [(2, 0), (0, 1)]  # the first member that agrees
    with pytest.raises(ValueError, match="no member of the main sweep has"):
        sw.match_members(main, _sweep([3.0], [1.5]), ("v0",))


def test_sweeps_stack_into_one_with_members_renumbered() -> None:
    a, b = _sweep([0.1, 1.0], [1.5, 1.5]), _sweep([2.0], [2.0])
    both = sw.stack([a, b])
    assert list(both["member"].values) == [0, 1, 2]
    assert sw.coordinate(both, "v0").tolist() == [0.1, 1.0, 2.0]
    assert both["peak_contact"].values[2].tolist() == b["peak_contact"].values[0].tolist()
    assert sw.stack([a]) is a
    assert sw.peak_window(both) == (0, 5)


def test_the_method_label_names_the_integrator_and_step() -> None:
    def with_method(method: dict) -> xr.Dataset:
        return xr.Dataset({"run_scene_json": ("member", [json.dumps({"method": method})])})

    assert sw.method_label(with_method({"integrator": "bm4", "dt_natural": 0.02})) == "bm4 dt=0.02 A/v0"
    assert (
        sw.method_label(with_method({"integrator": "gear4", "dt_natural": None, "dt": 1e-4}))
        == "gear4 dt=0.0001"
    )


def test_members_land_on_the_grid_of_their_sweep_coordinates() -> None:
    ds = _sweep([1.0, 0.1, 1.0], [1.5, 1.5, 2.0])
    (n, v0), (a, b) = sw.on_grid(ds, ("n", "v0"), np.array([10.0, 20.0, 30.0]), np.array([1.0, 2.0, 3.0]))
    assert n.tolist() == [1.5, 2.0] and v0.tolist() == [0.1, 1.0]
    np.testing.assert_array_equal(a, [[20.0, 10.0], [np.nan, 30.0]])  # (n = 2, v0 = 0.1): no member
    np.testing.assert_array_equal(b, [[2.0, 1.0], [np.nan, 3.0]])


def test_the_force_constant_and_mass_are_read_from_the_members_scenes() -> None:
    def with_scenes(*pm: tuple[float, float]) -> xr.Dataset:
        scenes = [json.dumps({"law": {"P": p}, "chain": {"mass": m}}) for p, m in pm]
        return xr.Dataset({"run_scene_json": ("member", scenes)})

    assert sw.force_constant_and_mass(with_scenes((10.0, 1.0), (10.0, 1.0))) == (10.0, 1.0)
    assert sw.force_constant_and_mass(xr.Dataset()) is None
    with pytest.raises(ValueError, match="must share P and m"):
        sw.force_constant_and_mass(with_scenes((10.0, 1.0), (20.0, 1.0)))


def test_a_runs_step_in_natural_units() -> None:
    scene = {
        "law": {"P": 10.0, "n": 1.5},
        "strikers": {"mass": 1.0, "velocity": 1.0},
        "method": {"integrator": "bm4"},
    }
    # A/v0 at P = 10, n = 3/2, m = v0 = 1: A = (5 m v0^2 / (4 P))^(2/5) = 0.125^(2/5) = 2^(-6/5)
    integrator, frac = sw.natural_step(scene, 1e-3)
    assert integrator == "bm4" and frac == pytest.approx(1e-3 / 2 ** (-1.2), rel=1e-12)
