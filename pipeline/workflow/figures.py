"""The figure contract, and how the pipeline finds figures in a folder.

This docstring is the contract, written once: the code below checks it, and the README and
``docs/architecture.md`` link here.

A *figure* is ``<folder>/<name>.yaml`` (the scenes it runs, and what it declares as data) plus
``<folder>/<name>.py`` (or a package ``<folder>/<name>/__init__.py``, its code).

The scenario file declares, besides its scenes:

====================  ========  ======================================================================
key                   required  what
====================  ========  ======================================================================
``title``             yes       the figure's one title: its section heading on the page, the title of
                                its datasets (``"Fig. 5: soliton speeds ..."``)
``figure.caption``    yes       the caption it stands beside (the paper's words for a paper figure)
``figure.paper``      no        its number in the paper (``figure 5`` then finds it); absent:
                                supplementary
``figure.every_run``  no        false: the collection's claims about every run leave its runs out
                                (a study that loosens the energy tolerance on purpose)
``figure.peer``       no        another code its runs need (``lammps``): skipped, with a message, by
                                the runs of every figure where that code does not load; the page
                                shows it only when its derived data is cached
====================  ========  ======================================================================

The module provides:

=================  ========  =========================================================================
name               required  what
=================  ========  =========================================================================
``VARIABLES``      yes       ``{name: Variable(dims, units, long_name)}`` of its derived dataset (the
                             shared coordinates and variables come from
                             :data:`pipeline.store.variables.SHARED`, through ``shared(...)``)
``analyse``        yes       ``analyse(raws: {group: raw Dataset}) -> derived Dataset`` (with
                             ``time_runs``: ``analyse(raws, timings)``)
``time_runs``      no        ``time_runs(raws) -> timings Dataset``: its timing stage, wall-clock
                             measurements of reruns of its scenes, stored as raw data
                             (:mod:`pipeline.workflow.timing`); ``figure --jobs`` makes such a
                             figure after the others, alone
``plot``           yes       ``plot(derived, stem_path) -> [paths]`` (PNG and PDF)
``numbers``        no        ``numbers(derived) -> [Markdown lines]`` shown on the page
``CLAIMS``         no        the claims it checks (``pipeline.publish.claims.Claim``, built with
                             keywords; each claim's figure is this one)
``PEER_CHECKS``    no        other codes' checks of claims (``pipeline.publish.claims.PeerCheck``): the
                             report's column for that code, read from cached data only
=================  ========  =========================================================================

A module whose scenario file defines no scenes (``paper.py`` beside ``paper.yaml``, the file the
figures extend) is the *collection module*: optional ``CITATION``, ``INTRO`` (page text) and
``CLAIMS`` about the whole collection, and ``INVENTORY``: the path (relative to the folder) of a
YAML list of the source's assertions, each with the claim ids that check it or why none can (the
report shows it as a table); a claim there whose ``needs`` is ``("*",)`` reads every
figure whose ``every_run`` is true.  Nothing is registered anywhere else: adding a figure is
adding its files.

Discovery reads the scenario files (the declarations are data) and, from each module's source,
only which names it binds, to check the required parts are there.  So ``list`` and ``plan``
import no figure module, and ``list`` none of the libraries the figures draw and compute with.
A module is imported, and checked against the contract, the first time its code is needed
(:attr:`Figure.module`).  A module whose top level does more than bind names (anything besides
imports, definitions, assignments, ``del`` and docstrings) is imported at discovery.
"""

from __future__ import annotations

import ast
import functools
import importlib.util
import shutil
import sys
import traceback
import types
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

from pipeline.scenes.loading import load_scenario, read_declarations
from pipeline.scenes.scenario import Scenario
from pipeline.store.codehash import file_stamps
from pipeline.store.variables import Variable

