"""The figure contract: a figure is its own files, found by the pipeline.

A copy of Fig. 5 under another name works alone (figure, page, report) with no other file
edited; a figure file that breaks the contract gets a message naming the file and the part."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from pipeline.cli import main
from pipeline.publish.report import read_claims
from pipeline.workflow import stages
from pipeline.workflow.figures import FigureError, find_figures


def _folder(tmp_path: Path, *names: str) -> Path:
    """A figures folder with the collection module and the given figures copied from figures/."""
    figs = tmp_path / "figs"
    figs.mkdir()
    for name in ("paper", *names):
        for suffix in (".yaml", ".py"):
            shutil.copy(stages.FIGURES / f"{name}{suffix}", figs / f"{name}{suffix}")
    return figs


def _copy_as(figs: Path, src: str, dst: str, number: int) -> None:
    """Copy figure ``src`` to ``dst``, renaming inside as a contributor would."""
    for suffix in (".yaml", ".py"):
        text = (figs / f"{src}{suffix}").read_text(encoding="utf-8")
        n = src.removeprefix("fig")
        text = (
            text.replace(src, dst)
            .replace(f"Fig. {n}", f"Fig. {number}")
            .replace(f"FIG. {n}", f"FIG. {number}")
        )
        text = text.replace(f"paper: {n}", f"paper: {number}")
        (figs / f"{dst}{suffix}").write_text(text, encoding="utf-8")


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
    for suffix in (".yaml", ".py"):
        (figs / f"fig8{suffix}").unlink()
    assert find_figures(figs).names() == ["fig5"]


@pytest.mark.parametrize("part", ["VARIABLES", "analyse", "plot"])
def test_a_missing_part_is_named(tmp_path: Path, part: str, capsys: pytest.CaptureFixture[str]) -> None:
    figs = _folder(tmp_path, "fig5")
    text = (figs / "fig5.py").read_text(encoding="utf-8")
    (figs / "fig5.py").write_text(text + f"\ndel {part}\n", encoding="utf-8")
    with pytest.raises(FigureError, match=f"fig5.py: the figure module lacks {part}"):
        find_figures(figs)
    assert _cli(figs, tmp_path, "list") == 2
    err = capsys.readouterr().err
    assert "fig5.py" in err and part in err and "Traceback" not in err


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (
            ("  caption: >-\n", "  legend: >-\n"),
            "figure.caption is missing; figure.legend is not a declaration",
        ),
        (("  paper: 5\n", "  paper: five\n"), "figure.paper = 'five' must be int"),
        (("  paper: 5\n", "  paper: 5\n  every_run: 1\n"), "figure.every_run = 1 must be bool"),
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
    text = (figs / "fig5.py").read_text(encoding="utf-8")
    (figs / "fig5.py").write_text(text + "\n\ndef _never():\n    raise SystemExit(3)\n", encoding="utf-8")
    fig = find_figures(figs).get("fig5")
    assert fig.heading.startswith("Fig. 5:") and fig.caption.startswith("FIG. 5.") and fig.paper_figure == 5
    assert (fig.page_computes, fig.every_run, fig.peer, fig.runs_alone) == (True, True, None, False)
    assert "module" not in fig.__dict__  # not imported


def test_module_without_scenario_file(tmp_path: Path) -> None:
    figs = _folder(tmp_path, "fig5")
    (figs / "fig5.yaml").unlink()
    with pytest.raises(FigureError, match="no scenario file fig5.yaml beside it"):
        find_figures(figs)


def test_module_that_fails_to_import_names_file_and_line(tmp_path: Path) -> None:
    figs = _folder(tmp_path, "fig5")
    (figs / "fig5.py").write_text("HEADING = 'x'\nCAPTION = (\n", encoding="utf-8")
    with pytest.raises(FigureError, match=r"fig5.py:\d+: the figure module fails to import: SyntaxError"):
        find_figures(figs)


def test_two_figures_with_one_number(tmp_path: Path) -> None:
    figs = _folder(tmp_path, "fig5")
    _copy_as(figs, "fig5", "fig8", 5)
    with pytest.raises(FigureError, match="figure.paper = 5 is also fig5's"):
        find_figures(figs)


def test_undeclared_variable_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    figs = _folder(tmp_path, "fig5")
    text = (figs / "fig5.py").read_text(encoding="utf-8")
    text = text.replace('"deviation": (("gap",), dev),', '"deviation": (("gap",), dev), "extra": ((), 1.0),')
    (figs / "fig5.py").write_text(text, encoding="utf-8")
    assert _cli(figs, tmp_path, "analyse", "fig5") == 2
    err = capsys.readouterr().err
    assert "fig5.py" in err and "extra: computed but not declared in VARIABLES" in err


def test_paper_figures_first_then_supplementary() -> None:
    names = find_figures(stages.FIGURES).names()
    assert names[:7] == [f"fig{i}" for i in range(1, 8)]
    assert set(names[7:]) >= {"exponents", "work_precision"}


def test_a_figure_may_be_a_folder(tmp_path: Path) -> None:
    """``figures/<name>/__init__.py`` with sibling modules imported relatively: found, run, and
    keyed by the siblings its analysis reaches."""
    figs = _folder(tmp_path, "fig5")
    _copy_as(figs, "fig5", "fig9", 9)
    text = (figs / "fig9.py").read_text(encoding="utf-8")
    (figs / "fig9.py").unlink()
    (figs / "fig9").mkdir()
    assert "REACH_TOLERANCE = 1e-3\n" in text
    text = text.replace("REACH_TOLERANCE = 1e-3\n", "from .settings import REACH_TOLERANCE\n")
    (figs / "fig9" / "__init__.py").write_text(text, encoding="utf-8")
    (figs / "fig9" / "settings.py").write_text("REACH_TOLERANCE = 1e-3\n", encoding="utf-8")
    paths = stages.Paths(tmp_path / "data", tmp_path / "out", figs)
    fig = stages.resolve_figure("9", paths)
    assert fig.source == figs / "fig9" / "__init__.py"
    assert stages.make_figure(fig, paths)[0].name == "fig9.png"
    key = stages.derived_path(fig, paths)
    (figs / "fig9" / "settings.py").write_text("REACH_TOLERANCE = 2e-3\n", encoding="utf-8")
    assert stages.derived_path(stages.resolve_figure("9", paths), paths) != key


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
    doc = (stages.REPO / "docs" / "architecture.md").read_text(encoding="utf-8")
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
    shutil.copy(stages.FIGURES / "paper.yaml", figs / "paper.yaml")
    (figs / "speed.yaml").write_text(yaml_text, encoding="utf-8")
    (figs / "speed.py").write_text(python_text, encoding="utf-8")
    assert find_figures(figs).names() == ["speed"]
    assert _cli(figs, tmp_path, "figure", "speed") == 0
    assert (tmp_path / "out" / "speed.png").stat().st_size > 5_000
    assert _cli(figs, tmp_path, "report") == 0
    record = {c["id"]: c for c in read_claims(tmp_path / "out" / "claims.json")}
    assert record["speed-steady"]["status"] == "pass", record
    assert record["speed-steady"]["choices"]["start"]["value"] == 10
