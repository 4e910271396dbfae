"""The command line's options: their types (a bad value says what it must be), the options
every command takes before or after its name, the budget options, and the parser that says a
bad option in two lines.  Used by :mod:`pipeline.cli`'s parser."""

from __future__ import annotations

import argparse
import math
from typing import NoReturn

from pipeline.workflow.paths import DATA, FIGURES, OUT


def workers(text: str) -> int:
    """``--workers``: a whole number of at least 1."""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"must be a whole number of worker processes, not {text!r}"
        ) from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, not {n}")
    return n


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, not {text!r}") from None


def positive(text: str) -> float:
    """A finite number above 0 (``--max-memory-gb``)."""
    if not (0 < _number(text) < math.inf):
        raise argparse.ArgumentTypeError(f"must be a positive number, not {text!r}")
    return float(text)


def tolerance(text: str) -> float:
    """A finite number of at least 0 (``--atol``)."""
    if not (0 <= _number(text) < math.inf):
        raise argparse.ArgumentTypeError(f"must be a finite number of at least 0, not {text!r}")
    return float(text)


def budget_options(sp: argparse.ArgumentParser) -> None:
    sp.add_argument(
        "--allow-long",
        action="store_true",
        help="start runs estimated to take longer than their wall-time budget "
        "(a scene's limits.wall_time_s, else the default; `plan` shows each run's estimate)",
    )
    sp.add_argument(
        "--max-memory-gb",
        type=positive,
        default=None,
        help="memory a run may take (default: the scene's limits.memory_gb, else half the memory available)",
    )


def global_options(p: argparse.ArgumentParser, defaults: bool) -> None:
    """The options every command takes, before or after its name: on the main parser with their
    defaults, on each subcommand's with none (``SUPPRESS``), so one given after the command
    overrides and one not given there leaves the main parser's value."""

    def default(value: object) -> object:
        return value if defaults else argparse.SUPPRESS

    p.add_argument(
        "--debug", action="store_true", default=default(False), help="show the traceback of a failure"
    )
    p.add_argument("--data", default=default(str(DATA)), help="dataset folder (default: data/)")
    p.add_argument("--out", default=default(str(OUT)), help="figure folder (default: figures/out/)")
    p.add_argument(
        "--figures",
        default=default(str(FIGURES)),
        help="folder the figures are found in (default: figures/)",
    )


class Parser(argparse.ArgumentParser):
    """argparse's parser, saying a bad option in two lines (the error, where the options are
    listed) instead of the whole usage block above it; exit status 2 as before."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"error: {message}\n(`{self.prog} --help` lists the options)\n")


def sub_parser(common: argparse.ArgumentParser) -> type[argparse.ArgumentParser]:
    """The class of the subcommands' parsers: each takes the options of ``common`` too."""

    class SubParser(Parser):
        def __init__(self, *args: object, **kwargs: object) -> None:
            kwargs.setdefault("parents", [common])
            super().__init__(*args, **kwargs)

    return SubParser
