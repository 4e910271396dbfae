"""Command line: ``python -m pipeline {list,plan,figure,simulate,analyse,plot,report,gallery,snapshot,compare,schema}``.

Exit status: 0 success; 1 a run or a check failed (or was refused before it started: it would
not fit in memory or not finish in time); 2 bad input (a scenario file that does not validate,
an unknown figure, a figure module that breaks the contract, a bad option, a snapshot asked of a
tree that is not a commit); 130 interrupted.  Output cut short by its reader (``| head``)
ends the command quietly, with status 0.
Every failure is one or two lines on stderr saying what happened and what to do; ``--debug``
adds the traceback.
"""

from __future__ import annotations

import argparse
import functools
import os
import sys
import traceback
from pathlib import Path
from typing import TYPE_CHECKING

from pipeline import cli_options
from pipeline.failures import UsageError, describe, say_warnings
from pipeline.workflow.paths import REPO, Paths, check_writable

if TYPE_CHECKING:
    import xarray as xr

    from pipeline.scenes.model import Limits
    from pipeline.scenes.scenario import Scenario
    from pipeline.workflow.batches import Part
    from pipeline.workflow.runners import MemberRunner
    from pipeline.workflow.runs import Batch

# Each command imports what it uses when it runs, so ``--help``, ``list`` and ``plan`` start
# without the engine, xarray or matplotlib (tests/test_cli.py checks it).


SNAPSHOT_DIR = REPO / "docs" / "snapshot"


def _paths(args: argparse.Namespace, writes: tuple[str, ...] = ()) -> Paths:
    """The folders the options name; ``writes``: those the command writes to ("data", "out"),
    checked writable before it starts."""
    folders = {"--data": args.data, "--out": args.out, "--figures": args.figures}
    for flag, folder in folders.items():
        if Path(folder).exists() and not Path(folder).is_dir():
            made = "" if flag == "--figures" else " (it is created if missing)"
            raise UsageError(f"{flag} {folder} is a file, not a folder; give a folder{made}")
    if not Path(args.figures).is_dir():
        raise UsageError(f"--figures {args.figures}: no such folder; give the folder the figures are in")
    paths = Paths(data=Path(args.data), out=Path(args.out), figures=Path(args.figures))
    for name in writes:
        check_writable(getattr(paths, name))
    return paths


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


def cmd_list(args: argparse.Namespace) -> int:
    from pipeline.workflow.figures import figures_in

    for fig in figures_in(_paths(args).figures).figures:
        sc = fig.scenario
        print(f"{fig.name:16s} {fig.heading}")
        for name, g in sc.groups.items():
            dims = ", ".join(f"{d}[{len(v)}]" for d, v in g.dims.items())
            print(f"    {name:24s} {len(g.members):4d} run(s) {dims}")
    return 0


def cmd_plan(args: argparse.Namespace) -> int:
    from pipeline.engine import budget
    from pipeline.workflow import cache_keys, inventory, plan, timing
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
            lines, work, time, no = plan.group_lines(
                g, [next(hits) for _ in g.members], args.members, budgets
            )
            total_missing, seconds, refused = total_missing + work, seconds + time, refused + no
            if lines:
                print("\n".join(lines))
    print(
        f"left to simulate: ~{total_missing:.3g} grain-evaluations, ~{budget.duration(seconds)} "
        f"(at {budget.NS_PER_GRAIN_EVALUATION} ns per grain-evaluation)"
        + (f"; {refused} run(s) would be refused" if refused else "")
    )
    return 0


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
    from pipeline.workflow.clusters import default_workers, free_cpus

    paths = _paths(args, writes=("data", "out"))
    figures = [targets.resolve_figure(t, paths) for t in _targets(args, paths)]
    runner = _runner(args)
    jobs = args.jobs
    serial = runner is runners.run_batches_serial
    if jobs is None:  # default: figures at once on the free CPUs, unless a dask cluster runs the sweeps
        jobs = free_cpus(default_workers()) if serial else 1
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


def cmd_simulate(args: argparse.Namespace) -> int:
    from pipeline.workflow import stages, targets

    paths = _paths(args, writes=("data",))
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


def _say_stored(
    scenario: Scenario, paths: Paths, lines: list[str], batch: Batch, ds: xr.Dataset | Part
) -> None:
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

    paths = _paths(args, writes=("data",))
    for t in args.targets:
        fig = targets.resolve_figure(t, paths)
        _, hit = stages.analyse_figure(
            fig, paths, force=args.force, runner=_runner(args), limits=_limits(args)
        )
        print(f"{cache_keys.derived_path(fig, paths)} ({'cached' if hit else 'computed'})")
    return 0


def cmd_plot(args: argparse.Namespace) -> int:
    from pipeline.workflow import cache_keys, inventory, stages, targets

    paths = _paths(args, writes=("out",))
    for t in args.targets:
        fig = targets.resolve_figure(t, paths)
        ds = inventory.cached_derived(fig, paths)
        if ds is None:
            print(
                f"error: no valid derived dataset for {t} at {cache_keys.derived_path(fig, paths)}; "
                f"run `analyse {t}` first",
                file=sys.stderr,
            )
            return 1
        for f in stages.plot_figure(fig, ds, paths):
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
    from pipeline.publish.claims import evaluate_claims, found_claims
    from pipeline.publish.report import failing, write_results
    from pipeline.workflow import targets

    paths = _paths(args, writes=("data", "out"))
    figures = targets.collection(paths)
    read = dict.fromkeys(s for c in found_claims(figures) for s in c.stems())
    _say_computing("report", [f for f in figures.figures if f.name in read], paths)
    results = evaluate_claims(paths)
    path, ok = write_results(results, paths)
    print(path)
    if not ok:  # the report says why at length; the command says which, in one line
        bad = [f"{r.claim.id} ({r.status})" for r in failing(results)]
        shown = ", ".join(bad[:5]) + (f" and {len(bad) - 5} more" if len(bad) > 5 else "")
        print(f"report: FAIL: {shown or 'no claim evaluated'}; the reasons are in {path}", file=sys.stderr)
    return 0 if ok else 1


