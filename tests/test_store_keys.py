"""A stored file is checked for what it is, not only for being intact: an intact file of another
run or figure copied under a key is recomputed, with one line naming it; a figure is done only
when its derived dataset is stored, intact and its own.

* raw single run, raw batch, derived dataset: another scene's (figure's) file copied over the
  file of a key gives the right data back and one warning naming the file;
* a derived dataset emptied or deleted under an up-to-date drawing: ``figure`` computes it
  again, keeps the drawing (the same data) and says so in one line;
* the store: a file of another key, or of none (stored before files carried their key), is not
  used; ``cached`` writes the key it was given.

Scenes are tiny (30-70 grains, a few time units).
"""

from __future__ import annotations

import logging
import re
import shutil
import textwrap
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from test_cli import FIG3_SMALL

from pipeline.cli import main
from pipeline.scenes.loading import load_scenario
from pipeline.store import codehash
from pipeline.store import netcdf as store
from pipeline.workflow import cache_keys, runners, stages, targets
from pipeline.workflow.figures import copy_module
from pipeline.workflow.paths import FIGURES, Paths
from pipeline.workflow.sweep import DaskRunner

ONE_RUN = """\
title: "one run"
defaults:
  chain: {{grains: 30}}
  strikers: {{count: {count}, velocity: 1.0}}
  law: {{P: 10.0, n: 1.5}}
  method: {{integrator: bm4, dt_natural: 0.02}}
scenes:
  run:
    stop: {{time: 8}}
    record:
      peaks: {{contacts: chain, threshold: 1.0e-4}}
"""

SWEEP = """\
title: "a sweep"
defaults:
  chain: {{grains: 30}}
  strikers: {{count: 2, velocity: {velocity}}}
  law: {{P: 10.0, n: 1.5}}
  method: {{integrator: bm4, dt_natural: 0.02}}
scenes:
  gaps:
    stop: {{time: 8}}
    record:
      peaks: {{contacts: chain, threshold: 1.0e-4}}
    sweep:
      - {{dim: gap, path: strikers.gaps.0, values: [0.0, 0.2, 0.4]}}
"""


def _scenario(folder: Path, stem: str, text: str) -> Path:
    """A scenario file ``folder/<stem>/<stem>.yaml`` (a folder each, so two of one stem can be
    run into one data folder)."""
    (folder / stem).mkdir(parents=True, exist_ok=True)
    path = folder / stem / f"{stem}.yaml"
    path.write_text(textwrap.dedent(text))
    return path


def _warnings(caplog: pytest.LogCaptureFixture) -> list[str]:
    return [r.getMessage() for r in caplog.records if r.levelno >= logging.WARNING]


def _data_equal(a: xr.Dataset, b: xr.Dataset) -> bool:
    """The same variables, bit for bit (the content digest covers every one), but for the runs'
    own wall times (a member's ``run_wall_time_s``)."""

    def timeless(ds: xr.Dataset) -> dict[str, xr.Variable]:
        return {str(n): v for n, v in ds.variables.items() if "wall_time" not in str(n)}

    return store.variables_sha256(timeless(a)) == store.variables_sha256(timeless(b))


def _raw(path: Path, paths: Paths, runner: runners.MemberRunner = runners.run_batches_serial) -> dict:
    return stages.simulate_scenario(load_scenario(path), paths, runner=runner)


@pytest.mark.parametrize("runner", ["serial", "dask"])
@pytest.mark.parametrize(("text", "other"), [(ONE_RUN, {"count": 3}), (SWEEP, {"velocity": 0.5})])
def test_a_raw_file_of_another_scene_copied_under_a_key_is_recomputed(
    tmp_path: Path, caplog: pytest.LogCaptureFixture, text: str, other: dict, runner: str
) -> None:
    """A single run's file, or a batch file, of another scene copied over this scene's: the
    right run again, one warning naming the file (the serial runner, and the dask runner, which
    reads what is cached in the client and computes there what it finds wrong)."""
    run = runners.run_batches_serial if runner == "serial" else DaskRunner(progress=False)
    paths = Paths(data=tmp_path / "data", out=tmp_path / "out")
    mine = _scenario(tmp_path / "a", "study", text.format(count=2, velocity=1.0))
    theirs = _scenario(tmp_path / "b", "study", text.format(**({"count": 2, "velocity": 1.0} | other)))
    right = _raw(mine, paths)
    (file,) = sorted((paths.data / "raw" / "study").glob("*.nc"))
    kept = file.read_bytes()
    file.unlink()
    _raw(theirs, paths)  # the other scene's file, beside where mine was
    (foreign,) = sorted((paths.data / "raw" / "study").glob("*.nc"))
    assert foreign.name != file.name
    foreign.rename(file)  # copied under my key
    assert store.read_dataset(file) is not None  # intact: the content digest alone accepts it
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="pipeline"):
        again = _raw(mine, paths, run)
    said = _warnings(caplog)
    assert len(said) == 1 and str(file) in said[0] and "recomputing" in said[0], said
    assert "another" in said[0]
    for group, ds in right.items():
        assert _data_equal(again[group], ds)
    assert file.read_bytes() != b"" and store.read_dataset(file) is not None
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="pipeline"):
        _raw(mine, paths)
    assert _warnings(caplog) == []  # set right once: read back quietly
    assert len(kept) > 0


