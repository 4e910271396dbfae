"""The figure contract, and how the pipeline finds figures in a folder.

A *figure* is ``<folder>/<name>.yaml`` (the scenes it runs) plus ``<folder>/<name>.py`` (or a
package ``<folder>/<name>/__init__.py``) that provides:

=================  ========  =========================================================================
name               required  what
=================  ========  =========================================================================
``HEADING``        yes       the section heading on the page (``"Fig. 5: soliton speeds ..."``)
``CAPTION``        yes       the caption it stands beside (the paper's words for a paper figure)
``VARIABLES``      yes       ``{name: Variable(dims, units, long_name)}`` of its derived dataset
``analyse``        yes       ``analyse(raws: {group: raw Dataset}) -> derived Dataset``
``plot``           yes       ``plot(derived, stem_path) -> [paths]`` (PNG and PDF)
``numbers``        no        ``numbers(derived) -> [Markdown lines]`` shown on the page
``CLAIMS``         no        the claims it checks (``pipeline.publish.claims.Claim``)
``PAPER_FIGURE``   no        its number in the paper (``figure 5`` then finds it); None: supplementary
``PAGE_COMPUTES``  no        False: the page shows it only when its derived data is cached
``EVERY_RUN``      no        False: the collection's claims about every run leave its runs out
``PEER``           no        another code its runs need (``"lammps"``): skipped, with a message, by the
                             runs of every figure where that code does not load
``PEER_CHECKS``    no        other codes' checks of claims (``pipeline.publish.claims.PeerCheck``): the
                             report's column for that code, read from cached data only
=================  ========  =========================================================================

A module whose scenario file defines no scenes (``paper.py`` beside ``paper.yaml``, the file the
figures extend) is the *collection module*: optional ``CITATION``, ``INTRO`` (page text) and
``CLAIMS`` about the whole collection, and ``INVENTORY``: the path (relative to the folder) of a
YAML list of the source's assertions, each with the claim ids that check it or why none can (the
report shows it as a table); a claim there whose ``needs`` is ``("*",)`` reads every
figure whose ``EVERY_RUN`` is true.  Nothing is registered anywhere else: adding a figure is
adding its files.
"""

from __future__ import annotations

import functools
import importlib.util
import sys
import types
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

from pipeline.scenes.loading import Scenario, load_scenario
from pipeline.store.codehash import file_stamps
from pipeline.store.variables import Variable

REQUIRED = ("HEADING", "CAPTION", "VARIABLES", "analyse", "plot")
ANALYSIS_ROOTS = ("analyse", "VARIABLES")
"""The names whose code computes a derived dataset (its cache key follows what they reach)."""
DRAWING_ROOTS = ("plot",)


class FigureError(ValueError):
    """A figure module that breaks the contract: names the file and what is wrong."""


class UnknownFigure(FigureError, LookupError):
    """A figure asked for by a name or number that no figure of the folder has; the message
    lists the known ones."""


@dataclass(frozen=True)
class Figure:
    """One figure found in the folder: its files and what its module provides."""

    name: str
    scenario_file: Path
    source: Path
    """The module file (``<name>.py``, or ``<name>/__init__.py`` for a folder)."""
    module: types.ModuleType = field(repr=False, compare=False)

    @property
    def heading(self) -> str:
        return str(self.module.HEADING)

    @property
    def caption(self) -> str:
        return str(self.module.CAPTION)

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
    def numbers(self) -> Callable | None:
        return getattr(self.module, "numbers", None)

    @property
    def claims(self) -> tuple:
        return tuple(getattr(self.module, "CLAIMS", ()))

    @property
    def paper_figure(self) -> int | None:
        return getattr(self.module, "PAPER_FIGURE", None)

    @property
    def page_computes(self) -> bool:
        return bool(getattr(self.module, "PAGE_COMPUTES", True))

    @property
    def every_run(self) -> bool:
        return bool(getattr(self.module, "EVERY_RUN", True))

    @property
    def peer(self) -> str | None:
        return getattr(self.module, "PEER", None)

    @property
    def peer_checks(self) -> tuple:
        return tuple(getattr(self.module, "PEER_CHECKS", ()))

    @cached_property
    def scenario(self) -> Scenario:
        return load_scenario(self.scenario_file)


