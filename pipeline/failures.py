"""What a failure of a command says, and its exit status: the library's failures told apart
(without importing anything), a full disk, a permission, memory, anything else as an internal
error; the library's warnings as whole lines above a progress bar.  Used by the command line's
one error boundary (``pipeline.cli.main``)."""

from __future__ import annotations

import errno
import logging
import sys


class UsageError(ValueError):
    """A command-line option that cannot be used (exit status 2)."""


_SPACE = {errno.ENOSPC, errno.EDQUOT}
_PERMISSION = {errno.EACCES, errno.EPERM}

_FAILURES = (
    ("pipeline.scenes.issues", "ScenarioError", 2, "error"),
    ("pipeline.workflow.figures", "FigureError", 2, "error"),
    ("pipeline.store.variables", "DeclarationError", 2, "error"),
    ("pipeline.engine.budget", "BudgetError", 1, "error"),
    ("pipeline.engine.outcome", "SimulationError", 1, "run failed"),
    ("pipeline.workflow.runners", "SweepError", 1, "sweep failed"),
    ("pipeline.workflow.clusters", "ClusterError", 1, "dask failed"),
)
"""The library's failures, in the order they are told apart (a budget refusal is a
``SimulationError`` too): (module, class, exit status, message prefix).  A class is looked up
only in a module already imported -- an exception of a module never imported cannot have been
raised -- so telling failures apart imports nothing, even when an import is what failed."""


def _failure(exc: BaseException) -> tuple[int, str] | None:
    if isinstance(exc, UsageError):
        return 2, "error"
    for module, name, code, prefix in _FAILURES:
        cls = getattr(sys.modules.get(module), name, None)
        if cls is not None and isinstance(exc, cls):
            return code, prefix
    return None


def describe(exc: BaseException) -> tuple[int, str]:
    """Exit status and the message for a failure (see the module docstring)."""
    if (known := _failure(exc)) is not None:
        return known[0], f"{known[1]}: {exc}"
    if isinstance(exc, MemoryError):
        return 1, "out of memory; record less, or raise the budget only if the machine has the memory"
    if isinstance(exc, OSError):
        where = exc.filename2 or exc.filename or "the command's output"  # a rename's: where it was going
        if exc.errno in _SPACE:
            return (
                1,
                f"no space left on the device holding {where}; free space there or give --data/--out elsewhere",
            )
        if exc.errno == errno.EROFS:
            return 1, f"read-only file system: {where}; give --data/--out a folder on a writable one"
        if exc.errno in _PERMISSION:
            return (
                1,
                f"permission denied: {where}; make it writable or give --data/--out a folder you may write",
            )
        if exc.errno == errno.EISDIR:
            return 1, f"a folder is where a file goes: {where}; move the folder away and run again"
        return 1, f"error: {exc.strerror or exc}: {where}"
    first = (str(exc).splitlines() or [""])[0]
    return 1, f"internal error: {type(exc).__name__}: {first} (run with --debug for the traceback)"


class _Lines(logging.Handler):
    """The library's warnings (a file set aside and recomputed, ...) as whole lines on stderr,
    written above a progress bar that is showing (``tqdm.write``) rather than onto it."""

    def emit(self, record: logging.LogRecord) -> None:
        try:
            from tqdm import tqdm

            tqdm.write(self.format(record), file=sys.stderr)
        except Exception:  # noqa: BLE001 -- logging must never break the command
            self.handleError(record)


def say_warnings() -> None:
    """Route the ``pipeline`` loggers' warnings through :class:`_Lines` (once per process)."""
    logger = logging.getLogger("pipeline")
    if not any(isinstance(h, _Lines) for h in logger.handlers):
        handler = _Lines(logging.WARNING)
        logger.addHandler(handler)
