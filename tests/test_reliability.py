"""Hostile input and faults: each gets a clear answer, none a hang, a huge allocation, a
traceback or the contents of a file that is not a scenario file."""

from __future__ import annotations

import errno
import math
import os
import re
import shutil
import textwrap
import threading
import time
from pathlib import Path

import pytest
from test_cli import FIG3_SMALL

from pipeline.cli import main
from pipeline.engine import budget
from pipeline.engine.simulate import max_steps, resolve_dt
from pipeline.scenes.issues import HIDDEN, ScenarioError
from pipeline.scenes.loading import load_scenario
from pipeline.scenes.model import Scene
from pipeline.scenes.reading import MAX_FILE_BYTES
from pipeline.scenes.yaml_source import MAX_WRITTEN_NODES
from pipeline.store import atomic
from pipeline.workflow import cache_keys, runs, stages
from pipeline.workflow.clusters import ClusterError, connect, default_workers
from pipeline.workflow.figures import copy_module
from pipeline.workflow.paths import FIGURES, Paths
from pipeline.workflow.sweep import DaskRunner

PAPER = FIGURES / "paper.yaml"
SECRET = "hunter2-s3cr3t"


def scene_file(tmp_path: Path, body: str, name: str = "s.yaml", extends: str | Path = PAPER) -> Path:
    """A scenario file extending ``extends`` with one scene ``s`` of the given (indented) body."""
    path = tmp_path / name
    text = f"extends: {extends}\nscenes:\n  s:\n" + textwrap.indent(textwrap.dedent(body), "    ")
    path.write_text(text)
    return path


HANG_S = 60.0
"""How long a load may take before it counts as hung.  The loads here take milliseconds; what
they guard against (opening a named pipe, reading /dev/zero, building a list of 1e11 entries)
never returns, so a bound this generous tells a hang from a slow or busy machine.  How quick the
refusals are is measured by benchmarks/bench_limits.py, not asserted here."""


def load_error(path: Path) -> ScenarioError:
    """The ScenarioError of loading ``path``, which must come at all (within ``HANG_S``)."""
    box: dict[str, BaseException] = {}

    def target() -> None:
        try:
            load_scenario(path)
        except BaseException as exc:  # noqa: BLE001 -- handed to the test thread
            box["exc"] = exc

    worker = threading.Thread(target=target, daemon=True)
    worker.start()
    worker.join(HANG_S)
    assert not worker.is_alive(), f"loading {path} did not return within {HANG_S} s"
    assert isinstance(box.get("exc"), ScenarioError), box.get("exc")
    return box["exc"]  # type: ignore[return-value]


# ------------------------------------------------------------------------------ reading limits


def test_a_named_pipe_is_refused_without_opening_it(tmp_path: Path) -> None:
    fifo = tmp_path / "x.yaml"
    os.mkfifo(fifo)
    err = load_error(fifo)
    assert "named pipe" in str(err)
    assert "named pipe" in str(load_error(scene_file(tmp_path, "stop: {time: 1}\n", extends=fifo)))


@pytest.mark.parametrize(("target", "kind"), [("{tmp}", "a directory"), ("/dev/zero", "character device")])
def test_extends_names_what_the_target_is(tmp_path: Path, target: str, kind: str) -> None:
    f = scene_file(tmp_path, "stop: {time: 1}\n", extends=target.format(tmp=tmp_path))
    err = load_error(f)
    assert err.path == "extends" and err.line == 1 and kind in str(err) and "does not exist" not in str(err)


def test_file_size_is_capped_before_parsing(tmp_path: Path) -> None:
    big = tmp_path / "big.yaml"
    big.write_text("scenes: {}\ntitle: '" + "x" * MAX_FILE_BYTES + "'\n")
    assert "at most" in str(load_error(big))


