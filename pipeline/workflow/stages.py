"""The three stages, each runnable alone and each reading only what the one before wrote:

    simulate  scene member            -> data/raw/<scenario>/<member>-<key>.nc (a single run)
                                         data/raw/<scenario>/<group>.batch-<first>-<last>-<key>.nc
   (time      raw datasets of a figure -> data/raw/<scenario>/timings-<key>.nc, where the figure
                                         has a timing stage: pipeline.workflow.timing)
    analyse   raw datasets of a figure -> data/derived/<figure>/<figure>-<key>.nc
    plot      derived dataset         -> figures/out/<figure>.png and .pdf

and a figure made through them, its stages run only where the cache lacks what they make.
Each dataset's key follows the code that computes it (:mod:`pipeline.workflow.cache_keys`);
the runs are computed and stored by :mod:`pipeline.workflow.runs` (through a runner:
:mod:`pipeline.workflow.runners`, :mod:`pipeline.workflow.sweep`), a drawing's record is
:mod:`pipeline.workflow.drawings`'s, and figures made at once run in :mod:`pipeline.workflow.pool`.
"""

from __future__ import annotations

import itertools
import json
import time
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pipeline.engine import budget
from pipeline.scenes.model import Limits
from pipeline.scenes.scenario import Member, Scenario
from pipeline.store import atomic
from pipeline.store import netcdf as store
from pipeline.store.variables import apply_declared
from pipeline.workflow import drawings, pool, timing
from pipeline.workflow.cache_keys import derived_key, derived_path, drawing_key, raw_folder, raw_keys
from pipeline.workflow.combine import combine
from pipeline.workflow.drawings import figure_done
from pipeline.workflow.figures import Figure, FigureError
from pipeline.workflow.inventory import cached_derived, cached_members
from pipeline.workflow.paths import REPO, Paths
from pipeline.workflow.runners import MemberRunner, run_batches_serial
from pipeline.workflow.runs import Batch, scenario_batches
from pipeline.workflow.targets import resolve_figure

if TYPE_CHECKING:  # annotations only: xarray is imported where a Dataset is made
    import xarray as xr

    from pipeline.workflow.batches import Part

# ----------------------------------------------------------------------------- simulate


def check_budgets(
    scenario: Scenario, members: list[Member], paths: Paths, force: bool, limits: Limits | None = None
) -> None:
    """Refuse (``budget.BudgetError``) before anything runs when a member to compute would not
    fit in memory or not finish in time; ``limits`` (from the command line) override the
    scenes' own.  ``members``: the scenario's, in group order."""
    over = limits or Limits()
    available = budget.available_memory()
    cached = [False] * len(members) if force else cached_members(scenario, paths)
    for m, hit in zip(members, cached, strict=True):
        if not hit:
            budget.check(m.scene, budget.budget_of(m.scene, over.memory_gb, over.wall_time_s, available))


def simulate_scenario(
    scenario: Scenario,
    paths: Paths,
    force: bool = False,
    runner: MemberRunner = run_batches_serial,
    limits: Limits | None = None,
    stored: Callable[[Batch, xr.Dataset | Part], object] | None = None,
    combined: bool = True,
) -> dict[str, xr.Dataset]:
    """Every group of a scenario file, simulated (or read back) and combined; no member starts
    unless every member to compute fits its budgets (:func:`check_budgets`).  ``stored`` is
    called with each batch and its dataset as stored, as it lands (in batch order).  Without
    ``combined``, nothing is combined and ``{}`` returned (a caller that only stores the runs)."""
    members = [m for g in scenario.groups.values() for m in g.members]
    check_budgets(scenario, members, paths, force, limits)
    if members:
        atomic.remove_stale_temps(raw_folder(scenario, paths))
    batch_list = scenario_batches(scenario)
    landed = iter(runner(scenario, batch_list, paths, force))
    if stored is not None:
        landed = _telling(zip(batch_list, landed, strict=True), stored)
    out = {}
    if combined:
        for name, g in scenario.groups.items():  # a group's batches are consecutive
            mine = itertools.islice(landed, sum(b.group == name for b in batch_list))
            out[name] = combine(g, mine)
            for _ in mine:  # what combine left (a single run's one batch is all it reads)
                pass
    for _ in landed:  # the runner's end (its progress bar closes)
        pass
    return out


