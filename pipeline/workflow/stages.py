"""The three stages, each runnable alone and each reading only what the one before wrote:

    simulate  scene member            -> data/raw/<scenario>/<member>-<key>.nc
    analyse   raw datasets of a file  -> data/derived/<scenario>-<key>.nc
    plot      derived dataset         -> figures/out/<scenario>.png and .pdf

A dataset's key hashes its resolved scene (or, for derived data, the keys of its inputs) and
the source of the code that computes it, so an unchanged input is read back, not recomputed.
"""

from __future__ import annotations

import importlib.util
import json
import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import xarray as xr

from pipeline.engine.simulate import simulate
from pipeline.scenes.loading import Member, Scenario, SceneGroup, load_scenario
from pipeline.store import netcdf as store
from pipeline.store.provenance import code_hash

REPO = Path(__file__).resolve().parents[2]
FIGURES = REPO / "figures"
DATA = REPO / "data"
OUT = FIGURES / "out"

SIMULATE_CODE = ("pipeline.engine.kernels", "pipeline.engine.chain", "pipeline.engine.record", "pipeline.engine.simulate",
                 "pipeline.engine.reference", "pipeline.engine.integrators", "pipeline.scenes.model")
ANALYSE_CODE = ("pipeline.workflow.analyses", "pipeline.analysis.solitons", "pipeline.analysis.spectra", "pipeline.analysis.exponents",
                "pipeline.analysis.work_precision", "pipeline.analysis.travelling_wave", "pipeline.engine.chain", "pipeline.scenes.model",
                "pipeline.workflow.stages")
"""The code behind a derived dataset (not the claims, the report or the CLI, which only read it)."""


@dataclass(frozen=True)
class Paths:
    """Where a run's data and figures go (``data/`` and ``figures/out/`` by default)."""

    data: Path = DATA
    out: Path = OUT


def member_key(member: Member) -> str:
    return store.scene_hash(member.scene.model_dump(mode="json"), code_hash(SIMULATE_CODE))


def member_path(scenario: Scenario, member: Member, paths: Paths) -> Path:
    return store.dataset_path(paths.data, "raw", scenario.file.stem, member.scene.name, member_key(member))


def simulate_member(scenario: Scenario, member: Member, paths: Paths, force: bool = False,
                    progress: bool = False) -> tuple[xr.Dataset, bool]:
    """Raw dataset of one member, from the cache when its key is unchanged.  Returns (ds, hit)."""
    scene_json = member.scene.model_dump(mode="json")

    def compute() -> xr.Dataset:
        ds = simulate(member.scene, progress=progress)
        ds.attrs = {
            **store.cf_attrs(f"{scenario.title or scenario.file.stem}: {member.scene.name}",
                             comment=member.scene.description),
            **store.provenance_attrs(scene_json, REPO, **ds.attrs),
            "sweep_coords": json.dumps(member.coords),
        }
        return ds

    return store.cached(member_path(scenario, member, paths), compute, force=force)


MemberRunner = Callable[[Scenario, list[Member], Paths, bool], list[xr.Dataset]]


def run_members_serial(scenario: Scenario, members: list[Member], paths: Paths, force: bool) -> list[xr.Dataset]:
    """Simulate members one after the other with one progress bar over them."""
    from tqdm import tqdm

    out = []
    for m in tqdm(members, desc=scenario.file.stem, unit="run", leave=False, disable=len(members) < 2):
        out.append(simulate_member(scenario, m, paths, force, progress=len(members) == 1)[0])
    return out


def combine(group: SceneGroup, datasets: list[xr.Dataset]) -> xr.Dataset:
    """One dataset per scene group: a sweep is stacked along ``member`` with each sweep
    dimension as a coordinate of it; ragged dims (peaks) are padded with NaN."""
    if not group.dims:
        return datasets[0]
    parts = [d.copy() for d in datasets]
    for p in parts:
        p.attrs = {}
    # dims without an index whose length differs between members (peaks) cannot be aligned:
    # index them 0..len-1 so the outer join pads them with NaN, and drop that index afterwards
    ragged = sorted({str(d) for p in parts for d in p.dims if d not in p.indexes
                     and len({q.sizes.get(d) for q in parts}) > 1})
    parts = [p.assign_coords({d: (d, list(range(p.sizes[d]))) for d in ragged if d in p.dims}) for p in parts]
    ds = xr.concat(parts, dim="member", join="outer", combine_attrs="drop_conflicts",
                   data_vars="all", coords="different", compat="equals")
    ds = ds.drop_vars(ragged)
    ds = ds.assign_coords(member=("member", list(range(len(datasets)))))
    for dim in group.dims:
        ds = ds.assign_coords({dim: ("member", [m.coords[dim] for m in group.members])})
    for name in ("wall_time_s", "energy_rel_drift", "momentum_rel_drift", "dt", "steps", "end_time", "scene_json"):
        ds[f"run_{name}"] = ("member", [d.attrs.get(name) for d in datasets])
    return ds


