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


def code_version(repo_root: Path, outputs: tuple[str, ...] = ("data",)) -> dict:
    """``{"commit": HEAD sha or "unknown", "dirty": bool}`` for the git tree at ``repo_root``.

    ``dirty`` is True when a tracked file differs from HEAD (staged or not), ignoring anything
    under ``outputs`` (paths from the root: what the caller itself writes; default ``data/``), or when a file under :data:`CODE_FOLDERS` is untracked (and not ignored by
    ``.gitignore``): the commit alone would not reproduce what that code made.  When git cannot
    tell (no git, not a repository) the commit is ``"unknown"`` and ``dirty`` is True: a clean
    state cannot be claimed.  Never raises.
    """
    head = _git(Path(repo_root), "rev-parse", "--verify", "HEAD")
    commit = head.strip() if head else ""
    if not commit:
        return {"commit": "unknown", "dirty": True}
    status = _git(
        Path(repo_root),
        "status",
        "--porcelain",
        "--untracked-files=all",
        "--",
        *(f":(top,exclude){p}" for p in outputs),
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
        version = installed_version(dist)
        out[key] = "absent" if version is None else version
    return out


def installed_version(dist: str) -> str | None:
    """``importlib.metadata.version(dist)``, None where it is not installed: the distribution
    found as ``version`` finds it, its ``Version`` read from the head of its metadata file
    without the e-mail parser ``version`` runs over the whole file (~3x faster: a process
    that writes a dataset looks up the ~60 packages of the lock)."""
    try:
        found = importlib.metadata.distribution(dist)
    except importlib.metadata.PackageNotFoundError:
        return None
    text = found.read_text("METADATA") or found.read_text("PKG-INFO") or ""
    for line in text.splitlines():
        if not line:  # the end of the headers
            break
        key, sep, value = line.partition(":")
        if sep and key.strip().lower() == "version":
            return value.strip()
    return found.version  # no Version header where looked: the full parse says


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
    return compare_with_lock(locked, {name: installed_version(name) for name in locked})


# --------------------------------------------------------------------------- the machine

MACHINE_ATTRS = ("machine_cpu", "numpy_simd", "numba_target", "blas_kernel")
"""Dataset attributes naming the machine a result was computed on (:func:`machine`): which CPU,
and which SIMD code paths numpy, numba and the BLAS took on it.  They record, they do not key:
no cache key reads them, and comparisons of two runs leave them out."""


@functools.lru_cache(maxsize=1)
def _machine() -> tuple[tuple[str, str], ...]:
    return (
        ("machine_cpu", cpu_model()),
        ("numpy_simd", numpy_simd()),
        ("numba_target", numba_target()),
        ("blas_kernel", blas_kernel()),
    )


def machine() -> dict[str, str]:
    """``{attribute: text}`` for :data:`MACHINE_ATTRS`, taken once per process (~0.1 s, most of it
    asking LLVM for the host CPU).  Never raises: what cannot be found is ``"unknown"``."""
    return dict(_machine())


def cpu_model() -> str:
    """The CPU's model name and the machine's architecture, e.g. ``"AMD EPYC (x86_64)"``."""
    name = ""
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as fh:
            for line in fh:
                key, _, value = line.partition(":")
                if key.strip() in ("model name", "Model", "cpu model", "Processor"):
                    name = value.strip()
                    break
    except OSError:
        pass
    if not name and platform.system() == "Darwin":
        name = _sysctl("machdep.cpu.brand_string")
    name = name or platform.processor() or "unknown"
    return f"{name} ({platform.machine() or 'unknown'})"


def _sysctl(key: str) -> str:
    try:
        done = subprocess.run(
            ["sysctl", "-n", key], capture_output=True, text=True, timeout=_GIT_TIMEOUT_S, check=False
        )
    except (OSError, subprocess.SubprocessError):
        return ""
    return done.stdout.strip() if done.returncode == 0 else ""


def numpy_simd() -> str:
    """numpy's SIMD code paths on this CPU: its compiled-in baseline and the dispatch targets
    it runs here (those the CPU has and ``NPY_DISABLE_CPU_FEATURES`` leaves on), e.g.
    ``"baseline X86_V2, dispatched X86_V3"``."""
    try:
        from numpy._core import _multiarray_umath as umath
    except ImportError:
        return "unknown"
    baseline = list(getattr(umath, "__cpu_baseline__", []))
    running = dispatched_features()
    return f"baseline {' '.join(baseline) or 'none'}, dispatched {' '.join(running) or 'none'}"


def dispatched_features() -> list[str]:
    """numpy's dispatch targets that run on this CPU now (in numpy's order, lowest first)."""
    try:
        from numpy._core import _multiarray_umath as umath
    except ImportError:
        return []
    have = getattr(umath, "__cpu_features__", {})
    return [f for f in getattr(umath, "__cpu_dispatch__", []) if have.get(f)]


def numba_target() -> str:
    """The CPU numba compiles for and the features it enables, e.g. ``"znver3 +avx,+avx2,..."``;
    ``NUMBA_CPU_NAME`` / ``NUMBA_CPU_FEATURES`` as numba reads them (``generic``: no features).
    Asks LLVM (llvmlite, ~0.05 s) without importing numba."""
    name = os.environ.get("NUMBA_CPU_NAME") or None
    features = os.environ.get("NUMBA_CPU_FEATURES")
    if features is None and str(name).lower() == "generic":
        features = ""
    try:
        import llvmlite.binding as ll

        name = name or ll.get_host_cpu_name()
        if features is None:
            features = ",".join(sorted(f"+{k}" for k, on in ll.get_host_cpu_features().items() if on))
    except (ImportError, RuntimeError):
        name = name or "unknown"
        features = "unknown" if features is None else features
    return f"{name} {features or '(no features)'}"


_CORENAME = ("scipy_openblas_get_corename64_", "scipy_openblas_get_corename", "openblas_get_corename")


def blas_kernel() -> str:
    """The OpenBLAS kernel numpy's and scipy's bundled OpenBLAS chose for this CPU (they honour
    ``OPENBLAS_CORETYPE``), e.g. ``"numpy Haswell, scipy Haswell"``; a package whose BLAS is not a
    bundled OpenBLAS (Accelerate, MKL, a system library) is ``"other"``."""
    parts = []
    for package in ("numpy", "scipy"):
        spec = importlib.util.find_spec(package)
        if spec is None or not spec.submodule_search_locations:
            continue
        parts.append(f"{package} {_openblas_corename(Path(next(iter(spec.submodule_search_locations))))}")
    return ", ".join(parts) or "unknown"


def _openblas_corename(package_dir: Path) -> str:
    """The kernel of the OpenBLAS bundled beside ``package_dir`` (wheels put it in
    ``<name>.libs/`` on Linux and Windows, ``<name>/.dylibs/`` on macOS)."""
    import ctypes

    folders = (package_dir.parent / f"{package_dir.name}.libs", package_dir / ".dylibs")
    for lib in sorted(p for d in folders if d.is_dir() for p in d.iterdir() if "openblas" in p.name):
        try:
            handle = ctypes.CDLL(str(lib))
        except OSError:
            continue
        for symbol in _CORENAME:
            fn = getattr(handle, symbol, None)
            if fn is not None:
                fn.restype = ctypes.c_char_p
                return (fn() or b"unknown").decode("ascii", "replace").strip()
    return "other"


def uncommitted_files(
    repo_root: Path, untracked_in: tuple[str, ...], ignore: tuple[str, ...] = ()
) -> list[str] | None:
    """What keeps the tree at ``repo_root`` from being a commit: tracked files that differ from
    HEAD (staged or not) and untracked, not ignored files under the folders ``untracked_in``, as
    ``git status --porcelain`` lines; ``ignore``: folders (relative to the root) left out of
    both.  None when git cannot tell (no git, not a repository)."""
    root = Path(repo_root)
    if _git(root, "rev-parse", "--verify", "HEAD") is None:
        return None
    skip = [f":(top,exclude){folder}" for folder in ignore]
    changed = _git(root, "status", "--porcelain", "--untracked-files=no", "--", ":(top)", *skip)
    untracked = (
        _git(
            root,
            "status",
            "--porcelain",
            "--untracked-files=all",
            "--",
            *(f":(top){f}" for f in untracked_in),
            *skip,
        )
        if untracked_in
        else ""
    )
    if changed is None or untracked is None:
        return None
    lines = changed.splitlines() + [line for line in untracked.splitlines() if line.startswith("??")]
    return list(dict.fromkeys(line for line in lines if line.strip()))
