"""The three stages, each runnable alone and each reading only what the one before wrote:

    simulate  scene member            -> data/raw/<scenario>/<member>-<key>.nc (a single run)
                                         data/raw/<scenario>/<group>.batch-<first>-<last>-<key>.nc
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

import functools
import hashlib
import itertools
import json
import logging
import os
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import Future
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import xarray as xr
from pydantic import BaseModel

from pipeline.engine import budget
from pipeline.engine.simulate import simulate_variables
from pipeline.peers import lammps
from pipeline.scenes.loading import Member, Scenario, load_scenario
from pipeline.scenes.model import Limits, Scene
from pipeline.store import atomic, codehash
from pipeline.store import netcdf as store
from pipeline.store.variables import apply_declared
from pipeline.workflow import batches
from pipeline.workflow.combine import combine
from pipeline.workflow.figures import (
    ANALYSIS_ROOTS,
    DRAWING_ROOTS,
    Collection,
    Figure,
    FigureError,
    find_figures,
)
from pipeline.workflow.paths import DATA, FIGURES, OUT, REPO, Paths  # noqa: F401 -- re-exported
from pipeline.workflow.warm import families_of, warm_numba

log = logging.getLogger(__name__)

ENGINE = ("pipeline.engine.simulate",)
"""Where a raw dataset is computed; its key follows this module's import closure."""
PEER_CODE = {"lammps": "pipeline.peers.lammps"}
"""Where a raw dataset of a scene run by another code is computed (by integrator name)."""
HANDOVER = ("pipeline.workflow.combine", "pipeline.store.variables")
"""What stands between the raw datasets and a figure's analysis, and checks its result."""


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
    """Why the other code ``figure`` needs (its ``figure.peer``) cannot run here, or None."""
    if figure.peer is None:
        return None
    if figure.peer != lammps.NAME:
        return f"{figure.scenario_file}: figure.peer = {figure.peer!r} is not a known code (known: {lammps.NAME!r})"
    return lammps.available()


def default_targets(paths: Paths) -> tuple[list[str], dict[str, str]]:
    """The figures a run of every figure makes, and those it skips with the reason: a figure
    whose other code does not load here (``figure.peer``)."""
    names, skipped = [], {}
    for f in collection(paths).figures:
        why = peer_missing(f)
        if why is None:
            names.append(f.name)
        else:
            skipped[f.name] = why
    return names, skipped


def run_scene(scene: Scene, progress: bool = False) -> batches.Part:
    """The raw dataset of ``scene`` as its parts: the engine, or the other code its integrator
    names."""
    if scene.method.integrator == lammps.NAME:
        ds = lammps.simulate(scene, progress=progress)
        return batches.Part(dict(ds.variables), dict(ds.attrs))
    return batches.Part(*simulate_variables(scene, progress=progress))


def member_keys(members: list[Member], engine: str | None = None, base: Scene | None = None) -> list[str]:
    """:func:`member_key` of each member, the same strings, computed by parts
    (:func:`member_texts`)."""
    return [k for k, _ in member_texts(members, engine, base)]


def member_texts(
    members: list[Member], engine: str | None = None, base: Scene | None = None
) -> list[tuple[str, str]]:
    """(:func:`member_key`, canonical JSON of :func:`scene_json`) of each member, computed by
    parts: a top-level part of a member's scene that *is* the ``base`` scene's (a sweep member
    shares the parts its axes do not touch with its group's base) is serialised once, the others
    per member.  The key is SHA-256 of the canonical JSON ``{"code": engine, "scene":
    scene_json}``, and canonical JSON of a mapping is its sorted items' canonical JSON joined,
    so joining the parts' canonical JSON gives the same text (``tests/test_sweep.py`` checks
    it)."""
    head = '{"code":' + store.canonical_json(engine or engine_key()) + ',"scene":'
    names = [(f, store.canonical_json(f) + ":") for f in sorted(Scene.model_fields) if f != "limits"]
    shared = (
        [(getattr(base, f), label + store.canonical_json(_dump(getattr(base, f)))) for f, label in names]
        if base
        else []
    )
    out = []
    for m in members:
        items = []
        for i, (name, label) in enumerate(names):
            value = getattr(m.scene, name)
            if shared and value is shared[i][0]:
                items.append(shared[i][1])
            else:
                items.append(label + store.canonical_json(_dump(value)))
        text = "{" + ",".join(items) + "}"
        out.append((hashlib.sha256((head + text + "}").encode("utf-8")).hexdigest(), text))
    return out


