"""Tests of pipeline.store.netcdf (atomic, self-checking netCDF cache) and pipeline.store.provenance."""

from __future__ import annotations

import json
import logging
import os
import re
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import xarray as xr
from git_repo import git

from pipeline.scenes.model import Scene
from pipeline.store import netcdf as store
from pipeline.store import provenance

REPO_ROOT = Path(__file__).resolve().parents[1]
MARKER = np.arange(64, dtype="<i8") + 0x0123456789ABCDEF


def make_ds(seed: int = 0) -> xr.Dataset:
    """A small synthetic result: compression on (time, contact), energy on time, a marker."""
    rng = np.random.default_rng(seed)
    time = np.linspace(0.0, 10.0, 41)
    contact = np.arange(-1, 15)
    ds = xr.Dataset(
        {
            "compression": (
                ("time", "contact"),
                rng.random((time.size, contact.size)),
                {"units": "1", "long_name": "overlap of neighbouring grains / A"},
            ),
            "energy": (
                ("time",),
                1.0 + 1e-9 * rng.standard_normal(time.size),
                {"units": "P A^(n+1)", "long_name": "total energy"},
            ),
            "peak_value": (
                ("contact",),
                np.where(contact < 3, np.nan, rng.random(contact.size)).astype("f4"),
                {"units": "1", "long_name": "peak compression", "refined": True},
            ),
            "peak_count": (
                ("contact",),
                rng.integers(0, 5, contact.size).astype("i4"),
                {"units": "1", "long_name": "number of peaks"},
            ),
            "reached": (("contact",), contact % 2 == 0, {"long_name": "front reached contact"}),
            "marker": (("marker_index",), MARKER.copy(), {"long_name": "byte pattern for tests"}),
            "total_momentum": ((), 1.25, {"units": "m v0", "long_name": "total momentum"}),
        },
        coords={
            "time": ("time", time, {"units": "A/v0", "long_name": "time"}),
            "contact": ("contact", contact, {"long_name": "contact index (0: impact point)"}),
            "contact_label": ("contact", [f"c{c}" for c in contact], {"long_name": "label"}),
        },
    )
    return ds


def scene_json(**changes: Any) -> dict:
    """A resolved scene (what the pipeline hashes)."""
    spec: dict[str, Any] = {
        "name": "two-strikers",
        "chain": {"grains": 40},
        "strikers": {"count": 2, "gaps": [0.25]},
        "method": {"integrator": "bm4", "dt_natural": 0.01},
        "stop": {"time": 50.0},
        "record": {"peaks": {"contacts": "chain"}, "energy": {"every": 0.5}},
    }
    spec.update(changes)
    return Scene.model_validate(spec).model_dump(mode="json")


def temp_files(directory: Path) -> list[Path]:
    return sorted(directory.glob(".*.tmp*"))


def assert_same_data(a: xr.Dataset, b: xr.Dataset) -> None:
    assert sorted(a.variables) == sorted(b.variables)
    for name in a.variables:
        va, vb = a.variables[name], b.variables[name]
        assert va.dims == vb.dims, name
        if va.dtype.kind in "OU":
            assert list(np.asarray(va.values).ravel()) == list(np.asarray(vb.values).ravel()), name
        else:
            assert va.dtype == vb.dtype, name
            np.testing.assert_array_equal(va.values, vb.values, err_msg=name)


# --------------------------------------------------------------------------- round trip


