"""The repository as a stranger clones it: no tracked file names a folder of one machine."""

from __future__ import annotations

import re
import subprocess

import pytest

from pipeline.workflow.paths import REPO

MACHINE_PATH = re.compile(rb"(?<![\w.~])/(?:home|root|work|Users)/")
"""An absolute path under a home, root's home or a work folder: it exists on one machine only.
``/tmp/`` is left out: it is every Unix machine's, and the docs use it in examples."""


def _tracked_files() -> list[str]:
    try:
        done = subprocess.run(
            ["git", "ls-files", "-z"], cwd=REPO, capture_output=True, timeout=30, check=False
        )
    except (OSError, subprocess.SubprocessError) as exc:
        pytest.skip(f"git cannot list the tracked files here ({exc}): not a git checkout")
    if done.returncode != 0:
        pytest.skip("not a git checkout (git ls-files failed): nothing is tracked to check")
    return [name for name in done.stdout.decode("utf-8", "surrogateescape").split("\0") if name]


def machine_paths(data: bytes) -> list[str]:
    """The machine paths ``data`` names (binary files are not read: their bytes are not paths)."""
    if b"\0" in data[:8192]:
        return []
    return [m.group(0).decode() for m in MACHINE_PATH.finditer(data)]


def _p(*parts: str) -> str:
    """A path written in pieces, so that this file names no machine path itself."""
    return "/".join(("", *parts))


def test_the_pattern_finds_machine_paths_and_nothing_else():
    assert machine_paths(f"open('{_p('home', 'me', 'x')}')".encode()) == [_p("home", "")]
    text = f"x = '{_p('work', 'shared', 'paper')}'\n{_p('Users', 'a', 'b')} {_p('root', '.cache')}"
    assert machine_paths(text.encode()) == [_p("work", ""), _p("Users", ""), _p("root", "")]
    relative = f"https://github.com{_p('Users', 'x')} .{_p('work', '')} ~{_p('work', '')} {_p('tmp', 'x')} data{_p('home', '')}"
    assert machine_paths(relative.encode()) == []
    assert machine_paths(b"\0\1" + _p("home", "x", "").encode()) == []


def test_no_tracked_file_names_a_machine_path():
    found = {}
    for name in _tracked_files():
        path = REPO / name
        if path.is_file() and (hits := machine_paths(path.read_bytes())):
            found[name] = hits
    assert not found, (
        f"tracked files name paths of one machine (use paths relative to the repository): {found}"
    )