REQUIRED = ("VARIABLES", "analyse", "plot")
TIMING_HOOK = "time_runs"
"""The optional name of a module's timing stage (:mod:`pipeline.workflow.timing`)."""
ANALYSIS_ROOTS = ("analyse", "VARIABLES")
"""The names whose code computes a derived dataset (its cache key follows what they reach)."""
DRAWING_ROOTS = ("plot",)
DECLARED: Mapping[str, tuple[type, ...]] = {
    "caption": (str,),
    "paper": (int,),
    "every_run": (bool,),
    "peer": (str,),
}
"""The keys of a scenario file's ``figure`` block and the types of their values."""
DECLARED_REQUIRED = ("caption",)


class FigureError(ValueError):
    """A figure module that breaks the contract: names the file and what is wrong."""


class UnknownFigure(FigureError, LookupError):
    """A figure asked for by a name or number that no figure of the folder has; the message
    lists the known ones."""


@dataclass(frozen=True)
class Outline:
    """What a module's source says without running it: the names its top level binds."""

    names: frozenset[str]


_PLAIN = (
    ast.Import,
    ast.ImportFrom,
    ast.FunctionDef,
    ast.AsyncFunctionDef,
    ast.ClassDef,
    ast.Assign,
    ast.AnnAssign,
)


def read_outline(source: Path) -> Outline | None:
    """The :class:`Outline` of a module file, or None when its top level does more than bind
    names (then only importing it says what it defines).  A syntax error is a
    :class:`FigureError` naming the file and line, as an import would say."""
    try:
        tree = ast.parse(source.read_bytes(), filename=str(source))
    except SyntaxError as exc:
        raise FigureError(
            f"{source}:{exc.lineno}: the figure module fails to import: SyntaxError: {exc.msg}"
        ) from exc
    bound: set[str] = set()
    for stmt in tree.body:
        if isinstance(stmt, ast.Expr) and isinstance(stmt.value, ast.Constant):
            continue  # a docstring
        if isinstance(stmt, ast.Delete) and all(isinstance(t, ast.Name) for t in stmt.targets):
            bound -= {t.id for t in stmt.targets}  # type: ignore[attr-defined]
            continue
        if not isinstance(stmt, _PLAIN):
            return None
        if isinstance(stmt, ast.AnnAssign) and stmt.value is None:
            continue  # an annotation alone binds nothing
        if isinstance(stmt, ast.Import | ast.ImportFrom) and any(a.name == "*" for a in stmt.names):
            return None
        bound |= _bound(stmt)
    return Outline(frozenset(bound))


def _bound(stmt: ast.stmt) -> set[str]:
    """The names a plain top-level statement binds (an assignment expression ``(x := ...)``
    included where it runs at module level: not in a function's or a class's body)."""
    if isinstance(stmt, ast.Import | ast.ImportFrom):
        return {(a.asname or a.name).split(".")[0] for a in stmt.names}
    if isinstance(stmt, ast.FunctionDef | ast.AsyncFunctionDef):
        parts: list[ast.AST] = [*stmt.decorator_list, *stmt.args.defaults, *stmt.args.kw_defaults]  # type: ignore[list-item]
        names = {stmt.name}
    elif isinstance(stmt, ast.ClassDef):
        parts, names = [*stmt.decorator_list, *stmt.bases, *stmt.keywords], {stmt.name}
    else:
        targets = stmt.targets if isinstance(stmt, ast.Assign) else [stmt.target]  # type: ignore[attr-defined]
        parts = [*targets, stmt.value] if stmt.value is not None else [*targets]  # type: ignore[attr-defined]
        names = {n.id for t in targets for n in ast.walk(t) if isinstance(n, ast.Name)}
    walrus = {
        n.target.id for p in parts if p is not None for n in ast.walk(p) if isinstance(n, ast.NamedExpr)
    }
    return names | walrus  # type: ignore[attr-defined]