def test_a_file_stored_before_files_carried_their_key_is_recomputed_once(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    paths = Paths(data=tmp_path / "data", out=tmp_path / "out")
    mine = _scenario(tmp_path, "study", ONE_RUN.format(count=2))
    right = _raw(mine, paths)
    (file,) = sorted((paths.data / "raw" / "study").glob("*.nc"))
    ds = store.read_dataset(file)
    assert ds is not None
    ds.attrs.pop(store.KEY_ATTR)
    store.write_dataset(ds, file)  # as an earlier version stored it: intact, no key
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="pipeline"):
        again = _raw(mine, paths)
    said = _warnings(caplog)
    assert len(said) == 1 and str(file) in said[0] and store.KEY_ATTR in said[0], said
    assert _data_equal(again["run"], right["run"])
    assert (
        store.read_dataset(file, cache_keys.member_key(load_scenario(mine).groups["run"].members[0]))
        is not None
    )


def test_the_key_check_is_an_attribute_compared(tmp_path: Path, caplog: pytest.LogCaptureFixture) -> None:
    """``cached`` stores the key it is given; ``read_dataset`` with another key (or a file with
    none) is None, with the reason; without a key it reads as before."""
    ds = xr.Dataset({"x": ("i", np.arange(5.0))})
    path = tmp_path / "f.nc"
    calls = []

    def compute() -> xr.Dataset:
        calls.append(1)
        return ds

    stored, hit = store.cached(path, compute, key="a" * 64)
    assert not hit and stored.attrs[store.KEY_ATTR] == "a" * 64
    assert store.cached(path, compute, key="a" * 64)[1] is True and len(calls) == 1
    with caplog.at_level(logging.WARNING, logger="pipeline.store.netcdf"):
        assert store.read_dataset(path, "b" * 64) is None
    assert "stored under key aaaaaaaaaaaa, not bbbbbbbbbbbb" in caplog.text
    assert store.read_dataset(path) is not None
    # a key the dataset carries from where it was read is not what a write without a key stores
    store.write_dataset(stored, tmp_path / "g.nc")
    assert store.KEY_ATTR not in store.read_dataset(tmp_path / "g.nc").attrs  # type: ignore[union-attr]
    assert store.read_dataset(tmp_path / "g.nc", "a" * 64) is None


# ------------------------------------------------------------------------------ derived, figure


def _lines(text: str) -> list[str]:
    """The lines of a captured stream, a progress bar's redraws (carriage returns) split off."""
    return [line.strip() for line in re.split(r"[\r\n]+", text) if line.strip()]


def _cli(tmp_path: Path, *args: str) -> int:
    return main(["--data", str(tmp_path / "data"), "--out", str(tmp_path / "out"), *args])


@pytest.fixture()
def two_figures(tmp_path: Path) -> tuple[Path, Path]:
    """The small Fig. 3 of the CLI tests and a figure fig9 of the same module on other scenes."""
    folder = tmp_path / "scenes"
    folder.mkdir()
    paper = FIGURES / "paper.yaml"
    (folder / "fig3.yaml").write_text(FIG3_SMALL.format(paper=paper))
    fig9 = FIG3_SMALL.format(paper=paper).replace("grains: 70", "grains: 60").replace("paper: 3", "paper: 9")
    (folder / "fig9.yaml").write_text(fig9)
    copy_module(FIGURES, "fig3", folder)
    copy_module(FIGURES, "fig3", folder, "fig9")
    return folder / "fig3.yaml", folder / "fig9.yaml"


def _derived(tmp_path: Path, name: str) -> Path:
    (path,) = sorted((tmp_path / "data" / "derived" / name).glob("*.nc"))
    return path


def test_how_a_scenario_file_is_read_is_in_no_key() -> None:
    """A raw dataset's key holds its resolved scene and a derived one's the raw keys, so the
    loader's code (reading, extends, merging, sweeps) is in neither's code closure: reorganising
    it recomputes nothing.  The loaded results' types (scenes.scenario) are part of the handover."""
    loader = {
        f"pipeline.scenes.{m}"
        for m in ("loading", "document", "groups", "merge", "axes", "quick_members", "reading")
    }
    engine = set(codehash.module_closure(cache_keys.ENGINE))
    handover = set(codehash.module_closure(cache_keys.HANDOVER))
    assert "pipeline.scenes.model" in engine and "pipeline.scenes.scenario" in handover
    assert not loader & (engine | handover), sorted(loader & (engine | handover))


