"""Tests of the claim machinery (pipeline.publish.claims) and the report (pipeline.publish.report) for documented
disagreements with the paper (``Claim.differs`` / ``Claim.finding``), and of the measures that
read derived variables, on small hand-made datasets (no simulation)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from figure_modules import figure_module
from pipeline.publish import claims as cl
from pipeline.publish import claims_record
from pipeline.publish import report as rp
from pipeline.workflow import targets
from pipeline.workflow.paths import Paths


def _figure_claims() -> list[cl.Claim]:
    """The claims of the paper's figures, as their modules define them."""
    papers = {f"fig{i}" for i in range(1, 8)}
    return [c for c in cl.found_claims(targets.collection(Paths())) if c.figure in papers]


def _measure(offset: float) -> cl.Measure:
    def measure(ds: xr.Dataset) -> cl.Measurement:
        return cl.Measurement(
            float(ds["x"]) + offset,
            0.1,
            "contacts",
            expected=22.0,
            tolerance=2.0,
            note=f"x = {float(ds['x'])}",
        )

    return measure


def _finding(offset: float) -> cl.Finding:
    def measure(ds: xr.Dataset) -> cl.Measurement:
        return cl.Measurement(float(ds["x"]), 0.1, "contacts", expected=10.0 + offset, tolerance=2.0)

    return cl.Finding(
        text="x lies at the generation point",
        measure=measure,
        check=cl.within_tolerance,
        tolerance_text="± 2 contacts",
    )


def _claim(paper_offset: float, finding: cl.Finding | None, differs: str = "we find x elsewhere") -> cl.Claim:
    return cl.Claim(
        id="c",
        figure="fake",
        paper_words="words",
        measure=_measure(paper_offset),
        check=cl.within_tolerance,
        tolerance_text="± 2",
        differs=differs,
        finding=finding,
    )


EV = cl.Evidence({"fake": xr.Dataset({"x": ((), 10.0)})})


def test_documented_difference_statuses() -> None:
    # x = 10 against the paper's 22: the paper's words fail
    assert cl.evaluate_claim(_claim(0.0, _finding(0.0)), EV).status == "differs"
    assert cl.evaluate_claim(_claim(0.0, None), EV).status == "differs"
    r = cl.evaluate_claim(_claim(0.0, _finding(5.0)), EV)  # our own finding fails too
    assert r.status == "fail" and "finding fails" in r.reason and r.finding_passed is False
    r = cl.evaluate_claim(_claim(12.0, _finding(0.0)), EV)  # the paper's words hold after all
    assert r.status == "pass" and "no longer applies" in r.reason
    assert cl.evaluate_claim(_claim(0.0, _finding(0.0), differs=""), EV).status == "fail"


def test_documented_difference_in_the_report(tmp_path: Path) -> None:
    results = [cl.evaluate_claim(_claim(0.0, _finding(0.0)), EV)]
    path, ok = rp.write_results(results, Paths(tmp_path / "data", tmp_path / "out"))
    text = path.read_text(encoding="utf-8")
    assert ok, "a documented difference whose finding holds is not a failure of the report"
    assert "### c: DIFFERS FROM PAPER (documented)" in text
    assert "**DIFFERS FROM PAPER (documented)**" in text
    assert "- **Differs from the paper (documented):** we find x elsewhere" in text
    assert "- **Our finding (holds):** x lies at the generation point" in text
    assert "- **Note:** x = 10.0" in text
    assert "1 differs from the paper in a documented way" in text
    bad = [cl.evaluate_claim(_claim(0.0, _finding(5.0)), EV)]
    _, ok = rp.write_results(bad, Paths(tmp_path / "data", tmp_path / "out2"))
    assert not ok


