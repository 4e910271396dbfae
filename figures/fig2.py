"""C0'(3/2) of every primary soliton against the number of colliding spheres k.

Runs ``fig2.yaml``: group ``strikers`` (k = 1..10 touching strikers on 300 grains).  Derived on
(strikers, generation), NaN where generation q > k: the speed table of every primary soliton kq
(fitted over the last ``so.FIT_WINDOW`` contacts of its track), ``settle_to_gap`` = |settle| /
(C0' gap to the neighbouring level q-1, q+1 of the same k), and ``grains`` (strikers).  Attrs:
``max_settle_to_gap``, ``settled`` (1 when below ``SETTLE_TO_GAP_LIMIT``), ``hierarchy_ordered``
(1 when C0' falls with generation at every k) and ``c0_prime_travelling_wave`` (one solitary wave
carrying all of one striker's energy).  In the drawing the points of one generation q are joined
across k; the dashed line is that travelling wave.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from pipeline.analysis import solitons as so
from pipeline.analysis.hierarchy import neighbour_gaps
from pipeline.analysis.travelling_wave import C0_prime_if_all_energy
from pipeline.publish.claims import (
    SIGMAS,
    Claim,
    Measurement,
    NotEvaluated,
    below_upper,
    exceeds_lower,
    in_bounds,
    least_significant,
)
from pipeline.publish.plotting import save_figure
from pipeline.publish.text import MISSING, PAREN_NOTE, attr, finite, num, paren, table, value, yes_no
from pipeline.store.variables import Variable, shared

SETTLE_TO_GAP_LIMIT = 0.05
"""A speed counts as settled when |settle| is below this fraction of the C0' gap to the
neighbouring hierarchy level(s)."""

VARIABLES = {
    **so.speed_variables(("strikers", "generation")),
    "settle_to_gap": Variable(
        ("strikers", "generation"), "1", "|settle| / C0' gap to the neighbouring level"
    ),
    "grains": Variable(("strikers",), "1", "chain length"),
    **shared("strikers", "generation"),
}


# ------------------------------------------------------------------------------ analysis


def analyse(raws: dict[str, xr.Dataset]) -> xr.Dataset:
    """C0' of every primary soliton of every k, and how well the speeds have settled (see the
    module docstring)."""
    (ds,) = raws.values()
    members = so.members_of(ds)
    ks = [so.physics_of(ds, m).strikers for m in members]
    kmax = max(ks)
    order = np.argsort(ks)
    speeds = so.SpeedTable()
    grains = []
    for i in order:
        m = members[i]
        phys = so.physics_of(ds, m)
        grains.append(phys.grains)
        _, prim = so.primaries(ds, m, phys.strikers)
        for q in range(kmax):
            speeds.add(prim[q] if q < len(prim) else None, phys, so.FIT_WINDOW, 0, so.SETTLE_TOLERANCE)
    arr = speeds.arrays((len(ks), kmax))
    gaps = neighbour_gaps(arr["c0_prime"])
    ratio = np.abs(arr["c0_prime_settle"]) / gaps
    n = so.physics_of(ds, members[0]).law.n
    c = arr["c0_prime"]
    ordered = all(np.all(np.diff(row[np.isfinite(row)]) < 0) for row in c)
    dims = ("strikers", "generation")
    out = xr.Dataset(
        {
            **{k: (dims, v) for k, v in arr.items()},
            "settle_to_gap": (dims, ratio),
            "grains": (("strikers",), np.array(grains, dtype=np.int32)),
        },
        coords={
            "strikers": ("strikers", np.array(sorted(ks), dtype=np.int32)),
            "generation": ("generation", np.arange(1, kmax + 1, dtype=np.int32)),
        },
    )
    max_ratio = float(np.nanmax(ratio)) if np.isfinite(ratio).any() else math.nan
    out.attrs.update(
        {
            **so.common_attrs(so.FIT_WINDOW),
            **so.run_attrs(ds),
            "c0_prime_travelling_wave": C0_prime_if_all_energy(n),
            "max_settle_to_gap": max_ratio,
            "max_abs_settle": float(np.nanmax(np.abs(arr["c0_prime_settle"]))),
            "settle_to_gap_limit": SETTLE_TO_GAP_LIMIT,
            "settled": int(max_ratio < SETTLE_TO_GAP_LIMIT),
            "hierarchy_ordered": int(ordered),
            "settle_note": (
                "speeds have settled: the change of C0' between the late window and the adjacent earlier "
                f"window ({so.FIT_WINDOW} contacts each) is at most max_settle_to_gap times the C0' gap between "
                "neighbouring hierarchy levels"
            ),
        }
    )
    return out


# ------------------------------------------------------------------------------ page


def numbers(ds: xr.Dataset) -> list[str]:
    """The table C0'(k, q) and the checks of the settling and the hierarchy."""
    qs = [int(q) for q in ds["generation"].values]
    rows = []
    for k in ds["strikers"].values:
        row = [f"k = {int(k)}"]
        for q in qs:
            v = value(ds, "c0_prime", strikers=k, generation=q)
            row.append(
                paren(v, value(ds, "c0_prime_uncertainty", strikers=k, generation=q))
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
                    f"{num(attr(ds, 'max_settle_to_gap'), 3)} (limit {num(attr(ds, 'settle_to_gap_limit'), 2)})",
                ],
                ["max abs settle of C0'", num(attr(ds, "max_abs_settle"), 2)],
                ["hierarchy ordered (earlier generated faster)", yes_no(ds.attrs.get("hierarchy_ordered"))],
                [
                    "C0' of one wave with all of one striker's energy",
                    num(attr(ds, "c0_prime_travelling_wave"), 6),
                ],
                ["chain", f"{int(ds['grains'].values[0])} grains" if "grains" in ds else MISSING],
            ],
            align="lr",
        ),
    ]


