"""The figure gallery: every figure beside the paper's caption and the numbers measured for it,
written as Markdown to ``<paths.out>/index.md`` (next to the ``<stem>.png`` files it links).

For each paper figure 1-7, and for the supplementary figures (``exponents``; ``work_precision``
only when its derived dataset is already cached, since its analysis reruns and times every
setting), a section gives: the image, the paper's caption verbatim (:data:`CAPTIONS`, copied from
the paper), what our scene is (title, scene descriptions, chain, integrator and step of its runs,
read from the scenario file ``figures/<stem>.yaml``), a short table of the numbers the analysis
measured (read from the derived dataset, cached or computed through
:func:`pipeline.workflow.stages.analyse_scenario`), and links to the claims of the replication report
that check the figure.  The page only reads: every number is computed by the pipeline's
analyses (``pipeline.analysis.solitons``, ``pipeline.analysis.spectra``, ``pipeline.analysis.exponents``,
``pipeline.analysis.work_precision``) and stored in the derived datasets.

Units: the project's (m = 1, P = 10, grain diameter 2R = 1): lengths in grain diameters, time in
the paper's unit, speeds in grain diameters per time unit, frequencies in cycles per time unit.
Indices: grains 0..N-1 from the struck end (the paper counts from 1), contact j between grain
j-1 and grain j, contact 0 = impact point; soliton "kq" is the q-th generated of k strikers.

Command line: ``python -m pipeline --data DIR --out DIR gallery`` (``nox -s figures`` runs it).
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
import xarray as xr

from pipeline.engine.simulate import resolve_dt
from pipeline.publish.report import PAPER, REPORT_NAME, anchor, cell, number
from pipeline.scenes.loading import Scenario, load_scenario
from pipeline.store import netcdf as store
from pipeline.store import provenance
from pipeline.workflow import stages

PAGE_NAME = "index.md"
MISSING = "—"
"""What a cell shows for a value that was not measured (NaN, a -1 index sentinel)."""

CAPTIONS: dict[str, str] = {
    "fig1": (
        "FIG. 1. Compression wave propagation as a function of time. The contact index starts from 0 "
        "to 48, with 50 spheres. See the text for the simulation parameters."
    ),
    "fig2": (
        "FIG. 2. Plot of the coefficient $C'_0(3/2)$ in Eq. (7) as a function of the number of "
        "colliding spheres. At one particular colliding sphere number, the early generated solitons "
        "have larger coefficient values."
    ),
    "fig3": (
        "FIG. 3. Traces of maximum compression and its velocity at each contact point. The first "
        "value in the two-digit index represents the number of colliding spheres and the second one "
        "represents the sequence of generation. For example, the index 32 represents the second "
        "generated soliton from the collision of three spheres."
    ),
    "fig4": (
        "FIG. 4. (a) The propagation of two compression waves after two spheres collide with the "
        "chain with initial gap $\\Delta x_{12}(t=0)=0$. (b) Magnified picture of (a). (c) Except "
        "for $\\Delta x_{12}(t=0)=0.3$, the other conditions are the same as (a). (d) Magnified "
        "picture of (c)."
    ),
    "fig5": (
        "FIG. 5. As the initial gap $\\Delta x_{12}(t=0)$ increases, all the velocities of solitons "
        "approach the value for the one-ball collision case. The upper one is the first generated "
        "soliton, and the lower one is the second generated one."
    ),
    "fig6": (
        "FIG. 6. (a) Kinetic energy of the chain along which a soliton propagates. The inset is an "
        "expanded figure for one full cycle. (b) Velocities of each of the spheres where the "
        "soliton passes at three different times corresponding to *a*, *b*, and *c* in (a)."
    ),
    "fig7": (
        "FIG. 7. Beats of kinetic energy when two solitons propagate along the chain with four "
        "different initial conditions: (a) $\\Delta x_{12}(t=0)=0$, (b) $\\Delta x_{12}(t=0)=0.1$, "
        "(c) $\\Delta x_{12}(t=0)=0.2$, and (d) $\\Delta x_{12}(t=0)=0.3$."
    ),
}
"""The paper's captions of Figs. 1-7, verbatim (PRE 67, 066607; its LaTeX and emphasis kept)."""

