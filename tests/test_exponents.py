"""Tests of the exponent study (pipeline.analysis.exponents and figures/exponents/), the claims
(pipeline.publish.claims) and the replication report (pipeline.publish.report).

Units are the project's (m = 1, P = 10, 2R = 1; speeds in grain diameters per time unit).
"""

from __future__ import annotations

import math
import os
import re
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from scipy import stats

from figure_modules import figure_module
from pipeline.analysis import exponents as ex
from pipeline.publish import claims as cl
from pipeline.publish import report as rp
from pipeline.scenes.loading import load_scenario_text
from pipeline.store.variables import apply_declared
from pipeline.workflow import stages, targets
from pipeline.workflow.paths import FIGURES, REPO, Paths

PAPER_NAME = "multisoliton-granular-chain.txt"
PAPER = (
    Path(os.environ["PAPER_TEXT"])
    if os.environ.get("PAPER_TEXT")
    else REPO.parent / "shared" / "paper" / PAPER_NAME
)
"""The paper's text (not distributed with the code: it is the publisher's): ``$PAPER_TEXT``, else
``../shared/paper/`` beside the repository."""


# ------------------------------------------------------------------------------ fits


def test_power_law_exact_data_gives_exponent_to_rounding():
    x = np.logspace(-6, 1, 8)
    fit = ex.fit_power_law(x, 0.84 * 10**0.4 * x**0.2)
    assert abs(fit.exponent - 0.2) < 1e-14
    assert fit.exponent_se < 1e-14
    assert fit.prefactor == pytest.approx(0.84 * 10**0.4, rel=1e-13)
    assert fit.log_range == pytest.approx(7 * math.log(10))
    assert fit.points == 8


def test_power_law_standard_error_is_correct_on_noisy_synthetic_data():
    """ln y = a + p ln x + N(0, s^2): over many realisations the fitted exponents scatter by the
    textbook s / sqrt(Sxx), the reported standard error estimates it without bias (in the mean
    of its square) and p +- t_{0.975, N-2} SE covers the true p 95 % of the time."""
    rng = np.random.default_rng(20030607)
    x = np.logspace(-4, 3, 8)
    lx = np.log(x)
    p_true, s, reps = 0.2, 0.01, 4000
    true_se = s / math.sqrt(np.sum((lx - lx.mean()) ** 2))
    fits = [
        ex.fit_power_law(x, 2.0 * x**p_true * np.exp(s * rng.standard_normal(x.size))) for _ in range(reps)
    ]
    p = np.array([f.exponent for f in fits])
    se = np.array([f.exponent_se for f in fits])
    assert abs(p.mean() - p_true) < 4 * true_se / math.sqrt(reps)
    assert np.std(p, ddof=1) == pytest.approx(true_se, rel=0.05)
    assert math.sqrt(np.mean(se**2)) == pytest.approx(true_se, rel=0.05)
    t = stats.t.ppf(0.975, x.size - 2)
    coverage = np.mean(np.abs(p - p_true) <= t * se)
    assert coverage == pytest.approx(0.95, abs=0.015)


def test_leading_arrivals_takes_the_first_peak_of_each_contact_and_ignores_padding():
    contact = np.array([16, 15, 15, 16, np.nan, 17], dtype=float)
    time = np.array([9.0, 2.0, 1.0, 1.5, np.nan, 2.0])
    j, t = ex.leading_arrivals(contact, time)
    assert j.tolist() == [15, 16, 17]
    assert t.tolist() == [1.0, 1.5, 2.0]


def test_step_error_and_tolerance():
    assert ex.step_error(1.0 + 1e-9, 1.0) == pytest.approx(2e-9)
    # 3 eps / L + 3 SE, with eps floored at 1e-13
    assert ex.exponent_tolerance(4e-9, 16.0, 1e-16) == pytest.approx(3 * 4e-9 / 16 + 3e-16)
    assert ex.exponent_tolerance(0.0, 10.0, 0.0) == pytest.approx(3e-14)
    assert ex.exponent_tolerance(math.nan, 10.0, 0.0) == math.inf


