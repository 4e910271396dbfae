"""How a scenario file's batches get computed: the runner contract (:data:`MemberRunner`), the
members that failed (:class:`MemberFailure`; all of a call's: :class:`SweepError`), the serial
runner and its one progress bar over a sweep's members.  The dask runner is
:mod:`pipeline.workflow.sweep`'s."""

from __future__ import annotations

import functools
import sys
import traceback
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, TypeAlias

from pipeline.scenes.scenario import Member, Scenario
from pipeline.workflow.paths import Paths
from pipeline.workflow.runs import Batch, Failures, files_index, simulate_batch

if TYPE_CHECKING:  # annotations only: xarray is imported where a Dataset is made
    import xarray as xr

    from pipeline.workflow.batches import Part

MemberRunner: TypeAlias = Callable[[Scenario, list[Batch], Paths, bool], Iterable["xr.Dataset | Part"]]
"""``runner(scenario, batches, paths, force)``: each batch's dataset as stored, in batch order,
read once (an iterator: :func:`simulate_scenario` combines each batch as it comes and drops it,
so a runner should not hold every batch in memory; :func:`run_batches_serial` computes each when
it is asked for).  A member that fails loses none of the others: once every batch is done the
runner raises :class:`SweepError` listing every failure."""


@dataclass(frozen=True)
class MemberFailure:
    """One member that raised: its scene ``name``, sweep ``coords`` (dim -> value), the
    ``error`` as ``"<ExceptionType>: <message>"`` and the formatted (remote) ``traceback``."""

    name: str
    coords: dict[str, Any]
    error: str
    traceback: str = ""

    @classmethod
    def of(cls, member: Member, exc: BaseException, tb: Any = None) -> MemberFailure:
        tb = tb if tb is not None else exc.__traceback__
        text = "".join(traceback.format_exception(type(exc), exc, tb))
        return cls(member.scene.name, dict(member.coords), f"{type(exc).__name__}: {exc}", text)

    def line(self) -> str:
        coords = ", ".join(f"{k}={v!r}" for k, v in self.coords.items()) or "no sweep coordinates"
        return f"{self.name} ({coords}): {self.error}"


LISTED_FAILURES = 10
"""A :class:`SweepError`'s message lists this many failures (its ``failures`` hold them all)."""


class SweepError(RuntimeError):
    """Some members of a sweep failed; all the others were computed and cached.

    ``failures``: one :class:`MemberFailure` per failed member, in member order; ``members``:
    how many members the call had; ``results``: the batches' datasets in batch order (read
    from their files, or as their parts as written), ``None`` where every member of the batch
    failed -- the dask runner's; the serial runner hands each batch to its caller as it lands
    and keeps none (empty); ``scenario``: the scenario file's stem.
    """

    def __init__(
        self, scenario: str, failures: list[MemberFailure], results: list[Any], members: int
    ) -> None:
        self.scenario = scenario
        self.failures = list(failures)
        self.results = list(results)
        self.members = members
        head = f"{len(self.failures)} of {members} member(s) of {scenario} failed:"
        listed = [f"  {f.line()}" for f in self.failures[:LISTED_FAILURES]]
        if len(self.failures) > LISTED_FAILURES:
            listed.append(
                f"  ... and {len(self.failures) - LISTED_FAILURES} more (each printed as it failed)"
            )
        super().__init__("\n".join([head, *listed]))

    def __reduce__(self) -> tuple[Any, ...]:
        return (SweepError, (self.scenario, self.failures, self.results, self.members))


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
    none without ``progress``.  A sweep's member that fails is printed and left out of its batch
    file; from then on the batches are computed and stored but no longer handed on, and the
    runner ends with :class:`SweepError` (a single run's failure propagates as it is)."""
    total = sum(len(b.members) for b in batch_list)
    found = {} if force else files_index(scenario, paths)
    failures: list[MemberFailure] = []
    with member_bar(scenario, total, disable=not progress) as bar:
        one = progress and total == 1
        for b in batch_list:
            failed: Failures = []
            ds = simulate_batch(scenario, b, paths, force, bar.update, failed, one, found)
            for m, exc in failed:
                failures.append(MemberFailure.of(m, exc))
                bar.write(f"member failed: {failures[-1].line()}", file=sys.stderr)
            if not failures:
                yield ds  # type: ignore[misc]
    if failures:
        raise SweepError(scenario.file.stem, failures, [], total)


def quiet(runner: MemberRunner) -> MemberRunner:
    """``runner`` without its progress bars where it has them to leave out
    (:func:`run_batches_serial`): what a figure made in a worker process runs, so that the
    bars of workers running at once do not write over each other."""
    return functools.partial(run_batches_serial, progress=False) if runner is run_batches_serial else runner
