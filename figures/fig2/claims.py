"""fig2: ``CLAIMS`` and their measures (see the package's docstring)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import xarray as xr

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
