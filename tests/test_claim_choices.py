"""A claim's analysis choices: declared on the claim, and re-evaluated at other values from the
cached derived data alone (no simulation, no analysis)."""

from __future__ import annotations

import dataclasses
import inspect

import numpy as np
import pytest
import xarray as xr

from pipeline.publish import claims as cl
from pipeline.workflow import runs, stages, targets
from pipeline.workflow.paths import FIGURES, Paths

CHOSEN = ("fig3", "fig4", "fig5")


@pytest.fixture(scope="module")
def cached(tmp_path_factory: pytest.TempPathFactory) -> Paths:
    """Figs. 3, 4 and 5 simulated and analysed once into a temporary data folder."""
    root = tmp_path_factory.mktemp("choices")
    paths = Paths(root / "data", root / "out", FIGURES)
    figures = targets.collection(paths)
    for name in CHOSEN:
        stages.load_derived(figures.get(name), paths)
    return paths


@pytest.fixture
def no_engine(monkeypatch: pytest.MonkeyPatch) -> None:
    """Any simulation or analysis from here on fails the test."""

    def refuse(*args: object, **kwargs: object) -> None:
        raise AssertionError("the engine (or an analysis) was called")

    for module, name in ((stages, "simulate_scenario"), (stages, "analyse_figure"), (runs, "run_scene")):
        monkeypatch.setattr(module, name, refuse)


def _claims(paths: Paths) -> dict[str, cl.Claim]:
    return {c.id: c for c in cl.found_claims(targets.collection(paths))}


def _derived(paths: Paths, name: str):
    return stages.load_derived(targets.collection(paths).get(name), paths, compute=False)


def test_every_declared_choice_is_a_keyword_of_its_measure() -> None:
    """A choice names a keyword parameter of the measure it is declared for; its value is one
    of its reasonable values and it says why."""
    found = cl.found_claims(targets.collection(Paths()))
    assert any(c.choices for c in found)
    for c in found:
        for measure, choices in (
            (c.measure, c.choices),
            *(((c.finding.measure, c.finding.choices),) if c.finding else ()),
        ):
            params = inspect.signature(measure).parameters
            for name, choice in choices.items():
                assert name in params and params[name].kind is inspect.Parameter.KEYWORD_ONLY, (c.id, name)
                assert choice.value in choice.values and len(choice.values) >= 3 and choice.reason, (
                    c.id,
                    name,
                )


def test_a_choice_value_outside_its_values_is_refused() -> None:
    with pytest.raises(ValueError, match="not among its values"):
        cl.Choice(value=0.2, values=(0.1, 0.3), reason="r")
    claim = _claims(Paths())["fig4-secondary-detachment"]
    with pytest.raises(KeyError, match="no analysis choice"):
        claim.at(settle_tolerance=1e-4)


def test_fig4_detachment_reevaluated_at_other_trough_fractions(cached: Paths, no_engine: None) -> None:
    """fig4-secondary-detachment at every trough fraction of its declared range, from the cached
    derived dataset: the value is the stored detachment contact at that fraction, the verdict
    follows from it, and the declared value gives the claim's own result."""
    claim = _claims(cached)["fig4-secondary-detachment"]
    evidence = cl.Evidence({"fig4": _derived(cached, "fig4")})
    ds = evidence["fig4"].sel(gap=0.0)
    declared = cl.evaluate_claim(claim, evidence)
    assert declared.measurement.value == float(ds["detachment_contact"])  # the analysis's own number
    assert str(int(ds["detachment_first_contact"])) in declared.measurement.note
    seen = []
    for f in claim.choices["trough_fraction"].values:
        r = cl.evaluate_claim(claim, evidence, choices={"trough_fraction": f})
        stored = float(ds["detachment_contact_by_fraction"].sel(trough_fraction=f))
        assert r.measurement.value == stored
        m = r.measurement
        assert r.status == ("pass" if m.lower <= stored <= m.upper else "fail")
        seen.append(stored)
    # a smaller fraction asks for a deeper trough: the secondary detaches later, never earlier
    assert seen == sorted(seen) and seen[0] < seen[-1]
    r = cl.evaluate_claim(claim, evidence, choices={"trough_fraction": 0.3})  # not stored: said so
    assert r.status == "not evaluated" and "no detachment stored at trough fraction 0.3" in r.reason


