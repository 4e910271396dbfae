"""The checks bite: a deliberately wrong model makes the claims that should catch it fail.

Each test runs small variants of the figures' scenarios through the whole pipeline (simulate ->
analyse -> claims) into a temporary data folder, with the model broken by a monkeypatch, and
evaluates the relevant claims of the figure modules on them.  The variants are scenario
files written into the temporary folder under the figures' stems (``fig3.yaml``,
``exponents.yaml``), so the figures' own analyses and the claims' own measures are used; they
``extends`` the real ``figures/paper.yaml``:

- ``fig3``: one striker on 100 grains until t = 42 (soliton 11, fit window of 30 contacts);
- ``exponents``: the v0 sweep (4 runs over 3 decades), its half-step run, P and m sweeps
  (3 runs over 2 decades each) and the paper-method v0 sweep (gear4, dt = 1e-4, 3 runs) with
  its half-step run; for two strikers (70 grains) the v0 and P sweeps (3 runs over 2 decades)
  and the paper-method v0 sweep, each with its half-step run.

The conservation claims cover every run of the paper's figures; here they are evaluated on the
runs of these two variants (``needs`` narrowed).  Where a broken model makes the energy drift
grow, the variants loosen the engine's own energy guard (``tolerance.energy`` = 1) so that the
run completes and the claim, not the guard, judges it.  The control test shows the same variants
pass with the model intact, so each failure below is the breakage's doing.

What each breakage does (measured, with these variants):

- force exponent n = 1.6 in the bodies while the scene says 1.5: every Hertz exponent fails
  (v0: 0.2308 for 1/5, P: 0.3846 for 2/5, m: -0.3846, paper method 0.2308; for both solitons of
  two strikers the same), and C0' of soliton
  11 is 7 % below the travelling wave of the same amplitude; conservation holds (the energy is
  the n = 1.6 energy, conserved).
- Gear corrector coefficient of the velocity 3/4 -> 1, gear4 at dt = 0.01 A/v0: energy drift
  3.7e-5 (6.2e-7 with the right coefficient) and the travelling-wave comparison's error budget
  5e-6 > 1e-6.  The paper-method exponent (gear4 at dt = 1e-4) does not notice: at a step of
  ~3e-4 A/v0 the corrector's correction is O(dt^5) and the coefficient changes the speed by
  <~1e-10 (its measured step error goes from 2.5e-11 to 9e-11, the exponent by 8e-12).
  The position coefficient 19/120 -> 3/16 changes nothing measurable even at 0.01 A/v0 (energy
  drift 6.26e-7 vs 6.21e-7, C0' by 6e-10 relative): it enters one order in dt later than the
  velocity coefficient, so no check can (or should) see it; it is not used here.  Coefficients
  that destabilise the corrector (the x''' and x'''' ones) blow the run up: the engine stops it
  and the claims are "not evaluated", which fails the report.
- a step of 0.18 A/v0 for bm4 (the guard allows up to ~0.183 for one striker): energy drift
  2.3e-5 and the travelling-wave comparison's budget 7e-5 (its measured step error 5.7e-5) >
  1e-6.  The exponents stay exact by design: a step that is a fixed fraction of A/v0 makes every
  member of a sweep the same dimensionless run (``pipeline.analysis.exponents``).
"""

from __future__ import annotations

import dataclasses
import shutil
from pathlib import Path

import pytest

from pipeline.engine import chain, integrators
from pipeline.engine.simulate import resolve_dt, safe_dt
from pipeline.publish.claims import ClaimResult, evaluate_claims, found_claims
from pipeline.scenes.loading import load_scenario
from pipeline.workflow import targets
from pipeline.workflow.figures import copy_module
from pipeline.workflow.paths import FIGURES, Paths

PAPER_YAML = FIGURES / "paper.yaml"
CLAIMS = found_claims(targets.collection(Paths()))

EXPONENT_CLAIMS = (
    "exponent-v0-hertz",
    "exponent-P-hertz",
    "exponent-m-hertz",
    "exponent-v0-hertz-paper-method",
    *(
        f"exponent-{name}-{q}"
        for name in ("v0-hertz", "P-hertz", "v0-hertz-paper-method")
        for q in ("21", "22")
    ),
)
TW_CLAIM = "single-c0-travelling-wave"
ENERGY_CLAIM = "conservation-energy"
MOMENTUM_CLAIM = "conservation-momentum"
ALL = (*EXPONENT_CLAIMS, TW_CLAIM, ENERGY_CLAIM, MOMENTUM_CLAIM)
STEMS = ("fig3", "exponents")


TWO_STRIKERS = (
    "chain: {grains: 70}\n    strikers: {count: 2}\n    stop: {front_contact: 55, time: 1.0e9}\n"
    "    record: {peaks: {contacts: {first: 30, last: 55}, threshold: 1.0e-2}}"
)
"""The two-striker exponent groups of the variant: 70 grains, both solitons' speeds from their
arrivals at contacts 30..55 (22 is near contact 45 when the front reaches 55)."""


