"""Two solitons and the secondary soliton of two strikers, Delta x12 = 0 and 0.3.

Runs ``fig4.yaml``: one group swept over ``gap`` (strikers.gaps.0), with peaks and a
compression field.  Derived: ``compression`` (gap, compression_time, contact);
``arrival_time``, ``peak_amplitude``, ``speed`` (gap, soliton, contact) for soliton "21", "22",
"secondary"; per gap ``generation_contact`` (fractional), ``first_resolved_contact``,
``detachment_contact`` (fractional), ``detachment_first_contact`` (integer),
``secondary_max_amplitude``, ``secondary_amplitude_ratio`` (to the 2nd primary's median
amplitude), ``trough_ratio`` (gap, contact), ``detachment_contact_by_fraction`` (gap,
trough_fraction); per (gap, primary) the speed table (``c0_prime``, ``settled_contact``,
``speed_max_contact``, ...) of the two primaries over a late window of FIT_WINDOW // 2 contacts
ending END_MARGIN contacts before the chain's end.  Contact j lies between grain j-1 and grain
j, contact 0 = impact point; lengths in grain diameters, times in time units.

Drawing: (a), (c): compression in (time, contact) on the full colour scale; (b), (d):
magnified, both on one saturated colour scale (the primaries clip) so that the secondary waves
show, with the generation and detachment contacts of the analysis marked.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib.image
import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from pipeline.analysis import solitons as so
from pipeline.analysis.secondary import secondary_case
from pipeline.publish.claims import (
    Choice,
    Claim,
    Finding,
    Measurement,
    NotEvaluated,
    below_upper,
    in_bounds,
    within_tolerance,
)
from pipeline.publish.plotting import save_figure
from pipeline.publish.text import attr, fixed, index, num, table, value
from pipeline.store.variables import Variable, shared

DETACH_FRACTIONS = (0.5, 0.25, 0.1, 0.05)
"""Other fractions reported for the detachment's sensitivity."""
LABELS = ("21", "22", "secondary")
"""Solitons of the track variables: the two primaries and the secondary soliton."""
PRIMARIES = ("21", "22")

VARIABLES = {
    "generation_contact": Variable(
        ("gap",),
        "1",
        "contact where the line through the secondary's first peaks meets the 2nd primary's line",
    ),
    "first_resolved_contact": Variable(
        ("gap",), "1", "first contact where the secondary soliton is a separate compression maximum"
    ),
    "detachment_contact": Variable(
        ("gap",),
        "1",
        "contact where trough/secondary peak first falls below detach_fraction (log-interpolated)",
    ),
    "detachment_first_contact": Variable(
        ("gap",), "1", "first whole contact with trough/secondary peak below detach_fraction"
    ),
    "secondary_max_amplitude": Variable(
        ("gap",),
        "grain diameters",
        "largest peak compression of the secondary soliton in the recorded window",
    ),
    "secondary_amplitude_ratio": Variable(
        ("gap",), "1", "secondary_max_amplitude / median peak compression of the 2nd primary"
    ),
    "secondary_speed": Variable(
        ("gap",),
        "grain diameters per time unit",
        "speed of the secondary soliton: line fit of its arrival times from its detachment on",
    ),
    "secondary_speed_se": Variable(
        ("gap",), "grain diameters per time unit", "standard error of secondary_speed"
    ),
    "secondary_c0_prime": Variable(("gap",), "1", "C0' of the secondary soliton (Eq. 5 with its speed)"),
    **so.track_variables(("gap", "soliton", "contact")),
    **so.speed_variables(("gap", "primary")),
    "detachment_contact_by_fraction": Variable(
        ("gap", "trough_fraction"), "1", "detachment contact for other trough-to-peak fractions (sensitivity)"
    ),
    "trough_ratio": Variable(
        ("gap", "contact"), "1", "smallest compression between 2nd primary and secondary / secondary peak"
    ),
    "compression": Variable(
        ("gap", "compression_time", "contact"), "grain diameters", "compression (overlap) at contact"
    ),
    **shared("gap", "contact", "compression_time"),
    "trough_fraction": Variable(
        ("trough_fraction",), "1", "trough-to-peak fraction of the detachment criterion"
    ),
}
"""The label coordinates ``soliton`` and ``primary`` carry a long name only (set in :func:`analyse`)."""


# ------------------------------------------------------------------------------ analysis


_PER_GAP = {
    "generation_contact": ("generation_contact", float),
    "first_resolved_contact": ("first_resolved_contact", np.int32),
    "detachment_contact": ("detachment_contact", float),
    "detachment_first_contact": ("detachment_first_contact", np.int32),
    "secondary_max_amplitude": ("max_amplitude", float),
    "secondary_amplitude_ratio": ("amplitude_ratio", float),
    "secondary_speed": ("speed", float),
    "secondary_speed_se": ("speed_se", float),
    "secondary_c0_prime": ("c0_prime", float),
}
"""Per-gap variables: the field of :class:`~pipeline.analysis.secondary.SecondaryCase` and the dtype."""


