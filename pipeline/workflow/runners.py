"""How a scenario file's batches get computed: the runner contract (:data:`MemberRunner`), the
serial runner and its one progress bar over a sweep's members.  The dask runner is
:mod:`pipeline.workflow.sweep`'s."""

from __future__ import annotations

import functools
from collections.abc import Callable, Iterable, Iterator
from typing import TYPE_CHECKING, Any, TypeAlias

from pipeline.scenes.scenario import Scenario
from pipeline.workflow.paths import Paths
from pipeline.workflow.runs import Batch, files_index, simulate_batch

if TYPE_CHECKING:  # annotations only: xarray is imported where a Dataset is made
    import xarray as xr

    from pipeline.workflow.batches import Part

MemberRunner: TypeAlias = Callable[[Scenario, list[Batch], Paths, bool], Iterable["xr.Dataset | Part"]]
"""``runner(scenario, batches, paths, force)``: each batch's dataset as stored, in batch order,
read once (an iterator: :func:`simulate_scenario` combines each batch as it comes and drops it,
so a runner should not hold every batch in memory; :func:`run_batches_serial` computes each when
it is asked for)."""


def member_bar(scenario: Scenario, total: int, initial: int = 0, disable: bool = False) -> Any:
    """The one progress bar of a sweep: members done, members per second and the time left."""
    from tqdm import tqdm

    return tqdm(
        total=total,
        initial=initial,
        desc=scenario.file.stem,
        unit="member",
        leave=False,
        disable=True if disable or total < 2 else None,  # None: shown on a terminal only
        smoothing=0.1,
    )


def run_batches_serial(
    scenario: Scenario, batch_list: list[Batch], paths: Paths, force: bool, progress: bool = True
) -> Iterator[xr.Dataset | Part]:
    """Simulate (or read back) the batches one after the other, each when the caller asks for it,
    with one progress bar over their members (a single run: the engine's bar over its steps), or
    none without ``progress``."""
    total = sum(len(b.members) for b in batch_list)
    found = {} if force else files_index(scenario, paths)
    with member_bar(scenario, total, disable=not progress) as bar:
        one = progress and total == 1
        for b in batch_list:
            yield simulate_batch(scenario, b, paths, force, bar.update, None, one, found)  # type: ignore[misc]


def quiet(runner: MemberRunner) -> MemberRunner:
    """``runner`` without its progress bars where it has them to leave out
    (:func:`run_batches_serial`): what a figure made in a worker process runs, so that the
    bars of workers running at once do not write over each other."""
    return functools.partial(run_batches_serial, progress=False) if runner is run_batches_serial else runner