def test_the_fig4_claim_documents_its_difference() -> None:
    claim = next(c for c in _figure_claims() if c.id == "fig4-second-slows")
    assert claim.differs and claim.finding is not None
    assert claim.expected_text == "the detachment contact"
    ds = xr.Dataset(
        {
            "primary": ("primary", ["21", "22"]),
            "speed_max_contact": (("gap", "primary"), [[-1, 10]]),
            "settled_contact": (("gap", "primary"), [[13, 22]]),
            "generation_contact": ("gap", [8.4]),
            "first_resolved_contact": ("gap", [13]),
            "detachment_contact": ("gap", [22.8]),
            "detachment_contact_by_fraction": (("gap", "trough_fraction"), [[17.3, 20.0, 22.8, 24.6]]),
        },
        coords={"gap": [0.0], "trough_fraction": [0.5, 0.25, 0.1, 0.05]},
    )
    r = cl.evaluate_claim(claim, cl.Evidence({"fig4": ds}))
    assert r.status == "differs" and r.finding_passed
    # literal reading: tolerance = resolution + the detachment's move over the trough fractions
    assert r.measurement.expected == pytest.approx(22.8) and r.measurement.tolerance == pytest.approx(
        1.0 + 5.5
    )
    # our finding: inside [generation - 0.1 - 1, first resolved + 1]
    assert r.finding.lower == pytest.approx(8.4 - 1.1) and r.finding.upper == pytest.approx(14.0)
    assert "post hoc" in claim.finding.text
    assert "fastest at contact 10" in r.measurement.note and "from contact 22" in r.measurement.note
    late = ds.assign(speed_max_contact=(("gap", "primary"), [[-1, 15]]))  # after the secondary is resolved
    r = cl.evaluate_claim(claim, cl.Evidence({"fig4": late}))
    assert r.status == "fail" and r.finding_passed is False
    at_detachment = ds.assign(speed_max_contact=(("gap", "primary"), [[-1, 21]]))  # the paper's words hold
    assert cl.evaluate_claim(claim, cl.Evidence({"fig4": at_detachment})).status == "pass"


def _claim_by_id(claim_id: str) -> cl.Claim:
    return next(c for c in _figure_claims() if c.id == claim_id)


def _fig1(t21: np.ndarray, t22: np.ndarray, dt: float = 1e-4) -> cl.Evidence:
    ds = xr.Dataset(
        {
            "arrival_time": (("soliton", "contact"), np.vstack([t21, t22])),
            "c0_prime": ("soliton", [0.88, 0.77]),
        },
        coords={"soliton": ["21", "22"], "contact": np.arange(t21.size)},
        attrs={"dt": dt, "fit_window": 10},
    )
    return cl.Evidence({"fig1": ds})


def test_fig1_two_solitons_need_distinct_tracks_with_a_growing_delay() -> None:
    claim = _claim_by_id("fig1-two-solitons")
    j = np.arange(40, dtype=float)
    t21 = j / 2.1
    assert cl.evaluate_claim(claim, _fig1(t21, 1.0 + j / 1.9)).status == "pass"
    r = cl.evaluate_claim(claim, _fig1(t21, 1.0 + t21))  # a constant delay: the same speed
    assert r.status == "fail"
    assert cl.evaluate_claim(claim, _fig1(t21, 1.0 + j / 2.2)).status == "fail"  # a shrinking delay
    assert (
        cl.evaluate_claim(claim, _fig1(t21, t21 + j * 1e-3)).status == "fail"
    )  # the same pulse at contact 0
    short = np.where(j < 15, 1.0 + j / 1.9, np.nan)  # 15 shared contacts < 2 fit windows
    r = cl.evaluate_claim(claim, _fig1(t21, short))
    assert r.status == "fail" and "shared contacts" in r.measurement.note


def _fig2(c: np.ndarray, u: float = 1e-6, ratio: float = 0.02) -> cl.Evidence:
    k = c.shape[0]
    ds = xr.Dataset(
        {
            "c0_prime": (("strikers", "generation"), c),
            "c0_prime_uncertainty": (("strikers", "generation"), np.where(np.isfinite(c), u, np.nan)),
            "settle_to_gap": (("strikers", "generation"), np.where(np.isfinite(c), ratio, np.nan)),
            "grains": ("strikers", np.full(k, 300)),
        },
        coords={"strikers": np.arange(1, k + 1), "generation": np.arange(1, k + 1)},
        attrs={
            "max_settle_to_gap": ratio,
            "settle_to_gap_limit": 0.05,
            "max_abs_settle": 1e-4,
            "fit_window": 30,
        },
    )
    return cl.Evidence({"fig2": ds})


def _hierarchy(k: int = 10) -> np.ndarray:
    """C0'(k, q): leading value rising with k, falling with q; NaN for q > k."""
    c = np.full((k, k), np.nan)
    for i in range(k):
        c[i, : i + 1] = 0.84 + 0.01 * i - 0.02 * np.arange(i + 1)
    return c


