"""The committed snapshot for readers (docs/snapshot/) and the command that writes it.

What a reader sees on a fresh clone: every image and local link of the pages resolves inside
the snapshot, no machine path, a small total size.  (That its numbers agree with a fresh run is
``paper_checks/test_snapshot.py``.)"""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import pytest
from git_repo import git
from PIL import Image

from pipeline import cli
from pipeline.cli import main
from pipeline.publish import report
from pipeline.publish import snapshot as snap
from pipeline.publish.claims import found_claims
from pipeline.publish.claims_record import read_claims
from pipeline.workflow import targets
from pipeline.workflow.paths import Paths

DOCS = [p for p in sorted(snap.SNAPSHOT.iterdir()) if p.suffix in (".md", ".html", ".json")]
_LINK = re.compile(r"""(?:\]\(|href=")([^)"#\s]+)(?:#[^)"]*)?[)"]""")


def test_every_linked_file_is_in_the_snapshot() -> None:
    for doc in DOCS:
        text = doc.read_text(encoding="utf-8")
        for link in _LINK.findall(text):
            if re.match(r"[a-z]+:", link):
                continue
            assert (doc.parent / link).is_file(), f"{doc.name} links {link}, which is not in docs/snapshot/"
    for page in ("index.md", "index.html"):
        images = snap.linked_images((snap.SNAPSHOT / page).read_text(encoding="utf-8"))
        assert len(images) >= 7, f"{page}: {images}"
        for image in images:
            with Image.open(snap.SNAPSHOT / image) as im:
                assert im.width > 400, image


def test_no_machine_paths_and_small() -> None:
    for doc in DOCS:
        found = snap.machine_paths(doc.read_text(encoding="utf-8"))
        assert not found, f"{doc.name} names {found}"
    size = snap.size_bytes(snap.SNAPSHOT)
    assert size < 2_000_000, f"docs/snapshot/ is {size / 1e6:.2f} MB"


def test_the_snapshot_lists_every_claim() -> None:
    ids = {c["id"] for c in read_claims(snap.SNAPSHOT / "claims.json")}
    assert ids == {c.id for c in found_claims(targets.collection(Paths()))}


def _out(tmp_path: Path, page: str = "![Fig](fig1.png)\n") -> Path:
    out = tmp_path / "out"
    out.mkdir()
    Image.new("RGB", (600, 400), (250, 120, 10)).save(out / "fig1.png")
    for name in snap.DOCUMENTS:
        (out / name).write_text(page if name.startswith("index") else "text\n", encoding="utf-8")
    (out / "claims.json").write_text(json.dumps({"claims": []}), encoding="utf-8")
    return out


def test_write_snapshot_copies_and_compacts(tmp_path: Path) -> None:
    out, target = _out(tmp_path), tmp_path / "snap"
    target.mkdir()
    (target / "old.png").write_bytes(b"stale")
    written = snap.write_snapshot(out, target, repo=None)
    assert {p.name for p in written} == {*snap.DOCUMENTS, "fig1.png"}
    assert not (target / "old.png").exists(), "a PNG no longer linked is removed"
    with Image.open(target / "fig1.png") as im:
        assert im.mode == "P" and im.size == (600, 400)


def test_write_snapshot_refuses_machine_paths_and_missing_files(tmp_path: Path) -> None:
    machine = "/".join(["", "tmp", "x", "data"])  # written so, the repository names no machine path
    out = _out(tmp_path, page=f"![Fig](fig1.png) from {machine}\n")
    with pytest.raises(snap.SnapshotError, match="names a machine path"):
        snap.write_snapshot(out, tmp_path / "snap", repo=None)
    (out / "claims.json").unlink()
    with pytest.raises(snap.SnapshotError, match="no claims.json; run `nox -s figures`"):
        snap.write_snapshot(out, tmp_path / "snap", repo=None)


