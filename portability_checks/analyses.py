"""The analyses alone under each emulated CPU: a quick way to find what makes a derived number
depend on the CPU, without rerunning the engine.

The raw datasets of a data folder (``--raw``, default ``data/``) are copied into one folder per
configuration of :mod:`portability_checks.run` (under ``.cache/portability/analyses/``), the
figures' analyses rerun there (``python -m pipeline analyse FIGURE ... --force``) under each
configuration's environment, and their derived datasets compared with the default run's, as
``nox -s portability`` does (the same table, the same tolerance).  The raw data are the same
bytes in every configuration, so every difference is the analyses' own.

``python -m portability_checks.analyses [FIGURE ...] [--raw DATA] [--only NAME ...]``
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
from pathlib import Path

from pipeline.store import compare
from pipeline.workflow import targets
from pipeline.workflow.paths import REPO, Paths
from portability_checks.run import RTOL, WORK, Table, this_machine


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m portability_checks.analyses", description=__doc__.splitlines()[0]
    )
    p.add_argument("figures", nargs="*", help="figures to analyse (default: every one a figure run makes)")
    p.add_argument(
        "--raw", type=Path, default=REPO / "data", help="data folder whose raw/ is reused (default: data/)"
    )
    p.add_argument("--only", nargs="+", default=None, help="only these configurations (default always runs)")
    args = p.parse_args(argv)
    raw = args.raw / "raw"
    if not raw.is_dir():
        print(
            f"error: no raw datasets in {raw}: run the figures first (python -m pipeline figure)",
            file=sys.stderr,
        )
        return 2
    figures = args.figures or targets.default_targets(Paths())[0]
    found, skipped = this_machine()
    if args.only:
        found = [c for c in found if c.name == "default" or c.name in args.only]
    folders = {}
    for config in found:
        data = WORK / "analyses" / config.name
        shutil.rmtree(data, ignore_errors=True)
        shutil.copytree(raw, data / "raw")
        folders[config.name] = data
        print(f"--- {config.name}: analyse {' '.join(figures)}", flush=True)
        command = [sys.executable, "-m", "pipeline", "--data", str(data), "analyse", *figures, "--force"]
        done = subprocess.run(command, cwd=REPO, env={**os.environ, **config.env}, check=False)
        if done.returncode != 0:
            print(f"error: {config.name}: the analyses failed (exit {done.returncode})", file=sys.stderr)
            return 1
    table = Table()
    for config in found[1:]:
        table.add(config.name, compare.compare_stores(folders["default"], folders[config.name]))
    print(f"\nreproducibility tolerance: relative difference <= {RTOL:g} (portability_checks/run.py RTOL)")
    print("\n".join(table.lines()))
    for line in skipped + table.problems:
        print(line)
    over = table.over()
    print(
        f"{len(over)} variable(s) over the tolerance" if over else "every derived number within the tolerance"
    )
    return 1 if over or table.problems else 0


if __name__ == "__main__":
    sys.exit(main())