SUPPLEMENTARY_CAPTIONS: dict[str, str] = {
    "exponents": (
        "Not a figure of the paper: the power laws of Eq. (5), c = C0'(n) (P/m)^(1/(n+1)) "
        'v0^((n-1)/(n+1)), which the paper states it found ("the generated solitary wave has the '
        "same power exponents with respect to the impact velocity and the material constant as the "
        'continuum theory predicted"): the speed of the leading soliton against v0, P and m.'
    ),
    "work_precision": (
        "Not a figure of the paper: error against run time for every integrator (the paper's Gear "
        "predictor-corrector at dt = 1e-4 among them), which chose the project's default method."
    ),
}


# --------------------------------------------------------------------------------- formatting


def finite(x: object) -> bool:
    try:
        return math.isfinite(float(x))  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return False


def num(x: object, digits: int = 4) -> str:
    """A number to ``digits`` significant digits (``report.number``); "—" when not finite."""
    return number(float(x), digits) if finite(x) else MISSING  # type: ignore[arg-type]


def fixed(x: object, decimals: int = 3) -> str:
    return f"{float(x):.{decimals}f}" if finite(x) else MISSING  # type: ignore[arg-type]


def index(i: object) -> str:
    """A contact or grain index; "—" for the -1 sentinel (not found) or a missing value."""
    return str(int(i)) if finite(i) and int(i) >= 0 else MISSING  # type: ignore[arg-type]


def pm(v: object, u: object, unit: str = "") -> str:
    """``value ± uncertainty unit``, the value to the uncertainty's first digit (as the report)."""
    if not finite(v):
        return MISSING
    v, unit_text = float(v), (f" {unit}" if unit else "")  # type: ignore[arg-type]
    if not finite(u) or float(u) <= 0:  # type: ignore[arg-type]
        return f"{number(v, 6)}{unit_text}"
    u = float(u)  # type: ignore[arg-type]
    decimals = max(-math.floor(math.log10(u)), 0)
    if 1e-3 <= abs(v) < 1e5 or v == 0:
        text = f"{v:.{decimals}f}"
    else:
        sig = max(math.floor(math.log10(abs(v))) - math.floor(math.log10(u)) + 1, 1)
        text = f"{v:.{sig - 1}e}"
    return f"{text} ± {number(u, 1)}{unit_text}"


def paren(v: object, u: object, max_decimals: int = 6) -> str:
    """Compact ``value(uncertainty)``: the uncertainty to one digit, in units of the value's last
    digit (``0.8792(1)`` = 0.8792 ± 0.0001).  At most ``max_decimals`` decimals: a value whose
    uncertainty is below half a unit of that digit is shown without brackets."""
    if not finite(v):
        return MISSING
    v = float(v)  # type: ignore[arg-type]
    if not finite(u) or float(u) <= 0:  # type: ignore[arg-type]
        return f"{v:.{max_decimals}f}"
    u = float(u)  # type: ignore[arg-type]
    decimals = max(-math.floor(math.log10(u)), 0)
    if decimals > max_decimals:
        return f"{v:.{max_decimals}f}"
    return f"{v:.{decimals}f}({round(u * 10**decimals)})"


PAREN_NOTE = (
    "Digits in brackets: the uncertainty in units of the last digit shown "
    "(0.8792(1) = 0.8792 ± 0.0001); no brackets: uncertainty below half a unit of the last digit."
)


def table(header: Sequence[str], rows: Sequence[Sequence[str]], align: str | None = None) -> list[str]:
    """A Markdown table; ``align``: one of ``l r c`` per column (default: first left, rest right)."""
    align = align or "l" + "r" * (len(header) - 1)
    marks = {"l": "---", "r": "---:", "c": ":---:"}
    lines = ["| " + " | ".join(cell(h) for h in header) + " |", "|" + "|".join(marks[a] for a in align) + "|"]
    lines += ["| " + " | ".join(cell(x) for x in row) + " |" for row in rows]
    return lines


def yes_no(x: object) -> str:
    return MISSING if not finite(x) else ("yes" if float(x) else "no")  # type: ignore[arg-type]


def _v(ds: xr.Dataset, name: str, **sel: object) -> float:
    """One value of a derived variable (``sel``: coordinate labels), NaN when absent."""
    if name not in ds:
        return float("nan")
    da = ds[name]
    if sel:
        da = da.sel(sel)
    return float(np.asarray(da.values).reshape(-1)[0]) if da.size else float("nan")


