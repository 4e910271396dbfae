"""Tests of pipeline.workflow.sweep (sweeps on dask.distributed) and of the batch files
(pipeline.workflow.batches) the members are stored in.

* results equal the serial runner's (thread workers, and once with worker processes);
* a member that raises is reported with its name, coordinates and error while the others land
  and are cached, and the CLI exits 1;
* a rerun reads the cache in the client and ships only the missing batches;
* a batch file gives its members back bit for bit; a changed member recomputes alone; the numpy
  stacking equals xr.concat's; member keys by parts equal the whole scene's;
* with worker processes and an empty numba cache, each worker compiles or loads the kernels
  once (not once per member) and only one of them compiles: the other waits for the cache lock
  and loads what the first wrote.

Scenes are tiny (30 grains, a few time units), so the whole file runs in ~15 s.
"""

from __future__ import annotations

import contextlib
import dataclasses
import pickle
import signal
import subprocess
import sys
import textwrap
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from distributed import Client, LocalCluster, get_task_stream

from pipeline import cli
from pipeline.engine import budget, numba_cache
from pipeline.scenes.loading import load_scenario
from pipeline.scenes.scenario import Member, Scenario
from pipeline.store import netcdf as store
from pipeline.workflow import (
    batches,
    cache_keys,
    clusters,
    combine,
    runners,
    runs,
    stages,
    sweep,
    sweep_tasks,
    warm,
)
from pipeline.workflow.paths import Paths

SCENARIO = """\
title: "sweep test"
defaults:
  chain: {grains: 30}
  strikers: {count: 2, velocity: 1.0}
  law: {P: 10.0, n: 1.5}
  method: {integrator: bm4, dt_natural: 0.02}
scenes:
  gaps:
    description: "two strikers, gap swept"
    stop: {time: 10}
    record:
      peaks: {contacts: chain, threshold: 1.0e-4}
      energy: {every: 0.1}
    sweep:
      - {dim: gap, path: strikers.gaps.0, values: [0.0, 0.1, 0.2, 0.3]}
  counts:
    description: "1, 2, 3 touching strikers"
    stop: {time: 8}
    record:
      peaks: {contacts: {first: 0, last: 20}}
      fields: [{quantity: compression, at: [0, 5, 10], every: 0.1, window: [0, 8]}]
    sweep:
      - {dim: strikers, path: strikers.count, values: [1, 2, 3]}
"""

FAILING = """\
title: "sweep with a member the step guard refuses"
defaults:
  chain: {grains: 30}
  method: {integrator: bm4, dt_natural: 0.02}
scenes:
  steps:
    stop: {time: 5}
    record: {energy: {every: 0.1}}
    sweep:
      - {dim: dtn, path: method.dt_natural, values: [0.02, 50.0, 0.03]}
"""


DRIFTING = """\
title: "sweep with a member over its energy tolerance"
defaults:
  chain: {grains: 30}
  method: {integrator: bm4, dt_natural: 0.02}
scenes:
  tol:
    stop: {time: 5}
    sweep:
      - {dim: tol, path: tolerance.energy, values: [1.0e-3, 1.0e-15, 1.0e-4]}
"""
"""A member that fails while it runs (its drift, ~5e-8, over 1e-15): the step guard's refusal
of ``FAILING`` comes before any member starts where the budgets are checked (the command line)."""


def scenario_file(tmp_path: Path, text: str = SCENARIO, stem: str = "sweeptest") -> Path:
    path = tmp_path / f"{stem}.yaml"
    path.write_text(textwrap.dedent(text))
    return path


def members_of(sc: Scenario) -> list[Member]:
    return [m for g in sc.groups.values() for m in g.members]


def batches_of(sc: Scenario, size: int | None = None) -> list[runs.Batch]:
    return runs.scenario_batches(sc, size)


def paths_in(root: Path) -> Paths:
    return Paths(data=root / "data", out=root / "out")


def assert_same_members(a: list[batches.Member], b: list[batches.Member]) -> None:
    """Same data, bit for bit (the content digest covers every variable and coordinate), but for
    the members' own wall times (a batch as written or read back)."""
    assert len(a) == len(b)
    for x, y in zip(map(batches.dataset, a), map(batches.dataset, b), strict=True):
        clock = ("run_wall_time_s", "run_content_sha256", "run_history")  # when, and how long
        xr.testing.assert_identical(
            x.drop_attrs().drop_vars(clock, errors="ignore"), y.drop_attrs().drop_vars(clock, errors="ignore")
        )
        if "member" in x.dims:
            assert batches.member_attrs(x, "content_sha256") == batches.member_attrs(y, "content_sha256")
            assert batches.member_attrs(x, "sweep_coords") == batches.member_attrs(y, "sweep_coords")
        else:
            assert x.attrs["content_sha256"] == y.attrs["content_sha256"]