@dataclass(frozen=True)
class Collection:
    """Every figure of a folder, in page order (paper figures by number, then the others by
    name), and the collection module's citation, intro and claims."""

    folder: Path
    figures: tuple[Figure, ...]
    citation: str = ""
    intro: str = ""
    claims: tuple = ()
    inventory: str = ""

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
    sys.modules[unique] = module
    try:
        spec.loader.exec_module(module)
    except Exception as exc:  # noqa: BLE001 -- any import failure of a figure file is the file's
        sys.modules.pop(unique, None)
        line = getattr(exc, "lineno", None)
        where = f"{source}:{line}" if line else str(source)
        raise FigureError(f"{where}: the figure module fails to import: {type(exc).__name__}: {exc}") from exc
    return module


def check_contract(module: types.ModuleType, source: Path) -> None:
    """Raise :class:`FigureError` naming ``source`` and every missing or malformed part."""
    missing = [n for n in REQUIRED if not hasattr(module, n)]
    if missing:
        raise FigureError(
            f"{source}: the figure module lacks {', '.join(missing)} "
            f"(a figure provides {', '.join(REQUIRED)}; see pipeline/workflow/figures.py)"
        )
    bad = [
        n for n in ("analyse", "plot", "numbers") if hasattr(module, n) and not callable(getattr(module, n))
    ]
    bad += [n for n in ("HEADING", "CAPTION") if not isinstance(getattr(module, n), str)]
    variables = module.VARIABLES
    if not isinstance(variables, Mapping) or not all(isinstance(v, Variable) for v in variables.values()):
        bad.append("VARIABLES (must map names to pipeline.store.variables.Variable)")
    number = getattr(module, "PAPER_FIGURE", None)
    if number is not None and (not isinstance(number, int) or isinstance(number, bool)):
        bad.append("PAPER_FIGURE (must be an int or None)")
    if not isinstance(getattr(module, "CLAIMS", ()), Sequence):
        bad.append("CLAIMS (must be a list)")
    if bad:
        raise FigureError(f"{source}: malformed {', '.join(bad)}")


def find_figures(folder: Path) -> Collection:
    """Every figure in ``folder`` (see the module docstring).  Raises :class:`FigureError` for a
    module without its scenario file, a module that breaks the contract, or two figures claiming
    the same paper number; a scenario file without a module is a plain scene file, not a figure.
    The folder is read again only when one of its files changed (path, modification time, size)."""
    folder = Path(folder).resolve()
    return _find_figures(
        folder, file_stamps([*folder.glob("*.py"), *folder.glob("*/*.py"), *folder.glob("*.yaml")])
    )


@functools.lru_cache(maxsize=16)
def _find_figures(folder: Path, stamp: tuple) -> Collection:
    tag = f"_figures_{abs(hash(folder.resolve())):x}"
    figures: list[Figure] = []
    collection_module = None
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
        module = load_module(source, f"{tag}.{name}" if source.name != "__init__.py" else f"{tag}_{name}")
        if not hasattr(module, "analyse") and not load_scenario(scenario_file).groups:
            if collection_module is not None:
                raise FigureError(
                    f"{source}: a second collection module (the first is "
                    f"{collection_module.__file__}); only one scenario file may define no scenes"
                )
            collection_module = module
            continue
        check_contract(module, source)
        figures.append(Figure(name, scenario_file, source, module))
    numbers: dict[int, str] = {}
    for f in figures:
        if f.paper_figure is not None:
            if f.paper_figure in numbers:
                raise FigureError(
                    f"{f.source}: PAPER_FIGURE = {f.paper_figure} is also {numbers[f.paper_figure]}'s"
                )
            numbers[f.paper_figure] = f.name
    figures.sort(key=lambda f: (f.paper_figure is None, f.paper_figure or 0, f.name))
    if collection_module is None:
        return Collection(folder, tuple(figures))
    return Collection(
        folder,
        tuple(figures),
        str(getattr(collection_module, "CITATION", "")),
        str(getattr(collection_module, "INTRO", "")),
        tuple(getattr(collection_module, "CLAIMS", ())),
        str(getattr(collection_module, "INVENTORY", "")),
    )
