"""Every documented path of the command line works: each subcommand and each option its
``--help`` lists, on a small scene, ends in a clean exit or a clean refusal with a documented
exit status (0 success, 1 a run or check failed or was refused, 2 bad input) -- never a
traceback or an internal error -- and the global options work before and after the subcommand."""

from __future__ import annotations

import argparse
import re
from pathlib import Path

import pytest

from pipeline.cli import build_parser, main
from pipeline.workflow.figures import copy_module
from pipeline.workflow.paths import DATA, FIGURES

SMALL_FIG3 = """\
extends: {paper}
title: "small Fig. 3"
figure: {{paper: 3, caption: "a small Fig. 3"}}
scenes:
  strikers:
    chain: {{grains: 40}}
    stop: {{time: 16}}
    record:
      peaks: {{contacts: chain, threshold: 1.0e-3}}
    sweep:
      - {{dim: strikers, path: strikers.count, values: [1, 2]}}
"""

GLOBAL = ("--debug", "--data", "--out", "--figures")


def _subcommands() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


def _listed_options(argv: list[str], capsys: pytest.CaptureFixture) -> set[str]:
    """The options ``argv + --help`` prints (what a user is told they may pass)."""
    with pytest.raises(SystemExit) as done:
        main([*argv, "--help"])
    assert done.value.code == 0
    text = capsys.readouterr().out
    return set(re.findall(r"(?<![\w-])(--[a-z][a-z-]*)", text)) - {"--help"}


@pytest.fixture()
def folders(tmp_path: Path) -> dict[str, Path]:
    scenes = tmp_path / "scenes"
    scenes.mkdir()
    (scenes / "fig3.yaml").write_text(SMALL_FIG3.format(paper=FIGURES / "paper.yaml"))
    copy_module(FIGURES, "fig3", scenes)
    return {"scenes": scenes, "data": tmp_path / "data", "out": tmp_path / "out", "tmp": tmp_path}


def _cases(f: dict[str, Path]) -> list[tuple[list[str], set[int]]]:
    """(argv after the subcommand's global options, allowed exit statuses), in an order where
    each finds what it needs (``plot`` after ``analyse``); every option of every ``--help``."""
    fig = str(f["scenes"] / "fig3.yaml")
    ok, refused = {0}, {1}
    return [
        (["list"], ok),
        (["plan", fig], ok),
        (["plan", fig, "--members"], ok),
        (["plan", fig, "--allow-long"], ok),
        (["plan", fig, "--max-memory-gb", "1e-9"], ok),  # the plan says REFUSED, and exits 0
        (["simulate", fig, "--max-memory-gb", "1e-9"], refused),  # refused before it starts
        (["simulate", fig], ok),
        (["simulate", fig, "--allow-long"], ok),
        (["simulate", fig, "--force", "--max-memory-gb", "8"], ok),
        (["simulate", fig, "--force", "--workers", "1"], ok),
        (["simulate", fig, "--force", "--scheduler", "tcp://nohost"], refused),  # no such scheduler
        (["analyse", fig], ok),
        (["analyse", fig, "--force", "--allow-long", "--max-memory-gb", "8"], ok),
        (["analyse", fig, "--workers", "1"], ok),
        (["analyse", fig, "--force", "--scheduler", "tcp://nohost"], refused),
        (["analyse", fig], ok),  # the derived dataset again, for plot
        (["plot", fig], ok),
        (["figure", fig], ok),
        (["figure", fig, "--jobs", "1", "--allow-long", "--max-memory-gb", "8"], ok),
        (["figure", fig, "--force", "--workers", "1", "--jobs", "1"], ok),
        (["figure", fig, "--force", "--scheduler", "tcp://nohost", "--jobs", "1"], refused),
        (["figure", fig, "--jobs", "2", "--workers", "1"], {2}),  # a bad combination: said so
        (["report"], {0, 1}),  # 1: a claim of the small scene fails, as the report says
        (["gallery"], ok),
        (["snapshot", "--to", str(f["tmp"] / "snapshot")], {0, 2}),  # 2: what it copies is missing
        (["compare", str(f["data"]), str(f["data"])], ok),
        (["compare", str(f["data"]), str(f["data"]), "--atol", "0.5"], ok),
        (["schema"], ok),
        (["schema", "--reference"], ok),
    ]