def write_scenarios(
    folder: Path,
    integrator: str = "bm4",
    dt_natural: float = 0.02,
    energy_tolerance: float | None = None,
    two_strikers: bool = True,
) -> Path:
    """Write the small ``fig3.yaml`` and ``exponents.yaml`` variants into ``folder`` (see the
    module docstring); every run but the paper-method ones uses ``integrator`` at
    ``dt_natural`` (fraction of A/v0), the half-step runs half of it; ``two_strikers`` False
    leaves out the two-striker exponent groups (their analysis then has no rows)."""
    folder.mkdir(parents=True, exist_ok=True)
    method = f"method: {{integrator: {integrator}, dt_natural: {dt_natural}}}"
    tol = f"\n  tolerance: {{energy: {energy_tolerance}}}" if energy_tolerance is not None else ""
    two_groups = _two_striker_groups(dt_natural) if two_strikers else ""
    (folder / "fig3.yaml").write_text(
        f"""extends: {PAPER_YAML}
title: "bite test: soliton 11"
figure: {{caption: "bite test"}}
defaults:
  {method}{tol}
scenes:
  strikers:
    description: "one striker on 100 grains, peaks at every contact"
    chain: {{grains: 100}}
    stop: {{time: 42}}
    record:
      peaks: {{contacts: chain, threshold: 1.0e-3}}
    sweep:
      - {{dim: strikers, path: strikers.count, values: [1]}}
""",
        encoding="utf-8",
    )
    (folder / "exponents.yaml").write_text(
        f"""extends: {PAPER_YAML}
title: "bite test: speed exponents"
figure: {{caption: "bite test"}}
defaults:
  chain: {{grains: 35}}
  stop: {{front_contact: 30, time: 1.0e9}}
  record:
    peaks: {{contacts: {{first: 15, last: 30}}, threshold: 1.0e-2}}
  {method}{tol}
scenes:
  velocity:
    description: "v0 sweep, n = 3/2"
    sweep:
      - {{dim: n, path: law.n, values: [1.5]}}
      - {{dim: v0, path: strikers.velocity, logspace: [-2, 1, 4]}}
  velocity_halved:
    description: "the v0 = 1 run at half the step"
    method: {{dt_natural: {dt_natural / 2}}}
    sweep:
      - {{dim: n, path: law.n, values: [1.5]}}
      - {{dim: v0, path: strikers.velocity, values: [1.0]}}
  stiffness:
    description: "P sweep"
    sweep:
      - {{dim: P, path: law.P, logspace: [0, 2, 3]}}
  mass:
    description: "grain and striker mass sweep"
    sweep:
      - {{dim: mass, path: chain.mass, logspace: [-1, 1, 3]}}
      - {{dim: mass, path: strikers.mass, logspace: [-1, 1, 3]}}
  paper_setting:
    description: "v0 sweep with the paper's method"
    method: {{integrator: gear4, dt: 1.0e-4, dt_natural: null}}
    sweep:
      - {{dim: v0, path: strikers.velocity, logspace: [-1, 1, 3]}}
  paper_setting_halved:
    description: "the fastest paper-method run at half the step"
    method: {{integrator: gear4, dt: 5.0e-5, dt_natural: null}}
    sweep:
      - {{dim: v0, path: strikers.velocity, values: [10.0]}}
{two_groups}""",
        encoding="utf-8",
    )
    return folder


def _two_striker_groups(dt_natural: float) -> str:
    """The two-striker exponent groups of the variant (see TWO_STRIKERS)."""
    return f"""  two_velocity:
    description: "two strikers, v0 sweep"
    {TWO_STRIKERS}
    sweep:
      - {{dim: v0, path: strikers.velocity, logspace: [-1, 1, 3]}}
  two_velocity_halved:
    description: "two strikers, the v0 = 1 run at half the step"
    {TWO_STRIKERS}
    method: {{dt_natural: {dt_natural / 2}}}
    sweep:
      - {{dim: v0, path: strikers.velocity, values: [1.0]}}
  two_stiffness:
    description: "two strikers, P sweep"
    {TWO_STRIKERS}
    sweep:
      - {{dim: P, path: law.P, logspace: [0, 2, 3]}}
  two_paper_setting:
    description: "two strikers, v0 sweep with the paper's method"
    {TWO_STRIKERS}
    method: {{integrator: gear4, dt: 1.0e-4, dt_natural: null}}
    sweep:
      - {{dim: v0, path: strikers.velocity, logspace: [-1, 1, 3]}}
  two_paper_setting_halved:
    description: "two strikers, the fastest paper-method run at half the step"
    {TWO_STRIKERS}
    method: {{integrator: gear4, dt: 5.0e-5, dt_natural: null}}
    sweep:
      - {{dim: v0, path: strikers.velocity, values: [10.0]}}
"""