# ------------------------------------------------------------------------------ claims


def _fig2_table(ds: xr.Dataset) -> tuple[np.ndarray, np.ndarray, list[int]]:
    """(C0'(k, q), its uncertainty, the k of each row), rows sorted by k; the k must be 1, 2, ...
    consecutively (the paper's Fig. 2 has k = 1..10)."""
    c = np.asarray(ds["c0_prime"].values, dtype=float)
    u = np.asarray(ds["c0_prime_uncertainty"].values, dtype=float)
    ks = [int(k) for k in np.asarray(ds["strikers"].values)]
    order = np.argsort(ks)
    ks = [ks[i] for i in order]
    if ks != list(range(1, len(ks) + 1)) or len(ks) < 10:
        raise NotEvaluated(f"Fig. 2 needs k = 1..10 strikers (have {ks})")
    return c[order], u[order], ks


def _hierarchy_pairs(ds: xr.Dataset) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """C0'(k, q) - C0'(k, q+1) and its uncertainty for every k >= 2 and q = 1..k-1 (with labels)."""
    c, u, ks = _fig2_table(ds)
    diffs, sig, labels = [], [], []
    for i, k in enumerate(ks):
        for q in range(k - 1):
            diffs.append(c[i, q] - c[i, q + 1])
            sig.append(math.hypot(u[i, q], u[i, q + 1]))
            labels.append(f"{k}{q + 1}-{k}{q + 2}")
    return np.array(diffs), np.array(sig), labels


def hierarchy_measure(ds: xr.Dataset, *, sigmas: float) -> Measurement:
    """For every k = 2..10, C0'(k, q) strictly decreases with q = 1..k: the smallest margin, in
    sigma of the pair's difference, of C0'(k, q) - C0'(k, q+1) over all 45 pairs (lower bound
    3 sigma)."""
    d, s, labels = _hierarchy_pairs(ds)
    return least_significant(d, s, labels, "consecutive pairs (k, q), (k, q+1), k = 2..10", sigmas)


def leading_grows_measure(ds: xr.Dataset, *, sigmas: float) -> Measurement:
    """The leading coefficient C0'(k, 1) strictly increases with k = 1..10: the smallest margin,
    in sigma of the step's difference, of C0'(k+1, 1) - C0'(k, 1) over k = 1..9 (lower bound
    3 sigma)."""
    c, u, ks = _fig2_table(ds)
    d = np.diff(c[:, 0])
    s = np.hypot(u[1:, 0], u[:-1, 0])
    m = least_significant(d, s, [f"{k}1-{k + 1}1" for k in ks[:-1]], "steps k -> k+1", sigmas)
    return dataclasses.replace(
        m, note=m.note + "; C0'(k,1), k = 1..10: " + ", ".join(f"{x:.5f}" for x in c[:, 0])
    )