@contextlib.contextmanager
def two_workers(processes: bool) -> Iterator[Client]:
    """A LocalCluster of 2 workers (1 thread each) and a client that is not the default one, as
    in the CLI."""
    cluster = LocalCluster(
        n_workers=2, threads_per_worker=1, processes=processes, dashboard_address="127.0.0.1:0"
    )
    with cluster, Client(cluster, set_as_default=False) as c:
        yield c


@pytest.fixture(scope="module")
def client():
    """Two thread workers in this process (fast to start)."""
    with two_workers(processes=False) as c:
        yield c


@pytest.fixture
def no_sessions():
    """Close the clients the CLI's runners open."""
    yield
    clusters.close_all()


def test_results_equal_serial_and_combine(client, tmp_path):
    sc = load_scenario(scenario_file(tmp_path))
    members, bl = members_of(sc), batches_of(sc)
    serial_paths, dask_paths = paths_in(tmp_path / "serial"), paths_in(tmp_path / "dask")
    serial = list(runners.run_batches_serial(sc, bl, serial_paths, False))
    runner = sweep.DaskRunner(client=client, progress=False)
    dask = list(runner(sc, bl, dask_paths, False))
    assert runner.last == sweep.SweepStats(cached=0, submitted=len(members), tasks=len(bl))
    assert_same_members(serial, dask)
    # the stage entry point: read back from the cache and combined along `member` (the peaks of
    # `counts` are ragged: 1, 2, 3 strikers make different numbers of peaks)
    combined = stages.simulate_scenario(sc, dask_paths, runner=runner)
    assert runner.last == sweep.SweepStats(cached=len(members))
    reference = stages.simulate_scenario(sc, serial_paths)
    for name, g in sc.groups.items():
        ds = combined[name]
        for dim, values in g.dims.items():
            assert ds[dim].dims == ("member",) and list(ds[dim].values) == values
        timing = "run_wall_time_s"
        xr.testing.assert_identical(ds.drop_vars(timing), reference[name].drop_vars(timing))


def test_failed_member_is_reported_and_the_others_land(client, tmp_path):
    sc = load_scenario(scenario_file(tmp_path, FAILING, "failing"))
    members, bl = members_of(sc), batches_of(sc, size=1)
    paths = paths_in(tmp_path)
    runner = sweep.DaskRunner(client=client, progress=False)
    with pytest.raises(runners.SweepError) as info:
        runner(sc, bl, paths, False)
    err = info.value
    assert isinstance(err, RuntimeError)
    assert [f.name for f in err.failures] == ["steps[dtn=50.0]"]
    f = err.failures[0]
    assert f.coords == {"dtn": 50.0}
    assert f.error.startswith("SimulationError: ") and "too large" in f.error
    assert "check_step" in f.traceback
    assert "steps[dtn=50.0] (dtn=50.0): SimulationError" in str(err)
    assert str(err).startswith("1 of 3 member(s) of failing failed:")
    assert [r is None for r in err.results] == [False, True, False]
    for b, r in zip(bl, err.results, strict=True):
        keys = [cache_keys.member_key(m) for m in b.members]
        assert cache_keys.batch_path(sc, b, paths, keys).exists() == (r is not None)
    assert runner.last == sweep.SweepStats(cached=0, submitted=3, failed=1, tasks=3)
    # one batch of all three: the failed member is left out of its file, the others land
    whole = batches_of(sc)
    with pytest.raises(runners.SweepError) as info:
        sweep.DaskRunner(client=client, progress=False, local_below=0)(sc, whole, paths, True)
    (landed,) = info.value.results
    assert batches.keys_of(landed) == [cache_keys.member_key(members[i]) for i in (0, 2)]
    assert pickle.loads(pickle.dumps(err)).failures == err.failures


