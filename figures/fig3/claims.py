"""Fig. 3's claims: the transients of the solitons kq.

Besides the paper's claims about the transients, ``single-c0-travelling-wave`` compares the
one-striker C0' (soliton 11) with an independent reference the project computes by another
method (the exact solitary wave of the lattice, ``pipeline.analysis.travelling_wave``, at the
measured amplitude), within the run's measured numerical errors; it reads the step error the
exponent study measures (``needs = ("fig3", "exponents")``)."""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from pipeline.analysis import solitons as so
from pipeline.analysis import sweeps as sw
from pipeline.publish.claims import (
    SIGMAS,
    Choice,
    Claim,
    Evidence,
    Measurement,
    NotEvaluated,
    in_bounds,
    within_tolerance,
)
from pipeline.store import members

SETTLE = Choice(
    value=so.SETTLE_TOLERANCE,
    values=(3e-3, 1e-3, 3e-4, 1e-4),
    reason="the transient criterion of the whole analysis (pipeline.analysis.solitons.SETTLE_TOLERANCE, "
    "the same for Figs. 3, 4 and 5), set with the analysis and not for this claim; the values span a "
    "factor ~3 and ~10 either way",
)
"""The settle tolerance of the transient claims: the speed within this (relative) of its
late-window value from the settled contact on."""


def settled(ds: xr.Dataset, label: str, settle_tolerance: float) -> int:
    """Settled contact of soliton ``label`` at ``settle_tolerance``, recomputed from the stored
    speeds (the stored ``settled_contact`` at the analysis's tolerance)."""
    s = ds.sel(soliton=label)
    return so.settled_contact_of(
        ds["contact"].values,
        s["speed"].values,
        float(s["asymptotic_speed"]),
        settle_tolerance,
        int(s["fit_last_contact"]),
    )


def single_transient_measure(ds: xr.Dataset, *, settle_tolerance: float) -> Measurement:
    """The contact from which the speed of soliton 11 stays within ``settle_tolerance`` of its
    asymptotic value."""
    j = settled(ds, "11", settle_tolerance)
    return Measurement(
        float(j),
        0.5,
        "contacts",
        expected=5.5,
        tolerance=1.5,
        note=f"settle tolerance {settle_tolerance} (relative speed); integer contact, ±0.5",
    )


def multi_transient_measure(ds: xr.Dataset, *, settle_tolerance: float) -> Measurement:
    """Transient length of the two-striker solitons (the shorter of 21, 22) over that of
    soliton 11."""
    j11, j21, j22 = (settled(ds, k, settle_tolerance) for k in ("11", "21", "22"))
    if min(j11, j21, j22) <= 0:
        raise NotEvaluated(f"a settled contact is undefined (11: {j11}, 21: {j21}, 22: {j22})")
    ratio = min(j21, j22) / j11
    return Measurement(
        ratio,
        0.5 * ratio * math.hypot(1 / j11, 1 / min(j21, j22)),
        "1",
        lower=2.0,
        note=f"settled contacts: 11 at {j11}, 21 at {j21}, 22 at {j22}",
    )


def _local_speed_noise(ds: xr.Dataset, j: int) -> float:
    """Scatter of the local speed of the settled single soliton 11 (grain diameters / time),
    from 10 contacts after its settled contact ``j`` on."""
    v = np.asarray(ds.sel(soliton="11")["speed"].values, dtype=float)
    late = v[j + 10 :]
    late = late[np.isfinite(late)]
    return float(np.std(np.diff(late)) / math.sqrt(2)) if late.size > 4 else math.nan


