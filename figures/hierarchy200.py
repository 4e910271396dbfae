"""Supplementary: k = 1..10 strikers on the paper's 200 grains -- one C0 of Eq. (3) for every
soliton, the weakness of the (k+1)-th track, and whether the speeds have settled at 200 grains.

Runs ``hierarchy200.yaml``: group ``strikers`` (k = 1..10 touching strikers at v0 = 1, 200
grains, peaks at every contact).  Derived on (strikers, generation) (NaN where q > k): the speed
table of every primary soliton over the last ``so.FIT_WINDOW`` contacts of its track
(``c0_prime`` ...), ``settle_to_gap`` (|settle of C0'| / C0' gap to the neighbouring level q-1,
q+1), and Eq. (3)'s constant over the same window, ``eq3_c0`` = c / ((P/m)^(1/2) A^((n-1)/2))
with A the mean peak compression, with its relative uncertainties ``eq3_rel_fit``,
``eq3_rel_settle``, ``eq3_rel_amplitude`` (``pipeline.analysis.speed_amplitude``).  Per k:
``extra_track_ratio`` (strength of the (k+1)-th strongest track / the k-th, 0 when none) and
``primary_step_ratio`` (smallest strength(q+1)/strength(q) of the primaries, NaN for k = 1).
Scalar: ``c0_travelling_wave``, C0 of the lattice's exact solitary wave.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from pipeline.analysis import solitons as so
from pipeline.analysis.hierarchy import neighbour_gaps, strength_ratios
from pipeline.analysis.speed_amplitude import amplitude_constant
from pipeline.analysis.travelling_wave import C0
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
from pipeline.publish.plotting import save_figure
from pipeline.store.variables import Variable, shared

SETTLE_TO_GAP_LIMIT = 0.05
"""A speed counts as settled when |settle| is below this fraction of the C0' gap to the
neighbouring hierarchy level(s) (the limit Fig. 2 uses)."""
NUMERIC_FLOOR = 1e-6
"""Relative error floor of a C0 comparison: the largest error budget the one-striker
travelling-wave comparison allows (``single-c0-travelling-wave``), covering step and rounding."""

_DIMS = ("strikers", "generation")
VARIABLES = {
    **shared("strikers", "generation"),
    **so.speed_variables(_DIMS),
    "settle_to_gap": Variable(_DIMS, "1", "|settle| / C0' gap to the neighbouring level"),
    "eq3_c0": Variable(_DIMS, "1", "c / ((P/m)^(1/2) A^((n-1)/2)), A the mean peak compression"),
    "eq3_amplitude": Variable(_DIMS, "grain diameters", "mean peak compression over the late window"),
    "eq3_rel_fit": Variable(_DIMS, "1", "relative standard error of the speed"),
    "eq3_rel_settle": Variable(_DIMS, "1", "relative change of the speed from the earlier window"),
    "eq3_rel_amplitude": Variable(_DIMS, "1", "(n-1)/2 x relative change of A from the earlier window"),
    "extra_track_ratio": Variable(("strikers",), "1", "strength of the (k+1)-th track / the k-th (0: none)"),
    "primary_step_ratio": Variable(("strikers",), "1", "smallest strength(q+1)/strength(q) of the primaries"),
    "c0_travelling_wave": Variable((), "1", "C0 of the lattice's exact solitary wave"),
}


# ------------------------------------------------------------------------------ analysis


def analyse(raws: dict[str, xr.Dataset]) -> xr.Dataset:
    """Speed table, Eq. (3)'s constant and track strengths of every k (module docstring)."""
    (ds,) = raws.values()
    members = so.members_of(ds)
    ks = [so.physics_of(ds, m).strikers for m in members]
    kmax = max(ks)
    speeds = so.SpeedTable()
    eq3 = {
        k: np.full((len(ks), kmax), np.nan)
        for k in ("c0", "amplitude", "rel_fit", "rel_settle", "rel_amplitude")
    }
    extra, step = [], []
    for row, i in enumerate(np.argsort(ks)):
        phys = so.physics_of(ds, members[i])
        tracks, prim = so.primaries(ds, members[i], phys.strikers)
        e, s = strength_ratios(tracks, phys.strikers)
        extra.append(e)
        step.append(s)
        for q in range(kmax):
            speeds.add(prim[q] if q < len(prim) else None, phys, so.FIT_WINDOW, 0, so.SETTLE_TOLERANCE)
            if q < len(prim):
                a = amplitude_constant(prim[q], so.FIT_WINDOW, phys.law.n, phys.law.P, phys.grain_mass)
                for k in eq3:
                    eq3[k][row, q] = getattr(a, k)
    arr = speeds.arrays((len(ks), kmax))
    n = so.physics_of(ds, members[0]).law.n
    out = xr.Dataset(
        {
            **{k: (_DIMS, v) for k, v in arr.items()},
            "settle_to_gap": (_DIMS, np.abs(arr["c0_prime_settle"]) / neighbour_gaps(arr["c0_prime"])),
            **{f"eq3_{k}": (_DIMS, v) for k, v in eq3.items()},
            "extra_track_ratio": (("strikers",), np.array(extra)),
            "primary_step_ratio": (("strikers",), np.array(step)),
            "c0_travelling_wave": ((), C0(n)),
        },
        coords={
            "strikers": ("strikers", np.array(sorted(ks), dtype=np.int32)),
            "generation": ("generation", np.arange(1, kmax + 1, dtype=np.int32)),
        },
    )
    out.attrs.update({**so.common_attrs(so.FIT_WINDOW), **so.run_attrs(ds)})
    return out


# ------------------------------------------------------------------------------ claims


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


# ------------------------------------------------------------------------------ drawing


def plot(derived: xr.Dataset, stem_path: Path) -> list[Path]:
    """Write ``<stem_path>.png`` and ``.pdf``."""
    fig, (ax_a, ax_b) = plt.subplots(1, 2, figsize=(10, 4))
    k = derived["strikers"].values
    for q in derived["generation"].values:
        ax_a.plot(k, derived["c0_prime"].sel(generation=q).values, "o", ms=3, color="C0")
        ax_a.plot(k, derived["eq3_c0"].sel(generation=q).values, "s", ms=3, color="C1")
    ax_a.axhline(float(derived["c0_travelling_wave"]), color="C1", ls="--", lw=0.8)
    ax_a.plot([], [], "o", color="C0", label="C0' (Eq. 5)")
    ax_a.plot([], [], "s", color="C1", label="C0 (Eq. 3), each soliton")
    ax_a.legend(fontsize=8)
    ax_a.set_xlabel("number of colliding spheres k")
    ax_a.set_ylabel("coefficient")
    ax_b.semilogy(
        k, np.maximum(derived["extra_track_ratio"].values, 1e-4), "o-", label="(k+1)-th / k-th track"
    )
    ax_b.plot(k, derived["primary_step_ratio"].values, "s-", label="smallest primary step")
    ax_b.set_xlabel("k")
    ax_b.set_ylabel("strength ratio")
    ax_b.legend(fontsize=8)
    fig.tight_layout()
    return save_figure(fig, stem_path)
