"""Figures made at once in worker processes (:func:`pipeline.workflow.stages.make_figures` with
``jobs`` > 1): each figure's stages in one worker, forked where the platform forks, after the
parent has imported every module to make, read its scenario file and compiled (or loaded) the
kernels the figures run, with what the workers inherit frozen (``gc.freeze``)."""

from __future__ import annotations

import functools
from collections.abc import Callable, Iterator
from concurrent.futures import Future
from pathlib import Path
from typing import Any

from pipeline.scenes.model import Limits
from pipeline.workflow.drawings import last_seconds
from pipeline.workflow.figures import Figure, find_figures
from pipeline.workflow.paths import Paths
from pipeline.workflow.runners import MemberRunner, quiet
from pipeline.workflow.warm import families_of, warm_numba

Build = Callable[..., Any]
"""``build(figure, paths, force=, runner=, limits=)``: what makes one figure and says what it did
(:func:`pipeline.workflow.stages.build_figure`; a module-level function, so that a spawned
worker finds it by name)."""


def make_at_once(
    figures: list[Figure],
    todo: list[Figure],
    kept: dict[str, Any],
    paths: Paths,
    force: bool,
    runner: MemberRunner,
    limits: Limits | None,
    jobs: int,
    build: Build,
) -> Iterator[tuple[Figure, Any]]:
    """``build`` of each figure, yielding (figure, what it did) in the order of ``figures``:
    those of ``todo`` in ``jobs`` worker processes at once (the longest when last made first:
    :func:`last_seconds`), the ones ``kept`` (figure name -> what it did: done already) as they
    are, and the others (those with a timing stage) here once the workers are idle; one bar over
    the figures of ``todo``.  What a worker raises is raised here; an interrupt cancels the
    figures not started."""
    import gc
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    from tqdm import tqdm

    for f in todo:
        _ = f.module, f.scenario
    # the kernels of every integrator the figures run, compiled (or loaded) here once: forked
    # workers inherit them, instead of each compiling the same ones at once
    warm_numba(families_of(m.scene for f in todo for g in f.scenario.groups.values() for m in g.members))
    # fork where there is fork: the command line's process has no threads yet at this point
    method = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
    # what the workers inherit (the libraries, the figures' modules) frozen (workflow.process):
    # ~0.4 s less CPU per worker for figures 1-7
    bar = tqdm(total=len(todo), desc="figures", unit="figure", leave=False, disable=None)  # terminal only
    pool: ProcessPoolExecutor | None = None
    gc.freeze()
    try:
        pool = ProcessPoolExecutor(
            min(jobs, len(todo)), mp_context=multiprocessing.get_context(method), initializer=_worker_start
        )
        work = quiet(runner)
        # the longest first (as last made), so that the workers end together: the last figures
        # to start are the shortest
        futures = {
            f.name: pool.submit(
                _make_in_worker, build, f.scenario_file.parent, f.name, paths, force, work, limits
            )
            for f in sorted(todo, key=lambda f: -last_seconds(f, paths))
        }
        for name, future in futures.items():  # the bar moves as each is done, in whatever order
            future.add_done_callback(functools.partial(_done, bar, name))
        for f in figures:
            if f.name in futures:
                yield f, futures[f.name].result()
            elif kept.get(f.name) is not None:
                yield f, kept[f.name]  # type: ignore[misc]
            else:  # a timing stage: once the workers are idle
                for future in futures.values():
                    future.result()
                bar.close()
                yield f, build(f, paths, force=force, runner=runner, limits=limits)
    finally:
        if pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)
        bar.close()
        gc.unfreeze()


def _worker_start() -> None:
    """Set up a worker process of :func:`make_at_once`: its collector's threshold
    (``process.collect_less``; a forked worker inherits it from ``python -m pipeline``,
    a spawned one or a worker of an in-process caller sets it here)."""
    from pipeline.workflow import process

    process.collect_less()


def _done(bar: Any, name: str, future: Future) -> None:
    """Move the figures' bar past ``name`` (called from the pool's thread as its work ends; a
    figure cancelled by an interrupt was not made)."""
    if not future.cancelled():
        bar.set_postfix_str(name, refresh=False)
        bar.update()


def _make_in_worker(
    build: Build,
    folder: Path,
    name: str,
    paths: Paths,
    force: bool,
    runner: MemberRunner,
    limits: Limits | None,
) -> Any:
    """``build`` in a worker process (of :func:`make_at_once`): the figure by its folder
    and name (a forked worker finds the parent's discovery, modules loaded, in its cache).  A
    failure goes back to the parent pickled; one that would not unpickle there (an exception
    class with its own constructor) goes back as a ``RuntimeError`` with its type and message."""
    import pickle

    try:
        return build(find_figures(folder).get(name), paths, force=force, runner=runner, limits=limits)
    except Exception as exc:
        try:
            pickle.loads(pickle.dumps(exc))
        except Exception:  # noqa: BLE001 -- whatever fails to round-trip is said, not lost
            raise RuntimeError(f"{type(exc).__name__}: {exc}") from None
        raise