def test_the_largest_step_error_is_taken_over_the_matched_members():
    c = np.array([1.0, 2.0 * (1 + 1e-6), 3.0])
    c_half = np.array([2.0, 1.0 + 1e-9])  # member 0 of the half-step sweep reruns member 1
    assert ex.largest_step_error(c, c_half, [(1, 0), (0, 1)]) == pytest.approx(2e-6, rel=1e-6)


def test_a_table_of_fitted_laws_has_one_row_per_law_and_the_laws_tolerance():
    x = np.geomspace(0.1, 10.0, 5)
    laws = [
        ex.FittedLaw("v0_n1.5", "v0", 1.5, "bm4", 0.2, ex.fit_power_law(x, 2.0 * x**0.2), 1e-9),
        ex.FittedLaw("P_n1.5", "P", 1.5, "bm4", 0.4, ex.fit_power_law(x, x**0.4), 0.0),
    ]
    cols = ex.fit_columns(laws)
    assert cols["exponent"] == pytest.approx([0.2, 0.4], abs=1e-14)
    assert cols["fit_prefactor"] == pytest.approx([2.0, 1.0])
    assert cols["fit_points"] == [5, 5] and cols["fit_variable"] == ["v0", "P"]
    L = math.log(100.0)
    assert cols["exponent_tolerance"][0] == pytest.approx(3 * 1e-9 / L + 3 * laws[0].fit.exponent_se)
    assert cols["exponent_tolerance"][1] == pytest.approx(3 * ex.EPS_FLOOR / L + 3 * laws[1].fit.exponent_se)


# ------------------------------------------------------------------------------ a real sweep

SMALL = """
extends: paper.yaml
title: "small exponent sweep (test)"
defaults:
  chain: {grains: 24}
  stop: {front_contact: 20, time: 1.0e9}
  record:
    peaks: {contacts: {first: 12, last: 20}, threshold: 1.0e-2}
scenes:
  velocity:
    sweep:
      - {dim: n, path: law.n, values: [1.5, 2.0]}
      - {dim: v0, path: strikers.velocity, logspace: [-4, 0, 3]}
  velocity_halved:
    method: {dt_natural: 0.01}
    sweep:
      - {dim: n, path: law.n, values: [1.5, 2.0]}
      - {dim: v0, path: strikers.velocity, values: [1.0]}
  stiffness:
    sweep:
      - {dim: P, path: law.P, logspace: [-1, 3, 3]}
  mass:
    sweep:
      - {dim: mass, path: chain.mass, logspace: [-1, 1, 3]}
      - {dim: mass, path: strikers.mass, logspace: [-1, 1, 3]}
  paper_setting:
    method: {integrator: gear4, dt: 2.0e-4, dt_natural: null}
    sweep:
      - {dim: v0, path: strikers.velocity, values: [0.1, 1.0, 10.0]}
  paper_setting_halved:
    method: {integrator: gear4, dt: 1.0e-4, dt_natural: null}
    sweep:
      - {dim: v0, path: strikers.velocity, values: [10.0]}
"""


@pytest.fixture(scope="module")
def small_derived(tmp_path_factory: pytest.TempPathFactory) -> xr.Dataset:
    scenario = load_scenario_text(SMALL, "exponents.yaml", FIGURES)
    root = tmp_path_factory.mktemp("exponents")
    raws = stages.simulate_scenario(scenario, Paths(root / "data", root / "out"))
    figure = figure_module("exponents")
    return apply_declared(figure.analyse(raws), figure.VARIABLES, "figures/exponents/analysis.py")


def test_real_sweep_gives_one_fifth_within_the_stated_tolerance(small_derived: xr.Dataset):
    row = small_derived.sel(fit="v0_n1.5")
    assert float(row.exponent_expected) == pytest.approx(0.2, abs=1e-15)
    tol = float(row.exponent_tolerance)
    assert 1e-14 < tol < 1e-6  # derived from a measured step error of ~1e-9 over 5 decades
    assert abs(float(row.exponent) - 0.2) <= tol
    measured = figure_module("exponents").claims.exponent_measure("v0_n1.5")(small_derived)
    assert cl.within_tolerance(measured)


