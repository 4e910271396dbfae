"""Provenance: which code and which packages produced a result.

* :func:`code_version` -- the git commit of the working tree and whether it has uncommitted
  changes: a tracked file changed (outputs under ``data/`` do not count) or an untracked file
  in the package or in ``figures/``;
* :func:`package_versions` -- versions of the interpreter and the scientific stack;
* :func:`lock_status` -- whether the installed packages are the versions of the lock file
  (``requirements/lock.txt``): ``"yes"``, ``"no: numpy 2.1.0 != 2.2.0; ..."`` or ``"no lock"``;
(the digest of the code that computed a result is :mod:`pipeline.store.codehash`'s).

Nothing here raises for a missing git or a missing package: provenance is best effort, and an
unknown value is written as ``"unknown"`` / ``"absent"``.
"""

from __future__ import annotations

import functools
import importlib.metadata
import importlib.util
import os
import platform
import re
import subprocess
import tomllib
from pathlib import Path

PROJECT = "granular-multisoliton"
"""Distribution name of this project (see pyproject.toml)."""

PACKAGES = {
    "numpy": "numpy",
    "scipy": "scipy",
    "numba": "numba",
    "xarray": "xarray",
    "netCDF4": "netCDF4",
    "matplotlib": "matplotlib",
    "pydantic": "pydantic",
    "pyyaml": "PyYAML",
}
"""Reported key -> distribution name."""

_GIT_TIMEOUT_S = 10.0

LOCK_FILE = "requirements/lock.txt"
"""The lock file, relative to the repository root (made by ``nox -s lock``)."""

_PIN = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==([^\s;\\]+)", re.MULTILINE)


def _git(repo_root: Path, *args: str) -> str | None:
    """Output of ``git args`` run in ``repo_root``, or None when git is missing or fails.

    ``GIT_OPTIONAL_LOCKS=0`` keeps ``git status`` from rewriting the index, so this never
    competes for ``index.lock`` with someone committing in the same tree.
    """
    env = {**os.environ, "GIT_OPTIONAL_LOCKS": "0", "LC_ALL": "C"}
    try:
        done = subprocess.run(
            ["git", *args],
            cwd=repo_root,
            env=env,
            capture_output=True,
            text=True,
            timeout=_GIT_TIMEOUT_S,
            check=False,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    if done.returncode != 0:
        return None
    return done.stdout


CODE_FOLDERS = ("pipeline", "figures")
"""The folders (relative to the repository root) whose untracked files count as uncommitted
code: the package and the figures (a new figure module or scene the commit does not hold)."""


def code_version(repo_root: Path) -> dict:
    """``{"commit": HEAD sha or "unknown", "dirty": bool}`` for the git tree at ``repo_root``.

    ``dirty`` is True when a tracked file differs from HEAD (staged or not), ignoring anything
    under ``data/``, or when a file under :data:`CODE_FOLDERS` is untracked (and not ignored by
    ``.gitignore``): the commit alone would not reproduce what that code made.  When git cannot
    tell (no git, not a repository) the commit is ``"unknown"`` and ``dirty`` is True: a clean
    state cannot be claimed.  Never raises.
    """
    head = _git(Path(repo_root), "rev-parse", "--verify", "HEAD")
    commit = head.strip() if head else ""
    if not commit:
        return {"commit": "unknown", "dirty": True}
    status = _git(
        Path(repo_root), "status", "--porcelain", "--untracked-files=all", "--", ":(top,exclude)data"
    )
    dirty = True if status is None else any(_uncommitted(line) for line in status.splitlines())
    return {"commit": commit, "dirty": dirty}


def _uncommitted(line: str) -> bool:
    """Whether a line of ``git status --porcelain`` is uncommitted code: a tracked file changed,
    or an untracked one under :data:`CODE_FOLDERS`."""
    if not line.strip():
        return False
    if not line.startswith("??"):
        return True
    path = line[3:].strip().strip('"')
    return path.split("/", 1)[0] in CODE_FOLDERS


@functools.lru_cache(maxsize=8)
def code_version_at_start(repo_root: Path) -> tuple[tuple[str, object], ...]:
    """:func:`code_version` taken once per process (per folder): the code a process runs is the
    code it imported, so the first look is the right record, and it saves a ``git status``
    (~20 ms) for every dataset written."""
    return tuple(code_version(Path(repo_root)).items())


@functools.lru_cache(maxsize=1)
def _package_versions() -> tuple[tuple[str, str], ...]:
    return tuple(_find_versions().items())


def package_versions() -> dict[str, str]:
    """Versions of python and of the packages in :data:`PACKAGES`; ``"absent"`` if not installed.
    Looked up once per process (installed packages do not change under a running pipeline)."""
    return dict(_package_versions())


def _find_versions() -> dict[str, str]:
    out = {"python": platform.python_version()}
    for key, dist in PACKAGES.items():
        try:
            out[key] = importlib.metadata.version(dist)
        except importlib.metadata.PackageNotFoundError:
            out[key] = "absent"
    return out


@functools.lru_cache(maxsize=1)
def project_version() -> str:
    """Version of this project: installed metadata, else pyproject.toml beside the package,
    else ``"unknown"``."""
    try:
        return importlib.metadata.version(PROJECT)
    except importlib.metadata.PackageNotFoundError:
        pass
    pyproject = Path(__file__).resolve().parents[2] / "pyproject.toml"
    try:
        with pyproject.open("rb") as fh:
            return str(tomllib.load(fh)["project"]["version"])
    except (OSError, KeyError, tomllib.TOMLDecodeError):
        return "unknown"


def _normal(name: str) -> str:
    """A distribution name normalised as in PEP 503 (``PyYAML`` -> ``pyyaml``)."""
    return re.sub(r"[-_.]+", "-", name).lower()


def locked_versions(text: str) -> dict[str, str]:
    """``{normalised name: version}`` of the ``name==version`` pins of a lock file's text."""
    return {_normal(name): version for name, version in _PIN.findall(text)}


def compare_with_lock(locked: dict[str, str], installed: dict[str, str | None]) -> str:
    """``"yes"`` when every locked package is installed at its locked version, else
    ``"no: "`` and the differences (``name installed != locked``, ``name absent``)."""
    diffs = []
    for name, version in sorted(locked.items()):
        have = installed.get(name)
        if have is None:
            diffs.append(f"{name} absent")
        elif have != version:
            diffs.append(f"{name} {have} != {version}")
    return "yes" if not diffs else "no: " + "; ".join(diffs)


@functools.lru_cache(maxsize=8)
def lock_status(repo_root: Path) -> str:
    """Whether the installed packages match the lock file under ``repo_root``
    (:data:`LOCK_FILE`): ``"yes"``, ``"no: ..."`` (what differs) or ``"no lock"``.  Taken once
    per process; never raises."""
    try:
        text = (Path(repo_root) / LOCK_FILE).read_text(encoding="utf-8")
    except OSError:
        return "no lock"
    locked = locked_versions(text)
    if not locked:
        return "no lock"
    installed: dict[str, str | None] = {}
    for name in locked:
        try:
            installed[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            installed[name] = None
    return compare_with_lock(locked, installed)