def _attr(ds: xr.Dataset, name: str) -> float:
    x = ds.attrs.get(name)
    return float(x) if finite(x) else float("nan")


# --------------------------------------------------------------------- numbers per figure


def fig1_numbers(ds: xr.Dataset) -> list[str]:
    rows = []
    for s in ds["soliton"].values:
        rows.append(
            [
                str(s),
                fixed(_v(ds, "asymptotic_speed", soliton=s), 5),
                pm(_v(ds, "c0_prime", soliton=s), _v(ds, "c0_prime_uncertainty", soliton=s)),
                f"{index(_v(ds, 'fit_first_contact', soliton=s))}–"
                f"{index(_v(ds, 'fit_last_contact', soliton=s))}",
                index(_v(ds, "settled_contact", soliton=s)),
            ]
        )
    return [
        *table(
            [
                "soliton",
                "speed c (diam./time)",
                "C0'(3/2)",
                "fit window (contacts)",
                "transient ends at contact",
            ],
            rows,
        ),
        "",
        f"Largest relative energy drift of the run: {num(_attr(ds, 'max_energy_rel_drift'), 2)}.",
    ]


def fig2_numbers(ds: xr.Dataset) -> list[str]:
    qs = [int(q) for q in ds["generation"].values]
    rows = []
    for k in ds["strikers"].values:
        row = [f"k = {int(k)}"]
        for q in qs:
            v = _v(ds, "c0_prime", strikers=k, generation=q)
            row.append(
                paren(v, _v(ds, "c0_prime_uncertainty", strikers=k, generation=q))
                if q <= k and finite(v)
                else ""
            )
        rows.append(row)
    return [
        *table(["C0'(3/2)", *(f"q = {q}" for q in qs)], rows),
        "",
        PAREN_NOTE + f" Speeds fitted over the last {int(ds.attrs.get('fit_window', 0)) or MISSING} contacts "
        "of each track; uncertainty = sqrt(fit error² + settle²).",
        "",
        *table(
            ["check", "value"],
            [
                ["speeds settled (max settle/gap ≤ limit)", yes_no(ds.attrs.get("settled"))],
                [
                    "max settle / gap to the neighbouring level",
                    f"{num(_attr(ds, 'max_settle_to_gap'), 3)} "
                    f"(limit {num(_attr(ds, 'settle_to_gap_limit'), 2)})",
                ],
                ["max abs settle of C0'", num(_attr(ds, "max_abs_settle"), 2)],
                ["hierarchy ordered (earlier generated faster)", yes_no(ds.attrs.get("hierarchy_ordered"))],
                [
                    "C0' of one wave with all of one striker's energy",
                    num(_attr(ds, "c0_prime_travelling_wave"), 6),
                ],
                ["chain", f"{int(ds['grains'].values[0])} grains" if "grains" in ds else MISSING],
            ],
            align="lr",
        ),
    ]


def fig3_numbers(ds: xr.Dataset) -> list[str]:
    rows = []
    for s in ds["soliton"].values:
        jmax = _v(ds, "speed_max_contact", soliton=s)
        vmax = _v(ds, "speed", soliton=s, contact=int(jmax)) if finite(jmax) and jmax >= 0 else float("nan")
        rows.append(
            [
                str(s),
                fixed(_v(ds, "asymptotic_speed", soliton=s), 5),
                paren(_v(ds, "c0_prime", soliton=s), _v(ds, "c0_prime_uncertainty", soliton=s)),
                index(_v(ds, "settled_contact", soliton=s)),
                f"{fixed(vmax, 4)} at contact {index(jmax)}" if finite(vmax) else "none (no overshoot)",
            ]
        )
    return [
        *table(
            [
                "soliton kq",
                "asymptotic speed c",
                "C0'(3/2)",
                "transient ends at contact",
                "speed maximum (overshoot)",
            ],
            rows,
        ),
        "",
        "Transient: the first contact from which the speed stays within "
        f"{num(100 * _attr(ds, 'settle_tolerance'), 2)} % of its asymptotic value (the paper: five or six "
        "grains for soliton 11, much longer for multisolitons). Speed maximum: where a soliton that "
        "overshoots its asymptotic speed by more than that starts to slow down. " + PAREN_NOTE,
    ]


