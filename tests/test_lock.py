"""The lock file and the provenance that compares the installed packages with it."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

from pipeline.store import provenance
from pipeline.workflow.paths import REPO

LOCK = REPO / provenance.LOCK_FILE

TEXT = """\
numpy==2.2.0 \\
    --hash=sha256:aaaa
    # via granular-multisoliton (pyproject.toml)
PyYAML==6.0.2 \\
    --hash=sha256:bbbb
typing_extensions==4.12.2 ; python_version < "3.12" \\
    --hash=sha256:cccc
"""


def test_locked_versions_read_the_pins() -> None:
    assert provenance.locked_versions(TEXT) == {
        "numpy": "2.2.0",
        "pyyaml": "6.0.2",
        "typing-extensions": "4.12.2",
    }


def test_compare_with_lock_names_every_difference() -> None:
    locked = {"numpy": "2.2.0", "pyyaml": "6.0.2", "scipy": "1.15.0"}
    assert (
        provenance.compare_with_lock(locked, {"numpy": "2.2.0", "pyyaml": "6.0.2", "scipy": "1.15.0"})
        == "yes"
    )
    assert (
        provenance.compare_with_lock(locked, {"numpy": "2.1.0", "pyyaml": "6.0.2", "scipy": None})
        == "no: numpy 2.1.0 != 2.2.0; scipy absent"
    )


def test_no_lock_file(tmp_path: Path) -> None:
    assert provenance.lock_status(tmp_path) == "no lock"
    (tmp_path / "requirements").mkdir()
    (tmp_path / provenance.LOCK_FILE).write_text("# nothing pinned\n", encoding="utf-8")
    assert provenance.lock_status(tmp_path) == "no lock"


def test_lock_status_of_this_environment() -> None:
    status = provenance.lock_status(REPO)
    assert status == "yes" or status.startswith("no: "), status


def test_the_lock_pins_every_dependency_with_hashes() -> None:
    """Every runtime, test and browser dependency of pyproject.toml is pinned, each pin hashed."""
    text = LOCK.read_text(encoding="utf-8")
    pins = provenance.locked_versions(text)
    with (REPO / "pyproject.toml").open("rb") as fh:
        project = tomllib.load(fh)["project"]
    wanted = [*project["dependencies"], *project["optional-dependencies"]["test"]]
    wanted += project["optional-dependencies"]["browser"]
    for requirement in wanted:
        name = re.split(r"[<>=!~;\[ ]", requirement, maxsplit=1)[0]
        assert provenance._normal(name) in pins, f"{name} is not in {provenance.LOCK_FILE}"
    blocks = re.split(r"\n(?=[A-Za-z0-9])", text.split("\n", 1)[1])
    for block in blocks:
        if "==" in block:
            assert "--hash=sha256:" in block, block.splitlines()[0]
    assert not re.search(r"--(extra-)?index-url|--find-links|file://", text), "the lock names a local index"
