"""C0' of the two solitons of two strikers against the initial gap Delta x12.

Runs ``fig5.yaml``: group ``gap`` (two strikers, gap swept) and ``single`` (one striker, the
one-ball value).  Derived on (gap, generation): the speed table of both primaries; the one-ball
C0'; ``deviation`` (gap) = max over both solitons of |C0'/C0'_11 - 1|; ``reach_gap``, the
smallest gap from which on the deviation stays within ``REACH_TOLERANCE``.  Upper curve: the
first generated soliton (21); lower: the second (22).
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from pipeline.analysis import solitons as so
from pipeline.analysis.travelling_wave import C0_prime_if_all_energy
from pipeline.publish.claims import (
    SIGMAS,
    Choice,
    Claim,
    Finding,
    Measurement,
    NotEvaluated,
    below_upper,
    in_bounds,
)
from pipeline.publish.plotting import save_figure
from pipeline.publish.text import PAREN_NOTE, attr, fixed, num, paren, pm, table, value
from pipeline.store.variables import Variable, shared

REACH_TOLERANCE = 1e-3
"""A soliton has reached the one-ball value when |C0'/C0'_11 - 1| <= this."""

VARIABLES = {
    **so.speed_variables(("gap", "generation")),
    "speed": Variable(
        ("gap", "generation", "contact"),
        so.TRACK_ATTRS["speed"]["units"],
        so.TRACK_ATTRS["speed"]["long_name"] + " (NaN off the track)",
    ),
    "speed_single": Variable(
        ("contact",), so.TRACK_ATTRS["speed"]["units"], "speed of the one-ball soliton at the contact"
    ),
    "asymptotic_speed_single": Variable(
        (), "grain diameters per time unit", "late-window speed of the one-ball soliton"
    ),
    "fit_last_contact_single": Variable((), "1", "last contact of the one-ball soliton's late fit window"),
    "deviation": Variable(("gap",), "1", "max over both solitons of |C0'/C0'_11 - 1|"),
    "c0_prime_single": Variable((), "1", "C0' of the one-ball (single striker) soliton"),
    "c0_prime_single_uncertainty": Variable((), "1", "uncertainty of c0_prime_single"),
    "settled_contact_single": Variable(
        (), "1", "contact from which on the one-ball soliton's speed stays within settle_tolerance"
    ),
    "reach_gap": Variable(
        (),
        "grain diameters",
        "smallest Delta x12 from which on both solitons are within reach_tolerance of C0'_11",
    ),
    **shared("gap", "generation"),
}


# ------------------------------------------------------------------------------ analysis


def reach_gap(gaps: np.ndarray, deviation: np.ndarray, tol: float) -> float:
    """Smallest gap from which on the deviation stays <= tol, linearly interpolated between the
    last sweep point above tol and the first below (NaN if the last point is above)."""
    above = np.flatnonzero(~(deviation <= tol))
    if above.size == 0:
        return float(gaps[0])
    i = int(above[-1])
    if i + 1 >= gaps.size:
        return math.nan
    d0, d1 = deviation[i], deviation[i + 1]
    return float(gaps[i] + (d0 - tol) / (d0 - d1) * (gaps[i + 1] - gaps[i]))


def analyse(raws: dict[str, xr.Dataset]) -> xr.Dataset:
    """Speeds of both primaries at every gap and of the one-ball run (see the module docstring)."""
    sweep = next(ds for ds in raws.values() if "member" in ds.dims)
    single = next(ds for ds in raws.values() if "member" not in ds.dims)
    members = so.members_of(sweep)
    gaps = np.array([float(sweep["gap"].values[m]) for m in members])
    order = np.argsort(gaps)
    speeds = so.SpeedTable()
    contacts = np.arange(0, max(so.physics_of(sweep, m).grains for m in members), dtype=np.int32)
    per_contact = []
    for i in order:
        phys = so.physics_of(sweep, members[i])
        _, prim = so.primaries(sweep, members[i], 2)
        for tr in prim[:2]:
            speeds.add(tr, phys, so.FIT_WINDOW, 0, so.SETTLE_TOLERANCE)
        per_contact.append(so.track_arrays(list(prim[:2]), contacts)["speed"])
    arr = speeds.arrays((gaps.size, 2))
    one = so.SpeedTable()
    phys1 = so.physics_of(single)
    _, p1 = so.primaries(single, None, 1)
    one.add(p1[0], phys1, so.FIT_WINDOW, 0, so.SETTLE_TOLERANCE)
    single_speed = so.track_arrays([p1[0]], contacts)["speed"][0]
    c11 = one.arrays()["c0_prime"][0]
    u11 = one.arrays()["c0_prime_uncertainty"][0]
    dev = np.max(np.abs(arr["c0_prime"] / c11 - 1.0), axis=1)
    dims = ("gap", "generation")
    out = xr.Dataset(
        {
            **{k: (dims, v) for k, v in arr.items()},
            "deviation": (("gap",), dev),
            "c0_prime_single": ((), c11),
            "c0_prime_single_uncertainty": ((), u11),
            "settled_contact_single": ((), np.int32(one.arrays()["settled_contact"][0])),
            "speed": (("gap", "generation", "contact"), np.stack(per_contact)),
            "speed_single": (("contact",), single_speed),
            "asymptotic_speed_single": ((), float(one.arrays()["asymptotic_speed"][0])),
            "fit_last_contact_single": ((), np.int32(one.arrays()["fit_last_contact"][0])),
            "reach_gap": ((), reach_gap(gaps[order], dev, REACH_TOLERANCE)),
        },
        coords={
            "gap": ("gap", gaps[order]),
            "generation": ("generation", np.array([1, 2], dtype=np.int32)),
            "contact": ("contact", contacts),
        },
    )
    out.attrs.update(
        {
            **so.common_attrs(so.FIT_WINDOW),
            **so.run_attrs(sweep),
            "reach_tolerance": REACH_TOLERANCE,
            "c0_prime_travelling_wave": C0_prime_if_all_energy(phys1.law.n),
            "grains": so.physics_of(sweep, members[0]).grains,
            "max_abs_settle": float(np.nanmax(np.abs(arr["c0_prime_settle"]))),
        }
    )
    return out


# ------------------------------------------------------------------------------ page


def numbers(ds: xr.Dataset) -> list[str]:
    """The one-ball value, the reach gap and C0' of both solitons at every gap."""
    rows = [
        [
            f"{float(g):.1f}",
            paren(
                value(ds, "c0_prime", gap=g, generation=1),
                value(ds, "c0_prime_uncertainty", gap=g, generation=1),
            ),
            paren(
                value(ds, "c0_prime", gap=g, generation=2),
                value(ds, "c0_prime_uncertainty", gap=g, generation=2),
            ),
            num(value(ds, "deviation", gap=g), 3),
        ]
        for g in ds["gap"].values
    ]
    summary = [
        [
            "C0' of one striker (one-ball value)",
            pm(value(ds, "c0_prime_single"), value(ds, "c0_prime_single_uncertainty")),
        ],
        [
            f"reach gap: both within {num(100 * attr(ds, 'reach_tolerance'), 2)} % of it from Δx12 =",
            f"{fixed(value(ds, 'reach_gap'), 3)} diameters",
        ],
        ["C0' of one wave with all of one striker's energy", num(attr(ds, "c0_prime_travelling_wave"), 6)],
    ]
    return [
        *table(["check", "value"], summary, align="lr"),
        "",
        *table(
            ["Δx12", "C0' first generated (21)", "C0' second generated (22)", "max |C0'/C0'_11 − 1|"], rows
        ),
        "",
        PAREN_NOTE,
        *settling_lines(ds),
    ]


