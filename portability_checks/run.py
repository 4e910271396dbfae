"""The same numbers and the same verdicts on other CPUs, emulated on this one (``nox -s portability``).

Each configuration reruns the figures (every one, from an empty data folder: the engine, the
analyses and the plots), the paper checks and the unit tests (but :data:`NOT_RERUN`) under one
emulated CPU:

* ``openblas-<kernel>``: OpenBLAS's kernel chosen by ``OPENBLAS_CORETYPE`` (numpy's and scipy's
  bundled OpenBLAS honour it): an SSE-era one (Nehalem), an AVX2-era one (Haswell) and, where
  the CPU has AVX-512, SkylakeX -- each only where this CPU can run it;
* ``numba-generic``: numba compiling the kernels for a generic CPU of this architecture
  (``NUMBA_CPU_NAME=generic``: no SIMD beyond the architecture's baseline), with its own cache;
* ``numpy-baseline``: numpy's run-time dispatch switched off (``NPY_DISABLE_CPU_FEATURES`` with
  every dispatch group this CPU has, read from numpy at run time), so only its baseline code runs;

and ``default`` (nothing emulated: the figures and the report, the reference; the tests as they
are run in ``nox -s tests``).  A kernel that OpenBLAS already picks here is the default run, and
is not run twice.  Each run writes into
its own folders (``--data``/``--out`` of the command line, ``PIPELINE_DATA``/``PIPELINE_OUT`` of
the paper checks) under ``.cache/portability/``, so the repository's ``data/`` is left alone.
Then every derived dataset is compared with the default run's (:mod:`pipeline.store.compare`),
and every claim's verdict (``claims.json``) with the default run's.

It prints, per derived variable, the largest relative difference over all configurations
against :data:`RTOL`, and exits 1 when a verdict differs, a variable differs by more than
:data:`RTOL` (or in its shape, NaNs, labels or counts), a dataset is missing, or a run fails.

``python -m portability_checks.run [--all-tests] [--only NAME ...] [--compare-only]``

To find which analysis makes a number depend on the CPU, ``python -m portability_checks.analyses
[FIGURE ...]`` reruns only the analyses, on the raw data already computed, under each
configuration (seconds instead of minutes).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from pipeline.store import compare, provenance
from pipeline.workflow.paths import REPO

RTOL = 1e-12
"""The one reproducibility tolerance: the largest relative difference a derived number may show
between two CPUs.  What may differ at all is rounding: a BLAS kernel or a SIMD loop of another
width adds the same terms in another order, which changes a sum of N terms by up to ~N·ε of the
sum of their magnitudes (ε = 2.2e-16); the sums of the analyses have up to ~10^3-10^4 terms, and
1e-12 is ~4500 ε.  The engine itself is bit-identical across CPUs (no FMA contraction; its sums
run in a fixed order).  A larger difference means a computation that amplifies rounding (an
adaptive step controller, a threshold, an ill-conditioned fit): not reproducible, to be fixed in
the computation, not here.  Labels, counts, flags, shapes and NaN patterns must be identical."""

NOT_RERUN = ("tests/test_sweep.py", "tests/test_cache_keys.py", "tests/test_cli.py")
"""Unit tests not rerun under each configuration: the dask sweep runner, the cache keys and the
command line test plumbing (processes, files, keys, messages), not numbers a CPU changes, and
take ~4/5 of the unit tests' time (~290 of ~356 s on a 2-core machine); they run once, in
``nox -s tests``.  ``--all-tests`` reruns them too."""

KERNELS = {"Nehalem": ("SSE42",), "Haswell": ("AVX2", "FMA3"), "SkylakeX": ("AVX512_SKX",)}
"""OpenBLAS kernels emulated (``OPENBLAS_CORETYPE``) and the CPU features (numpy's names) each
needs: an SSE-era, an AVX2-era and an AVX-512 one."""

WORK = REPO / ".cache" / "portability"
"""Each configuration's data and figure folders (``WORK/<name>/data``, ``WORK/<name>/out``)."""


@dataclass(frozen=True)
class Configuration:
    """One emulated CPU: its name, the environment that emulates it and what it means."""

    name: str
    env: dict[str, str] = field(default_factory=dict)
    what: str = ""


def configurations(
    machine: str, features: dict[str, bool], dispatched: list[str], blas: str
) -> tuple[list[Configuration], list[str]]:
    """The configurations this CPU can run (``default`` first) and a line for each skipped.
    ``machine``: ``platform.machine()``; ``features``: numpy's ``__cpu_features__``;
    ``dispatched``: numpy's dispatch groups this CPU runs; ``blas``: ``provenance.blas_kernel()``."""
    found = [Configuration("default", {}, "nothing emulated: the reference run")]
    skipped = []
    x86 = machine.lower() in ("x86_64", "amd64", "i686", "x86")
    if not x86:
        skipped.append(
            f"openblas kernels: skipped on {machine}: the emulated kernels are x86 ones "
            f"({', '.join(KERNELS)}), which this CPU cannot run"
        )
    elif "other" in blas or "unknown" in blas:
        skipped.append(
            f"openblas kernels: skipped: numpy's and scipy's BLAS is not a bundled OpenBLAS ({blas})"
        )
    else:
        for kernel, needs in KERNELS.items():
            if f"numpy {kernel}" in blas:
                skipped.append(
                    f"openblas-{kernel}: skipped: the kernel OpenBLAS already runs here (the default run)"
                )
            elif all(features.get(f) for f in needs):
                found.append(
                    Configuration(
                        f"openblas-{kernel}", {"OPENBLAS_CORETYPE": kernel}, f"OpenBLAS's {kernel} kernel"
                    )
                )
            else:
                skipped.append(f"openblas-{kernel}: skipped: this CPU lacks {', '.join(needs)}")
    found.append(
        Configuration(
            "numba-generic",
            {"NUMBA_CPU_NAME": "generic", "NUMBA_CACHE_DIR": str(WORK / "numba-cache-generic")},
            f"numba compiled for a generic {machine} CPU",
        )
    )
    if dispatched:
        found.append(
            Configuration(
                "numpy-baseline",
                {"NPY_DISABLE_CPU_FEATURES": " ".join(dispatched)},
                f"numpy's dispatch off ({' '.join(dispatched)} disabled): its baseline code only",
            )
        )
    else:
        skipped.append("numpy-baseline: skipped: numpy dispatches nothing beyond its baseline on this CPU")
    return found, skipped


def this_machine() -> tuple[list[Configuration], list[str]]:
    """:func:`configurations` of the CPU this runs on (read from numpy and OpenBLAS now)."""
    from numpy._core import _multiarray_umath as umath

    return configurations(
        platform.machine(),
        dict(umath.__cpu_features__),
        provenance.dispatched_features(),
        provenance.blas_kernel(),
    )


@dataclass
class Run:
    """What one configuration's run left: failed steps and seconds taken."""

    config: Configuration
    failed: list[str] = field(default_factory=list)
    seconds: float = 0.0

    @property
    def data(self) -> Path:
        return WORK / self.config.name / "data"

    @property
    def out(self) -> Path:
        return WORK / self.config.name / "out"


def run_configuration(config: Configuration, tests: list[str]) -> Run:
    """Every figure, the report, the paper checks and ``tests`` under ``config``, from empty folders
    (the default run: the figures and the report only; ``nox -s tests`` runs the tests as they are)."""
    run = Run(config)
    shutil.rmtree(WORK / config.name, ignore_errors=True)
    run.data.mkdir(parents=True)
    env = {**os.environ, **config.env, "PIPELINE_DATA": str(run.data), "PIPELINE_OUT": str(run.out)}
    cli = [sys.executable, "-m", "pipeline", "--data", str(run.data), "--out", str(run.out)]
    steps = {
        "figures": [*cli, "figure"],
        "report": [*cli, "report"],  # exit 1 when a claim fails: the verdicts are compared below
        "paper checks": [sys.executable, "-m", "pytest", "paper_checks", "-q", "-p", "no:cacheprovider"],
        "unit tests": [sys.executable, "-m", "pytest", *tests, "-q", "-p", "no:cacheprovider"],
    }
    if config.name == "default":
        steps = {k: steps[k] for k in ("figures", "report")}
    start = time.perf_counter()
    for step, command in steps.items():
        print(f"--- {config.name}: {step}", flush=True)
        done = subprocess.run(command, cwd=REPO, env=env, check=False)
        if done.returncode != 0 and step != "report":
            run.failed.append(f"{step} (exit {done.returncode})")
    run.seconds = time.perf_counter() - start
    return run


def verdicts(out: Path) -> dict[str, str] | None:
    """``{claim id: status}`` of ``out/claims.json``, or None when there is none."""
    try:
        record = json.loads((out / "claims.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return {c["id"]: c["status"] for c in record["claims"]}


@dataclass
class Table:
    """Per derived variable (``figure/variable``): the largest relative difference and where."""

    worst: dict[str, tuple[float, str]] = field(default_factory=dict)
    exact: set[str] = field(default_factory=set)
    """Counts, flags and labels (compared exactly; a difference is in :attr:`worst` as inf)."""
    wall_clock: set[str] = field(default_factory=set)
    problems: list[str] = field(default_factory=list)

    def add(self, config: str, results: list[compare.Comparison | str]) -> None:
        for r in results:
            if isinstance(r, str):
                self.problems.append(f"{config}: {r}")
                continue
            for v, d in r.relative.items():
                key = f"{r.name}/{v}"
                if key not in self.worst or d > self.worst[key][0]:
                    self.worst[key] = (d, config)
            for v in (v for v in r.mismatched if v not in r.wall_clock):
                self.worst[f"{r.name}/{v}"] = (float("inf"), config)
                self.problems.append(f"{config}: {r.name}/{v} differs in shape, NaNs or exact values")
            for side, names in (("default", r.only_before), (config, r.only_after)):
                self.problems += [f"{config}: {r.name}/{v} only in {side}'s dataset" for v in names]
            self.wall_clock |= {f"{r.name}/{v}" for v in r.wall_clock}
            self.exact |= {f"{r.name}/{v}" for v in r.exact}

    def lines(self) -> list[str]:
        keys = sorted(self.worst.keys() | self.exact)
        width = max((len(k) for k in keys), default=10)
        out = [f"{'derived variable':{width}s}  largest relative difference  (configuration)"]
        for key in keys:
            d, config = self.worst.get(key, (0.0, ""))
            shown = "differs" if np.isinf(d) else "identical" if key in self.exact else f"{d:.2e}"
            where = f"  ({config})" if d > 0 else ""
            out.append(f"{key:{width}s}  {shown:>10s}{where}{'  OVER' if d > RTOL else ''}")
        return out

    def over(self) -> list[str]:
        return [k for k, (d, _) in sorted(self.worst.items()) if d > RTOL]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m portability_checks.run", description=__doc__.splitlines()[0])
    p.add_argument("--all-tests", action="store_true", help="rerun every unit test under each configuration")
    p.add_argument("--only", nargs="+", default=None, help="only these configurations (default always runs)")
    p.add_argument(
        "--compare-only",
        action="store_true",
        help="run nothing: compare the folders the last run left (.cache/portability/) again",
    )
    args = p.parse_args(argv)
    found, skipped = this_machine()
    if args.only:
        unknown = set(args.only) - {c.name for c in found}
        if unknown:
            print(
                f"error: no configuration {sorted(unknown)} here; found {[c.name for c in found]}",
                file=sys.stderr,
            )
            return 2
        found = [c for c in found if c.name == "default" or c.name in args.only]
    print(
        f"this machine: {provenance.cpu_model()}; numpy {provenance.numpy_simd()}; BLAS {provenance.blas_kernel()}"
    )
    for c in found:
        env = " ".join(f"{k}={v}" for k, v in c.env.items() if k != "NUMBA_CACHE_DIR") or "(none)"
        print(f"configuration {c.name}: {c.what}; {env}")
    for line in skipped:
        print(line)
    tests = ["tests", *([] if args.all_tests else [f"--ignore={t}" for t in NOT_RERUN])]
    if args.compare_only:
        runs = [Run(c) for c in found]
        missing = [str(r.data) for r in runs if not r.data.is_dir()]
        if missing:
            print(f"error: no earlier run to compare: {', '.join(missing)} missing", file=sys.stderr)
            return 2
        return report(runs, skipped)
    runs = [run_configuration(c, tests) for c in found]
    return report(runs, skipped)


def report(runs: list[Run], skipped: list[str]) -> int:
    """Print the table, the verdicts and the times; 0 when every number and verdict agrees."""
    default, others = runs[0], runs[1:]
    table = Table()
    reference = verdicts(default.out)
    verdict_problems = [] if reference is not None else [f"default: no {default.out / 'claims.json'}"]
    for run in others:
        table.add(run.config.name, compare.compare_stores(default.data, run.data))
        theirs = verdicts(run.out)
        if theirs is None:
            verdict_problems.append(f"{run.config.name}: no claims.json")
        elif reference is not None and theirs != reference:
            diff = sorted(k for k in reference.keys() | theirs.keys() if reference.get(k) != theirs.get(k))
            verdict_problems += [
                f"{run.config.name}: claim {k}: {theirs.get(k)} (default: {reference.get(k)})" for k in diff
            ]
    print()
    print(f"reproducibility tolerance: relative difference <= {RTOL:g} (portability_checks/run.py RTOL)")
    print("\n".join(table.lines()))
    print(
        f"not compared: {len(table.wall_clock)} wall-clock variable(s) (units {compare.WALL_CLOCK_UNITS!r}): "
        + ", ".join(sorted(table.wall_clock))
    )
    if reference is not None:
        counts = {s: sum(v == s for v in reference.values()) for s in sorted(set(reference.values()))}
        same = [r.config.name for r in others if verdicts(r.out) == reference]
        print(f"verdicts (default): {counts}; identical in: {', '.join(same) or 'none'}")
    for line in skipped:
        print(line)
    if any(r.seconds for r in runs):  # not with --compare-only, which runs nothing
        for run in runs:
            failed = f"; FAILED: {', '.join(run.failed)}" if run.failed else ""
            print(f"{run.config.name}: {run.seconds:.0f} s{failed}")
        print(f"total: {sum(r.seconds for r in runs):.0f} s")
    failures = (
        [f"{r.config.name}: {f}" for r in runs for f in r.failed]
        + verdict_problems
        + table.problems
        + [f"{k} differs by {table.worst[k][0]:.3g} > {RTOL:g} ({table.worst[k][1]})" for k in table.over()]
    )
    if failures:
        print("\nportability check FAILED:", file=sys.stderr)
        print("\n".join(f"  {f}" for f in dict.fromkeys(failures)), file=sys.stderr)
        return 1
    print("portability check passed: every derived number within the tolerance, every verdict identical")
    return 0


if __name__ == "__main__":
    sys.exit(main())
