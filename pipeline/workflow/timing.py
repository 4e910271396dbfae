"""The timing stage: a figure's wall-clock measurements of its runs, stored as raw data.

    time   raw datasets of a figure -> data/raw/<scenario>/timings-<key>.nc

A figure whose module defines ``time_runs(raws) -> Dataset`` (the figure contract,
:mod:`pipeline.workflow.figures`) has this stage between simulate and analyse; its ``analyse``
then receives the stored timings as a second argument, ``analyse(raws, timings)``, and runs
nothing itself.  The timings are raw data: their key is the keys of the runs they time and what
``time_runs`` reaches (``pipeline.store.codehash``), so they are cached like runs, measured again
when a run or the timing code changes, and with ``--force``; cached, they are the measurements of
the session that made them, every one from that one process and moment.  They carry the machine
they were measured on (``pipeline.store.provenance``).

A stopwatch needs the machine to itself: ``figure --jobs`` makes a figure that has a timing
stage in its own process after the pool of the others is done (``stages.make_figures``), so no
other figure's work runs beside its timings.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from pipeline.store import atomic, codehash
from pipeline.store import netcdf as store
from pipeline.workflow.figures import TIMING_HOOK, Figure
from pipeline.workflow.paths import REPO, Paths

if TYPE_CHECKING:  # annotations only: xarray is imported where a Dataset is made
    import xarray as xr

STEM = "timings"
"""The stored timings' file name (before its key), beside the figure's runs."""


def timings_key(figure: Figure, raw_keys: list[str]) -> str:
    """Key of a figure's timings: the keys of its runs and what its ``time_runs`` reaches."""
    code = codehash.current_definitions_digest(figure.source, (TIMING_HOOK,))
    return store.scene_hash({"inputs": raw_keys, "timings": figure.name}, code)


def input_keys(figure: Figure, raw_keys: list[str]) -> list[str]:
    """What a figure's derived dataset reads besides its runs: its timings' key (none without a
    timing stage)."""
    return [timings_key(figure, raw_keys)] if figure.timed else []


def timings_path(figure: Figure, paths: Paths, key: str) -> Path:
    """``data/raw/<scenario>/timings-<key>.nc``."""
    return store.dataset_path(paths.data, "raw", figure.scenario.file.stem, STEM, key)


def measured(
    figure: Figure,
    raws: dict[str, xr.Dataset],
    paths: Paths,
    raw_keys: list[str],
    force: bool,
    call: Callable[..., xr.Dataset],
) -> tuple[xr.Dataset, ...]:
    """The extra arguments of the figure's ``analyse``: ``(timings,)``, from the cache or measured
    now by ``call(figure, "time_runs", raws)`` (and stored), or ``()`` without a timing stage."""
    if not figure.timed:
        return ()
    key = timings_key(figure, raw_keys)
    path = timings_path(figure, paths, key)

    def compute() -> xr.Dataset:
        t0 = time.perf_counter()
        ds = call(figure, TIMING_HOOK, raws)
        ds.attrs = {
            **store.cf_attrs(f"{figure.scenario.title or figure.name}: timings"),
            **store.provenance_attrs({"scenario": figure.scenario.file.name, "timings": TIMING_HOOK}, REPO),
            **ds.attrs,
            "timing_wall_time_s": time.perf_counter() - t0,
        }
        return ds

    atomic.remove_stale_temps(path.parent)
    return (store.cached(path, compute, force=force, key=key)[0],)