def test_node_count_is_capped_while_parsing(tmp_path: Path) -> None:
    many = tmp_path / "many.yaml"
    many.write_text("scenes: {}\ntitle: [" + ",".join(["0"] * (MAX_WRITTEN_NODES * 3)) + "]\n")
    assert many.stat().st_size < MAX_FILE_BYTES
    err = load_error(many)
    assert "document too large" in str(err) and err.line == 2


def test_sweep_index_is_bounded_by_its_list(tmp_path: Path) -> None:
    f = scene_file(
        tmp_path,
        """\
        stop: {time: 1}
        sweep:
          - {dim: g, path: strikers.gaps.99999999999, values: [0.1]}
        """,
    )
    err = load_error(f)
    assert err.path == "scenes.s.sweep.0.path" and "has no entry 99999999999" in str(err)
    ok = scene_file(
        tmp_path,
        """\
        strikers: {count: 3}
        stop: {time: 1}
        sweep:
          - {dim: g, path: strikers.gaps.1, values: [0.1, 0.2]}
        """,
        name="ok.yaml",
    )
    gaps = [m.scene.strikers.gaps for m in load_scenario(ok).groups["s"].members]
    assert gaps == [(0.0, 0.1), (0.0, 0.2)]


# ------------------------------------------------------------------- no contents of other files


@pytest.mark.parametrize(
    "contents",
    [
        f"root:x:0:0:{SECRET}:/root:/bin/bash\ndaemon:x:1:1::/usr/sbin\n",  # a password file
        f"PASSWORD: {SECRET}\nTOKEN: {SECRET}\n",  # a YAML mapping of secrets
        f"KEY={SECRET}\x00PATH=/bin\x00",  # /proc/self/environ
        f"a: [{SECRET}\n  b: {{\n",  # broken YAML
    ],
)
def test_extends_of_a_non_scenario_file_quotes_nothing_of_it(tmp_path: Path, contents: str) -> None:
    secret = tmp_path / "secret.txt"
    secret.write_text(contents)
    err = load_error(scene_file(tmp_path, "stop: {time: 1}\n", extends=secret))
    text = str(err)
    assert err.path == "extends" and "not a" in text and "contents are not shown" in text
    for word in (SECRET, "PASSWORD", "root:x", "KEY="):
        assert word not in text
    direct = tmp_path / "direct.yaml"  # the same text given as the scenario file itself
    direct.write_text(contents)
    assert SECRET not in str(load_error(direct)) and "PASSWORD" not in str(load_error(direct))


def test_a_syntax_error_names_the_line_without_its_text(tmp_path: Path) -> None:
    f = tmp_path / "bad.yaml"
    f.write_text(f"scenes: {{}}\ntitle: [{SECRET}\n")
    err = load_error(f)
    assert err.value is HIDDEN and SECRET not in str(err) and "must be valid YAML" in str(err)


# ----------------------------------------------------------------------- physical range, types


@pytest.mark.parametrize(
    ("body", "path", "words"),
    [
        ("strikers: {velocity: 1.0e-300}\nstop: {time: 5}\n", "strikers.velocity", "floating-point range"),
        ("strikers: {velocity: 1.0e308}\nstop: {time: 5}\n", "strikers.velocity", "overflow"),
        ("strikers: {velocity: 1.0e-200}\nstop: {time: 5}\n", "strikers.velocity", "A = 0"),
        ("chain: {grains: true}\nstop: {time: 5}\n", "chain.grains", "true or false"),
        ("strikers: {count: false}\nstop: {time: 5}\n", "strikers.count", "true or false"),
        ("stop: {time: 5}\nrecord: {peaks: {contacts: [true, false]}}\n", "record.peaks.contacts", "true"),
    ],
)
def test_out_of_range_and_boolean_numbers_are_bad_input(
    tmp_path: Path, body: str, path: str, words: str
) -> None:
    err = load_error(scene_file(tmp_path, body))
    assert err.path == f"scenes.s.{path}" and words in str(err), str(err)


