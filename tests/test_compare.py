"""pipeline.store.compare and `python -m pipeline compare`: derived datasets of two data folders
compared variable by variable."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from pipeline.cli import main
from pipeline.store import netcdf
from pipeline.store.compare import compare_datasets, compare_stores


def _store(root: Path, x: np.ndarray, **attrs: object) -> Path:
    ds = xr.Dataset(
        {"c0_prime": ("gap", x), "label": ("gap", ["a", "b", "c"])}, attrs={"history": "now", **attrs}
    )
    ds["c0_prime"].attrs["units"] = "1"
    netcdf.write_dataset(ds, root / "derived" / "figx" / "figx-abc.nc")
    return root


def test_identical_stores_compare_clean(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    a = _store(tmp_path / "a", np.array([0.1, np.nan, 0.3]))
    b = _store(tmp_path / "b", np.array([0.1, np.nan, 0.3]), history="later")  # volatile attr
    (r,) = compare_stores(a, b)
    assert r.identical == r.common == 2 and r.largest == 0 and not r.attrs
    assert main(["compare", str(a), str(b)]) == 0
    assert "largest difference over all: 0" in capsys.readouterr().out


def test_differences_are_found(tmp_path: Path) -> None:
    before = xr.Dataset({"v": ("i", [1.0, 2.0, np.nan]), "w": ("i", [1, 2, 3])}, attrs={"tol": 1})
    after = xr.Dataset({"v": ("i", [1.0, 2.5, 3.0]), "z": ("i", [1, 2, 3])}, attrs={"tol": 2})
    after["v"].attrs["units"] = "s"
    r = compare_datasets("f", before, after)
    assert r.largest == 0.5 and r.largest_at == "v"
    assert r.mismatched == ["v"]  # the NaN pattern differs
    assert r.only_before == ["w"] and r.only_after == ["z"] and r.attrs == ["tol"]
    assert r.variable_attrs == ["v"]


def test_cli_fails_on_a_difference_and_a_missing_side(tmp_path: Path) -> None:
    a = _store(tmp_path / "a", np.array([0.1, 0.2, 0.3]))
    b = _store(tmp_path / "b", np.array([0.1, 0.2, 0.3 + 1e-12]))
    assert main(["compare", str(a), str(b)]) == 1
    assert main(["compare", str(a), str(b), "--atol", "1e-11"]) == 0
    assert main(["compare", str(a), str(tmp_path / "empty")]) == 2  # no data folder: bad input
    (tmp_path / "bare" / "derived").mkdir(parents=True)
    assert main(["compare", str(a), str(tmp_path / "bare")]) == 1  # a data folder without a's figures
    # one figure named: only it is compared (a folder that regenerated one figure)
    other = tmp_path / "other" / "derived" / "figy"
    other.mkdir(parents=True)
    shutil.copytree(b / "derived" / "figx", tmp_path / "other" / "derived" / "figx")
    assert main(["compare", str(b), str(tmp_path / "other")]) == 1  # figy: nothing valid either side
    assert main(["compare", str(b), str(tmp_path / "other"), "figx"]) == 0
    assert main(["compare", str(a), str(tmp_path / "other"), "figx"]) == 1
    assert main(["compare", str(a), str(tmp_path / "other"), "7"]) == 2  # no such figure: bad input
    for atol in ("nan", "-1", "inf"):
        with pytest.raises(SystemExit) as exit_:
            main(["compare", str(a), str(a), "--atol", atol])
        assert exit_.value.code == 2


def test_relative_differences_per_variable_and_wall_clock_left_out() -> None:
    before = xr.Dataset(
        {
            "c": ("i", [1.0, -2.0, 0.0, np.nan]),
            "t": ("i", [0.5, 0.6, 0.7, 0.8]),
            "wall": ("i", [1.0, 2.0, 3.0, 4.0]),
        }
    )
    after = before.copy(deep=True)
    after["c"].values[1] = -2.0 * (1 + 3e-13)
    after["t"].values[:] = [0.5, 0.6, 0.7, 0.9]
    for ds in (before, after):
        ds["t"].attrs["units"] = "time units"  # the engine's time: compared
        ds["wall"].attrs["units"] = "s"  # a stopwatch: not compared
    after["wall"].values[:] *= 3
    r = compare_datasets("f", before, after)
    assert r.relative["c"] == pytest.approx(3e-13, rel=1e-3)  # 0 == 0 and NaN == NaN add nothing
    assert r.relative["t"] == pytest.approx(0.1 / 0.9)
    assert "wall" not in r.relative and r.wall_clock == ["wall"]
    assert r.largest == 8.0, "the absolute difference (the command's --atol) still sees every variable"


def test_the_machine_is_left_out_of_a_comparison(tmp_path: Path) -> None:
    from pipeline.store.provenance import MACHINE_ATTRS

    a = _store(tmp_path / "a", np.array([0.1, 0.2, 0.3]), **{k: "this CPU" for k in MACHINE_ATTRS})
    b = _store(tmp_path / "b", np.array([0.1, 0.2, 0.3]), **{k: "another CPU" for k in MACHINE_ATTRS})
    (r,) = compare_stores(a, b)
    assert not r.attrs
