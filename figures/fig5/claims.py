"""Fig. 5's claims: the solitons' speeds against the one-ball value, and how long they take
to settle."""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from pipeline.analysis import solitons as so
from pipeline.publish.claims import (
    SIGMAS,
    Choice,
    Claim,
    Finding,
    Measurement,
    below_upper,
    in_bounds,
)

from .settling import settled_contacts, settled_single


def gap_single_speed_measure(ds: xr.Dataset) -> Measurement:
    """Max over both solitons of |C0'/C0'_11 - 1| at the largest gap of the sweep."""
    dev = np.asarray(ds["deviation"].values, dtype=float)
    gaps = np.asarray(ds["gap"].values, dtype=float)
    tol = float(ds.attrs.get("reach_tolerance", 1e-3))
    return Measurement(
        float(dev[-1]),
        0.0,
        "1",
        upper=tol,
        note=f"at gap {gaps[-1]:g}; {dev[0]:.3g} at gap {gaps[0]:g}; reached from gap "
        f"{float(ds['reach_gap']):.3g} on",
    )


def gap_monotone_measure(ds: xr.Dataset, *, sigmas: float) -> Measurement:
    """The largest increase of the deviation from one gap to the next (should be <= 0 within the
    uncertainty of C0')."""
    dev = np.asarray(ds["deviation"].values, dtype=float)
    unc = np.asarray(ds["c0_prime_uncertainty"].values, dtype=float)
    c11 = float(ds["c0_prime_single"])
    sig = np.nanmax(unc, axis=-1) / c11
    steps = np.diff(dev)
    i = int(np.nanargmax(steps))
    allowance = sigmas * float(math.hypot(sig[i], sig[i + 1]))
    return Measurement(
        float(steps[i]),
        float(math.hypot(sig[i], sig[i + 1])),
        "1",
        upper=allowance,
        note=f"{steps.size} steps; largest between gaps {float(ds['gap'][i]):g} and {float(ds['gap'][i + 1]):g}",
    )


SETTLE_RESOLUTION = 1
"""Resolution (contacts) of ``settled_contact``: it moves by about 1 when the settle tolerance
changes by a factor of about 3 (docs/tolerances.md, 'five or six')."""
MUCH_LONGER = 2.0
"""'Much longer' (a transient) = at least this times the one-ball one, as in Fig. 3's check."""
RISE_MIN_GAP = 0.5
"""Our finding: the settling distance rises at least up to this gap (grain diameters)."""
RESOLUTION = Choice(
    value=SETTLE_RESOLUTION,
    values=(0, 1, 2),
    reason="the resolution of settled_contact: it moves by about 1 contact when the settle tolerance "
    "changes by a factor of about 3",
)
RISE = Choice(
    value=RISE_MIN_GAP,
    values=(0.3, 0.5, 0.8),
    reason="post hoc: chosen after seeing the sweep (the settling distance peaks at 0.8)",
)


SETTLE = Choice(
    value=so.SETTLE_TOLERANCE,
    values=(3e-3, so.SETTLE_TOLERANCE, 3e-4, 1e-4),
    reason="the analysis's settle tolerance (pipeline.analysis.solitons.SETTLE_TOLERANCE), as for Fig. 3's "
    "transients; the settled contacts are recomputed from the stored speeds at any other",
)


def _settling(ds: xr.Dataset, settle_tolerance: float = so.SETTLE_TOLERANCE) -> tuple[np.ndarray, np.ndarray]:
    """(gaps, settled contacts (gap, generation)) of Fig. 5, -1 where a soliton never settles."""
    gaps = np.asarray(ds["gap"].values, dtype=float)
    return gaps, settled_contacts(ds, settle_tolerance)


def _settling_note(gaps: np.ndarray, settled: np.ndarray) -> str:
    return (
        "; ".join(
            f"{label}: " + " ".join(f"{int(x)}" for x in settled[:, q])
            for q, label in enumerate(("21", "22"))
        )
        + f" (settled contact at Δx12 = {gaps[0]:g} … {gaps[-1]:g}, step {gaps[1] - gaps[0]:g})"
    )


def settling_longer_measure(ds: xr.Dataset, *, resolution: int, settle_tolerance: float) -> Measurement:
    """The paper read literally over Fig. 5's sweep: the largest decrease (contacts) of the
    settled contact of either soliton from one gap to the next (a longer distance at every
    larger gap means no decrease beyond the resolution)."""
    gaps, settled = _settling(ds, settle_tolerance)
    if np.any(settled < 0):
        return Measurement(math.nan, 0.0, "contacts", lower=-resolution, note="a soliton never settles")
    steps = np.diff(settled, axis=0)
    i, q = np.unravel_index(int(np.argmin(steps)), steps.shape)
    return Measurement(
        float(steps[i, q]),
        float(resolution),
        "contacts",
        lower=-resolution,
        note=f"largest decrease: soliton 2{q + 1} between Δx12 = {gaps[i]:g} and {gaps[i + 1]:g}; "
        + _settling_note(gaps, settled),
    )


