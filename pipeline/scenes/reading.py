"""Reading a scenario file's text, hardened: only a regular file of at most
:data:`MAX_FILE_BYTES` is read (a named pipe, a device or a huge file is refused before it can
block or fill memory), and only UTF-8 text; a refusal says what the file is, never what it holds."""

from __future__ import annotations

import os
import stat
from pathlib import Path

from pipeline.scenes.issues import ScenarioError

MAX_FILE_BYTES = 1_000_000
"""The largest scenario file read (the paper's largest is ~4 kB)."""


def _file_kind(mode: int) -> str:
    """What a non-regular file is, in words."""
    for test, word in (
        (stat.S_ISDIR, "a directory"),
        (stat.S_ISFIFO, "a named pipe"),
        (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"),
        (stat.S_ISSOCK, "a socket"),
    ):
        if test(mode):
            return word
    return "not a regular file"


class Unreadable(Exception):
    """A file that is not read, and why (``str(exc)``: "it is a directory")."""


def read_source(path: Path) -> str:
    """The text of the file at ``path``.  Only a regular file of at most
    :data:`MAX_FILE_BYTES` is read (checked before opening, so a named pipe cannot block the
    loader, and while reading, for files whose size the system does not know)."""
    try:
        info = os.stat(path)
    except FileNotFoundError:
        raise Unreadable("it does not exist") from None
    except (OSError, ValueError) as exc:  # ValueError: NUL in the path
        raise Unreadable(str(exc)) from None
    if not stat.S_ISREG(info.st_mode):
        raise Unreadable(f"it is {_file_kind(info.st_mode)}")
    if info.st_size > MAX_FILE_BYTES:
        raise Unreadable(f"it has {info.st_size} bytes; a scenario file has at most {MAX_FILE_BYTES}")
    try:
        with open(path, "rb") as fh:
            data = fh.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise Unreadable(exc.strerror or str(exc)) from None
    if len(data) > MAX_FILE_BYTES:
        raise Unreadable(f"it has more than {MAX_FILE_BYTES} bytes, the most a scenario file may have")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise Unreadable(f"it is not UTF-8 text (byte {exc.start})") from None


def read_text(path: Path, file: str) -> str:
    """The text of the scenario file at ``path`` (named ``file`` in messages)."""
    try:
        return read_source(path)
    except Unreadable as exc:
        raise ScenarioError.single(file, "", file, f"must be a readable UTF-8 file; {exc}", None) from None
