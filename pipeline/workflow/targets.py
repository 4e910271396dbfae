"""What the command line names: the figures found, a figure by its number, name or scenario
file, a scenario file with its figure if it has one, and the figures a run of every figure
makes (those whose other code does not load here skipped, with the reason)."""

from __future__ import annotations

from pathlib import Path

from pipeline.peers import lammps
from pipeline.scenes.loading import load_scenario
from pipeline.scenes.scenario import Scenario
from pipeline.workflow.figures import Collection, Figure, figures_in, find_figures
from pipeline.workflow.paths import Paths


def collection(paths: Paths) -> Collection:
    """The figures found in ``paths.figures`` (:func:`~pipeline.workflow.figures.figures_in`)."""
    return figures_in(paths.figures)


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