def multi_trend_measure(ds: xr.Dataset, *, settle_tolerance: float) -> Measurement:
    """After the single-soliton transient (contact j0 where 11 has settled), soliton 21 speeds up
    to its asymptotic speed and soliton 22 slows down to it: the smaller of the two relative
    changes (21: (c_inf - min c)/c_inf, 22: (max c - c_inf)/c_inf over contacts >= j0)."""
    j0 = settled(ds, "11", settle_tolerance)
    out = {}
    for label, sign in (("21", +1), ("22", -1)):
        s = ds.sel(soliton=label)
        v = np.asarray(s["speed"].values, dtype=float)[j0:]
        c_inf = float(s["asymptotic_speed"])
        v = v[np.isfinite(v)]  # a chain too short for the soliton to arrive: no value, NaN
        ext = (v.min() if sign > 0 else v.max()) if v.size else math.nan
        out[label] = sign * (c_inf - ext) / c_inf
    noise = _local_speed_noise(ds, j0) / float(ds.sel(soliton="11")["asymptotic_speed"])
    smaller = min(out.values())
    return Measurement(
        smaller,
        noise,
        "1",
        lower=10.0 * noise,
        note=f"from contact {j0}: 21 speeds up by {out['21']:.3g}, 22 slows down by {out['22']:.3g} "
        "(relative); uncertainty: scatter of the local speed of the settled soliton 11",
    )


TW_ERROR_BUDGET = 1e-6
"""Largest relative error budget (the tolerance of the travelling-wave comparison) at which the
comparison still says something about C0': the level of the smallest C0' differences the figure
claims resolve (Fig. 5 reaches the one-ball value to 1e-3, Fig. 2's hierarchy steps are >= 5e-3,
their uncertainties ~1e-9 to 1e-5).  A run whose own measured errors exceed it fails."""


def _single_striker_run(evidence: Evidence) -> tuple[dict, float]:
    """The scene and absolute step of the one-striker run of Fig. 3 (soliton 11)."""
    for raw in evidence.raws("fig3").values():
        scenes = members.scenes(raw)
        dts = members.values(raw, "dt")
        for scene, dt in zip(scenes, dts):
            if int(scene["strikers"]["count"]) == 1:
                return scene, float(dt)
    raise NotEvaluated("fig3 has no one-striker run")


def _step_error_at(evidence: Evidence, scene: dict, dt: float) -> tuple[float, str]:
    """Relative speed error of the step of ``scene`` (integrator and dt / (A/v0)), measured in the
    exponent study on the dimensionlessly identical run (same n, same fraction of A/v0): the
    larger of the halving estimate ``step_error_v0`` and, where the study has the paper-method
    run at the same v0, |c(this method) / c(gear4, dt = 1e-4) - 1| over the same contacts."""
    ex = evidence["exponents"]
    n = float(scene["law"]["n"])
    method, frac = sw.natural_step(scene, dt)
    raws = evidence.raws("exponents")
    if "velocity" not in raws:
        raise KeyError("exponents has no `velocity` group")
    vel = raws["velocity"]
    same = [
        sw.natural_step(sc, float(d))
        for sc, d in zip(members.scenes(vel), members.values(vel, "dt"))
        if math.isclose(float(sc["law"]["n"]), n, rel_tol=1e-12)
    ]
    if not same:
        raise NotEvaluated(f"the exponent study has no v0 sweep at n = {n:g}")
    if not all(m == method and math.isclose(f, frac, rel_tol=1e-9) for m, f in same):
        raise NotEvaluated(
            f"fig3 runs {method} at dt = {frac:.4g} A/v0 but the exponent study measures the step error of "
            f"{same[0][0]} at {same[0][1]:.4g} A/v0: no measured step error applies"
        )
    ns = np.asarray(ex["n"].values, dtype=float)
    i = int(np.argmin(np.abs(ns - n)))
    eps_half = float(np.asarray(ex["step_error_v0"].values)[i])
    v0 = float(scene["strikers"]["velocity"])
    eps, how = eps_half, f"halving: {eps_half:.2g}"
    if "v0_paper" in ex.coords and "speed_paper" in ex and math.isclose(n, 1.5):
        vp = np.asarray(ex["v0_paper"].values, dtype=float)
        vv = np.asarray(ex["v0"].values, dtype=float)
        hp, hv = (
            np.flatnonzero(np.isclose(vp, v0, rtol=1e-12)),
            np.flatnonzero(np.isclose(vv, v0, rtol=1e-12)),
        )
        if hp.size and hv.size:
            c_ours = float(np.asarray(ex["speed_v0"].values)[i, hv[0]])
            c_paper = float(np.asarray(ex["speed_paper"].values)[hp[0]])
            cross = abs(c_ours / c_paper - 1.0)
            eps = max(eps, cross)
            how += f", vs the paper's gear4 at dt = 1e-4: {cross:.2g}"
    if not math.isfinite(eps):
        raise NotEvaluated("the step error of the exponent study is not finite")
    return eps, f"{method} at dt = {frac:.3g} A/v0 ({how})"