def fig4_numbers(ds: xr.Dataset) -> list[str]:
    rows = []
    for g in ds["gap"].values:
        rows.append(
            [
                f"{float(g):g}",
                fixed(_v(ds, "generation_contact", gap=g), 2),
                index(_v(ds, "first_resolved_contact", gap=g)),
                fixed(_v(ds, "detachment_contact", gap=g), 2),
                index(_v(ds, "speed_max_contact", gap=g, primary="22")),
                num(_v(ds, "secondary_max_amplitude", gap=g), 3),
                num(_v(ds, "secondary_amplitude_ratio", gap=g), 3),
            ]
        )
    lines = table(
        [
            "Δx12",
            "generation contact",
            "first resolved contact",
            "detachment contact",
            "soliton 22 starts to slow at contact",
            "secondary max compression (diam.)",
            "secondary / 22 amplitude",
        ],
        rows,
    )
    if "detachment_contact_by_fraction" in ds:
        fr = ds["trough_fraction"].values
        sens = "; ".join(
            f"Δx12 = {float(g):g}: "
            + ", ".join(
                f"{fixed(_v(ds, 'detachment_contact_by_fraction', gap=g, trough_fraction=f), 1)} "
                f"({float(f):g})"
                for f in fr
            )
            for g in ds["gap"].values
        )
        lines += [
            "",
            f"Detachment contact for other trough/peak fractions (fraction in brackets; the table uses "
            f"{num(_attr(ds, 'detach_fraction'), 2)}): {sens}.",
        ]
    lines += [
        "",
        "The paper: the secondary soliton is generated at about the eighth contact and detaches at "
        "around the 22nd (Δx12 = 0), where the second soliton starts to slow down; much smaller "
        "secondary waves at Δx12 = 0.3.",
    ]
    return lines


def fig5_numbers(ds: xr.Dataset) -> list[str]:
    rows = [
        [
            f"{float(g):.1f}",
            paren(
                _v(ds, "c0_prime", gap=g, generation=1), _v(ds, "c0_prime_uncertainty", gap=g, generation=1)
            ),
            paren(
                _v(ds, "c0_prime", gap=g, generation=2), _v(ds, "c0_prime_uncertainty", gap=g, generation=2)
            ),
            num(_v(ds, "deviation", gap=g), 3),
        ]
        for g in ds["gap"].values
    ]
    return [
        *table(
            ["check", "value"],
            [
                [
                    "C0' of one striker (one-ball value)",
                    pm(_v(ds, "c0_prime_single"), _v(ds, "c0_prime_single_uncertainty")),
                ],
                [
                    f"reach gap: both within {num(100 * _attr(ds, 'reach_tolerance'), 2)} % "
                    "of it from Δx12 =",
                    f"{fixed(_v(ds, 'reach_gap'), 3)} diameters",
                ],
                [
                    "C0' of one wave with all of one striker's energy",
                    num(_attr(ds, "c0_prime_travelling_wave"), 6),
                ],
            ],
            align="lr",
        ),
        "",
        *table(
            ["Δx12", "C0' first generated (21)", "C0' second generated (22)", "max |C0'/C0'_11 − 1|"], rows
        ),
        "",
        PAREN_NOTE,
    ]


def fig6_numbers(ds: xr.Dataset) -> list[str]:
    top = ds["profile_top2_grains"] if "profile_top2_grains" in ds else None
    cycles = []
    for c in ds["cycle"].values:
        pair = [int(x) for x in top.sel(cycle=c).values] if top is not None else []
        cycles.append(
            [
                str(c),
                fixed(_v(ds, "cycle_time", cycle=c), 4),
                fixed(_v(ds, "cycle_kinetic_energy", cycle=c), 6),
                (
                    f"{pair[0]}, {pair[1]} (paper: {pair[0] + 1}, {pair[1] + 1})"
                    if len(pair) == 2
                    else MISSING
                ),
                num(_v(ds, "profile_top2_fraction", cycle=c), 3),
            ]
        )
    return [
        *table(
            ["quantity", "measured"],
            [
                [
                    "KE oscillation frequency f (cycles/time)",
                    pm(_v(ds, "ke_frequency"), _v(ds, "ke_frequency_uncertainty")),
                ],
                [
                    "soliton speed c (diam./time)",
                    pm(_v(ds, "soliton_speed"), _v(ds, "soliton_speed_uncertainty")),
                ],
                [
                    "wavelength λ = c / f (diameters; paper: 1)",
                    pm(_v(ds, "wavelength"), _v(ds, "wavelength_uncertainty")),
                ],
                [
                    "steady window",
                    f"t = {fixed(_v(ds, 'window_start'), 2)} – {fixed(_v(ds, 'window_end'), 2)} "
                    f"(contacts {index(_v(ds, 'window_start_contact'))} – "
                    f"{index(_v(ds, 'window_end_contact'))})",
                ],
                [
                    "KE peak to peak (exact solitary wave)",
                    f"{num(_v(ds, 'ke_peak_to_peak'), 4)} "
                    f"({num(_v(ds, 'travelling_wave_ke_peak_to_peak'), 4)})",
                ],
            ],
            align="lr",
        ),
        "",
        *table(
            [
                "point",
                "time",
                "kinetic energy",
                "two fastest grains (ours, from 0)",
                "their share of the positive velocity",
            ],
            cycles,
        ),
        "",
        'a and c: KE maxima, b: the minimum between them, of one steady cycle. The paper: "two consecutive '
        'spheres indexed as 21 and 22 have most of the positive velocity"; we count grains from 0.',
    ]