def test_fig2_leading_coefficient_grows_with_k() -> None:
    claim = _claim_by_id("fig2-leading-grows")
    r = cl.evaluate_claim(claim, _fig2(_hierarchy()))
    assert r.status == "pass" and r.measurement.unit == "σ"
    assert r.measurement.value == pytest.approx(0.01 / (np.sqrt(2) * 1e-6))
    c = _hierarchy()
    c[6, 0] = c[5, 0]  # k = 7 no larger than k = 6
    assert cl.evaluate_claim(claim, _fig2(c)).status == "fail"
    c = _hierarchy()
    c[6, 0] = c[5, 0] + 2e-6  # larger, but by less than 3 sigma
    assert cl.evaluate_claim(claim, _fig2(c)).status == "fail"
    c = _hierarchy()
    c[3, 0] = np.nan  # a soliton not found fails, never skipped
    assert cl.evaluate_claim(claim, _fig2(c)).status == "fail"
    assert cl.evaluate_claim(claim, _fig2(_hierarchy(5))).status == "not evaluated"  # k = 1..5 only


def test_fig2_hierarchy_for_every_k() -> None:
    claim = _claim_by_id("fig2-hierarchy")
    r = cl.evaluate_claim(claim, _fig2(_hierarchy()))
    assert r.status == "pass" and "45 consecutive pairs" in r.measurement.note
    c = _hierarchy()
    c[8, 5] = c[8, 4] + 1e-3  # (9,6) above (9,5)
    assert cl.evaluate_claim(claim, _fig2(c)).status == "fail"
    c = _hierarchy()
    c[9, 9] = np.nan
    assert cl.evaluate_claim(claim, _fig2(c)).status == "fail"


def test_fig2_settled() -> None:
    claim = _claim_by_id("fig2-settled")
    r = cl.evaluate_claim(claim, _fig2(_hierarchy(), ratio=0.0204))
    assert r.status == "pass" and r.measurement.upper == 0.05
    assert cl.evaluate_claim(claim, _fig2(_hierarchy(), ratio=0.3)).status == "fail"


def _fig3(amplitude: np.ndarray, speed: float, c0p: float) -> xr.Dataset:
    """Fig. 3's derived data of soliton 11 (its window amplitude as fig3's analysis computes it)."""
    from pipeline.analysis.speed_amplitude import window_amplitude
    from pipeline.analysis.travelling_wave import speed_at_amplitude

    contacts = np.arange(amplitude.size)
    a, sa = window_amplitude(amplitude, contacts, 10, 39)
    return xr.Dataset(
        {
            "window_amplitude": ("soliton", [a]),
            "window_amplitude_std": ("soliton", [sa]),
            "travelling_wave_speed": ("soliton", [speed_at_amplitude(1.5, 10.0, 1.0, a)]),
            "peak_amplitude": (("soliton", "contact"), amplitude[None, :]),
            "asymptotic_speed": ("soliton", [speed]),
            "c0_prime": ("soliton", [c0p]),
            "c0_prime_stderr": ("soliton", [1e-9]),
            "c0_prime_settle": ("soliton", [-1e-9]),
            "fit_first_contact": ("soliton", [10]),
            "fit_last_contact": ("soliton", [39]),
        },
        coords={"soliton": ["11"], "contact": contacts},
    )


def _raw(scene: dict, dt: float) -> xr.Dataset:
    import json

    return xr.Dataset({"run_scene_json": ("member", [json.dumps(scene)]), "run_dt": ("member", [dt])})


def _scene(n: float = 1.5, integrator: str = "bm4") -> dict:
    return {
        "law": {"P": 10.0, "n": n},
        "chain": {"mass": 1.0, "grains": 100},
        "strikers": {"count": 1, "mass": 1.0, "velocity": 1.0},
        "method": {"integrator": integrator},
    }


def _exponents(step_error: float) -> xr.Dataset:
    return xr.Dataset({"step_error_v0": ("n", [step_error])}, coords={"n": [1.5]})


