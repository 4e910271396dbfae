"""Which analysis turns a scenario file's raw datasets into its derived dataset.

Keyed by the scenario file's stem (``figures/fig4.yaml`` -> ``"fig4"``).  The analyses
themselves live with their physics: soliton tracks and speeds in ``pipeline.solitons``,
energy oscillations and beats in ``pipeline.spectra``, the integrator study in
``pipeline.work_precision``.
"""

from __future__ import annotations

from typing import Callable

import xarray as xr

Analysis = Callable[[dict[str, xr.Dataset]], xr.Dataset]


def _registry() -> dict[str, Analysis]:
    found: dict[str, Analysis] = {}
    for module in ("solitons", "spectra", "work_precision", "stiff_cases", "exponents"):
        try:
            mod = __import__(f"pipeline.{module}", fromlist=["ANALYSES"])
        except ModuleNotFoundError as exc:  # a study not written yet
            if exc.name != f"pipeline.{module}":
                raise
            continue
        found.update(getattr(mod, "ANALYSES", {}))
    return found


class _Lazy(dict):
    def __missing__(self, key: str) -> Analysis:
        self.update(_registry())
        if key not in self:
            raise KeyError(f"no analysis for scenario {key!r}; known: {', '.join(sorted(self))}")
        return dict.__getitem__(self, key)


ANALYSES: dict[str, Analysis] = _Lazy()
