"""pipeline.scenes.yaml_source reads with libyaml where PyYAML has it, else with PyYAML's
pure-Python loader: both give every scenario file the same values at the same lines, and both
refuse a document of too many values."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
import yaml

from pipeline.scenes import yaml_source as ys
from pipeline.scenes.issues import ScenarioError

REPO = Path(__file__).resolve().parents[1]
FILES = sorted(
    str(p.relative_to(REPO)) for p in [*REPO.glob("figures/*.yaml"), *REPO.glob("benchmarks/*.yaml")]
)

_DUMP = """
import json, sys
from pathlib import Path
from pipeline.scenes import yaml_source as ys

def tree(y):
    if isinstance(y.value, dict):
        return [{k: tree(v) for k, v in y.value.items()}, y.line]
    if isinstance(y.value, list):
        return [[tree(v) for v in y.value], y.line]
    return [y.value, y.line]

print(json.dumps({f: tree(ys.parse_located(Path(f).read_text(), f)) for f in sys.argv[1:]}))
"""


def _dump(without_libyaml: bool) -> dict[str, Any]:
    code = ("import yaml; del yaml.CSafeLoader\n" if without_libyaml else "") + _DUMP
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    done = subprocess.run(
        [sys.executable, "-c", code, *FILES], capture_output=True, text=True, cwd=REPO, env=env, check=True
    )
    return json.loads(done.stdout)


@pytest.mark.skipif(not yaml.__with_libyaml__, reason="PyYAML without libyaml: only the pure-Python loader")
def test_libyaml_and_the_python_loader_read_the_same() -> None:
    """Every scenario file of the figures and benchmarks: the same located tree (values and
    lines) from libyaml as from PyYAML's pure-Python loader."""
    assert issubclass(ys._Loader, yaml.CSafeLoader)
    with_c, pure = _dump(False), _dump(True)
    assert len(with_c) == len(FILES) > 10
    assert with_c == pure


def test_too_many_values_refused_at_their_line() -> None:
    """More than MAX_WRITTEN_NODES values as written is refused, at the line where the limit
    was passed; an alias's target counts once."""
    many = "title: x\nscenes: {}\nlist:\n" + "".join(f"  - {i}\n" for i in range(ys.MAX_WRITTEN_NODES + 10))
    with pytest.raises(ScenarioError, match="document too large") as exc:
        ys.parse_located(many, "many.yaml")
    assert exc.value.line is not None and exc.value.line > ys.MAX_WRITTEN_NODES - 10
    shared = "a: &x [" + ", ".join(["1"] * 1000) + "]\nb: [" + ", ".join(["*x"] * 40) + "]\n"
    assert len(ys.to_plain(ys.parse_located(shared, "shared.yaml"))["b"]) == 40
