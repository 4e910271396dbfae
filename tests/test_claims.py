"""Tests of the claim machinery (pipeline.claims) and the report (pipeline.report) for documented
disagreements with the paper (``Claim.differs`` / ``Claim.finding``), and of the measures that
read derived variables, on small hand-made datasets (no simulation)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from pipeline import claims as cl
from pipeline import report as rp
from pipeline import stages


def _measure(offset: float) -> cl.Measure:
    def measure(ev: cl.Evidence) -> cl.Measurement:
        return cl.Measurement(float(ev["fake"]["x"]) + offset, 0.1, "contacts", expected=22.0, tolerance=2.0,
                              note=f"x = {float(ev['fake']['x'])}")

    return measure


def _finding(offset: float) -> cl.Finding:
    def measure(ev: cl.Evidence) -> cl.Measurement:
        return cl.Measurement(float(ev["fake"]["x"]), 0.1, "contacts", expected=10.0 + offset, tolerance=2.0)

    return cl.Finding("x lies at the generation point", measure, cl.within_tolerance, "± 2 contacts")


def _claim(paper_offset: float, finding: cl.Finding | None, differs: str = "we find x elsewhere") -> cl.Claim:
    return cl.Claim("c", "fake", "words", _measure(paper_offset), cl.within_tolerance, "± 2", differs=differs,
                    finding=finding)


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
    path, ok = rp.write_results(results, stages.Paths(tmp_path / "data", tmp_path / "out"))
    text = path.read_text(encoding="utf-8")
    assert ok, "a documented difference whose finding holds is not a failure of the report"
    assert "### c: DIFFERS FROM PAPER (documented)" in text
    assert "**DIFFERS FROM PAPER (documented)**" in text
    assert "- **Differs from the paper (documented):** we find x elsewhere" in text
    assert "- **Our finding (holds):** x lies at the generation point" in text
    assert "- **Note:** x = 10.0" in text
    assert "1 differs from the paper in a documented way" in text
    bad = [cl.evaluate_claim(_claim(0.0, _finding(5.0)), EV)]
    _, ok = rp.write_results(bad, stages.Paths(tmp_path / "data", tmp_path / "out2"))
    assert not ok


def test_the_fig4_claim_documents_its_difference() -> None:
    claim = next(c for c in cl.CLAIMS if c.id == "fig4-second-slows")
    assert claim.differs and claim.finding is not None
    assert claim.expected_text == "the detachment contact"
    ds = xr.Dataset(
        {
            "primary": ("primary", ["21", "22"]),
            "speed_max_contact": (("gap", "primary"), [[-1, 10]]),
            "settled_contact": (("gap", "primary"), [[13, 22]]),
            "generation_contact": ("gap", [8.4]),
            "detachment_contact": ("gap", [22.8]),
        },
        coords={"gap": [0.0]},
    )
    r = cl.evaluate_claim(claim, cl.Evidence({"fig4": ds}))
    assert r.status == "differs" and r.finding_passed
    assert r.measurement.expected == pytest.approx(22.8) and r.finding.expected == pytest.approx(8.4)
    assert "fastest at contact 10" in r.measurement.note and "from contact 22" in r.measurement.note


def _fig3(amplitude: np.ndarray, speed: float, c0p: float) -> xr.Dataset:
    contacts = np.arange(amplitude.size)
    return xr.Dataset(
        {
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
    return {"law": {"P": 10.0, "n": n}, "chain": {"mass": 1.0, "grains": 100},
            "strikers": {"count": 1, "mass": 1.0, "velocity": 1.0}, "method": {"integrator": integrator}}


def _exponents(step_error: float) -> xr.Dataset:
    return xr.Dataset({"step_error_v0": ("n", [step_error])}, coords={"n": [1.5]})


def _tw_evidence(speed: float, exp_integrator: str = "bm4", step_error: float = 4e-9) -> cl.Evidence:
    from pipeline.chain import natural_scales
    from pipeline.scene import Law
    from pipeline.travelling_wave import speed_at_amplitude

    A = 0.2955
    c_tw = speed_at_amplitude(1.5, 10.0, 1.0, A)
    fig3 = _fig3(np.full(50, A), speed * c_tw, speed * c_tw / 10.0 ** 0.4)
    dt = 0.02 * natural_scales(Law(P=10.0, n=1.5), 1.0, 1.0).time
    raws = {"fig3": {"strikers": _raw(_scene(), dt)},
            "exponents": {"velocity": _raw(_scene(integrator=exp_integrator), dt)}}
    return cl.Evidence({"fig3": fig3, "exponents": _exponents(step_error)}, raws.__getitem__)


def test_travelling_wave_claim() -> None:
    claim = next(c for c in cl.CLAIMS if c.id == "single-c0-travelling-wave")
    assert claim.stems() == ("fig3", "exponents")
    assert cl.evaluate_claim(claim, _tw_evidence(1.0 + 1e-9)).status == "pass"
    assert cl.evaluate_claim(claim, _tw_evidence(1.0 + 1e-6)).status == "fail"  # outside the budget
    r = cl.evaluate_claim(claim, _tw_evidence(1.0, step_error=2e-6))  # budget too large to mean anything
    assert r.status == "fail" and r.measurement.tolerance > cl.TW_ERROR_BUDGET * r.measurement.expected
    r = cl.evaluate_claim(claim, _tw_evidence(1.0, exp_integrator="gear4"))  # step error not measured
    assert r.status == "not evaluated" and "no measured step error applies" in r.reason