def test_rerun_ships_only_missing_batches(client, tmp_path):
    sc = load_scenario(scenario_file(tmp_path))
    bl = [b for b in batches_of(sc, size=2) if b.group == "gaps"]  # 2 batches of 2 members
    paths = paths_in(tmp_path)
    runner = sweep.DaskRunner(client=client, progress=False, local_below=0)
    first = list(runner(sc, bl, paths, False))
    files = sorted((paths.data / "raw" / "sweeptest").glob("gaps.batch-*.nc"))
    assert [f.name.rsplit("-", 1)[0] for f in files] == ["gaps.batch-0-1", "gaps.batch-2-3"]
    stamp = files[0].stat().st_mtime_ns
    files[1].unlink()
    with get_task_stream(client) as ts:
        again = list(runner(sc, bl, paths, False))
    assert runner.last == sweep.SweepStats(cached=2, submitted=2, tasks=1)
    ran = {str(t["key"]) for t in ts.data}
    assert len(ran) == 1 and "gaps.batch-2-3" in ran.pop()
    assert stamp == files[0].stat().st_mtime_ns
    assert_same_members(first, again)
    runner(sc, bl, paths, True)  # force: every batch computed again
    assert runner.last == sweep.SweepStats(submitted=4, tasks=2) and stamp < files[0].stat().st_mtime_ns
    stamp = files[0].stat().st_mtime_ns
    # all cached: the cluster is not even contacted (this client would fail on any use)
    idle = sweep.DaskRunner(client=object(), progress=False, local_below=0)
    assert_same_members(first, list(idle(sc, bl, paths, False)))
    assert idle.last == sweep.SweepStats(cached=4)
    # one missing batch of fewer members than local_below runs in the client (no cluster needed)
    files[0].unlink()
    idle.local_below = 3
    idle(sc, bl, paths, False)
    assert idle.last == sweep.SweepStats(cached=2, local=2)


def test_cli_scheduler_and_exit_status(client, tmp_path, monkeypatch, capsys, no_sessions):
    address = client.scheduler.address
    good, bad = scenario_file(tmp_path), scenario_file(tmp_path, DRIFTING, "drifting")
    base = ["--data", str(tmp_path / "data"), "--out", str(tmp_path / "out"), "simulate"]
    assert cli.main([*base, str(bad), "--scheduler", address]) == 1
    err = capsys.readouterr().err
    assert "sweep failed: 1 of 3 member(s)" in err and "tol[tol=1e-15] (tol=1e-15): SimulationError" in err
    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", address)
    closing = clusters.close_all
    used: list[str | None] = []
    monkeypatch.setattr(
        clusters, "close_all", lambda: (used.extend(k[0] for k in clusters._sessions), closing())
    )
    assert cli.main([*base, str(good)]) == 0
    out = capsys.readouterr().out
    assert "sweeptest/gaps.batch-0-3-" in out and "(gaps: 4 run(s))" in out  # the file written
    assert used == [address] and not clusters._sessions  # its client, closed before the command returned


def test_simulate_prints_the_files_it_stored(tmp_path, capsys):
    # the paths come from the keys the stored datasets carry; they must be the files the keys
    # of the scenario name, in batch order, and the same when everything is read back
    path = scenario_file(tmp_path)
    base = ["--data", str(tmp_path / "data"), "simulate", str(path)]
    assert cli.main(base) == 0
    first = capsys.readouterr().out.splitlines()
    sc = load_scenario(path)
    paths = Paths(data=tmp_path / "data", out=tmp_path / "out")
    expected = [
        f"{cache_keys.batch_path(sc, b, paths, cache_keys.member_keys(b.members, None, b.base))} "
        f"({b.group}: {len(b.members)} run(s))"
        for b in runs.scenario_batches(sc)
    ]
    assert first == expected
    assert all(Path(line.split(" (")[0]).is_file() for line in first)
    assert cli.main(base) == 0  # all cached: read back, nothing computed
    assert capsys.readouterr().out.splitlines() == expected


def test_cache_lock_excludes_other_processes(tmp_path):
    lock = numba_cache.numba_cache_dir() / "pipeline-warm.lock"
    probe = (
        f"import fcntl; f = open({str(lock)!r}, 'a+b')\n"
        "try:\n    fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB); print('free')\n"
        "except BlockingIOError:\n    print('held')\n"
    )

    def run_probe() -> str:
        done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
        return done.stdout

    with numba_cache.cache_lock(exclusive=True):
        held = run_probe()
    free = run_probe()
    assert (held.strip(), free.strip()) == ("held", "free")


