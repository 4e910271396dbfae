"""Does the dop853 reference give the same bits under every emulated CPU?  A check run by hand
(``python tests/reference_bits.py``, a few minutes: one run compiles the kernels for a generic
CPU), not a unit test.

Runs a set of dop853 scenes (fields, peaks, energy, profiles, final state, a front stop; the
Hertz chain of the engine's order test) in a fresh process under each setting below, and
compares every recorded array byte for byte with the default process's:

* ``OPENBLAS_CORETYPE`` = Nehalem (SSE), Sandybridge (AVX), Haswell and Zen (AVX2), and
  SkylakeX (AVX-512) where the CPU has AVX-512: OpenBLAS's kernels;
* ``NPY_DISABLE_CPU_FEATURES`` = the dispatch groups of numpy this CPU has (found at run time):
  numpy's own loops at its baseline;
* ``NUMBA_CPU_NAME=generic`` (with a cache directory of its own): the numba kernels compiled for
  a generic CPU of the architecture.

Prints one row per setting (identical, or the arrays that differ) and exits 1 if any differs.
"""

from __future__ import annotations

import hashlib
import json
import os
import platform
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _scenes():
    """The scenes the check integrates (built in the child, where the pipeline is imported)."""
    from pipeline.scenes.model import (
        Chain,
        Energy,
        Field_,
        Method,
        Peaks,
        Record,
        Scene,
        Stop,
        Strikers,
        Tolerance,
    )

    sys.path.insert(0, str(ROOT / "tests"))
    from test_reference import RECORD as full  # the recording the reference's unit tests check

    chain = Record(
        fields=(
            Field_(quantity="compression", at="all", every=0.1),
            Field_(quantity="velocity", at="all", every=0.1),
        ),
        final_state=True,
    )
    front = Record(peaks=Peaks(contacts="chain"), energy=Energy(every=0.2), final_state=True)
    return [
        Scene(
            name="two-strikers",
            chain=Chain(grains=20),
            strikers=Strikers(count=2, gaps=(0.1,)),
            method=Method(integrator="dop853", dt_natural=0.005, rtol=1e-12),
            stop=Stop(time=10.0),
            record=full,
            tolerance=Tolerance(energy=1e-5),
        ),
        Scene(
            name="hertz-chain",
            chain=Chain(grains=20),
            method=Method(integrator="dop853", dt=0.01, rtol=1e-13, atol=1e-15),
            stop=Stop(time=10.0),
            record=chain,
        ),
        Scene(
            name="front-stop",
            chain=Chain(grains=80),
            strikers=Strikers(count=2),
            method=Method(integrator="dop853", dt_natural=0.01, rtol=1e-10),
            stop=Stop(front_contact=60, after=3.0, time=200.0),
            record=front,
        ),
    ]


def child() -> None:
    """Print {scene: {variable: sha256 of its bytes}} as JSON."""
    from pipeline.engine import simulate as sim

    digests = {}
    for scene in _scenes():
        ds = sim.simulate(scene)
        d = {name: hashlib.sha256(ds[name].values.tobytes()).hexdigest() for name in sorted(ds.variables)}
        for key in ("steps", "force_evaluations", "energy_rel_drift", "momentum_rel_drift"):
            d[key] = repr(ds.attrs[key])
        digests[scene.name] = d
    print(json.dumps(digests))


def settings() -> list[tuple[str, dict[str, str]]]:
    """(label, environment additions) of every emulated CPU this machine can run."""
    from numpy._core import _multiarray_umath as mu

    have = mu.__cpu_features__
    rows: list[tuple[str, dict[str, str]]] = [("default", {})]
    if platform.machine().lower() in ("x86_64", "amd64"):
        cores = ["Nehalem", "Sandybridge", "Haswell", "Zen"]
        if have.get("AVX512F"):
            cores.append("SkylakeX")
        rows += [(f"OPENBLAS_CORETYPE={c}", {"OPENBLAS_CORETYPE": c}) for c in cores]
    groups = [g for g in mu.__cpu_dispatch__ if have.get(g)]
    for g in groups:
        rows.append((f"NPY_DISABLE_CPU_FEATURES={g}", {"NPY_DISABLE_CPU_FEATURES": g}))
    cache = tempfile.mkdtemp(prefix="numba-generic-")
    rows.append(("NUMBA_CPU_NAME=generic", {"NUMBA_CPU_NAME": "generic", "NUMBA_CACHE_DIR": cache}))
    return rows


def main() -> int:
    results = {}
    for label, extra in settings():
        env = {**os.environ, **extra, "PYTHONPATH": str(ROOT)}
        run = subprocess.run(
            [sys.executable, __file__, "--child"], env=env, capture_output=True, text=True, cwd=ROOT
        )
        if run.returncode != 0:
            print(f"{label:40s} FAILED to run:\n{run.stderr[-2000:]}")
            return 1
        results[label] = json.loads(run.stdout.strip().splitlines()[-1])
    base = results["default"]
    bad = 0
    for label, got in results.items():
        diff = [f"{s}.{v}" for s in base for v in base[s] if got[s].get(v) != base[s][v]]
        n = sum(len(v) for v in base.values())
        print(
            f"{label:40s} {'identical' if not diff else 'DIFFERS: ' + ', '.join(diff)} ({n} arrays and attributes)"
        )
        bad += bool(diff)
    return 1 if bad else 0


if __name__ == "__main__":
    if "--child" in sys.argv:
        child()
    else:
        sys.exit(main())