def test_every_listed_option_of_every_subcommand_runs_cleanly(
    folders: dict[str, Path], capsys: pytest.CaptureFixture
) -> None:
    cases = _cases(folders)
    # every option each --help lists is exercised (a new option fails here until it has a case)
    for name in _subcommands():
        listed = _listed_options([name], capsys) - set(GLOBAL)
        used = {a for argv, _ in cases if argv[0] == name for a in argv if a.startswith("--")}
        assert listed == used, f"{name}: options listed but not run: {sorted(listed - used)}"
    assert set(GLOBAL) <= _listed_options([], capsys)
    # each run, with the global options after the subcommand, as a user types them
    where = [
        "--data",
        str(folders["data"]),
        "--out",
        str(folders["out"]),
        "--figures",
        str(folders["scenes"]),
    ]
    for argv, allowed in cases:
        code = main([argv[0], *where, *argv[1:]])
        out, err = capsys.readouterr()
        assert code in allowed, (argv, code, err)
        assert "Traceback" not in err and "internal error" not in err, (argv, err)
        if code and argv[0] != "report":  # report: exit 1 when a claim fails, the report says which
            assert err.strip() and len(err.strip().splitlines()) <= 3, (argv, err)  # a short message
    assert (folders["out"] / "fig3.png").exists() and any((folders["data"] / "raw" / "fig3").glob("*.nc"))


@pytest.mark.parametrize("name", sorted(_subcommands()))
def test_global_options_before_or_after_the_subcommand(name: str, tmp_path: Path) -> None:
    parser = build_parser()
    rest = {"plot": ["3"], "simulate": ["3"], "analyse": ["3"], "compare": ["a", "b"]}.get(name, [])
    given = [
        "--debug",
        "--data",
        str(tmp_path / "d"),
        "--out",
        str(tmp_path / "o"),
        "--figures",
        str(tmp_path),
    ]
    before = parser.parse_args([*given, name, *rest])
    after = parser.parse_args([name, *rest, *given])
    between = parser.parse_args([name, *given, *rest])
    none = parser.parse_args([name, *rest])
    for ns in (before, after, between):
        assert ns.debug is True and ns.data == str(tmp_path / "d") and ns.out == str(tmp_path / "o")
        assert ns.figures == str(tmp_path)
    assert none.debug is False and none.data == str(DATA)  # the defaults, given nowhere
    # given on both sides, the one after the subcommand wins (it is the later one)
    both = parser.parse_args(["--data", "first", name, *rest, "--data", "second"])
    assert both.data == "second"


def test_debug_after_the_subcommand_shows_the_traceback(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "scenes: {a: {chain: {grains: 5}, method: {integrator: bm4, dt: 1}, stop: {time: 1}, record: {}}}\n"
    )
    missing = tmp_path / "missing"
    missing.write_text("a file where a folder is wanted\n")
    assert main(["simulate", str(bad), "--data", str(missing), "--debug"]) == 2
    err = capsys.readouterr().err
    assert "Traceback" in err and "is a file, not a folder" in err
    assert main(["simulate", str(bad), "--data", str(missing)]) == 2
    assert "Traceback" not in capsys.readouterr().err


def test_run_is_gone_and_simulate_takes_a_scenario_file_of_ones_own(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    assert "run" not in _subcommands()
    own = tmp_path / "my_study.yaml"
    own.write_text(
        "scenes:\n  one:\n    chain: {grains: 20}\n    method: {integrator: bm4, dt_natural: 0.02}\n"
        "    stop: {time: 5}\n    record: {peaks: {contacts: chain}}\n"
    )
    assert main(["simulate", str(own), "--data", str(tmp_path / "data")]) == 0
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 1 and out[0].endswith(".nc (one: 1 run)")  # the file written, not a dict
    assert Path(out[0].split(" (")[0]).is_file()