def test_snapshot_command_says_what_is_missing(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--out", str(tmp_path), "snapshot", "--to", str(tmp_path / "snap")]) == 2
    assert "no index.md" in capsys.readouterr().err


@pytest.fixture
def repo(tmp_path: Path) -> Path:
    """A committed repository with a package file, a figure and an ignored output folder."""
    if shutil.which("git") is None:
        pytest.skip("git is not installed: the check asks git whether the tree is a commit")
    root = tmp_path / "repo"
    for name, text in {
        "pipeline/core.py": "x = 1\n",
        "figures/fig1.yaml": "a: 1\n",
        ".gitignore": "figures/out/\ndata/**/*.nc\n",
        "README.md": "r\n",
    }.items():
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        (root / name).write_text(text, encoding="utf-8")
    git(root, "init", "-q")
    git(root, "add", "-A")
    git(root, "commit", "-q", "-m", "start")
    return root


def test_snapshot_is_refused_unless_the_tree_is_a_commit(repo: Path, tmp_path: Path) -> None:
    out, target = _out(tmp_path), repo / "docs" / "snapshot"
    (repo / "figures" / "out").mkdir()
    (repo / "figures" / "out" / "fig1.png").write_bytes(b"ignored output")
    (repo / "data" / "raw").mkdir(parents=True)
    (repo / "data" / "raw" / "x.txt").write_text("outputs do not count", encoding="utf-8")
    assert snap.write_snapshot(out, target, repo=repo), "a committed tree (outputs aside) makes a snapshot"
    (target / "index.md").write_text("an older snapshot, being replaced", encoding="utf-8")
    snap.write_snapshot(out, target, repo=repo)  # the snapshot folder itself does not count
    for change, expected in (
        (lambda: (repo / "pipeline" / "core.py").write_text("x = 2\n"), "M pipeline/core.py"),
        (lambda: (repo / "README.md").write_text("changed\n"), "M README.md"),
        (lambda: (repo / "figures" / "fig9.py").write_text("new\n"), "?? figures/fig9.py"),
        (lambda: (repo / "pipeline" / "new.py").write_text("new\n"), "?? pipeline/new.py"),
    ):
        change()
        with pytest.raises(snap.SnapshotError, match="uncommitted changes or untracked files") as err:
            snap.write_snapshot(out, target, repo=repo)
        assert expected in str(err.value) and "commit" in str(err.value)
        git(repo, "checkout", "-q", "--", ".")
        git(repo, "clean", "-q", "-f", "pipeline", "figures")
    (repo / "notes.txt").write_text("an untracked file outside the package and figures/\n")
    snap.write_snapshot(out, target, repo=repo)


def test_snapshot_is_refused_from_a_report_of_a_changed_tree(repo: Path, tmp_path: Path) -> None:
    out = _out(tmp_path)
    (out / report.REPORT_NAME).write_text(f"code commit `abc` {report.UNCOMMITTED}.\n", encoding="utf-8")
    with pytest.raises(snap.SnapshotError, match="report was written from a tree with uncommitted"):
        snap.write_snapshot(out, tmp_path / "snap", repo=repo)


def test_snapshot_is_refused_outside_a_git_checkout(tmp_path: Path) -> None:
    (tmp_path / "plain").mkdir()
    with pytest.raises(snap.SnapshotError, match="not a repository"):
        snap.write_snapshot(_out(tmp_path), tmp_path / "snap", repo=tmp_path / "plain")


def test_snapshot_command_refuses_a_changed_tree_with_exit_2(
    repo: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    out = _out(tmp_path)
    (repo / "pipeline" / "core.py").write_text("x = 2\n")
    monkeypatch.setattr(cli, "REPO", repo)
    assert main(["--out", str(out), "snapshot", "--to", str(tmp_path / "snap")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: the tree has uncommitted changes") and "M pipeline/core.py" in err
    assert not (tmp_path / "snap").exists(), "nothing written"
