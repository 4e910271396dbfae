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
  fail.  ``fig3-multi-transient``: 21 and 22 settle at contacts 6 and 12 like 11 (ratio 1.0,
  needs >= 2) -> fail; ``fig3-multi-trend``: 22 slows by 1.4e-7 (bound 9.5e-7) -> fail.
- strikers touching in the bodies whatever gap the scene gives (``striker_gap=0``): the gapped
  runs are the touching run.  ``fig4-gap-weaker-secondary``: ratio 1.0 (<= 0.5) -> fail;
  ``fig5-gap-single-speed``: 8.1 % from the one-ball C0' at Δx12 = 1.6 (1e-3) -> fail.
- a striker 5 times as heavy (``fig3-single-transient``: settles at contact 11, 5.5 +- 1.5 ->
  fail), strikers twice as heavy (``fig5-gap-monotone``: the deviation rises by 1.1e-4 between
  Δx12 = 1.4 and 1.5, bound ~5e-10 -> fail).
- force exponent n = 1.25 in the bodies while the scene says 1.5 (a wider soliton):
  ``fig4-secondary-generation`` 21.3 ([6.5, 10.5]), ``fig4-secondary-detachment`` 50.8
  ([20.5, 24.5]), ``fig4-second-slows``: soliton 22 fastest before the secondary's birth ->
  all fail.

- force exponent n = 1.05 in the bodies while the scene says 1.5 (a soliton ~8 times as wide):
  ``fig6-two-grains``: the two fastest neighbours carry 0.41 of the positive velocity (> 1/2)
  -> fail.  At n = 1.25 and 1.1 they still carry 0.69 and 0.53 (1.5: 0.79): the claim's "more
  than half" sees only a soliton several times as wide as the paper's.  Heavier strikers
  change no soliton's shape, and linear springs make no steady soliton (the figure's analysis
  refuses the run: "not evaluated").
"""

from __future__ import annotations

from pathlib import Path

import pytest

from paper_checks.bites import notes, run_variants, statuses, wrong_bodies
from pipeline.publish.claims import ClaimResult
from pipeline.workflow.paths import FIGURES

FIG1 = ("fig1-two-solitons",)
FIG2 = ("fig2-depends-on-k", "fig2-leading-grows", "fig2-hierarchy")


def _scene_text(stem: str, replace: dict[str, str] | None = None) -> str:
    """The figure's own scenario, with the textual replacements ``replace`` (a small variant)."""
    text = (FIGURES / f"{stem}.yaml").read_text(encoding="utf-8")
    for old, new in (replace or {}).items():
        assert old in text, (stem, old)
        text = text.replace(old, new)
    return text


def _results(
    folder: Path, stem: str, ids: tuple[str, ...], text: str | None = None
) -> dict[str, ClaimResult]:
    """The claims ``ids`` of figure ``stem`` on its scenario ``text`` (default: the figure's own)."""
    return run_variants(folder, {stem: text or _scene_text(stem)}, ids)


def _separated(monkeypatch: pytest.MonkeyPatch) -> None:
    """Strikers 2 grain diameters apart in the bodies (the scenes say touching): each soliton
    has left the struck end before the next striker arrives, so they never interact."""
    wrong_bodies(monkeypatch, striker_gap=2.0)


# ------------------------------------------------------------------------------ Fig. 1, Fig. 2


def test_fig1_fig2_control(tmp_path: Path) -> None:
    """Fig. 1 and Fig. 2 as the paper's figures run them (cheap: ~2 s together), model intact:
    "fig1-two-solitons", "fig2-depends-on-k", "fig2-leading-grows" and "fig2-hierarchy" pass."""
    r = _results(tmp_path / "fig1", "fig1", FIG1)
    r |= _results(tmp_path / "fig2", "fig2", FIG2)
    assert statuses(r) == dict.fromkeys((*FIG1, *FIG2), "pass"), notes(r)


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
    assert statuses(r) == dict.fromkeys((*FIG1, *FIG2), "fail"), notes(r)


# ------------------------------------------------------------------------------ Fig. 3

FIG3 = ("fig3-single-transient", "fig3-multi-transient", "fig3-multi-trend")


