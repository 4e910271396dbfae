"""The three stages, each runnable alone and each reading only what the one before wrote:

    simulate  scene member            -> data/raw/<scenario>/<member>-<key>.nc
    analyse   raw datasets of a figure -> data/derived/<figure>/<figure>-<key>.nc
    plot      derived dataset         -> figures/out/<figure>.png and .pdf

Keys come from the code that computes (``pipeline.store.codehash``), found by reading it:

* a raw dataset: its resolved scene and the engine, ``pipeline.engine.simulate`` with every
  package module it imports (a scene run by another code: that code's module, ``PEER_CODE``);
* a derived dataset: the keys of its raw inputs, what the figure module's ``analyse`` and
  ``VARIABLES`` reach (top-level definitions and their imports), and the code that hands the
  raws over (``pipeline.workflow.combine``) and checks the result (``pipeline.store.variables``);
* a drawing: the derived dataset's key and what the module's ``plot`` reaches.

So editing one figure's analysis recomputes that figure's derived data; editing a kernel
recomputes the runs; editing a caption, the page, the report or the CLI recomputes nothing.
"""

from __future__ import annotations

import hashlib
import json
import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import xarray as xr

from pipeline.engine import budget
from pipeline.engine.simulate import simulate
from pipeline.peers import lammps
from pipeline.scenes.loading import Member, Scenario, load_scenario
from pipeline.scenes.model import Limits, Scene
from pipeline.store import atomic, codehash
from pipeline.store import netcdf as store
from pipeline.store.variables import apply_declared
from pipeline.workflow.combine import combine
from pipeline.workflow.figures import (
    ANALYSIS_ROOTS,
    DRAWING_ROOTS,
    Collection,
    Figure,
    FigureError,
    find_figures,
)

REPO = Path(__file__).resolve().parents[2]
FIGURES = REPO / "figures"
DATA = REPO / "data"
OUT = FIGURES / "out"

ENGINE = ("pipeline.engine.simulate",)
"""Where a raw dataset is computed; its key follows this module's import closure."""
PEER_CODE = {"lammps": "pipeline.peers.lammps"}
"""Where a raw dataset of a scene run by another code is computed (by integrator name)."""
HANDOVER = ("pipeline.workflow.combine", "pipeline.store.variables")
"""What stands between the raw datasets and a figure's analysis, and checks its result."""


@dataclass(frozen=True)
class Paths:
    """Where a run's data and figures go (``data/`` and ``figures/out/`` by default), and the
    folder the figures are found in (``figures/``)."""

    data: Path = DATA
    out: Path = OUT
    figures: Path = FIGURES


def collection(paths: Paths) -> Collection:
    """The figures found in ``paths.figures``."""
    return find_figures(paths.figures)


# ----------------------------------------------------------------------------- simulate


def engine_key(integrator: str | None = None) -> str:
    """Digest of the code that runs a scene: the engine's source (``ENGINE`` and its import
    closure), or, for another code's integrator, its module's (``PEER_CODE``)."""
    if integrator in PEER_CODE:
        return codehash.current_modules_digest((PEER_CODE[integrator],))
    return codehash.current_modules_digest(ENGINE)


def member_key(member: Member, engine: str | None = None) -> str:
    """Key of a member's raw dataset: its resolved scene and the engine's digest (``engine``,
    when the caller has it already for many members; ignored for another code's scene)."""
    integrator = member.scene.method.integrator
    if integrator in PEER_CODE:
        return store.scene_hash(scene_json(member), engine_key(integrator))
    return store.scene_hash(scene_json(member), engine or engine_key())


def peer_missing(figure: Figure) -> str | None:
    """Why the other code ``figure`` needs (its ``PEER``) cannot run here, or None."""
    if figure.peer is None:
        return None
    if figure.peer != lammps.NAME:
        return f"{figure.source}: PEER = {figure.peer!r} is not a known code (known: {lammps.NAME!r})"
    return lammps.available()


def default_targets(paths: Paths) -> tuple[list[str], dict[str, str]]:
    """The figures a run of every figure makes, and those it skips with the reason: a figure
    whose other code does not load here (``PEER``)."""
    names, skipped = [], {}
    for f in collection(paths).figures:
        why = peer_missing(f)
        if why is None:
            names.append(f.name)
        else:
            skipped[f.name] = why
    return names, skipped