def fig7_numbers(ds: xr.Dataset) -> list[str]:
    rows = []
    for i in range(ds.sizes["member"]):
        d = ds.isel(member=i)
        rows.append(
            [
                f"{float(d['gap'].values):g}",
                paren(_v(d, "line_frequency", line=1), _v(d, "line_frequency_uncertainty", line=1), 7),
                paren(_v(d, "line_frequency", line=2), _v(d, "line_frequency_uncertainty", line=2), 7),
                paren(_v(d, "beat_frequency"), _v(d, "beat_frequency_uncertainty"), 7),
                paren(_v(d, "line_difference"), _v(d, "line_difference_uncertainty"), 7),
                paren(
                    _v(d, "speed_difference_frequency"), _v(d, "speed_difference_frequency_uncertainty"), 7
                ),
                fixed(_v(d, "beat_period"), 3),
                fixed(_v(d, "beats_in_window"), 1),
            ]
        )
    return [
        *table(
            [
                "Δx12",
                "f1",
                "f2",
                "beat frequency",
                "f1 − f2",
                "(c1 − c2)/λ",
                "beat period",
                "beats in window",
            ],
            rows,
        ),
        "",
        "Frequencies in cycles per time unit: f1, f2 the two lines of the KE spectrum; the beat frequency "
        "from the Hilbert envelope of the KE (independent of the lines); c1, c2 the speeds of the two "
        "solitons from their peak arrival times, λ = 1 grain diameter. " + PAREN_NOTE,
    ]


def exponents_numbers(ds: xr.Dataset) -> list[str]:
    rows = []
    for f in ds["fit"].values:
        rows.append(
            [
                str(ds["fit_variable"].sel(fit=f).values),
                f"{_v(ds, 'fit_n', fit=f):g}",
                str(ds["fit_method"].sel(fit=f).values),
                f"{fixed(_v(ds, 'exponent', fit=f), 10)} ± {num(_v(ds, 'exponent_se', fit=f), 1)}",
                fixed(_v(ds, "exponent_expected", fit=f), 10),
                num(_v(ds, "exponent_tolerance", fit=f), 2),
                str(int(_v(ds, "fit_points", fit=f))),
            ]
        )
    c0 = ", ".join(f"n = {float(n):g}: {fixed(_v(ds, 'C0_prime', n=n), 6)}" for n in ds["n"].values)
    return [
        *table(
            ["swept", "n", "method", "fitted exponent p of c ~ x^p", "the law's p", "tolerance", "runs"],
            rows,
            align="lrlrrrr",
        ),
        "",
        f"C0'(n) at v0 = 1 from the fitted laws: {c0}. Largest energy drift of all runs: "
        f"{num(_v(ds, 'energy_drift_max'), 2)}.",
    ]


