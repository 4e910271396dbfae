"""Command line: ``python -m pipeline {list,plan,figure,simulate,analyse,plot,report,gallery,snapshot,compare,schema}``.

Exit status: 0 success; 1 a run or a check failed (or was refused before it started: it would
not fit in memory or not finish in time); 2 bad input (a scenario file that does not validate,
an unknown figure, a figure module that breaks the contract, a bad option, a snapshot asked of a
tree that is not a commit); 130 interrupted.
Every failure is one or two lines on stderr saying what happened and what to do; ``--debug``
adds the traceback.
"""

from __future__ import annotations

import argparse
import errno
import functools
import logging
import os
import sys
import traceback
from pathlib import Path
from typing import TYPE_CHECKING

from pipeline.workflow.paths import DATA, FIGURES, OUT, REPO, Paths

if TYPE_CHECKING:
    from collections.abc import Callable

    import xarray as xr

    from pipeline.engine.budget import Budget, Estimate
    from pipeline.scenes.model import Limits, Scene
    from pipeline.scenes.scenario import Scenario, SceneGroup
    from pipeline.workflow.runners import MemberRunner
    from pipeline.workflow.runs import Batch

# Each command imports what it uses when it runs, so ``--help``, ``list`` and ``plan`` start
# without the engine, xarray or matplotlib (tests/test_cli.py checks it).


class UsageError(ValueError):
    """A command-line option that cannot be used (exit status 2)."""


SNAPSHOT_DIR = REPO / "docs" / "snapshot"


def _paths(args: argparse.Namespace) -> Paths:
    folders = {"--data": args.data, "--out": args.out, "--figures": args.figures}
    for flag, folder in folders.items():
        if Path(folder).exists() and not Path(folder).is_dir():
            raise UsageError(
                f"{flag} {folder} is a file, not a folder; give a folder (it is created if missing)"
            )
    return Paths(data=Path(args.data), out=Path(args.out), figures=Path(args.figures))


def _limits(args: argparse.Namespace) -> Limits:
    """The budgets the command line sets (None: the scenes' own, else the defaults)."""
    from pipeline.scenes.model import Limits

    return Limits(
        memory_gb=getattr(args, "max_memory_gb", None),
        wall_time_s=float("inf") if getattr(args, "allow_long", False) else None,
    )


def _runner(args: argparse.Namespace) -> MemberRunner:
    address = getattr(args, "scheduler", None) or os.environ.get("DASK_SCHEDULER_ADDRESS")
    workers = getattr(args, "workers", None)
    if address is None and workers is None:
        from pipeline.workflow.runners import run_batches_serial

        return run_batches_serial
    from pipeline.workflow.clusters import default_workers
    from pipeline.workflow.sweep import dask_runner

    if address is None and workers is not None and workers > default_workers():
        print(
            f"warning: --workers {workers} is more than the {default_workers()} CPU(s) this process "
            f"may use; using {default_workers()}",
            file=sys.stderr,
        )
        workers = default_workers()
    return dask_runner(address=address, workers=workers)


def _workers(text: str) -> int:
    """``--workers``: a whole number of at least 1."""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"must be a whole number of worker processes, not {text!r}"
        ) from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, not {n}")
    return n


def _positive(text: str) -> float:
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, not {text!r}") from None
    if not (x > 0 and x < float("inf")):
        raise argparse.ArgumentTypeError(f"must be a positive number, not {text!r}")
    return x


def cmd_list(args: argparse.Namespace) -> int:
    from pipeline.workflow.figures import find_figures

    for fig in find_figures(_paths(args).figures).figures:
        sc = fig.scenario
        print(f"{fig.name:16s} {fig.heading}")
        for name, g in sc.groups.items():
            dims = ", ".join(f"{d}[{len(v)}]" for d, v in g.dims.items())
            print(f"    {name:24s} {len(g.members):4d} run(s) {dims}")
    return 0


PLAN_LISTED = 20
"""``plan`` lists each member of a group of at most this many; a larger sweep gets a summary line
(and its refused members, the first :data:`PLAN_REFUSED_SHOWN` of them), all with ``--members``."""
PLAN_REFUSED_SHOWN = 10