def test_a_derived_file_of_another_figure_copied_under_a_key_is_recomputed(
    tmp_path: Path, two_figures: tuple[Path, Path], capsys: pytest.CaptureFixture
) -> None:
    fig3, fig9 = two_figures
    assert _cli(tmp_path, "figure", str(fig3), str(fig9), "--jobs", "1") == 0
    mine = _derived(tmp_path, "fig3")
    right = store.read_dataset(mine)
    assert right is not None
    shutil.copy(_derived(tmp_path, "fig9"), mine)
    capsys.readouterr()
    assert _cli(tmp_path, "analyse", str(fig3)) == 0
    out = capsys.readouterr()
    said = [line for line in _lines(out.err) if "recomputing" in line]
    assert len(said) == 1 and str(mine) in said[0] and "another run or figure" in said[0], out.err
    assert "(computed)" in out.out
    again = store.read_dataset(mine)
    assert again is not None and _data_equal(again, right)


def test_plan_counts_a_file_of_another_key_as_to_compute(
    tmp_path: Path, two_figures: tuple[Path, Path], capsys: pytest.CaptureFixture
) -> None:
    """``plan`` says "cached" of a file stored under its own key only, as the reader checks: a
    single run's file of another scene, and a derived dataset of another figure, copied under
    this one's are "to compute" (and the reader computes them again)."""
    mine = _scenario(tmp_path / "a", "study", ONE_RUN.format(count=2))
    theirs = _scenario(tmp_path / "b", "study", ONE_RUN.format(count=3))
    assert _cli(tmp_path, "simulate", str(mine)) == 0
    (file,) = sorted((tmp_path / "data" / "raw" / "study").glob("*.nc"))
    capsys.readouterr()
    assert _cli(tmp_path, "plan", str(mine)) == 0
    assert " cached " in capsys.readouterr().out  # its own file
    file.unlink()
    assert _cli(tmp_path, "simulate", str(theirs)) == 0
    (foreign,) = sorted((tmp_path / "data" / "raw" / "study").glob("*.nc"))
    foreign.rename(file)  # the other scene's run under my key
    capsys.readouterr()
    assert _cli(tmp_path, "plan", str(mine)) == 0
    out = capsys.readouterr().out
    assert " to compute " in out and " cached " not in out, out

    fig3, fig9 = two_figures
    assert _cli(tmp_path, "analyse", str(fig3), str(fig9)) == 0
    capsys.readouterr()
    assert _cli(tmp_path, "plan", str(fig3)) == 0
    assert "derived data cached" in capsys.readouterr().out
    shutil.copy(_derived(tmp_path, "fig9"), _derived(tmp_path, "fig3"))
    assert _cli(tmp_path, "plan", str(fig3)) == 0
    out = capsys.readouterr().out
    assert "derived data to compute" in out and " to compute" not in out.split("derived data to compute")[1]
    assert _cli(tmp_path, "analyse", str(fig3)) == 0
    assert "(computed)" in capsys.readouterr().out


@pytest.mark.parametrize("damage", ["emptied", "deleted", "another figure's"])
def test_figure_recomputes_a_derived_file_gone_under_an_up_to_date_drawing(
    tmp_path: Path, two_figures: tuple[Path, Path], capsys: pytest.CaptureFixture, damage: str
) -> None:
    """The drawing is up to date and intact; the derived dataset is emptied, deleted or another
    figure's (copied over it): ``figure`` computes it again, keeps the drawing and says so."""
    fig3, fig9 = two_figures
    assert _cli(tmp_path, "figure", str(fig3), str(fig9), "--jobs", "1") == 0
    mine = _derived(tmp_path, "fig3")
    right = store.read_dataset(mine)
    png = tmp_path / "out" / "fig3.png"
    drawn = png.stat().st_mtime_ns
    if damage == "emptied":
        mine.write_bytes(b"")
    elif damage == "deleted":
        mine.unlink()
    else:
        shutil.copy(_derived(tmp_path, "fig9"), mine)
    capsys.readouterr()
    assert _cli(tmp_path, "figure", str(fig3)) == 0
    err = capsys.readouterr().err
    said = [line for line in _lines(err) if line.startswith("fig3:") and "member" not in line]
    assert said == [
        "fig3: computed its derived dataset"
        + (" (none was stored)" if damage == "deleted" else "")
        + "; kept its drawing (made from the same data)"
    ], err
    recomputing = [line for line in _lines(err) if "recomputing" in line]
    assert len(recomputing) == (0 if damage == "deleted" else 1), err  # a file there: why it is not used
    again = store.read_dataset(mine)
    assert again is not None and right is not None and _data_equal(again, right)
    assert png.stat().st_mtime_ns == drawn  # drawn from the same data: kept
    assert _cli(tmp_path, "figure", str(fig3)) == 0
    assert "fig3: up to date (data and drawing)" in capsys.readouterr().err


def test_figure_prints_its_numbers_and_claims(
    tmp_path: Path, two_figures: tuple[Path, Path], capsys: pytest.CaptureFixture
) -> None:
    fig3, _ = two_figures
    assert _cli(tmp_path, "figure", str(fig3)) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].endswith("fig3.png") and out[1].endswith("fig3.pdf")
    claims = [
        line for line in out if line.lstrip().startswith(("pass:", "fail:", "differs:", "not evaluated:"))
    ]
    own = targets.resolve_figure(str(fig3), Paths()).claims
    assert len(claims) == len(own) > 0
    assert all(f": {c.id}" in "\n".join(claims) for c in own)