def work_precision_numbers(ds: xr.Dataset) -> list[str]:
    at = ds.attrs
    rows = [
        [
            "recommended default (meets every tolerance)",
            f"{at.get('recommended', MISSING)} ({num(1e3 * _attr(ds, 'recommended_wall_time_s'), 3)} ms)",
        ],
        [
            "paper's setting",
            f"{at.get('paper_setting', MISSING)} ({num(1e3 * _attr(ds, 'paper_wall_time_s'), 3)} ms)",
        ],
        [
            "speed-up of the default over the paper's setting",
            f"{num(_attr(ds, 'speedup_recommended_vs_paper'), 3)}x (modelled cost: "
            f"{num(_attr(ds, 'speedup_recommended_vs_paper_model'), 3)}x)",
        ],
    ]
    if "speedup_recommended_vs_paper_paired" in at:
        rows.append(
            [
                "the same, timed in interleaved pairs",
                f"{num(_attr(ds, 'speedup_recommended_vs_paper_paired'), 3)}x",
            ]
        )
    for key, text in (
        ("state", "(a) final state"),
        ("energy", "(b) energy drift"),
        ("c0", "(c) C0'"),
        ("arrival", "(d) arrival time"),
    ):
        rows.append(
            [
                f"cheapest setting meeting {text} ≤ {num(_attr(ds, f'tolerance_{key}'), 2)}",
                str(at.get(f"cheapest_{key}", MISSING)),
            ]
        )
    return [
        *table(["result", "value"], rows, align="lr"),
        "",
        "The full table of settings is `work_precision.md` beside the figure.",
    ]


# --------------------------------------------------------------------------- the figures


@dataclass(frozen=True)
class Figure:
    """One section of the page: a scenario stem, its heading, the caption it stands beside and
    the function that turns its derived dataset into Markdown lines.  ``compute``: compute the
    derived dataset when it is not cached (False: show the section only when it is)."""

    stem: str
    heading: str
    caption: str
    numbers: Callable[[xr.Dataset], list[str]]
    paper: bool = True
    compute: bool = True


FIGURES: tuple[Figure, ...] = (
    Figure("fig1", "Fig. 1: compression waves of two colliding spheres", CAPTIONS["fig1"], fig1_numbers),
    Figure(
        "fig2", "Fig. 2: C0'(3/2) against the number of colliding spheres", CAPTIONS["fig2"], fig2_numbers
    ),
    Figure("fig3", "Fig. 3: maximum compression and speed at each contact", CAPTIONS["fig3"], fig3_numbers),
    Figure("fig4", "Fig. 4: the secondary soliton, Δx12 = 0 and 0.3", CAPTIONS["fig4"], fig4_numbers),
    Figure("fig5", "Fig. 5: soliton speeds against the initial gap", CAPTIONS["fig5"], fig5_numbers),
    Figure("fig6", "Fig. 6: kinetic-energy oscillation of one soliton", CAPTIONS["fig6"], fig6_numbers),
    Figure("fig7", "Fig. 7: beats of the kinetic energy of two solitons", CAPTIONS["fig7"], fig7_numbers),
    Figure(
        "exponents",
        "Supplementary: the speed exponents",
        SUPPLEMENTARY_CAPTIONS["exponents"],
        exponents_numbers,
        paper=False,
    ),
    Figure(
        "work_precision",
        "Supplementary: work-precision study of the integrators",
        SUPPLEMENTARY_CAPTIONS["work_precision"],
        work_precision_numbers,
        paper=False,
        compute=False,
    ),
)
"""The page's sections in order."""


def scenario_of(stem: str) -> Scenario | None:
    path = stages.FIGURES / f"{stem}.yaml"
    return load_scenario(path) if path.exists() else None


def load_derived(stem: str, paths: stages.Paths, compute: bool = True) -> tuple[xr.Dataset | None, str]:
    """The derived dataset of a stem (cached, or computed when ``compute``) and '' -- or None and
    the reason it is missing."""
    try:
        scenario = scenario_of(stem)
        if scenario is None:
            return None, f"figures/{stem}.yaml is not written"
        if compute:
            return stages.analyse_scenario(scenario, paths)[0], ""
        ds = store.read_dataset(stages.derived_path(scenario, paths))
        return (ds, "") if ds is not None else (None, f"no cached derived dataset (run `figure {stem}`)")
    except Exception as exc:  # noqa: BLE001 -- one broken figure must not hide the others
        return None, f"{type(exc).__name__}: {exc}"


# ------------------------------------------------------------------------------ the scene


def short(x: float) -> str:
    """A step or tolerance, 3 significant digits: ``0.0109``, ``1e-4``, ``5e-5``."""
    if x == 0 or 1e-3 <= abs(x) < 1e4:
        return f"{x:.3g}"
    mant, exp = f"{x:.2e}".split("e")
    mant = mant.rstrip("0").rstrip(".")
    return f"{mant}e{int(exp)}"