def settled_measure(ds: xr.Dataset) -> Measurement:
    """The speeds have settled: the largest |settle| / (C0' gap to the neighbouring level) over
    every soliton (derived attr ``max_settle_to_gap``), below ``settle_to_gap_limit``."""
    for name in ("max_settle_to_gap", "settle_to_gap_limit", "max_abs_settle"):
        if name not in ds.attrs:
            raise KeyError(f"fig2 derived attr {name!r} is missing")
    ratio = ds["settle_to_gap"]
    worst = np.unravel_index(int(np.nanargmax(ratio.values)), ratio.shape)
    k, q = int(ds["strikers"].values[worst[0]]), int(ds["generation"].values[worst[1]])
    return Measurement(
        float(ds.attrs["max_settle_to_gap"]),
        0.0,
        "1",
        upper=float(ds.attrs["settle_to_gap_limit"]),
        note=f"worst soliton ({k},{q}); largest |settle| {float(ds.attrs['max_abs_settle']):.2g} in C0'; "
        f"windows of {ds.attrs.get('fit_window', '?')} contacts on {int(np.max(ds['grains'].values))} grains",
    )


def k_dependence_measure(ds: xr.Dataset, *, sigmas: float) -> Measurement:
    """The smallest |C0'(k, 1) - C0'(1, 1)| over k >= 2 (lower bound: 3 sigma)."""
    c = np.asarray(ds["c0_prime"].values, dtype=float)
    u = np.asarray(ds["c0_prime_uncertainty"].values, dtype=float)
    ks = list(np.asarray(ds["strikers"].values))
    if 1 not in ks or len(ks) < 2:
        raise NotEvaluated("needs the one-striker run and at least one more")
    i1 = ks.index(1)
    d = np.array([abs(c[i, 0] - c[i1, 0]) for i in range(len(ks)) if i != i1])
    s = np.array([math.hypot(u[i, 0], u[i1, 0]) for i in range(len(ks)) if i != i1])
    if not np.all(np.isfinite(d / s)):
        return Measurement(
            math.nan, math.nan, "1", lower=0.0, note="a leading C0' or its uncertainty is undefined"
        )
    j = int(np.argmin(d / s))
    return Measurement(
        float(d[j]),
        float(s[j]),
        "1",
        lower=sigmas * float(s[j]),
        note=f"C0'(1,1) = {c[i1, 0]:.5f}; C0'(k,1) for k = 2..: "
        + ", ".join(f"{c[i, 0]:.4f}" for i in range(len(ks)) if i != i1),
    )


