"""Replication pipeline for "Multisoliton propagation in a linear granular chain"
(Phys. Rev. E 67, 066607, 2003).  See README.md for the conventions.

The public API (imported on first use, so ``python -m pipeline --help`` stays fast)::

    from pipeline import load_scenario, simulate
    scenario = load_scenario("figures/fig5.yaml")
    ds = simulate(scenario.groups["single"].members[0].scene)   # an xarray Dataset

numba's on-disk cache checks only the source file of the function it compiled, not the files
of the kernels it calls, so an edited step function could be served stale from a cached loop.
The cache therefore lives in a folder named after a hash of every kernel source, set here
before numba is imported (unless the user set NUMBA_CACHE_DIR).
"""

import hashlib
import importlib
import os
from pathlib import Path

__version__ = "0.1.0"

_PUBLIC = {
    "Scene": "pipeline.scenes.model",
    "Scenario": "pipeline.scenes.loading",
    "load_scenario": "pipeline.scenes.loading",
    "ScenarioError": "pipeline.scenes.issues",
    "simulate": "pipeline.engine.simulate",
    "SimulationError": "pipeline.engine.outcome",
    "Paths": "pipeline.workflow.stages",
    "make_figure": "pipeline.workflow.stages",
    "resolve_figure": "pipeline.workflow.stages",
    "find_figures": "pipeline.workflow.figures",
    "Variable": "pipeline.store.variables",
    "read_dataset": "pipeline.store.netcdf",
}
__all__ = sorted(_PUBLIC)


def __getattr__(name: str):
    if name in _PUBLIC:
        return getattr(importlib.import_module(_PUBLIC[name]), name)
    raise AttributeError(f"module 'pipeline' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), *__all__])


def _kernel_cache_dir() -> Path:
    kernels = Path(__file__).parent / "engine" / "kernels"
    h = hashlib.sha256()
    for f in sorted(kernels.glob("*.py")):
        h.update(f.name.encode() + b"\0" + f.read_bytes())
    return Path(__file__).resolve().parent.parent / ".cache" / "numba" / h.hexdigest()[:16]


os.environ.setdefault("NUMBA_CACHE_DIR", str(_kernel_cache_dir()))