def _tw_evidence(speed: float, exp_integrator: str = "bm4", step_error: float = 4e-9) -> cl.Evidence:
    from pipeline.analysis.travelling_wave import speed_at_amplitude
    from pipeline.engine.chain import natural_scales
    from pipeline.scenes.model import Law

    A = 0.2955
    c_tw = speed_at_amplitude(1.5, 10.0, 1.0, A)
    fig3 = _fig3(np.full(50, A), speed * c_tw, speed * c_tw / 10.0**0.4)
    dt = 0.02 * natural_scales(Law(P=10.0, n=1.5), 1.0, 1.0).time
    raws = {
        "fig3": {"strikers": _raw(_scene(), dt)},
        "exponents": {"velocity": _raw(_scene(integrator=exp_integrator), dt)},
    }
    return cl.Evidence({"fig3": fig3, "exponents": _exponents(step_error)}, raws.__getitem__)


def test_travelling_wave_claim() -> None:
    claim = next(c for c in _figure_claims() if c.id == "single-c0-travelling-wave")
    assert claim.stems() == ("fig3", "exponents")
    assert cl.evaluate_claim(claim, _tw_evidence(1.0 + 1e-9)).status == "pass"
    assert cl.evaluate_claim(claim, _tw_evidence(1.0 + 1e-6)).status == "fail"  # outside the budget
    r = cl.evaluate_claim(claim, _tw_evidence(1.0, step_error=2e-6))  # budget too large to mean anything
    assert (
        r.status == "fail"
        and r.measurement.tolerance > figure_module("fig3").claims.TW_ERROR_BUDGET * r.measurement.expected
    )
    r = cl.evaluate_claim(claim, _tw_evidence(1.0, exp_integrator="gear4"))  # step error not measured
    assert r.status == "not evaluated" and "no measured step error applies" in r.reason


def test_report_writes_claims_json_and_html(tmp_path: Path) -> None:
    """Beside the Markdown report: claims.json (status, value, tolerance -- a bound's margin when
    the claim has no tolerance) and the same report as HTML, its claim anchors kept."""
    bound = cl.Claim(
        id="b",
        figure="fake",
        paper_words="words",
        measure=lambda ds: cl.Measurement(0.25, 0.01, upper=1.0),
        check=cl.in_bounds,
        tolerance_text="≤ 1",
    )
    results = [cl.evaluate_claim(_claim(0.0, _finding(0.0)), EV), cl.evaluate_claim(bound, EV)]
    out = Paths(tmp_path / "data", tmp_path / "out")
    rp.write_results(results, out)
    record = {c["id"]: c for c in claims_record.read_claims(out.out / claims_record.CLAIMS_NAME)}
    assert (
        record["c"]["status"] == "differs"
        and record["c"]["value"] == 10.0
        and record["c"]["tolerance"] == 2.0
    )
    assert (
        record["b"]["status"] == "pass" and record["b"]["tolerance"] == 0.75 and record["b"]["upper"] == 1.0
    )
    text = (out.out / rp.HTML_REPORT_NAME).read_text(encoding="utf-8")
    assert f'<a id="{rp.anchor("c")}"></a>' in text and "<table>" in text and "<h3>" in text


def test_the_worst_agreement_is_the_furthest_in_units_of_its_uncertainty() -> None:
    value, expected = np.array([1.0, 1.3, 2.0]), np.array([1.0, 1.0, 1.0])
    k, z = cl.worst_agreement(value, expected, np.array([0.1, 0.1, 10.0]))
    assert k == 1 and z == pytest.approx([0.0, 3.0, 0.1])  # the largest difference is not the worst
    assert cl.worst_agreement(value, expected, np.full(3, np.nan))[0] == 0


def test_the_least_significant_difference_sets_the_margin_and_a_missing_one_fails() -> None:
    d, s = np.array([0.5, 0.2, 1.0]), np.array([0.1, 0.1, 0.01])
    m = cl.least_significant(d, s, ["a", "b", "c"], "pairs", 3.0)
    assert m.value == pytest.approx(2.0) and m.lower == 3.0 and not cl.exceeds_lower(m)
    assert "least significant b" in m.note
    m = cl.least_significant(np.array([0.5, np.nan]), np.array([0.1, 0.1]), ["a", "b"], "pairs", 3.0)
    assert np.isnan(m.value) and "undefined for b" in m.note and not cl.exceeds_lower(m)
