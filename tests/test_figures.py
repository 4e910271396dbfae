"""The figure contract: a figure is its own files, found by the pipeline.

A copy of Fig. 5 under another name works alone (figure, page, report) with no other file
edited; a figure file that breaks the contract gets a message naming the file and the part."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from pipeline.cli import main
from pipeline.publish.claims import found_claims
from pipeline.publish.claims_record import read_claims
from pipeline.workflow import cache_keys, stages, targets
from pipeline.workflow.figures import FigureError, copy_module, find_figures
from pipeline.workflow.paths import FIGURES, REPO, Paths


def _folder(tmp_path: Path, *names: str) -> Path:
    """A figures folder with the collection module and the given figures copied from figures/."""
    figs = tmp_path / "figs"
    figs.mkdir()
    for name in ("paper", *names):
        shutil.copy(FIGURES / f"{name}.yaml", figs / f"{name}.yaml")
        copy_module(FIGURES, name, figs)
    return figs


def _copy_as(figs: Path, src: str, dst: str, number: int) -> None:
    """Copy figure ``src`` to ``dst`` (its scenario file and module, a file or a package),
    renaming inside every file as a contributor would."""
    source = copy_module(figs, src, figs, dst)
    files = [
        figs / f"{dst}.yaml",
        *(source.parent.glob("*.py") if source.name == "__init__.py" else [source]),
    ]
    shutil.copy(figs / f"{src}.yaml", files[0])
    n = src.removeprefix("fig")
    for f in files:
        text = f.read_text(encoding="utf-8")
        text = (
            text.replace(src, dst)
            .replace(f"Fig. {n}", f"Fig. {number}")
            .replace(f"FIG. {n}", f"FIG. {number}")
        )
        text = text.replace(f"paper: {n}", f"paper: {number}")
        f.write_text(text, encoding="utf-8")


def _cli(figs: Path, tmp_path: Path, *args: str) -> int:
    return main(
        ["--figures", str(figs), "--data", str(tmp_path / "data"), "--out", str(tmp_path / "out"), *args]
    )


def test_a_copied_figure_works_alone(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    figs = _folder(tmp_path, "fig5")
    _copy_as(figs, "fig5", "fig8", 8)
    assert find_figures(figs).names() == ["fig5", "fig8"]
    assert _cli(figs, tmp_path, "figure", "8") == 0
    assert (tmp_path / "out" / "fig8.png").stat().st_size > 10_000
    assert (tmp_path / "data" / "derived" / "fig8").is_dir()
    assert _cli(figs, tmp_path, "gallery") == 0
    page = (tmp_path / "out" / "index.md").read_text(encoding="utf-8")
    assert "## Fig. 8: soliton speeds against the initial gap" in page and "![" in page
    assert "fig8-gap-single-speed" in page
    assert _cli(figs, tmp_path, "report") == 0
    report = (tmp_path / "out" / "replication_report.md").read_text(encoding="utf-8")
    assert "### fig8-gap-single-speed: PASS" in report and "### fig5-gap-single-speed: PASS" in report
    # the claims about every run now cover the copy's runs too
    assert "in 2 figures" in report


def test_deleting_a_figure_removes_it(tmp_path: Path) -> None:
    figs = _folder(tmp_path, "fig5")
    _copy_as(figs, "fig5", "fig8", 8)
    (figs / "fig8.yaml").unlink()
    shutil.rmtree(figs / "fig8")
    assert find_figures(figs).names() == ["fig5"]


@pytest.mark.parametrize("part", ["VARIABLES", "analyse", "plot"])
def test_a_missing_part_is_named(tmp_path: Path, part: str, capsys: pytest.CaptureFixture[str]) -> None:
    figs = _folder(tmp_path, "fig5")
    init = figs / "fig5" / "__init__.py"
    init.write_text(init.read_text(encoding="utf-8") + f"\ndel {part}\n", encoding="utf-8")
    with pytest.raises(FigureError, match=f"fig5/__init__.py: the figure module lacks {part}"):
        find_figures(figs)
    assert _cli(figs, tmp_path, "list") == 2
    err = capsys.readouterr().err
    assert "fig5/__init__.py" in err and part in err and "Traceback" not in err


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (
            ("  caption: >-\n", "  legend: >-\n"),
            "figure.caption is missing; figure.legend is not a declaration",
        ),
        (("  paper: 5\n", "  paper: five\n"), "figure.paper = 'five' must be int"),
        (("  paper: 5\n", "  paper: 5\n  every_run: 1\n"), "figure.every_run = 1 must be bool"),
        (("  paper: 5\n", "  paper: 5\n  runs_alone: true\n"), "figure.runs_alone is not a declaration"),
        (('title: "Fig. 5', 'subtitle: "Fig. 5'), "unknown key"),
    ],
)
def test_a_bad_declaration_is_named(
    tmp_path: Path, edit: tuple[str, str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    """The declarations are the scenario file's: a missing, unknown or mistyped one names that file."""
    figs = _folder(tmp_path, "fig5")
    text = (figs / "fig5.yaml").read_text(encoding="utf-8")
    assert edit[0] in text
    (figs / "fig5.yaml").write_text(text.replace(*edit), encoding="utf-8")
    assert _cli(figs, tmp_path, "list") == 2
    err = capsys.readouterr().err
    assert "fig5.yaml" in err and message in err and "Traceback" not in err