def cmd_gallery(args: argparse.Namespace) -> int:
    from pipeline.publish.page import write_gallery
    from pipeline.workflow import targets

    paths = _paths(args, writes=("data", "out"))
    _say_computing("gallery", [f for f in targets.collection(paths).figures if f.page_computes], paths)
    print(write_gallery(paths))
    return 0


def cmd_snapshot(args: argparse.Namespace) -> int:
    from pipeline.publish.snapshot import SnapshotError, size_bytes, update_readme, write_snapshot

    try:
        written = write_snapshot(Path(args.out), Path(args.to), repo=REPO)
    except SnapshotError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"{args.to}: {len(written)} files, {size_bytes(Path(args.to)) / 1e6:.2f} MB")
    if Path(args.to).resolve() == SNAPSHOT_DIR.resolve() and update_readme(REPO / "README.md", SNAPSHOT_DIR):
        print(f"{REPO / 'README.md'}: results table updated")  # the committed snapshot: its table too
    return 0


def cmd_compare(args: argparse.Namespace) -> int:
    from pipeline.store.compare import Comparison, compare_stores, figures_held

    for folder in (args.before, args.after):
        if not (Path(folder) / "derived").is_dir():
            raise UsageError(
                f"{folder}: not a data folder (no derived/ in it); give two data folders, such as "
                "data and another run's --data"
            )
    held = figures_held(Path(args.before), Path(args.after))
    unknown = [name for name in args.figures_compared if name not in held]
    if unknown:
        raise UsageError(
            f"no figure {', '.join(unknown)} in either data folder (they hold: {', '.join(held)})"
        )
    results = compare_stores(Path(args.before), Path(args.after), args.figures_compared or None)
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


def build_parser() -> argparse.ArgumentParser:
    from pipeline.workflow.plan import LISTED

    p = cli_options.Parser(
        prog="python -m pipeline",
        description=__doc__.splitlines()[0],
        epilog="Exit status: 0 success; 1 a run or a check failed or was refused before it "
        "started; 2 bad input; 130 interrupted.",
    )
    cli_options.global_options(p, defaults=True)
    common = argparse.ArgumentParser(add_help=False)
    cli_options.global_options(common, defaults=False)
    sub = p.add_subparsers(dest="command", required=True, parser_class=cli_options.sub_parser(common))
    sub.add_parser("list", help="figures, their scenes and sweep sizes").set_defaults(func=cmd_list)
    pl = sub.add_parser("plan", help="what would be computed and what is cached, without running")
    pl.add_argument("targets", nargs="*", help="figure numbers, stems or scenario files (default: all)")
    pl.add_argument(
        "--members",
        action="store_true",
        help=f"a line for every member (default: for sweeps of more than {LISTED} members, a "
        "summary and the refused ones)",
    )
    cli_options.budget_options(pl)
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
            type=cli_options.workers,
            default=None,
            help="run sweeps on a local dask cluster of N workers (at most the CPUs available)",
        )
        if func is cmd_figure:
            sp.add_argument(
                "--jobs",
                type=cli_options.workers,
                default=None,
                help="figures made at once, each in a worker process (default: the CPUs not already "
                "busy, i.e. the CPUs less the 1-minute load average; 1 with --workers or --scheduler; "
                "1: one after the other)",
            )
        cli_options.budget_options(sp)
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
    cp.add_argument(
        "figures_compared",
        nargs="*",
        metavar="FIGURE",
        help="the figures to compare, by name (fig7, work_precision; default: every one either holds)",
    )
    cp.add_argument(
        "--atol",
        type=cli_options.tolerance,
        default=0.0,
        help="largest absolute difference allowed (default 0)",
    )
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


def _close_clusters() -> None:
    """Close the dask clusters the command started, before it returns rather than at exit: a
    Ctrl-C while they close is then the error boundary's (status 130), not a traceback of an
    exit handler's (and a LocalCluster interrupted mid-close could hang the exit)."""
    clusters = sys.modules.get("pipeline.workflow.clusters")
    if clusters is not None:
        clusters.close_all()


def main(argv: list[str] | None = None) -> int:
    """Run a command; the one place failures become messages and exit statuses."""
    args = build_parser().parse_args(argv)
    say_warnings()
    try:
        try:
            return args.func(args)
        finally:
            _close_clusters()
    except KeyboardInterrupt:
        if args.debug:
            traceback.print_exc()
        else:  # objects the interrupt left half-built (numba's, mid-compile) complain at exit
            sys.unraisablehook = lambda unraisable: None
        print("interrupted; what was finished is kept (no half-written file is left)", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader of the output has gone (`| head`): nothing to say
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # the exit's flush too
        return 0
    except Exception as exc:  # noqa: BLE001 -- the error boundary: every failure becomes a message
        if args.debug:
            traceback.print_exc()
        code, message = describe(exc)
        print(message, file=sys.stderr)
        return code