def _telling(
    landed: Iterable[tuple[Batch, xr.Dataset | Part]], stored: Callable[[Batch, xr.Dataset | Part], object]
) -> Iterator[xr.Dataset | Part]:
    """The datasets of ``landed``, ``stored`` called with each batch and its dataset first."""
    for b, ds in landed:
        stored(b, ds)
        yield ds


# ----------------------------------------------------------------------------- analyse


def analyse_figure(
    figure: Figure,
    paths: Paths,
    force: bool = False,
    runner: MemberRunner = run_batches_serial,
    limits: Limits | None = None,
) -> tuple[xr.Dataset, bool]:
    """Derived dataset of a figure (simulating what is missing first).  Returns (ds, hit)."""
    scenario = figure.scenario
    runs = raw_keys(figure)  # the runs' keys, computed once for both keys

    def compute() -> xr.Dataset:
        _ = figure.module  # a module that fails to import says so before any run starts
        raws = simulate_scenario(scenario, paths, force=force, runner=runner, limits=limits)
        timings = timing.measured(figure, raws, paths, runs, force, _figure_call)
        t0 = time.perf_counter()
        ds = apply_declared(
            _figure_call(figure, "analyse", raws, *timings), figure.variables, str(figure.source)
        )
        ds.attrs = {
            **store.cf_attrs(f"{scenario.title or figure.name}: derived"),
            **store.provenance_attrs({"scenario": str(scenario.file.name)}, REPO),
            **ds.attrs,
            "analysis_wall_time_s": time.perf_counter() - t0,
        }
        return ds

    key = derived_key(figure, runs)
    path = derived_path(figure, paths, key)
    atomic.remove_stale_temps(path.parent)
    return store.cached(path, compute, force=force, key=key)


class NotCached(LookupError):
    """A derived dataset asked for from the cache only, and not there."""


def load_derived(figure: Figure, paths: Paths, compute: bool = True) -> xr.Dataset:
    """The figure's derived dataset, computed (and cached) when missing -- or, with ``compute``
    False, from the cache only (:class:`NotCached` when it is not there).  What the report, the
    page and the checks read."""
    if compute:
        return analyse_figure(figure, paths)[0]
    ds = cached_derived(figure, paths)
    if ds is None:
        raise NotCached(f"no cached derived dataset for {figure.name} (run `figure {figure.name}`)")
    return ds


# ----------------------------------------------------------------------------- plot


def plot_figure(figure: Figure, derived: xr.Dataset, paths: Paths) -> list[Path]:
    """Draw a figure from its derived dataset (PNG and PDF)."""
    paths.out.mkdir(parents=True, exist_ok=True)
    atomic.remove_stale_temps(paths.out)
    return _figure_call(figure, "plot", derived, paths.out / figure.name)


def _figure_call(figure: Figure, name: str, *args: object) -> Any:
    """The figure module's ``analyse`` or ``plot``; what it raises (but for an OS error or a
    lack of memory, which are the machine's) becomes a :class:`FigureError` naming the module."""
    try:
        return getattr(figure, name)(*args)
    except (OSError, MemoryError, FigureError):  # a FigureError: its module fails to import
        raise
    except Exception as exc:  # noqa: BLE001 -- any failure of the figure's own code is the module's
        first = (str(exc).splitlines() or [""])[0]
        # what analyse receives is one raw dataset per scene group: naming them helps there only
        groups = ", ".join(figure.scenario.groups) or "none"
        hint = (
            f" (it was given one raw dataset per scene group; scene groups: {groups})"
            if name == "analyse"
            else ""
        )
        raise FigureError(
            f"{figure.source}: {name} failed: {type(exc).__name__}: {first}{hint}; run with --debug "
            "for the traceback"
        ) from exc


# ----------------------------------------------------------------------------- a figure


@dataclass(frozen=True)
class Made:
    """What :func:`build_figure` did: the figure's files, and each stage it ran, in words (none:
    the figure was done already)."""

    files: list[Path]
    done: tuple[str, ...] = ()

    def line(self, name: str) -> str:
        """One line for ``name``: what was done, or that it was done already."""
        return f"{name}: {'; '.join(self.done) if self.done else 'up to date (data and drawing)'}"