def test_round_trip_data_and_attributes(tmp_path: Path) -> None:
    ds = make_ds()
    scene = scene_json()
    ds.attrs = {
        **store.cf_attrs("compression at the contacts", comment="synthetic"),
        **store.provenance_attrs(
            scene,
            REPO_ROOT,
            integrator="bm4",
            dt=0.01,
            wall_time_s=1.5,
            energy_rel_error=3e-12,
            converged=True,
            options={"a": [1, 2]},
            unset=None,
        ),
    }
    path = tmp_path / "sim" / "fig2" / "run.nc"
    store.write_dataset(ds, path)
    assert "content_sha256" not in ds.attrs  # the input is not modified
    back = store.read_dataset(path)
    assert back is not None

    assert_same_data(ds, back)
    for name in ds.variables:  # variable attributes, bool made int8
        want = {k: (int(v) if isinstance(v, bool) else v) for k, v in ds.variables[name].attrs.items()}
        assert back.variables[name].attrs == want, name

    a = back.attrs
    assert a["Conventions"] == "CF-1.10"
    assert a["title"] == "compression at the contacts"
    assert a["institution"] == "granular-multisoliton replication pipeline"
    assert re.fullmatch(r"granular-multisoliton \S+", a["source"])
    assert re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ created", a["history"])
    assert "Phys. Rev. E 67, 066607 (2003)" in a["references"]
    assert a["comment"] == "synthetic"
    assert store.scene_from_attrs(back) == scene
    assert json.loads(a["packages"]) == provenance.package_versions()
    assert a["code_commit"] == provenance.code_version(REPO_ROOT)["commit"]
    assert a["code_dirty"] in (0, 1)
    assert a["integrator"] == "bm4" and a["dt"] == 0.01 and a["wall_time_s"] == 1.5
    assert a["energy_rel_error"] == 3e-12
    assert a["converged"] == 1 and a["converged"].dtype == np.int8
    assert json.loads(a["options"]) == {"a": [1, 2]}
    assert "unset" not in a
    assert a["pipeline_complete"] == 1
    assert a["content_sha256"] == store.content_sha256(ds)

    # fully loaded and closed: the file can be removed and the data still used
    path.unlink()
    assert float(back["compression"].sum()) == pytest.approx(float(ds["compression"].sum()))


def test_float_variables_are_compressed(tmp_path: Path) -> None:
    path = tmp_path / "c.nc"
    store.write_dataset(make_ds(), path)
    with xr.open_dataset(path, engine="netcdf4") as raw:
        assert raw["compression"].encoding.get("zlib") is True
        assert raw["peak_value"].encoding.get("zlib") is True
        assert not raw["peak_count"].encoding.get("zlib")


def test_attrs_safe_conversions() -> None:
    out = store.attrs_safe(
        {
            "flag": True,
            "npflag": np.bool_(False),
            "d": {"b": 1, "a": [1.5, None]},
            "t": (1, 2),
            "p": Path("/x/y"),
            "arr": np.array([1.0, 2.0]),
            "barr": np.array([True, False]),
            "none": None,
            "s": "text",
            "i": 3,
            "big": 2**70,
        }
    )
    assert out["flag"] == 1 and out["flag"].dtype == np.int8
    assert out["npflag"] == 0 and out["npflag"].dtype == np.int8
    assert json.loads(out["d"]) == {"a": [1.5, None], "b": 1}
    assert json.loads(out["t"]) == [1, 2]
    assert out["p"] == "/x/y"
    np.testing.assert_array_equal(out["arr"], [1.0, 2.0])
    assert out["barr"].dtype == np.int8
    assert "none" not in out
    assert out["s"] == "text" and out["i"] == 3 and out["big"] == str(2**70)
    with pytest.raises(TypeError, match="attribute 'obj'"):
        store.attrs_safe({"obj": object()})


def test_content_sha256_sensitive_to_values_names_and_dtypes() -> None:
    base = store.content_sha256(make_ds())
    assert store.content_sha256(make_ds()) == base
    assert store.content_sha256(make_ds(seed=1)) != base
    changed = make_ds()
    changed["energy"].values[3] += 1e-15
    assert store.content_sha256(changed) != base
    assert store.content_sha256(make_ds().rename({"energy": "energy2"})) != base
    assert store.content_sha256(make_ds().assign(peak_count=lambda d: d.peak_count.astype("i8"))) != base
    attrs_only = make_ds()
    attrs_only.attrs["note"] = "attributes are not content"
    assert store.content_sha256(attrs_only) == base


def test_datetime_variables_refused(tmp_path: Path) -> None:
    ds = xr.Dataset({"t": ("x", np.array(["2020-01-01"], dtype="datetime64[ns]"))})
    with pytest.raises(TypeError, match="floats"):
        store.write_dataset(ds, tmp_path / "t.nc")
    assert list(tmp_path.iterdir()) == []


# --------------------------------------------------------------------------- atomic write


