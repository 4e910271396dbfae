"""Where Fig. 5's solitons settle (speed within a tolerance of its asymptotic value), at any
settle tolerance, from the stored speeds: read by its claims and its numbers."""

from __future__ import annotations

import numpy as np
import xarray as xr

from pipeline.analysis import solitons as so
from pipeline.analysis import speed_profiles as sp
from pipeline.publish.claims import NotEvaluated


def settled_contacts(ds: xr.Dataset, settle_tolerance: float) -> np.ndarray:
    """Settled contact (gap, generation) of both primaries at ``settle_tolerance``, recomputed
    from the stored speeds (-1 where a soliton never settles); at the analysis's tolerance the
    stored ``settled_contact``."""
    if settle_tolerance == so.SETTLE_TOLERANCE:
        return np.asarray(ds["settled_contact"].values, dtype=float)
    if "speed" not in ds:
        raise NotEvaluated("no per-contact speeds stored: recompute Fig. 5's derived dataset")
    return sp.settled_contacts(
        ds["contact"].values, ds["speed"], ds["asymptotic_speed"], ds["fit_last_contact"], settle_tolerance
    )


def settled_single(ds: xr.Dataset, settle_tolerance: float) -> float:
    """The one-ball soliton's settled contact at ``settle_tolerance`` (stored at the analysis's)."""
    if settle_tolerance == so.SETTLE_TOLERANCE:
        return float(ds["settled_contact_single"])
    if "speed_single" not in ds:
        raise NotEvaluated("no per-contact speeds stored: recompute Fig. 5's derived dataset")
    names = ("speed_single", "asymptotic_speed_single", "fit_last_contact_single")
    return float(sp.settled_contacts(ds["contact"].values, *(ds[n] for n in names), settle_tolerance))