def cmd_plan(args: argparse.Namespace) -> int:
    from pipeline.engine import budget
    from pipeline.workflow import cache_keys, inventory, timing
    from pipeline.workflow.targets import resolve_scenario

    paths = _paths(args)
    limits = _limits(args)
    targets = _targets(args, paths)
    budgets = functools.partial(
        budget.budget_of,
        memory_gb=limits.memory_gb,
        wall_time_s=limits.wall_time_s,
        available=budget.available_memory(),
    )
    total_missing = seconds = 0.0
    refused = 0
    for t in targets:
        sc, fig = resolve_scenario(t, paths)
        derived = (
            ""
            if fig is None
            else (f": derived data {'cached' if inventory.derived_stored(fig, paths) else 'to compute'}")
        )
        if fig is not None and fig.timed:
            key = timing.timings_key(fig, cache_keys.raw_keys(fig))
            stored = inventory.stored_key(timing.timings_path(fig, paths, key)) == key
            derived += f"; timings {'cached' if stored else 'to measure'}"
        print(f"{sc.file.name}{derived}")
        hits = iter(inventory.cached_members(sc, paths))
        for g in sc.groups.values():
            lines, work, time, no = _plan_group(g, [next(hits) for _ in g.members], args.members, budgets)
            total_missing, seconds, refused = total_missing + work, seconds + time, refused + no
            if lines:
                print("\n".join(lines))
    print(
        f"left to simulate: ~{total_missing:.3g} grain-evaluations, ~{budget.duration(seconds)} "
        f"(at {budget.NS_PER_GRAIN_EVALUATION} ns per grain-evaluation)"
        + (f"; {refused} run(s) would be refused" if refused else "")
    )
    return 0


def _plan_group(
    g: SceneGroup, hits: list[bool], every: bool, budgets: Callable[[Scene], Budget]
) -> tuple[list[str], float, float, int]:
    """``plan``'s lines for one group (``hits``: whether each member is cached), the
    grain-evaluations and seconds left to compute and the members refused.  A line per member
    when ``every`` or the group is small; else one summary line, cached members not estimated,
    then the first refused members and how many more."""
    from pipeline.engine import budget

    listed = every or len(g.members) <= PLAN_LISTED
    lines: list[str] = []
    work = seconds = memory = 0.0
    refused, dts, integrators = 0, [], set()
    for m, cached in zip(g.members, hits, strict=True):
        if cached and not listed:
            continue
        est = budget.estimate(m.scene)
        why = budget.refusal(m.scene, est, budgets(m.scene))
        if cached:
            lines.append(_plan_line(m.scene.name, cached, m.scene.method.integrator, est, why))
            continue
        work += est.grain_evaluations
        seconds += est.seconds
        refused += why is not None
        if listed or (why is not None and refused <= PLAN_REFUSED_SHOWN):
            lines.append(_plan_line(m.scene.name, cached, m.scene.method.integrator, est, why))
        memory = max(memory, est.memory_bytes)
        dts.append(est.dt)
        integrators.add(m.scene.method.integrator)
    if listed:
        return lines, work, seconds, refused
    todo = len(dts)
    left = (
        f"; {'/'.join(sorted(integrators))} dt={min(dts):.3g}..{max(dts):.3g}, ~{work:.2g} "
        f"grain-evaluations, ~{budget.duration(seconds)}, ~{budget.size(memory)} each at most"
        if todo
        else ""
    )
    shape = " x ".join(f"{d} {len(v)}" for d, v in g.dims.items())
    head = (
        f"    {g.name}: {len(g.members)} members ({shape}): {len(g.members) - todo} cached, "
        f"{todo} to compute{left} (plan --members lists each)"
    )
    more = refused - min(refused, PLAN_REFUSED_SHOWN)
    tail = [f"    ... and {more} more refused member(s) of {g.name}"] if more else []
    return [head, *lines, *tail], work, seconds, refused


def _plan_line(name: str, cached: bool, integrator: str, est: Estimate, why: str | None) -> str:
    """One member's line of ``plan``: cached or not, its step and its estimated cost."""
    from pipeline.engine import budget

    return (
        f"    {name:40s} {'cached' if cached else 'to compute':10s} {integrator:6s} dt={est.dt:.3g} "
        f"~{est.grain_evaluations:.2g} grain-evaluations, ~{budget.duration(est.seconds)}, "
        f"~{budget.size(est.memory_bytes)}" + ("" if why is None else f"  REFUSED: {why}")
    )