def _half_write_then(exc: BaseException):
    """A replacement for store._write_netcdf that leaves half a file behind and raises."""
    real = store._write_netcdf

    def broken(ds: xr.Dataset, path: Path) -> None:
        real(ds, path)
        size = path.stat().st_size
        with path.open("r+b") as fh:
            fh.truncate(size // 2)
        assert path.exists() and path.name.startswith(".") and ".tmp" in path.name
        raise exc

    return broken


@pytest.mark.parametrize(
    "exc",
    [RuntimeError("disk on fire"), OSError(28, "No space left"), KeyboardInterrupt()],
    ids=["runtime", "oserror", "interrupt"],
)
def test_interrupted_write_leaves_nothing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, exc: BaseException
) -> None:
    path = tmp_path / "run.nc"
    monkeypatch.setattr(store, "_write_netcdf", _half_write_then(exc))
    with pytest.raises(type(exc)):
        store.write_dataset(make_ds(), path)
    assert not path.exists()
    assert temp_files(tmp_path) == []
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("exc", [RuntimeError("boom"), KeyboardInterrupt()], ids=["runtime", "interrupt"])
def test_interrupted_write_keeps_previous_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, exc: BaseException
) -> None:
    path = tmp_path / "run.nc"
    store.write_dataset(make_ds(seed=0), path)
    before = path.read_bytes()
    monkeypatch.setattr(store, "_write_netcdf", _half_write_then(exc))
    with pytest.raises(type(exc)):
        store.write_dataset(make_ds(seed=1), path)
    assert path.read_bytes() == before
    assert temp_files(tmp_path) == []
    back = store.read_dataset(path)
    assert back is not None
    assert_same_data(make_ds(seed=0), back)


