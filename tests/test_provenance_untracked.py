"""Provenance never overstates: a dataset made while the package or ``figures/`` holds an
untracked or modified file is stamped with its commit *and* as uncommitted (``code_dirty``),
and the page says "(uncommitted changes)"."""

from __future__ import annotations

from pathlib import Path

import xarray as xr
from git_repo import git

from pipeline.publish.page import _made_line
from pipeline.store import netcdf, provenance


def _repo(tmp_path: Path) -> Path:
    """A committed tree shaped like the project's: the package, figures/, data/, a .gitignore."""
    repo = tmp_path / "repo"
    for f in ("pipeline/__init__.py", "figures/fig1.py", "figures/fig1.yaml", "data/README.md"):
        (repo / f).parent.mkdir(parents=True, exist_ok=True)
        (repo / f).write_text("# committed\n")
    (repo / ".gitignore").write_text("figures/out/\n__pycache__/\n")
    git(repo, "init", "-q")
    git(repo, "add", ".")
    git(repo, "commit", "-q", "-m", "init")
    return repo


def _stamp(repo: Path) -> xr.Dataset:
    """A dataset stamped as the pipeline stamps every raw and derived dataset, by a process
    started now (the stamp's look at git is taken once per process)."""
    provenance.code_version_at_start.cache_clear()
    return xr.Dataset(attrs={**netcdf.provenance_attrs({}, repo), "history": "2026-01-01 created"})


def test_an_untracked_figure_marks_the_stamp_uncommitted(tmp_path: Path) -> None:
    repo = _repo(tmp_path)
    clean = _stamp(repo)
    assert clean.attrs["code_dirty"] == 0 and "uncommitted" not in _made_line(clean)

    (repo / "figures" / "fig9.py").write_text("HEADING = 'a figure the commit does not hold'\n")
    stamped = _stamp(repo)
    assert stamped.attrs["code_commit"] == clean.attrs["code_commit"]
    assert stamped.attrs["code_dirty"] == 1
    assert "(uncommitted changes)" in _made_line(stamped)


def test_untracked_files_of_the_package_count_and_outputs_do_not(tmp_path: Path) -> None:
    repo = _repo(tmp_path)
    (repo / "figures" / "out").mkdir()
    (repo / "figures" / "out" / "fig1.png").write_bytes(b"png")  # ignored output
    (repo / "data" / "raw.nc").write_bytes(b"nc")  # a dataset, not code
    (repo / "notes.txt").write_text("outside the package and figures/\n")
    assert provenance.code_version(repo)["dirty"] is False
    (repo / "pipeline" / "engine").mkdir()
    (repo / "pipeline" / "engine" / "new.py").write_text("X = 1\n")  # in an untracked folder
    assert provenance.code_version(repo)["dirty"] is True
    assert provenance.code_version(repo / "data")["dirty"] is True  # asked from a subfolder


def test_a_modified_scene_marks_the_stamp_uncommitted(tmp_path: Path) -> None:
    repo = _repo(tmp_path)
    (repo / "figures" / "fig1.yaml").write_text("# edited\n")
    assert provenance.code_version(repo)["dirty"] is True


def test_a_callers_own_outputs_leave_the_tree_clean_and_nothing_else(tmp_path: Path) -> None:
    # the benchmarks rewrite their committed results one after the other: each later benchmark
    # must still see the code it runs as committed, and a change of code must still show
    repo = _repo(tmp_path)
    (repo / "docs" / "benchmarks").mkdir(parents=True)
    (repo / "docs" / "benchmarks" / "engine.json").write_text("{}\n")
    git(repo, "add", ".")
    git(repo, "commit", "-q", "-m", "results")
    (repo / "docs" / "benchmarks" / "engine.json").write_text('{"new": 1}\n')
    outputs = ("data", "docs/benchmarks")
    assert provenance.code_version(repo)["dirty"] is True
    assert provenance.code_version(repo, outputs=outputs)["dirty"] is False
    (repo / "figures" / "fig1.py").write_text("# edited\n")
    assert provenance.code_version(repo, outputs=outputs)["dirty"] is True