def test_real_sweep_other_laws_and_a_check_that_fails(small_derived: xr.Dataset):
    for fit, law in (("v0_n2", 1 / 3), ("P_n1.5", 0.4), ("mass_n1.5", -0.4), ("v0_n1.5_gear4", 0.2)):
        row = small_derived.sel(fit=fit)
        assert abs(float(row.exponent) - law) <= float(row.exponent_tolerance), fit
    # the n = 2 speeds checked against the Hertz law: the check must fail (wrong n in the law)
    row = small_derived.sel(fit="v0_n2")
    wrong = cl.Measurement(
        float(row.exponent), float(row.exponent_se), expected=0.2, tolerance=float(row.exponent_tolerance)
    )
    assert not cl.within_tolerance(wrong)
    assert np.all(np.isfinite(small_derived.speed_v0.values))
    assert float(small_derived.energy_drift_max) < 1e-6


def test_speed_coefficient_lies_below_the_all_energy_travelling_wave(small_derived: xr.Dataset):
    from pipeline.analysis.travelling_wave import C0_prime_if_all_energy

    c0 = float(small_derived.C0_prime.sel(n=1.5))
    assert 0.8 < c0 < C0_prime_if_all_energy(1.5)  # 0.8405 measured vs 0.84104


# ------------------------------------------------------------------------------ claims and report


def _fake_claims() -> list[cl.Claim]:
    def measure_ok(ds: xr.Dataset) -> cl.Measurement:
        return cl.Measurement(float(ds["x"]), 0.01, "grain diameters", expected=1.0, tolerance=0.05)

    def measure_bad(ds: xr.Dataset) -> cl.Measurement:
        return cl.Measurement(float(ds["x"]) + 1.0, 0.01, "1", lower=0.0, upper=1.5)

    def measure_missing_var(ds: xr.Dataset) -> cl.Measurement:
        return cl.Measurement(float(ds["not_there"]), 0.0)

    def measure_raises(ds: xr.Dataset) -> cl.Measurement:
        raise ZeroDivisionError("boom")

    words = "a claim | with a pipe, and\nnewlines"
    return [
        cl.Claim(id=i, figure=f, paper_words=w, measure=m, check=c, tolerance_text=t)
        for i, f, w, m, c, t in (
            ("ok", "fake", words, measure_ok, cl.within_tolerance, "5 % | because"),
            ("bad", "fake", "second claim", measure_bad, cl.in_bounds, "interval"),
            ("no-var", "fake", "third", measure_missing_var, cl.in_bounds, "t"),
            ("no-figure", "absent_stem", "fourth", measure_ok, cl.within_tolerance, "t"),
            ("broken", "fake", "fifth", measure_raises, cl.in_bounds, "t"),
            ("pending", "fake", "sixth", cl.pending("x of fake"), cl.in_bounds, "t"),
        )
    ]


def _fake_results() -> list[cl.ClaimResult]:
    ev = cl.Evidence({"fake": xr.Dataset({"x": ((), 1.02)})})
    missing = {"absent_stem": "figures/absent_stem.yaml is not written yet"}
    return [cl.evaluate_claim(c, ev, missing) for c in _fake_claims()]


def test_evaluate_claim_statuses():
    status = {r.claim.id: r.status for r in _fake_results()}
    assert status == {
        "ok": "pass",
        "bad": "fail",
        "no-var": "not evaluated",
        "no-figure": "not evaluated",
        "broken": "not evaluated",
        "pending": "not evaluated",
    }
    reasons = {r.claim.id: r.reason for r in _fake_results()}
    assert "not_there" in reasons["no-var"]
    assert "not written yet" in reasons["no-figure"]
    assert "ZeroDivisionError" in reasons["broken"]


def _table_cells(line: str) -> list[str]:
    """Cells of a Markdown table row, honouring escaped pipes."""
    inner = line.strip()[1:-1]
    return re.split(r"(?<!\\)\|", inner)