CLAIMS = [
    Claim(
        id="fig2-depends-on-k",
        kind="physics",
        bite="paper_checks/test_figure_bites.py::test_fig1_fig2_strikers_that_never_interact",
        paper_words="the coefficient C'0(3/2) in Eq. (7) depends on the number of colliding spheres and the "
        "sequential occurrence of the collisions.",
        measure=k_dependence_measure,
        check=in_bounds,
        tolerance_text="the first soliton's C0' of every k ≥ 2 differs from the one-ball value by at least 3σ (σ: the "
        "analysis's C0' uncertainty, fit error and late-window settling combined)",
        where="Sec. III A; Fig. 2",
        expected_text="≠ C0'(1 ball)",
        choices={"sigmas": SIGMAS},
    ),
    Claim(
        id="fig2-leading-grows",
        kind="physics",
        bite="paper_checks/test_figure_bites.py::test_fig1_fig2_strikers_that_never_interact",
        paper_words="Figure 2 shows the hierarchical form of the coefficients. … FIG. 2. Plot of the coefficient "
        "C'0(3/2) in Eq. (7) as a function of the number of colliding spheres.",
        measure=leading_grows_measure,
        check=exceeds_lower,
        tolerance_text="read from the paper's Fig. 2 (the top point rises with the number of spheres): C0'(k+1,1) − "
        "C0'(k,1) > 3σ of that difference for every k = 1..9 (σ: the analysis's C0' uncertainty, fit "
        "error and late-window settling combined, in quadrature for the two); value: the smallest "
        "margin in σ",
        where="Sec. III A; Fig. 2",
        expected_text="C0'(k,1) < C0'(k+1,1)",
        choices={"sigmas": SIGMAS},
    ),
    Claim(
        id="fig2-hierarchy",
        kind="physics",
        bite="paper_checks/test_figure_bites.py::test_fig1_fig2_strikers_that_never_interact",
        paper_words="At one particular colliding sphere number, the early generated solitons have larger "
        "coefficient values.",
        measure=hierarchy_measure,
        check=exceeds_lower,
        tolerance_text="for every k = 2..10 and q = 1..k−1: C0'(k,q) − C0'(k,q+1) > 3σ of that difference (σ as for "
        "fig2-leading-grows); a soliton not found fails the claim; value: the smallest margin in σ over "
        "the 45 pairs",
        where="Sec. III A; Fig. 2",
        expected_text="C0'(k,q) > C0'(k,q+1)",
        choices={"sigmas": SIGMAS},
    ),
    Claim(
        id="fig2-settled",
        kind="numerics",
        paper_words="When we needed more spheres for the velocity to settle down, we increased the grain number to 200.",
        measure=settled_measure,
        check=below_upper,
        tolerance_text="largest |C0'(late window) − C0'(adjacent earlier window)| / (C0' gap to the neighbouring level) "
        "over every soliton < settle_to_gap_limit (0.05), the analysis's own settled criterion "
        "(docs/solitons.md): from one 30-contact window to the next no speed moves by more than 5 % "
        "of its distance to the neighbouring level, small against the separations fig2-hierarchy and "
        "fig2-leading-grows resolve. The measured value (≈ 0.02, soliton (10,10)) is in the report; the "
        "limit, not the measured value, is what is asserted",
        where="Sec. II; Fig. 2 (our chains: 300 grains)",
        expected_text="settled",
    ),
]


# ------------------------------------------------------------------------------ drawing


def plot(derived: xr.Dataset, stem_path: Path) -> list[Path]:
    """Write ``<stem_path>.png`` and ``.pdf``."""
    c = derived["c0_prime"]
    u = derived["c0_prime_uncertainty"]
    ks = derived["strikers"].values
    gens = derived["generation"].values
    cmap = plt.get_cmap("viridis")
    fig, ax = plt.subplots(figsize=(7.8, 4.8))
    for i, q in enumerate(gens):
        y = c.sel(generation=q).values
        e = u.sel(generation=q).values
        ok = np.isfinite(y)
        if not ok.any():
            continue
        col = cmap(i / max(1, len(gens) - 1))
        ax.plot(ks[ok], y[ok], "-", color=col, lw=0.8, alpha=0.6)
        ax.errorbar(ks[ok], y[ok], yerr=e[ok], fmt="o", ms=4.5, color=col, capsize=3, label=f"q = {q}")
    ref = derived.attrs["c0_prime_travelling_wave"]
    ax.axhline(
        ref, color="C3", ls="--", lw=1, label=f"one solitary wave with all\nof one ball's energy ({ref:.4f})"
    )
    ax.set_xlim(0.5, ks.max() + 0.5)
    ax.set_xticks(ks)
    ax.set_xlabel("number of colliding spheres k")
    ax.set_ylabel(r"$C_0'(3/2) = c\,/\,[(P/m)^{2/5} v_0^{1/5}]$")
    ax.legend(
        title="generation q (kq)",
        fontsize=7.5,
        title_fontsize=8,
        loc="center left",
        bbox_to_anchor=(1.02, 0.5),
        frameon=False,
    )
    ax.set_title(
        f"speeds fitted over the last {derived.attrs['fit_window']} contacts of each soliton's track\n"
        f"error bars (fit error and window-to-window change) at most {np.nanmax(u.values):.0e}",
        fontsize=8,
    )
    fig.tight_layout()
    return save_figure(fig, stem_path)
