"""Replication pipeline for "Multisoliton propagation in a linear granular chain"
(Phys. Rev. E 67, 066607, 2003).  See README.md for the conventions.

The public API (imported on first use, so ``python -m pipeline --help`` stays fast)::

    from pipeline import load_scenario, simulate
    scenario = load_scenario("figures/fig5.yaml")
    ds = simulate(scenario.groups["single"].members[0].scene)   # an xarray Dataset

numba's on-disk cache lives in a folder named after a hash of every kernel source, set here
before numba is imported, unless the user set NUMBA_CACHE_DIR (``pipeline.engine.numba_cache``
says why).
"""

import importlib

from pipeline.engine.numba_cache import use_kernel_cache_dir

__version__ = "0.1.0"

_PUBLIC = {
    "Scene": "pipeline.scenes.model",
    "Scenario": "pipeline.scenes.scenario",
    "load_scenario": "pipeline.scenes.loading",
    "ScenarioError": "pipeline.scenes.issues",
    "simulate": "pipeline.engine.simulate",
    "SimulationError": "pipeline.engine.outcome",
    "Paths": "pipeline.workflow.paths",
    "make_figure": "pipeline.workflow.stages",
    "resolve_figure": "pipeline.workflow.targets",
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


use_kernel_cache_dir()
