"""The committed snapshot for readers (docs/snapshot/) and the command that writes it.

What a reader sees on a fresh clone: every image and local link of the pages resolves inside
the snapshot, no machine path, a small total size.  (That its numbers agree with a fresh run is
``paper_checks/test_snapshot.py``.)"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from PIL import Image

from pipeline.cli import main
from pipeline.publish import snapshot as snap
from pipeline.publish.claims import found_claims
from pipeline.publish.report import read_claims
from pipeline.workflow import stages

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
    assert ids == {c.id for c in found_claims(stages.collection(stages.Paths()))}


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
    written = snap.write_snapshot(out, target)
    assert {p.name for p in written} == {*snap.DOCUMENTS, "fig1.png"}
    assert not (target / "old.png").exists(), "a PNG no longer linked is removed"
    with Image.open(target / "fig1.png") as im:
        assert im.mode == "P" and im.size == (600, 400)


def test_write_snapshot_refuses_machine_paths_and_missing_files(tmp_path: Path) -> None:
    machine = "/".join(["", "tmp", "x", "data"])  # written so, the repository names no machine path
    out = _out(tmp_path, page=f"![Fig](fig1.png) from {machine}\n")
    with pytest.raises(snap.SnapshotError, match="names a machine path"):
        snap.write_snapshot(out, tmp_path / "snap")
    (out / "claims.json").unlink()
    with pytest.raises(snap.SnapshotError, match="no claims.json; run `nox -s figures`"):
        snap.write_snapshot(out, tmp_path / "snap")


def test_snapshot_command_says_what_is_missing(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--out", str(tmp_path), "snapshot", "--to", str(tmp_path / "snap")]) == 2
    assert "no index.md" in capsys.readouterr().err