def run_scene(scene: Scene, progress: bool = False) -> xr.Dataset:
    """The raw dataset of ``scene``: the engine, or the other code its integrator names."""
    if scene.method.integrator == lammps.NAME:
        return lammps.simulate(scene, progress=progress)
    return simulate(scene, progress=progress)


def scene_json(member: Member) -> dict:
    """The member's resolved scene as JSON, without its ``limits`` (which change nothing a run
    computes): its cache key and its provenance."""
    return member.scene.model_dump(mode="json", exclude={"limits"})


def member_path(scenario: Scenario, member: Member, paths: Paths, engine: str | None = None) -> Path:
    return store.dataset_path(
        paths.data, "raw", scenario.file.stem, member.scene.name, member_key(member, engine)
    )


def simulate_member(
    scenario: Scenario, member: Member, paths: Paths, force: bool = False, progress: bool = False
) -> tuple[xr.Dataset, bool]:
    """Raw dataset of one member, from the cache when its key is unchanged.  Returns (ds, hit)."""
    resolved = scene_json(member)

    def compute() -> xr.Dataset:
        ds = run_scene(member.scene, progress=progress)
        ds.attrs = {
            **store.cf_attrs(
                f"{scenario.title or scenario.file.stem}: {member.scene.name}",
                comment=member.scene.description,
            ),
            **store.provenance_attrs(resolved, REPO, **ds.attrs),
            "sweep_coords": json.dumps(member.coords),
        }
        return ds

    return store.cached(member_path(scenario, member, paths), compute, force=force)


MemberRunner = Callable[[Scenario, list[Member], Paths, bool], list[xr.Dataset]]


def run_members_serial(
    scenario: Scenario, members: list[Member], paths: Paths, force: bool
) -> list[xr.Dataset]:
    """Simulate members one after the other with one progress bar over them."""
    from tqdm import tqdm

    out = []
    for m in tqdm(members, desc=scenario.file.stem, unit="run", leave=False, disable=len(members) < 2):
        out.append(simulate_member(scenario, m, paths, force, progress=len(members) == 1)[0])
    return out


def cached_members(scenario: Scenario, members: list[Member], paths: Paths) -> list[bool]:
    """Whether each member's raw dataset is in the cache.  A member's key is computed only when
    its folder holds a file of its name, so a large sweep that never ran costs no keys."""
    folder = store.dataset_path(paths.data, "raw", scenario.file.stem, "_", "0" * 12).parent
    try:
        names = {n.rsplit("-", 1)[0] for n in os.listdir(folder) if n.endswith(".nc")}
    except OSError:
        names = set()
    engine = engine_key() if names else ""
    return [
        store.safe_name(m.scene.name) in names and member_path(scenario, m, paths, engine).exists()
        for m in members
    ]


def check_budgets(
    scenario: Scenario, members: list[Member], paths: Paths, force: bool, limits: Limits | None = None
) -> None:
    """Refuse (``budget.BudgetError``) before anything runs when a member to compute would not
    fit in memory or not finish in time; ``limits`` (from the command line) override the
    scenes' own."""
    over = limits or Limits()
    available = budget.available_memory()
    cached = [False] * len(members) if force else cached_members(scenario, members, paths)
    for m, hit in zip(members, cached, strict=True):
        if not hit:
            budget.check(m.scene, budget.budget_of(m.scene, over.memory_gb, over.wall_time_s, available))


def simulate_scenario(
    scenario: Scenario,
    paths: Paths,
    force: bool = False,
    runner: MemberRunner = run_members_serial,
    limits: Limits | None = None,
) -> dict[str, xr.Dataset]:
    """Every group of a scenario file, simulated (or read back) and combined; no member starts
    unless every member to compute fits its budgets (:func:`check_budgets`)."""
    members = [m for g in scenario.groups.values() for m in g.members]
    check_budgets(scenario, members, paths, force, limits)
    if members:
        atomic.remove_stale_temps(member_path(scenario, members[0], paths).parent)
    results = runner(scenario, members, paths, force)
    by_name = {m.scene.name: ds for m, ds in zip(members, results)}
    return {
        name: combine(g, [by_name[m.scene.name] for m in g.members]) for name, g in scenario.groups.items()
    }