def _dump(value: Any) -> Any:
    """A scene part as ``Scene.model_dump(mode="json")`` gives it."""
    return value.model_dump(mode="json") if isinstance(value, BaseModel) else value


def scene_json(member: Member) -> dict:
    """The member's resolved scene as JSON, without its ``limits`` (which change nothing a run
    computes): its cache key and its provenance."""
    return member.scene.model_dump(mode="json", exclude={"limits"})


def member_path(
    scenario: Scenario, member: Member, paths: Paths, engine: str | None = None, key: str | None = None
) -> Path:
    """Where a single run's raw dataset is stored (``key``: its :func:`member_key`, when the
    caller has it)."""
    return store.dataset_path(
        paths.data, "raw", scenario.file.stem, member.scene.name, key or member_key(member, engine)
    )


def shared_attrs() -> dict[str, Any]:
    """The attributes every member run now shares (CF conventions and history stamp, code
    version, packages, lock status), in the order :func:`compute_member` writes them; the
    title, comment and scene are each member's.  A batch computes them once."""
    return {**store.cf_attrs("", comment=None), **store.provenance_attrs({}, REPO)}


def compute_member(scenario: Scenario, member: Member, progress: bool = False) -> xr.Dataset:
    """Simulate one member (the engine, or the other code its integrator names): its raw
    dataset with its provenance and sweep coordinates."""
    return compute_part(scenario, member, progress).dataset()


def compute_part(
    scenario: Scenario,
    member: Member,
    progress: bool = False,
    shared: dict[str, Any] | None = None,
    scene_text: str | None = None,
) -> batches.Part:
    """:func:`compute_member`'s dataset as its parts (what a batch stacks).  ``shared``:
    :func:`shared_attrs` when the caller has them for many members; ``scene_text``: the
    canonical JSON of the member's :func:`scene_json` when it has it (:func:`member_texts`)."""
    part = run_scene(member.scene, progress=progress)
    attrs = dict(shared_attrs() if shared is None else shared)
    attrs["title"] = f"{scenario.title or scenario.file.stem}: {member.scene.name}"
    attrs["comment"] = member.scene.description
    attrs["scene_json"] = store.canonical_json(scene_json(member)) if scene_text is None else scene_text
    attrs.update(part.attrs)
    attrs["sweep_coords"] = json.dumps(member.coords)
    part.attrs = attrs
    return part


def simulate_member(
    scenario: Scenario, member: Member, paths: Paths, force: bool = False, progress: bool = False
) -> tuple[xr.Dataset, bool]:
    """Raw dataset of a single run (a group without sweep), from its own cache file when its key
    is unchanged and the file holds the run of that key (``store_key``).  Returns (ds, hit)."""
    key = member_key(member)
    return store.cached(
        member_path(scenario, member, paths, key=key),
        lambda: compute_member(scenario, member, progress),
        force=force,
        key=key,
    )


Batch = batches.Batch


BATCH_BYTES = 64 * 2**20
"""The memory a batch's members may take together (each as the larger budget estimate,
``budget.estimate(...).memory_bytes``, of the group's first and last member: a swept stop time or
record grows one way): a batch is built in memory before it is written, so a sweep of large
records gets smaller batches than ``batches.SIZE``."""


