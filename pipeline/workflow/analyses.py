"""Which analysis turns a scenario file's raw datasets into its derived dataset.

Keyed by the scenario file's stem (``figures/fig4.yaml`` -> ``"fig4"``).  The analyses
themselves live with their physics: soliton tracks and speeds in ``pipeline.analysis.solitons``,
energy oscillations and beats in ``pipeline.analysis.spectra``, the velocity exponents in
``pipeline.analysis.exponents``, the integrator study in ``pipeline.analysis.work_precision``.  A new figure adds
its function to its module's ``ANALYSES`` and the module here if it is a new one.
"""

from __future__ import annotations

from collections.abc import Callable

import xarray as xr

from pipeline.analysis import exponents, solitons, spectra, work_precision

Analysis = Callable[[dict[str, xr.Dataset]], xr.Dataset]

ANALYSES: dict[str, Analysis] = {
    **solitons.ANALYSES,
    **spectra.ANALYSES,
    **exponents.ANALYSES,
    **work_precision.ANALYSES,
}