SHOWN_TOLERANCES = (1e-3, 3e-4, 1e-4)
"""Settle tolerances of the page's settling table (the analysis's, and two tighter)."""


def settling_lines(ds: xr.Dataset) -> list[str]:
    """Settled contact of 21 and 22 against the gap at each of SHOWN_TOLERANCES, recomputed
    from the stored speeds (empty for a dataset without them)."""
    if "speed" not in ds:
        return []
    by = {t: settled_contacts(ds, t) for t in SHOWN_TOLERANCES}
    rows = [
        [f"{float(g):.1f}", *(f"{by[t][i, q]:.0f}" for t in SHOWN_TOLERANCES for q in (0, 1))]
        for i, g in enumerate(ds["gap"].values)
    ]
    rows.append(["one ball", *(f"{settled_single(ds, t):.0f}" for t in SHOWN_TOLERANCES for _ in (0, 1))])
    head = ["Δx12", *(f"{s} at {t:g}" for t in SHOWN_TOLERANCES for s in ("21", "22"))]
    return [
        "",
        "Settled contact (speed within the settle tolerance of its late-window value from there on) against "
        "the gap, at three settle tolerances: the rise and the collapse are there at each, the gap of the "
        "collapse moves with the tolerance.",
        "",
        *table(head, rows),
    ]


# ------------------------------------------------------------------------------ claims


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


def settled_contacts(ds: xr.Dataset, settle_tolerance: float) -> np.ndarray:
    """Settled contact (gap, generation) of both primaries at ``settle_tolerance``, recomputed
    from the stored speeds (-1 where a soliton never settles); at the analysis's tolerance the
    stored ``settled_contact``."""
    if settle_tolerance == so.SETTLE_TOLERANCE:
        return np.asarray(ds["settled_contact"].values, dtype=float)
    if "speed" not in ds:
        raise NotEvaluated("no per-contact speeds stored: recompute Fig. 5's derived dataset")
    contacts = ds["contact"].values
    out = np.empty(ds["settled_contact"].shape)
    for i in range(out.shape[0]):
        for q in range(out.shape[1]):
            row = ds.isel(gap=i, generation=q)
            out[i, q] = so.settled_contact_of(
                contacts,
                row["speed"].values,
                float(row["asymptotic_speed"]),
                settle_tolerance,
                int(row["fit_last_contact"]),
            )
    return out


