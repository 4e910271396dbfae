"""A run's file, or a sweep's batch file, written by netCDF4 alone (pipeline.store.plain) is the
file xarray's writer makes of the same run or batch: same dims, variables, types, filters,
chunking, fill values and attributes, in the same order, and it reads back identical -- so a
process that simulates runs and stores them need not import xarray (and pandas, dask.array), and
the store reads either file the same way."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import netCDF4
import numpy as np
import pytest
import xarray as xr

from pipeline.engine.record import Recorded
from pipeline.engine.simulate import simulate_variables
from pipeline.scenes import model as m
from pipeline.store import netcdf as store
from pipeline.store import plain
from pipeline.workflow import batches

REPO = Path(__file__).resolve().parents[1]


def _scene(threshold: float = 1e-4, stop: float = 8.0) -> m.Scene:
    return m.Scene(
        name="plain",
        chain=m.Chain(grains=12),
        strikers=m.Strikers(count=2, gaps=(0.1,)),
        method=m.Method(integrator="verlet", dt_natural=0.01),
        stop=m.Stop(time=stop),
        record=m.Record(
            peaks=m.Peaks(contacts="chain", threshold=threshold),
            fields=(
                m.Field_(quantity="compression", at="chain", every=0.5),
                m.Field_(quantity="velocity", at="all", every=1.0),
            ),
            energy=m.Energy(every=0.25),
            profiles=m.Profiles(times=(1.0, 4.0)),
            final_state=True,
        ),
        tolerance=m.Tolerance(energy=1e-3),  # verlet at this step: ~1e-5 (the files are the point)
    )


def header(path: Path) -> dict[str, Any]:
    """Everything netCDF4 says about a file but the data: global attributes (in order, with
    types), dims and each variable's type, dims, storage, filters, endianness, fill value and
    attributes (in order)."""

    def attrs(obj: Any) -> list[tuple[str, str, str]]:
        out = []
        for k in obj.ncattrs():
            v = obj.getncattr(k)
            out.append((k, type(v).__name__, repr(v.tolist() if isinstance(v, np.ndarray) else v)))
        return out

    with netCDF4.Dataset(path) as nc:
        return {
            "attrs": attrs(nc),
            "dims": [(d.name, d.size, d.isunlimited()) for d in nc.dimensions.values()],
            "variables": [
                {
                    "name": name,
                    "dtype": str(var.dtype),
                    "dims": var.dimensions,
                    "chunking": var.chunking(),
                    "filters": var.filters(),
                    "endian": var.endian(),
                    "attrs": attrs(var),
                }
                for name, var in nc.variables.items()
            ],
        }


def _data(path: Path) -> dict[str, np.ndarray]:
    with netCDF4.Dataset(path) as nc:
        nc.set_auto_maskandscale(False)
        return {name: var[...] for name, var in nc.variables.items()}


@pytest.mark.parametrize("threshold", [1e-4, 0.999], ids=["peaks", "no peaks"])
def test_plain_file_is_the_xarray_file(tmp_path: Path, threshold: float) -> None:
    """One run's parts written both ways (no peak at all above a threshold of 0.999: an empty
    dim): identical headers, identical arrays bit for bit, identical datasets read back."""
    variables, attrs = simulate_variables(_scene(threshold))
    assert all(isinstance(v, Recorded) for v in variables.values())
    attrs = {**store.cf_attrs("plain"), **attrs, "flag": True, "list": [1, 2]}
    through_xarray = store.write_dataset(
        batches.Part(dict(variables), dict(attrs)).dataset(), tmp_path / "x.nc", "k" * 64
    )
    stored = store.write_variables(dict(variables), dict(attrs), tmp_path / "p.nc", "k" * 64)

    assert header(tmp_path / "p.nc") == header(tmp_path / "x.nc")
    a, b = _data(tmp_path / "p.nc"), _data(tmp_path / "x.nc")
    assert list(a) == list(b)
    for name in a:
        assert a[name].dtype == b[name].dtype and a[name].tobytes() == b[name].tobytes(), name
    read_p, read_x = (
        store.read_dataset(tmp_path / "p.nc", "k" * 64),
        store.read_dataset(tmp_path / "x.nc", "k" * 64),
    )
    assert read_p is not None and read_x is not None
    xr.testing.assert_identical(read_p, read_x)
    assert stored == dict(through_xarray.attrs)
    assert (threshold > 0.5) == (read_p.sizes["peak"] == 0)


def test_every_numeric_kind_is_written_as_xarray_writes_it(tmp_path: Path) -> None:
    """Beyond what a run records today: a scalar, float32, unsigned and 32-bit integers, a
    non-contiguous view, a 2-D array with an index on one dim only, and NaN."""
    view = np.arange(12.0).reshape(3, 4)[:, ::2]
    variables = {
        "x": Recorded(("x",), np.array([0.5, 1.5, 2.5]), {"units": "1", "long_name": "x"}),
        "field": Recorded(("x", "y"), view, {"long_name": "a view"}),
        "single": Recorded(("x",), np.array([1.0, np.nan, 3.0], np.float32), {}),
        "count": Recorded(("y",), np.array([1, 2], np.uint16), {}),
        "index": Recorded(("y",), np.array([-1, 7], np.int32), {}),
        "scalar": Recorded((), np.array(2.5), {"units": "s"}),
    }
    attrs = {"title": "kinds", "flag": True, "n": 3, "values": np.array([1.0, 2.0])}
    xr_vars = {n: v.to_xarray() for n, v in variables.items()}
    store.write_dataset(xr.Dataset(xr_vars, attrs=dict(attrs)), tmp_path / "x.nc", "k" * 64)
    store.write_variables(variables, dict(attrs), tmp_path / "p.nc", "k" * 64)
    assert header(tmp_path / "p.nc") == header(tmp_path / "x.nc")
    a, b = _data(tmp_path / "p.nc"), _data(tmp_path / "x.nc")
    assert all(a[n].tobytes() == b[n].tobytes() for n in a) and list(a) == list(b)
    read_p, read_x = (store.read_dataset(tmp_path / f, "k" * 64) for f in ("p.nc", "x.nc"))
    assert read_p is not None and read_x is not None
    xr.testing.assert_identical(read_p, read_x)


def test_strings_are_written_as_xarray_writes_them(tmp_path: Path) -> None:
    """Strings as a batch holds them (keys, titles, scene JSON): empty, non-ASCII, multi-line,
    long, a 2-D array and a scalar, written both ways: the same header, read back the same."""
    variables = {
        "word": Recorded(
            ("member",), np.array(["", "Δt = 1e-4 (Gear)", "a\nb", "x" * 5000]), {"long_name": "w"}
        ),
        "grid": Recorded(("member", "k"), np.array([["a", "bb"], ["", "ccc"], ["d", ""], ["é", "f"]]), {}),
        "one": Recorded((), np.array("scalar"), {}),
    }
    xr_vars = {n: v.to_xarray() for n, v in variables.items()}
    store.write_dataset(xr.Dataset(xr_vars, attrs={"title": "s"}), tmp_path / "x.nc")
    store.write_variables(variables, {"title": "s"}, tmp_path / "p.nc")
    assert header(tmp_path / "p.nc") == header(tmp_path / "x.nc")
    a, b = _data(tmp_path / "p.nc"), _data(tmp_path / "x.nc")
    assert list(a) == list(b) and all(np.asarray(a[n]).tolist() == np.asarray(b[n]).tolist() for n in a)
    read_p, read_x = (store.read_dataset(tmp_path / f) for f in ("p.nc", "x.nc"))
    assert read_p is not None and read_x is not None
    xr.testing.assert_identical(read_p, read_x)
    assert read_p["word"].values.tolist() == variables["word"].values.tolist()


def test_plain_write_refuses_what_it_cannot_write(tmp_path: Path) -> None:
    """Booleans, bytes, objects and xarray Variables go through xarray (write_variables does
    so); the plain writer refuses them rather than write another file."""
    for odd in (np.array([True, False]), np.array([b"a", b"b"]), np.array(["a", None], dtype=object)):
        with pytest.raises(TypeError, match="arrays of numbers or strings only"):
            plain.write(tmp_path / "s.nc", {"x": Recorded(("x",), odd, {})}, {})
    assert not plain.writable({"x": xr.Variable(("x",), np.arange(2.0))})
    assert plain.writable({"x": Recorded(("x",), np.arange(2.0), {})})
    assert plain.writable({"x": Recorded(("x",), np.array(["a", "b"]), {})})
    stored = store.write_variables({"x": xr.Variable(("x",), np.array(["a", "b"]))}, {}, tmp_path / "v.nc")
    ds = store.read_dataset(tmp_path / "v.nc")
    assert ds is not None and ds["x"].values.tolist() == ["a", "b"] and stored[store.COMPLETE_ATTR] == 1


@pytest.mark.parametrize("records", ["peaks", "no peaks", "fields"])
def test_a_batch_file_is_the_xarray_file(tmp_path: Path, records: str) -> None:
    """A sweep's batch as plain arrays (``batches.pack_part``: ragged peaks padded, per-member
    attributes as number and string columns, the member keys) written by netCDF4 alone is the
    file xarray writes of ``batches.pack``'s Dataset: the same header and bytes, read back the
    same, and each member unpacked from it as it was; a batch of members without a peak has an
    empty dim.  Members of different lengths (fields: their time grids differ) are joined by
    xarray and written through it."""
    cases = (
        ((0.999, 8.0), (0.999, 6.0)) if records == "no peaks" else ((1e-4, 8.0), (1e-4, 6.0), (0.999, 8.0))
    )
    scenes = [_scene(threshold=t, stop=s) for t, s in cases]
    if records != "fields":
        scenes = [s.model_copy(update={"record": m.Record(peaks=s.record.peaks)}) for s in scenes]
    members = []
    for i, scene in enumerate(scenes):
        variables, attrs = simulate_variables(scene)
        attrs = {**store.cf_attrs("batch"), **attrs, "title": f"member {i}", "sweep_coords": "{}"}
        attrs = store.prepare_in_place(variables, attrs)
        members.append(batches.Part(dict(variables), attrs))
    keys = [f"key{i}" for i in range(len(members))]
    part = batches.pack_part(members, keys)
    assert plain.writable(part.variables) == (records != "fields")  # fields: energy grids differ
    stored = store.write_variables(part.variables, dict(part.attrs), tmp_path / "p.nc")
    through_xarray = store.write_dataset(batches.pack(members, keys), tmp_path / "x.nc")
    assert header(tmp_path / "p.nc") == header(tmp_path / "x.nc")
    a, b = _data(tmp_path / "p.nc"), _data(tmp_path / "x.nc")
    assert list(a) == list(b)
    for name in a:
        assert a[name].dtype == b[name].dtype, name
        if a[name].dtype.kind == "O":  # variable-length strings
            assert a[name].tolist() == b[name].tolist(), name
        else:
            assert a[name].tobytes() == b[name].tobytes(), name
    read_p, read_x = (store.read_dataset(tmp_path / f) for f in ("p.nc", "x.nc"))
    assert read_p is not None and read_x is not None
    xr.testing.assert_identical(read_p, read_x)
    assert stored == dict(through_xarray.attrs)
    assert batches.keys_of(read_p) == keys
    if records != "fields":  # fields: the time grids joined, as xr.concat joins them
        for i, member in enumerate(members):
            xr.testing.assert_identical(batches.unpack(read_p, i), member.dataset())


ONE_RUN = """\
scenes:
  one:
    chain: {grains: 20}
    method: {integrator: verlet, dt_natural: 0.01}
    stop: {time: 5.0}
    tolerance: {energy: 1.0e-3}
    record: {peaks: {contacts: chain}, energy: {every: 0.5}}