def _targets(args: argparse.Namespace, paths: Paths) -> list[str]:
    """The named targets, or every figure but those whose other code does not load (said)."""
    if args.targets:
        return args.targets
    from pipeline.workflow import targets

    names, skipped = targets.default_targets(paths)
    for name, why in skipped.items():
        print(f"{name}: skipped: {why}", file=sys.stderr)
    return names


def cmd_figure(args: argparse.Namespace) -> int:
    from pipeline.workflow import runners, stages, targets
    from pipeline.workflow.clusters import default_workers

    paths = _paths(args)
    figures = [targets.resolve_figure(t, paths) for t in _targets(args, paths)]
    runner = _runner(args)
    jobs = args.jobs
    serial = runner is runners.run_batches_serial
    if jobs is None:  # default: figures at once on the free CPUs, unless a dask cluster runs the sweeps
        jobs = _free_cpus(default_workers()) if serial else 1
    elif jobs > 1 and not serial:
        raise UsageError(
            "--jobs above 1 runs figures in worker processes; with --workers or --scheduler use --jobs 1"
        )
    made = stages.make_figures(
        figures, paths, force=args.force, runner=runner, limits=_limits(args), jobs=jobs
    )
    named = bool(args.targets)
    for fig, what in made:
        print(what.line(fig.name), file=sys.stderr, flush=True)
        for f in what.files:
            print(f, flush=True)
        if named:  # a figure asked for by name: its own numbers and claims
            from pipeline.publish.summary import figure_summary

            for line in figure_summary(fig, paths):
                print(f"  {line}", flush=True)
    return 0


def _free_cpus(cpus: int) -> int:
    """The CPUs not already busy: ``cpus`` less the whole part of the 1-minute load average, at
    least 1 (on a machine other work keeps busy, figures made at once only share the same CPU)."""
    try:
        load = os.getloadavg()[0]
    except OSError:  # not available on this platform
        load = 0.0
    return max(1, cpus - int(load))


def cmd_simulate(args: argparse.Namespace) -> int:
    from pipeline.workflow import stages, targets

    paths = _paths(args)
    for t in args.targets:
        sc, _ = targets.resolve_scenario(t, paths)
        landed: list[str] = []
        stages.simulate_scenario(
            sc,
            paths,
            force=args.force,
            runner=_runner(args),
            limits=_limits(args),
            stored=functools.partial(_say_stored, sc, paths, landed),
            combined=False,  # stored, not analysed: no Dataset is built of a run just written
        )
        print("\n".join(landed), flush=True)
    return 0


def _say_stored(scenario: Scenario, paths: Paths, lines: list[str], batch: Batch, ds: xr.Dataset) -> None:
    """Append to ``lines`` where ``batch`` is stored, from the keys its dataset carries (a
    sweep's ``member_key``, a single run's ``store_key``): no key is computed again."""
    from pipeline.store.netcdf import KEY_ATTR
    from pipeline.workflow import batches, cache_keys

    if batch.sweep:
        keys = batches.keys_of(ds)
        path, runs = cache_keys.batch_path(scenario, batch, paths, keys), f"{len(keys)} run(s)"
    else:
        path = cache_keys.member_path(scenario, batch.members[0], paths, key=ds.attrs[KEY_ATTR])
        runs = "1 run"
    lines.append(f"{path} ({batch.group}: {runs})")


def cmd_analyse(args: argparse.Namespace) -> int:
    from pipeline.workflow import cache_keys, stages, targets

    for t in args.targets:
        fig = targets.resolve_figure(t, _paths(args))
        _, hit = stages.analyse_figure(
            fig, _paths(args), force=args.force, runner=_runner(args), limits=_limits(args)
        )
        print(f"{cache_keys.derived_path(fig, _paths(args))} ({'cached' if hit else 'computed'})")
    return 0