def batch_size(members: list[Member]) -> int:
    """Members per batch of a sweep: ``batches.SIZE``, fewer when they would take more than
    ``BATCH_BYTES`` together."""
    ends = [members[0], members[-1]] if members else []
    each = max((budget.estimate(m.scene).memory_bytes for m in ends), default=0.0)
    return max(1, min(batches.SIZE, int(BATCH_BYTES // max(each, 1.0))))


def scenario_batches(scenario: Scenario, size: int | None = None) -> list[Batch]:
    """The scenario's members as batches in group order: a sweep cut into batches of ``size``
    (default :func:`batch_size`), a single run one batch of its own (stored in a file of its
    own)."""
    out: list[Batch] = []
    for name, g in scenario.groups.items():
        if g.dims:
            out += batches.batches(name, g.members, size or batch_size(g.members), g.base)
        else:
            out.append(Batch(name, 0, g.members, False))
    return out


def raw_folder(scenario: Scenario, paths: Paths) -> Path:
    """``data/raw/<scenario>``: where a scenario file's raw datasets are."""
    return store.dataset_path(paths.data, "raw", scenario.file.stem, "_", "0" * 12).parent


def batch_path(scenario: Scenario, batch: Batch, paths: Paths, keys: list[str]) -> Path:
    """The batch file holding exactly the members of ``keys``."""
    return batches.batch_path(raw_folder(scenario, paths), batch, keys)


Progress = Callable[[int], object]
"""Called with the number of members just done."""
Failures = list[tuple[Member, BaseException]]


def simulate_batch(
    scenario: Scenario,
    batch: Batch,
    paths: Paths,
    force: bool = False,
    progress: Progress | None = None,
    failures: Failures | None = None,
    engine_progress: bool = False,
    found: dict[str, tuple[Path, int]] | None = None,
) -> xr.Dataset | None:
    """A batch's dataset as stored: its file when it holds exactly these members; else each
    member from any batch file of its group that holds its key, the others simulated, and the
    batch written again (atomically; other files of its range are removed).  A member that
    raises propagates, the members done before it written first -- or, given ``failures``, is
    appended there and left out (None when no member is left).  A single run is :func:`simulate_member` (``engine_progress``: its own bar).
    ``found``: :func:`batches.index` of the group's files when the caller has it (else read)."""
    tick = progress or (lambda n: None)
    if not batch.sweep:
        ds = simulate_member(scenario, batch.members[0], paths, force, progress=engine_progress)[0]
        tick(1)
        return ds
    texts = member_texts(batch.members, None, batch.base)
    keys = [k for k, _ in texts]
    folder = raw_folder(scenario, paths)
    expected = batch_path(scenario, batch, paths, keys)
    if not force and expected.exists():
        ds = store.read_dataset(expected)
        if ds is not None and batches.holds(ds, keys):
            tick(len(keys))
            return ds
        if ds is not None:
            log.warning("recomputing %s: %s", expected, batches.other_members(ds, keys))
    if force:
        found = {}
    elif found is None:
        found = batches.index(batches.group_files(folder, batch.group))
    opened: dict[Path, xr.Dataset | None] = {}
    done: list[batches.Member] = []
    done_keys: list[str] = []
    shared = shared_attrs()
    for m, (k, text) in zip(batch.members, texts, strict=True):
        ds: batches.Member | None = None
        if k in found:
            file, i = found[k]
            if file not in opened:
                opened[file] = store.read_dataset(file)
            if opened[file] is not None and batches.keys_of(opened[file])[i] == k:
                ds = batches.unpack(opened[file], i)
        if ds is None:
            try:
                ds = compute_part(scenario, m, shared=shared, scene_text=text)
                ds.attrs = store.prepare_in_place(ds.variables, ds.attrs)
            except Exception as exc:
                if failures is None:
                    _store_batch(scenario, batch, paths, done, done_keys)  # keep what finished
                    raise
                failures.append((m, exc))
                tick(1)
                continue
            except KeyboardInterrupt:
                _store_batch(scenario, batch, paths, done, done_keys)
                raise
        done.append(ds)
        done_keys.append(k)
        tick(1)
    return _store_batch(scenario, batch, paths, done, done_keys)


def _store_batch(
    scenario: Scenario, batch: Batch, paths: Paths, done: list[batches.Member], keys: list[str]
) -> xr.Dataset | None:
    """Write the members ``done`` of ``batch`` as its file (atomically; the other files of its
    range are removed); None when there are none."""
    if not done:
        return None
    path = batch_path(scenario, batch, paths, keys)
    stored = store.write_dataset(batches.pack(done, keys), path)
    for old in batches.group_files(raw_folder(scenario, paths), batch.group):
        if old != path and old.name.startswith(f"{store.safe_name(batch.stem)}-"):
            old.unlink(missing_ok=True)
    return stored


MemberRunner = Callable[[Scenario, list[Batch], Paths, bool], Iterable[xr.Dataset]]
"""``runner(scenario, batches, paths, force)``: each batch's dataset as stored, in batch order,
read once (an iterator: :func:`simulate_scenario` combines each batch as it comes and drops it,
so a runner should not hold every batch in memory; :func:`run_batches_serial` computes each when
it is asked for)."""


def member_bar(scenario: Scenario, total: int, initial: int = 0, disable: bool = False) -> Any:
    """The one progress bar of a sweep: members done, members per second and the time left."""
    from tqdm import tqdm

    return tqdm(
        total=total,
        initial=initial,
        desc=scenario.file.stem,
        unit="member",
        leave=False,
        disable=True if disable or total < 2 else None,  # None: shown on a terminal only
        smoothing=0.1,
    )


def run_batches_serial(
    scenario: Scenario, batch_list: list[Batch], paths: Paths, force: bool, progress: bool = True
) -> Iterator[xr.Dataset]:
    """Simulate (or read back) the batches one after the other, each when the caller asks for it,
    with one progress bar over their members (a single run: the engine's bar over its steps), or
    none without ``progress``."""
    total = sum(len(b.members) for b in batch_list)
    found = {} if force else files_index(scenario, paths)
    with member_bar(scenario, total, disable=not progress) as bar:
        one = progress and total == 1
        for b in batch_list:
            yield simulate_batch(scenario, b, paths, force, bar.update, None, one, found)  # type: ignore[misc]


def quiet(runner: MemberRunner) -> MemberRunner:
    """``runner`` without its progress bars where it has them to leave out
    (:func:`run_batches_serial`): what a figure made in a worker process runs, so that the
    bars of workers running at once do not write over each other."""
    return functools.partial(run_batches_serial, progress=False) if runner is run_batches_serial else runner


def files_index(scenario: Scenario, paths: Paths) -> dict[str, tuple[Path, int]]:
    """Member key -> (batch file, position) over every batch file of the scenario, read once."""
    folder = raw_folder(scenario, paths)
    return batches.index([p for g in scenario.groups for p in batches.group_files(folder, g)])


def cached_members(scenario: Scenario, paths: Paths) -> list[bool]:
    """Whether each member's raw dataset is in the cache, in group order.  Keys are computed
    only for a group that has files, so a large sweep that never ran costs no keys."""
    folder = raw_folder(scenario, paths)
    try:
        names = os.listdir(folder)
    except OSError:
        names = []
    engine = engine_key() if names else ""
    out: list[bool] = []
    files = {g: batches.group_files(folder, g) for g in scenario.groups} if names else {}
    present = {p.name for fs in files.values() for p in fs}
    found: dict[str, dict[str, tuple[Path, int]]] = {}
    for b in scenario_batches(scenario):
        if not b.sweep:
            m = b.members[0]
            out.append(bool(names) and member_path(scenario, m, paths, engine).exists())
            continue
        if not files.get(b.group):
            out += [False] * len(b.members)
            continue
        keys = member_keys(b.members, engine, scenario.groups[b.group].base)
        if batch_path(scenario, b, paths, keys).name in present:
            out += [True] * len(keys)
            continue
        if b.group not in found:
            found[b.group] = batches.index(files[b.group])
        out += [k in found[b.group] for k in keys]
    return out


def check_budgets(
    scenario: Scenario, members: list[Member], paths: Paths, force: bool, limits: Limits | None = None
) -> None:
    """Refuse (``budget.BudgetError``) before anything runs when a member to compute would not
    fit in memory or not finish in time; ``limits`` (from the command line) override the
    scenes' own.  ``members``: the scenario's, in group order."""
    over = limits or Limits()
    available = budget.available_memory()
    cached = [False] * len(members) if force else cached_members(scenario, paths)
    for m, hit in zip(members, cached, strict=True):
        if not hit:
            budget.check(m.scene, budget.budget_of(m.scene, over.memory_gb, over.wall_time_s, available))


def simulate_scenario(
    scenario: Scenario,
    paths: Paths,
    force: bool = False,
    runner: MemberRunner = run_batches_serial,
    limits: Limits | None = None,
) -> dict[str, xr.Dataset]:
    """Every group of a scenario file, simulated (or read back) and combined; no member starts
    unless every member to compute fits its budgets (:func:`check_budgets`)."""
    members = [m for g in scenario.groups.values() for m in g.members]
    check_budgets(scenario, members, paths, force, limits)
    if members:
        atomic.remove_stale_temps(raw_folder(scenario, paths))
    batch_list = scenario_batches(scenario)
    landed = iter(runner(scenario, batch_list, paths, force))
    out = {}
    for name, g in scenario.groups.items():  # a group's batches are consecutive
        mine = itertools.islice(landed, sum(b.group == name for b in batch_list))
        out[name] = combine(g, mine)
        for _ in mine:  # what combine left (a single run's one batch is all it reads)
            pass
    for _ in landed:  # the runner's end (its progress bar closes)
        pass
    return out


# ----------------------------------------------------------------------------- analyse


def analysis_key(figure: Figure) -> str:
    """Digest of the code behind a figure's derived dataset (see the module docstring)."""
    return codehash.digest(
        [
            ("analysis", codehash.current_definitions_digest(figure.source, ANALYSIS_ROOTS).encode()),
            ("handover", codehash.current_modules_digest(HANDOVER).encode()),
        ]
    )


def derived_key(figure: Figure) -> str:
    """Key of a figure's derived dataset: its raw inputs' keys, its name and
    :func:`analysis_key`."""
    scenario = figure.scenario
    engine = engine_key()
    keys = [k for g in scenario.groups.values() for k in member_keys(g.members, engine, g.base)]
    return store.scene_hash({"inputs": keys, "figure": figure.name}, analysis_key(figure))


def derived_path(figure: Figure, paths: Paths, key: str | None = None) -> Path:
    """Where a figure's derived dataset is stored (``key``: its :func:`derived_key`, when the
    caller has it)."""
    key = key or derived_key(figure)
    return store.dataset_path(paths.data, "derived", figure.name, figure.name, key)


def analyse_figure(
    figure: Figure,
    paths: Paths,
    force: bool = False,
    runner: MemberRunner = run_batches_serial,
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

    key = derived_key(figure)
    path = derived_path(figure, paths, key)
    atomic.remove_stale_temps(path.parent)
    return store.cached(path, compute, force=force, key=key)


class NotCached(LookupError):
    """A derived dataset asked for from the cache only, and not there."""


def cached_derived(figure: Figure, paths: Paths) -> xr.Dataset | None:
    """The figure's derived dataset when it is cached, valid and of its key, else None
    (computes nothing; a missing file is no warning, a bad one is)."""
    key = derived_key(figure)
    path = derived_path(figure, paths, key)
    return store.read_dataset(path, key) if path.exists() else None


def not_stored(figures: Iterable[Figure], paths: Paths) -> list[Figure]:
    """The figures whose derived dataset is not stored intact under its key: what a reader
    that computes (:func:`load_derived`) computes.  Says nothing (the store says why a file it
    finds is not used when it recomputes it)."""
    out = []
    for f in figures:
        key = derived_key(f)
        if store.check_dataset(derived_path(f, paths, key), key)[0] is None:
            out.append(f)
    return out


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
        # what analyse receives is one raw dataset per scene group: naming them helps there only
        groups = ", ".join(figure.scenario.groups) or "none"
        hint = (
            f" (it was given one raw dataset per scene group; scene groups: {groups})"
            if name == "analyse"
            else ""
        )
        raise FigureError(
            f"{figure.source}: {name} failed: {type(exc).__name__}: {first}{hint}; run with --debug "
            "for the traceback"
        ) from exc


def drawing_key(figure: Figure, paths: Paths, derived: str | None = None) -> str:
    """What a figure's files depend on: its derived dataset (by key; ``derived``: its
    :func:`derived_key`, when the caller has it) and what ``plot`` reaches."""
    return store.scene_hash(
        {"derived": derived_path(figure, paths, derived).name},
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


def _drawing(figure: Figure, paths: Paths, derived: str | None = None) -> tuple[list[Path], dict] | None:
    """The figure's files and their record when they were drawn from the current derived key
    (``derived``, when the caller has it) and code and are intact (size, format signature and
    SHA-256 as recorded when drawn), else None."""
    try:
        saved = json.loads(_drawn_record(figure, paths).read_text())
    except (OSError, ValueError):
        return None
    stamps = saved.get("files", []) if isinstance(saved, dict) else []
    if (
        saved.get("key") != drawing_key(figure, paths, derived)
        or not stamps
        or not all(isinstance(st, dict) and _intact(st) for st in stamps)
    ):
        return None
    return [Path(str(st["path"])) for st in stamps], saved


def up_to_date_drawing(figure: Figure, paths: Paths) -> list[Path] | None:
    """The figure's files when they were drawn from the current derived data and code and
    are intact (size, format signature and SHA-256 as recorded when drawn): a truncated, empty
    or edited file is drawn again."""
    drawn = _drawing(figure, paths)
    return None if drawn is None else drawn[0]


def figure_done(figure: Figure, paths: Paths) -> list[Path] | None:
    """The figure's files when the figure is done: its derived dataset is stored, intact and of
    its key, and its drawing is up to date (:func:`up_to_date_drawing`) and was drawn from that
    very dataset (:func:`_drawn_from_stored`); else None.  Says nothing."""
    key = derived_key(figure)
    drawn = _drawing(figure, paths, key)
    return drawn[0] if drawn is not None and _drawn_from_stored(figure, paths, drawn[1], key) else None


def _file_state(path: Path) -> list[int] | None:
    """What tells a file unchanged without reading it (as git's index and DVC's cache do): size,
    modification and change times (ns) and inode; None when it is not there.  Any write,
    ``touch`` or copy over it changes the change time, which no user can set."""
    try:
        st = path.stat()
    except OSError:
        return None
    return [st.st_size, st.st_mtime_ns, st.st_ctime_ns, st.st_ino]


def _derived_stamp(path: Path, ds: xr.Dataset) -> dict[str, object]:
    """What a drawing's record keeps of the derived dataset it was drawn from, just read whole
    or written (``ds``, as stored at ``path``): its key, content digest and file state."""
    return {
        "key": ds.attrs.get(store.KEY_ATTR),
        "sha256": ds.attrs.get(store.SHA_ATTR),
        "state": _file_state(path),
    }


def _drawn_from_stored(figure: Figure, paths: Paths, record: dict, key: str) -> bool:
    """Whether the figure's stored derived dataset is intact, of ``key`` (its
    :func:`derived_key`) and the one the drawing of ``record`` was made from: the file as the
    record saw it (its key and state unchanged: not read again), or else read whole, intact,
    of its key and of the recorded content digest."""
    path = derived_path(figure, paths, key)
    seen = record.get("derived")
    if not isinstance(seen, dict):
        return False
    state = _file_state(path)
    if state is None:
        return False
    if seen.get("key") == key and seen.get("state") == state:
        return True
    ds, _ = store.check_dataset(path, key)
    return ds is not None and ds.attrs.get(store.SHA_ATTR) == seen.get("sha256")


@dataclass(frozen=True)
class Made:
    """What :func:`build_figure` did: the figure's files, and each stage it ran, in words (none:
    the figure was done already)."""

    files: list[Path]
    done: tuple[str, ...] = ()

    def line(self, name: str) -> str:
        """One line for ``name``: what was done, or that it was done already."""
        return f"{name}: {'; '.join(self.done) if self.done else 'up to date (data and drawing)'}"


def make_figure(
    figure: Figure | str,
    paths: Paths = Paths(),
    force: bool = False,
    runner: MemberRunner = run_batches_serial,
    limits: Limits | None = None,
) -> list[Path]:
    """All stages for one figure (a :class:`Figure`, or its number or name as for
    :func:`resolve_figure`); a figure done already (:func:`figure_done`) is kept.  Returns the
    files drawn (PNG, PDF and whatever else its ``plot`` writes)."""
    return build_figure(figure, paths, force, runner, limits).files


def build_figure(
    figure: Figure | str,
    paths: Paths = Paths(),
    force: bool = False,
    runner: MemberRunner = run_batches_serial,
    limits: Limits | None = None,
) -> Made:
    """:func:`make_figure`, saying what it did.  A figure is done when its derived dataset is
    stored, intact and of its key and its drawing was made from that dataset by the current
    code; otherwise the stage that is missing runs: the derived dataset is computed (its runs
    read from the cache, or simulated where they are not there or not theirs) when it is not
    stored, not intact or not its own, and the figure drawn when its drawing is not up to date or
    was drawn from other data (a derived dataset computed again to the same content keeps it)."""
    if isinstance(figure, str):
        figure = resolve_figure(figure, paths)
    key = derived_key(figure)
    path = derived_path(figure, paths, key)
    drawn = None if force else _drawing(figure, paths, key)
    if drawn is not None and _drawn_from_stored(figure, paths, drawn[1], key):
        return Made(drawn[0])
    done: list[str] = []
    stored = path.exists()
    t0 = time.perf_counter()
    derived, hit = analyse_figure(figure, paths, force=force, runner=runner, limits=limits)
    if not hit:
        done.append("computed its derived dataset" + ("" if stored or force else " (none was stored)"))
    seen = _derived_stamp(path, derived)
    if drawn is not None and seen["sha256"] == (drawn[1].get("derived") or {}).get("sha256"):
        record = {**drawn[1], "derived": seen}
        atomic.write_text(_drawn_record(figure, paths), json.dumps(record))
        done.append("kept its drawing (made from the same data)")
        return Made(drawn[0], tuple(done))
    files = plot_figure(figure, derived, paths)
    done.append("drew it")
    record = {
        "key": drawing_key(figure, paths, key),
        "derived": seen,
        "files": [_file_stamp(Path(f)) for f in files],
        "seconds": time.perf_counter() - t0,
    }
    atomic.write_text(_drawn_record(figure, paths), json.dumps(record))
    return Made(files, tuple(done))


def last_seconds(figure: Figure, paths: Paths) -> float:
    """How long making ``figure`` took the last time it was made (what was computed then: its
    runs, analysis and drawing, or less of them when cached), from its drawn record; infinity
    when it is not known."""
    try:
        return float(json.loads(_drawn_record(figure, paths).read_text())["seconds"])
    except (OSError, ValueError, KeyError, TypeError):
        return float("inf")


def make_figures(
    figures: list[Figure],
    paths: Paths = Paths(),
    force: bool = False,
    runner: MemberRunner = run_batches_serial,
    limits: Limits | None = None,
    jobs: int = 1,
) -> Iterator[tuple[Figure, Made]]:
    """:func:`build_figure` of each figure, yielding (figure, what it did) in the order given.  With
    ``jobs`` > 1, that many worker processes make the figures at once (each figure's stages in
    one worker, its runs without progress bars: :func:`quiet`; the figures that took longest
    when last made first, :func:`last_seconds`), and this process shows one bar over the
    figures.  Every module to make is imported and its scenario file read here first, so a broken
    one is said before any work starts, and workers forked from this process (where the
    platform forks) import nothing again and compile no kernel (:func:`warm.warm_numba` here).  What a worker raises is raised here, as
    :func:`make_figure` would have raised it; an interrupt cancels the figures not started.
    Figures done already (:func:`figure_done`) are kept here, without a worker; a
    figure that ``runs_alone`` is made here after every other figure is done."""
    # one after the other, build_figure checks each figure itself; at once, the kept ones need no worker
    kept: dict[str, Made | None] = {}
    if not force and jobs > 1:
        kept = {f.name: None if (fs := figure_done(f, paths)) is None else Made(fs) for f in figures}
    todo = [f for f in figures if kept.get(f.name) is None and not f.runs_alone]
    if jobs <= 1 or len(todo) <= 1:
        for f in figures:
            yield f, kept.get(f.name) or build_figure(f, paths, force=force, runner=runner, limits=limits)
        return
    import gc
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    from tqdm import tqdm

    for f in todo:
        _ = f.module, f.scenario
    # the kernels of every integrator the figures run, compiled (or loaded) here once: forked
    # workers inherit them, instead of each compiling the same ones at once
    warm_numba(families_of(m.scene for f in todo for g in f.scenario.groups.values() for m in g.members))
    # fork where there is fork: the command line's process has no threads yet at this point
    method = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
    # what the workers inherit (the libraries, the figures' modules) frozen (workflow.process):
    # ~0.4 s less CPU per worker for figures 1-7
    bar = tqdm(total=len(todo), desc="figures", unit="figure", leave=False, disable=None)  # terminal only
    pool: ProcessPoolExecutor | None = None
    gc.freeze()
    try:
        pool = ProcessPoolExecutor(
            min(jobs, len(todo)), mp_context=multiprocessing.get_context(method), initializer=_worker_start
        )
        work = quiet(runner)
        # the longest first (as last made), so that the workers end together: the last figures
        # to start are the shortest
        futures = {
            f.name: pool.submit(_make_in_worker, f.source.parent, f.name, paths, force, work, limits)
            for f in sorted(todo, key=lambda f: -last_seconds(f, paths))
        }
        for name, future in futures.items():  # the bar moves as each is done, in whatever order
            future.add_done_callback(functools.partial(_done, bar, name))
        for f in figures:
            if f.name in futures:
                yield f, futures[f.name].result()
            elif kept.get(f.name) is not None:
                yield f, kept[f.name]  # type: ignore[misc]
            else:  # runs alone: once the workers are idle
                for future in futures.values():
                    future.result()
                bar.close()
                yield f, build_figure(f, paths, force=force, runner=runner, limits=limits)
    finally:
        if pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)
        bar.close()
        gc.unfreeze()


def _worker_start() -> None:
    """Set up a worker process of :func:`make_figures`: its collector's threshold
    (``process.collect_less``; a forked worker inherits it from ``python -m pipeline``,
    a spawned one or a worker of an in-process caller sets it here)."""
    from pipeline.workflow import process

    process.collect_less()


def _done(bar: Any, name: str, future: Future) -> None:
    """Move the figures' bar past ``name`` (called from the pool's thread as its work ends; a
    figure cancelled by an interrupt was not made)."""
    if not future.cancelled():
        bar.set_postfix_str(name, refresh=False)
        bar.update()


def _make_in_worker(
    folder: Path, name: str, paths: Paths, force: bool, runner: MemberRunner, limits: Limits | None
) -> Made:
    """:func:`build_figure` in a worker process (of :func:`make_figures`): the figure by its folder
    and name (a forked worker finds the parent's discovery, modules loaded, in its cache).  A
    failure goes back to the parent pickled; one that would not unpickle there (an exception
    class with its own constructor) goes back as a ``RuntimeError`` with its type and message."""
    import pickle

    try:
        return build_figure(find_figures(folder).get(name), paths, force=force, runner=runner, limits=limits)
    except Exception as exc:
        try:
            pickle.loads(pickle.dumps(exc))
        except Exception:  # noqa: BLE001 -- whatever fails to round-trip is said, not lost
            raise RuntimeError(f"{type(exc).__name__}: {exc}") from None
        raise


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
