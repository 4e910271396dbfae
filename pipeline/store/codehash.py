"""Which code computed a result, found by reading the source, and a digest of it.

A cache key is its inputs plus a digest of the code that computed it.  That code is found, not
listed:

* :func:`module_closure` -- a package module and every ``pipeline`` module it imports, at any
  depth and anywhere in the file (imports inside functions count);
* :func:`definition_closure` -- in one file (a figure module), the top-level definitions that
  some root names (``analyse``, ``VARIABLES``) reach through the names they use, and the
  modules those definitions import.  Editing a figure's drawing therefore leaves the key of its
  analysis alone.

Package ``__init__`` files are re-export surfaces: a module's closure does not include them (code
that computes lives in named modules).  Third-party packages enter no key; their versions are in
every dataset's provenance.  Only the standard library is used: the source is parsed with
:mod:`ast`, never imported.
"""

from __future__ import annotations

import ast
import functools
import hashlib
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

PACKAGE = "pipeline"
PACKAGE_DIR = Path(__file__).resolve().parents[1]
"""The ``pipeline`` package folder these functions read."""


def module_path(name: str, package_dir: Path = PACKAGE_DIR) -> Path | None:
    """Source file of ``pipeline.a.b`` (``a/b.py`` or ``a/b/__init__.py``), None if there is none."""
    parts = name.split(".")
    if parts[0] != PACKAGE:
        return None
    base = package_dir.joinpath(*parts[1:])
    for candidate in (base.with_suffix(".py"), base / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


def _is_package(name: str, package_dir: Path) -> bool:
    path = module_path(name, package_dir)
    return path is not None and path.name == "__init__.py"


def imports_of(tree: ast.AST, package_dir: Path = PACKAGE_DIR) -> set[str]:
    """Every ``pipeline`` module an AST imports, anywhere in it.  ``from pipeline.x import y``
    names module ``pipeline.x.y`` when that is a module, else ``pipeline.x``.  Packages (their
    ``__init__``) are not returned; ``import pipeline.a.b`` gives ``pipeline.a.b``."""
    found: set[str] = set()
    for node in _statements([tree]):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.split(".")[0] == PACKAGE)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            if node.module.split(".")[0] != PACKAGE:
                continue
            for alias in node.names:
                sub = f"{node.module}.{alias.name}"
                found.add(sub if module_path(sub, package_dir) is not None else node.module)
    return {m for m in found if module_path(m, package_dir) is not None and not _is_package(m, package_dir)}


_BLOCKS = ("body", "orelse", "finalbody", "handlers", "cases")
"""The fields of a node that hold statements (an except clause's and a match case's own
``body`` included)."""


def _statements(nodes: list[ast.AST]) -> Iterator[ast.AST]:
    """``nodes`` and every statement inside them, at any depth.  An import is a statement, and
    statements nest only in these blocks, never in an expression, so this finds every import
    :func:`ast.walk` finds while visiting a tenth of its nodes (a process's first engine key
    parses and reads ~18 files)."""
    for node in nodes:
        yield node
        for field in _BLOCKS:
            inner = getattr(node, field, None)
            if isinstance(inner, list):
                yield from _statements(inner)


def _parse(path: Path) -> ast.Module:
    return ast.parse(path.read_bytes(), filename=str(path))


@functools.lru_cache(maxsize=1024)
def _file_imports(path: Path, package_dir: Path, mtime_ns: int, size: int) -> frozenset[str]:
    """:func:`imports_of` a file, parsed once per version of it (path, mtime, size)."""
    return frozenset(imports_of(_parse(path), package_dir))


def file_imports(path: Path, package_dir: Path = PACKAGE_DIR) -> frozenset[str]:
    """The package modules a source file imports, anywhere in it."""
    st = path.stat()
    return _file_imports(path, package_dir, st.st_mtime_ns, st.st_size)


def module_closure(names: Iterable[str], package_dir: Path = PACKAGE_DIR) -> list[str]:
    """``names`` and every ``pipeline`` module they import, transitively, sorted.  A package name
    stands for every module in it."""
    todo: list[str] = []
    for name in names:
        path = module_path(name, package_dir)
        if path is None:
            raise ModuleNotFoundError(f"no module {name!r} under {package_dir}")
        if path.name == "__init__.py":
            todo += [
                f"{name}.{p.relative_to(path.parent).with_suffix('').as_posix().replace('/', '.')}"
                for p in sorted(path.parent.rglob("*.py"))
                if p.name != "__init__.py"
            ]
        else:
            todo.append(name)
    seen: set[str] = set()
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        path = module_path(name, package_dir)
        assert path is not None
        todo += sorted(file_imports(path, package_dir) - seen)
    return sorted(seen)


@dataclass(frozen=True)
class Closure:
    """What a set of root names in one file reaches: the source of its top-level statements
    (in file order) and the package modules they import (with their own closure), plus the
    sibling modules of a figure folder that relative imports reach (whole files)."""

    segments: tuple[str, ...]
    modules: tuple[str, ...]
    local_files: tuple[Path, ...]