@dataclass(frozen=True)
class Figure:
    """One figure found in the folder: its files, what its scenario file declares and what its
    module provides (imported, and checked against the contract, on first use)."""

    name: str
    scenario_file: Path
    source: Path
    """The module file (``<name>.py``, or ``<name>/__init__.py`` for a folder)."""
    unique: str = field(repr=False, compare=False)
    """The name the module is imported under."""
    title: str = ""
    """The scenario file's ``title``: the page's heading."""
    declared: Mapping[str, Any] = field(default_factory=dict, repr=False, compare=False)
    """The scenario file's ``figure`` block."""
    loaded: types.ModuleType | None = field(default=None, repr=False, compare=False)
    """The module when discovery had to import it already."""
    timed: bool = field(default=False, compare=False)
    """Whether the module defines ``time_runs``: the figure has a timing stage."""

    @cached_property
    def module(self) -> types.ModuleType:
        if self.loaded is not None:
            return self.loaded
        module = load_module(self.source, self.unique)
        check_contract(module, self.source)
        return module

    @property
    def heading(self) -> str:
        return self.title

    @property
    def caption(self) -> str:
        return str(self.declared["caption"])

    @property
    def variables(self) -> Mapping[str, Variable]:
        return self.module.VARIABLES

    @property
    def analyse(self) -> Callable:
        return self.module.analyse

    @property
    def plot(self) -> Callable:
        return self.module.plot

    @property
    def time_runs(self) -> Callable:
        """Its timing stage (only where :attr:`timed`)."""
        return getattr(self.module, TIMING_HOOK)

    @property
    def numbers(self) -> Callable | None:
        return getattr(self.module, "numbers", None)

    @property
    def claims(self) -> tuple:
        return tuple(getattr(self.module, "CLAIMS", ()))

    @property
    def paper_figure(self) -> int | None:
        return self.declared.get("paper")

    @property
    def page_computes(self) -> bool:
        """Whether the page computes it when it is not cached: not when its runs need another code."""
        return self.peer is None

    @property
    def every_run(self) -> bool:
        return bool(self.declared.get("every_run", True))

    @property
    def peer(self) -> str | None:
        return self.declared.get("peer")

    @property
    def peer_checks(self) -> tuple:
        return tuple(getattr(self.module, "PEER_CHECKS", ()))

    @cached_property
    def scenario(self) -> Scenario:
        return load_scenario(self.scenario_file)


@dataclass(frozen=True)
class Collection:
    """Every figure of a folder, in page order (paper figures by number, then the others by
    name), and the collection module's citation, intro and claims (read from the module, imported
    on first use)."""

    folder: Path
    figures: tuple[Figure, ...]
    collection_source: Path | None = None
    unique: str = field(default="", repr=False, compare=False)
    loaded: types.ModuleType | None = field(default=None, repr=False, compare=False)

    @cached_property
    def _module(self) -> types.ModuleType | None:
        if self.loaded is not None or self.collection_source is None:
            return self.loaded
        return load_module(self.collection_source, self.unique)

    @property
    def citation(self) -> str:
        return str(getattr(self._module, "CITATION", ""))

    @property
    def intro(self) -> str:
        return str(getattr(self._module, "INTRO", ""))

    @property
    def claims(self) -> tuple:
        return tuple(getattr(self._module, "CLAIMS", ()))

    @property
    def inventory(self) -> str:
        return str(getattr(self._module, "INVENTORY", ""))

    def get(self, name: str) -> Figure:
        for f in self.figures:
            if f.name == name:
                return f
        raise UnknownFigure(
            f"no figure {name!r} in {self.folder}; known: {', '.join(self.names()) or 'none'} "
            "(a scenario file without a figure module beside it runs with `simulate FILE`)"
        )

    def names(self) -> list[str]:
        return [f.name for f in self.figures]

    def every_run(self) -> tuple[str, ...]:
        """Figures whose runs the collection's claims about every run cover."""
        return tuple(f.name for f in self.figures if f.every_run)


def _module_source(folder: Path, name: str) -> Path | None:
    for p in (folder / f"{name}.py", folder / name / "__init__.py"):
        if p.is_file():
            return p
    return None