def test_worker_processes_cold_numba_cache(tmp_path, monkeypatch):
    """Worker processes with an empty numba cache: the results equal the serial run's, each
    worker compiled or loaded the kernels once for all its members, and only one compiled."""
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "numba"))  # inherited by the workers
    sc = load_scenario(scenario_file(tmp_path))
    bl = batches_of(sc, size=2)
    serial = list(runners.run_batches_serial(sc, bl, paths_in(tmp_path / "serial"), False))
    with two_workers(processes=True) as c:
        runner = sweep.DaskRunner(client=c, progress=False)
        dask = list(runner(sc, bl, paths_in(tmp_path / "dask"), False))
        per_worker = c.run(warm.numba_stats, ["bm4/law3"])
        again = c.run(warm.warm_numba, ["bm4/law3"])
        homes = c.run(numba_cache.numba_cache_dir)
    assert_same_members(serial, dask)
    assert set(map(str, homes.values())) == {str(tmp_path / "numba")}
    loops = [s["pipeline.engine.kernels.advance.advance_bm4_law3"] for s in per_worker.values()]
    assert len(loops) == 2
    assert all(s["overloads"] == 1 and s["hits"] + s["misses"] == 1 for s in loops), loops
    assert sorted(s["misses"] for s in loops) == [0, 1], loops  # one compiled, the other loaded
    assert all(v == {"bm4/law3": "in memory"} for v in again.values())
    assert list((tmp_path / "numba" / "pipeline-warm").glob("bm4-law3-*.ok"))


def test_batch_file_round_trip_and_one_changed_member(tmp_path):
    """Members read back from a batch file are the datasets simulated, bit for bit; a member
    whose scene changes recomputes alone and the others are read from the old file."""
    sc = load_scenario(scenario_file(tmp_path))
    paths = paths_in(tmp_path)
    (bl,) = [b for b in batches_of(sc) if b.group == "counts"]  # ragged peaks
    stored = runs.simulate_batch(sc, bl, paths)
    fresh = [runs.compute_member(sc, m) for m in bl.members]
    for i, ds in enumerate(fresh):
        back = batches.unpack(stored, i)
        assert back.attrs["content_sha256"] == store.content_sha256(ds)
        xr.testing.assert_identical(back.drop_attrs(), ds.drop_attrs())
    changed = dataclasses.replace(
        bl.members[1], scene=bl.members[1].scene.model_copy(update={"description": "changed"})
    )
    other = dataclasses.replace(bl, members=[bl.members[0], changed, bl.members[2]])
    ran: list[str] = []
    real = runs.compute_part

    def counting(scenario, member, progress=False, **given):
        ran.append(member.scene.name)
        return real(scenario, member, progress, **given)

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(runs, "compute_part", counting)
        again = runs.simulate_batch(sc, other, paths)
    assert ran == [changed.scene.name]
    assert batches.keys_of(again) == [cache_keys.member_key(m) for m in other.members]
    assert len(batches.group_files(cache_keys.raw_folder(sc, paths), "counts")) == 1
    first = store.prepare(fresh[0])
    one = store.prepare(batches.pack([first], ["k"]))  # a batch of one keeps its member's digest
    assert batches.member_attrs(one, "content_sha256") == [first.attrs["content_sha256"]]
    assert batches.unpack(one, 0).attrs["content_sha256"] == first.attrs["content_sha256"]


def test_numpy_stack_equals_concat(tmp_path):
    """The numpy stacking of batches gives what xr.concat's outer join gives: members into a
    batch (ragged peaks, int and float variables), and batches into a group."""
    sc = load_scenario(scenario_file(tmp_path))
    for g in sc.groups.values():
        members = [store.prepare(runs.compute_member(sc, m)) for m in g.members]
        ragged = batches.ragged_dims(members)
        fast = batches._numpy_stack(members, ragged)
        assert fast is not None
        xr.testing.assert_identical(fast, batches.concat_stack(members, ragged))
        parts = [batches.public(batches.pack(ms, ["k"] * len(ms))) for ms in (members[:2], members[2:])]
        ragged = batches.ragged_dims(parts)
        fast = batches._numpy_stack(parts, ragged)
        assert fast is not None
        xr.testing.assert_identical(fast, batches.concat_stack(parts, ragged))


