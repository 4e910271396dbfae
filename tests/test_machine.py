"""Provenance names the machine (pipeline.store.provenance.machine): the CPU and the code paths
numpy, numba and the BLAS took on it, in every dataset's attributes and the report's header."""

from __future__ import annotations

import os
import platform
import subprocess
import sys
from pathlib import Path

import pytest

from pipeline.publish import report
from pipeline.store import netcdf, provenance
from pipeline.workflow.paths import REPO, Paths


def test_every_dataset_names_the_machine() -> None:
    attrs = netcdf.provenance_attrs({}, REPO)
    machine = provenance.machine()
    assert tuple(machine) == provenance.MACHINE_ATTRS
    assert {k: attrs[k] for k in provenance.MACHINE_ATTRS} == machine
    assert platform.machine() in machine["machine_cpu"]
    assert machine["numpy_simd"].startswith("baseline ") and ", dispatched " in machine["numpy_simd"]
    assert provenance.machine() is not provenance.machine(), "a copy: callers cannot change the record"


def test_numba_target_follows_numbas_settings(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("NUMBA_CPU_NAME", "generic")
    monkeypatch.delenv("NUMBA_CPU_FEATURES", raising=False)
    assert provenance.numba_target() == "generic (no features)"  # numba: generic means no features
    monkeypatch.setenv("NUMBA_CPU_NAME", "haswell")
    monkeypatch.setenv("NUMBA_CPU_FEATURES", "+avx2,+fma")
    assert provenance.numba_target() == "haswell +avx2,+fma"
    monkeypatch.delenv("NUMBA_CPU_NAME")
    monkeypatch.delenv("NUMBA_CPU_FEATURES")
    host = provenance.numba_target()
    assert host.split()[0] not in ("", "generic", "unknown") and "+" in host  # LLVM's host CPU


def test_numpy_dispatch_and_the_blas_kernel_follow_the_environment() -> None:
    """In a fresh process (both are fixed when numpy loads): numpy's dispatch switched off, and
    OpenBLAS's SSE-era kernel, as ``nox -s portability`` emulates them."""
    groups = provenance.dispatched_features()
    blas = provenance.blas_kernel()
    if not groups or "other" in blas or platform.machine().lower() not in ("x86_64", "amd64"):
        pytest.skip(
            f"needs an x86-64 CPU with numpy dispatch and a bundled OpenBLAS (here: {groups}, {blas})"
        )
    env = {**os.environ, "NPY_DISABLE_CPU_FEATURES": " ".join(groups), "OPENBLAS_CORETYPE": "Nehalem"}
    code = "from pipeline.store import provenance as p; print(p.numpy_simd()); print(p.blas_kernel())"
    done = subprocess.run(
        [sys.executable, "-c", code], cwd=REPO, env=env, capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr[-2000:]
    simd, kernel = done.stdout.splitlines()
    assert simd.endswith("dispatched none")
    assert kernel == "numpy Nehalem, scipy Nehalem"


def test_the_report_header_names_the_machine() -> None:
    text = report.machine_text(
        {
            "machine_cpu": "C (x)",
            "numpy_simd": "baseline A, dispatched B",
            "numba_target": "n +f",
            "blas_kernel": "K",
        }
    )
    assert text == (
        "CPU C (x); numpy SIMD baseline A, dispatched B; numba compiled for n +f; OpenBLAS kernel K"
    )


def test_the_report_says_which_machine_wrote_it(tmp_path: Path) -> None:
    text = report.render([], Paths(tmp_path / "data", tmp_path / "out"), stamp="now")
    assert f"Machine: {report.machine_text(provenance.machine())}." in text.splitlines()