def settled_single(ds: xr.Dataset, settle_tolerance: float) -> float:
    """The one-ball soliton's settled contact at ``settle_tolerance`` (stored at the analysis's)."""
    if settle_tolerance == so.SETTLE_TOLERANCE:
        return float(ds["settled_contact_single"])
    if "speed_single" not in ds:
        raise NotEvaluated("no per-contact speeds stored: recompute Fig. 5's derived dataset")
    return float(
        so.settled_contact_of(
            ds["contact"].values,
            ds["speed_single"].values,
            float(ds["asymptotic_speed_single"]),
            settle_tolerance,
            int(ds["fit_last_contact_single"]),
        )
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


# ------------------------------------------------------------------------------ drawing


SPEED_PANEL_GAPS = (0.0, 0.3, 0.6, 0.8, 0.9, 1.0, 1.2, 1.6)
"""The gaps whose speed against contact the supplementary panel shows."""


def _speed_panel(ax: plt.Axes, derived: xr.Dataset) -> None:
    """Supplementary: |c_j / c_late - 1| of soliton 21 against contact at several gaps, with the
    settle tolerances of the page's table: where each curve last crosses a tolerance is its settled
    contact (the paper's "distance required")."""
    j = derived["contact"].values
    gaps = [x for x in SPEED_PANEL_GAPS if np.any(np.isclose(derived["gap"].values, x))]
    colours = plt.cm.viridis(np.linspace(0.0, 0.9, len(gaps)))
    for x, colour in zip(gaps, colours):
        row = derived.sel(gap=x, method="nearest").sel(generation=1)
        last = int(row["fit_last_contact"])
        dev = np.abs(row["speed"].values / float(row["asymptotic_speed"]) - 1.0)
        keep = np.isfinite(dev) & (j <= last) & (dev > 0)
        ax.semilogy(j[keep], dev[keep], "-", lw=1, color=colour, label=f"Δx12 = {x:g}")
    for t in SHOWN_TOLERANCES:
        ax.axhline(t, color="0.4", ls=":", lw=0.8)
        ax.text(j.max() * 0.99, t * 1.1, f"{t:g}", ha="right", va="bottom", fontsize=7, color="0.3")
    ax.set_xlabel("contact j")
    ax.set_ylabel(r"$|c_j / c_{\mathrm{late}} - 1|$, first generated soliton (21)")
    ax.set_ylim(1e-6, 1e-1)
    ax.legend(fontsize=7, ncol=2, loc="upper right")
    ax.set_title(
        "supplementary: speed against contact, per gap (settled where it stays below a tolerance)", fontsize=8
    )


def plot(derived: xr.Dataset, stem_path: Path) -> list[Path]:
    """Write ``<stem_path>.png`` and ``.pdf``."""
    g = derived["gap"].values
    with_speeds = "speed" in derived
    fig, axes = plt.subplots(
        1, 2 if with_speeds else 1, figsize=(12.4 if with_speeds else 6.4, 4.6), squeeze=False
    )
    ax = axes[0, 0]
    if with_speeds:
        _speed_panel(axes[0, 1], derived)
    for q, mk, name in ((1, "o", "first generated soliton (21)"), (2, "s", "second generated soliton (22)")):
        y = derived["c0_prime"].sel(generation=q).values
        e = derived["c0_prime_uncertainty"].sel(generation=q).values
        ax.errorbar(g, y, yerr=e, fmt=mk + "-", ms=4, lw=1, capsize=2, color=f"C{q - 1}", label=name)
    c11 = float(derived["c0_prime_single"])
    tol = derived.attrs["reach_tolerance"]
    ax.axhline(c11, color="k", lw=1, label=f"one-ball collision (11): {c11:.4f}")
    ax.axhspan(
        c11 * (1 - tol),
        c11 * (1 + tol),
        color="k",
        alpha=0.12,
        lw=0,
        label=f"within {tol * 100:g} % of the one-ball value",
    )
    tw = derived.attrs["c0_prime_travelling_wave"]
    ax.axhline(tw, color="C3", ls=":", lw=1, label=f"solitary wave with all the energy: {tw:.4f}")
    reach = float(derived["reach_gap"])
    if np.isfinite(reach):
        ax.axvline(reach, color="0.4", ls="--", lw=0.8)
        ax.text(
            reach + 0.02,
            ax.get_ylim()[0] + 0.1 * np.ptp(ax.get_ylim()),
            f"both within {tol * 100:g} %\nfrom $\\Delta x_{{12}}$ = {reach:.2f}",
            fontsize=8,
            color="0.3",
        )
    ax.set_xlabel(r"initial gap $\Delta x_{12}(t=0)$ (grain diameters)")
    ax.set_ylabel(r"$C_0'(3/2) = c\,/\,[(P/m)^{2/5} v_0^{1/5}]$")
    ax.set_xlim(g.min() - 0.03, g.max() + 0.03)
    ax.legend(fontsize=7.5, loc="upper right")
    ax.set_title(
        f"two strikers, $v_{{01}} = v_{{02}} = 1$, {derived.attrs.get('grains', '')} grains; "
        f"error bars < {np.nanmax(derived['c0_prime_uncertainty'].values):.0e}",
        fontsize=9,
    )
    fig.tight_layout()
    return save_figure(fig, stem_path)
