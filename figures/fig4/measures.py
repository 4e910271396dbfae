"""What Fig. 4's claims measure, read from its derived dataset, with their analysis choices.
Contacts in our index (contact j between grain j-1 and grain j, 0 = the impact point)."""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from pipeline.analysis import secondary as sec
from pipeline.analysis import solitons as so
from pipeline.analysis import speed_profiles as sp
from pipeline.publish.claims import Choice, Measurement, NotEvaluated

from .analysis import DETACH_FRACTIONS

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
    lower, upper = paper_contact_bounds(8.0)
    return Measurement(
        float(ds["generation_contact"]),
        0.5,
        "contacts",
        lower=lower,
        upper=upper,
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


def secondary_detachment_measure(ds: xr.Dataset, *, trough_fraction: float) -> Measurement:
    """Touching strikers: the detachment contact of the secondary soliton."""
    ds = ds.sel(gap=0.0)
    first = sec.first_below(ds["contact"].values, ds["trough_ratio"].values, trough_fraction)
    lower, upper = paper_contact_bounds(22.0)
    return Measurement(
        detachment_at(ds, trough_fraction),
        0.5,
        "contacts",
        lower=lower,
        upper=upper,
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
    c = g["speed"].sel(soliton=label).values
    last = int(np.asarray(g["fit_last_contact"].values)[i22])  # the fitted range: beyond, the wall
    if sp.fastest_contact(contacts, c, last) is None:
        raise NotEvaluated(f"no stored speed of soliton {label}")
    if reading == "the secondary starts to slow":
        return float(sp.fastest_contact(contacts, c, last))
    if reading == "22 has slowed halfway":
        at = sp.halfway_contact(contacts, c, float(np.asarray(g["asymptotic_speed"].values)[i22]), last)
        if at is None:
            raise NotEvaluated("soliton 22 never slows half-way to its asymptotic speed")
        return float(at)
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
