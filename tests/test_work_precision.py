"""The work-precision study (``pipeline.analysis.work_precision`` and ``work_precision_study``,
``figures/work_precision.py``): its helpers, the choice of the cheapest setting and of the
recommendation, the settings timed on the figures' run, the long energy cases against the figures
they stand for, the figures' own step against every member of Figs. 2, 5 and 7 (a few seconds),
and the timing plan and the analysis end to end on a five-setting study (a few seconds)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from figure_modules import figure_module
from pipeline.analysis import fits, timing
from pipeline.analysis import work_precision as wp
from pipeline.analysis import work_precision_study as study
from pipeline.engine.simulate import simulate
from pipeline.publish.work_precision_table import markdown_table
from pipeline.scenes.loading import load_scenario
from pipeline.scenes.model import Scene
from pipeline.workflow import stages
from pipeline.workflow.paths import Paths

FIGURES = Path(__file__).resolve().parent.parent / "figures"


def test_soliton_arrivals_take_the_first_big_peaks_in_time_order() -> None:
    contact = np.array([30, 30, 30, 34, 34, np.nan])
    time = np.array([5.0, 1.0, 3.0, 2.0, 4.0, np.nan])
    value = np.array([0.5, 0.8, 0.01, 0.8, 0.5, np.nan])  # 0.01: a secondary wave, ignored
    arr = fits.first_arrivals(contact, time, np.array([30, 34, 38]), 2, value, 0.1)
    assert arr[:, 0].tolist() == [1.0, 5.0] and arr[:, 1].tolist() == [2.0, 4.0]
    assert np.isnan(arr[:, 2]).all()


def test_theil_sen_ignores_one_outlier() -> None:
    x = np.arange(1.0, 11.0)
    y = 0.5 + 2.0 * x
    y[3] *= 5.0
    a, b = wp.theil_sen(x, y)
    assert b == pytest.approx(2.0) and a == pytest.approx(0.5)


def _toy(errors: list[float], steps: list[float], walls: list[float], integ: list[str]) -> xr.Dataset:
    n = len(errors)
    ds = xr.Dataset(
        {
            "integrator": ("setting", np.array(integ)),
            "steps": ("setting", np.array(steps, float)),
            "rtol": ("setting", np.full(n, np.nan)),
            "wall_time_s": ("setting", np.array(walls, float)),
        },
        coords={"setting": [f"s{i}" for i in range(n)]},
    )
    ds["cost_model_s"] = ("setting", wp.cost_model(ds))
    ds["error_x"] = ("setting", np.array(errors))
    return ds


def test_cheapest_is_converged_from_there_on_then_least_cost() -> None:
    # integrator a: the coarsest passes by luck (cancellation) but the next one fails
    ds = _toy(
        [1e-7, 1e-3, 1e-5, 1e-7, 1e-6, 1e-9],
        [100, 200, 400, 100, 200, 400],
        [1.0, 2.0, 4.0, 3.0, 6.0, 12.0],
        ["a", "a", "a", "b", "b", "b"],
    )
    ok = ds["error_x"].values <= 1e-4
    assert wp.converged_from(ds, ok, "a") == 2  # not 0: setting 1 fails
    assert wp.converged_from(ds, ok, "b") == 3
    assert wp.cheapest(ds, ok) == 3  # b's 3.0 beats a's 4.0
    assert wp.cheapest(ds, np.zeros(6, bool)) is None


def _three_integrators() -> xr.Dataset:
    """Three integrators, each converged from its coarsest setting; costs 3.0, 3.3, 2.9 (then
    twice that), margins 1.9, 4.0, 1.2 (then larger)."""
    ds = _toy(
        [0.0] * 6,
        [100, 200, 100, 200, 100, 200],
        [3.0, 6.0, 3.3, 6.6, 2.9, 5.8],
        ["a", "a", "b", "b", "c", "c"],
    )
    ds["cost_model_s"] = ds["wall_time_s"]
    ds["margin"] = ("setting", np.array([1.9, 3.0, 4.0, 8.0, 1.2, 3.0]))
    return ds


def test_recommend_needs_the_margin_and_breaks_cost_ties_by_it() -> None:
    ds = _three_integrators()
    ok = np.ones(6, bool)
    # c's coarsest lacks the margin (1.2 < 1.5): c from its 5.8; a (3.0) and b (3.3) tie within
    # 15 %, and b has the larger margin
    best, near = wp.recommend(ds, ok)
    assert best == 2 and near == [0, 2]
    assert wp.recommend(ds, ok, tie=0.05)[0] == 0  # no tie: the cheapest
    assert wp.recommend(ds, ok, min_margin=1.0, tie=0.0)[0] == 4  # no margin asked: c's 2.9
    assert wp.cheapest(ds, ok) == 4  # the per-check choice ignores the margin
    # candidates: within 2x of the least modelled cost (c's 5.8 is; within 1.5x it is not)
    assert wp.candidates(ds, ok) == [0, 2, 5]
    assert wp.candidates(ds, ok, factor=1.5) == [0, 2]
    # a cost measured elsewhere (the figures' run) decides instead, NaN: not timed there
    assert wp.recommend(ds, ok, cost=np.array([5.0, np.nan, 3.0, np.nan, np.nan, np.nan]))[0] == 2
    assert wp.recommend(ds, ok, cost=np.array([3.0, np.nan, 5.0, np.nan, np.nan, np.nan]))[0] == 0


def test_the_figures_setting_is_timed_on_its_run_unless_far_dearer_than_the_candidates() -> None:
    ds = _three_integrators()
    ds["meets_all"] = ("setting", np.ones(6, np.int8))
    assert study.figure_run_settings(ds) == [0, 2, 5]  # the candidates, cheapest first
    ds.attrs["figures_setting"] = "s1"  # 6.0: within 2x of the least candidate's 3.0
    assert study.figure_run_settings(ds) == [0, 2, 5, 1]
    ds.attrs["figures_setting"] = "s3"  # 6.6: beyond it
    assert study.figure_run_settings(ds) == [0, 2, 5]
    # the recommendation is chosen on the figures' run where it was timed there, else on the model
    assert study.recommendation(ds) == study.Recommendation(2, [0, 2], False)
    ds["figure_wall_time_s"] = ("setting", np.array([3.0, np.nan, 5.0, np.nan, np.nan, np.nan]))
    assert study.recommendation(ds) == study.Recommendation(0, [0], True)


def test_timings_of_other_settings_or_another_pair_are_refused() -> None:
    table = xr.Dataset(
        {"integrator": ("setting", ["gear4", "bm4"]), "dt": ("setting", [1e-4, 1e-2])},
        coords={"setting": ["paper", "bm4 fast"]},
        attrs={"recommended": "bm4 fast"},
    )
    timings = xr.Dataset(
        {"wall_time_s": (("repeat", "setting"), np.ones((3, 2)))}, coords={"setting": ["paper", "x"]}
    )
    with pytest.raises(ValueError, match="not of the study's"):
        study.timings_of(table, timings)
    timings = timings.assign_coords(setting=["paper", "bm4 fast"], pair=["paper", "bm4 fast"])
    timings["paired_wall_time_s"] = (("pair_repeat", "pair"), np.array([[4.0, 1.0], [6.0, 1.0], [5.0, 2.0]]))
    timings.attrs["reruns_reproduce_raw"] = 1
    walls, figure = study.timings_of(table, timings)
    assert walls.shape == (3, 2) and figure is None
    attrs = study.timing_attrs(table, timings)
    assert attrs["speedup_recommended_vs_paper_paired"] == 5.0 and attrs["pair_repeats"] == 3
    with pytest.raises(ValueError, match="not the paper's setting and the recommended default"):
        study.timing_attrs(table.assign_attrs(recommended="paper"), timings)


def test_case_labels() -> None:
    scene = {
        "strikers": {"count": 2, "gaps": [1.4]},
        "chain": {"grains": 300},
        "stop": {"time": 130.0},
    }
    label = wp.case_label("long_fig5_gap1_4", scene, 130.01)
    assert label == "Fig. 5: 2 strikers, Δx12 = 1.4, 300 grains, T = 130"
    assert wp.case_short(label) == "Fig. 5, Δx12 = 1.4"
    assert wp.case_label(
        "long_fig7a",
        {**scene, "chain": {"grains": 200}, "stop": {"time": 95.0}, "strikers": {"count": 2, "gaps": [0.0]}},
        95.0,
    ).startswith("Fig. 7(a): ")
    assert wp.case_label("figures_default", scene, 130.0) == "2 strikers, Δx12 = 1.4, 300 grains, T = 130"


def test_cost_model_is_a_line_per_integrator() -> None:
    ds = _toy([0.0] * 4, [100, 200, 400, 800], [1.1, 2.0, 4.2, 8.0], ["a"] * 4)
    model = ds["cost_model_s"].values
    assert np.all(np.diff(model) > 0) and model[-1] == pytest.approx(8.0, rel=0.1)


def test_labels_parse() -> None:
    assert wp.parse_label("bm4 dt_natural=0.032") == ("bm4", "dt_natural", 0.032)
    assert wp.parse_label("gear4 dt=1e-4 (paper)") == ("gear4", "dt", 1e-4)
    assert wp.parse_label("dop853 rtol=1e-08") == ("dop853", "rtol", 1e-8)
    with pytest.raises(ValueError, match="setting label"):
        wp.parse_label("bm4 at 0.03")


def test_the_study_file_loads_and_every_step_divides_the_stop_time() -> None:
    sc = load_scenario(FIGURES / "work_precision.yaml")
    assert set(sc.groups) == {
        "reference",
        "reference_check",
        "study",
        "long_fig7a",
        "long_fig5_gap1_4",
        "long_fig5_gap1_3",
        "figures_default",
    }
    study = sc.groups["study"].members
    T = study[0].scene.stop.time
    for m in study:
        if m.scene.method.integrator != "dop853":
            k = T / (m.scene.method.dt_natural * 0.125**0.4)
            assert abs(k - round(k)) < 1e-9, m.scene.name
    for name in ("long_fig7a", "long_fig5_gap1_4", "long_fig5_gap1_3"):
        labels = [str(m.coords["setting"]) for m in sc.groups[name].members]
        assert set(labels) <= {str(m.coords["setting"]) for m in study}, name


def _physics(scene: Scene) -> dict:
    """What makes a run the same run: chain, strikers, law and stop (not method or recording)."""
    return scene.model_dump(include={"chain", "strikers", "law", "stop"})


def test_the_long_cases_are_the_figures_runs_and_figures_default_uses_paper_yaml() -> None:
    sc = load_scenario(FIGURES / "work_precision.yaml")
    fig5 = {m.coords["gap"]: m.scene for m in load_scenario(FIGURES / "fig5.yaml").groups["gap"].members}
    fig7a = load_scenario(FIGURES / "fig7.yaml").groups["two_strikers"].members[0]
    assert fig7a.coords["gap"] == 0.0
    want = {
        "long_fig7a": fig7a.scene,
        "long_fig5_gap1_4": fig5[1.4],
        "long_fig5_gap1_3": fig5[1.3],
        "figures_default": fig5[1.4],
    }
    for name, figure_scene in want.items():
        for m in sc.groups[name].members:
            assert _physics(m.scene) == _physics(figure_scene), m.scene.name
            assert m.scene.record.energy is not None and m.scene.record.energy.every <= 0.01
    paper = load_scenario(FIGURES / "fig5.yaml").groups["gap"].members[0].scene.method
    assert sc.groups["figures_default"].members[0].scene.method == paper


def test_the_figures_step_meets_the_energy_tolerance_on_every_member_of_figs_2_5_7() -> None:
    """The figures' own method (paper.yaml's defaults, as every member of Figs. 2, 5, 7 uses it),
    the energy recorded every step so the drift is the engine's at its finest: every member within
    the tolerance, by the study's margin on the worst (bm4 at dt_natural 0.025: 5.2e-7, Fig. 5 gap 1.3)."""
    worst = 0.0
    for stem in ("fig2", "fig5", "fig7"):
        for group in load_scenario(FIGURES / f"{stem}.yaml").groups.values():
            for m in group.members:
                d = m.scene.model_dump()
                d["record"] = {"energy": {"every": 1e-6}}
                ds = simulate(Scene.model_validate(d))  # raises past the scene's own tolerance
                worst = max(
                    worst, ds.attrs["energy_rel_drift"] * wp.RECOMMEND_MARGIN / m.scene.tolerance.energy
                )
    assert worst <= 1.0


