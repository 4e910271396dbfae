"""hierarchy200: ``CLAIMS`` and their measures (see the package's docstring)."""

from __future__ import annotations

import numpy as np
import xarray as xr

from pipeline.analysis import solitons as so
from pipeline.analysis.speed_amplitude import amplitude_constant
from pipeline.publish.claims import (
    SIGMAS,
    Choice,
    Claim,
    Evidence,
    Finding,
    Measurement,
    NotEvaluated,
    below_upper,
)

from .analysis import NUMERIC_FLOOR, SETTLE_TO_GAP_LIMIT


def _secondary_track(evidence: Evidence) -> so.Track:
    """The secondary soliton of two touching strikers (track 3 at Delta x12 = 0 of
    ``two_strikers``), as a track."""
    two = evidence["two_strikers"]
    t = np.asarray(two["arrival_time"].sel(gap=0.0, track=3).values, dtype=float)
    a = np.asarray(two["peak_amplitude"].sel(gap=0.0, track=3).values, dtype=float)
    j = np.asarray(two["contact"].values)
    ok = np.isfinite(t) & np.isfinite(a)
    if ok.sum() < 6:
        raise NotEvaluated("two_strikers has no secondary soliton at Delta x12 = 0")
    return so.Track(j[ok], t[ok], a[ok])


def one_c0_measure(
    ds: xr.Dataset, *, evidence: Evidence, sigmas: float, secondary_window: float
) -> Measurement:
    """Every soliton's Eq. (3) constant against the travelling wave's C0: the largest, over the
    primaries of k = 1..10 and the secondary soliton of two strikers, of |C0_i / C0_TW - 1| /
    (sigmas x its relative uncertainty + NUMERIC_FLOOR).  The secondary's window is its last
    ``secondary_window`` contacts (its track, ~45 contacts, is too short for two 30-contact
    windows, and its first ~20 contacts are its formation)."""
    c0_tw = float(ds["c0_travelling_wave"])
    dev = np.abs(ds["eq3_c0"].values / c0_tw - 1.0)
    rel = np.sqrt(
        ds["eq3_rel_fit"].values ** 2 + ds["eq3_rel_settle"].values ** 2 + ds["eq3_rel_amplitude"].values ** 2
    )
    z = dev / (sigmas * rel + NUMERIC_FLOOR)
    phys = so.physics_of(evidence.raws("two_strikers")["gaps"], 0)
    sec = amplitude_constant(
        _secondary_track(evidence), int(secondary_window), phys.law.n, phys.law.P, phys.grain_mass
    )
    z_sec = abs(sec.c0 / c0_tw - 1.0) / (sigmas * sec.rel_uncertainty + NUMERIC_FLOOR)
    ok = np.isfinite(z)
    i, q = np.unravel_index(np.nanargmax(np.where(ok, z, -1.0)), z.shape)
    worst = max(float(z[i, q]), z_sec)
    c0p = ds["c0_prime"].values
    return Measurement(
        worst,
        0.0,
        "1",
        upper=1.0,
        note=f"C0_TW = {c0_tw:.7g}; {int(ok.sum())} primaries: largest |C0/C0_TW - 1| = {np.nanmax(dev):.2e} "
        f"(k = {ds['strikers'].values[i]}, q = {ds['generation'].values[q]}: {dev[i, q]:.2e} against a "
        f"tolerance {sigmas * rel[i, q] + NUMERIC_FLOOR:.2e}), while C0' spans {np.nanmin(c0p):.4f}..{np.nanmax(c0p):.4f}; "
        f"secondary (contacts {sec.first}-{sec.last}, A = {sec.amplitude:.4g}, c = {sec.speed:.4g}): "
        f"C0/C0_TW - 1 = {sec.c0 / c0_tw - 1.0:.2e} against {sigmas * sec.rel_uncertainty + NUMERIC_FLOOR:.2e}",
    )


def extra_track_measure(ds: xr.Dataset, *, factor: float) -> Measurement:
    """The (k+1)-th track is weak for k = 1..10: the largest, over k, of its strength ratio (to
    the k-th) over the smallest strength step between consecutive primaries of the same k (1 for
    k = 1, where a second primary would be as strong as the first)."""
    e = ds["extra_track_ratio"].values
    s = np.nan_to_num(ds["primary_step_ratio"].values, nan=1.0)
    r = e / s
    i = int(np.argmax(r))
    return Measurement(
        float(r[i]),
        0.0,
        "1",
        upper=factor,
        note=f"worst k = {int(ds['strikers'].values[i])}: (k+1)-th track at {e[i]:.3g} of the k-th, primaries' "
        f"smallest step {s[i]:.3g}; ratios per k: " + ", ".join(f"{x:.3g}" for x in e),
    )