def test_members_as_parts_pack_as_their_datasets(tmp_path):
    """A batch stacks its members as Parts (variables and attributes, no Dataset each): each
    prepared Part is its Dataset as stored, and the batch packed from Parts is the one packed
    from the Datasets, attributes included."""
    sc = load_scenario(scenario_file(tmp_path))
    for g in sc.groups.values():
        parts = [runs.compute_part(sc, m) for m in g.members]
        datasets = [store.prepare(p.dataset()) for p in parts]
        for p in parts:
            p.attrs = store.prepare_in_place(p.variables, p.attrs)
        for p, ds in zip(parts, datasets, strict=True):
            assert p.attrs == ds.attrs
            xr.testing.assert_identical(p.dataset(), ds)
        keys = [str(i) for i in range(len(parts))]
        xr.testing.assert_identical(batches.pack(parts, keys), batches.pack(datasets, keys))


def test_a_batch_file_is_the_one_its_members_datasets_make(tmp_path):
    """The batch ``simulate_batch`` stacks from Parts and writes with netCDF4 alone is the file
    its members' Datasets, packed and written through xarray, make: the same variables, dims and
    attributes in the same order, the same values -- but for when it was written and the
    members' wall times (and so the file's digest)."""
    import netCDF4

    def read(path: Path) -> tuple[list, dict]:
        with netCDF4.Dataset(path) as nc:
            nc.set_auto_maskandscale(False)
            attrs = [(k, nc.getncattr(k)) for k in nc.ncattrs()]
            data = {
                n: (v.dimensions, repr([(a, v.getncattr(a)) for a in v.ncattrs()]), v[...])  # repr: NaN fill
                for n, v in nc.variables.items()
            }
        return attrs, data

    sc = load_scenario(scenario_file(tmp_path))
    b = next(b for b in runs.scenario_batches(sc) if b.sweep)
    stored = runs.simulate_batch(sc, b, paths_in(tmp_path))
    keys = batches.keys_of(stored)
    written = runs.batch_path(sc, b, paths_in(tmp_path), keys)
    members = [store.prepare(runs.compute_member(sc, m)) for m in b.members]
    store.write_dataset(batches.pack(members, keys), tmp_path / "through_xarray.nc")
    (a_attrs, a_data), (x_attrs, x_data) = read(written), read(tmp_path / "through_xarray.nc")
    when = {"history", store.SHA_ATTR}
    assert [k for k, _ in a_attrs] == [k for k, _ in x_attrs]
    assert [(k, v) for k, v in a_attrs if k not in when] == [(k, v) for k, v in x_attrs if k not in when]
    assert list(a_data) == list(x_data)
    for name, (dims, attrs, values) in a_data.items():
        assert (dims, attrs) == x_data[name][:2], name
        if name != "run_wall_time_s":
            assert values.tolist() == x_data[name][2].tolist(), name


def test_batch_size_follows_the_members_memory(tmp_path, monkeypatch):
    """Small scenes fill batches of batches.SIZE; members that would take more than
    BATCH_BYTES together are cut into smaller batches."""
    sc = load_scenario(scenario_file(tmp_path))
    gaps = sc.groups["gaps"].members
    assert runs.batch_size(gaps) == batches.SIZE
    each = budget.estimate(gaps[0].scene).memory_bytes
    monkeypatch.setattr(runs, "BATCH_BYTES", 2.5 * each)
    cut = [b for b in runs.scenario_batches(sc) if b.group == "gaps"]
    assert [len(b.members) for b in cut] == [2, 2]


def test_combine_takes_batches_one_by_one(tmp_path):
    """combine reads its batches once, in order (simulate_scenario hands them over one by one
    and drops each), and gives what it gives from a list; the per-member run attributes are the
    arrays np.asarray makes of them (the scene JSON copied in chunks)."""
    sc = load_scenario(scenario_file(tmp_path))
    paths = paths_in(tmp_path)
    for name, g in sc.groups.items():
        parts = list(runners.run_batches_serial(sc, batches_of(sc, size=2), paths, False))
        mine = [p for b, p in zip(batches_of(sc, size=2), parts, strict=True) if b.group == name]
        whole = combine.combine(g, mine)
        xr.testing.assert_identical(combine.combine(g, iter(mine)), whole)
        scenes = [s for p in mine for s in batches.member_attrs(p, "scene_json")]
        assert whole["run_scene_json"].dtype == np.asarray(scenes).dtype
        assert list(whole["run_scene_json"].values) == scenes
    values = ["a", "bcd", ""] * 3000  # more than one chunk
    assert (combine._column(values) == np.asarray(values)).all()
    assert combine._column(values).dtype == np.asarray(values).dtype


