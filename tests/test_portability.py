"""portability_checks/run.py (``nox -s portability``): which CPUs it emulates on which machine, and
how it judges the runs (one tolerance, identical verdicts)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from pipeline.store import netcdf
from portability_checks import run as pc

AVX2 = {"SSE42": True, "AVX": True, "AVX2": True, "FMA3": True, "AVX512_SKX": False}
AVX512 = {**AVX2, "AVX512_SKX": True}


def _names(found: list[pc.Configuration]) -> list[str]:
    return [c.name for c in found]


def test_an_avx2_cpu_emulates_sse_and_avx2_kernels_and_says_why_not_avx512() -> None:
    found, skipped = pc.configurations("x86_64", AVX2, ["X86_V3"], "numpy Zen, scipy Zen")
    assert _names(found) == [
        "default",
        "openblas-Nehalem",
        "openblas-Haswell",
        "numba-generic",
        "numpy-baseline",
    ]
    assert found[0].env == {}
    assert found[1].env == {"OPENBLAS_CORETYPE": "Nehalem"}
    assert found[3].env["NUMBA_CPU_NAME"] == "generic" and "NUMBA_CACHE_DIR" in found[3].env
    assert found[4].env == {"NPY_DISABLE_CPU_FEATURES": "X86_V3"}
    assert skipped == ["openblas-SkylakeX: skipped: this CPU lacks AVX512_SKX"]


def test_an_avx512_cpu_adds_skylakex_and_switches_off_every_dispatch_group() -> None:
    groups = ["X86_V3", "X86_V4", "AVX512_ICL"]
    found, skipped = pc.configurations("x86_64", AVX512, groups, "numpy Cooperlake, scipy Cooperlake")
    assert "openblas-SkylakeX" in _names(found) and not skipped
    found, skipped = pc.configurations("x86_64", AVX512, groups, "numpy SkylakeX, scipy SkylakeX")
    assert "openblas-SkylakeX" not in _names(found)
    assert skipped == ["openblas-SkylakeX: skipped: the kernel OpenBLAS already runs here (the default run)"]
    assert found[-1].env == {"NPY_DISABLE_CPU_FEATURES": "X86_V3 X86_V4 AVX512_ICL"}


def test_the_kernel_openblas_already_runs_is_the_default_run() -> None:
    found, skipped = pc.configurations("x86_64", AVX2, ["X86_V3"], "numpy Haswell, scipy Haswell")
    assert "openblas-Haswell" not in _names(found) and "openblas-Nehalem" in _names(found)
    assert "openblas-Haswell: skipped: the kernel OpenBLAS already runs here (the default run)" in skipped


def test_other_machines_skip_what_they_cannot_run_and_say_why() -> None:
    found, skipped = pc.configurations("arm64", {}, ["ASIMDHP"], "numpy other, scipy neoversen1")
    assert _names(found) == ["default", "numba-generic", "numpy-baseline"]
    assert "skipped on arm64" in skipped[0] and "x86" in skipped[0]
    found, skipped = pc.configurations("x86_64", AVX2, [], "numpy other, scipy other")
    assert _names(found) == ["default", "numba-generic"]
    assert any("not a bundled OpenBLAS" in s for s in skipped)
    assert any("numpy dispatches nothing" in s for s in skipped)


def test_this_machine_has_a_default_and_a_generic_numba() -> None:
    found, _ = pc.this_machine()
    assert _names(found)[0] == "default" and "numba-generic" in _names(found)


def _write(work: Path, name: str, values: list[float], status: str, wall: float = 1.0) -> pc.Run:
    run = pc.Run(pc.Configuration(name))
    walls = [wall, wall if wall == 1.0 else np.nan]  # a stopwatch may even read NaN on one run
    ds = xr.Dataset({"c0": ("i", np.array(values)), "n": ("i", [1, 2]), "wall_time_s": ("i", walls)})
    ds["wall_time_s"].attrs["units"] = "s"
    netcdf.write_dataset(ds, run.data / "derived" / "figx" / "figx-abc.nc")
    run.out.mkdir(parents=True)
    claims = {"claims": [{"id": "figx-a", "status": "pass"}, {"id": "figx-b", "status": status}]}
    (run.out / "claims.json").write_text(json.dumps(claims), encoding="utf-8")
    return run


@pytest.fixture
def work(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.setattr(pc, "WORK", tmp_path)
    return tmp_path


def test_rounding_passes_and_wall_clocks_may_differ(work: Path, capsys: pytest.CaptureFixture[str]) -> None:
    runs = [
        _write(work, "default", [1.0, 2.0], "pass"),
        _write(work, "b", [1.0, 2.0 * (1 + 4e-16)], "pass", 9.0),
    ]
    assert pc.report(runs, []) == 0
    out = capsys.readouterr().out
    (line,) = [x for x in out.splitlines() if x.startswith("figx/c0 ")]
    assert "4.44e-16  (b)" in line and "OVER" not in line, "two ulps of 2: rounding, within the tolerance"
    assert [x for x in out.splitlines() if x.startswith("figx/n ") and "identical" in x], "a count: exactly"
    assert "not compared: 1 wall-clock variable(s)" in out and "figx/wall_time_s" in out
    assert "passed" in out


def test_a_difference_over_the_tolerance_fails_naming_the_variable(
    work: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    runs = [_write(work, "default", [1.0, 2.0], "pass"), _write(work, "b", [1.0, 2.0 * (1 + 1e-8)], "pass")]
    assert pc.report(runs, []) == 1
    captured = capsys.readouterr()
    assert "OVER" in captured.out
    assert "figx/c0 differs by 1e-08 > 1e-12 (b)" in captured.err


def test_a_verdict_that_differs_fails(work: Path, capsys: pytest.CaptureFixture[str]) -> None:
    runs = [_write(work, "default", [1.0, 2.0], "pass"), _write(work, "b", [1.0, 2.0], "fail")]
    assert pc.report(runs, []) == 1
    assert "b: claim figx-b: fail (default: pass)" in capsys.readouterr().err


def test_a_failed_step_or_a_missing_dataset_fails(work: Path, capsys: pytest.CaptureFixture[str]) -> None:
    default, other = _write(work, "default", [1.0, 2.0], "pass"), pc.Run(pc.Configuration("c"))
    other.failed.append("unit tests (exit 1)")
    assert pc.report([default, other], []) == 1
    err = capsys.readouterr().err
    assert (
        "c: unit tests (exit 1)" in err and "c: no claims.json" in err and "no valid derived dataset" in err
    )