def _bound_names(stmt: ast.stmt) -> set[str]:
    if isinstance(stmt, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
        return {stmt.name}
    if isinstance(stmt, (ast.Import, ast.ImportFrom)):
        return {(a.asname or a.name).split(".")[0] for a in stmt.names}
    names: set[str] = set()
    targets = stmt.targets if isinstance(stmt, ast.Assign) else [getattr(stmt, "target", None)]
    for t in targets:
        if t is not None:
            names |= {n.id for n in ast.walk(t) if isinstance(n, ast.Name)}
    return names


def _used_names(stmt: ast.stmt) -> set[str]:
    return {n.id for n in ast.walk(stmt) if isinstance(n, ast.Name)}


def _first_line(stmt: ast.stmt) -> int:
    """First line of a top-level statement, its decorators included."""
    decorators = getattr(stmt, "decorator_list", [])
    return min([stmt.lineno, *(d.lineno for d in decorators)])


def _local_imports(tree: ast.AST, folder: Path) -> set[Path]:
    """Files of a figure folder reached by relative imports (``from .analysis import x``)."""
    out: set[Path] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level == 1:
            names = [node.module] if node.module else [a.name for a in node.names]
            for n in names:
                p = folder.joinpath(*n.split(".")).with_suffix(".py")
                if p.is_file():
                    out.add(p)
    return out


def definition_closure(path: Path, roots: Sequence[str], package_dir: Path = PACKAGE_DIR) -> Closure:
    """The top-level definitions of ``path`` that ``roots`` reach through the names they use.
    Raises ``NameError`` for a root the file does not define at top level."""
    tree = _parse(path)
    source = path.read_text(encoding="utf-8")
    stmts = [s for s in tree.body if not (isinstance(s, ast.ImportFrom) and s.module == "__future__")]
    binders: dict[str, list[int]] = {}
    for i, s in enumerate(stmts):
        for name in _bound_names(s):
            binders.setdefault(name, []).append(i)
    missing = [r for r in roots if r not in binders]
    if missing:
        raise NameError(f"{path.name} defines no {', '.join(missing)} at top level")
    reached: set[int] = set()
    todo = [i for r in roots for i in binders[r]]
    while todo:
        i = todo.pop()
        if i in reached:
            continue
        reached.add(i)
        for name in _used_names(stmts[i]):
            todo += [j for j in binders.get(name, []) if j not in reached]
    chosen = [stmts[i] for i in sorted(reached)]
    modules: set[str] = set()
    local: set[Path] = set()
    for s in chosen:
        modules |= imports_of(s, package_dir)
        if path.name == "__init__.py":
            local |= _local_imports(s, path.parent)
    # sibling files of a figure folder count whole, with the package modules they import
    seen_local: set[Path] = set()
    while local - seen_local:
        p = sorted(local - seen_local)[0]
        seen_local.add(p)
        modules |= file_imports(p, package_dir)
        local |= _local_imports(_parse(p), path.parent)
    lines = source.splitlines()
    segments = tuple("\n".join(lines[_first_line(s) - 1 : s.end_lineno]) for s in chosen)
    return Closure(segments, tuple(module_closure(modules, package_dir)), tuple(sorted(seen_local)))


def digest(parts: Iterable[tuple[str, bytes]]) -> str:
    """SHA-256 (hex) over labelled byte strings; each enters with its label and length, so moving
    code between files or renaming one changes the digest."""
    h = hashlib.sha256()
    for label, data in parts:
        h.update(f"{label}\0{len(data)}\0".encode())
        h.update(data)
    return h.hexdigest()


def _module_parts(names: Iterable[str], package_dir: Path) -> list[tuple[str, bytes]]:
    parts = []
    for name in names:
        path = module_path(name, package_dir)
        assert path is not None
        parts.append((name, path.read_bytes()))
    return parts


def modules_digest(names: Iterable[str], package_dir: Path = PACKAGE_DIR) -> str:
    """Digest of the source of ``names`` and their :func:`module_closure`."""
    return digest(_module_parts(module_closure(names, package_dir), package_dir))


def definitions_digest(path: Path, roots: Sequence[str], package_dir: Path = PACKAGE_DIR) -> str:
    """Digest of what ``roots`` reach in ``path`` (:func:`definition_closure`)."""
    c = definition_closure(path, roots, package_dir)
    parts = [(f"{path.name}:{i}", seg.encode()) for i, seg in enumerate(c.segments)]
    parts += [(f"{path.parent.name}/{p.name}", p.read_bytes()) for p in c.local_files]
    return digest([*parts, *_module_parts(c.modules, package_dir)])


def file_stamps(files: Iterable[Path]) -> tuple[tuple[str, int, int], ...]:
    """(path, modification time in ns, size) of each file, sorted: what tells a cache whether
    the files it read have changed since."""
    out = []
    for p in sorted(files):
        st = p.stat()
        out.append((str(p), st.st_mtime_ns, st.st_size))
    return tuple(out)


def _stamp(folder: Path) -> tuple[tuple[str, int, int], ...]:
    return file_stamps(folder.rglob("*.py"))


@functools.lru_cache(maxsize=64)
def _modules_digest_at(names: tuple[str, ...], package_dir: Path, stamp: tuple) -> str:
    return modules_digest(names, package_dir)


@functools.lru_cache(maxsize=256)
def _definitions_digest_at(path: Path, roots: tuple[str, ...], package_dir: Path, stamp: tuple) -> str:
    return definitions_digest(path, roots, package_dir)


def current_modules_digest(names: Sequence[str], package_dir: Path = PACKAGE_DIR) -> str:
    """:func:`modules_digest`, recomputed only when a source file of the package changed (its
    path, modification time or size): cheap to call once per sweep member."""
    return _modules_digest_at(tuple(sorted(names)), package_dir, _stamp(package_dir))


def current_definitions_digest(path: Path, roots: Sequence[str], package_dir: Path = PACKAGE_DIR) -> str:
    """:func:`definitions_digest`, recomputed only when the file, its folder's modules or a source
    file of the package changed."""
    stamp = (
        _stamp(package_dir),
        _stamp(path.parent) if path.name == "__init__.py" else file_stamps([path]),
    )
    return _definitions_digest_at(Path(path), tuple(roots), package_dir, stamp)