def cmd_plot(args: argparse.Namespace) -> int:
    from pipeline.workflow import cache_keys, inventory, stages, targets

    for t in args.targets:
        fig = targets.resolve_figure(t, _paths(args))
        ds = inventory.cached_derived(fig, _paths(args))
        if ds is None:
            print(
                f"error: no valid derived dataset for {t} at {cache_keys.derived_path(fig, _paths(args))}; "
                f"run `analyse {t}` first",
                file=sys.stderr,
            )
            return 1
        for f in stages.plot_figure(fig, ds, _paths(args)):
            print(f)
    return 0


def _say_computing(command: str, figures: list, paths: Paths) -> None:
    """Say which of ``figures`` (the ones ``command`` reads, computing what is missing) have no
    derived dataset stored intact, so that the command computes them."""
    from pipeline.workflow import inventory

    todo = inventory.not_stored(figures, paths)
    if todo:
        names = ", ".join(f.name for f in todo)
        print(
            f"{command}: computing the derived data of {names} (missing from the cache, or there but not usable)",
            file=sys.stderr,
            flush=True,
        )


def cmd_report(args: argparse.Namespace) -> int:
    from pipeline.publish.claims import found_claims
    from pipeline.publish.report import write_report
    from pipeline.workflow import targets

    paths = _paths(args)
    figures = targets.collection(paths)
    read = dict.fromkeys(s for c in found_claims(figures) for s in c.stems())
    _say_computing("report", [f for f in figures.figures if f.name in read], paths)
    path, ok = write_report(paths)
    print(path)
    return 0 if ok else 1


def cmd_gallery(args: argparse.Namespace) -> int:
    from pipeline.publish.page import write_gallery
    from pipeline.workflow import targets

    paths = _paths(args)
    _say_computing("gallery", [f for f in targets.collection(paths).figures if f.page_computes], paths)
    print(write_gallery(paths))
    return 0


def cmd_snapshot(args: argparse.Namespace) -> int:
    from pipeline.publish.snapshot import SnapshotError, size_bytes, write_snapshot

    try:
        written = write_snapshot(Path(args.out), Path(args.to), repo=REPO)
    except SnapshotError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"{args.to}: {len(written)} files, {size_bytes(Path(args.to)) / 1e6:.2f} MB")
    if Path(args.to).resolve() == SNAPSHOT_DIR.resolve():  # the committed snapshot: the README's table too
        import json

        from pipeline.publish.snapshot import with_results
        from pipeline.store import atomic

        readme = REPO / "README.md"
        text = readme.read_text(encoding="utf-8")
        new = with_results(text, json.loads((SNAPSHOT_DIR / "claims.json").read_text(encoding="utf-8")))
        if new != text:
            atomic.write_text(readme, new)
            print(f"{readme}: results table updated")
    return 0


def cmd_compare(args: argparse.Namespace) -> int:
    from pipeline.store.compare import Comparison, compare_stores

    results = compare_stores(Path(args.before), Path(args.after))
    worst, clean = 0.0, bool(results)
    for r in results:
        print(r.line() if isinstance(r, Comparison) else r)
        if not isinstance(r, Comparison):
            clean = False
            continue
        worst = max(worst, r.largest)
        clean &= not (r.only_before or r.only_after or r.mismatched)
    print(f"largest difference over all: {worst:.3g}")
    return 0 if clean and worst <= args.atol else 1


def cmd_schema(args: argparse.Namespace) -> int:
    from pipeline.scenes import schema

    print(schema.scene_reference() if args.reference else schema.schema_text(), end="")
    return 0


def _budget_options(sp: argparse.ArgumentParser) -> None:
    sp.add_argument(
        "--allow-long",
        action="store_true",
        help="start runs estimated to take longer than their wall-time budget "
        "(a scene's limits.wall_time_s, else the default; `plan` shows each run's estimate)",
    )
    sp.add_argument(
        "--max-memory-gb",
        type=_positive,
        default=None,
        help="memory a run may take (default: the scene's limits.memory_gb, else half the memory available)",
    )