def test_interrupt_inside_xarray_write(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The interrupt comes from inside xarray's write (Dataset.dump_to_store), after the file
    was created and part of the data written."""
    real = xr.Dataset.dump_to_store

    def broken(self: xr.Dataset, store: Any, **kwargs: Any) -> None:
        real(self.isel(time=slice(0, 2)), store, **kwargs)
        raise KeyboardInterrupt

    path = tmp_path / "run.nc"
    monkeypatch.setattr(xr.Dataset, "dump_to_store", broken)
    with pytest.raises(KeyboardInterrupt):
        store.write_dataset(make_ds(), path)
    assert list(tmp_path.iterdir()) == []


def test_failed_fsync_cleans_up(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def no_fsync(fd: int) -> None:
        raise OSError(5, "I/O error")

    monkeypatch.setattr(os, "fsync", no_fsync)
    with pytest.raises(OSError):
        store.write_dataset(make_ds(), tmp_path / "run.nc")
    assert list(tmp_path.iterdir()) == []


# --------------------------------------------------------------------------- bad files


def _truncate(path: Path) -> None:
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


def _flip_marker(path: Path) -> None:
    """Flip bytes inside the (uncompressed) marker variable's data."""
    data = bytearray(path.read_bytes())
    at = data.find(MARKER.tobytes())
    assert at > 0, "marker bytes not found in file"
    for i in range(at + 100, at + 108):
        data[i] ^= 0xFF
    path.write_bytes(bytes(data))


def _flip_middle(path: Path) -> None:
    data = bytearray(path.read_bytes())
    mid = len(data) // 2
    for i in range(mid, mid + 64):
        data[i] ^= 0x5A
    path.write_bytes(bytes(data))


def _garbage(path: Path) -> None:
    path.write_bytes(os.urandom(2048))


def _empty(path: Path) -> None:
    path.write_bytes(b"")


def _not_from_pipeline(path: Path) -> None:
    ds = make_ds()
    del ds["peak_value"].attrs["refined"]  # a bool attribute: plain to_netcdf cannot store it
    ds.to_netcdf(path, engine="netcdf4")


def _wrong_digest(path: Path) -> None:
    import netCDF4

    with netCDF4.Dataset(path, "a") as nc:
        nc.variables["peak_count"][0] = 99


CORRUPTIONS = [_truncate, _flip_marker, _flip_middle, _garbage, _empty, _not_from_pipeline, _wrong_digest]


@pytest.mark.parametrize("corrupt", CORRUPTIONS, ids=lambda f: f.__name__.lstrip("_"))
def test_bad_file_reads_as_none_and_is_recomputed(
    tmp_path: Path, corrupt: Any, caplog: pytest.LogCaptureFixture
) -> None:
    path = tmp_path / "run.nc"
    store.write_dataset(make_ds(), path)
    corrupt(path)
    with caplog.at_level(logging.WARNING, logger="pipeline.store.netcdf"):
        assert store.read_dataset(path) is None
    assert any(str(path) in r.getMessage() for r in caplog.records)

    calls: list[int] = []

    def compute() -> xr.Dataset:
        calls.append(1)
        return make_ds()

    ds, hit = store.cached(path, compute)
    assert (hit, len(calls)) == (False, 1)
    assert_same_data(make_ds(), ds)
    assert store.read_dataset(path) is not None  # replaced by a valid file
    assert store.cached(path, compute)[1] is True and len(calls) == 1


def test_missing_file_reads_as_none(tmp_path: Path, caplog: pytest.LogCaptureFixture) -> None:
    path = tmp_path / "nothing.nc"
    with caplog.at_level(logging.WARNING, logger="pipeline.store.netcdf"):
        assert store.read_dataset(path) is None
    assert any(str(path) in r.getMessage() and "no such file" in r.getMessage() for r in caplog.records)


# --------------------------------------------------------------------------- cached


def test_cached_miss_hit_force(tmp_path: Path) -> None:
    path = tmp_path / "a" / "b" / "run.nc"
    calls: list[int] = []

    def compute() -> xr.Dataset:
        calls.append(1)
        return make_ds(seed=len(calls))

    ds1, hit1 = store.cached(path, compute)
    assert (hit1, len(calls)) == (False, 1)
    assert ds1.attrs["pipeline_complete"] == 1 and ds1.attrs["content_sha256"]

    ds2, hit2 = store.cached(path, compute)
    assert (hit2, len(calls)) == (True, 1)
    assert_same_data(ds1, ds2)
    assert ds2.attrs["content_sha256"] == ds1.attrs["content_sha256"]

    ds3, hit3 = store.cached(path, compute, force=True)
    assert (hit3, len(calls)) == (False, 2)
    assert ds3.attrs["content_sha256"] != ds1.attrs["content_sha256"]
    ds4, hit4 = store.cached(path, compute)
    assert hit4 is True
    assert_same_data(ds3, ds4)
    assert temp_files(path.parent) == []


def test_cached_compute_failure_writes_nothing(tmp_path: Path) -> None:
    path = tmp_path / "run.nc"

    def compute() -> xr.Dataset:
        raise ValueError("energy drift too large")

    with pytest.raises(ValueError):
        store.cached(path, compute)
    assert list(tmp_path.iterdir()) == []


def test_rewrite_of_read_dataset_is_valid(tmp_path: Path) -> None:
    """A dataset read back (with its encodings and stored attrs) can be written again."""
    first = tmp_path / "one.nc"
    store.write_dataset(make_ds(), first)
    back = store.read_dataset(first)
    assert back is not None
    second = tmp_path / "two.nc"
    store.write_dataset(back, second)
    again = store.read_dataset(second)
    assert again is not None
    assert again.attrs["content_sha256"] == back.attrs["content_sha256"]


# --------------------------------------------------------------------------- keys and paths


def _leaves(obj: Any, prefix: tuple = ()) -> list[tuple]:
    if isinstance(obj, dict):
        return [p for k, v in obj.items() for p in _leaves(v, prefix + (k,))]
    if isinstance(obj, list) and obj:
        return [p for i, v in enumerate(obj) for p in _leaves(v, prefix + (i,))]
    return [prefix]


def _perturbed(obj: Any, where: tuple) -> Any:
    obj = json.loads(json.dumps(obj))
    parent = obj
    for k in where[:-1]:
        parent = parent[k]
    value = parent[where[-1]]
    if isinstance(value, bool):
        new: Any = not value
    elif isinstance(value, (int, float)):
        new = value * 1.0000000001 + 1e-300 if isinstance(value, float) else value + 1
    elif isinstance(value, str):
        new = value + "x"
    elif value is None:
        new = 1
    elif isinstance(value, list):
        new = [0.5]
    else:
        new = {"x": 1}
    parent[where[-1]] = new
    return obj


def _reversed_keys(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {k: _reversed_keys(obj[k]) for k in reversed(list(obj))}
    if isinstance(obj, list):
        return [_reversed_keys(v) for v in obj]
    return obj


def test_scene_hash_changes_with_every_field_and_code() -> None:
    scene = scene_json()
    base = store.scene_hash(scene, "c0de")
    assert re.fullmatch(r"[0-9a-f]{64}", base)
    leaves = _leaves(scene)
    assert len(leaves) > 20
    hashes = {store.scene_hash(_perturbed(scene, leaf), "c0de") for leaf in leaves}
    assert base not in hashes and len(hashes) == len(leaves)
    assert store.scene_hash(scene, "c0df") != base
    assert store.scene_hash(scene_json(name="other"), "c0de") != base
    assert store.scene_hash(scene_json(chain={"grains": 41}), "c0de") != base


def test_scene_hash_stable_under_key_order_and_copies() -> None:
    scene = scene_json()
    base = store.scene_hash(scene, "abc")
    assert store.scene_hash(_reversed_keys(scene), "abc") == base
    assert store.scene_hash(json.loads(json.dumps(scene)), "abc") == base
    assert store.scene_hash(scene_json(), "abc") == base
    assert list(_reversed_keys(scene)) != list(scene)


def test_canonical_json_format() -> None:
    assert store.canonical_json({"b": 0.1, "a": [1, 2.0, True]}) == '{"a":[1,2.0,true],"b":0.1}'
    with pytest.raises(ValueError):
        store.canonical_json({"x": float("nan")})


def test_dataset_path_format() -> None:
    key = "0123456789abcdef" * 4
    path = store.dataset_path(Path("/data"), "simulate", "fig3", "n=1.5 v0/2 (a)", key)
    assert path == Path("/data/simulate/fig3/n=1.5_v0_2__a_-0123456789ab.nc")
    assert store.dataset_path(Path("r"), "s", "c", "Ok_name-1.0", key).name == "Ok_name-1.0-0123456789ab.nc"
    with pytest.raises(ValueError):
        store.dataset_path(Path("r"), "s", "c", "x", "abc")


# --------------------------------------------------------------------------- provenance


def test_package_versions_keys() -> None:
    versions = provenance.package_versions()
    assert set(versions) == {
        "python",
        "numpy",
        "scipy",
        "numba",
        "xarray",
        "netCDF4",
        "matplotlib",
        "pydantic",
        "pyyaml",
    }
    assert versions["numpy"] == np.__version__
    assert versions["python"] == ".".join(map(str, sys.version_info[:3]))
    assert all(isinstance(v, str) and v for v in versions.values())


def test_code_version_clean_dirty_and_data(tmp_path: Path) -> None:
    repo = tmp_path / "repo"
    (repo / "data").mkdir(parents=True)
    (repo / "code.py").write_text("A = 1\n")
    (repo / "data" / "table.csv").write_text("1\n")
    git(repo, "init", "-q")
    git(repo, "add", ".")
    git(repo, "commit", "-q", "-m", "init")

    clean = provenance.code_version(repo)
    assert re.fullmatch(r"[0-9a-f]{40}", clean["commit"]) and clean["dirty"] is False

    (repo / "untracked.py").write_text("")
    (repo / "data" / "table.csv").write_text("2\n")  # tracked, but under data/
    assert provenance.code_version(repo)["dirty"] is False
    assert provenance.code_version(repo / "data")["dirty"] is False

    (repo / "code.py").write_text("A = 2\n")
    assert provenance.code_version(repo) == {"commit": clean["commit"], "dirty": True}


def test_code_version_withoutgit(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    assert provenance.code_version(tmp_path)["commit"] == "unknown"
    monkeypatch.setenv("PATH", str(tmp_path))  # no git executable at all
    assert provenance.code_version(REPO_ROOT) == {"commit": "unknown", "dirty": True}


def test_project_version_matches_pyproject() -> None:
    text = (REPO_ROOT / "pyproject.toml").read_text()
    match = re.search(r'^version\s*=\s*"([^"]+)"', text, re.MULTILINE)
    assert match and provenance.project_version() == match.group(1)
