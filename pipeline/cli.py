"""Command line: ``python -m pipeline {list,plan,run,figure,simulate,analyse,plot,report,gallery,snapshot}``.

Exit status: 0 success; 1 a run or a check failed; 2 bad input (a scenario file that does not
validate, an unknown figure, a figure module that breaks the contract).
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from pipeline.engine.outcome import SimulationError
from pipeline.engine.simulate import max_steps, resolve_dt
from pipeline.scenes.issues import ScenarioError
from pipeline.store.variables import DeclarationError
from pipeline.workflow import stages
from pipeline.workflow.figures import FigureError
from pipeline.workflow.sweep import SweepError

SNAPSHOT_DIR = stages.REPO / "docs" / "snapshot"


def _paths(args: argparse.Namespace) -> stages.Paths:
    return stages.Paths(data=Path(args.data), out=Path(args.out), figures=Path(args.figures))


def _runner(args: argparse.Namespace) -> stages.MemberRunner:
    address = getattr(args, "scheduler", None) or os.environ.get("DASK_SCHEDULER_ADDRESS")
    workers = getattr(args, "workers", None)
    if address is None and not workers:
        return stages.run_members_serial
    from pipeline.workflow.sweep import dask_runner

    return dask_runner(address=address, workers=workers)


def cmd_list(args: argparse.Namespace) -> int:
    for fig in stages.collection(_paths(args)).figures:
        sc = fig.scenario
        print(f"{fig.name:16s} {fig.heading}")
        for name, g in sc.groups.items():
            dims = ", ".join(f"{d}[{len(v)}]" for d, v in g.dims.items())
            print(f"    {name:24s} {len(g.members):4d} run(s) {dims}")
    return 0


NS_PER_GRAIN_EVALUATION = 3.0
"""Cost of one force evaluation per grain with recording, measured by ``nox -s bench`` on a
2-core machine (2.3 ns bare, ~3 ns with peaks); the plan's time estimate uses it."""


def cmd_plan(args: argparse.Namespace) -> int:
    from pipeline.engine.integrators import INTEGRATORS

    paths = _paths(args)
    targets = args.targets or stages.collection(paths).names()
    total_missing = 0.0
    for t in targets:
        sc, fig = stages.resolve_scenario(t, paths)
        derived = (
            ""
            if fig is None
            else (f": derived data {'cached' if stages.derived_path(fig, paths).exists() else 'to compute'}")
        )
        print(f"{sc.file.name}{derived}")
        for m in (m for g in sc.groups.values() for m in g.members):
            p = stages.member_path(sc, m, paths)
            dt = resolve_dt(m.scene)
            integ = INTEGRATORS.get(m.scene.method.integrator)
            evals = integ.force_evals if integ else 12  # dop853: ~12 evaluations per accepted step
            work = max_steps(m.scene, dt) * evals * (m.scene.chain.grains + m.scene.strikers.count)
            state = "cached" if p.exists() else "to compute"
            total_missing += 0 if p.exists() else work
            print(
                f"    {m.scene.name:40s} {state:10s} {m.scene.method.integrator:6s} dt={dt:.3g} "
                f"~{work:.2g} grain-evaluations"
            )
    seconds = total_missing * NS_PER_GRAIN_EVALUATION * 1e-9
    print(
        f"left to simulate: ~{total_missing:.3g} grain-evaluations, ~{seconds:.1f} s "
        f"(an upper bound for runs that stop at a front)"
    )
    return 0


def cmd_figure(args: argparse.Namespace) -> int:
    paths = _paths(args)
    targets = args.targets or stages.collection(paths).names()
    for t in targets:
        files = stages.make_figure(
            stages.resolve_figure(t, paths), paths, force=args.force, runner=_runner(args)
        )
        for f in files:
            print(f)
    return 0


def cmd_simulate(args: argparse.Namespace) -> int:
    for t in args.targets:
        sc, _ = stages.resolve_scenario(t, _paths(args))
        raws = stages.simulate_scenario(sc, _paths(args), force=args.force, runner=_runner(args))
        for name, ds in raws.items():
            print(f"{sc.file.stem}/{name}: {dict(ds.sizes)}")
    return 0