def test_the_declarations_are_read_without_the_module(tmp_path: Path) -> None:
    """Heading, caption, paper number and flags come from the scenario file: a module that
    would fail to run is not imported to read them."""
    figs = _folder(tmp_path, "fig5")
    init = figs / "fig5" / "__init__.py"
    init.write_text(
        init.read_text(encoding="utf-8") + "\n\ndef _never():\n    raise SystemExit(3)\n", encoding="utf-8"
    )
    fig = find_figures(figs).get("fig5")
    assert fig.heading.startswith("Fig. 5:") and fig.caption.startswith("FIG. 5.") and fig.paper_figure == 5
    assert (fig.page_computes, fig.every_run, fig.peer, fig.timed) == (True, True, None, False)
    assert "module" not in fig.__dict__  # not imported


def test_module_without_scenario_file(tmp_path: Path) -> None:
    figs = _folder(tmp_path, "fig5")
    (figs / "fig5.yaml").unlink()
    with pytest.raises(FigureError, match="no scenario file fig5.yaml beside it"):
        find_figures(figs)


def test_module_that_fails_to_import_names_file_and_line(tmp_path: Path) -> None:
    figs = _folder(tmp_path, "fig5")
    (figs / "fig5" / "__init__.py").write_text("HEADING = 'x'\nCAPTION = (\n", encoding="utf-8")
    with pytest.raises(
        FigureError, match=r"fig5/__init__.py:\d+: the figure module fails to import: SyntaxError"
    ):
        find_figures(figs)


def test_a_package_file_that_fails_to_import_is_named_before_any_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A syntax error in a sibling file of a figure package (its drawing) is said with that file
    and line, as bad input (exit 2), before any of the figure's runs starts."""
    figs = _folder(tmp_path, "fig5")
    drawing = figs / "fig5" / "drawing.py"
    lines = drawing.read_text(encoding="utf-8").count("\n")
    drawing.write_text(drawing.read_text(encoding="utf-8") + "def plot(:\n", encoding="utf-8")
    assert _cli(figs, tmp_path, "analyse", "5") == 2
    err = capsys.readouterr().err
    assert f"fig5/drawing.py:{lines + 1}: the figure module fails to import: SyntaxError" in err
    assert "scene group" not in err  # the hint about analyse's input has nothing to do with it
    assert not (tmp_path / "data" / "raw").exists()  # nothing was simulated


def test_two_figures_with_one_number(tmp_path: Path) -> None:
    figs = _folder(tmp_path, "fig5")
    _copy_as(figs, "fig5", "fig8", 5)
    with pytest.raises(FigureError, match="figure.paper = 5 is also fig5's"):
        find_figures(figs)


