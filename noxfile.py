"""Sessions: figures, figure, tests, paper_checks, bench, lint.

nox -s figures            every figure (PNG + PDF in figures/out/), the replication report and
                          the figure page (figures/out/index.md)
nox -s figure -- 4        one figure (by number, stem or scenario file); add --force to recompute
nox -s tests              the unit tests and the paper checks (what CI runs)
nox -s paper_checks       only the paper's claims as tolerance tests
nox -s bench              benchmarks: ratios measured side by side in one run
nox -s lint               ruff check and ruff format --check
"""

import nox

nox.options.reuse_existing_virtualenvs = True
nox.options.sessions = ["tests"]
PYTHON = "3.11"


def _install(session: nox.Session, extras: str = "test") -> None:
    session.install("-e", f".[{extras}]")


@nox.session(python=PYTHON)
def figures(session: nox.Session) -> None:
    """Regenerate every figure and the replication report."""
    _install(session)
    session.run("python", "-m", "pipeline", "figure", *session.posargs)
    session.run("python", "-m", "pipeline", "report")
    session.run("python", "-m", "pipeline", "gallery")


@nox.session(python=PYTHON)
def figure(session: nox.Session) -> None:
    """Regenerate one figure: nox -s figure -- 4 [--force]."""
    if not session.posargs:
        session.error("say which figure: nox -s figure -- 4")
    _install(session)
    session.run("python", "-m", "pipeline", "figure", *session.posargs)


@nox.session(python=PYTHON)
def tests(session: nox.Session) -> None:
    """Unit tests, then the paper checks (which regenerate the derived datasets they need)."""
    _install(session)
    session.run("python", "-m", "pytest", "tests", "-q", *session.posargs)
    session.run("python", "-m", "pytest", "paper_checks", "-q")
    session.run("python", "-m", "pipeline", "report")


@nox.session(python=PYTHON)
def paper_checks(session: nox.Session) -> None:
    """The paper's claims as tolerance tests, and the replication report."""
    _install(session)
    session.run("python", "-m", "pytest", "paper_checks", "-q", *session.posargs)
    session.run("python", "-m", "pipeline", "report")


@nox.session(python=PYTHON)
def bench(session: nox.Session) -> None:
    """Engine and sweep benchmarks (speed ratios measured in one run)."""
    _install(session)
    session.run("python", "benchmarks/bench_engine.py")
    session.run("python", "benchmarks/bench_sweep.py")


@nox.session(python=PYTHON)
def lint(session: nox.Session) -> None:
    session.install("ruff")
    targets = ("pipeline", "figures", "tests", "paper_checks", "benchmarks", "noxfile.py")
    session.run("ruff", "check", *targets)
    session.run("ruff", "format", "--check", *targets)