def settling_finding_measure(
    ds: xr.Dataset, *, resolution: int, rise_min_gap: float, settle_tolerance: float
) -> Measurement:
    """Our finding: each soliton's settled contact never falls (beyond the resolution) from gap 0
    up to the gap of its largest value, which lies at RISE_MIN_GAP or beyond; value: from the
    reach gap on (both speeds at the one-ball value), the largest settled contact over the one-ball
    soliton's (NaN, with the reason in the note, when the rise fails)."""
    gaps, settled = _settling(ds, settle_tolerance)
    single = settled_single(ds, settle_tolerance)
    reach = float(ds["reach_gap"])
    why = []
    for q in range(settled.shape[1]):
        top = int(np.argmax(settled[:, q]))
        if gaps[top] < rise_min_gap:
            why.append(f"soliton 2{q + 1} peaks at Δx12 = {gaps[top]:g} < {rise_min_gap:g}")
        if np.any(np.diff(settled[: top + 1, q]) < -resolution):
            why.append(f"soliton 2{q + 1} does not rise monotonically up to Δx12 = {gaps[top]:g}")
    tops = ", ".join(f"2{q + 1} at Δx12 = {gaps[int(np.argmax(settled[:, q]))]:g}" for q in range(2))
    beyond = settled[gaps >= reach] if math.isfinite(reach) else settled[:0]
    value = float(np.max(beyond) / single) if beyond.size and single > 0 and not why else math.nan
    return Measurement(
        value,
        float(resolution / single) if single > 0 else math.nan,
        "1",
        upper=MUCH_LONGER,
        note=f"largest settled contacts: {tops}; one-ball soliton settles at contact {single:.0f}; reach gap "
        f"{reach:.3g}; " + ("; ".join(why) + "; " if why else "") + _settling_note(gaps, settled),
    )


SETTLING_DIFFERS = (
    "Read literally over Fig. 5's sweep (Δx12 = 0 … 1.6, the range over which the speeds approach the "
    "one-ball value), the distance the solitons need to reach their final speed does not keep growing: it "
    "grows up to Δx12 ≈ 0.8 and then collapses, between 0.8 and 1.0, to about a single soliton's transient, "
    "once the two solitons no longer interact and each settles like a single soliton. The paper does not "
    "state the range of its Fig. 5; over [0, 0.8] its words hold on our data. The numbers are in the note."
)

_WORDS = (
    "In Fig. 5, the velocities of the two solitons approach that of a single soliton as Δx12(t=0) increases."
)

CLAIMS = [
    Claim(
        id="fig5-gap-single-speed",
        kind="physics",
        bite="paper_checks/test_figure_bites.py::test_fig5_gap_ignored",
        paper_words=_WORDS,
        measure=gap_single_speed_measure,
        check=in_bounds,
        tolerance_text="at the largest gap both C0' within the analysis's reach tolerance (1e-3 relative) of the one-ball C0'",
        where="Sec. III B; Fig. 5",
        expected_text="→ C0'(1 ball)",
    ),
    Claim(
        id="fig5-gap-monotone",
        kind="physics",
        bite="paper_checks/test_figure_bites.py::test_fig5_heavy_strikers",
        paper_words=_WORDS,
        measure=gap_monotone_measure,
        check=in_bounds,
        tolerance_text="the deviation max|C0'/C0'_11 − 1| never grows from one gap to the next by more than 3σ of the C0' "
        "uncertainties",
        where="Sec. III B; Fig. 5",
        expected_text="non-increasing",
        choices={"sigmas": SIGMAS},
    ),
    Claim(
        id="fig5-settling-longer",
        kind="physics",
        bite="paper_checks/test_new_claims_bite.py::test_settling_finding_fails_when_the_transient_stays_long",
        paper_words=f"{_WORDS} But, the distance required for the solitons to reach their final velocity becomes longer.",
        measure=settling_longer_measure,
        check=in_bounds,
        tolerance_text="the settled contact (end of the transient: speed within the settle tolerance, 1e-3, of the "
        "asymptotic one) of each soliton may not fall from one gap to the next by more than its 1-contact "
        "resolution, over the whole sweep of Fig. 5",
        where="Sec. III B; Fig. 5",
        expected_text="non-decreasing with Δx12",
        choices={"resolution": RESOLUTION, "settle_tolerance": SETTLE},
        differs=SETTLING_DIFFERS,
        finding=Finding(
            text="Our own finding, stated post hoc: the settling distance of both solitons grows with the gap "
            f"from Δx12 = 0 up to its largest value, at Δx12 ≥ {RISE_MIN_GAP:g}; from the gap where both "
            "speeds have reached the one-ball value on, each soliton settles like a single one (its transient "
            "is no longer 'much longer' than the one-ball soliton's).",
            measure=settling_finding_measure,
            check=below_upper,
            tolerance_text=f"rise: no fall beyond the 1-contact resolution up to the maximum, which lies at Δx12 ≥ "
            f"{RISE_MIN_GAP:g}; beyond the reach gap: settled contact < {MUCH_LONGER:g} × the one-ball "
            "soliton's, the factor that reads 'much longer' in fig3-multi-transient. Post hoc: chosen after "
            "seeing the sweep",
            choices={"resolution": RESOLUTION, "rise_min_gap": RISE, "settle_tolerance": SETTLE},
        ),
    ),
]
