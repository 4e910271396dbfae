"""The physics claims of the paper's figures bite: each figure's scenes (or small variants of
them) run through the whole pipeline (simulate -> analyse -> claims) into a temporary folder,
with the figures' own modules, once with the model intact (the control: the claims pass) and
once with the model broken by a monkeypatch of the bodies the engine builds (the claims fail).

The wrong models and what they do (measured with these scenes):

- strikers that never interact (``_separated``: a free distance of 2 grain diameters between
  consecutive strikers in the bodies while the scene says they touch).  Each striker then hits
  a striker at rest after the previous soliton has left, so every soliton is a one-ball
  soliton: the multi-ball effects the paper reports vanish.
  ``fig1-two-solitons``: the two tracks have the same speed (C0' 0.8405 both), the delay
  stays ~3.0 and its smallest step is -0.011 (bound > 4 dt = 4e-4) -> fail.
  ``fig2-depends-on-k``: C0'(k,1) = C0'(1,1) = 0.84051 for every k (difference ~1e-11, bound
  3 sigma ~ 1e-7) -> fail; ``fig2-leading-grows``: margin 0 sigma (bound 3) -> fail;
  ``fig2-hierarchy``: the later one-ball solitons are as fast as the first (margin -17 sigma) ->
  fail.
"""

from __future__ import annotations

import dataclasses
import shutil
from pathlib import Path

import pytest

from pipeline.engine import chain
from pipeline.publish.claims import ClaimResult, evaluate_claims, found_claims
from pipeline.workflow import stages

CLAIMS = {c.id: c for c in found_claims(stages.collection(stages.Paths()))}

FIG1 = ("fig1-two-solitons",)
FIG2 = ("fig2-depends-on-k", "fig2-leading-grows", "fig2-hierarchy")


def _scene_text(stem: str, replace: dict[str, str] | None = None) -> str:
    """The figure's own scenario, with the textual replacements ``replace`` (a small variant)."""
    text = (stages.FIGURES / f"{stem}.yaml").read_text(encoding="utf-8")
    for old, new in (replace or {}).items():
        assert old in text, (stem, old)
        text = text.replace(old, new)
    return text


def _results(
    folder: Path, stem: str, ids: tuple[str, ...], text: str | None = None
) -> dict[str, ClaimResult]:
    """The claims ``ids`` of figure ``stem`` on its scenario ``text`` (default: the figure's own)."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / f"{stem}.yaml").write_text(text or _scene_text(stem), encoding="utf-8")
    shutil.copy(stages.FIGURES / f"{stem}.py", folder / f"{stem}.py")
    for name in ("paper.py", "paper.yaml"):
        shutil.copy(stages.FIGURES / name, folder / name)
    results = evaluate_claims(stages.Paths(folder / "data", folder / "out", folder), [CLAIMS[i] for i in ids])
    return {r.claim.id: r for r in results}


def _statuses(results: dict[str, ClaimResult]) -> dict[str, str]:
    return {i: r.status for i, r in results.items()}


def _notes(results: dict[str, ClaimResult]) -> list[str]:
    return [
        f"{i}: {r.status} {r.reason} {r.measurement.note if r.measurement else ''}"
        for i, r in results.items()
    ]


def _wrong_bodies(
    monkeypatch: pytest.MonkeyPatch,
    *,
    striker_gap: float | None = None,
    dn: float = 0.0,
    striker_mass: float = 1.0,
) -> None:
    """Break the model the engine builds: ``striker_gap`` the free distance between every two
    consecutive strikers (whatever the scene says), ``dn`` added to the force exponent,
    ``striker_mass`` multiplying the strikers' masses."""
    right = chain.build_bodies

    def wrong(scene):
        bodies = right(scene)
        gap = bodies.gap.copy()
        if striker_gap is not None:
            gap[: bodies.strikers - 1] = striker_gap  # internal contacts between strikers
        mass = bodies.mass.copy()
        mass[: bodies.strikers] *= striker_mass
        return dataclasses.replace(bodies, gap=gap, n=bodies.n + dn, mass=mass)

    monkeypatch.setattr(chain, "build_bodies", wrong)


def _separated(monkeypatch: pytest.MonkeyPatch) -> None:
    """Strikers 2 grain diameters apart in the bodies (the scenes say touching): each soliton
    has left the struck end before the next striker arrives, so they never interact."""
    _wrong_bodies(monkeypatch, striker_gap=2.0)


# ------------------------------------------------------------------------------ Fig. 1, Fig. 2


def test_fig1_fig2_control(tmp_path: Path) -> None:
    """Fig. 1 and Fig. 2 as the paper's figures run them (cheap: ~2 s together), model intact:
    "fig1-two-solitons", "fig2-depends-on-k", "fig2-leading-grows" and "fig2-hierarchy" pass."""
    r = _results(tmp_path / "fig1", "fig1", FIG1)
    r |= _results(tmp_path / "fig2", "fig2", FIG2)
    assert _statuses(r) == dict.fromkeys((*FIG1, *FIG2), "pass"), _notes(r)


def test_fig1_fig2_strikers_that_never_interact(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Strikers that never interact (see ``_separated``): every soliton is a one-ball soliton.
    Two solitons of equal speed keep a constant delay ("fig1-two-solitons" fails: its delay
    must grow); the leading C0' is the one-ball value for every k ("fig2-depends-on-k" and
    "fig2-leading-grows" fail) and the later solitons are not slower ("fig2-hierarchy" fails).
    The paper's physics: the differences come from the strikers' collisions with one another
    inside the chain's first grains, which this model removes."""
    _separated(monkeypatch)
    r = _results(tmp_path / "fig1", "fig1", FIG1)
    r |= _results(tmp_path / "fig2", "fig2", FIG2)
    assert _statuses(r) == dict.fromkeys((*FIG1, *FIG2), "fail"), _notes(r)