SMALL = """
extends: {paper}
title: "small work-precision study"
defaults:
  chain: {{grains: 80}}
  strikers: {{count: 2, gaps: [0.0]}}
  stop: {{time: 43.527528164806206}}
  tolerance: {{energy: 1.0}}
  record:
    peaks: {{contacts: [30, 34, 38, 42, 46, 50, 54, 58, 62, 66, 70], threshold: 1.0e-4}}
    energy: {{every: 1.0}}
    final_state: true
scenes:
  reference:
    method: {{integrator: dop853, dt_natural: 0.05, rtol: 1.0e-12, atol: 1.0e-14}}
  reference_check:
    method: {{integrator: bm4, dt_natural: 0.005}}
  study:
    sweep:
      - {{dim: setting, path: description, values: ["gear4 dt_natural=0.05", "gear4 dt=1e-4 (paper)",
          "bm4 dt_natural=0.05", "bm4 dt_natural=0.025", "dop853 rtol=1e-08"]}}
      - {{dim: setting, path: method.integrator, values: [gear4, gear4, bm4, bm4, dop853]}}
      - {{dim: setting, path: method.dt_natural, values: [0.05, 0.00022973981965424158, 0.05, 0.025, 0.05]}}
      - {{dim: setting, path: method.rtol, values: [1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12, 1.0e-8]}}
      - {{dim: setting, path: method.atol, values: [1.0e-14, 1.0e-14, 1.0e-14, 1.0e-14, 1.0e-8]}}
  long_fig7a:
    chain: {{grains: 120}}
    stop: {{time: 60.0}}
    record: {{peaks: null, final_state: false, energy: {{every: 1.0}}}}
    sweep:
      - {{dim: setting, path: description, values: ["bm4 dt_natural=0.05"]}}
      - {{dim: setting, path: method.integrator, values: [bm4]}}
      - {{dim: setting, path: method.dt_natural, values: [0.05]}}
  figures_default:
    chain: {{grains: 120}}
    stop: {{time: 60.0}}
    record: {{peaks: null, final_state: false, energy: {{every: 0.01}}}}
"""