def test_a_boolean_where_a_boolean_belongs_is_kept(tmp_path: Path) -> None:
    f = scene_file(tmp_path, "chain: {grains: 5}\nstop: {time: 1}\nrecord: {final_state: true}\n")
    assert load_scenario(f).groups["s"].members[0].scene.record.final_state is True


# ------------------------------------------------------------------------ the CLI's boundary

TINY = "chain: {grains: 5}\nstop: {time: 1}\n"


def cli(tmp_path: Path, capsys: pytest.CaptureFixture, *args: str) -> tuple[int, str]:
    """Exit status and stderr of the CLI on folders under ``tmp_path``."""
    code = main(["--data", str(tmp_path / "data"), "--out", str(tmp_path / "out"), *args])
    err = capsys.readouterr().err
    assert "Traceback" not in err or "--debug" in args
    return code, err


@pytest.mark.parametrize(
    ("code", "words"),
    [(errno.ENOSPC, "no space left on the device holding"), (errno.EACCES, "permission denied")],
)
def test_disk_faults_name_the_problem_and_the_place(
    tmp_path: Path, capsys: pytest.CaptureFixture, monkeypatch: pytest.MonkeyPatch, code: int, words: str
) -> None:
    def fail(path: Path) -> None:
        raise OSError(code, os.strerror(code))  # as write() raises it: no file name

    monkeypatch.setattr(atomic, "fsync_file", fail)
    status, err = cli(tmp_path, capsys, "simulate", str(scene_file(tmp_path, TINY)))
    assert status == 1 and words in err and str(tmp_path / "data" / "raw" / "s") in err
    assert len(err.strip().split("\n")) <= 2  # the bar rewrites one line
    assert not list((tmp_path / "data").rglob("*.tmp*"))