def test_combine_keeps_another_codes_version_where_a_member_has_one(tmp_path):
    """A sweep whose members ran in two codes (the peers figure) keeps the other code's version
    per member (``run_peer_version``, empty for the engine's members); a sweep of the engine
    alone gets no such column."""
    sc = load_scenario(scenario_file(tmp_path))
    paths = paths_in(tmp_path)
    name, g = next(iter(sc.groups.items()))
    parts = [
        p
        for b, p in zip(
            batches_of(sc, size=2), runners.run_batches_serial(sc, batches_of(sc, size=2), paths, False)
        )
        if b.group == name
    ]
    assert "run_peer_version" not in combine.combine(g, parts)
    members = [batches.unpack(p, i) for p in parts for i in range(p.sizes["member"])]
    members[0].attrs["peer_version"] = "LAMMPS 20250722"
    mixed = batches.pack(members, [f"k{i}" for i in range(len(members))])
    assert list(combine.combine(g, [mixed])["run_peer_version"].values) == ["LAMMPS 20250722"] + [""] * (
        len(members) - 1
    )


def test_member_keys_by_parts_equal_the_whole_scene_keys(tmp_path):
    """Keys computed from the base scene's shared parts are member_key's, member by member: for
    quick members (a swept gap and velocity) and for members built whole (a swept count)."""
    text = SCENARIO.replace(
        "values: [0.0, 0.1, 0.2, 0.3]}",
        "values: [0.0, 0.1, 0.2, 0.3]}\n      - {dim: v0, path: strikers.velocity, values: [0.5, 2.0]}",
    )
    sc = load_scenario(scenario_file(tmp_path, text))
    for g in sc.groups.values():
        assert cache_keys.member_keys(g.members, base=g.base) == [cache_keys.member_key(m) for m in g.members]
        assert cache_keys.member_keys(g.members) == [cache_keys.member_key(m) for m in g.members]
        texts = [t for _, t in cache_keys.member_texts(g.members, base=g.base)]
        assert texts == [store.canonical_json(cache_keys.scene_json(m)) for m in g.members]
    assert len(sc.groups["gaps"].members) == 8


def test_stack_of_members_with_different_time_grids(tmp_path):
    """Members whose indexed dims differ (energy sampled on each step's grid): stack is the
    outer join xr.concat gives."""
    text = FAILING.replace("[0.02, 50.0, 0.03]", "[0.02, 0.025, 0.03]")
    sc = load_scenario(scenario_file(tmp_path, text, "grids"))
    members = [store.prepare(runs.compute_member(sc, m)) for m in sc.groups["steps"].members]
    assert len({m.sizes["energy_time"] for m in members}) > 1
    ragged = batches.ragged_dims(members)
    xr.testing.assert_identical(batches.stack(members, ragged), batches.concat_stack(members, ragged))


def test_serial_failure_loses_none_of_the_other_members(tmp_path, capsys):
    """The serial runner goes on past a failing member: the members after it are computed and
    stored too, each failure is printed as it happens, and the runner ends with the sweep's
    error counting members (not batches); a rerun computes only the failed member."""
    sc = load_scenario(scenario_file(tmp_path, FAILING, "failing"))
    members = sc.groups["steps"].members
    for size in (3, 1):  # one batch of three; three of one
        bl, paths = batches_of(sc, size=size), paths_in(tmp_path / str(size))
        with pytest.raises(runners.SweepError) as info:
            list(runners.run_batches_serial(sc, bl, paths, True, progress=False))
        err = info.value
        assert [f.name for f in err.failures] == ["steps[dtn=50.0]"] and "too large" in err.failures[0].error
        assert str(err).startswith("1 of 3 member(s) of failing failed:")
        assert "member failed: steps[dtn=50.0] (dtn=50.0): SimulationError" in capsys.readouterr().err
        held = [
            k for f in batches.group_files(cache_keys.raw_folder(sc, paths), "steps")
            for k in batches.keys_of(store.read_dataset(f))
        ]  # fmt: skip
        assert sorted(held) == sorted(cache_keys.member_key(members[i]) for i in (0, 2))
    files = {f: f.stat().st_mtime_ns for f in batches.group_files(cache_keys.raw_folder(sc, paths), "steps")}
    with pytest.raises(runners.SweepError):
        list(runners.run_batches_serial(sc, bl, paths, False, progress=False))
    assert {f: f.stat().st_mtime_ns for f in files} == files  # the others read back, not rewritten
    assert pickle.loads(pickle.dumps(err)).members == 3
    # the command line: exit status 1, the error counts the members
    drifting = scenario_file(tmp_path, DRIFTING, "drifting")
    assert cli.main(["--data", str(tmp_path / "cli"), "simulate", str(drifting)]) == 1
    assert "sweep failed: 1 of 3 member(s) of drifting failed:" in capsys.readouterr().err
    assert len(list((tmp_path / "cli").rglob("tol.batch-0-2-*.nc"))) == 1  # the two others, stored


