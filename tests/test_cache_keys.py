"""Cache keys follow the code that computes: on a copy of the repository, every dataset's key
(the path the cache looks it up under) is computed before and after an edit.  A key that
changes is a recomputation; one that stays is a cache hit (``store.cached`` reads a file by its
key-bearing path, tests/test_store.py).

- editing Fig. 5's analysis changes Fig. 5's derived key only;
- editing its caption, the page code or the report code changes no key;
- editing its drawing changes its drawing key only;
- editing a kernel changes every raw key (and so every derived key);
- editing a generic analysis module changes the keys of the figures that import it.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from pipeline.workflow.paths import REPO

KEYS = """
import json, sys
import pipeline
from pipeline.workflow import cache_keys, targets
from pipeline.workflow.paths import Paths
assert pipeline.__file__.startswith(sys.argv[1]), pipeline.__file__
paths = Paths()
out = {"raw": {}, "derived": {}, "drawing": {}}
for f in targets.collection(paths).figures:
    for g in f.scenario.groups.values():
        for m in g.members:
            out["raw"][f.name + "/" + m.scene.name] = cache_keys.member_path(f.scenario, m, paths).name
    out["derived"][f.name] = cache_keys.derived_path(f, paths).name
    out["drawing"][f.name] = cache_keys.drawing_key(f, paths)
print(json.dumps(out))
"""


@pytest.fixture(scope="module")
def repo(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("repo")
    ignore = shutil.ignore_patterns("__pycache__", "out")
    shutil.copytree(REPO / "pipeline", root / "pipeline", ignore=ignore)
    shutil.copytree(REPO / "figures", root / "figures", ignore=ignore)
    return root


def keys(root: Path, **machine: str) -> dict[str, dict[str, str]]:
    env = {**os.environ, "PYTHONPATH": str(root), "NUMBA_CACHE_DIR": str(root / ".numba"), **machine}
    done = subprocess.run(
        [sys.executable, "-c", KEYS, str(root)],
        cwd=root,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout)


def changed(before: dict, after: dict, kind: str) -> set[str]:
    return {k for k in before[kind] if before[kind][k] != after[kind][k]}


def edit(path: Path, old: str, new: str) -> None:
    text = path.read_text(encoding="utf-8")
    assert old in text, f"{old!r} not in {path}"
    path.write_text(text.replace(old, new, 1), encoding="utf-8")


@pytest.fixture(scope="module")
def base(repo: Path) -> dict:
    return keys(repo)


def test_keys_are_stable(repo: Path, base: dict) -> None:
    assert keys(repo) == base
    assert {"fig5", "fig6"} <= set(base["derived"])


def test_the_machine_enters_no_key(repo: Path, base: dict) -> None:
    """Datasets record the CPU and the code paths numpy, numba and the BLAS took on it
    (provenance.machine); another CPU must find the same cache entries, so none of it is keyed."""
    other = {"OPENBLAS_CORETYPE": "Nehalem", "NUMBA_CPU_NAME": "generic", "NPY_DISABLE_CPU_FEATURES": ""}
    assert keys(repo, **other) == base


def test_edits_recompute_what_they_touch(repo: Path, base: dict) -> None:
    fig5 = repo / "figures" / "fig5"  # a package: analysis, claims, drawing

    # the caption (declared in the scenario file), a claim, the page, the report: nothing
    edit(repo / "figures" / "fig5.yaml", "  caption: >-\n", "  caption: >-\n    (edited)\n")
    edit(fig5 / "claims.py", 'expected_text="non-increasing",', 'expected_text="non-increasing (edited)",')
    edit(
        repo / "pipeline" / "publish" / "page.py",
        'PAGE_NAME = "index.md"',
        'PAGE_NAME = "index.md"  # edited',
    )
    edit(repo / "pipeline" / "publish" / "report.py", "REPORT_NAME = ", "# edited\nREPORT_NAME = ")
    now = keys(repo)
    assert now == base

    # Fig. 5's analysis: its derived data only
    edit(fig5 / "analysis.py", "    dev = np.max(", "    _edited = 0\n    dev = np.max(")
    now = keys(repo)
    assert changed(base, now, "derived") == {"fig5"}
    assert changed(base, now, "raw") == set()
    assert changed(base, now, "drawing") == {"fig5"}  # the drawing follows its derived data

    # Fig. 5's drawing: its drawing only
    after_analysis = now
    edit(fig5 / "drawing.py", "    fig.tight_layout()\n", "    fig.tight_layout()  # edited\n")
    now = keys(repo)
    assert changed(after_analysis, now, "drawing") == {"fig5"}
    assert changed(after_analysis, now, "derived") == set()

    # a generic analysis module: the figures that import it (here spectra: Figs. 6 and 7)
    before = now
    edit(repo / "pipeline" / "analysis" / "spectra.py", "\nimport ", "\n# edited\nimport ")
    now = keys(repo)
    assert {"fig6", "fig7"} <= changed(before, now, "derived")
    assert not {"fig1", "fig2", "fig5"} & changed(before, now, "derived")
    assert changed(before, now, "raw") == set()

    # a kernel: every raw run, hence every derived dataset
    before = now
    edit(repo / "pipeline" / "engine" / "kernels" / "forces.py", "\nimport ", "\n# edited\nimport ")
    now = keys(repo)
    assert changed(before, now, "raw") == set(before["raw"])
    assert changed(before, now, "derived") == set(before["derived"])
