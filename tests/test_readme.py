"""The README is a front door that stays true: at most 200 lines, its results table is the one
made from the committed snapshot's claims.json, its links lead somewhere, its example scene runs,
and no user document speaks in tracker words."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from pipeline import simulate
from pipeline.cli import main
from pipeline.publish.snapshot import RESULTS_BEGIN, RESULTS_END, results_table, with_results
from pipeline.scenes.loading import load_scenario

REPO = Path(__file__).resolve().parents[1]
README = (REPO / "README.md").read_text(encoding="utf-8")


def test_the_readme_is_short() -> None:
    assert len(README.splitlines()) <= 200


def test_the_results_table_is_the_snapshots() -> None:
    claims = json.loads((REPO / "docs" / "snapshot" / "claims.json").read_text(encoding="utf-8"))
    table = results_table(claims)
    assert f"{RESULTS_BEGIN}\n{table}\n{RESULTS_END}" in README, "run `python -m pipeline snapshot`"
    assert len(table.splitlines()) == 2 + len({c["figure"] for c in claims["claims"]})


def test_with_results_rewrites_only_its_block() -> None:
    claims = {
        "claims": [
            {"id": "a", "figure": "fig1", "status": "pass"},
            {"id": "b", "figure": "fig1", "status": "fail"},
        ]
    }
    text = f"before\n{RESULTS_BEGIN}\nSTALE\n{RESULTS_END}\nafter\n"
    new = with_results(text, claims)
    assert new.startswith("before\n") and new.endswith(f"{RESULTS_END}\nafter\n") and "STALE" not in new
    assert "| fig1 | 2 | 1 holds; 1 FAILS: `b` |" in new
    assert with_results("no block\n", claims) == "no block\n"


def test_every_link_of_the_readme_leads_to_a_file() -> None:
    links = re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", README)
    assert links
    missing = [x for x in links if "://" not in x and not (REPO / x).exists()]
    assert not missing


def test_the_example_scene_plans_and_runs(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    example = re.search(r"```yaml\n(.*?)```", README, re.S).group(1)
    f = tmp_path / "my_study.yaml"
    f.write_text(example.replace("extends: paper.yaml", f"extends: {REPO / 'figures' / 'paper.yaml'}"))
    assert main(["plan", str(f), "--data", str(tmp_path / "data")]) == 0
    assert "three[gap=1.0]" in capsys.readouterr().out
    group = load_scenario(f).groups["three"]
    assert group.members[0].scene.strikers.velocities() == (1.0, 0.7, 0.5)
    ds = simulate(group.members[0].scene)  # the README's stop rule with a per-striker list
    assert ds.attrs["stop_reason"].startswith("front")


USER_DOCS = [
    "README.md",
    "CHANGELOG.md",
    "data/README.md",
    "figures/README.md",
    "docs/*.md",
    "benchmarks/*.py",
]
TRACKER = re.compile(r"\b(issue|round) \d+\b|\bthis round\b|\bbefore issue\b", re.I)


def test_no_tracker_words_in_user_documents() -> None:
    files = [p for pattern in USER_DOCS for p in sorted(REPO.glob(pattern))]
    assert len(files) > 10
    found = [
        f"{p.relative_to(REPO)}: {m.group(0)}"
        for p in files
        for m in TRACKER.finditer(p.read_text(encoding="utf-8"))
    ]
    assert not found
