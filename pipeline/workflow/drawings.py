"""A figure's drawing and what it was drawn from: the record ``figures/out/.<figure>.drawn.json``
keeps the drawing's key, each drawn file's size and SHA-256, and the derived dataset's key,
content digest and file state; so a figure is done (:func:`figure_done`) without reading its
files again unless one of them changed."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import TYPE_CHECKING

from pipeline.store import netcdf as store
from pipeline.workflow.cache_keys import derived_key, derived_path, drawing_key
from pipeline.workflow.figures import Figure
from pipeline.workflow.paths import Paths

if TYPE_CHECKING:  # annotations only: xarray is imported where a Dataset is made
    import xarray as xr


def record_path(figure: Figure, paths: Paths) -> Path:
    """Where the record of the figure's drawing is: ``<out>/.<figure>.drawn.json``."""
    return paths.out / f".{figure.name}.drawn.json"


_SIGNATURES = {".png": (b"\x89PNG\r\n\x1a\n", b"IEND\xaeB`\x82"), ".pdf": (b"%PDF-", b"%%EOF")}
"""How a complete file of each drawn format starts and ends."""


def file_stamp(path: Path) -> dict[str, object]:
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


def drawing(figure: Figure, paths: Paths, derived: str | None = None) -> tuple[list[Path], dict] | None:
    """The figure's files and their record when they were drawn from the current derived key
    (``derived``, when the caller has it) and code and are intact (size, format signature and
    SHA-256 as recorded when drawn), else None."""
    try:
        saved = json.loads(record_path(figure, paths).read_text())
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
    drawn = drawing(figure, paths)
    return None if drawn is None else drawn[0]


def figure_done(figure: Figure, paths: Paths) -> list[Path] | None:
    """The figure's files when the figure is done: its derived dataset is stored, intact and of
    its key, and its drawing is up to date (:func:`up_to_date_drawing`) and was drawn from that
    very dataset (:func:`drawn_from_stored`); else None.  Says nothing."""
    key = derived_key(figure)
    drawn = drawing(figure, paths, key)
    return drawn[0] if drawn is not None and drawn_from_stored(figure, paths, drawn[1], key) else None


def _file_state(path: Path) -> list[int] | None:
    """What tells a file unchanged without reading it (as git's index and DVC's cache do): size,
    modification and change times (ns) and inode; None when it is not there.  Any write,
    ``touch`` or copy over it changes the change time, which no user can set."""
    try:
        st = path.stat()
    except OSError:
        return None
    return [st.st_size, st.st_mtime_ns, st.st_ctime_ns, st.st_ino]


def derived_stamp(path: Path, ds: xr.Dataset) -> dict[str, object]:
    """What a drawing's record keeps of the derived dataset it was drawn from, just read whole
    or written (``ds``, as stored at ``path``): its key, content digest and file state."""
    return {
        "key": ds.attrs.get(store.KEY_ATTR),
        "sha256": ds.attrs.get(store.SHA_ATTR),
        "state": _file_state(path),
    }


def drawn_from_stored(figure: Figure, paths: Paths, record: dict, key: str) -> bool:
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


def last_seconds(figure: Figure, paths: Paths) -> float:
    """How long making ``figure`` took the last time it was made (what was computed then: its
    runs, analysis and drawing, or less of them when cached), from its drawn record; infinity
    when it is not known."""
    try:
        return float(json.loads(record_path(figure, paths).read_text())["seconds"])
    except (OSError, ValueError, KeyError, TypeError):
        return float("inf")
