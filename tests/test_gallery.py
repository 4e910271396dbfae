"""The figure gallery (pipeline.publish.page): the page written from small fake derived datasets.

The loader is monkeypatched, so nothing is simulated; the scene descriptions are read from the
real scenario files in figures/.  Fake values carry NaN and -1 sentinels where the real datasets
do (the empty upper triangle of Fig. 2, solitons without a speed overshoot), and the page must
show neither as "nan".
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from markupsafe import escape

from pipeline.publish import page as gallery
from pipeline.publish import report
from pipeline.publish import text as fmt
from pipeline.workflow import targets
from pipeline.workflow.paths import Paths

NAN = np.nan


def _fig1() -> xr.Dataset:
    s = ["21", "22"]
    return xr.Dataset(
        {
            "asymptotic_speed": ("soliton", [2.2083775, 1.93992625]),
            "c0_prime": ("soliton", [0.87917092, 0.77229855]),
            "c0_prime_uncertainty": ("soliton", [4.1e-05, 1.5e-03]),
            "fit_first_contact": ("soliton", [25, 25]),
            "fit_last_contact": ("soliton", [34, 34]),
            "settled_contact": ("soliton", [13, 21]),
            "speed_max_contact": ("soliton", [-1, 10]),
        },
        coords={"soliton": s},
        attrs={
            "max_energy_rel_drift": 5.3e-11,
            "code_commit": "0123456789abcdef",
            "history": "2026-01-01T00:00:00Z created",
            "code_dirty": 0,
        },
    )


def _fig2() -> xr.Dataset:
    k = np.arange(1, 11)
    q = np.arange(1, 11)
    c = np.where(q[None, :] <= k[:, None], 0.9 - 0.03 * q[None, :] + 0.001 * k[:, None], NAN)
    u = np.where(np.isfinite(c), 10.0 ** -(3 + (k[:, None] + q[None, :]) % 7), NAN)
    return xr.Dataset(
        {
            "c0_prime": (("strikers", "generation"), c),
            "c0_prime_uncertainty": (("strikers", "generation"), u),
            "grains": ("strikers", np.full(10, 300)),
        },
        coords={"strikers": k, "generation": q},
        attrs={
            "fit_window": 30,
            "settled": 1,
            "max_settle_to_gap": 0.0204,
            "settle_to_gap_limit": 0.05,
            "max_abs_settle": 9.6e-4,
            "hierarchy_ordered": 1,
            "c0_prime_travelling_wave": 0.841043436583263,
        },
    )


def _fig3() -> xr.Dataset:
    labels = ["11", "21", "22"]
    speed = np.full((3, 20), 2.0)
    speed[:, 0] = NAN
    speed[2, 10] = 2.05
    return xr.Dataset(
        {
            "asymptotic_speed": ("soliton", [2.11126, 2.20838, 1.93985]),
            "c0_prime": ("soliton", [0.840509, 0.879171, 0.77227]),
            "c0_prime_uncertainty": ("soliton", [4e-9, 4e-8, NAN]),
            "settled_contact": ("soliton", [6, 13, 22]),
            "speed_max_contact": ("soliton", [-1, -1, 10]),
            "speed": (("soliton", "contact"), speed),
        },
        coords={
            "soliton": labels,
            "contact": np.arange(20),
            "strikers": ("soliton", [1, 2, 2]),
            "generation": ("soliton", [1, 1, 2]),
        },
        attrs={"settle_tolerance": 1e-3},
    )


def _fig4() -> xr.Dataset:
    gap = [0.0, 0.3]
    fr = [0.5, 0.25, 0.1, 0.05]
    return xr.Dataset(
        {
            "generation_contact": ("gap", [8.4067, 16.3133]),
            "first_resolved_contact": ("gap", [13, 19]),
            "detachment_contact": ("gap", [22.824, NAN]),
            "secondary_max_amplitude": ("gap", [0.00706, 0.00179]),
            "secondary_amplitude_ratio": ("gap", [0.0335, 0.0067]),
            "speed_max_contact": (("gap", "primary"), [[-1, 10], [-1, 10]]),
            "detachment_contact_by_fraction": (
                ("gap", "trough_fraction"),
                [[17.3, 20.0, 22.8, 24.6], [28.9, 35.2, 42.0, NAN]],
            ),
        },
        coords={"gap": gap, "primary": ["21", "22"], "trough_fraction": fr},
        attrs={"detach_fraction": 0.1},
    )


def _fig5() -> xr.Dataset:
    gap = np.round(np.linspace(0, 1.6, 5), 2)
    c = np.stack([0.88 - 0.02 * gap, 0.77 + 0.04 * gap], axis=1)
    return xr.Dataset(
        {
            "c0_prime": (("gap", "generation"), c),
            "c0_prime_uncertainty": (("gap", "generation"), np.full_like(c, 3e-5)),
            "deviation": ("gap", np.abs(c[:, 1] / 0.8405 - 1)),
            "c0_prime_single": 0.84050876,
            "c0_prime_single_uncertainty": 3.6e-9,
            "reach_gap": 0.966,
        },
        coords={"gap": gap, "generation": [1, 2]},
        attrs={"reach_tolerance": 1e-3, "c0_prime_travelling_wave": 0.841043436583263},
    )


def _fig6() -> xr.Dataset:
    return xr.Dataset(
        {
            "ke_frequency": 2.111262899,
            "ke_frequency_uncertainty": 6.0e-7,
            "soliton_speed": 2.11126246,
            "soliton_speed_uncertainty": 3.5e-8,
            "wavelength": 0.99999979,
            "wavelength_uncertainty": 2.9e-7,
            "window_start": 6.23,
            "window_end": 42.70,
            "window_start_contact": 12,
            "window_end_contact": 89,
            "ke_peak_to_peak": 0.011547,
            "travelling_wave_ke_peak_to_peak": 0.011568,
            "cycle_time": ("cycle", [10.2554, 10.4921, 10.7290]),
            "cycle_kinetic_energy": ("cycle", [0.284959, 0.273413, 0.284960]),
            "profile_top2_fraction": ("cycle", [0.794, 0.909, NAN]),
            "profile_top2_grains": (("cycle", "pair"), [[20, 21], [20, 21], [21, 22]]),
        },
        coords={"cycle": ["a", "b", "c"]},
    )


def _fig7() -> xr.Dataset:
    gap = [0.0, 0.1, 0.2, 0.3]
    f1 = np.array([2.2083770, 2.1877995, 2.1692726, 2.1537587])
    f2 = np.array([1.9398541, 1.9941111, 2.0317738, 2.0577219])
    m = ("member",)
    return xr.Dataset(
        {
            "line_frequency": (("member", "line"), np.stack([f1, f2], 1)),
            "line_frequency_uncertainty": (("member", "line"), np.full((4, 2), 2e-7)),
            "beat_frequency": (m, f1 - f2 + 3e-6),
            "beat_frequency_uncertainty": (m, [2e-6, 3e-6, 5e-6, NAN]),
            "line_difference": (m, f1 - f2),
            "line_difference_uncertainty": (m, np.full(4, 2e-7)),
            "speed_difference_frequency": (m, f1 - f2),
            "speed_difference_frequency_uncertainty": (m, np.full(4, 5e-8)),
            "beat_period": (m, 1 / (f1 - f2)),
            "beats_in_window": (m, [18.7, 13.2, 9.0, 5.9]),
        },
        coords={"member": np.arange(4), "gap": ("member", gap), "line": [1, 2]},
    )


def _exponents() -> xr.Dataset:
    fits = ["v0_n1.5", "P_n1.5"]
    return xr.Dataset(
        {
            "fit_variable": ("fit", ["v0", "P"]),
            "fit_n": ("fit", [1.5, 1.5]),
            "fit_method": ("fit", ["bm4 dt=0.02 A/v0", "bm4 dt=0.02 A/v0"]),
            "exponent": ("fit", [0.2, 0.4]),
            "exponent_se": ("fit", [4e-17, NAN]),
            "exponent_expected": ("fit", [0.2, 0.4]),
            "exponent_tolerance": ("fit", [7e-10, 9e-10]),
            "fit_points": ("fit", [8, 7]),
            "C0_prime": ("n", [0.8405, 0.7921]),
            "energy_drift_max": 3e-8,
        },
        coords={"fit": fits, "n": [1.5, 2.0]},
    )


def _beats_generic() -> xr.Dataset:
    data, coords = {}, {}
    for case, f, pairs in (
        ("three", [2.2436662, 2.0962439, 1.8181880], ["1-3", "2-3", "1-2"]),
        ("n2", [1.7897805, 1.5948527], ["1-2"]),
    ):
        k = len(f)
        diff = [f[int(p[0]) - 1] - f[int(p[2]) - 1] for p in pairs]
        data.update(
            {
                f"{case}_line_frequency": (f"line_{case}", f),
                f"{case}_line_frequency_uncertainty": (f"line_{case}", np.full(k, 5e-8)),
                f"{case}_wavelength": (f"line_{case}", np.ones(k)),
                f"{case}_wavelength_uncertainty": (f"line_{case}", np.full(k, 8e-8)),
                f"{case}_difference": (f"pair_{case}", diff),
                f"{case}_difference_uncertainty": (f"pair_{case}", np.full(len(pairs), 2e-7)),
                f"{case}_envelope_frequency": (f"pair_{case}", np.array(diff) + 1e-6),
                f"{case}_envelope_frequency_uncertainty": (f"pair_{case}", np.full(len(pairs), 1e-5)),
            }
        )
        coords.update({f"line_{case}": np.arange(1, k + 1), f"pair_{case}": pairs})
    return xr.Dataset(data, coords=coords)


def _ejection() -> xr.Dataset:
    return xr.Dataset(
        {
            "far_velocity": (("strikers", "rank"), [[0.9857, 0.1486], [1.2342, 0.6456]]),
            "far_energy_share": (("strikers", "rank"), [[0.972, 0.0221], [0.762, 0.208]]),
            "far_left": (("strikers", "rank"), [[1, 1], [1, 1]]),
            "left_count": ("strikers", [4, 16]),
            "left_energy_share": ("strikers", [0.9937, 0.9921]),
            "left_effective_count": ("strikers", [1.045, 1.578]),
            "striker_velocity": (("strikers", "striker"), [[-0.0711, NAN], [-0.0480, -0.1126]]),
        },
        coords={"strikers": [1, 2], "rank": [1, 2], "striker": [1, 2]},
    )


def _work_precision() -> xr.Dataset:
    return xr.Dataset(
        attrs={
            "recommended": "bm4 dt_natural=0.032",
            "recommended_wall_time_s": 5.1e-3,
            "paper_setting": "gear4 dt=1e-4 (paper)",
            "paper_wall_time_s": 0.275,
            "speedup_recommended_vs_paper": 54.0,
            "speedup_recommended_vs_paper_model": 54.2,
            "tolerance_state": 1e-3,
            "tolerance_energy": 1e-6,
            "tolerance_c0": 1e-5,
            "tolerance_arrival": 1e-4,
            "cheapest_state": "rkn4 dt_natural=0.1",
            "cheapest_energy": "bm4 dt_natural=0.032",
            "cheapest_c0": "rkn4 dt_natural=0.16",
            "cheapest_arrival": "rkn4 dt_natural=0.16",
        }
    )


def _peers() -> xr.Dataset:
    q = ["C0'(1,1)", "gap 0: C0'(2,1)", "KE frequency"]
    v = np.array([0.8405, 0.8792, 2.1113])
    return xr.Dataset(
        {
            "lammps": (("quantity",), v + 1e-6),
            "engine": (("quantity",), v),
            "lammps_step_error": (("quantity",), np.full(3, 1e-6)),
            "engine_step_error": (("quantity",), np.full(3, 1e-8)),
            "tolerance": (("quantity",), np.full(3, 3e-6)),
            "agrees": (("quantity",), np.ones(3, np.int32)),
            "kind": (("quantity",), ["strikers", "gap", "ke"]),
        },
        coords={"quantity": q},
        attrs={"lammps_dt": 2e-3, "engine_dt": 0.0109, "max_relative_difference": 1.2e-6},
    )


FAKES = {
    "fig1": _fig1,
    "fig2": _fig2,
    "fig3": _fig3,
    "fig4": _fig4,
    "fig5": _fig5,
    "fig6": _fig6,
    "fig7": _fig7,
    "exponents": _exponents,
    "beats_generic": _beats_generic,
    "ejection": _ejection,
    "work_precision": _work_precision,
    "peers": _peers,
    # supplementary figures without numbers of their own on the page (their claims are in the report)
    "two_strikers": xr.Dataset,
    "hierarchy200": xr.Dataset,
    "linear_springs": xr.Dataset,
    "single_soliton": xr.Dataset,
}


@pytest.fixture
def paths(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Paths:
    """Paths under tmp_path, the fake datasets behind the loader, and PNGs for all but fig7."""
    p = Paths(data=tmp_path / "data", out=tmp_path / "out")
    p.out.mkdir(parents=True)
    for stem in FAKES:
        if stem != "fig7":
            (p.out / f"{stem}.png").write_bytes(b"\x89PNG fake")

    def fake_load(fig, paths: Paths, compute: bool = True):
        assert fig.name in FAKES, fig.name
        return FAKES[fig.name](), ""

    monkeypatch.setattr(gallery, "load_derived", fake_load)
    return p


def _tables(text: str) -> list[list[str]]:
    """Consecutive blocks of lines starting with '|'."""
    blocks, cur = [], []
    for line in text.splitlines():
        if line.startswith("|"):
            cur.append(line)
        elif cur:
            blocks.append(cur)
            cur = []
    if cur:
        blocks.append(cur)
    return blocks


def _cells(line: str) -> int:
    return len(re.split(r"(?<!\\)\|", line.strip())) - 2


def test_page_has_every_section_and_is_well_formed(paths: Paths) -> None:
    path = gallery.write_gallery(paths)
    assert path == paths.out / "index.md"
    text = path.read_text(encoding="utf-8")
    assert not list(paths.out.glob(".*.tmp*")), "temporary file left behind"
    figures = targets.collection(paths).figures
    assert {f.name for f in figures} == set(FAKES)
    for fig in figures:
        assert f"## {fig.heading}" in text
        assert f"(#{gallery._heading_anchor(fig.heading)})" in text  # table of contents
        assert " ".join(fig.caption.split()) in text, fig.name  # verbatim
        assert f"`figures/{fig.name}.yaml`" in text
    for stem in FAKES:
        if stem != "fig7":
            assert f"]({stem}.png)" in text
    assert "](fig7.png)" not in text and "figure fig7" in text  # not drawn: says how to draw it
    assert "Not available" not in text and "Could not read" not in text
    assert not re.search(r"\b(nan|inf)\b", text, re.IGNORECASE)
    tables = _tables(text)
    assert len(tables) >= 9
    for block in tables:
        width = _cells(block[0])
        assert re.fullmatch(r"\|(:?-+:?\|)+", block[1]), block[1]
        assert all(_cells(row) == width for row in block), block[0]


def test_measured_numbers_appear(paths: Paths) -> None:
    text = gallery.to_markdown(gallery.build(paths, stamp="2026-01-01 00:00 UTC"))
    assert "0.87917 ± 4e-05" in text  # fig1, C0' of 21
    assert "| k = 10 |" in text and "0.841043" in text  # fig2 table and travelling-wave value
    assert "2.0500 at contact 10" in text and "none (no overshoot)" in text  # fig3
    assert "| 0 | 8.41 | 13 | 22.82 | 10 |" in text  # fig4, gap 0
    assert "0.966 diameters" in text  # fig5 reach gap
    assert "2.1112629 ± 6e-07" in text and "20, 21 (paper: 21, 22)" in text  # fig6
    assert "| 0.3 | 2.1537587(2) |" in text  # fig7
    assert "bm4 dt_natural=0.032" in text  # work precision
    assert "gear4, dt = 1e-4" in text  # scene of fig1 (from figures/fig1.yaml)


def test_missing_dataset_and_cache_only_figures(paths: Paths, monkeypatch: pytest.MonkeyPatch) -> None:
    def loader(fig, paths: Paths, compute: bool = True):
        if fig.name == "fig3":
            return None, "ValueError: broken"
        if not compute:
            return None, "not cached"
        return FAKES[fig.name](), ""

    monkeypatch.setattr(gallery, "load_derived", loader)
    text = gallery.to_markdown(gallery.build(paths, image_dir="out/"))
    assert "*Not available: ValueError: broken*" in text
    # a figure whose runs need another code (figure.peer) is shown only from the cache: left out
    assert "LAMMPS beside the engine" not in text
    assert "work-precision study" in text.lower()  # a figure with a timing stage is computed
    assert "](out/fig1.png)" in text and "](out/replication_report.md" in text
    assert not re.search(r"\bnan\b", text, re.IGNORECASE)


@pytest.mark.parametrize(
    ("v", "u", "expected"),
    [
        (0.87917092, 4.1e-5, "0.87917(4)"),
        (0.62259, 9.6e-4, "0.6226(10)"),
        (0.840508770, 3.6e-9, "0.840509"),
        (NAN, 1e-3, "—"),
        (0.5, NAN, "0.500000"),
    ],
)
def test_paren(v: float, u: float, expected: str) -> None:
    assert fmt.paren(v, u) == expected


def test_pm_and_index() -> None:
    assert fmt.pm(2.111262899, 6.0e-7) == "2.1112629 ± 6e-07"
    assert fmt.pm(NAN, 1.0) == "—"
    assert fmt.index(-1) == "—" and fmt.index(12) == "12" and fmt.index(NAN) == "—"
    assert gallery.short(1e-4) == "1e-4" and gallery.short(0.0108843) == "0.0109"


def test_html_page_has_the_same_content(paths: Paths) -> None:
    """index.html beside index.md: every section with its anchor, image, caption and tables; the
    claim links coloured by the statuses of the report's claims.json and pointing into the
    HTML report."""
    figures = targets.collection(paths).figures
    ids = [c.id for c in gallery.found_claims(targets.collection(paths))]
    record = {"claims": [{"id": ids[0], "status": "pass"}, {"id": ids[1], "status": "fail"}]}
    (paths.out / "claims.json").write_text(json.dumps(record), encoding="utf-8")
    gallery.write_gallery(paths)
    text = (paths.out / "index.html").read_text(encoding="utf-8")
    assert text.startswith("<!DOCTYPE html>")
    for fig in figures:
        anchor = gallery._heading_anchor(fig.heading)
        assert f'<h2 id="{anchor}">' in text and f'href="#{anchor}"' in text
        assert str(escape(" ".join(fig.caption.split()))) in text, fig.name
    for stem in FAKES:
        assert (f'<img src="{stem}.png"' in text) == (stem != "fig7")
    assert text.count("<table>") == len(_tables((paths.out / "index.md").read_text(encoding="utf-8")))
    assert f'class="claim status-pass" href="replication_report.html#{report.anchor(ids[0])}"' in text
    assert f'class="claim status-fail" href="replication_report.html#{report.anchor(ids[1])}"' in text
    assert f'class="claim status-unknown" href="replication_report.html#{report.anchor(ids[2])}"' in text
    assert "|---" not in text and "**" not in text, "Markdown left unconverted"
    assert not re.search(r"\b(nan|inf)\b", text, re.IGNORECASE)