def cmd_analyse(args: argparse.Namespace) -> int:
    for t in args.targets:
        fig = stages.resolve_figure(t, _paths(args))
        _, hit = stages.analyse_figure(fig, _paths(args), force=args.force, runner=_runner(args))
        print(f"{stages.derived_path(fig, _paths(args))} ({'cached' if hit else 'computed'})")
    return 0


def cmd_plot(args: argparse.Namespace) -> int:
    for t in args.targets:
        fig = stages.resolve_figure(t, _paths(args))
        ds = stages.cached_derived(fig, _paths(args))
        if ds is None:
            print(
                f"error: no valid derived dataset for {t} at {stages.derived_path(fig, _paths(args))}; "
                f"run `analyse {t}` first",
                file=sys.stderr,
            )
            return 1
        for f in stages.plot_figure(fig, ds, _paths(args)):
            print(f)
    return 0


def cmd_report(args: argparse.Namespace) -> int:
    from pipeline.publish.report import write_report

    path, ok = write_report(_paths(args))
    print(path)
    return 0 if ok else 1


def cmd_gallery(args: argparse.Namespace) -> int:
    from pipeline.publish.page import write_gallery

    print(write_gallery(_paths(args)))
    return 0


def cmd_snapshot(args: argparse.Namespace) -> int:
    from pipeline.publish.snapshot import SnapshotError, size_bytes, write_snapshot

    try:
        written = write_snapshot(Path(args.out), Path(args.to))
    except SnapshotError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"{args.to}: {len(written)} files, {size_bytes(Path(args.to)) / 1e6:.2f} MB")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m pipeline", description=__doc__.splitlines()[0])
    p.add_argument("--data", default=str(stages.DATA), help="dataset folder (default: data/)")
    p.add_argument("--out", default=str(stages.OUT), help="figure folder (default: figures/out/)")
    p.add_argument(
        "--figures", default=str(stages.FIGURES), help="folder the figures are found in (default: figures/)"
    )
    sub = p.add_subparsers(dest="command", required=True)
    sub.add_parser("list", help="figures, their scenes and sweep sizes").set_defaults(func=cmd_list)
    pl = sub.add_parser("plan", help="what would be computed and what is cached, without running")
    pl.add_argument("targets", nargs="*", help="figure numbers, stems or scenario files (default: all)")
    pl.set_defaults(func=cmd_plan)
    for name, func, help_ in (
        ("figure", cmd_figure, "regenerate figures (all stages; default: every figure)"),
        ("run", cmd_figure, "run a scenario file through all stages"),
        ("simulate", cmd_simulate, "stage 1: scenes -> raw datasets"),
        ("analyse", cmd_analyse, "stage 2: raw -> derived dataset"),
    ):
        sp = sub.add_parser(name, help=help_)
        sp.add_argument("targets", nargs="*" if name == "figure" else "+")
        sp.add_argument("--force", action="store_true", help="recompute even what is cached")
        sp.add_argument(
            "--scheduler",
            default=None,
            help="dask scheduler address for sweeps (default: $DASK_SCHEDULER_ADDRESS or serial)",
        )
        sp.add_argument(
            "--workers", type=int, default=None, help="run sweeps on a local dask cluster of N workers"
        )
        sp.set_defaults(func=func)
    pp = sub.add_parser("plot", help="stage 3: derived dataset -> figure PNG and PDF")
    pp.add_argument("targets", nargs="+")
    pp.set_defaults(func=cmd_plot)
    sub.add_parser("report", help="write the replication report").set_defaults(func=cmd_report)
    sub.add_parser(
        "gallery", help="write the figure page (figures beside captions and numbers)"
    ).set_defaults(func=cmd_gallery)
    sn = sub.add_parser("snapshot", help="copy the page, report and compact PNGs into docs/snapshot/")
    sn.add_argument("--to", default=str(SNAPSHOT_DIR), help="snapshot folder (default: docs/snapshot/)")
    sn.set_defaults(func=cmd_snapshot)
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (ScenarioError, FigureError, DeclarationError, KeyError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except SimulationError as exc:
        print(f"run failed: {exc}", file=sys.stderr)
        return 1
    except SweepError as exc:
        print(f"sweep failed: {exc}", file=sys.stderr)
        return 1
