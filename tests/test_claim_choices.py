"""A claim's analysis choices: declared on the claim, and re-evaluated at other values from the
cached derived data alone (no simulation, no analysis)."""

from __future__ import annotations

import inspect

import numpy as np
import pytest
import xarray as xr

from pipeline.publish import claims as cl
from pipeline.workflow import stages

CHOSEN = ("fig3", "fig4")


@pytest.fixture(scope="module")
def cached(tmp_path_factory: pytest.TempPathFactory) -> stages.Paths:
    """Figs. 3 and 4 simulated and analysed once into a temporary data folder."""
    root = tmp_path_factory.mktemp("choices")
    paths = stages.Paths(root / "data", root / "out", stages.FIGURES)
    figures = stages.collection(paths)
    for name in CHOSEN:
        stages.load_derived(figures.get(name), paths)
    return paths


@pytest.fixture
def no_engine(monkeypatch: pytest.MonkeyPatch) -> None:
    """Any simulation or analysis from here on fails the test."""

    def refuse(*args: object, **kwargs: object) -> None:
        raise AssertionError("the engine (or an analysis) was called")

    for name in ("simulate_scenario", "analyse_figure", "run_scene"):
        monkeypatch.setattr(stages, name, refuse)


def _claims(paths: stages.Paths) -> dict[str, cl.Claim]:
    return {c.id: c for c in cl.found_claims(stages.collection(paths))}


def _derived(paths: stages.Paths, name: str):
    return stages.load_derived(stages.collection(paths).get(name), paths, compute=False)


def test_every_declared_choice_is_a_keyword_of_its_measure() -> None:
    """A choice names a keyword parameter of the measure it is declared for; its value is one
    of its reasonable values and it says why."""
    found = cl.found_claims(stages.collection(stages.Paths()))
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
    claim = _claims(stages.Paths())["fig4-secondary-detachment"]
    with pytest.raises(KeyError, match="no analysis choice"):
        claim.at(settle_tolerance=1e-4)


def test_fig4_detachment_reevaluated_at_other_trough_fractions(cached: stages.Paths, no_engine: None) -> None:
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
        assert r.status == ("pass" if abs(stored - 22.0) <= 1.5 else "fail")
        seen.append(stored)
    # a smaller fraction asks for a deeper trough: the secondary detaches later, never earlier
    assert seen == sorted(seen) and seen[0] < seen[-1]
    r = cl.evaluate_claim(claim, evidence, choices={"trough_fraction": 0.3})  # not stored: said so
    assert r.status == "not evaluated" and "no detachment stored at trough fraction 0.3" in r.reason


def test_fig3_transients_reevaluated_at_other_settle_tolerances(
    cached: stages.Paths, no_engine: None
) -> None:
    """The transient claims of Fig. 3 at other settle tolerances, recomputed from the stored
    speeds: at the declared tolerance the recomputed settled contacts are the stored ones; a
    tighter tolerance never settles earlier; the report's path (evaluate_claims from the cache
    only) gives the same verdicts as the declared evaluation."""
    ds = _derived(cached, "fig3")
    module = stages.collection(cached).get("fig3").module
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
    claim = _claims(stages.Paths())["fig3-single-transient"]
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
