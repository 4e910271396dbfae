"""The committed snapshot for readers: the figure page, the replication report, the claims and a
compact PNG of every figure, copied from a run's output folder into a folder of the repository
(``docs/snapshot/``) where a hosting site shows them without running anything.

The PNGs are re-encoded with a 256-colour palette (Pillow, matplotlib's own dependency), which
keeps the whole snapshot near 1 MB.  A snapshot is refused when a page names a machine path
(``/tmp``, ``/home``, ``/root``, ``/work`` or the repository's own folder): its links are
relative.  A snapshot is made from a commit: it is refused while the repository has
uncommitted changes to tracked files or untracked files in the package or ``figures/`` (outputs
under ``data/`` and the snapshot folder itself do not count), or when the report says it was
written from such a tree; commit first, then regenerate (``nox -s snapshot``).  ``claims.json`` in it is what ``paper_checks/test_snapshot.py`` compares with a fresh
evaluation.

Command line: ``python -m pipeline --out OUT snapshot [--to docs/snapshot]`` (``nox -s snapshot``);
exit status 2 when refused, with what to do.
"""

from __future__ import annotations

import re
from pathlib import Path

from PIL import Image

from pipeline.publish.claims_record import CLAIMS_NAME
from pipeline.publish.page import HTML_PAGE_NAME, PAGE_NAME
from pipeline.publish.report import HTML_REPORT_NAME, REPORT_NAME, UNCOMMITTED
from pipeline.store import atomic, provenance
from pipeline.workflow.paths import REPO

SNAPSHOT = REPO / "docs" / "snapshot"
DOCUMENTS = (PAGE_NAME, HTML_PAGE_NAME, REPORT_NAME, HTML_REPORT_NAME, CLAIMS_NAME)
_IMAGE = re.compile(r"""(?:\]\(|src=")([A-Za-z0-9_.-]+\.png)[)"]""")
_MACHINE = re.compile(r"(?<![\w.])/(?:tmp|home|root|work|Users)/")


class SnapshotError(Exception):
    """The run's output folder cannot make a snapshot (a file missing, a machine path, a tree
    that is not a commit)."""


UNTRACKED_CHECKED = ("pipeline", "figures")
"""Folders where an untracked file refuses a snapshot: code or a figure a run may have used that
no commit holds (``figures/out/`` is ignored by git, so never counts)."""


def refuse_uncommitted(repo: Path, target: Path, report_text: str = "") -> None:
    """Raise :class:`SnapshotError` unless the tree at ``repo`` is a commit (see the module
    docstring); ``target`` (the snapshot folder) and ``data/`` are left out."""
    repo = Path(repo).resolve()
    ignore = ["data"]
    if Path(target).resolve().is_relative_to(repo):
        ignore.append(Path(target).resolve().relative_to(repo).as_posix())
    found = provenance.uncommitted_files(repo, UNTRACKED_CHECKED, tuple(ignore))
    if found is None:
        raise SnapshotError(
            f"{repo}: git cannot say whether the tree is a commit (no git, or not a repository); "
            "a snapshot is made from a commit: run it in a git checkout"
        )
    if found:
        shown = "; ".join(line.strip() for line in found[:5]) + (
            f"; and {len(found) - 5} more" if len(found) > 5 else ""
        )
        raise SnapshotError(
            f"the tree has uncommitted changes or untracked files ({shown}); a snapshot is made from "
            "a commit: commit (or remove) them, then regenerate with `nox -s snapshot`"
        )
    if UNCOMMITTED in report_text:
        raise SnapshotError(
            f"the report was written from a tree with uncommitted changes (its header says "
            f"{UNCOMMITTED!r}); regenerate it from this commit with `nox -s snapshot`"
        )


def machine_paths(text: str, repo: Path = REPO) -> list[str]:
    """Absolute paths of a machine named in ``text`` (the repository's folder included)."""
    found = [m.group(0) for m in _MACHINE.finditer(text)]
    return found + ([str(repo)] if str(repo) in text else [])


def linked_images(text: str) -> list[str]:
    """The PNG file names a page links (Markdown ``](x.png)`` or HTML ``src="x.png"``)."""
    return list(dict.fromkeys(_IMAGE.findall(text)))


def compact_png(source: Path, target: Path, colours: int = 256) -> Path:
    """``source`` re-encoded as a palette PNG of ``colours`` colours, written atomically."""
    with Image.open(source) as im:
        small = im.convert("RGB").quantize(colors=colours, method=Image.Quantize.MEDIANCUT)
    return atomic.write_with(target, lambda tmp: small.save(tmp, format="PNG", optimize=True))