def copy_module(folder: Path, name: str, dest: Path, as_name: str | None = None) -> Path:
    """Copy figure ``name``'s module from ``folder`` into ``dest`` under ``as_name`` (default:
    its name): its file, or its package folder without ``__pycache__``.  Returns the copy's
    source (``<as_name>.py`` or ``<as_name>/__init__.py``); FileNotFoundError when ``folder`` has
    no module ``name``.  (Its scenario file is the caller's: copies usually run other scenes.)"""
    source = _module_source(Path(folder), name)
    if source is None:
        raise FileNotFoundError(f"no figure module {name}.py or {name}/__init__.py in {folder}")
    as_name = as_name or name
    if source.name != "__init__.py":
        return Path(shutil.copy(source, Path(dest) / f"{as_name}.py"))
    shutil.copytree(source.parent, Path(dest) / as_name, ignore=shutil.ignore_patterns("__pycache__"))
    return Path(dest) / as_name / "__init__.py"


def load_module(source: Path, unique: str) -> types.ModuleType:
    """Import a figure module from its file under a name of its own (``unique``); a folder
    module can import its siblings relatively.  Import errors become :class:`FigureError`."""
    is_pkg = source.name == "__init__.py"
    spec = importlib.util.spec_from_file_location(
        unique, source, submodule_search_locations=[str(source.parent)] if is_pkg else None
    )
    if spec is None or spec.loader is None:
        raise FigureError(f"{source}: cannot be imported")
    module = importlib.util.module_from_spec(spec)
    _forget(unique)  # a package's files imported before (then edited) are read again
    sys.modules[unique] = module
    try:
        spec.loader.exec_module(module)
    except Exception as exc:  # noqa: BLE001 -- any import failure of a figure file is the file's
        _forget(unique)
        where = _failing_line(exc, source, is_pkg)
        raise FigureError(f"{where}: the figure module fails to import: {type(exc).__name__}: {exc}") from exc
    return module


def _failing_line(exc: BaseException, source: Path, is_pkg: bool) -> str:
    """``file:line`` of a figure module's import failure: the line of the figure's own file (for a
    package, any of its files) where it failed, the deepest such frame; else the module's file."""
    ours = (lambda f: Path(f).parent == source.parent) if is_pkg else (lambda f: Path(f) == source)
    if isinstance(exc, SyntaxError) and exc.filename and ours(exc.filename):
        return f"{exc.filename}:{exc.lineno}"
    frames = [
        (f.f_code.co_filename, n)
        for f, n in traceback.walk_tb(exc.__traceback__)
        if ours(f.f_code.co_filename)
    ]
    if frames:
        return f"{frames[-1][0]}:{frames[-1][1]}"
    return str(source)


def _forget(unique: str) -> None:
    """Drop module ``unique`` and its submodules (a package's files) from ``sys.modules``."""
    for key in [k for k in sys.modules if k == unique or k.startswith(f"{unique}.")]:
        del sys.modules[key]


def _check_defined(missing: list[str], source: Path) -> None:
    if missing:
        raise FigureError(
            f"{source}: the figure module lacks {', '.join(missing)} "
            f"(a figure provides {', '.join(REQUIRED)}; see pipeline/workflow/figures.py)"
        )


def check_contract(module: types.ModuleType, source: Path) -> None:
    """Raise :class:`FigureError` naming ``source`` and every missing or malformed part."""
    _check_defined([n for n in REQUIRED if not hasattr(module, n)], source)
    bad = [
        n
        for n in ("analyse", "plot", "numbers", TIMING_HOOK)
        if hasattr(module, n) and not callable(getattr(module, n))
    ]
    variables = module.VARIABLES
    if not isinstance(variables, Mapping) or not all(isinstance(v, Variable) for v in variables.values()):
        bad.append("VARIABLES (must map names to pipeline.store.variables.Variable)")
    if not isinstance(getattr(module, "CLAIMS", ()), Sequence):
        bad.append("CLAIMS (must be a list)")
    if bad:
        raise FigureError(f"{source}: malformed {', '.join(bad)}")


def check_outline(outline: Outline, source: Path) -> None:
    """What :func:`check_contract` can say from the source alone: every required part is defined.
    The rest is checked on import."""
    _check_defined([n for n in REQUIRED if n not in outline.names], source)