def settled_200_measure(ds: xr.Dataset) -> Measurement:
    """Largest |settle| / C0' gap to the neighbouring level over the solitons at 200 grains."""
    r = ds["settle_to_gap"].values
    i, q = np.unravel_index(np.nanargmax(r), r.shape)
    bad = int(np.nansum(r >= SETTLE_TO_GAP_LIMIT))
    return Measurement(
        float(r[i, q]),
        0.0,
        "1",
        upper=SETTLE_TO_GAP_LIMIT,
        note=f"worst soliton k = {ds['strikers'].values[i]}, q = {ds['generation'].values[q]} (settle of C0' "
        f"{float(ds['c0_prime_settle'].values[i, q]):.2e}); {bad} of {int(np.isfinite(r).sum())} solitons at or "
        f"above {SETTLE_TO_GAP_LIMIT}",
    )


def order_resolved_measure(ds: xr.Dataset) -> Measurement:
    """The same ratio, against 1: the order of the hierarchy is resolved when every settle term is
    smaller than the gap to the neighbouring level."""
    m = settled_200_measure(ds)
    return Measurement(m.value, 0.0, "1", upper=1.0, note=m.note)


CLAIMS = [
    # kind: physics -- one constant for all solitons is what a lattice of one contact law gives;
    # a model whose hierarchy came from anything but the amplitudes (another law per soliton, a
    # wrong speed or amplitude measure) fails it.
    Claim(
        id="hierarchy-one-c0",
        kind="physics",
        bite="paper_checks/test_supplementary_bite.py::test_wrong_force_exponent",
        paper_words="The velocity of the compression wave generated by a collision is given by [7] … "
        "c = C_0(n)(P/m)^{1/2}A^{(n-1)/2}, (3) … where A is the amplitude of the compression wave and C_0 is "
        "a constant which is a function of n",
        measure=one_c0_measure,
        check=below_upper,
        tolerance_text="each soliton's C0 (its late-window speed and mean peak compression) equals the "
        "travelling wave's within 3 × the quadrature of its own measured relative errors (speed SE, change of "
        "speed and of A^{(n-1)/2} from the earlier window) plus 1e-6 (the step's error budget of the "
        "one-striker travelling-wave check): for the 55 primaries of k = 1..10 and the secondary soliton",
        where="Sec. II, Eq. (3); Figs. 2 and 4",
        expected_text="one C0 = C0_TW for every soliton",
        needs=("two_strikers",),
        choices={
            "sigmas": SIGMAS,
            "secondary_window": Choice(
                value=10.0,
                values=(8.0, 10.0, 12.0, 15.0),
                reason="the secondary's last 10 contacts, and the 10 before them for the settle term: both "
                "after its detachment (~22) and formation (its speed changes by < 1e-3 from contact ~37 on); "
                "15 reaches back into the formation (contacts 27-41) and measures that instead",
            ),
        },
    ),
    # kind: physics -- a model that made more solitons than strikers (or a tracker that split a
    # primary) has a (k+1)-th track as strong as a primary, and fails.
    Claim(
        id="hierarchy-m-solitons",
        kind="physics",
        bite="paper_checks/test_supplementary_bite.py::test_m_solitons_bites",
        paper_words="When m grains hit a linear Hertzian chain of identical grains, m solitons are generated.",
        measure=extra_track_measure,
        check=below_upper,
        tolerance_text="for every k = 1..10, the (k+1)-th strongest track is weaker than the k-th by a factor at "
        "least twice the smallest step between consecutive primaries (for k = 1, at most half the first)",
        where="Abstract; Fig. 2",
        expected_text="exactly k strong tracks",
        choices={
            "factor": Choice(
                value=0.5,
                values=(0.25, 0.5, 0.75),
                reason="a (k+1)-th primary would continue the primaries' sequence of strengths; half its "
                "smallest step is a clear break from it",
            )
        },
    ),
    # kind: numerics -- convergence in the chain's length.
    Claim(
        id="hierarchy-200-grains",
        kind="numerics",
        paper_words="When we needed more spheres for the velocity to settle down, we increased the grain "
        "number to 200.",
        measure=settled_200_measure,
        check=below_upper,
        tolerance_text="settled read as Fig. 2's criterion: C0' of every soliton changes between the last two "
        f"30-contact windows by less than {SETTLE_TO_GAP_LIMIT:g} of its gap to the neighbouring level",
        where="Sec. II",
        expected_text="speeds settled at 200 grains",
        differs="At 200 grains the speeds of the slow solitons of many strikers have not settled: their C0' "
        "still changes between the last two 30-contact windows by a large part of the gap to the neighbouring "
        "level (Fig. 2 therefore runs 300 grains, where they settle).",
        finding=Finding(
            text="At 200 grains the hierarchy's order is resolved (every soliton's settle term is smaller than "
            "its gap to the neighbouring level), not its values.",
            measure=order_resolved_measure,
            check=below_upper,
            tolerance_text="largest |settle| / gap below 1",
        ),
    ),
]