def test_fig3_transients_reevaluated_at_other_settle_tolerances(cached: Paths, no_engine: None) -> None:
    """The transient claims of Fig. 3 at other settle tolerances, recomputed from the stored
    speeds: at the declared tolerance the recomputed settled contacts are the stored ones; a
    tighter tolerance never settles earlier; the report's path (evaluate_claims from the cache
    only) gives the same verdicts as the declared evaluation."""
    ds = _derived(cached, "fig3")
    module = targets.collection(cached).get("fig3").module.claims  # its measures
    for label in ds["soliton"].values:
        stored = int(ds.sel(soliton=label)["settled_contact"])
        assert module.settled(ds, str(label), module.SETTLE.value) == stored, label
    claims = _claims(cached)
    ids = ("fig3-single-transient", "fig3-multi-transient", "fig3-multi-trend")
    results = cl.evaluate_claims(cached, [claims[i] for i in ids], compute=False)
    evidence = cl.Evidence({"fig3": ds})
    for claim, r in zip((claims[i] for i in ids), results):
        assert r.status == cl.evaluate_claim(claim, evidence).status != "not evaluated"
    single = claims["fig3-single-transient"]
    tolerances = sorted(single.choices["settle_tolerance"].values, reverse=True)
    contacts = [
        cl.evaluate_claim(single, evidence, choices={"settle_tolerance": t}).measurement.value
        for t in tolerances
    ]
    assert contacts == sorted(contacts)  # tighter: settles at the same contact or later
    for t in tolerances:
        m = cl.evaluate_claim(
            claims["fig3-multi-transient"], evidence, choices={"settle_tolerance": t}
        ).measurement
        j = [module.settled(ds, k, t) for k in ("11", "21", "22")]
        assert m.value == pytest.approx(min(j[1], j[2]) / j[0], rel=1e-15)


def test_the_measures_read_nothing_but_the_dataset() -> None:
    """A re-evaluation needs no data folder at all: the derived dataset is the whole input."""
    claim = _claims(Paths())["fig3-single-transient"]
    contacts = np.arange(40)
    speed = np.where(contacts < 1, np.nan, 1.0 + 0.05 * np.exp(-contacts / 3.0))
    ds = xr.Dataset(
        {
            "speed": (("soliton", "contact"), speed[None, :]),
            "asymptotic_speed": ("soliton", [1.0]),
            "fit_last_contact": ("soliton", [39]),
        },
        coords={"soliton": ["11"], "contact": contacts},
    )
    at = {
        t: cl.evaluate_claim(claim, cl.Evidence({"fig3": ds}), choices={"settle_tolerance": t})
        for t in (1e-3, 1e-4)
    }
    # |0.05 exp(-j/3)| <= tol from j = 3 ln(50) = 11.7 (1e-3) and 3 ln(500) = 18.6 (1e-4) on
    assert at[1e-3].measurement.value == 12 and at[1e-4].measurement.value == 19


def test_robustness_from_the_cache_alone(cached: Paths, no_engine: None) -> None:
    """The report's evaluation (cache only) varies every declared choice of Figs. 3 and 4's claims
    without running anything; fig4-secondary-detachment is fragile exactly at the trough
    fractions whose stored detachment contact lies outside its tolerance, and every trial at a
    declared value repeats the claim's own status."""
    claims = _claims(cached)
    chosen = [c for c in claims.values() if c.figure in CHOSEN]
    results = {r.claim.id: r for r in cl.evaluate_claims(cached, chosen, compute=False)}
    for r in results.values():
        rob = r.robustness
        assert (rob is None) == (r.status == "not evaluated"), r.claim.id
        if rob is None:
            continue
        assert rob.status == r.status, r.claim.id
        declared = report_choices(r.claim)
        assert len(rob.trials) == sum(len(c.values) for c in declared.values()), r.claim.id
        for t in rob.trials:
            if declared[t.choice].value == t.value:
                assert t.status == r.status, (r.claim.id, t)
    detach = results["fig4-secondary-detachment"]
    ds = _derived(cached, "fig4").sel(gap=0.0)
    m = detach.measurement
    outside = {
        f
        for f in detach.claim.choices["trough_fraction"].values
        if not m.lower <= float(ds["detachment_contact_by_fraction"].sel(trough_fraction=f)) <= m.upper
    }
    assert detach.status == "pass"
    assert detach.robustness.verdict == ("fragile" if outside else "robust")
    assert {t.value for t in detach.robustness.flips} == outside