"""
SWEEP = ONE_RUN.replace(
    "    record:", "    sweep: [{dim: m, path: chain.mass, values: [0.5, 1.0, 2.0]}]\n    record:"
)


@pytest.mark.parametrize("text", [ONE_RUN, SWEEP], ids=["one run", "sweep"])
def test_simulate_process_imports_no_xarray(tmp_path: Path, text: str) -> None:
    """``python -m pipeline simulate`` of a single run, or of a sweep whose members stack in
    numpy (the same time grids: the grain mass changes no step), computes and stores it without
    importing xarray, pandas or dask (most of such a process's time: docs/performance.md), and
    the file it writes is read back valid."""
    scene = tmp_path / "one.yaml"
    scene.write_text(text)
    code = (
        "import json, runpy, sys\n"
        "sys.argv = ['pipeline', '--data', sys.argv[1], 'simulate', sys.argv[2], '--force']\n"
        "try:\n    runpy.run_module('pipeline', run_name='__main__')\n"
        "except SystemExit as e:\n    assert not e.code, e.code\n"
        "print(json.dumps(sorted(m for m in ('xarray', 'pandas', 'dask') if m in sys.modules)))\n"
    )
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    done = subprocess.run(
        [sys.executable, "-c", code, str(tmp_path / "data"), str(scene)],
        capture_output=True,
        text=True,
        env=env,
        cwd=tmp_path,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout.strip().splitlines()[-1]) == []
    written = sorted((tmp_path / "data" / "raw").rglob("*.nc"))
    assert len(written) == 1 and str(written[0]) in done.stdout
    stored = store.read_dataset(written[0])
    assert stored is not None
    if text is SWEEP:
        assert stored.sizes["member"] == 3 and len(batches.keys_of(stored)) == 3


@pytest.mark.parametrize("when", ["defining", "writing"])
def test_interrupt_inside_the_plain_write_leaves_the_previous_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, when: str
) -> None:
    """Ctrl-C after the new file was created, its first variable defined (or, every variable
    defined, its first data written): nothing of it is left, and the run stored there before
    reads back as it was."""
    variables, attrs = simulate_variables(_scene())
    path = tmp_path / "run.nc"
    store.write_variables(dict(variables), dict(attrs), path, "k" * 64)
    before = path.read_bytes()
    real, calls = plain._variable, []

    class Interrupting:
        def __init__(self, out: Any) -> None:
            self.out = out

        def __setitem__(self, key: Any, data: Any) -> None:
            self.out[key] = data
            raise KeyboardInterrupt

    def interrupted(nc: Any, name: str, var: Any) -> Any:
        calls.append(name)
        out = real(nc, name, var)
        if when == "defining":
            raise KeyboardInterrupt
        return Interrupting(out)

    monkeypatch.setattr(plain, "_variable", interrupted)
    with pytest.raises(KeyboardInterrupt):
        store.write_variables(dict(variables), dict(attrs), path, "k" * 64)
    assert calls and path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.nc"]
    assert store.read_dataset(path, "k" * 64) is not None