def test_simulate_scenario_holds_one_batch_at_a_time(tmp_path, monkeypatch):
    """The runner's batches are combined as they come: when the next batch is asked for, the
    one before is gone (only what the combined dataset keeps of it is left), and the result is
    what combining the whole list gives."""
    import gc
    import weakref

    monkeypatch.setattr(runs, "batch_size", lambda members: 2)  # several batches per group
    sc = load_scenario(scenario_file(tmp_path))
    paths = paths_in(tmp_path)
    alive: list[weakref.ref] = []

    def runner(scenario, batch_list, p, force):
        for ds in runners.run_batches_serial(scenario, batch_list, p, force):
            gc.collect()
            assert [r for r in alive if r() is not None] == []
            alive.append(weakref.ref(ds))
            yield ds
            del ds

    streamed = stages.simulate_scenario(sc, paths, runner=runner)
    bl = runs.scenario_batches(sc)
    assert len(alive) == len(bl) > len(sc.groups)
    listed = list(runners.run_batches_serial(sc, bl, paths, False))
    for name, g in sc.groups.items():
        mine = [p for b, p in zip(bl, listed, strict=True) if b.group == name]
        xr.testing.assert_identical(streamed[name], combine.combine(g, mine))


def test_tasks_return_summaries_and_a_disk_not_shared(client, tmp_path, monkeypatch):
    """A task sends back where it wrote its batch and the keys in it, not the batch; a client
    that does not see the workers' disk (here: the workers write under another folder) gets
    the batch read on the worker that wrote it and writes it into its own cache."""
    sc = load_scenario(scenario_file(tmp_path))
    bl = batches_of(sc, size=2)
    summary, failed = client.submit(
        sweep_tasks.batch_task, sc, bl[0], paths_in(tmp_path / "w0"), False
    ).result()
    assert isinstance(summary, sweep_tasks.Landed) and failed == []
    assert Path(summary.path).exists() and summary.worker in client.nthreads()
    assert list(summary.keys) == cache_keys.member_keys(bl[0].members, None, bl[0].base)
    assert len(pickle.dumps(summary)) < 2000

    reference = list(runners.run_batches_serial(sc, bl, paths_in(tmp_path / "serial"), False))
    theirs = paths_in(tmp_path / "worker-disk")
    monkeypatch.setattr(sweep, "_absolute", lambda paths: Paths(theirs.data.resolve(), theirs.out))
    mine = paths_in(tmp_path / "client-disk")
    runner = sweep.DaskRunner(client=client, progress=False, local_below=0)
    got = list(runner(sc, bl, mine, False))
    assert runner.last == sweep.SweepStats(submitted=len(members_of(sc)), tasks=len(bl))
    assert_same_members(reference, got)
    names = lambda p: sorted(f.name for f in (p.data / "raw").rglob("*.nc"))  # noqa: E731
    assert names(mine) == names(theirs) != []


def test_cached_file_found_corrupt_when_read_is_computed_again(tmp_path):
    """The dask runner takes a batch file of the expected name as cached without reading it;
    found corrupt when the caller gets to it, the batch is computed in the client (the cluster
    is never contacted: this client would fail on any use) and written again."""
    sc = load_scenario(scenario_file(tmp_path))
    bl = batches_of(sc, size=2)
    paths = paths_in(tmp_path)
    reference = list(runners.run_batches_serial(sc, bl, paths, False))
    keys = cache_keys.member_keys(bl[0].members, None, bl[0].base)
    file = cache_keys.batch_path(sc, bl[0], paths, keys)
    file.write_bytes(file.read_bytes()[:100])
    runner = sweep.DaskRunner(client=object(), progress=False, local_below=0)
    again = list(runner(sc, bl, paths, False))
    assert runner.last == sweep.SweepStats(cached=len(members_of(sc)))
    assert_same_members(reference, again)
    assert store.read_dataset(file) is not None