def write_snapshot(out: Path, target: Path = SNAPSHOT, repo: Path | None = REPO) -> list[Path]:
    """Copy the page, the report and ``claims.json`` from ``out`` into ``target`` with a compact
    copy of every PNG they link; remove PNGs of ``target`` no longer linked.  Returns the files
    written.  Raises :class:`SnapshotError` naming what is missing, which machine path a
    document names, or what keeps the tree at ``repo`` from being a commit (None: not checked)."""
    out, target = Path(out), Path(target)
    missing = [name for name in DOCUMENTS if not (out / name).is_file()]
    if missing:
        raise SnapshotError(
            f"{out}: no {', '.join(missing)}; run `nox -s figures` (or `python -m pipeline figure`, "
            "`report` and `gallery`) first"
        )
    texts = {name: (out / name).read_text(encoding="utf-8") for name in DOCUMENTS}
    for name, text in texts.items():
        found = machine_paths(text)
        if found:
            raise SnapshotError(f"{out / name} names a machine path ({found[0]}); a snapshot must not")
    if repo is not None:
        refuse_uncommitted(repo, target, texts[REPORT_NAME])
    images = list(dict.fromkeys(i for t in texts.values() for i in linked_images(t)))
    absent = [i for i in images if not (out / i).is_file()]
    if absent:
        raise SnapshotError(f"{out}: linked images not drawn: {', '.join(absent)}")
    target.mkdir(parents=True, exist_ok=True)
    written = [atomic.write_text(target / name, text) for name, text in texts.items()]
    written += [compact_png(out / i, target / i) for i in images]
    for stale in target.glob("*.png"):
        if stale.name not in images:
            stale.unlink()
    return written


RESULTS_BEGIN = (
    "<!-- results: made from docs/snapshot/claims.json by `python -m pipeline snapshot`; do not edit -->"
)
RESULTS_END = "<!-- end of results -->"
_STATUS_WORDS = (
    ("pass", "holds", "hold"),
    ("differs", "differs from the paper (documented)", "differ from the paper (documented)"),
    ("fail", "FAILS", "FAIL"),
    ("not evaluated", "not evaluated", "not evaluated"),
)


def results_table(claims: dict) -> str:
    """The README's table of results: per figure of ``claims.json``, how many of its claims
    hold, differ from the paper as documented, or fail (the ids of the ones that do not hold)."""
    by_figure: dict[str, list[dict]] = {}
    for c in claims.get("claims", []):
        by_figure.setdefault(str(c.get("figure", "")), []).append(c)
    lines = ["| figure | claims | result |", "|---|---:|---|"]
    for figure, items in by_figure.items():
        parts = []
        for status, one, many in _STATUS_WORDS:
            ids = [str(c["id"]) for c in items if c.get("status") == status]
            words = one if len(ids) == 1 else many
            if ids:
                named = "" if status == "pass" else ": " + ", ".join(f"`{i}`" for i in ids)
                parts.append(f"{len(ids)} {words}{named}")
        name = "every run" if figure == "all" else figure
        lines.append(f"| {name} | {len(items)} | {'; '.join(parts)} |")
    return "\n".join(lines)


def with_results(readme: str, claims: dict) -> str:
    """``readme`` with its results block (between :data:`RESULTS_BEGIN` and :data:`RESULTS_END`)
    made from ``claims``; unchanged when it has no such block."""
    begin, end = readme.find(RESULTS_BEGIN), readme.find(RESULTS_END)
    if begin < 0 or end < begin:
        return readme
    return readme[: begin + len(RESULTS_BEGIN)] + "\n" + results_table(claims) + "\n" + readme[end:]


def update_readme(readme: Path, snapshot: Path = SNAPSHOT) -> bool:
    """Rewrite ``readme``'s results block from ``snapshot``'s ``claims.json`` (atomically);
    whether it changed."""
    import json

    text = readme.read_text(encoding="utf-8")
    new = with_results(text, json.loads((snapshot / CLAIMS_NAME).read_text(encoding="utf-8")))
    if new != text:
        atomic.write_text(readme, new)
    return new != text


def size_bytes(folder: Path) -> int:
    """Total size of the files in ``folder`` (not recursive)."""
    return sum(p.stat().st_size for p in Path(folder).iterdir() if p.is_file())