def _global_options(p: argparse.ArgumentParser, defaults: bool) -> None:
    """The options every command takes, before or after its name: on the main parser with their
    defaults, on each subcommand's with none (``SUPPRESS``), so one given after the command
    overrides and one not given there leaves the main parser's value."""

    def default(value: object) -> object:
        return value if defaults else argparse.SUPPRESS

    p.add_argument(
        "--debug", action="store_true", default=default(False), help="show the traceback of a failure"
    )
    p.add_argument("--data", default=default(str(DATA)), help="dataset folder (default: data/)")
    p.add_argument("--out", default=default(str(OUT)), help="figure folder (default: figures/out/)")
    p.add_argument(
        "--figures",
        default=default(str(FIGURES)),
        help="folder the figures are found in (default: figures/)",
    )


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m pipeline",
        description=__doc__.splitlines()[0],
        epilog="Exit status: 0 success; 1 a run or a check failed or was refused before it "
        "started; 2 bad input; 130 interrupted.",
    )
    _global_options(p, defaults=True)
    common = argparse.ArgumentParser(add_help=False)
    _global_options(common, defaults=False)
    sub = p.add_subparsers(dest="command", required=True, parser_class=_sub_parser(common))
    sub.add_parser("list", help="figures, their scenes and sweep sizes").set_defaults(func=cmd_list)
    pl = sub.add_parser("plan", help="what would be computed and what is cached, without running")
    pl.add_argument("targets", nargs="*", help="figure numbers, stems or scenario files (default: all)")
    pl.add_argument(
        "--members",
        action="store_true",
        help=f"a line for every member (default: for sweeps of more than {PLAN_LISTED} members, a "
        "summary and the refused ones)",
    )
    _budget_options(pl)
    pl.set_defaults(func=cmd_plan)
    for name, func, help_ in (
        ("figure", cmd_figure, "regenerate figures (all stages; default: every figure)"),
        ("simulate", cmd_simulate, "stage 1: scenes (a figure or any scenario file) -> raw datasets"),
        ("analyse", cmd_analyse, "stage 2: raw -> derived dataset"),
    ):
        sp = sub.add_parser(name, help=help_)
        sp.add_argument(
            "targets",
            nargs="*" if name == "figure" else "+",
            help="figure numbers, stems or scenario files" + (" (default: all)" if name == "figure" else ""),
        )
        sp.add_argument("--force", action="store_true", help="recompute even what is cached")
        sp.add_argument(
            "--scheduler",
            default=None,
            help="dask scheduler address for sweeps (default: $DASK_SCHEDULER_ADDRESS or serial)",
        )
        sp.add_argument(
            "--workers",
            type=_workers,
            default=None,
            help="run sweeps on a local dask cluster of N workers (at most the CPUs available)",
        )
        if func is cmd_figure:
            sp.add_argument(
                "--jobs",
                type=_workers,
                default=None,
                help="figures made at once, each in a worker process (default: the CPUs not already "
                "busy, i.e. the CPUs less the 1-minute load average; 1 with --workers or --scheduler; "
                "1: one after the other)",
            )
        _budget_options(sp)
        sp.set_defaults(func=func)
    pp = sub.add_parser("plot", help="stage 3: derived dataset -> figure PNG and PDF")
    pp.add_argument("targets", nargs="+", help="figure numbers or stems")
    pp.set_defaults(func=cmd_plot)
    sub.add_parser("report", help="write the replication report").set_defaults(func=cmd_report)
    sub.add_parser(
        "gallery", help="write the figure page (figures beside captions and numbers)"
    ).set_defaults(func=cmd_gallery)
    cp = sub.add_parser(
        "compare",
        help="compare two data folders' derived datasets variable by variable (exit 1 if they differ)",
    )
    cp.add_argument("before", help="a data folder (holding derived/)")
    cp.add_argument("after", help="another data folder")
    cp.add_argument("--atol", type=float, default=0.0, help="largest absolute difference allowed (default 0)")
    cp.set_defaults(func=cmd_compare)
    sn = sub.add_parser("snapshot", help="copy the page, report and compact PNGs into docs/snapshot/")
    sn.add_argument("--to", default=str(SNAPSHOT_DIR), help="snapshot folder (default: docs/snapshot/)")
    sn.set_defaults(func=cmd_snapshot)
    sc = sub.add_parser(
        "schema",
        help="print the JSON Schema of the scenario files (kept as figures/scene.schema.json)",
    )
    sc.add_argument(
        "--reference",
        action="store_true",
        help="print the reference of every scene key instead, as Markdown (kept as docs/scenes.md)",
    )
    sc.set_defaults(func=cmd_schema)
    return p