def evaluate(folder: Path, ids: tuple[str, ...] = ALL) -> dict[str, ClaimResult]:
    """The claims ``ids`` evaluated on the scenario variants in ``folder`` (data under
    ``folder/data``); conservation claims narrowed to the variants' runs."""
    chosen = [c for c in CLAIMS if c.id in ids]
    chosen = [dataclasses.replace(c, needs=STEMS) if c.figure == "all" else c for c in chosen]
    assert {c.id for c in chosen} == set(ids)
    for name in ("paper", *STEMS):  # the figures' own modules beside the small scenario variants
        copy_module(FIGURES, name, folder)
    shutil.copy(PAPER_YAML, folder / "paper.yaml")
    results = evaluate_claims(Paths(folder / "data", folder / "out", folder), chosen)
    return {r.claim.id: r for r in results}


def _why(r: ClaimResult) -> str:
    m = r.measurement
    return f"{r.claim.id}: {r.status}; {m.note if m is not None else ''} {r.reason}"


def assert_status(results: dict[str, ClaimResult], ids: tuple[str, ...], status: str) -> None:
    for i in ids:
        assert results[i].status == status, _why(results[i])


@pytest.mark.parametrize("integrator, dt_natural", [("bm4", 0.02), ("gear4", 0.01)])
def test_control_the_intact_model_passes(tmp_path: Path, integrator: str, dt_natural: float) -> None:
    """The same variants with the model intact pass every claim the breakages below fail."""
    results = evaluate(write_scenarios(tmp_path, integrator, dt_natural, energy_tolerance=1.0))
    assert_status(results, ALL, "pass")


def test_wrong_force_exponent(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Bodies with n = 1.6 while the scenes say 1.5: the exponent claims and the travelling-wave
    C0' claim fail; energy and momentum are still conserved (of the n = 1.6 chain)."""
    right = chain.build_bodies

    def wrong(scene):
        bodies = right(scene)
        return dataclasses.replace(bodies, n=bodies.n + 0.1)

    monkeypatch.setattr(chain, "build_bodies", wrong)
    results = evaluate(write_scenarios(tmp_path))
    assert_status(results, (*EXPONENT_CLAIMS, TW_CLAIM), "fail")
    assert_status(results, (ENERGY_CLAIM, MOMENTUM_CLAIM), "pass")


def _wrong_gear(monkeypatch: pytest.MonkeyPatch, index: int, value: float) -> None:
    gear = integrators.INTEGRATORS["gear4"]
    coef = gear.coef_a.copy()
    coef[index] = value
    monkeypatch.setitem(integrators.INTEGRATORS, "gear4", dataclasses.replace(gear, coef_a=coef))


def test_wrong_gear_coefficient(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Gear corrector, velocity coefficient 3/4 -> 1, gear4 at 0.01 A/v0 (where the intact
    method passes, see the control): the energy drifts past 1e-6 and the travelling-wave
    comparison's error budget exceeds 1e-6."""
    _wrong_gear(monkeypatch, 1, 1.0)
    results = evaluate(
        write_scenarios(tmp_path, "gear4", 0.01, energy_tolerance=1.0), (TW_CLAIM, ENERGY_CLAIM)
    )
    assert_status(results, (TW_CLAIM, ENERGY_CLAIM), "fail")


def test_destabilising_gear_coefficient(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Gear corrector, x'''' coefficient 1/12 -> 1/2: the corrector is unstable, the engine
    stops the run at the first non-finite state, and the claims are not evaluated (a failure of
    the report), never passed."""
    _wrong_gear(monkeypatch, 4, 0.5)
    results = evaluate(
        write_scenarios(tmp_path, energy_tolerance=1.0), ("exponent-v0-hertz-paper-method", ENERGY_CLAIM)
    )
    for r in results.values():
        assert r.status == "not evaluated" and "non-finite" in r.reason, _why(r)


def test_too_large_step(tmp_path: Path) -> None:
    """bm4 at 0.18 A/v0, which the stability guard still accepts (for one striker; the
    two-striker groups, whose contacts vibrate faster, are left out): the energy drifts past 1e-6 and
    the travelling-wave comparison fails (its error budget, dominated by the measured step
    error, exceeds 1e-6)."""
    folder = write_scenarios(tmp_path, "bm4", 0.18, energy_tolerance=1.0, two_strikers=False)
    for stem in STEMS:
        for group in load_scenario(folder / f"{stem}.yaml").groups.values():
            for member in group.members:
                assert resolve_dt(member.scene) <= safe_dt(member.scene), member.scene.name
    results = evaluate(folder, (TW_CLAIM, ENERGY_CLAIM))
    assert_status(results, (TW_CLAIM, ENERGY_CLAIM), "fail")