def test_a_writer_failing_on_a_full_disk_is_reported_as_space(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    def hdf_error(tmp: Path) -> None:
        raise RuntimeError("NetCDF: HDF error")

    monkeypatch.setattr(atomic.shutil, "disk_usage", lambda p: shutil._ntuple_diskusage(10**9, 10**9, 0))
    with pytest.raises(OSError) as info:
        atomic.write_with(tmp_path / "x.nc", hdf_error)
    assert info.value.errno == errno.ENOSPC and info.value.filename == str(tmp_path / "x.nc")
    monkeypatch.undo()
    with pytest.raises(RuntimeError, match="HDF error"):  # with space left it stays what it was
        atomic.write_with(tmp_path / "x.nc", hdf_error)


def test_interrupt_exits_130_and_unexpected_errors_are_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture, monkeypatch: pytest.MonkeyPatch
) -> None:
    f = str(scene_file(tmp_path, TINY))

    def interrupt(*args: object, **kwargs: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(stages, "simulate_scenario", interrupt)
    status, err = cli(tmp_path, capsys, "simulate", f)
    assert status == 130 and "interrupted" in err and "KeyboardInterrupt" not in err

    def bug(*args: object, **kwargs: object) -> None:
        raise ZeroDivisionError("float division by zero\nsecond line")

    monkeypatch.setattr(stages, "simulate_scenario", bug)
    status, err = cli(tmp_path, capsys, "simulate", f)
    assert status == 1 and err.strip().splitlines() == [
        "internal error: ZeroDivisionError: float division by zero (run with --debug for the traceback)"
    ]
    status, err = cli(tmp_path, capsys, "--debug", "simulate", f)
    assert status == 1 and "Traceback" in err and "ZeroDivisionError" in err


def test_bad_options_are_bad_input(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    f = str(scene_file(tmp_path, TINY))
    (tmp_path / "afile").write_text("")
    status, err = cli(tmp_path, capsys, "--data", str(tmp_path / "afile"), "simulate", f)
    assert status == 2 and "is a file, not a folder" in err
    for bad in ("-1", "0", "x"):
        with pytest.raises(SystemExit) as info:
            main(["simulate", f, "--workers", bad])
        assert info.value.code == 2
    assert "--workers" in capsys.readouterr().err
    status, err = cli(tmp_path, capsys, "figure", "99")
    assert status == 2 and "no figure '99'" in err and "known: fig1" in err


def test_workers_above_the_cores_are_capped_with_a_warning(capsys: pytest.CaptureFixture) -> None:
    from pipeline.cli import _runner, build_parser

    args = build_parser().parse_args(["simulate", "5", "--workers", str(default_workers() + 20)])
    runner = _runner(args)
    assert runner.workers == default_workers() and "warning" in capsys.readouterr().err


def test_an_unreachable_scheduler_is_an_error_naming_it() -> None:
    """How quickly (the 1 s timeout honoured): benchmarks/bench_limits.py."""
    for address in ("tcp://127.0.0.1:9", "not a url"):
        with pytest.raises(ClusterError, match="cannot reach a dask scheduler at") as info:
            connect(address, timeout=1)
        assert address in str(info.value)


def test_a_sweep_with_no_worker_left_fails_after_a_bounded_wait(tmp_path: Path) -> None:
    from distributed import Client, LocalCluster

    f = scene_file(tmp_path, TINY + "sweep:\n  - {dim: v, path: strikers.velocity, values: [1.0, 2.0]}\n")
    sc = load_scenario(f)
    members = runs.scenario_batches(sc, size=1)
    paths = Paths(data=tmp_path / "data", out=tmp_path / "out")
    with (
        LocalCluster(n_workers=0, processes=False, dashboard_address=None) as cluster,
        Client(cluster, set_as_default=False) as client,
    ):
        runner = DaskRunner(client=client, progress=False, local_below=0, workerless_wait=1.0)
        with pytest.raises(ClusterError, match="no dask worker left") as info:
            runner(sc, members, paths, False)
        assert "0 member(s) done are in the cache, 2 not run" in str(info.value)


# ------------------------------------------------------------------------------ budgets


def paper_scene(**over: object) -> Scene:
    """A scene with the paper's defaults and ``over`` (nested dicts) on top."""
    body: dict = {
        "name": "s",
        "chain": {"grains": 50},
        "method": {"integrator": "bm4", "dt_natural": 0.025},
        "stop": {"time": 10},
    }
    for key, value in over.items():
        body[key] = {**body.get(key, {}), **value} if isinstance(value, dict) else value
    return Scene.model_validate(body)


@pytest.mark.parametrize(
    ("over", "words"),
    [
        ({"method": {"dt": 1e-30, "dt_natural": None}}, "would take"),
        ({"method": {"dt_natural": 1e-30}}, "would take"),
        ({"stop": {"time": 1e30}}, "would take"),
        ({"law": {"P": 1e300}}, "would take"),
        ({"law": {"P": 1e-300}}, "shorter than one step"),
        ({"method": {"integrator": "dop853", "dt_natural": 1e300}}, "shorter than one sampling interval"),
        ({"record": {"fields": [{"quantity": "velocity", "every": 1e-12}]}, "stop": {"time": 3e5}}, "memory"),
        ({"record": {"energy": {"every": 1e-12}}, "stop": {"time": 3e6}}, "memory"),
        (
            {
                "chain": {"grains": 10_000_000},
                "stop": {"front_contact": 9_999_999, "time": None},
                "record": {"peaks": {"contacts": "chain"}},
            },
            "record.peaks",
        ),
    ],
)
def test_runs_that_cannot_finish_or_fit_are_refused_before_they_start(over: dict, words: str) -> None:
    scene = paper_scene(**over)
    with pytest.raises(budget.BudgetError, match="refused before it starts") as info:
        budget.check(scene, budget.Budget(memory_bytes=3e9, wall_time_s=budget.DEFAULT_WALL_TIME_S))
    assert words in str(info.value) and "limit" in str(info.value) or "shorter" in str(info.value)


def test_a_step_too_large_is_refused_before_the_run_and_shown_by_plan(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    """The step guard is a refusal like the budgets: ``plan`` shows it (not a cost of ~0 ms for
    a run that cannot start) and no member of a sweep starts while one has such a step."""
    scene = paper_scene(method={"dt_natural": 1e300})
    with pytest.raises(budget.BudgetError, match="too large for the contact vibration"):
        budget.check(scene, budget.Budget(memory_bytes=3e9, wall_time_s=budget.DEFAULT_WALL_TIME_S))
    f = tmp_path / "steps.yaml"
    f.write_text(
        "defaults:\n  chain: {grains: 20}\n  method: {integrator: bm4, dt_natural: 0.02}\nscenes:\n"
        "  s:\n    stop: {time: 5}\n    sweep:\n      - {dim: dtn, path: method.dt_natural, values: [0.02, 1.0e300]}\n"
    )
    assert main(["--data", str(tmp_path / "data"), "plan", str(f)]) == 0
    out = capsys.readouterr().out
    assert "REFUSED: step dt = " in out and "1 run(s) would be refused" in out
    assert main(["--data", str(tmp_path / "data"), "simulate", str(f)]) == 1
    assert "refused before it starts: step dt" in capsys.readouterr().err
    assert not list((tmp_path / "data").rglob("*.nc"))


def test_the_memory_estimate_is_what_the_run_allocates() -> None:
    from pipeline.engine.chain import build_bodies, scales_of
    from pipeline.engine.record import plan_record

    scene = paper_scene(
        record={
            "fields": [{"quantity": "compression", "every": 0.05, "window": [1.0, 7.0]}],
            "energy": {"every": 0.01},
        }
    )
    dt = resolve_dt(scene)
    plan = plan_record(scene.record, build_bodies(scene), dt, max_steps(scene, dt), scales_of(scene).overlap)
    est = budget.estimate(scene)
    sampled = est.arrays["record.fields compression"] + est.arrays["record.energy"]
    assert sampled == plan.kernel_groups().out.nbytes


def test_budgets_are_raised_by_the_scene_and_the_command_line(tmp_path: Path) -> None:
    long = paper_scene(stop={"time": 1e9})
    with pytest.raises(budget.BudgetError):
        budget.check(long)
    assert budget.check(long, budget.budget_of(long, wall_time_s=math.inf)).seconds > 1800
    raised = paper_scene(stop={"time": 1e9}, limits={"wall_time_s": 1e9, "memory_gb": 0.5})
    assert budget.budget_of(raised) == budget.Budget(0.5e9, 1e9)
    assert budget.check(raised).seconds > 1800
    # limits change nothing computed: not in the cache key
    plain, limited = (
        load_scenario(scene_file(tmp_path, TINY + extra, name=f"{i}.yaml")).groups["s"].members[0]
        for i, extra in enumerate(("", "limits: {wall_time_s: 5000}\n"))
    )
    assert cache_keys.member_key(plain) == cache_keys.member_key(limited)


def test_the_cli_refuses_a_run_that_would_never_finish(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    f = str(scene_file(tmp_path, "chain: {grains: 10}\nmethod: {dt: 1.0e-30}\nstop: {time: 5}\n"))
    status, err = cli(tmp_path, capsys, "simulate", f)
    assert status == 1 and "refused before it starts" in err and "--allow-long" in err
    assert not (tmp_path / "data").exists()
    assert main(["--data", str(tmp_path / "data"), "plan", f]) == 0
    out = capsys.readouterr().out
    assert "years" in out and "REFUSED" in out and not re.search(r"[0-9]{10}", out)


@pytest.mark.parametrize(
    ("seconds", "text"), [(4e-4, "0.4 ms"), (12.0, "12 s"), (3 * 3600.0, "3 h"), (9.18e24, "2.91e+17 years")]
)
def test_durations_are_written_for_a_reader(seconds: float, text: str) -> None:
    assert budget.duration(seconds) == text


# --------------------------------------------------------------------- outputs like datasets


def test_damaged_drawings_are_redrawn_and_drawings_are_reproducible(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    folder = tmp_path / "scenes"
    folder.mkdir()
    (folder / "fig3.yaml").write_text(FIG3_SMALL.format(paper=PAPER))  # the CLI tests' small Fig. 3
    copy_module(FIGURES, "fig3", folder)
    target = str(folder / "fig3.yaml")
    png, pdf = tmp_path / "out" / "fig3.png", tmp_path / "out" / "fig3.pdf"
    assert cli(tmp_path, capsys, "figure", target)[0] == 0
    first = {p: p.read_bytes() for p in (png, pdf)}
    for damage in (
        lambda: png.write_bytes(first[png][: len(first[png]) // 2]),  # truncated
        lambda: pdf.write_bytes(b""),  # empty
        lambda: png.write_bytes(first[png][:-20] + b"\0" * 20),  # same size, bytes changed
    ):
        damage()
        assert cli(tmp_path, capsys, "figure", target)[0] == 0
        assert {p: p.read_bytes() for p in (png, pdf)} == first  # redrawn, to the same bytes
    stamp = png.stat().st_mtime_ns
    assert cli(tmp_path, capsys, "figure", target)[0] == 0
    assert png.stat().st_mtime_ns == stamp  # an intact drawing is kept
    time.sleep(1.1)  # a PDF's creation date would differ now
    assert cli(tmp_path, capsys, "figure", target, "--force")[0] == 0
    assert {p: p.read_bytes() for p in (png, pdf)} == first


def test_stale_temporary_files_of_killed_runs_are_removed(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    import subprocess
    import sys

    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    folder = tmp_path / "data" / "raw" / "s"
    folder.mkdir(parents=True)
    stale = folder / f".s-0123456789ab.{dead.pid}.0123456789ab.tmp.nc"
    live = folder / f".s-0123456789ab.{os.getpid()}.0123456789ab.tmp.nc"  # a writer still running
    other = folder / ".notes.tmp"  # not one of ours
    for p in (stale, live, other):
        p.write_bytes(b"partial")
        os.utime(p, (time.time() - 600, time.time() - 600))
    assert cli(tmp_path, capsys, "simulate", str(scene_file(tmp_path, TINY)))[0] == 0
    assert not stale.exists() and live.exists() and other.exists()
    assert atomic.remove_stale_temps(folder, before=time.time() - 3600) == []  # newer than that: kept


# -------------------------------------------------------------------------------- big sweeps


def test_a_300_by_300_sweep_plans(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """Planning 90000 members computes nothing (how quickly: benchmarks/bench_limits.py)."""
    f = scene_file(
        tmp_path,
        """\
        chain: {grains: 20}
        strikers: {count: 2}
        stop: {time: 5}
        record: {peaks: {contacts: chain}}
        sweep:
          - {dim: v, path: strikers.velocity, logspace: [-2, 2, 300]}
          - {dim: g, path: strikers.gaps.0, linspace: [0, 1, 300]}
        """,
    )
    assert main(["--data", str(tmp_path / "data"), "plan", str(f)]) == 0
    assert not (tmp_path / "data").exists()  # nothing computed
    assert "s: 90000 members (v 300 x g 300): 0 cached, 90000 to compute; bm4" in capsys.readouterr().out


def test_a_figure_whose_analysis_fails_names_its_module(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    folder = tmp_path / "scenes"
    folder.mkdir()
    (folder / "fig3.yaml").write_text(
        f"extends: {PAPER}\ntitle: x\nfigure: {{caption: c}}\n"
        "scenes:\n  other:\n    chain: {grains: 5}\n    stop: {time: 1}\n"
    )
    copy_module(FIGURES, "fig3", folder)
    status, err = cli(tmp_path, capsys, "analyse", str(folder / "fig3.yaml"))
    assert status == 2 and "fig3/__init__.py: analyse failed: " in err and "scene groups: other" in err