def simulate_scenario(scenario: Scenario, paths: Paths, force: bool = False,
                      runner: MemberRunner = run_members_serial) -> dict[str, xr.Dataset]:
    """Every group of a scenario file, simulated (or read back) and combined."""
    members = [m for g in scenario.groups.values() for m in g.members]
    results = runner(scenario, members, paths, force)
    by_name = {m.scene.name: ds for m, ds in zip(members, results)}
    return {name: combine(g, [by_name[m.scene.name] for m in g.members]) for name, g in scenario.groups.items()}


def analysis_for(scenario: Scenario) -> Callable[[dict[str, xr.Dataset]], xr.Dataset]:
    from pipeline.workflow.analyses import ANALYSES

    return ANALYSES[scenario.file.stem]


def derived_path(scenario: Scenario, paths: Paths) -> Path:
    keys = [member_key(m) for g in scenario.groups.values() for m in g.members]
    key = store.scene_hash({"inputs": keys, "analysis": scenario.file.stem}, code_hash(ANALYSE_CODE))
    return store.dataset_path(paths.data, "derived", scenario.file.stem, scenario.file.stem, key)


def analyse_scenario(scenario: Scenario, paths: Paths, force: bool = False,
                     runner: MemberRunner = run_members_serial) -> tuple[xr.Dataset, bool]:
    """Derived dataset of a scenario file (simulating what is missing first)."""

    def compute() -> xr.Dataset:
        raws = simulate_scenario(scenario, paths, force=force, runner=runner)
        t0 = time.perf_counter()
        ds = analysis_for(scenario)(raws)
        ds.attrs = {**store.cf_attrs(f"{scenario.title or scenario.file.stem}: derived"),
                    **store.provenance_attrs({"scenario": str(scenario.file.name)}, REPO),
                    **ds.attrs, "analysis_wall_time_s": time.perf_counter() - t0}
        return ds

    return store.cached(derived_path(scenario, paths), compute, force=force)


def plot_scenario(scenario: Scenario, derived: xr.Dataset, paths: Paths) -> list[Path]:
    """Draw the figure of a scenario file from its derived dataset (PNG and PDF)."""
    script = scenario.file.with_suffix(".py")
    spec = importlib.util.spec_from_file_location(f"figure_{scenario.file.stem}", script)
    if spec is None or spec.loader is None or not script.exists():
        raise KeyError(f"no drawing script {script} beside {scenario.file.name}")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    paths.out.mkdir(parents=True, exist_ok=True)
    return module.plot(derived, paths.out / scenario.file.stem)


def figure_files() -> dict[str, Path]:
    """Scenario files that make a figure: figures/<stem>.yaml with a figures/<stem>.py beside it."""
    return {p.stem: p for p in sorted(FIGURES.glob("*.yaml")) if (FIGURES / f"{p.stem}.py").exists()}


def resolve_target(target: str) -> Path:
    """A figure number (``4``), a stem (``fig4``) or a path to a scenario file."""
    files = figure_files()
    if target.isdigit() and f"fig{target}" in files:
        return files[f"fig{target}"]
    if target in files:
        return files[target]
    p = Path(target)
    if p.suffix in (".yaml", ".yml") and p.exists():
        return p
    raise KeyError(f"no figure or scenario file {target!r}; known: {', '.join(files) or 'none'}")


def drawing_key(scenario: Scenario, paths: Paths) -> str:
    """What a figure's files depend on: its derived dataset (by key) and the drawing code."""
    script = scenario.file.with_suffix(".py")
    return store.scene_hash({"derived": derived_path(scenario, paths).name, "script": script.read_text()},
                            code_hash(("pipeline.publish.plotting",)))


def _drawn_record(scenario: Scenario, paths: Paths) -> Path:
    return paths.out / f".{scenario.file.stem}.drawn.json"


def up_to_date_drawing(scenario: Scenario, paths: Paths) -> list[Path] | None:
    """The figure's files when they were drawn from the current derived data and code."""
    record = _drawn_record(scenario, paths)
    try:
        saved = json.loads(record.read_text())
    except (OSError, ValueError):
        return None
    files = [Path(f) for f in saved.get("files", [])]
    if saved.get("key") != drawing_key(scenario, paths) or not files or not all(f.exists() for f in files):
        return None
    return files


def make_figure(target: str, paths: Paths = Paths(), force: bool = False,
                runner: MemberRunner = run_members_serial) -> list[Path]:
    """All stages for one figure; a figure already drawn from unchanged data and code is kept."""
    scenario = load_scenario(resolve_target(target))
    if not force and (files := up_to_date_drawing(scenario, paths)) is not None:
        return files
    derived, _ = analyse_scenario(scenario, paths, force=force, runner=runner)
    files = plot_scenario(scenario, derived, paths)
    record = _drawn_record(scenario, paths)
    tmp = record.with_name(f"{record.name}.{os.getpid()}.tmp")
    try:
        tmp.write_text(json.dumps({"key": drawing_key(scenario, paths), "files": [str(f) for f in files]}))
        os.replace(tmp, record)
    finally:
        tmp.unlink(missing_ok=True)
    return files