def analyse(raws: dict[str, xr.Dataset]) -> xr.Dataset:
    """The secondary soliton of every run of the gap sweep (see the module docstring)."""
    (ds,) = raws.values()
    members = so.members_of(ds)
    gaps = [float(ds["gap"].values[m]) if m is not None else 0.0 for m in members]
    contacts = ds["contact"].values
    cases = [secondary_case(ds, m, contacts, DETACH_FRACTIONS, len(LABELS)) for m in members]
    data: dict[str, tuple] = {
        name: (("gap",), np.array([getattr(c, key) for c in cases], dtype=dt))
        for name, (key, dt) in _PER_GAP.items()
    }
    for k in so.TRACK_ATTRS:
        data[k] = (("gap", "soliton", "contact"), np.stack([c.tracks[k] for c in cases]))
    tables = [c.speeds.arrays() for c in cases]
    for k in so.SPEED_ATTRS:
        data[k] = (("gap", "primary"), np.stack([t[k] for t in tables]))
    data["detachment_contact_by_fraction"] = (
        ("gap", "trough_fraction"),
        np.array([c.detachment_by_fraction for c in cases], dtype=float),
    )
    data["trough_ratio"] = (("gap", "contact"), np.stack([c.trough_ratio for c in cases]))
    comp = ds["compression"]
    data["compression"] = (tuple("gap" if d == "member" else d for d in comp.dims), comp.values)
    out = xr.Dataset(
        data,
        coords={
            "gap": ("gap", np.array(gaps)),
            "soliton": ("soliton", list(LABELS), {"long_name": "soliton label"}),
            "primary": ("primary", list(PRIMARIES), {"long_name": "primary soliton label"}),
            "trough_fraction": ("trough_fraction", np.array(DETACH_FRACTIONS)),
            "contact": ("contact", contacts),
            "compression_time": ("compression_time", ds["compression_time"].values),
        },
    )
    out.attrs.update(
        {
            **so.common_attrs(so.FIT_WINDOW // 2),
            **so.run_attrs(ds),
            "secondary_definition": (
                "strongest non-primary track whose first peak lies 0 < lag <= max_lag behind the 2nd primary and "
                "whose generation contact is >= 0"
            ),
            "generation_definition": (
                f"intersection of straight lines t = a + b j fitted to the first {so.GENERATION_FIT} peaks of the "
                "secondary and to the 2nd primary on the same contacts"
            ),
            "detachment_definition": (
                "first contact where min(compression between the 2nd primary's and the secondary's arrival) / "
                f"secondary peak < {so.DETACH_FRACTION}, log-linearly interpolated"
            ),
            "detach_fraction": so.DETACH_FRACTION,
            "generation_fit": so.GENERATION_FIT,
            "max_lag": so.MAX_LAG,
            "end_margin": so.END_MARGIN,
            "grains": so.physics_of(ds, members[0]).grains,
        }
    )
    return out


# ------------------------------------------------------------------------------ page


def numbers(ds: xr.Dataset) -> list[str]:
    """Per gap: the secondary's generation, first resolved and detachment contacts, where 22
    starts to slow, the secondary's amplitude; the detachment for the other trough fractions."""
    rows = []
    for g in ds["gap"].values:
        rows.append(
            [
                f"{float(g):g}",
                fixed(value(ds, "generation_contact", gap=g), 2),
                index(value(ds, "first_resolved_contact", gap=g)),
                fixed(value(ds, "detachment_contact", gap=g), 2),
                index(value(ds, "speed_max_contact", gap=g, primary="22")),
                num(value(ds, "secondary_max_amplitude", gap=g), 3),
                num(value(ds, "secondary_amplitude_ratio", gap=g), 3),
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
                f"{fixed(value(ds, 'detachment_contact_by_fraction', gap=g, trough_fraction=f), 1)} "
                f"({float(f):g})"
                for f in fr
            )
            for g in ds["gap"].values
        )
        lines += [
            "",
            f"Detachment contact for other trough/peak fractions (fraction in brackets; the table uses "
            f"{num(attr(ds, 'detach_fraction'), 2)}): {sens}.",
        ]
    lines += [
        "",
        "The paper: the secondary soliton is generated at about the eighth contact and detaches at "
        "around the 22nd (Δx12 = 0), where the second soliton starts to slow down; much smaller "
        "secondary waves at Δx12 = 0.3.",
    ]
    return lines


# ------------------------------------------------------------------------------ claims


PAPER_INDEX_SHIFT = 1
"""The paper's contact i is our i or our i + 1 (docs/contact_index.md): a contact it names, with
the measure's own tolerance d, is held by [i - d, i + 1 + d] in our index."""
ABOUT_CONTACTS = 1.5
"""The measure's own tolerance on "about the i-th contact" (see _ABOUT)."""


def paper_contact_bounds(i: float) -> tuple[float, float]:
    """Our contacts that hold the paper's "about the i-th contact" under either index reading."""
    return i - ABOUT_CONTACTS, i + PAPER_INDEX_SHIFT + ABOUT_CONTACTS


def secondary_generation_measure(ds: xr.Dataset) -> Measurement:
    """Touching strikers: the generation contact of the secondary soliton."""
    ds = ds.sel(gap=0.0)
    g = float(ds["generation_contact"])
    return Measurement(
        g,
        0.5,
        "contacts",
        lower=paper_contact_bounds(8.0)[0],
        upper=paper_contact_bounds(8.0)[1],
        note=f"first resolved as a separate maximum at contact {int(ds['first_resolved_contact'])}",
    )


TROUGH_FRACTION = Choice(
    value=so.DETACH_FRACTION,
    values=DETACH_FRACTIONS,
    reason="the analysis's detachment criterion (pipeline.analysis.solitons.DETACH_FRACTION): the trough "
    "between the 2nd primary and the secondary below a tenth of the secondary's peak, i.e. two maxima "
    "separated by a clear minimum; the derived dataset stores the detachment at every value "
    "(detachment_contact_by_fraction)",
)
"""The trough-to-peak fraction of the detachment claims."""


def detachment_at(ds: xr.Dataset, trough_fraction: float) -> float:
    """Touching strikers (``ds`` at gap 0): the detachment contact at ``trough_fraction``, read
    from its stored axis."""
    if not np.any(ds["trough_fraction"].values == trough_fraction):
        raise NotEvaluated(
            f"no detachment stored at trough fraction {trough_fraction:g} "
            f"(have {', '.join(f'{f:g}' for f in ds['trough_fraction'].values)})"
        )
    return float(ds["detachment_contact_by_fraction"].sel(trough_fraction=trough_fraction))


def first_below(ds: xr.Dataset, trough_fraction: float) -> int:
    """Touching strikers (``ds`` at gap 0): the first whole contact where the stored trough ratio
    is below ``trough_fraction`` (-1: never)."""
    ratio = np.asarray(ds["trough_ratio"].values, dtype=float)
    below = np.asarray(ds["contact"].values)[np.isfinite(ratio) & (ratio < trough_fraction)]
    return int(below[0]) if below.size else -1


def secondary_detachment_measure(ds: xr.Dataset, *, trough_fraction: float) -> Measurement:
    """Touching strikers: the detachment contact of the secondary soliton."""
    ds = ds.sel(gap=0.0)
    d, first = detachment_at(ds, trough_fraction), first_below(ds, trough_fraction)
    return Measurement(
        d,
        0.5,
        "contacts",
        lower=paper_contact_bounds(22.0)[0],
        upper=paper_contact_bounds(22.0)[1],
        note=f"trough/secondary-peak ratio below {trough_fraction}; first whole contact {first}",
    )


SPEED_MAX_RESOLUTION = 1.0
"""Resolution (contacts) of ``speed_max_contact``, the integer argmax of the central-difference
speed: every estimator, integrator and threshold tried lies within ±1 contact (the measurements:
docs/tolerances.md, "Fig. 4's resolutions")."""

GENERATION_FIT_SPREAD = 0.1
"""How far (contacts) ``generation_contact`` moves with the length of its line fits, 3 to 8 peaks
(the measurements: docs/tolerances.md, "Fig. 4's resolutions")."""


def _second_slows_numbers(ds: xr.Dataset, trough_fraction: float) -> dict[str, float]:
    """Fig. 4(b), touching strikers: contact of the speed maximum of soliton 22 (``jmax``), the
    secondary's generation contact (``gen``), first resolved contact (``first``), detachment contact
    (``det``) and its range over the reported trough fractions (``det_lo``, ``det_hi``), and the
    contact where 22 has settled (``settled``)."""
    ds = ds.sel(gap=0.0)
    prim = [str(x) for x in ds["primary"].values]
    i22 = prim.index("22")
    jmax = float(np.asarray(ds["speed_max_contact"].values)[i22])
    if jmax < 0:
        raise NotEvaluated("soliton 22 has no speed maximum (no overshoot)")
    by_frac = np.asarray(ds["detachment_contact_by_fraction"].values, dtype=float)
    return {
        "jmax": jmax,
        "gen": float(ds["generation_contact"]),
        "first": float(ds["first_resolved_contact"]),
        "det": detachment_at(ds, trough_fraction),
        "det_lo": float(np.nanmin(by_frac)),
        "det_hi": float(np.nanmax(by_frac)),
        "settled": float(np.asarray(ds["settled_contact"].values)[i22]),
    }


def _gapped_note(ds: xr.Dataset) -> str:
    """What the gapped run (Delta x12 = 0.3) shows, where present: the speed maximum of 22 against
    the secondary's generation contact."""
    try:
        g = ds.sel(gap=0.3)
        prim = [str(x) for x in g["primary"].values]
        jm = int(np.asarray(g["speed_max_contact"].values)[prim.index("22")])
        gen = float(g["generation_contact"])
    except KeyError:
        return ""
    return (
        f"; at Δx12 = 0.3 soliton 22 is fastest at contact {jm} while the secondary branches off at "
        f"{gen:.2f}: there the speed maximum does not follow the generation point, so we assert the "
        "link for the touching case only"
    )


def _second_slows_note(n: dict[str, float]) -> str:
    return (
        f"soliton 22 is fastest at contact {n['jmax']:.0f}, {n['jmax'] - n['gen']:+.1f} contacts from the "
        f"secondary's generation ({n['gen']:.2f}; first resolved as a separate maximum at contact "
        f"{n['first']:.0f}); it slows from there and has settled (speed within the settle tolerance of its "
        f"asymptotic value) from contact {n['settled']:.0f}, where the secondary detaches ({n['det']:.2f}; "
        f"{n['det_lo']:.2f}-{n['det_hi']:.2f} over the trough fractions); the speed maximum is "
        f"{abs(n['jmax'] - n['det']):.1f} contacts from the detachment"
    )


LITERAL = "22 starts to slow"
READINGS = (LITERAL, "the secondary starts to slow", "22 has slowed halfway", "22 ends slowing")
"""The readings of "the velocity of the second soliton starts to decrease" (Fig. 4(b)): the second
primary (22) is fastest; the secondary soliton is fastest; 22's speed has dropped half-way from
its maximum to its asymptotic speed; 22 has settled (its slowing ends)."""

READING = Choice(
    value=LITERAL,
    values=READINGS,
    reason="the literal reading: 'the second soliton' is the second primary (22) and 'starts to "
    "decrease' its speed maximum; the other readings -- the secondary (the paragraph's subject), a "
    "half-drop, the end of the slowing -- are measured from the same stored speeds",
)


def reading_contact(ds: xr.Dataset, reading: str) -> float:
    """The contact where "the second soliton starts to slow" under ``reading`` (one of
    READINGS), touching strikers, from the stored speeds (``speed`` along contact)."""
    g = ds.sel(gap=0.0)
    prim = [str(x) for x in g["primary"].values]
    i22 = prim.index("22")
    contacts = np.asarray(g["contact"].values)
    if reading == LITERAL:
        return float(np.asarray(g["speed_max_contact"].values)[i22])
    if reading == "22 ends slowing":
        return float(np.asarray(g["settled_contact"].values)[i22])
    label = "secondary" if reading == "the secondary starts to slow" else "22"
    c = np.asarray(g["speed"].sel(soliton=label).values, dtype=float)
    # the fitted range only: near the far end of the chain the speeds feel the wall
    keep = np.isfinite(c) & (contacts <= int(np.asarray(g["fit_last_contact"].values)[i22]))
    if not keep.any():
        raise NotEvaluated(f"no stored speed of soliton {label}")
    jmax = int(np.argmax(np.where(keep, c, -np.inf)))
    if reading == "the secondary starts to slow":
        return float(contacts[jmax])
    if reading == "22 has slowed halfway":
        half = 0.5 * (c[jmax] + float(np.asarray(g["asymptotic_speed"].values)[i22]))
        below = np.flatnonzero(keep & (contacts > contacts[jmax]) & (c <= half))
        if below.size == 0:
            raise NotEvaluated("soliton 22 never slows half-way to its asymptotic speed")
        return float(contacts[below[0]])
    raise NotEvaluated(f"unknown reading {reading!r} (readings: {', '.join(READINGS)})")


def second_slows_measure(ds: xr.Dataset, *, trough_fraction: float, reading: str = LITERAL) -> Measurement:
    """Fig. 4(b), the paper read literally: "this" is the point named just before, the
    detachment of the secondary (~22nd contact).  Value: the contact of the speed maximum of
    soliton 22 (where it starts to slow down), or under another ``reading`` (READINGS) the
    contact it names; expected: the detachment contact; tolerance: the
    resolution of the speed maximum plus the largest move of the detachment contact over the
    reported trough fractions (0.5 .. 0.05) -- read as generously to the paper as the data allows."""
    n = _second_slows_numbers(ds, trough_fraction)
    spread = max(abs(n["det_lo"] - n["det"]), abs(n["det_hi"] - n["det"]))
    at = n["jmax"] if reading == LITERAL else reading_contact(ds, reading)
    return Measurement(
        at,
        SPEED_MAX_RESOLUTION,
        "contacts",
        expected=n["det"],
        tolerance=SPEED_MAX_RESOLUTION + spread,
        note=_second_slows_note(n)
        + ("" if reading == LITERAL else f"; read as '{reading}': contact {at:.0f}"),
    )


def second_slows_finding_measure(ds: xr.Dataset, *, trough_fraction: float) -> Measurement:
    """What we find instead (post hoc): the speed maximum of soliton 22 lies where the secondary
    soliton is born, between the branch point of its track (``generation_contact``) and the first
    contact where it is a separate maximum (``first_resolved_contact``), each end widened by the
    resolution of the speed maximum and the lower end by the fit-length spread of the generation
    contact."""
    n = _second_slows_numbers(ds, trough_fraction)
    return Measurement(
        n["jmax"],
        SPEED_MAX_RESOLUTION,
        "contacts",
        lower=n["gen"] - GENERATION_FIT_SPREAD - SPEED_MAX_RESOLUTION,
        upper=n["first"] + SPEED_MAX_RESOLUTION,
        note=_second_slows_note(n) + _gapped_note(ds),
    )


SECOND_SLOWS_DIFFERS = (
    "Read literally, 'this' is the detachment point (~22nd contact) just named, and the paper says "
    "soliton 22 starts to slow down there. Ours does not: it is fastest next to the secondary's "
    "generation point, slows from there, and has settled by the contact where the secondary detaches "
    "(the detachment marks where the slowing ends, not where it starts); the contacts of this run are "
    "in the note. The generation point is not a reading we substitute for the paper's: it is our own "
    "finding, stated post hoc and asserted separately. The sentence has other readings (the "
    "analysis choice `reading`, each measured from the stored speeds): read as the secondary's own "
    "speed maximum, or as the end of 22's slowing, it holds; read as 22's speed maximum or its "
    "half-drop it fails -- so the difference does not stand on every reading (robustness: ambiguous)."
)


def weaker_secondary_measure(ds: xr.Dataset) -> Measurement:
    """Fig. 4(d): secondary amplitude (relative to the 2nd primary) at gap 0.3 over that at gap 0;
    "much smaller" = at most 1/2, "still noticeable" = resolved as a separate maximum."""
    a0 = float(ds.sel(gap=0.0)["secondary_amplitude_ratio"])
    g3 = ds.sel(gap=0.3)
    a3 = float(g3["secondary_amplitude_ratio"])
    resolved = int(g3["first_resolved_contact"]) >= 0 and math.isfinite(a3) and a3 > 0
    ratio = a3 / a0 if resolved else math.nan
    return Measurement(
        ratio,
        0.0,
        "1",
        lower=0.0,
        upper=0.5,
        note=f"secondary / 2nd primary amplitude: {a0:.4f} at gap 0, {a3:.4f} at gap 0.3"
        + ("" if resolved else "; not resolved at gap 0.3"),
    )


MUCH_SLOWER = 0.5
"""'Much slower' read as at most half the speed (docs/tolerances.md: 'much smaller' = at most 1/2)."""


def _per_gap_values(ds: xr.Dataset, name: str) -> np.ndarray:
    return np.atleast_1d(np.asarray(ds[name].values, dtype=float))


def secondary_slower_measure(ds: xr.Dataset) -> Measurement:
    """The secondary soliton's speed over the 2nd primary's asymptotic speed, the largest over
    the gaps (both are lengths per time; the slower primary is the stricter comparison)."""
    c_sec = _per_gap_values(ds, "secondary_speed")
    se_sec = _per_gap_values(ds, "secondary_speed_se")
    prim = [str(x) for x in ds["primary"].values]
    c_all = np.asarray(ds["asymptotic_speed"].values, dtype=float)
    c22 = c_all[:, prim.index("22")]
    ratio = c_sec / c22
    k = int(np.nanargmax(ratio)) if np.any(np.isfinite(ratio)) else 0
    gaps = _per_gap_values(ds, "gap")
    c0 = _per_gap_values(ds, "secondary_c0_prime")
    per_gap = "; ".join(
        f"Δx12 = {g:g}: secondary {c:.3f} (C0' {q:.3f}) vs 21 {a:.3f}, 22 {b:.3f}"
        for g, c, q, a, b in zip(gaps, c_sec, c0, c_all[:, 0], c22)
    )
    return Measurement(
        float(ratio[k]) if np.all(np.isfinite(ratio)) else math.nan,
        float(se_sec[k] / c22[k]),
        "1",
        upper=MUCH_SLOWER,
        note=f"largest ratio at Δx12 = {gaps[k]:g}; speeds in grain diameters per time unit: {per_gap}",
    )


def secondary_weaker_measure(ds: xr.Dataset) -> Measurement:
    """The secondary soliton's largest peak compression over the 2nd primary's median one, the
    largest over the gaps (a secondary not found at some gap: NaN, the check fails)."""
    ratio = _per_gap_values(ds, "secondary_amplitude_ratio")
    gaps = _per_gap_values(ds, "gap")
    k = int(np.nanargmax(ratio)) if np.any(np.isfinite(ratio)) else 0
    return Measurement(
        float(ratio[k]) if np.all(np.isfinite(ratio)) else math.nan,
        0.0,
        "1",
        upper=1.0,
        note="secondary / 2nd primary amplitude: "
        + ", ".join(f"{r:.4f} at Δx12 = {g:g}" for r, g in zip(ratio, gaps)),
    )


_ABOUT = (
    "'about' read as ±1 contact, +0.5 for the contact resolution of the paper's grey-scale picture; the "
    "measured point depends on the analysis's definition (see the note and docs/solitons.md)"
)
_INDEX = (
    "the paper's contact i is our i or i + 1 (its 49 contacts for 50 spheres leave one out, "
    "docs/contact_index.md), so the interval reaches from i − 1.5 to i + 1 + 1.5"
)

CLAIMS = [
    Claim(
        id="fig4-secondary-generation",
        kind="physics",
        bite="paper_checks/test_figure_bites.py::test_fig4_wrong_force_exponent",
        paper_words="Figure 4(a) shows the solitons generated by the collision of two slightly touching balls hitting "
        "the chain. Its magnified picture, Fig. 4(b), shows that the secondary soliton is generated at "
        "about the eighth contact from the impact point",
        measure=secondary_generation_measure,
        check=in_bounds,
        tolerance_text=f"[6.5, 10.5] contacts, 8 ± 1.5 in the paper's index: {_ABOUT}; {_INDEX}; here the branch point of the secondary's track off the 2nd primary's",
        where="Sec. III B; Fig. 4(b)",
        expected_text="contact 8 (our 8 or 9)",
    ),
    Claim(
        id="fig4-secondary-detachment",
        kind="physics",
        bite="paper_checks/test_figure_bites.py::test_fig4_wrong_force_exponent",
        paper_words="and it is detached from the two primary solitons at around the 22nd contact.",
        measure=secondary_detachment_measure,
        check=in_bounds,
        tolerance_text=f"[20.5, 24.5] contacts, 22 ± 1.5 in the paper's index: {_ABOUT}; {_INDEX}; here where the trough between the 2nd primary and the secondary "
        "falls below a fraction of the secondary's peak",
        where="Sec. III B; Fig. 4(b)",
        expected_text="contact 22 (our 22 or 23)",
        choices={"trough_fraction": TROUGH_FRACTION},
    ),
    Claim(
        id="fig4-second-slows",
        kind="physics",
        bite="paper_checks/test_figure_bites.py::test_fig4_wrong_force_exponent",
        paper_words="and it is detached from the two primary solitons at around the 22nd contact. We observed that "
        "this is the same point where the velocity of the second soliton starts to decrease.",
        measure=second_slows_measure,
        check=within_tolerance,
        tolerance_text="|speed maximum of 22 − detachment contact| ≤ 1 + the largest move of the detachment contact over "
        "the reported trough fractions (0.5 … 0.05; ≈ 5.5 contacts): 1 contact is the resolution of the "
        "speed maximum (argmax of central-difference speeds, measured: every estimator and integrator "
        "setting within ±1, see SPEED_MAX_RESOLUTION); the detachment's definition dependence is granted "
        "to the paper. The literal reading, 'this' = the detachment point named in the sentence before",
        where="Sec. III B; Fig. 4(b) and Fig. 3",
        expected_text="the detachment contact",
        differs=SECOND_SLOWS_DIFFERS,
        finding=Finding(
            text="Our own finding, stated post hoc (after seeing this run; not a prediction): with touching "
            "strikers soliton 22 is fastest where the secondary soliton is born -- its speed maximum lies "
            "between the branch point of the secondary's track (generation contact) and the first contact "
            "where the secondary is a separate maximum -- and not where it detaches. The gapped run "
            "(Δx12 = 0.3) does not show this link (see the note).",
            measure=second_slows_finding_measure,
            check=in_bounds,
            tolerance_text="speed maximum in [generation contact − 0.1 − 1, first resolved contact + 1]: 1 contact is the "
            "measured resolution of the speed maximum, 0.1 the measured move of the generation contact with "
            'its fit length (the measurements: docs/tolerances.md, "Fig. 4\'s resolutions"). Post hoc: the '
            "bracket was chosen after seeing the data",
            choices={"trough_fraction": TROUGH_FRACTION},
        ),
        choices={"trough_fraction": TROUGH_FRACTION, "reading": READING},
    ),
    Claim(
        id="fig4-gap-weaker-secondary",
        kind="physics",
        bite="paper_checks/test_figure_bites.py::test_fig4_gap_ignored",
        paper_words="Figure 4(c) has the same simulation conditions as (a) except for the initial gap … Δx12(t=0)=0.3. "
        "… Its magnified picture (d) with resolution the same as (b) shows that there are much smaller "
        "but still noticeable secondary waves.",
        measure=weaker_secondary_measure,
        check=in_bounds,
        tolerance_text="'much smaller' read as at most half the touching case's relative amplitude, 'still noticeable' "
        "as resolved as a separate compression maximum",
        where="Sec. III B; Fig. 4(d)",
        expected_text="in (0, 1/2], resolved",
    ),
    Claim(
        id="fig4-secondary-slower",
        kind="physics",
        bite="paper_checks/test_new_claims_bite.py::test_secondary_slower_and_weaker",
        paper_words="there appear secondary solitons which are weaker in magnitude and much slower than the primary "
        "ones [6]. Our results show that the generation of this secondary soliton is a general phenomenon",
        measure=secondary_slower_measure,
        check=below_upper,
        tolerance_text="'much slower' read as below half the speed of the slower primary (22) at every gap, as 'much "
        "smaller' is read as at most 1/2 elsewhere (docs/tolerances.md); the secondary's speed is a line fit "
        "of its arrival times from its first detached contact on (standard error ~1e-3 of the ratio)",
        where="Sec. III B; Fig. 4",
        expected_text="< 1/2 of soliton 22's speed",
    ),
    Claim(
        id="fig4-secondary-weaker",
        kind="physics",
        bite="paper_checks/test_new_claims_bite.py::test_secondary_slower_and_weaker",
        paper_words="there appear secondary solitons which are weaker in magnitude and much slower than the primary "
        "ones [6]. Our results show that the generation of this secondary soliton is a general phenomenon",
        measure=secondary_weaker_measure,
        check=below_upper,
        tolerance_text="'weaker in magnitude' read literally: the secondary's largest peak compression below the median "
        "peak compression of the weaker primary (22), at every gap; no margin is asked for, since the "
        "paper gives none",
        where="Sec. III B; Fig. 4",
        expected_text="< 1 × soliton 22's amplitude",
    ),
]


# ------------------------------------------------------------------------------ drawing

ZOOM_CONTACTS = 55
ZOOM_TIME = 55.0
ZOOM_VMAX_FACTOR = 1.2
"""Colour scale of (b) and (d): 0 .. this times the largest secondary amplitude at Delta x12 = 0."""
CMAP = "magma_r"


def _panel(ax: plt.Axes, derived: xr.Dataset, g: int, vmax: float, zoom: bool) -> matplotlib.image.AxesImage:
    comp = derived["compression"].isel(gap=g)
    t = derived["compression_time"].values
    j = derived["contact"].values
    dt_s = float(t[1] - t[0])
    extent = (t[0] - dt_s / 2, t[-1] + dt_s / 2, j[0] - 0.5, j[-1] + 0.5)
    mesh = ax.imshow(
        np.clip(comp.values.T, 0.0, None),
        origin="lower",
        extent=extent,
        aspect="auto",
        interpolation="nearest",
        cmap=CMAP,
        vmin=0.0,
        vmax=vmax,
    )
    ax.set_xlabel("time t (units: m = 1, P = 10, 2R = 1)")
    ax.set_ylabel("contact j (0 = impact point)")
    gap = float(derived["gap"].values[g])
    if zoom:
        ax.set_xlim(0, ZOOM_TIME)
        ax.set_ylim(0, ZOOM_CONTACTS)
        at = derived["arrival_time"].isel(gap=g).sel(soliton="secondary").values
        ok = np.isfinite(at)
        ax.plot(at[ok], j[ok], ":", color="c", lw=1.4, label="secondary soliton (its peaks)")
        for name, style, what in (
            ("generation_contact", "--", "generation"),
            ("detachment_contact", "-.", "detachment"),
        ):
            v = float(derived[name].values[g])
            if np.isfinite(v):
                ax.axhline(v, color="C2" if what == "generation" else "C0", ls=style, lw=1.0)
                ax.text(
                    ZOOM_TIME * 0.98,
                    v + 0.6,
                    f"{what}: j = {v:.1f}",
                    ha="right",
                    va="bottom",
                    fontsize=8,
                    color="C2" if what == "generation" else "C0",
                    bbox={"fc": "white", "ec": "none", "alpha": 0.7, "pad": 1},
                )
        ax.set_title(f"magnified, $\\Delta x_{{12}} = {gap:g}$", fontsize=9)
    else:
        ax.set_xlim(t[0], t[-1])
        ax.set_ylim(j[0], j[-1])
        ax.set_title(f"$\\Delta x_{{12}} = {gap:g}$", fontsize=9)
    return mesh


def _speed_panel(ax: plt.Axes, derived: xr.Dataset) -> None:
    """Supplementary (e): touching strikers, the speed of soliton 22 and of the secondary against
    contact, with the contact each reading of "the second soliton starts to slow" names."""
    g = derived.sel(gap=0.0)
    j = g["contact"].values
    last = int(np.asarray(g["fit_last_contact"].values).max())
    for label, colour, what in (("22", "C1", "soliton 22"), ("secondary", "c", "secondary")):
        c = g["speed"].sel(soliton=label).values
        keep = np.isfinite(c) & (j <= min(last, ZOOM_CONTACTS))
        ax.plot(
            j[keep], c[keep] / np.nanmax(c[keep]), "-", color=colour, lw=1.2, label=f"{what} (/ its maximum)"
        )
    for reading, style in zip(READINGS, ("-", "--", ":", "-.")):
        try:
            at = reading_contact(derived, reading)
        except NotEvaluated:
            continue
        ax.axvline(at, color="0.35", ls=style, lw=0.9, label=f"{reading}: j = {at:.0f}")
    det = float(g["detachment_contact"])
    ax.axvspan(
        *paper_contact_bounds(22.0),
        color="C0",
        alpha=0.12,
        lw=0,
        label=f"the paper's ~22nd (detachment {det:.1f})",
    )
    ax.set_xlabel("contact j")
    ax.set_ylabel("speed / its maximum")
    ax.legend(fontsize=6.5, loc="lower left")
    ax.set_title("supplementary: speeds, $\\Delta x_{12} = 0$", fontsize=9)


def _dilation_panel(ax: plt.Axes, derived: xr.Dataset) -> matplotlib.image.AxesImage:
    """Supplementary (f): touching strikers, the overlap with its sign (negative: dilation, the
    gaps the colour maps of (a)-(d) clip away), magnified as (b)."""
    comp = derived["compression"].isel(gap=0)
    t = derived["compression_time"].values
    j = derived["contact"].values
    dt_s = float(t[1] - t[0])
    limit = ZOOM_VMAX_FACTOR * float(derived["secondary_max_amplitude"].values[0])
    mesh = ax.imshow(
        comp.values.T,
        origin="lower",
        extent=(t[0] - dt_s / 2, t[-1] + dt_s / 2, j[0] - 0.5, j[-1] + 0.5),
        aspect="auto",
        interpolation="nearest",
        cmap="RdBu_r",
        vmin=-limit,
        vmax=limit,
    )
    ax.set_xlim(0, ZOOM_TIME)
    ax.set_ylim(0, ZOOM_CONTACTS)
    ax.set_xlabel("time t")
    ax.set_ylabel("contact j")
    ax.set_title("supplementary: overlap with dilation (blue < 0), $\\Delta x_{12} = 0$", fontsize=9)
    return mesh


def plot(derived: xr.Dataset, stem_path: Path) -> list[Path]:
    """Write ``<stem_path>.png`` and ``.pdf``: (a)-(d) as the paper's Fig. 4, (e) and (f)
    supplementary (speeds, dilation)."""
    full = float(np.nanmax(derived["compression"].values))
    zoom = ZOOM_VMAX_FACTOR * float(derived["secondary_max_amplitude"].values[0])
    fig, axes = plt.subplots(2, 3, figsize=(15.5, 8.6))
    fig.subplots_adjust(left=0.05, right=0.95, bottom=0.07, top=0.92, wspace=0.5, hspace=0.3)
    for g in range(derived.sizes["gap"]):
        m_full = _panel(axes[g, 0], derived, g, full, zoom=False)
        m_zoom = _panel(axes[g, 1], derived, g, zoom, zoom=True)
    _speed_panel(axes[0, 2], derived)
    m_dil = _dilation_panel(axes[1, 2], derived)
    box = axes[1, 2].get_position()
    fig.colorbar(
        m_dil, cax=fig.add_axes((box.x1 + 0.008, box.y0, 0.008, box.height)), label="overlap", extend="both"
    )
    for ax, letter in zip(axes[:, :2].ravel(), "abcd"):
        ax.text(
            0.02,
            0.97,
            f"({letter})",
            transform=ax.transAxes,
            va="top",
            fontsize=11,
            fontweight="bold",
            bbox={"fc": "white", "ec": "none", "alpha": 0.8, "pad": 1},
        )
    for col, mesh, label, ext in (
        (0, m_full, "compression (grain diameters)", "neither"),
        (1, m_zoom, "compression (grain diameters), saturated", "max"),
    ):
        box = axes[1, col].get_position()
        cax = fig.add_axes(
            (
                box.x1 + 0.012,
                box.y0 + 0.2 * box.height,
                0.012,
                axes[0, col].get_position().y1 - box.y0 - 0.4 * box.height,
            )
        )
        fig.colorbar(mesh, cax=cax, label=label, extend=ext)
    for ax, letter in ((axes[0, 2], "e"), (axes[1, 2], "f")):
        ax.text(0.02, 0.97, f"({letter})", transform=ax.transAxes, va="top", fontsize=11, fontweight="bold")
    axes[0, 1].legend(loc="lower right", fontsize=8)
    fig.suptitle(
        f"Two strikers, $v_0 = 1$, {derived.attrs.get('grains', '')} grains.  Detachment: trough "
        f"between 22 and the secondary < {derived.attrs['detach_fraction']:g} of its peak",
        fontsize=10,
    )
    return save_figure(fig, stem_path)