# ----------------------------------------------------------------------------- analyse


def analysis_key(figure: Figure) -> str:
    """Digest of the code behind a figure's derived dataset (see the module docstring)."""
    return codehash.digest(
        [
            ("analysis", codehash.current_definitions_digest(figure.source, ANALYSIS_ROOTS).encode()),
            ("handover", codehash.current_modules_digest(HANDOVER).encode()),
        ]
    )


def derived_path(figure: Figure, paths: Paths) -> Path:
    scenario = figure.scenario
    engine = engine_key()
    keys = [member_key(m, engine) for g in scenario.groups.values() for m in g.members]
    key = store.scene_hash({"inputs": keys, "figure": figure.name}, analysis_key(figure))
    return store.dataset_path(paths.data, "derived", figure.name, figure.name, key)


def analyse_figure(
    figure: Figure,
    paths: Paths,
    force: bool = False,
    runner: MemberRunner = run_members_serial,
    limits: Limits | None = None,
) -> tuple[xr.Dataset, bool]:
    """Derived dataset of a figure (simulating what is missing first).  Returns (ds, hit)."""
    scenario = figure.scenario

    def compute() -> xr.Dataset:
        raws = simulate_scenario(scenario, paths, force=force, runner=runner, limits=limits)
        t0 = time.perf_counter()
        ds = apply_declared(_figure_call(figure, "analyse", raws), figure.variables, str(figure.source))
        ds.attrs = {
            **store.cf_attrs(f"{scenario.title or figure.name}: derived"),
            **store.provenance_attrs({"scenario": str(scenario.file.name)}, REPO),
            **ds.attrs,
            "analysis_wall_time_s": time.perf_counter() - t0,
        }
        return ds

    path = derived_path(figure, paths)
    atomic.remove_stale_temps(path.parent)
    return store.cached(path, compute, force=force)


class NotCached(LookupError):
    """A derived dataset asked for from the cache only, and not there."""


def cached_derived(figure: Figure, paths: Paths) -> xr.Dataset | None:
    """The figure's derived dataset when it is cached and valid, else None (computes nothing)."""
    return store.read_dataset(derived_path(figure, paths))


def load_derived(figure: Figure, paths: Paths, compute: bool = True) -> xr.Dataset:
    """The figure's derived dataset, computed (and cached) when missing -- or, with ``compute``
    False, from the cache only (:class:`NotCached` when it is not there).  What the report, the
    page and the checks read."""
    if compute:
        return analyse_figure(figure, paths)[0]
    ds = cached_derived(figure, paths)
    if ds is None:
        raise NotCached(f"no cached derived dataset for {figure.name} (run `figure {figure.name}`)")
    return ds


# ----------------------------------------------------------------------------- plot


def plot_figure(figure: Figure, derived: xr.Dataset, paths: Paths) -> list[Path]:
    """Draw a figure from its derived dataset (PNG and PDF)."""
    paths.out.mkdir(parents=True, exist_ok=True)
    atomic.remove_stale_temps(paths.out)
    return _figure_call(figure, "plot", derived, paths.out / figure.name)


def _figure_call(figure: Figure, name: str, *args: object) -> Any:
    """The figure module's ``analyse`` or ``plot``; what it raises (but for an OS error or a
    lack of memory, which are the machine's) becomes a :class:`FigureError` naming the module."""
    try:
        return getattr(figure, name)(*args)
    except (OSError, MemoryError):
        raise
    except Exception as exc:  # noqa: BLE001 -- any failure of the figure's own code is the module's
        first = (str(exc).splitlines() or [""])[0]
        groups = ", ".join(figure.scenario.groups) or "none"
        raise FigureError(
            f"{figure.source}: {name} failed: {type(exc).__name__}: {first} (the scenario file's "
            f"scene groups: {groups})"
        ) from exc


def drawing_key(figure: Figure, paths: Paths) -> str:
    """What a figure's files depend on: its derived dataset (by key) and what ``plot`` reaches."""
    return store.scene_hash(
        {"derived": derived_path(figure, paths).name},
        codehash.current_definitions_digest(figure.source, DRAWING_ROOTS),
    )