def test_report_rows_and_markdown_are_well_formed(tmp_path: Path):
    results = _fake_results()
    path, ok = rp.write_results(results, Paths(tmp_path / "data", tmp_path / "out"))
    assert not ok and path == tmp_path / "out" / "replication_report.md"
    text = path.read_text(encoding="utf-8")
    assert "**Result: FAIL**: 1 passed, 1 failed, 4 not evaluated, of 6 claims" in text
    lines = text.splitlines()
    start = lines.index("## Summary") + 2
    table = []
    for line in lines[start:]:
        if not line.startswith("|"):
            break
        table.append(line)
    assert len(table) == 2 + len(results)
    widths = {len(_table_cells(row)) for row in table}
    assert widths == {6}
    rows = {_table_cells(r)[0].strip(): r for r in table[2:]}
    assert "**PASS**" in rows["[ok](#claim-ok)"] and "**FAIL**" in rows["[bad](#claim-bad)"]
    assert "**NOT EVALUATED**" in rows["[no-figure](#claim-no-figure)"]
    assert "1.02 ± 0.01 grain diameters" in rows["[ok](#claim-ok)"]
    assert "\\|Δ\\| = 0.02 ≤ 0.05" in rows["[ok](#claim-ok)"]
    anchors = re.findall(r'<a id="([^"]+)"></a>', text)
    assert len(anchors) == len(set(anchors)) == len(results)
    links = re.findall(r"\]\(#([^)]+)\)", text)
    assert set(links) == set(anchors)
    assert "> “a claim | with a pipe, and newlines”" in text  # quote on one line, outside a table
    assert text.count("### ") == len(results)


def test_write_report_counts_missing_figures_as_failures(tmp_path: Path):
    claims = [c for c in _fake_claims() if c.id == "no-figure"]
    path, ok = rp.write_report(Paths(tmp_path / "data", tmp_path / "out"), claims, compute=False)
    assert not ok
    assert "NOT EVALUATED" in path.read_text(encoding="utf-8")


def test_value_formatting():
    m = cl.Measurement(0.20000000000000004, 3.8e-17)
    assert rp.value_with_uncertainty(m) == "0.20000000000000004 ± 4e-17"
    assert rp.value_with_uncertainty(cl.Measurement(22.8233, 0.5, "contacts")) == "22.8 ± 0.5 contacts"
    assert rp.value_with_uncertainty(cl.Measurement(3.1e-7, 0.0)) == "3.100e-07"
    assert rp.cell("a|b\nc") == "a\\|b c"


def test_claim_ids_unique_and_quotes_are_the_papers_words():
    claims = cl.found_claims(targets.collection(Paths()))
    ids = [c.id for c in claims]
    assert len(ids) == len(set(ids))
    if not PAPER.exists():
        pytest.skip(
            f"the paper's text is not at {PAPER} (it is not part of the repository): set PAPER_TEXT "
            "to its file to check that every claim quotes the paper's words"
        )
    text = PAPER.read_text(encoding="utf-8")
    # figure captions interrupt the running text at page breaks: search with and without them
    body = "\n".join(x for x in text.splitlines() if not x.strip().startswith("FIG."))
    paper = _normalise(text) + " || " + _normalise(body)
    for c in claims:
        fragments = [f.strip(" .,") for f in c.paper_words.split("…")]
        prose = [f for f in fragments if f and "^" not in f]  # formulas are LaTeX in the paper
        assert prose, c.id
        for f in prose:
            assert _normalise(f) in paper, (c.id, f)


def _normalise(text: str) -> str:
    """Whitespace collapsed, LaTeX math markup and typographic variants removed, so that the
    paper's text and a quote of it compare equal."""
    text = (
        text.replace("\\Delta ", "Δ")
        .replace("\\Delta", "Δ")
        .replace("\\frac{3}{2}", "3/2")
        .replace("\\lambda", "λ")
        .replace("'", "'")
    )
    text = re.sub(r"[$\\{}_*]", "", text)
    text = text.replace("C'0", "C0'").replace("C'_0", "C0'")
    return " ".join(text.split())