def test_undeclared_variable_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    figs = _folder(tmp_path, "fig5")
    analysis = figs / "fig5" / "analysis.py"
    text = analysis.read_text(encoding="utf-8")
    text = text.replace('"deviation": (("gap",), dev),', '"deviation": (("gap",), dev), "extra": ((), 1.0),')
    analysis.write_text(text, encoding="utf-8")
    assert _cli(figs, tmp_path, "analyse", "fig5") == 2
    err = capsys.readouterr().err
    assert "fig5/__init__.py" in err and "extra: computed but not declared in VARIABLES" in err


def test_paper_figures_first_then_supplementary() -> None:
    names = find_figures(FIGURES).names()
    assert names[:7] == [f"fig{i}" for i in range(1, 8)]
    assert set(names[7:]) >= {"exponents", "work_precision"}


def test_a_figure_may_be_a_folder(tmp_path: Path) -> None:
    """``figures/<name>/__init__.py`` with sibling modules imported relatively (a copy of Fig. 5,
    a package, its analysis reading a new sibling): found, run, and keyed by the siblings its
    analysis reaches, at any depth."""
    figs = _folder(tmp_path, "fig5")
    _copy_as(figs, "fig5", "fig9", 9)
    analysis = figs / "fig9" / "analysis.py"
    text = analysis.read_text(encoding="utf-8")
    assert "REACH_TOLERANCE = 1e-3\n" in text
    text = text.replace("REACH_TOLERANCE = 1e-3\n", "from .settings import REACH_TOLERANCE\n")
    analysis.write_text(text, encoding="utf-8")
    (figs / "fig9" / "settings.py").write_text("REACH_TOLERANCE = 1e-3\n", encoding="utf-8")
    paths = Paths(tmp_path / "data", tmp_path / "out", figs)
    fig = targets.resolve_figure("9", paths)
    assert fig.source == figs / "fig9" / "__init__.py"
    assert stages.make_figure(fig, paths)[0].name == "fig9.png"
    key = cache_keys.derived_path(fig, paths)
    (figs / "fig9" / "settings.py").write_text("REACH_TOLERANCE = 2e-3\n", encoding="utf-8")
    assert cache_keys.derived_path(targets.resolve_figure("9", paths), paths) != key

    # made in a worker process (``--jobs 2``), found by its folder (the scenario file's), not its own
    assert _cli(figs, tmp_path, "figure", "5", "9", "--jobs", "2") == 0
    assert (tmp_path / "out" / "fig9.png").is_file() and (tmp_path / "out" / "fig5.png").is_file()


def test_a_figure_package_is_keyed_by_the_files_each_job_reaches(tmp_path: Path) -> None:
    """Fig. 4 as a package (analysis, measures, claims, drawing): editing its claims moves
    neither the key of its derived data nor that of its drawing; editing its drawing moves only
    the drawing's; editing its analysis moves both.  Its claims are bound to it."""
    figs = _folder(tmp_path)
    shutil.copy(FIGURES / "fig4.yaml", figs / "fig4.yaml")
    assert copy_module(FIGURES, "fig4", figs) == figs / "fig4" / "__init__.py"
    assert not list((figs / "fig4").glob("__pycache__"))
    paths = Paths(tmp_path / "data", tmp_path / "out", figs)

    def keys() -> tuple[str, str]:
        fig = targets.resolve_figure("4", paths)
        return cache_keys.analysis_key(fig), cache_keys.drawing_key(fig, paths)

    fig = targets.resolve_figure("4", paths)
    assert fig.source == figs / "fig4" / "__init__.py"
    assert {c.id for c in fig.claims} >= {"fig4-secondary-generation", "fig4-second-slows"}
    assert {c.figure for c in found_claims(find_figures(figs)) if c.id.startswith("fig4-")} == {"fig4"}
    before = keys()

    def edit(name: str) -> None:
        f = figs / "fig4" / name
        f.write_text(f.read_text(encoding="utf-8") + "\nEDITED = 1\n", encoding="utf-8")

    edit("claims.py")
    assert keys() == before
    edit("drawing.py")
    after_drawing = keys()
    assert after_drawing[0] == before[0] and after_drawing[1] != before[1]
    edit("analysis.py")
    after_analysis = keys()
    assert after_analysis[0] != before[0] and after_analysis[1] != after_drawing[1]