def _drawn_record(figure: Figure, paths: Paths) -> Path:
    return paths.out / f".{figure.name}.drawn.json"


_SIGNATURES = {".png": (b"\x89PNG\r\n\x1a\n", b"IEND\xaeB`\x82"), ".pdf": (b"%PDF-", b"%%EOF")}
"""How a complete file of each drawn format starts and ends."""


def _file_stamp(path: Path) -> dict[str, object]:
    """What a drawn file is checked against later: its path, size and SHA-256."""
    data = path.read_bytes()
    return {"path": str(path), "size": len(data), "sha256": hashlib.sha256(data).hexdigest()}


def _intact(stamp: dict[str, object]) -> bool:
    """Whether the drawn file of ``stamp`` is there, complete and unchanged."""
    path = Path(str(stamp.get("path", "")))
    try:
        data = path.read_bytes()
    except OSError:
        return False
    head, tail = _SIGNATURES.get(path.suffix.lower(), (b"", b""))
    return (
        len(data) == stamp.get("size")
        and data.startswith(head)
        and data.rstrip().endswith(tail)
        and hashlib.sha256(data).hexdigest() == stamp.get("sha256")
    )


def up_to_date_drawing(figure: Figure, paths: Paths) -> list[Path] | None:
    """The figure's files when they were drawn from the current derived data and code and
    are intact (size, format signature and SHA-256 as recorded when drawn): a truncated, empty
    or edited file is drawn again."""
    try:
        saved = json.loads(_drawn_record(figure, paths).read_text())
    except (OSError, ValueError):
        return None
    stamps = saved.get("files", []) if isinstance(saved, dict) else []
    if (
        saved.get("key") != drawing_key(figure, paths)
        or not stamps
        or not all(isinstance(st, dict) and _intact(st) for st in stamps)
    ):
        return None
    return [Path(str(st["path"])) for st in stamps]


def make_figure(
    figure: Figure | str,
    paths: Paths = Paths(),
    force: bool = False,
    runner: MemberRunner = run_members_serial,
    limits: Limits | None = None,
) -> list[Path]:
    """All stages for one figure (a :class:`Figure`, or its number or name as for
    :func:`resolve_figure`); a figure already drawn from unchanged data and code is kept.
    Returns the files drawn (PNG, PDF and whatever else its ``plot`` writes)."""
    if isinstance(figure, str):
        figure = resolve_figure(figure, paths)
    if not force and (files := up_to_date_drawing(figure, paths)) is not None:
        return files
    derived, _ = analyse_figure(figure, paths, force=force, runner=runner, limits=limits)
    files = plot_figure(figure, derived, paths)
    record = {"key": drawing_key(figure, paths), "files": [_file_stamp(Path(f)) for f in files]}
    atomic.write_text(_drawn_record(figure, paths), json.dumps(record))
    return files


# ----------------------------------------------------------------------------- targets


def resolve_figure(target: str, paths: Paths) -> Figure:
    """A figure by its paper number (``4``), its name (``fig4``), or the path of its scenario
    file (``other/fig4.yaml``: the figure of that name in that file's folder)."""
    p = Path(target)
    if p.suffix in (".yaml", ".yml"):
        if not p.is_file():
            load_scenario(p)  # raises, saying what the path is instead of a readable file
        return find_figures(p.parent).get(p.stem)
    figures = collection(paths)
    if target.isdigit():
        for f in figures.figures:
            if f.paper_figure == int(target):
                return f
    return figures.get(target)


def resolve_scenario(target: str, paths: Paths) -> tuple[Scenario, Figure | None]:
    """A figure (number or name) or a scenario file path: its scenario, and its figure if any."""
    p = Path(target)
    if p.suffix in (".yaml", ".yml"):
        if not p.is_file() or not (
            p.with_suffix(".py").is_file() or (p.parent / p.stem / "__init__.py").is_file()
        ):
            return load_scenario(p), None  # a plain scene file: no figure module beside it
    figure = resolve_figure(target, paths)
    return figure.scenario, figure