def test_fig3_control(tmp_path: Path) -> None:
    """Fig. 3 as the paper's figure runs it (k = 1..4 on 200 grains, ~2 s), model intact:
    "fig3-single-transient" (11 settles at contact 6), "fig3-multi-transient" (21 at 13, 22 at
    22) and "fig3-multi-trend" (21 speeds up by 1.2 %, 22 slows down by 0.96 %) pass."""
    r = _results(tmp_path, "fig3", FIG3)
    assert statuses(r) == dict.fromkeys(FIG3, "pass"), notes(r)


def test_fig3_strikers_that_never_interact(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Strikers that never interact (see ``_separated``): 21 and 22 are one-ball solitons, which
    settle as fast as 11 (21 at contact 6, 22 at 12: ratio 1.0, "fig3-multi-transient" needs
    >= 2) and keep their speed (22 slows by 1.4e-7 relative, below the bound 9.5e-7:
    "fig3-multi-trend" fails).  The long transients and the trends are the two strikers'
    collisions with each other, which this model removes."""
    _separated(monkeypatch)
    r = _results(tmp_path, "fig3", FIG3[1:])
    assert statuses(r) == dict.fromkeys(FIG3[1:], "fail"), notes(r)


def test_fig3_heavy_striker(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """One striker 5 times as heavy as the scene says: it sheds a train of solitons, and the
    leading one reaches its asymptotic speed only once it has drawn away from the next, at
    contact 11 ("fig3-single-transient": 5.5 +- 1.5 contacts, the boundary transient of an
    equal-mass impact, fails).  At 3 times the mass it settles at contact 7, still within the
    tolerance: the claim sees a heavy striker, not a slightly heavy one."""
    wrong_bodies(monkeypatch, striker_mass=5.0)
    r = _results(tmp_path, "fig3", FIG3[:1])
    assert statuses(r) == {"fig3-single-transient": "fail"}, notes(r)


# ------------------------------------------------------------------------------ Fig. 4

FIG4 = (
    "fig4-secondary-generation",
    "fig4-secondary-detachment",
    "fig4-second-slows",
    "fig4-gap-weaker-secondary",
)
FIG4_STEP = {"\nscenes:": "\ndefaults:\n  method: {dt_natural: 0.005}\nscenes:"}
"""Fig. 4's scenes at half the default step: the n = 1.25 bodies' energy drift at the default
step (1.1e-6) is above the engine's guard; the intact model gives the same claims either way."""


def test_fig4_control(tmp_path: Path) -> None:
    """Fig. 4's scenes at half the default step, model intact: the secondary is born at 8.4 and
    detaches at 22.8 contacts ("fig4-secondary-generation", "fig4-secondary-detachment" pass),
    the gapped secondary is 0.20 of the touching one's ("fig4-gap-weaker-secondary" passes),
    and "fig4-second-slows" differs from the paper, as documented, with its own finding
    holding."""
    r = _results(tmp_path, "fig4", FIG4, _scene_text("fig4", FIG4_STEP))
    expected = dict.fromkeys(FIG4, "pass") | {"fig4-second-slows": "differs"}
    assert statuses(r) == expected, notes(r)


def test_fig4_wrong_force_exponent(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Bodies with n = 1.25 while the scenes say 1.5: the soliton is about twice as wide (its
    length grows as (n + 1) / (n - 1)), and the secondary is born and detaches about 2.5 times
    as far from the struck end: born at contact 21.3 (8.4 intact; "fig4-secondary-generation",
    [6.5, 10.5], fails), detached at 50.8 (22.8 intact; "fig4-secondary-detachment",
    [20.5, 24.5], fails); soliton 22 is fastest at contact 20, before the secondary's birth,
    where our own finding puts it between the birth (21.3) and the first contact the secondary
    is a separate maximum (33): "fig4-second-slows" fails."""
    wrong_bodies(monkeypatch, dn=-0.25)
    ids = FIG4[:3]
    r = _results(tmp_path, "fig4", ids, _scene_text("fig4", FIG4_STEP))
    assert statuses(r) == dict.fromkeys(ids, "fail"), notes(r)


def test_fig4_gap_ignored(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Strikers touching in the bodies whatever the scene's gap: the Δx12 = 0.3 run is the
    touching run, its secondary as strong (ratio 1.0; "fig4-gap-weaker-secondary" needs <= 0.5
    and fails).  The gap lets the first striker's soliton start before the second arrives,
    which weakens the secondary; without it nothing changes."""
    wrong_bodies(monkeypatch, striker_gap=0.0)
    r = _results(tmp_path, "fig4", FIG4[3:], _scene_text("fig4", FIG4_STEP))
    assert statuses(r) == {"fig4-gap-weaker-secondary": "fail"}, notes(r)


# ------------------------------------------------------------------------------ Fig. 5

FIG5 = ("fig5-gap-single-speed", "fig5-gap-monotone")


def test_fig5_control(tmp_path: Path) -> None:
    """Fig. 5 as the paper's figure runs it (the gap sweep on 300 grains, ~1 s), model intact:
    at Δx12 = 1.6 both C0' are within 1.1e-4 of the one-ball value and the deviation never
    grows from one gap to the next: "fig5-gap-single-speed" and "fig5-gap-monotone" pass."""
    r = _results(tmp_path, "fig5", FIG5)
    assert statuses(r) == dict.fromkeys(FIG5, "pass"), notes(r)


def test_fig5_gap_ignored(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Strikers touching in the bodies whatever the scene's gap: every gap gives the touching
    pair's solitons, 8.1 % from the one-ball C0' at Δx12 = 1.6 ("fig5-gap-single-speed"
    needs 1e-3 and fails)."""
    wrong_bodies(monkeypatch, striker_gap=0.0)
    r = _results(tmp_path, "fig5", FIG5[:1])
    assert statuses(r) == {"fig5-gap-single-speed": "fail"}, notes(r)


def test_fig5_heavy_strikers(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Strikers twice as heavy as the scenes say (the one-ball run's too): each striker sheds
    a train of its own rather than one soliton, so the pair's solitons no longer approach the
    one-ball soliton steadily as the gap grows: the deviation max|C0'/C0'_11 - 1| rises again,
    by 1.1e-4 between Δx12 = 1.4 and 1.5 (bound 3 sigma ~ 5e-10: "fig5-gap-monotone" fails), and
    is still 2.5e-3 at 1.6 ("fig5-gap-single-speed", 1e-3, fails too).  (Measured; which
    soliton of which train the rise comes from is not separated here.)"""
    wrong_bodies(monkeypatch, striker_mass=2.0)
    r = _results(tmp_path, "fig5", FIG5)
    assert statuses(r) == dict.fromkeys(FIG5, "fail"), notes(r)


# ------------------------------------------------------------------------------ Fig. 6

FIG6_LONG = {
    "integrator: gear4, dt: 1.0e-4": "integrator: bm4, dt_natural: 0.01",
    "grains: 100}": "grains: 500}",
    "time: 44.0": "time: 300.0",
    "at: {first: 12, last: 30}, every: 0.005, window: [10.0, 11.0]": (
        "at: {first: 100, last: 499}, every: 0.005, window: [100.0, 101.0]"
    ),
}
"""Fig. 6's scene on a chain long enough for a soliton of n = 1.05 to become steady (500 grains,
velocity profiles during [100, 101], when the n = 1.05 soliton is near grain 295 and the
n = 1.5 one near grain 210, both inside their steady windows), with bm4 at the default step for
speed (~2-4 s a run)."""


def test_fig6_control(tmp_path: Path) -> None:
    """The long Fig. 6 variant, model intact: the two fastest neighbours carry 0.79 of the
    positive velocity at a, b and c ("fig6-two-grains" passes, as on the figure's own scene)."""
    r = _results(tmp_path, "fig6", ("fig6-two-grains",), _scene_text("fig6", FIG6_LONG))
    assert statuses(r) == {"fig6-two-grains": "pass"}, notes(r)


def test_fig6_nearly_linear_contacts(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Bodies with n = 1.05 while the scene says 1.5: the solitary wave's length grows as
    (n + 1) / (n - 1), ~8 times the paper's, and its positive velocity is spread over many grains;
    the two fastest neighbours carry 0.41 of it ("fig6-two-grains", > 1/2, fails)."""
    wrong_bodies(monkeypatch, dn=-0.45)
    r = _results(tmp_path, "fig6", ("fig6-two-grains",), _scene_text("fig6", FIG6_LONG))
    assert statuses(r) == {"fig6-two-grains": "fail"}, notes(r)