def _sub_parser(common: argparse.ArgumentParser) -> type[argparse.ArgumentParser]:
    """The class of the subcommands' parsers: each takes the options of ``common`` too."""

    class SubParser(argparse.ArgumentParser):
        def __init__(self, *args: object, **kwargs: object) -> None:
            kwargs.setdefault("parents", [common])
            super().__init__(*args, **kwargs)

    return SubParser


_SPACE = {errno.ENOSPC, errno.EDQUOT}
_PERMISSION = {errno.EACCES, errno.EPERM, errno.EROFS}

_FAILURES = (
    ("pipeline.scenes.issues", "ScenarioError", 2, "error"),
    ("pipeline.workflow.figures", "FigureError", 2, "error"),
    ("pipeline.store.variables", "DeclarationError", 2, "error"),
    ("pipeline.engine.budget", "BudgetError", 1, "error"),
    ("pipeline.engine.outcome", "SimulationError", 1, "run failed"),
    ("pipeline.workflow.sweep_tasks", "SweepError", 1, "sweep failed"),
    ("pipeline.workflow.clusters", "ClusterError", 1, "dask failed"),
)
"""The library's failures, in the order they are told apart (a budget refusal is a
``SimulationError`` too): (module, class, exit status, message prefix).  A class is looked up
only in a module already imported -- an exception of a module never imported cannot have been
raised -- so telling failures apart imports nothing, even when an import is what failed."""


def _failure(exc: BaseException) -> tuple[int, str] | None:
    if isinstance(exc, UsageError):
        return 2, "error"
    for module, name, code, prefix in _FAILURES:
        cls = getattr(sys.modules.get(module), name, None)
        if cls is not None and isinstance(exc, cls):
            return code, prefix
    return None


def describe(exc: BaseException) -> tuple[int, str]:
    """Exit status and the message for a failure (see the module docstring)."""
    if (known := _failure(exc)) is not None:
        return known[0], f"{known[1]}: {exc}"
    if isinstance(exc, MemoryError):
        return 1, "out of memory; record less, or raise the budget only if the machine has the memory"
    if isinstance(exc, OSError):
        where = exc.filename or "?"
        if exc.errno in _SPACE:
            return (
                1,
                f"no space left on the device holding {where}; free space there or give --data/--out elsewhere",
            )
        if exc.errno in _PERMISSION:
            return (
                1,
                f"permission denied: {where}; make it writable or give --data/--out a folder you may write",
            )
        return 1, f"error: {exc.strerror or exc}: {where}"
    first = (str(exc).splitlines() or [""])[0]
    return 1, f"internal error: {type(exc).__name__}: {first} (run with --debug for the traceback)"


class _Lines(logging.Handler):
    """The library's warnings (a file set aside and recomputed, ...) as whole lines on stderr,
    written above a progress bar that is showing (``tqdm.write``) rather than onto it."""

    def emit(self, record: logging.LogRecord) -> None:
        try:
            from tqdm import tqdm

            tqdm.write(self.format(record), file=sys.stderr)
        except Exception:  # noqa: BLE001 -- logging must never break the command
            self.handleError(record)


def _say_warnings() -> None:
    """Route the ``pipeline`` loggers' warnings through :class:`_Lines` (once per process)."""
    logger = logging.getLogger("pipeline")
    if not any(isinstance(h, _Lines) for h in logger.handlers):
        handler = _Lines(logging.WARNING)
        logger.addHandler(handler)


def main(argv: list[str] | None = None) -> int:
    """Run a command; the one place failures become messages and exit statuses."""
    args = build_parser().parse_args(argv)
    _say_warnings()
    try:
        return args.func(args)
    except KeyboardInterrupt:
        if args.debug:
            traceback.print_exc()
        print("interrupted; what was finished is kept (no half-written file is left)", file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 -- the error boundary: every failure becomes a message
        if args.debug:
            traceback.print_exc()
        code, message = describe(exc)
        print(message, file=sys.stderr)
        return code