def travelling_wave_measure(ds: xr.Dataset, *, evidence: Evidence, sigmas: float) -> Measurement:
    """The one-striker C0' (soliton 11, late window) against the C0' of the exact solitary wave
    of the lattice (``pipeline.analysis.travelling_wave``) that has the same amplitude:
    ``c_TW = C0(n) (P/m)^(1/2) A^((n-1)/2)`` (Eq. 3) with A the mean peak compression of 11 over the
    contacts of its speed fit, turned into C0' with the run's (P/m)^(1/(n+1)) v0^((n-1)/(n+1)).

    Tolerance (relative, times the expected C0'): 3 x the quadrature of the fit's measured
    errors -- standard error of c, its settle term (late minus earlier window), and the scatter
    of A over the window carried through c ~ A^((n-1)/2) -- plus the step's speed error measured
    in the exponent study (:func:`_step_error_at`); the travelling wave's C0 is converged to
    ~1e-16 (same value at 16, 32 and 64 grid points per grain)."""
    s = ds.sel(soliton="11")
    j0, j1 = int(s["fit_first_contact"]), int(s["fit_last_contact"])
    if j0 < 0 or j1 < j0:
        raise NotEvaluated("soliton 11 has no late fit window")
    A, sA, c_tw = (float(s[v]) for v in ("window_amplitude", "window_amplitude_std", "travelling_wave_speed"))
    if not math.isfinite(A):
        raise NotEvaluated("soliton 11 has fewer than 3 amplitudes in its fit window")
    c, c0p = float(s["asymptotic_speed"]), float(s["c0_prime"])
    scene, dt = _single_striker_run(evidence)
    n = float(scene["law"]["n"])
    expected = c_tw * c0p / c  # the same (P/m)^(1/(n+1)) v0^((n-1)/(n+1)) as the run's C0'
    rel_fit = float(s["c0_prime_stderr"]) / c0p
    rel_settle = abs(float(s["c0_prime_settle"])) / c0p
    rel_amp = 0.5 * (n - 1.0) * sA / A
    eps, step_how = _step_error_at(evidence, scene, dt)
    rel_tol = sigmas * math.sqrt(rel_fit**2 + rel_settle**2 + rel_amp**2) + eps
    return Measurement(
        c0p,
        math.hypot(float(s["c0_prime_stderr"]), float(s["c0_prime_settle"])),
        "1",
        expected=expected,
        tolerance=rel_tol * expected,
        note=(
            f"c = {c:.10g}, c_TW(A) = {c_tw:.10g}, c / c_TW - 1 = {c / c_tw - 1.0:.2e}; A = {A:.10g} ± "
            f"{sA:.1e} (std over contacts {j0}-{j1}); relative budget: fit SE {rel_fit:.1e}, settle "
            f"{rel_settle:.1e}, amplitude scatter {rel_amp:.1e}, step {eps:.1e} ({step_how}); "
            f"tolerance {rel_tol:.2e} relative (at most {TW_ERROR_BUDGET:g} allowed)"
        ),
    )