def test_analysis_end_to_end(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    f = tmp_path / "work_precision.yaml"
    f.write_text(SMALL.format(paper=FIGURES / "paper.yaml"))
    sc = load_scenario(f)
    raws = stages.simulate_scenario(sc, Paths(data=tmp_path / "data", out=tmp_path / "out"))
    timings = study.measure_timings(raws, repeats=2, pair_repeats=2)
    assert timings["wall_time_s"].shape == (2, 5) and timings.sizes["pair_repeat"] == 2
    figure = figure_module("work_precision")

    def no_run(scene: Scene) -> None:
        raise AssertionError(f"the analysis ran {scene.name}")

    monkeypatch.setattr(timing, "simulate", no_run)  # the only simulation the study makes
    ds = figure.analyse(raws, timings)
    # the analysis runs nothing: the same runs and timings give the same dataset
    xr.testing.assert_identical(figure.analyse(raws, timings), ds)
    assert ds["wall_time_s"].values.tolist() == np.median(timings["wall_time_s"].values, axis=0).tolist()
    labels = list(ds["setting"].values)
    assert ds.attrs["paper_setting"] == "gear4 dt=1e-4 (paper)"
    assert ds.attrs["reruns_reproduce_raw"] == 1
    ip = labels.index("gear4 dt=1e-4 (paper)")
    # the paper's tiny step is far more accurate than the coarse ones, and far dearer
    assert ds["error_c0"].values[ip] < 1e-9 < ds["error_c0"].values[labels.index("gear4 dt_natural=0.05")]
    # (dearer in steps, 0.05 / 0.00023 = 218x; its time ratio is the figure's, measured side by side)
    assert ds["steps"].values[ip] > 100 * ds["steps"].values[labels.index("bm4 dt_natural=0.05")]
    assert np.all(ds["wall_time_s"].values > 0)  # every setting was timed
    assert np.isfinite(ds["error_energy_long"].values[labels.index("bm4 dt_natural=0.05")])
    assert np.isnan(ds["error_energy_long"].values[ip])
    assert ds["reference_c0_prime"].values[0] == pytest.approx(0.8792, abs=1e-3)  # soliton 1
    assert ds["reference_c0_prime"].values[1] == pytest.approx(0.7723, abs=1e-3)  # soliton 2
    assert ds.attrs["recommended"] in labels
    assert list(ds["long_case"].values) == ["Fig. 7(a): 2 strikers, Δx12 = 0, 120 grains, T = 60"]
    assert ds["margin"].values[labels.index(ds.attrs["recommended"])] >= wp.RECOMMEND_MARGIN
    # figures_default ran with paper.yaml's method, which the analysis finds on the ladder (or not)
    paper = load_scenario(FIGURES / "fig5.yaml").groups["gap"].members[0].scene.method
    want = f"{paper.integrator} dt_natural={paper.dt_natural:g}"
    assert ds.attrs["figures_method"] == want
    assert ds.attrs["figures_setting"] == (want if want in labels else "none")
    table = markdown_table(ds)
    assert "Recommended default" in table and table.count("\n| ") >= 1 + len(labels)
    assert "The figures use (figures/paper.yaml)" in table
    # the candidates were timed on the figures' run, and the recommendation is one of them
    fw = ds["figure_wall_time_s"].values
    assert (
        np.isfinite(fw[labels.index(ds.attrs["recommended"])])
        and ds.attrs["recommendation_cost"] == "figure run"
    )
    assert np.isfinite(fw).sum() <= 5
