"""The command line: every subcommand on a small copy of Fig. 3, and its exit codes
(0 success, 1 a run failed, 2 bad input)."""

from __future__ import annotations

import gc
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from pipeline.cli import build_parser, main
from pipeline.workflow import drawings, process, targets
from pipeline.workflow.figures import copy_module, find_figures
from pipeline.workflow.paths import FIGURES, REPO, Paths

FIG3_SMALL = """\
extends: {paper}
title: "small Fig. 3"
figure: {{paper: 3, caption: "a small Fig. 3"}}
scenes:
  strikers:
    chain: {{grains: 70}}
    stop: {{time: 28}}
    record:
      peaks: {{contacts: chain, threshold: 1.0e-3}}
    sweep:
      - {{dim: strikers, path: strikers.count, values: [1, 2]}}
"""


@pytest.fixture()
def small_fig3(tmp_path: Path) -> Path:
    """figures/fig3/ beside a small fig3.yaml (the stem picks the analysis and the drawing)."""
    folder = tmp_path / "scenes"
    folder.mkdir()
    (folder / "fig3.yaml").write_text(FIG3_SMALL.format(paper=FIGURES / "paper.yaml"))
    copy_module(FIGURES, "fig3", folder)
    return folder / "fig3.yaml"


def _source(yaml: Path) -> Path:
    """The module file of the figure of scenario file ``yaml`` (its package's ``__init__.py``)."""
    return find_figures(yaml.parent).get(yaml.stem).source


def _run(tmp_path: Path, *args: str) -> int:
    return main(["--data", str(tmp_path / "data"), "--out", str(tmp_path / "out"), *args])


def test_stages_one_by_one_then_all(tmp_path: Path, small_fig3: Path, capsys: pytest.CaptureFixture) -> None:
    assert _run(tmp_path, "plot", str(small_fig3)) == 1  # nothing analysed yet
    assert "run `analyse" in capsys.readouterr().err
    assert _run(tmp_path, "simulate", str(small_fig3)) == 0
    raws = sorted((tmp_path / "data" / "raw" / "fig3").glob("*.nc"))
    assert len(raws) == 1 and ".batch-0-1-" in raws[0].name  # the 2-member sweep: one batch file
    assert _run(tmp_path, "analyse", str(small_fig3)) == 0
    assert "(computed)" in capsys.readouterr().out
    assert _run(tmp_path, "analyse", str(small_fig3)) == 0
    assert "(cached)" in capsys.readouterr().out
    assert _run(tmp_path, "plot", str(small_fig3)) == 0
    assert (tmp_path / "out" / "fig3.png").stat().st_size > 10_000
    assert (tmp_path / "out" / "fig3.pdf").exists()


def test_figure_keeps_an_up_to_date_drawing_and_force_redraws(tmp_path: Path, small_fig3: Path) -> None:
    assert _run(tmp_path, "figure", str(small_fig3)) == 0
    png = tmp_path / "out" / "fig3.png"
    first = png.stat().st_mtime_ns
    assert _run(tmp_path, "figure", str(small_fig3)) == 0
    assert png.stat().st_mtime_ns == first
    raw = sorted((tmp_path / "data" / "raw" / "fig3").glob("*.nc"))[0]
    before = raw.stat().st_mtime_ns
    assert _run(tmp_path, "figure", str(small_fig3), "--force") == 0
    assert png.stat().st_mtime_ns > first
    assert raw.stat().st_mtime_ns > before  # --force recomputes the runs too


def _second_figure(small_fig3: Path, name: str = "fig9", number: int = 9) -> Path:
    """A copy of the small Fig. 3 beside it under another name and paper number."""
    folder = small_fig3.parent
    (folder / f"{name}.yaml").write_text(small_fig3.read_text().replace("paper: 3", f"paper: {number}"))
    copy_module(folder, "fig3", folder, name)
    return folder / f"{name}.yaml"