def make_figure(
    figure: Figure | str,
    paths: Paths = Paths(),
    force: bool = False,
    runner: MemberRunner = run_batches_serial,
    limits: Limits | None = None,
) -> list[Path]:
    """All stages for one figure (a :class:`Figure`, or its number or name as for
    :func:`resolve_figure`); a figure done already (:func:`figure_done`) is kept.  Returns the
    files drawn (PNG, PDF and whatever else its ``plot`` writes)."""
    return build_figure(figure, paths, force, runner, limits).files


def build_figure(
    figure: Figure | str,
    paths: Paths = Paths(),
    force: bool = False,
    runner: MemberRunner = run_batches_serial,
    limits: Limits | None = None,
) -> Made:
    """:func:`make_figure`, saying what it did.  A figure is done when its derived dataset is
    stored, intact and of its key and its drawing was made from that dataset by the current
    code; otherwise the stage that is missing runs: the derived dataset is computed (its runs
    read from the cache, or simulated where they are not there or not theirs) when it is not
    stored, not intact or not its own, and the figure drawn when its drawing is not up to date or
    was drawn from other data (a derived dataset computed again to the same content keeps it)."""
    if isinstance(figure, str):
        figure = resolve_figure(figure, paths)
    key = derived_key(figure)
    path = derived_path(figure, paths, key)
    drawn = None if force else drawings.drawing(figure, paths, key)
    if drawn is not None and drawings.drawn_from_stored(figure, paths, drawn[1], key):
        return Made(drawn[0])
    done: list[str] = []
    stored = path.exists()
    t0 = time.perf_counter()
    derived, hit = analyse_figure(figure, paths, force=force, runner=runner, limits=limits)
    if not hit:
        done.append("computed its derived dataset" + ("" if stored or force else " (none was stored)"))
    seen = drawings.derived_stamp(path, derived)
    if drawn is not None and seen["sha256"] == (drawn[1].get("derived") or {}).get("sha256"):
        record = {**drawn[1], "derived": seen}
        atomic.write_text(drawings.record_path(figure, paths), json.dumps(record))
        done.append("kept its drawing (made from the same data)")
        return Made(drawn[0], tuple(done))
    files = plot_figure(figure, derived, paths)
    done.append("drew it")
    record = {
        "key": drawing_key(figure, paths, key),
        "derived": seen,
        "files": [drawings.file_stamp(Path(f)) for f in files],
        "seconds": time.perf_counter() - t0,
    }
    atomic.write_text(drawings.record_path(figure, paths), json.dumps(record))
    return Made(files, tuple(done))


def make_figures(
    figures: list[Figure],
    paths: Paths = Paths(),
    force: bool = False,
    runner: MemberRunner = run_batches_serial,
    limits: Limits | None = None,
    jobs: int = 1,
) -> Iterator[tuple[Figure, Made]]:
    """:func:`build_figure` of each figure, yielding (figure, what it did) in the order given.  With
    ``jobs`` > 1, that many worker processes make the figures at once (each figure's stages in
    one worker, its runs without progress bars: :func:`runners.quiet`; the figures that took
    longest when last made first, :func:`drawings.last_seconds`: :func:`pool.make_at_once`), and this process shows one bar over the
    figures.  Every module to make is imported and its scenario file read here first, so a broken
    one is said before any work starts, and workers forked from this process (where the
    platform forks) import nothing again and compile no kernel (:func:`warm.warm_numba` here).  What a worker raises is raised here, as
    :func:`make_figure` would have raised it; an interrupt cancels the figures not started.
    Figures done already (:func:`figure_done`) are kept here, without a worker; a
    figure with a timing stage (:mod:`pipeline.workflow.timing`) is made here after every other
    figure is done, so nothing runs beside its timings."""
    # one after the other, build_figure checks each figure itself; at once, the kept ones need no worker
    kept: dict[str, Made | None] = {}
    if not force and jobs > 1:
        kept = {f.name: None if (fs := figure_done(f, paths)) is None else Made(fs) for f in figures}
    todo = [f for f in figures if kept.get(f.name) is None and not f.timed]
    if jobs <= 1 or len(todo) <= 1:
        for f in figures:
            yield f, kept.get(f.name) or build_figure(f, paths, force=force, runner=runner, limits=limits)
        return
    yield from pool.make_at_once(figures, todo, kept, paths, force, runner, limits, jobs, build_figure)
