"""The timing stage (``pipeline.workflow.timing``): a figure whose module defines ``time_runs`` has
its measurements stored as raw data between simulate and analyse, cached like runs, measured again
with ``force`` or when its code changes; its ``analyse`` receives them and runs nothing.  And the
timing helpers it is built on (``pipeline.analysis.timing``)."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from pipeline.analysis import timing as at
from pipeline.scenes.model import Scene
from pipeline.store import netcdf as store
from pipeline.workflow import cache_keys, stages, timing
from pipeline.workflow.figures import find_figures
from pipeline.workflow.paths import FIGURES, Paths

YAML = """extends: paper.yaml
title: "Supplementary: a timed run"
figure:
  caption: "One striker on 40 grains, its run timed."
scenes:
  one:
    strikers: {count: 1}
    chain: {grains: 40}
    stop: {time: 10}
    record:
      final_state: true
"""

MODULE = '''"""A figure with a timing stage: ``time_runs`` reruns its scene, ``analyse`` reads the timing."""

import xarray as xr

from pipeline.analysis import timing
from pipeline.scenes.model import Scene
from pipeline.store import members
from pipeline.store.variables import Variable

VARIABLES = {"wall_time_s": Variable((), "s", "median wall time of the reruns")}


def time_runs(raws):
    scene = Scene.model_validate(members.scene(raws["one"]))
    timed = timing.time_scenes([timing.timed_scene(scene)], REPEATS)
    return xr.Dataset({"wall_time_s": (("repeat", "run"), timed.walls)})


REPEATS = 2


def analyse(raws, timings):
    return xr.Dataset({"wall_time_s": ((), float(timings["wall_time_s"].median()))})


def plot(derived, stem_path):
    return []
'''


def _figures(tmp_path: Path) -> Path:
    figs = tmp_path / "figures"
    figs.mkdir()
    shutil.copy(FIGURES / "paper.yaml", figs / "paper.yaml")
    (figs / "timed.yaml").write_text(YAML, encoding="utf-8")
    (figs / "timed.py").write_text(MODULE, encoding="utf-8")
    return figs


def _walls(paths: Paths) -> tuple[list[Path], np.ndarray]:
    files = sorted((paths.data / "raw" / "timed").glob(f"{timing.STEM}-*.nc"))
    ds = store.read_dataset(files[-1])
    assert ds is not None
    return files, ds["wall_time_s"].values


def test_timings_are_raw_data_cached_with_their_runs_and_measured_again_with_force(tmp_path: Path) -> None:
    figs = _figures(tmp_path)
    paths = Paths(tmp_path / "data", tmp_path / "out", figs)
    fig = find_figures(figs).get("timed")
    assert fig.timed and "module" not in fig.__dict__  # known from the source, not imported
    derived, hit = stages.analyse_figure(fig, paths)
    assert not hit
    files, first = _walls(paths)
    assert len(files) == 1 and first.shape == (2, 1) and np.all(first > 0)
    stored = store.read_dataset(files[0])
    assert stored is not None  # with the machine it was measured on and its key, as a run's
    assert {"machine_cpu", "code_commit", "scene_json", store.KEY_ATTR} <= set(stored.attrs)
    assert float(derived["wall_time_s"]) == float(np.median(first))
    # the derived dataset gone, the timings are read back, not measured again
    shutil.rmtree(paths.data / "derived")
    again, hit = stages.analyse_figure(fig, paths)
    assert not hit and float(again["wall_time_s"]) == float(derived["wall_time_s"])
    assert np.array_equal(_walls(paths)[1], first)
    # force measures again (a stopwatch never reads the same twice to the nanosecond)
    stages.analyse_figure(fig, paths, force=True)
    assert not np.array_equal(_walls(paths)[1], first)


def test_timings_follow_their_code_and_the_derived_key_follows_them(tmp_path: Path) -> None:
    figs = _figures(tmp_path)
    fig = find_figures(figs).get("timed")
    keys = cache_keys.raw_keys(fig)
    before = (timing.timings_key(fig, keys), cache_keys.derived_key(fig))
    (figs / "timed.py").write_text(MODULE.replace("REPEATS = 2", "REPEATS = 3"), encoding="utf-8")
    fig = find_figures(figs).get("timed")
    after = (timing.timings_key(fig, keys), cache_keys.derived_key(fig))
    assert after[0] != before[0] and after[1] != before[1]
    # a figure without a timing stage keeps the key of its runs alone
    (figs / "timed.py").write_text(
        MODULE.replace("def time_runs(raws)", "def _unused(raws)"), encoding="utf-8"
    )
    plain = find_figures(figs).get("timed")
    assert not plain.timed and timing.input_keys(plain, keys) == []


def _runs(velocities: list[np.ndarray], pad: int) -> tuple[list[xr.Dataset], xr.Dataset]:
    reruns = [xr.Dataset({"final_velocity": ("grain_all", v)}) for v in velocities]
    raw = np.full((len(velocities), max(v.size for v in velocities) + pad), np.nan)
    for i, v in enumerate(velocities):
        raw[i, : v.size] = v
    return reruns, xr.Dataset({"final_velocity": (("member", "grain_all"), raw)})


def test_reruns_reproduce_the_raw_runs_only_bit_for_bit() -> None:
    v = [np.array([0.1, 0.2, 0.3]), np.array([1.0, 2.0])]
    reruns, raw = _runs(v, pad=2)  # the raw grain axis padded past the shorter run
    assert at.reproduce(reruns, raw)
    reruns[1]["final_velocity"].values[0] = np.nextafter(1.0, 2.0)  # one ulp off
    assert not at.reproduce(reruns, raw)


def test_time_scenes_warms_up_each_integrator_then_interleaves(monkeypatch: pytest.MonkeyPatch) -> None:
    order: list[str] = []

    def fake(scene: Scene) -> xr.Dataset:
        order.append(scene.name)
        return xr.Dataset(attrs={"wall_time_s": float(len(order))})

    monkeypatch.setattr(at, "simulate", fake)
    base = {"strikers": {"count": 1}, "chain": {"grains": 10}, "stop": {"time": 1.0}}
    scenes = [
        Scene.model_validate({**base, "name": n, "method": {"integrator": i, "dt_natural": 0.01}})
        for n, i in (("a", "bm4"), ("b", "bm4"), ("c", "verlet"))
    ]
    timed = at.time_scenes(scenes, 2)
    # one untimed warm-up per integrator (its first scene), then two interleaved passes
    assert sorted(order[:2]) == ["a", "c"] and order[2:] == ["a", "b", "c", "a", "b", "c"]
    assert timed.walls.tolist() == [[3.0, 4.0, 5.0], [6.0, 7.0, 8.0]]
    assert timed.median.tolist() == [4.5, 5.5, 6.5] and len(timed.last) == 3


def test_plan_says_timings_cached_only_of_a_file_stored_under_their_key(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """``plan`` reads the stored key, as the reader checks it: a damaged timings file is 'to
    measure', and the next analysis measures again (never reads it as cached)."""
    from pipeline.cli import main

    figs = _figures(tmp_path)
    paths = Paths(tmp_path / "data", tmp_path / "out", figs)
    cli = ["--figures", str(figs), "--data", str(paths.data), "plan", "timed"]
    assert main(cli) == 0 and "timings to measure" in capsys.readouterr().out
    stages.analyse_figure(find_figures(figs).get("timed"), paths)
    assert main(cli) == 0 and "timings cached" in capsys.readouterr().out
    (files, _) = _walls(paths)
    files[0].write_bytes(files[0].read_bytes()[:1000])  # a file cut short (a full disk, a kill)
    assert main(cli) == 0 and "timings to measure" in capsys.readouterr().out
