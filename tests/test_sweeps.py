"""Combined sweep datasets: matching members, stacking sweeps, the peak window, the method label."""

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