def test_interrupt_stops_the_local_cluster_and_removes_its_workers_temporary_files(tmp_path, monkeypatch):
    """Ctrl-C during a LocalCluster sweep: the runner closes the cluster (its workers may be
    killed mid-write) and removes the temporary files of writers that are gone, then the
    interrupt goes on; a given client's cluster is left alone."""
    sc = load_scenario(scenario_file(tmp_path))
    paths = paths_in(tmp_path)
    folder = cache_keys.raw_folder(sc, paths)
    folder.mkdir(parents=True)
    gone = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True
    )
    pid = int(gone.stdout)  # a process that has exited: a worker killed mid-write
    closed = []
    monkeypatch.setattr(sweep, "close_all", lambda: closed.append(True))

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt
        yield

    monkeypatch.setattr(sweep.DaskRunner, "_run_cluster", interrupted)
    for runner, stops in ((sweep.DaskRunner(progress=False, local_below=0), True),
                          (sweep.DaskRunner(client=object(), progress=False, local_below=0), False)):  # fmt: skip
        temp = folder / f".gaps.batch-0-3-abc.{pid}.0123456789ab.tmp.nc"
        temp.write_bytes(b"half a file")
        with pytest.raises(KeyboardInterrupt):
            runner(sc, batches_of(sc), paths, False)
        assert closed == [True] * stops and temp.exists() != stops
        closed.clear()
        temp.unlink(missing_ok=True)


def test_cluster_workers_leave_a_terminals_ctrl_c_to_the_command():
    """A LocalCluster's workers start with Ctrl-C ignored (a terminal's reaches every process of
    the group: workers stopped mid-task printed tracebacks, and a close could wait forever); the
    command alone is interrupted and closes its cluster, a close not cut short by it."""
    probe = [sys.executable, "-c", "import signal; print(signal.getsignal(signal.SIGINT) is signal.SIG_IGN)"]
    before = signal.getsignal(signal.SIGINT)  # a background job (CI's) may ignore SIGINT already
    with clusters._without_interrupts():
        inside = subprocess.run(probe, capture_output=True, text=True, check=True).stdout.strip()
    outside = subprocess.run(probe, capture_output=True, text=True, check=True).stdout.strip()
    assert (inside, outside) == ("True", str(before is signal.SIG_IGN))
    assert signal.getsignal(signal.SIGINT) is before  # restored


def test_a_sweep_that_records_nothing_reads_its_members_back(tmp_path):
    """Members that record nothing (only their attributes are stored) are read back from their
    batch file when the sweep grows by a member; only the new one is computed."""
    text = """\
    defaults:
      chain: {grains: 30}
      method: {integrator: bm4, dt_natural: 0.02}
    scenes:
      bare:
        stop: {time: 5}
        sweep:
          - {dim: v, path: strikers.velocity, values: VALUES}
    """
    paths = paths_in(tmp_path)
    first = load_scenario(scenario_file(tmp_path, text.replace("VALUES", "[0.5, 1.0]"), "bare"))
    stages.simulate_scenario(first, paths)
    grown = load_scenario(scenario_file(tmp_path, text.replace("VALUES", "[0.5, 1.0, 1.5]"), "bare"))
    computed = []
    original = runs.compute_part
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(
            runs,
            "compute_part",
            lambda sc, m, *a, **k: (computed.append(m.scene.name), original(sc, m, *a, **k))[1],
        )
        ds = stages.simulate_scenario(grown, paths)["bare"]
    assert computed == ["bare[v=1.5]"]
    assert list(ds["v"].values) == [0.5, 1.0, 1.5] and ds.sizes["member"] == 3


def test_a_sweep_error_lists_ten_failures_and_counts_the_rest():
    """Its message stays readable with many failures (each was printed as it happened); the
    error holds them all."""
    failures = [runners.MemberFailure(f"s[v={i}]", {"v": i}, "SimulationError: drift") for i in range(12)]
    err = runners.SweepError("big", failures, [], 600)
    lines = str(err).splitlines()
    assert lines[0] == "12 of 600 member(s) of big failed:" and len(lines) == 1 + runners.LISTED_FAILURES + 1
    assert lines[-1] == "  ... and 2 more (each printed as it failed)" and len(err.failures) == 12