def method_text(scene, absolute: bool = True) -> str:
    """Integrator and step of a scene: absolute dt, or dt_natural (a fraction of the natural time
    A/v0) with, when ``absolute``, its value in time units."""
    m = scene.method
    if m.integrator == "dop853":
        return f"dop853 (adaptive, rtol {short(m.rtol)})"
    if m.dt is not None:
        return f"{m.integrator}, dt = {short(m.dt)}"
    if not absolute:
        return f"{m.integrator}, dt = {short(m.dt_natural)} A/v0"
    return f"{m.integrator}, dt = {short(m.dt_natural)} A/v0 = {short(resolve_dt(scene))}"


def methods_text(scenes: Sequence) -> str:
    """The methods of a group's runs: each distinct one, or their dt_natural when the absolute
    step varies with the sweep (v0, P, m), or just the integrators of a long ladder."""
    for absolute in (True, False):
        texts = _unique([method_text(s, absolute) for s in scenes])
        if len(texts) <= 3:
            return "; ".join(texts)
    return f"{len(texts)} settings of " + ", ".join(_unique([s.method.integrator for s in scenes]))


def _values_text(values: Sequence[object]) -> str:
    if not values:
        return ""
    if all(isinstance(v, (int, float)) for v in values):
        shown = [short(float(v)) for v in values]
        return ", ".join(shown) if len(shown) <= 5 else f"{shown[0]}, {shown[1]}, …, {shown[-1]}"
    return f"{len(values)} labelled settings"


def _stop_text(scene) -> str:
    s = scene.stop
    if s.front_contact is not None:
        return f"until the front passes contact {s.front_contact}"
    return f"to t = {s.time:g}"


def _unique(items: Sequence[str]) -> list[str]:
    return list(dict.fromkeys(items))


def _join(values: Sequence[str], most: int = 3) -> str:
    """Distinct values joined with "/" (or "first … last" when there are more than ``most``)."""
    values = _unique(values)
    return "/".join(values) if len(values) <= most else f"{values[0]} … {values[-1]}"


def _description(group) -> str:
    """A group's description: the scene's own (before the sweep), or the members' when the sweep
    does not change it; the group's name when a sweep sets it per member and there is no other."""
    if group.base is not None and group.base.description:
        return group.base.description
    texts = _unique([m.scene.description for m in group.members])
    return texts[0] if len(texts) == 1 and texts[0] else group.name


def scene_lines(scenario: Scenario) -> list[str]:
    """What our scene is: the file's title and, per scene group, its description, sweep, chain,
    strikers, integrator and step, and stop."""
    lines = [f"**Our scene** (`figures/{scenario.file.name}`): {scenario.title}", ""]
    for name, g in scenario.groups.items():
        scenes = [m.scene for m in g.members]
        sweep = "; ".join(f"{d} = {_values_text(v)}" for d, v in g.dims.items())
        runs = f"{len(scenes)} run{'s' if len(scenes) > 1 else ''}" + (f" (sweep {sweep})" if sweep else "")
        lines.append(
            f"- `{name}`: {_description(g)}. {runs}; "
            f"{_join([str(s.chain.grains) for s in scenes])} grains, "
            f"{_join([str(s.strikers.count) for s in scenes])} striker(s) at "
            f"v0 = {_join([f'{s.strikers.velocity:g}' for s in scenes])}; "
            f"{methods_text(scenes)}; {_stop_text(scenes[0])}."
        )
    return lines


# ------------------------------------------------------------------------------- the page


def _claims_line(stem: str, report_link: str) -> str:
    from pipeline.publish.claims import CLAIMS

    ids = [c.id for c in CLAIMS if c.figure == stem]
    if not ids:
        return ""
    links = ", ".join(f"[{i}]({report_link}#{anchor(i)})" for i in ids)
    return f"Checked in the replication report: {links}."