def report_choices(claim: cl.Claim) -> dict[str, cl.Choice]:
    return {**claim.choices, **(claim.finding.choices if claim.finding else {})}


def _dataset_claim(check_value: float) -> tuple[cl.Claim, cl.Evidence]:
    """A claim whose measure reads a stored series along a choice axis ``x``: it passes where
    the stored value is at most 1."""

    def measure(ds: xr.Dataset, *, x: float) -> cl.Measurement:
        return cl.Measurement(float(ds["y"].sel(x=x)), 0.0, upper=1.0)

    choice = cl.Choice(value=1.0, values=(0.5, 1.0, 2.0), reason="r")
    claim = cl.Claim(
        id="c", paper_words="w", measure=measure, check=cl.in_bounds, tolerance_text="t",
        choices={"x": choice}, figure="f", kind="physics",
    )  # fmt: skip
    ds = xr.Dataset({"y": ("x", [0.5, 0.9, check_value])}, coords={"x": [0.5, 1.0, 2.0]})
    return claim, cl.Evidence({"f": ds})


@pytest.mark.parametrize("stored, verdict", [(0.95, "robust"), (1.5, "fragile")])
def test_robustness_verdict_follows_the_stored_values(stored: float, verdict: str) -> None:
    claim, evidence = _dataset_claim(stored)
    rob = cl.robustness(claim, evidence)
    assert rob.verdict == verdict and [t.status for t in rob.trials][:2] == ["pass", "pass"]
    assert [t.value for t in rob.flips] == ([2.0] if verdict == "fragile" else [])


def test_a_documented_difference_that_holds_at_some_value_is_ambiguous() -> None:
    """A "differs" claim whose paper words hold at one declared value is ambiguous (the
    difference does not stand), and one whose words fail at every value stays robust."""
    claim, evidence = _dataset_claim(1.5)
    claim = dataclasses.replace(claim, differs="d", check=lambda m: m.value > 1.2)
    assert cl.evaluate_claim(claim, evidence).status == "differs"
    rob = cl.robustness(claim, evidence)
    assert rob.verdict == "ambiguous" and [(t.value, t.status) for t in rob.flips] == [(2.0, "pass")]
    never = dataclasses.replace(claim, check=lambda m: m.value > 2.0)
    assert cl.robustness(never, evidence).verdict == "robust"


def test_fig5_settling_reevaluated_at_other_settle_tolerances(cached: Paths, no_engine: None) -> None:
    """Fig. 5's settled contacts recomputed from the stored per-contact speeds: the analysis's own
    numbers at its tolerance, never earlier at a tighter one; fig5-settling-longer is evaluated at
    every declared tolerance from the cache alone, its value the largest fall of the recomputed
    settled contacts."""
    ds = _derived(cached, "fig5")
    module = targets.collection(cached).get("fig5").module.settling  # its settled contacts
    stored = np.asarray(ds["settled_contact"].values)
    assert np.array_equal(module.settled_contacts(ds, 1e-3 * (1 + 1e-12)), stored)  # the recomputation itself
    assert module.settled_single(ds, 1e-3 * (1 + 1e-12)) == int(ds["settled_contact_single"])
    claim = _claims(cached)["fig5-settling-longer"]
    tolerances = sorted(claim.choices["settle_tolerance"].values, reverse=True)
    previous = None
    for t in tolerances:
        s = module.settled_contacts(ds, t)
        if previous is not None:
            assert np.all(s[previous >= 0] >= previous[previous >= 0])  # tighter: never settles earlier
        previous = s
        r = cl.evaluate_claim(claim, cl.Evidence({"fig5": ds}), choices={"settle_tolerance": t})
        assert r.measurement.value == float(np.min(np.diff(s, axis=0)))