def travelling_wave_check(m: Measurement) -> bool:
    """Agreement within the error budget, and the budget itself at most ``TW_ERROR_BUDGET``
    (relative): a run too inaccurate for the comparison to mean anything fails."""
    if not within_tolerance(m) or m.expected is None or m.tolerance is None:
        return False
    return m.tolerance <= TW_ERROR_BUDGET * abs(m.expected)


_TW_TOLERANCE = (
    "3 × the quadrature of the measured errors of the run (least-squares SE of c over the late window, "
    "the change of c from the adjacent earlier window, the scatter of A over the window carried through "
    "c ∝ A^{(n−1)/2}) plus the measured speed error of the step (exponent study, same dimensionless run: "
    "halving the step, and bm4 against the paper's gear4 at dt = 1e-4); the travelling wave's C0 is "
    "converged to ~1e-16 (the same at 16, 32 and 64 grid points per grain). The budget itself must be "
    f"≤ {TW_ERROR_BUDGET:g} relative, or the comparison is "
    "uninformative and fails (e.g. a too-large step)."
)

CLAIMS = [
    Claim(
        id="fig3-single-transient",
        kind="physics",
        bite="paper_checks/test_figure_bites.py::test_fig3_heavy_striker",
        paper_words="It is known that the boundary effect makes the compressional wave achieve its asymptotic "
        "velocity after it passes five or six grains from the boundary [9]. We can see this transient "
        "period from the trace which is labeled as 11 in Fig. 3.",
        measure=single_transient_measure,
        check=within_tolerance,
        tolerance_text="5.5 ± 1.5 contacts: 'five or six' ± 1 contact, because the contact where the speed counts as "
        "settled moves by ~1 when the settle tolerance (1e-3 of the speed) changes by a factor ~3",
        where="Sec. III A; Fig. 3",
        expected_text="5 or 6 contacts",
        choices={"settle_tolerance": SETTLE},
    ),
    Claim(
        id="single-c0-travelling-wave",
        kind="physics",
        bite="paper_checks/test_checks_bite.py::test_wrong_force_exponent",
        paper_words="The velocity of the compression wave generated by a collision is given by [7] … "
        "c = C_0(n)(P/m)^{1/2}A^{(n-1)/2}, (3) … where A is the amplitude of the compression wave "
        "and C_0 is a constant which is a function of n",
        measure=travelling_wave_measure,
        check=travelling_wave_check,
        tolerance_text=_TW_TOLERANCE,
        where="Sec. II, Eq. (3); independent reference: the discrete solitary wave as a travelling-wave "
        "solution of the lattice (pipeline/analysis/travelling_wave.py), compared at the same amplitude",
        expected_text="C0' of the travelling wave of amplitude A",
        needs=("exponents",),
        choices={"sigmas": SIGMAS},
    ),
    Claim(
        id="fig3-multi-transient",
        kind="physics",
        bite="paper_checks/test_figure_bites.py::test_fig3_strikers_that_never_interact",
        paper_words="On the contrary, multisolitons have a much longer transient period.",
        measure=multi_transient_measure,
        check=in_bounds,
        tolerance_text="'much longer' read as at least twice as long: shorter settling contact of 21, 22 ≥ 2 × that of 11",
        where="Sec. III A; Fig. 3",
        expected_text="≥ 2 × (11)",
        choices={"settle_tolerance": SETTLE},
    ),
    Claim(
        id="fig3-multi-trend",
        kind="physics",
        bite="paper_checks/test_figure_bites.py::test_fig3_strikers_that_never_interact",
        paper_words="While the soliton generated earlier becomes faster, the latter one becomes slower.",
        measure=multi_trend_measure,
        check=in_bounds,
        tolerance_text="after contact j0 (where 11 has settled) 21 speeds up and 22 slows down to their asymptotic "
        "speeds, each by at least 10× the scatter of the local speed",
        where="Sec. III A; Fig. 3",
        expected_text="21 faster, 22 slower",
        choices={"settle_tolerance": SETTLE},
    ),
]