def test_figures_in_worker_processes_draw_the_same_files(tmp_path: Path, small_fig3: Path) -> None:
    """``--jobs 2`` makes each figure in a worker process: the same files, byte for byte, as one
    after the other (the drawings are byte-reproducible)."""
    other = _second_figure(small_fig3)
    drawn = {}
    for jobs in ("1", "2"):
        out = tmp_path / f"out{jobs}"
        args = ["--data", str(tmp_path / "data"), "--out", str(out), "figure", str(small_fig3), str(other)]
        assert main([*args, "--force", "--jobs", jobs]) == 0
        drawn[jobs] = {p.name: p.read_bytes() for p in sorted(out.glob("fig*.*"))}
    assert sorted(drawn["1"]) == ["fig3.pdf", "fig3.png", "fig9.pdf", "fig9.png"]
    assert drawn["1"] == drawn["2"]
    assert gc.get_freeze_count() == 0  # frozen for the workers to inherit, unfrozen here after them


def test_figures_in_workers_show_one_bar(
    tmp_path: Path, small_fig3: Path, capfd: pytest.CaptureFixture, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Workers at once draw no bars of their own (theirs would write over each other on the one
    stderr): the parent shows one over the figures.  One after the other, each sweep has its bar.
    Bars are drawn on a terminal only: none is left in a log."""
    other = _second_figure(small_fig3)
    assert _run(tmp_path, "figure", str(small_fig3), str(other), "--force", "--jobs", "1") == 0
    err = capfd.readouterr().err
    assert "\r" not in err and "member" not in err and "figures:" not in err  # not a terminal: no bar
    assert err.splitlines() == [  # only what was done, one line per figure
        "fig3: computed its derived dataset; drew it",
        "fig9: computed its derived dataset; drew it",
    ]
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)  # as on a terminal
    bars = {}
    for jobs in ("2", "1"):
        assert _run(tmp_path, "figure", str(small_fig3), str(other), "--force", "--jobs", jobs) == 0
        bars[jobs] = capfd.readouterr().err
    assert "member" in bars["1"] and "figures:" not in bars["1"]
    assert "member" not in bars["2"] and "figures:" in bars["2"]


def test_workers_inherit_a_frozen_heap_and_collect_less_often(tmp_path: Path, small_fig3: Path) -> None:
    other = _second_figure(small_fig3)
    py = _source(other)
    py.write_text(
        py.read_text()
        + "\n\n_plot = plot\n\n\ndef plot(derived, stem_path):\n    import gc\n\n"
        + "    stem_path.with_suffix('.gc').write_text(f'{gc.get_threshold()[0]} {gc.get_freeze_count()}')\n"
        + "    return _plot(derived, stem_path)\n"
    )
    assert _run(tmp_path, "figure", str(small_fig3), str(other), "--force", "--jobs", "2") == 0
    threshold, frozen = map(int, (tmp_path / "out" / "fig9.gc").read_text().split())
    assert threshold == process.YOUNG_THRESHOLD and frozen > 10_000  # the parent's modules, at least
    assert gc.get_freeze_count() == 0 and gc.get_threshold()[0] != process.YOUNG_THRESHOLD  # not here


def test_importing_the_entry_runs_no_command() -> None:
    """A spawned worker imports the main module again (where there is no fork): ``pipeline.__main__``
    runs the command only as the process's entry."""
    done = subprocess.run(
        [sys.executable, "-c", "import pipeline.__main__, gc; print(gc.get_threshold()[0])"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0 and done.stderr == ""
    assert int(done.stdout) != process.YOUNG_THRESHOLD  # nothing of the entry ran


def test_workers_start_the_longest_figures_first(tmp_path: Path, small_fig3: Path) -> None:
    """With two workers and three figures, the one that took least time when last made starts
    last, once one of the others is drawn, whatever the order asked for."""
    figures = [small_fig3, _second_figure(small_fig3), _second_figure(small_fig3, "fig8", 8)]
    for yaml in figures:
        py = _source(yaml)
        py.write_text(
            py.read_text()
            + "\n\n_plot = plot\n\n\ndef plot(derived, stem_path):\n    import time\n\n"
            + "    start = time.time()\n    files = _plot(derived, stem_path)\n"
            + "    stem_path.with_suffix('.span').write_text(f'{start} {time.time()}')\n    return files\n"
        )
    args = ["figure", *map(str, figures), "--jobs", "2"]
    assert _run(tmp_path, *args) == 0
    out = tmp_path / "out"
    for name, seconds in (("fig3", 2.0), ("fig8", 3.0), ("fig9", 1.0)):  # fig9: the shortest
        record = out / f".{name}.drawn.json"
        record.write_text(json.dumps({**json.loads(record.read_text()), "seconds": seconds}))
    assert _run(tmp_path, *args, "--force") == 0
    span = {n: [float(t) for t in (out / f"{n}.span").read_text().split()] for n in ("fig3", "fig8", "fig9")}
    assert span["fig9"][0] > min(span["fig3"][1], span["fig8"][1])
    assert 0 < json.loads((out / ".fig9.drawn.json").read_text())["seconds"] < 60  # recorded again
    fig = targets.resolve_figure(str(small_fig3), Paths())
    assert drawings.last_seconds(fig, Paths(out=tmp_path / "never drawn")) == float("inf")


def test_a_failure_in_a_worker_reaches_the_error_boundary(
    tmp_path: Path, small_fig3: Path, capsys: pytest.CaptureFixture
) -> None:
    other = _second_figure(small_fig3)
    py = _source(other)
    py.write_text(py.read_text() + "\n\ndef plot(derived, stem_path):\n    raise ValueError('no ink')\n")
    assert _run(tmp_path, "figure", str(small_fig3), str(other), "--jobs", "2") == 2
    err = capsys.readouterr().err
    assert "fig9/__init__.py: plot failed: ValueError: no ink" in err and "Traceback" not in err
    assert (tmp_path / "out" / "fig3.png").exists()  # the other figure was made


def test_the_default_jobs_leave_out_the_busy_cpus(monkeypatch: pytest.MonkeyPatch) -> None:
    from pipeline.workflow.clusters import free_cpus

    monkeypatch.setattr(os, "getloadavg", lambda: (0.6, 0.0, 0.0))
    assert free_cpus(2) == 2
    monkeypatch.setattr(os, "getloadavg", lambda: (1.2, 0.0, 0.0))
    assert free_cpus(2) == 1
    monkeypatch.setattr(os, "getloadavg", lambda: (7.0, 0.0, 0.0))
    assert free_cpus(2) == 1


def test_jobs_with_a_dask_cluster_is_refused(
    tmp_path: Path, small_fig3: Path, capsys: pytest.CaptureFixture
) -> None:
    assert _run(tmp_path, "figure", str(small_fig3), "--jobs", "2", "--scheduler", "tcp://127.0.0.1:1") == 2
    assert "--jobs 1" in capsys.readouterr().err


def test_plan_reports_cached_and_missing(
    tmp_path: Path, small_fig3: Path, capsys: pytest.CaptureFixture
) -> None:
    assert _run(tmp_path, "plan", str(small_fig3)) == 0
    out = capsys.readouterr().out
    assert out.count(" to compute") == 3 and "grain-evaluations" in out  # two runs and the derived data
    assert _run(tmp_path, "simulate", str(small_fig3)) == 0
    capsys.readouterr()
    assert _run(tmp_path, "plan", str(small_fig3)) == 0
    out = capsys.readouterr().out
    assert out.count(" cached") == 2 and "~0 grain-evaluations" in out


def test_plan_summarises_a_large_sweep_and_names_its_refused_members(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    """A sweep of more than ``PLAN_LISTED`` members gets one line (members, cached, the work
    left) and its refused members each named, the first ``plan.REFUSED_SHOWN``; ``--members``
    lists every member."""
    f = tmp_path / "big.yaml"
    f.write_text(
        "scenes:\n"
        "  s:\n"
        "    chain: {grains: 10}\n"
        "    method: {integrator: gear4, dt: 1.0e-3}\n"
        "    stop: {time: 1}\n"
        "    sweep:\n"
        "      - {dim: v0, path: strikers.velocity, linspace: [0.5, 1.5, 6]}\n"
        "      - {dim: T, path: stop.time, values: [1.0, 2.0, 3.0, 4.0, 1.0e+12]}\n"
    )
    assert _run(tmp_path, "plan", str(f)) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[1].startswith("    s: 30 members (v0 6 x T 5): 0 cached, 30 to compute; gear4 dt=0.001..0.001")
    refused = [line for line in out if "REFUSED" in line]
    assert len(refused) == 6 and all(
        "T=1e+12]" in line and "REFUSED: it would take" in line for line in refused
    )
    assert out[-1].endswith("; 6 run(s) would be refused") and len(out) == 2 + 6 + 1
    assert _run(tmp_path, "plan", "--members", str(f)) == 0
    every = capsys.readouterr().out.splitlines()
    assert len(every) == 1 + 30 + 1 and every[-1] == out[-1]
    assert [line for line in every if "REFUSED" in line] == refused
    shown = 10  # pipeline.workflow.plan.REFUSED_SHOWN
    f.write_text(f.read_text().replace("1.0e+12]", "1.0e+12, 2.0e+12, 3.0e+12]"))
    assert _run(tmp_path, "plan", str(f)) == 0
    out = capsys.readouterr().out.splitlines()
    assert sum("REFUSED" in line for line in out) == shown
    assert out[-2] == f"    ... and {18 - shown} more refused member(s) of s"


def test_list_names_every_figure(capsys: pytest.CaptureFixture) -> None:
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    for n in range(1, 8):
        assert f"fig{n}" in out


HEAVY = ("xarray", "matplotlib", "numba", "scipy", "netCDF4", "dask", "pandas")
"""Libraries a command that only reads the figures' files must not import (each costs 0.1-0.5 s
of start-up)."""


def _traced_imports(args: list[str]) -> set[str]:
    """The modules ``python -m pipeline ARGS`` imports in a fresh process (``-X importtime``);
    the command must succeed."""
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    env.pop("DASK_SCHEDULER_ADDRESS", None)  # a sweep option; no command here uses it
    done = subprocess.run(
        [sys.executable, "-X", "importtime", "-m", "pipeline", *args],
        capture_output=True,
        text=True,
        env=env,
        cwd=REPO,
        check=False,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    return {line.rsplit("|", 1)[-1].strip() for line in done.stderr.splitlines() if "|" in line}


@pytest.mark.parametrize("args", [["--help"], ["list"], ["figure", "--help"]])
def test_light_commands_import_no_heavy_library(args: list[str]) -> None:
    """``--help`` and ``list`` in a fresh process, imports traced by ``-X importtime``: none of
    :data:`HEAVY` is imported (the figure modules are read, not imported, by ``list``)."""
    imported = _traced_imports(args)
    assert imported, "no import trace: -X importtime printed nothing"
    assert "pipeline.cli" in imported
    assert not {m.split(".")[0] for m in imported} & set(HEAVY)


SIMULATE_SMALL = """\
extends: {reference}
scenes:
  reference:
    chain: {{grains: 20}}
    stop: {{time: 5.0}}
"""
"""The benchmarks' reference scene (the start-up target's run), shortened: the same engine path."""

NOT_FOR_SIMULATE = ("distributed", "matplotlib")
"""Libraries one run does not need: ``distributed`` came in with xarray's ``to_netcdf`` asking
dask for its scheduler (~0.2 s of a one-run process); dask itself still comes with xarray's
netCDF encoding.  Drawing is a later stage."""


def test_simulate_imports_no_cluster_and_no_drawing_library(tmp_path: Path) -> None:
    """One run in a fresh process, imports traced by ``-X importtime``: the run is written
    (netCDF4 imported, the file there) and none of :data:`NOT_FOR_SIMULATE` is imported."""
    scene = tmp_path / "reference.yaml"
    scene.write_text(SIMULATE_SMALL.format(reference=REPO / "benchmarks" / "reference.yaml"))
    imported = _traced_imports(["--data", str(tmp_path / "data"), "simulate", str(scene)])
    assert len(list((tmp_path / "data" / "raw" / "reference").glob("reference-*.nc"))) == 1
    assert {"pipeline.engine.simulate", "netCDF4"} <= imported
    assert not {m.split(".")[0] for m in imported} & set(NOT_FOR_SIMULATE)


def test_list_leaves_the_figure_modules_unimported_and_they_load_on_use(tmp_path: Path) -> None:
    """Discovery reads a figure's declarations from its source; the module is imported (and
    checked) the first time its code is needed, and an import failure then still names the file."""
    from pipeline.workflow.figures import FigureError

    figs = tmp_path / "figs"
    figs.mkdir()
    for name in ("paper", "fig5"):
        shutil.copy(FIGURES / f"{name}.yaml", figs / f"{name}.yaml")
        copy_module(FIGURES, name, figs)
    fig = find_figures(figs).get("fig5")
    assert fig.heading.startswith("Fig. 5") and fig.paper_figure == 5 and fig.peer is None
    assert "module" not in vars(fig)  # not imported yet
    assert callable(fig.analyse) and "module" in vars(fig)
    (figs / "fig5" / "drawing.py").write_text(
        (figs / "fig5" / "drawing.py").read_text() + "\nimport no_such_module\n"
    )
    broken = find_figures(figs).get("fig5")
    assert broken.heading.startswith("Fig. 5")  # still read from the source
    with pytest.raises(
        FigureError, match=r"fig5/drawing.py:\d+: the figure module fails to import: ModuleNotFoundError"
    ):
        _ = broken.plot


def test_bad_input_exits_2_with_the_file_and_key(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        f"extends: {FIGURES / 'paper.yaml'}\nscenes:\n  s:\n    law: {{n: 0.5}}\n    stop: {{time: 1}}\n"
    )
    assert _run(tmp_path, "simulate", str(bad)) == 2
    err = capsys.readouterr().err
    assert "bad.yaml:4" in err and "scenes.s.law.n" in err and ">= 1" in err
    assert _run(tmp_path, "figure", "99") == 2
    assert "no figure" in capsys.readouterr().err


def test_a_failing_run_exits_1_and_writes_nothing(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    bad = tmp_path / "steep.yaml"
    bad.write_text(
        f"extends: {FIGURES / 'paper.yaml'}\nscenes:\n  s:\n    chain: {{grains: 20}}\n"
        "    method: {dt_natural: 0.5}\n    stop: {time: 5}\n"
    )
    assert _run(tmp_path, "simulate", str(bad)) == 1
    assert "too large" in capsys.readouterr().err
    assert not list((tmp_path / "data").rglob("*.nc"))


SMALL_SWEEP = """\
defaults:
  chain: {grains: 20}
  method: {integrator: bm4, dt_natural: 0.02}
scenes:
  s:
    stop: {time: 5}
    record: {peaks: {contacts: chain, threshold: 1.0e-3}}
    sweep:
      - {dim: v, path: strikers.velocity, values: [0.5, 1.0]}
"""


def _python_m_pipeline(*args: str, **kwargs: object) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    return subprocess.run(
        [sys.executable, "-m", "pipeline", *args], capture_output=True, text=True, env=env, **kwargs
    )


@pytest.mark.parametrize(
    "args",
    [["simulate", "4", "--workers", "0"], ["plan", "--max-memory-gb", "abc"], ["figure", "--bogus"], []],
    ids=["workers 0", "not a number", "unknown option", "no command"],
)
def test_a_bad_option_is_two_lines_and_exit_2(args: list[str], capsys: pytest.CaptureFixture) -> None:
    """argparse's whole usage block is left out: the error, and where the options are listed."""
    with pytest.raises(SystemExit) as exit_:
        main(args)
    err = capsys.readouterr().err
    assert exit_.value.code == 2
    lines = err.splitlines()
    assert len(lines) == 2 and lines[0].startswith("error: ") and "--help` lists the options" in lines[1]


def test_output_cut_short_by_its_reader_ends_quietly() -> None:
    """``list | head -1``: the reader closes the pipe; the command exits 0 and says nothing."""
    with subprocess.Popen(
        [sys.executable, "-m", "pipeline", "list"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env={**os.environ, "PYTHONPATH": str(REPO)},
    ) as proc:
        assert proc.stdout is not None and proc.stderr is not None
        proc.stdout.readline()
        proc.stdout.close()  # what `head -1` does after its line
        err = proc.stderr.read().decode()
        assert proc.wait(timeout=60) == 0 and err == ""


def test_folders_that_cannot_be_used_are_refused_before_any_work(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture
) -> None:
    """A missing --figures folder is bad input (2); a data or output folder that cannot take
    files (read-only file system, no permission) is refused before anything runs (1), naming
    the folder; nothing is written."""
    scenario = tmp_path / "s.yaml"
    scenario.write_text(SMALL_SWEEP)
    assert main(["--figures", str(tmp_path / "nowhere"), "list"]) == 2
    assert "--figures" in capsys.readouterr().err
    (tmp_path / "no_figures").mkdir()
    for command in ("list", "report", "gallery", "plan"):  # a report of no figure is not written
        assert _run(tmp_path, "--figures", str(tmp_path / "no_figures"), command) == 2
        assert "no figure in" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()
    from pipeline.workflow import paths as paths_module

    class Mount:
        def __init__(self, flag: int) -> None:
            self.f_flag = flag

    for flag, words in ((os.ST_RDONLY, "read-only file system"), (0, "permission denied")):
        monkeypatch.setattr(paths_module.os, "access", lambda path, mode: False)
        monkeypatch.setattr(paths_module.os, "statvfs", lambda path, f=flag: Mount(f))
        assert _run(tmp_path, "simulate", str(scenario)) == 1
        err = capsys.readouterr().err
        assert words in err and str(tmp_path / "data") in err
        monkeypatch.undo()
    assert not (tmp_path / "data").exists()


def test_a_folder_where_a_cache_file_goes_and_a_corrupt_file_said_once(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    scenario = tmp_path / "s.yaml"
    scenario.write_text(SMALL_SWEEP)
    assert _run(tmp_path, "simulate", str(scenario)) == 0
    (batch,) = (tmp_path / "data" / "raw" / "s").glob("*.nc")
    capsys.readouterr()
    # a value changed in place: the file is set aside once, recomputed, and written again
    import netCDF4

    with netCDF4.Dataset(batch, "a") as nc:
        values = nc["peak_time"][:]
        values[0, 0] += 1.0
        nc["peak_time"][:] = values
    assert _run(tmp_path, "simulate", str(scenario)) == 0
    assert capsys.readouterr().err.count("content digest") == 1
    # a folder in the file's place: the message names the file, not a temporary one
    batch.unlink()
    batch.mkdir()
    assert _run(tmp_path, "simulate", str(scenario)) == 1
    err = capsys.readouterr().err
    assert "a folder, not a file" in err and f"a folder is where a file goes: {batch};" in err
    assert not [p for p in batch.parent.iterdir() if p.name.startswith(".")]  # no temporary file left


def test_after_an_interrupt_objects_left_half_built_say_nothing_at_exit(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture
) -> None:
    """Ctrl-C: exit 130 with one line; the complaints of objects the interrupt left half-built
    (numba's, mid-compile, at interpreter exit) are silenced, unless --debug."""
    import pipeline.cli as cli

    def interrupted(args: object) -> int:
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "cmd_list", interrupted)
    monkeypatch.setattr(sys, "unraisablehook", sys.__unraisablehook__)
    assert main(["list"]) == 130
    assert capsys.readouterr().err.startswith("interrupted; ")
    assert sys.unraisablehook is not sys.__unraisablehook__
    sys.unraisablehook(object())  # what an object's __del__ failing at exit reaches: nothing said
    assert capsys.readouterr().err == ""


def test_a_command_to_run_on_other_folders_names_them(tmp_path: Path) -> None:
    """The page's "not drawn yet" hint: a command that draws into the folders the page was made
    with (the defaults need no option)."""
    from pipeline.workflow.paths import options

    assert options(Paths()) == ""
    mine = Paths(data=tmp_path / "d", out=tmp_path / "o")
    assert options(mine) == f" --data {tmp_path / 'd'} --out {tmp_path / 'o'}"
    parsed = build_parser().parse_args(["figure", *options(mine).split()])
    assert (parsed.data, parsed.out) == (str(tmp_path / "d"), str(tmp_path / "o"))


def test_a_failing_report_says_which_claims_on_stderr(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture
) -> None:
    """``report`` exits 1 when a claim fails, and says which in one line (the reasons are in
    the report): it said nothing but the report's path."""
    import pipeline.publish.claims as claims_module
    import pipeline.publish.report as report_module
    from pipeline.publish.claims import ClaimResult

    found = claims_module.found_claims(targets.collection(Paths()))
    results = [ClaimResult(found[0], "pass"), *(ClaimResult(c, "fail", reason="off") for c in found[1:8])]
    monkeypatch.setattr(claims_module, "evaluate_claims", lambda paths: results)
    monkeypatch.setattr(report_module, "write_results", lambda res, paths: (tmp_path / "r.md", False))
    assert _run(tmp_path, "report") == 1
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err.startswith(f"report: FAIL: {found[1].id} (fail), ") and "and 2 more" in err and "r.md" in err
    assert report_module.failing(results) == results[1:]