def check_declared(title: str, block: Mapping[str, Any], file: Path, source: Path) -> None:
    """Raise :class:`FigureError` naming the scenario file and every missing, unknown or
    malformed declaration of its ``title`` and ``figure`` block."""
    bad = [] if title else ["title (the figure's heading) is missing"]
    bad += [f"figure.{k} is missing" for k in DECLARED_REQUIRED if k not in block]
    for k, v in block.items():
        if k not in DECLARED:
            bad.append(f"figure.{k} is not a declaration (known: {', '.join(DECLARED)})")
        elif not isinstance(v, DECLARED[k]) or (isinstance(v, bool) and bool not in DECLARED[k]):
            bad.append(f"figure.{k} = {v!r} must be {' or '.join(t.__name__ for t in DECLARED[k])}")
    if bad:
        raise FigureError(
            f"{file}: {'; '.join(bad)} (the figure of {source.name}; see pipeline/workflow/figures.py)"
        )


def find_figures(folder: Path) -> Collection:
    """Every figure in ``folder`` (see the module docstring).  Raises :class:`FigureError` for a
    module without its scenario file, a module that breaks the contract, or two figures claiming
    the same paper number; a scenario file without a module is a plain scene file, not a figure.
    The folder is read again only when one of its files changed (path, modification time, size)."""
    folder = Path(folder).resolve()
    return _find_figures(
        folder, file_stamps([*folder.glob("*.py"), *folder.glob("*/*.py"), *folder.glob("*.yaml")])
    )


def figures_in(folder: Path) -> Collection:
    """:func:`find_figures` of a folder that must hold figures: :class:`FigureError` where it has
    none (a report or page of no figure would be written over the real one)."""
    found = find_figures(folder)
    if not found.figures:
        raise FigureError(
            f"no figure in {folder} (a figure is a module beside its scenario file); give --figures "
            "the folder of the figures (default: figures/)"
        )
    return found


@functools.lru_cache(maxsize=16)
def _find_figures(folder: Path, stamp: tuple) -> Collection:
    tag = f"_figures_{abs(hash(folder.resolve())):x}"
    figures: list[Figure] = []
    collection: tuple[Path, str, types.ModuleType | None] | None = None
    names = sorted(
        {p.stem for p in folder.glob("*.py")} | {p.parent.name for p in folder.glob("*/__init__.py")}
    )
    for name in names:
        if name.startswith("_"):
            continue
        source = _module_source(folder, name)
        assert source is not None
        scenario_file = folder / f"{name}.yaml"
        if not scenario_file.is_file():
            raise FigureError(
                f"{source}: no scenario file {scenario_file.name} beside it "
                f"(a figure is {name}.yaml plus {name}.py)"
            )
        unique = f"{tag}.{name}" if source.name != "__init__.py" else f"{tag}_{name}"
        title, declared, has_scenes = read_declarations(scenario_file)
        outline = read_outline(source)
        module = load_module(source, unique) if outline is None else None
        if not has_scenes:
            if collection is not None:
                raise FigureError(
                    f"{source}: a second collection module (the first is "
                    f"{collection[0]}); only one scenario file may define no scenes"
                )
            collection = (source, unique, module)
            continue
        check_declared(title, declared, scenario_file, source)
        if module is not None:
            check_contract(module, source)
        else:
            check_outline(outline, source)  # type: ignore[arg-type]
        names = set(dir(module)) if module is not None else outline.names  # type: ignore[union-attr]
        timed = TIMING_HOOK in names
        figures.append(
            Figure(name, scenario_file, source, unique, title, declared, loaded=module, timed=timed)
        )
    numbers: dict[int, str] = {}
    for f in figures:
        if f.paper_figure is not None:
            if f.paper_figure in numbers:
                raise FigureError(
                    f"{f.scenario_file}: figure.paper = {f.paper_figure} is also {numbers[f.paper_figure]}'s"
                )
            numbers[f.paper_figure] = f.name
    figures.sort(key=lambda f: (f.paper_figure is None, f.paper_figure or 0, f.name))
    if collection is None:
        return Collection(folder, tuple(figures))
    return Collection(folder, tuple(figures), *collection)
