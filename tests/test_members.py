"""A group's raw dataset has one shape whether it holds one run or a sweep
(``pipeline.store.members``), and one run comes back out of it unchanged."""

from __future__ import annotations

import json

import numpy as np
import xarray as xr

from pipeline.store import members
from pipeline.workflow import batches
from pipeline.workflow.combine import one_run, stacked


def _run(k: int, peaks: int) -> xr.Dataset:
    """A run's own dataset as the engine writes it: an indexed field, ragged peaks, attributes
    per run (scene, step, drift) and shared ones (provenance)."""
    contact = np.arange(5, dtype=np.int32)
    return xr.Dataset(
        {
            "compression": (("time", "contact"), np.full((3, 5), float(k)), {"units": "grain diameters"}),
            "peak_contact": (("peak",), np.arange(peaks, dtype=np.int32)),
        },
        coords={"time": ("time", [0.0, 0.5, 1.0]), "contact": ("contact", contact)},
        attrs={
            "scene_json": json.dumps({"strikers": {"count": k}}),
            "dt": 1e-3 * k,
            "energy_rel_drift": 1e-12 * k,
            "integrator": "bm4",
            "code_commit": "abc",
            "content_sha256": f"digest{k}",
        },
    )


def test_a_single_run_is_a_sweep_of_one() -> None:
    ds = one_run(_run(2, 4))
    assert members.count(ds) == 1
    assert ds["compression"].dims == ("member", "time", "contact")
    assert ds["contact"].dims == ("contact",)  # what every run shares stays unstacked
    assert members.scene(ds) == {"strikers": {"count": 2}}
    assert list(members.values(ds, "dt")) == [2e-3]
    assert "scene_json" not in ds.attrs and "dt" not in ds.attrs  # each only along member
    assert ds.attrs["integrator"] == "bm4"  # what the runs share stays
    assert "code_commit" not in ds.attrs and "content_sha256" not in ds.attrs  # what is about the file goes


def test_a_run_comes_back_as_it_was_written() -> None:
    raw = _run(3, 4)
    back = members.run(one_run(raw))
    assert "member" not in back.dims
    for name in raw.variables:
        xr.testing.assert_identical(back[name].variable, raw[name].variable)
    want = {k: v for k, v in raw.attrs.items() if k not in ("scene_json", "content_sha256", "code_commit")}
    assert {k: back.attrs[k] for k in want} == want  # the scene is read by members.scene only
    assert "scene_json" not in back.attrs


def test_a_swept_member_reads_like_a_single_run() -> None:
    """Member 1 of a two-run sweep (its peaks padded to the longer run's) and the same run alone
    give the same scene, attributes and (NaN padding aside) the same values."""
    a, b = _run(1, 6), _run(2, 4)
    sweep = stacked([batches.pack([a, b], ["ka", "kb"])], {"k": [1, 2]})
    alone = one_run(b)
    assert members.scene(sweep, 1) == members.scene(alone)
    one, two = members.run(sweep, 1), members.run(alone)
    assert (
        one.attrs["dt"] == two.attrs["dt"] and one.attrs["energy_rel_drift"] == two.attrs["energy_rel_drift"]
    )
    np.testing.assert_array_equal(one["compression"].values, two["compression"].values)
    peaks = one["peak_contact"].values
    np.testing.assert_array_equal(peaks[np.isfinite(peaks)], two["peak_contact"].values)
    assert float(one["k"]) == 2.0


def test_a_run_that_records_nothing_is_still_one_member() -> None:
    """A scene may record no field and no peak: its group still has one member, with its scene
    and step (what a sweep of such runs has too)."""
    raw = xr.Dataset(attrs=_run(1, 0).attrs)
    ds = one_run(raw)
    assert members.count(ds) == 1 and members.scene(ds) == {"strikers": {"count": 1}}
    sweep = stacked([batches.pack([raw, xr.Dataset(attrs=_run(2, 0).attrs)], ["a", "b"])], {})
    assert members.count(sweep) == 2 and list(members.values(sweep, "dt")) == [1e-3, 2e-3]