def test_copy_module_copies_a_file_or_a_package(tmp_path: Path) -> None:
    """``copy_module``: a one-file module as ``<as_name>.py``, a package as its folder; a name
    with no module is refused, naming the folder."""
    src = tmp_path / "src"
    (src / "big").mkdir(parents=True)
    (src / "small.py").write_text("X = 1\n")
    (src / "big" / "__init__.py").write_text("from .part import X\n")
    (src / "big" / "part.py").write_text("X = 2\n")
    dest = tmp_path / "dest"
    dest.mkdir()
    assert copy_module(src, "small", dest, "other") == dest / "other.py"
    assert copy_module(src, "big", dest) == dest / "big" / "__init__.py"
    assert (dest / "big" / "part.py").read_text() == "X = 2\n"
    with pytest.raises(FileNotFoundError, match="no figure module none.py or none/__init__.py in"):
        copy_module(src, "none", dest)


def test_the_outline_reads_what_the_source_says(tmp_path: Path) -> None:
    """Discovery's reading of a module's source: the names bound (and deleted), and None for a
    top level that does more than bind names (then it is imported)."""
    from pipeline.workflow.figures import read_outline

    src = tmp_path / "m.py"
    src.write_text(
        '"""doc"""\nimport math\nfrom x import PEER\nHEADING = "Fig. 9: " "x"\nCAPTION: str = ("c")\n'
        "PAPER_FIGURE = 9\nEVERY_RUN = not True\nVARIABLES = {}\nPAGE_COMPUTES: bool\n"
        "def analyse(r, k=(K := 1)):\n    return (inner := r)\ndel math\nX = (Y := 2)\n"
    )
    outline = read_outline(src)
    assert outline is not None
    expected = {
        "PEER",
        "HEADING",
        "CAPTION",
        "PAPER_FIGURE",
        "EVERY_RUN",
        "VARIABLES",
        "analyse",
        "K",
        "X",
        "Y",
    }
    assert outline.names == expected
    src.write_text('HEADING = "x"\nif True:\n    CAPTION = "y"\n')
    assert read_outline(src) is None


def _minimal_figure() -> tuple[str, str]:
    """The YAML and Python blocks of docs/architecture.md's minimal figure."""
    doc = (REPO / "docs" / "architecture.md").read_text(encoding="utf-8")
    section = doc.split("## A minimal figure", 1)[1].split("\n## ", 1)[0]
    yaml_text = section.split("```yaml\n", 1)[1].split("```", 1)[0]
    python_text = section.split("```python\n", 1)[1].split("```", 1)[0]
    return yaml_text, python_text


def test_the_minimal_figure_of_the_docs_runs_through_every_stage(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """docs/architecture.md's minimal figure, written into an empty folder beside the paper's
    parameters: found, simulated, analysed, drawn, its claim passing in the report, and about 40
    lines of Python."""
    yaml_text, python_text = _minimal_figure()
    assert len(python_text.splitlines()) <= 60
    figs = tmp_path / "figures"
    figs.mkdir()
    shutil.copy(FIGURES / "paper.yaml", figs / "paper.yaml")
    (figs / "speed.yaml").write_text(yaml_text, encoding="utf-8")
    (figs / "speed.py").write_text(python_text, encoding="utf-8")
    assert find_figures(figs).names() == ["speed"]
    assert _cli(figs, tmp_path, "figure", "speed") == 0
    assert (tmp_path / "out" / "speed.png").stat().st_size > 5_000
    assert _cli(figs, tmp_path, "report") == 0
    record = {c["id"]: c for c in read_claims(tmp_path / "out" / "claims.json")}
    assert record["speed-steady"]["status"] == "pass", record
    assert record["speed-steady"]["choices"]["start"]["value"] == 10