def section(
    fig: Figure, ds: xr.Dataset | None, why: str, paths: stages.Paths, image_dir: str = ""
) -> list[str]:
    """One figure's section: heading, image, caption, scene, numbers, claims."""
    lines = [f"## {fig.heading}", ""]
    if (Path(paths.out) / f"{fig.stem}.png").exists():
        lines += [f"![{fig.heading}]({image_dir}{fig.stem}.png)", ""]
    else:
        lines += [f"*Figure not drawn yet: `python -m pipeline figure {fig.stem}`.*", ""]
    who = "Paper" if fig.paper else "About"
    lines += [f"> **{who}:** {' '.join(fig.caption.split())}", ""]
    try:
        scenario = scenario_of(fig.stem)
        if scenario is not None:
            lines += [*scene_lines(scenario), ""]
    except Exception as exc:  # noqa: BLE001
        lines += [f"*Scenario file could not be read: {type(exc).__name__}: {cell(exc)}*", ""]
    lines += ["**Measured**", ""]
    if ds is None:
        lines += [f"*Not available: {cell(why)}*", ""]
    else:
        try:
            lines += [*fig.numbers(ds), ""]
        except Exception as exc:  # noqa: BLE001 -- a derived variable renamed must not break the page
            lines += [f"*Could not read the numbers: {type(exc).__name__}: {cell(exc)}*", ""]
        commit = str(ds.attrs.get("code_commit", ""))[:12]
        made = str(ds.attrs.get("history", "")).replace(" created", "")
        if commit or made:
            lines += [
                f"<sub>Derived dataset made {made or MISSING}, code `{commit or MISSING}`"
                f"{' (uncommitted changes)' if str(ds.attrs.get('code_dirty', '0')) == '1' else ''}.</sub>",
                "",
            ]
    claims = _claims_line(fig.stem, f"{image_dir}{REPORT_NAME}")
    if claims:
        lines += [claims, ""]
    return lines


def sections(paths: stages.Paths) -> list[tuple[Figure, xr.Dataset | None, str]]:
    """Every figure with its derived dataset (or the reason it is missing); a figure that is
    computed only from cache (``compute=False``) and is not cached is left out."""
    out = []
    for fig in FIGURES:
        ds, why = load_derived(fig.stem, paths, compute=fig.compute)
        if ds is None and not fig.compute:
            continue
        out.append((fig, ds, why))
    return out


def render(
    paths: stages.Paths,
    image_dir: str = "",
    stamp: str | None = None,
    loaded: Sequence[tuple[Figure, xr.Dataset | None, str]] | None = None,
) -> str:
    """The page as Markdown.  ``image_dir``: prefix of the image and report links (``""`` for
    the page in ``paths.out``; ``"out/"`` for a page in ``figures/``)."""
    loaded = sections(paths) if loaded is None else loaded
    version = provenance.code_version(stages.REPO)
    stamp = stamp or datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    toc = [f"- [{f.heading}](#{_heading_anchor(f.heading)})" for f, _, _ in loaded]
    lines = [
        "# Figures of the paper, replicated",
        "",
        f"*{PAPER}*",
        "",
        (
            f"Generated {stamp} from the derived datasets under `{paths.data}`; code commit "
            f"`{version['commit'][:12]}`{' (uncommitted changes)' if version['dirty'] else ''}. "
            f"Every claim is checked in the [replication report]({image_dir}{REPORT_NAME})."
        ),
        "",
        (
            "Units: m = 1, P = 10, grain diameter 2R = 1; lengths in grain diameters, time in the paper's "
            "unit, speeds in diameters per time unit, frequencies in cycles per time unit. Grains are "
            "counted from 0 at the struck end (the paper counts from 1); contact j lies between grain j−1 "
            "and grain j, "
            "contact 0 is the impact point; soliton kq is the q-th generated of k strikers."
        ),
        "",
        *toc,
        "",
    ]
    for fig, ds, why in loaded:
        lines += section(fig, ds, why, paths, image_dir)
    lines += [
        "---",
        "",
        "Regenerate: `nox -s figures`, or `python -m pipeline --data DATA --out OUT gallery`.",
        "",
    ]
    return "\n".join(lines)


def _heading_anchor(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, spaces to hyphens, punctuation dropped."""
    text = heading.strip().lower()
    return "".join(ch if ch.isalnum() or ch in "-_" else "-" if ch == " " else "" for ch in text)


def write_gallery(paths: stages.Paths) -> Path:
    """Write ``paths.out / "index.md"`` (atomically: a temporary file of this process, renamed into
    place) and return its path.  Derived datasets are read from the cache or computed."""
    out = Path(paths.out)
    out.mkdir(parents=True, exist_ok=True)
    path = out / PAGE_NAME
    tmp = path.with_name(f".{PAGE_NAME}.{os.getpid()}.tmp")
    tmp.write_text(render(paths), encoding="utf-8")
    tmp.replace(path)
    return path
