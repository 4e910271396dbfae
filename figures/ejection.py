"""The grains that leave the free far end, for one and two strikers, against the
Newton's-cradle statement of the paper's introduction.

Runs ``ejection.yaml``: groups ``one_striker`` and ``two_strikers`` (v0 = 1, 30 grains, until
t = 120), each recording the state of every body at the end.  Derived on dim ``strikers`` (1,
2) and ``rank`` (1 = the far-end grain N-1, 2 = grain N-2, ...; the RANKS last grains):
the final velocity and energy share (kinetic energy over the strikers' initial kinetic energy)
of those grains and whether each has left the chain; per case the number of grains that left,
their energy share, the participation number of their energies and the strikers' final
velocities.

A grain i has *left* when it moves outwards (v_i > 0), its gap to grain i-1 is open
(u_i - u_{i-1} > 0) and it is faster than every body behind it, and so has every grain beyond
it: nothing behind can reach it any more.  Units: m = 1, P = 10, grain diameter 2R = 1; velocities in grain diameters per time unit.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from pipeline.publish.claims import Claim, Measure, Measurement, within_tolerance
from pipeline.publish.plotting import save_figure
from pipeline.publish.text import fixed, num, table
from pipeline.scenes.model import Strikers
from pipeline.store import members
from pipeline.store.variables import Variable, shared

GROUPS = {1: "one_striker", 2: "two_strikers"}
"""Strikers -> scene group."""
RANKS = 8
"""Far-end grains reported (rank 1 = the last grain)."""

_V = "grain diameters per time unit"

VARIABLES = {
    "far_velocity": Variable(
        ("strikers", "rank"), _V, "final velocity of the rank-th grain from the far end"
    ),
    "far_energy_share": Variable(
        ("strikers", "rank"), "1", "its kinetic energy over the strikers' initial kinetic energy"
    ),
    "far_left": Variable(
        ("strikers", "rank"), "1", "1 if the grain has left the chain (see the module docstring)"
    ),
    "left_count": Variable(("strikers",), "1", "grains that have left the far end"),
    "left_energy_share": Variable(("strikers",), "1", "their kinetic energy over the strikers' initial one"),
    "left_effective_count": Variable(
        ("strikers",), "1", "participation number (sum e)^2 / sum e^2 of the leaving grains' energies e"
    ),
    "striker_velocity": Variable(("strikers", "striker"), _V, "final velocity of striker 1, 2 (NaN: none)"),
    "impact_velocity": Variable(("strikers",), _V, "striker 1's initial velocity v0"),
    **shared("strikers"),
    "rank": Variable(("rank",), "1", "grain counted from the far end (1 = grain N-1)"),
    "striker": Variable(("striker",), "1", "striker (1 hits first)"),
}


# ------------------------------------------------------------------------------ analysis


def left_mask(displacement: np.ndarray, velocity: np.ndarray, first: int) -> np.ndarray:
    """Which bodies (all of them, in chain order, displacement and velocity at the end) have left
    the far end: those from index ``first`` (the first chain grain) on that move outwards, whose
    gap to the body before is open and who are faster than every body before them, together with
    every body after them (the far-end suffix of such bodies).  Without "outwards" every grain
    would count: after the pulse a chain without precompression comes apart, each grain a little
    faster than the one behind it."""
    n = velocity.size
    faster = velocity > np.maximum.accumulate(np.concatenate([[-np.inf], velocity[:-1]]))
    free = np.concatenate([[False], np.diff(displacement) > 0.0])
    ok = faster & free & (velocity > 0.0)
    ok[:first] = False
    mask = np.zeros(n, bool)
    for i in range(n - 1, first - 1, -1):
        if not ok[i]:
            break
        mask[i] = True
    return mask


def analyse(raws: dict[str, xr.Dataset]) -> xr.Dataset:
    """The far-end grains of each case (see the module docstring)."""
    cases = sorted(GROUPS)
    fv = np.full((len(cases), RANKS), np.nan)
    fe, fl = np.full_like(fv, np.nan), np.zeros((len(cases), RANKS), np.int32)
    count, share, eff = (np.zeros(len(cases)) for _ in range(3))
    sv = np.full((len(cases), max(cases)), np.nan)
    v0s = np.zeros(len(cases))
    for c, k in enumerate(cases):
        raw = members.run(raws[GROUPS[k]])
        scene = members.scene(raws[GROUPS[k]])
        st = Strikers(**scene["strikers"])
        m = float(scene["chain"]["mass"])
        u, v = raw["final_displacement"].values, raw["final_velocity"].values
        energy0 = 0.5 * sum(ms * vs**2 for ms, vs in zip(st.masses(), st.velocities()))
        e = 0.5 * m * v**2 / energy0
        left = left_mask(u, v, k)
        far = slice(None, -RANKS - 1, -1)
        fv[c], fe[c], fl[c] = v[far], e[far], left[far].astype(np.int32)
        count[c], share[c] = int(left.sum()), float(e[left].sum())
        eff[c] = float(e[left].sum() ** 2 / np.sum(e[left] ** 2)) if left.any() else 0.0
        sv[c, :k] = v[:k][::-1]  # striker 1 is body k-1 (grain -1)
        v0s[c] = st.v0
    return xr.Dataset(
        {
            "far_velocity": (("strikers", "rank"), fv),
            "far_energy_share": (("strikers", "rank"), fe),
            "far_left": (("strikers", "rank"), fl),
            "left_count": (("strikers",), count.astype(np.int32)),
            "left_energy_share": (("strikers",), share),
            "left_effective_count": (("strikers",), eff),
            "striker_velocity": (("strikers", "striker"), sv),
            "impact_velocity": (("strikers",), v0s),
        },
        coords={
            "strikers": ("strikers", np.array(cases, np.int32)),
            "rank": ("rank", np.arange(1, RANKS + 1, dtype=np.int32)),
            "striker": ("striker", np.arange(1, max(cases) + 1, dtype=np.int32)),
        },
        attrs={"analysis": "figures/ejection.py: analyse"},
    )


# ------------------------------------------------------------------------------ page


def _leaving(ds: xr.Dataset, k: int) -> str:
    d = ds.sel(strikers=k)
    ranks = [int(r) for r in d["rank"].values if int(d["far_left"].sel(rank=r))]
    return "; ".join(
        f"grain N−{r}: v = {fixed(float(d['far_velocity'].sel(rank=r)), 4)} "
        f"({num(100 * float(d['far_energy_share'].sel(rank=r)), 3)} %)"
        for r in ranks
    )


def numbers(ds: xr.Dataset) -> list[str]:
    """Per case: how many grains left, their effective number and energy share, the strikers'
    recoil; then every leaving grain with its velocity and energy share."""
    rows = [
        [
            str(int(k)),
            str(int(ds["left_count"].sel(strikers=k))),
            fixed(float(ds["left_effective_count"].sel(strikers=k)), 3),
            num(100 * float(ds["left_energy_share"].sel(strikers=k)), 4) + " %",
            ", ".join(
                fixed(float(x), 4) for x in ds["striker_velocity"].sel(strikers=k).values if np.isfinite(x)
            ),
        ]
        for k in ds["strikers"].values
    ]
    return [
        *table(
            [
                "strikers",
                "grains that left",
                "effective number (energy)",
                "their share of the energy",
                "strikers' final velocities",
            ],
            rows,
        ),
        "",
        *[f"- {int(k)} striker(s): {_leaving(ds, int(k))}." for k in ds["strikers"].values],
        "",
        "Velocities in grain diameters per time unit (v0 = 1); the share is the grain's kinetic energy over "
        "the strikers' initial one. The Newton's cradle would send k grains off at v0 each.",
    ]


# ------------------------------------------------------------------------------ claims


def ejected_measure(k: int) -> Measure:
    """The effective number of grains (participation number of their energies) that leave the
    far end after k strikers; expected k (the Newton's cradle count), tolerance 1/2."""

    def measure(ds: xr.Dataset) -> Measurement:
        d = ds.sel(strikers=k)
        return Measurement(
            float(d["left_effective_count"]),
            0.0,
            "grains",
            expected=float(k),
            tolerance=0.5,
            note=f"{int(d['left_count'])} grains left, with {100 * float(d['left_energy_share']):.2f} % of the "
            f"energy: {_leaving(ds, k)}; strikers recoil at "
            + ", ".join(f"{x:.4f}" for x in d["striker_velocity"].values if np.isfinite(x)),
        )

    return measure


_COUNT_TOLERANCE = (
    "the effective number of leaving grains, (Σe)²/Σe² of their kinetic energies e, within 1/2 of k: the "
    "paper counts whole spheres, so the nearest whole number must be k. The count of every grain that "
    "leaves, however slowly, is in the note; it is not asserted, since grains with a 1e-5 share leave too"
)

CLAIMS = [
    Claim(
        id="ejection-one-striker",
        kind="physics",
        bite="paper_checks/test_new_claims_bite.py::test_ejection_heavy_strikers",
        paper_words="It is well known that when one sphere collides with the linear chain at one end, a sphere at the "
        "opposite side is ejected from the chain.",
        measure=ejected_measure(1),
        check=within_tolerance,
        tolerance_text=_COUNT_TOLERANCE,
        where="Sec. I; one striker, v0 = 1, 30 grains, free far end",
        expected_text="1 grain",
    ),
    Claim(
        id="ejection-two-strikers",
        kind="physics",
        bite="paper_checks/test_new_claims_bite.py::test_ejection_heavy_strikers",
        paper_words="If two spheres collide, then two spheres will be ejected.",
        measure=ejected_measure(2),
        check=within_tolerance,
        tolerance_text=_COUNT_TOLERANCE,
        where="Sec. I; two touching strikers, v0 = 1, 30 grains, free far end",
        expected_text="2 grains",
    ),
]


# ------------------------------------------------------------------------------ drawing


def plot(derived: xr.Dataset, stem_path: Path) -> list[Path]:
    """Write ``<stem_path>.png`` and ``.pdf``: final velocity and energy share of the far-end
    grains, one bar group per case, leaving grains solid."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    ranks = derived["rank"].values
    for c, k in enumerate(derived["strikers"].values):
        d = derived.sel(strikers=k)
        left = d["far_left"].values.astype(bool)
        x = ranks + (c - 0.5) * 0.38
        for ax, name in zip(axes, ("far_velocity", "far_energy_share")):
            y = d[name].values
            ax.bar(x[left], y[left], width=0.36, color=f"C{c}", label=f"{int(k)} striker(s): left the chain")
            ax.bar(
                x[~left],
                y[~left],
                width=0.36,
                color="none",
                edgecolor=f"C{c}",
                label=f"{int(k)}: still in it",
            )
    axes[0].axhline(1.0, color="k", ls="--", lw=0.8, label="v0 (Newton's cradle)")
    axes[0].set_ylabel("final velocity (grain diameters per time unit)")
    axes[1].set_yscale("log")
    axes[1].set_ylim(1e-6, 2)
    axes[1].set_ylabel("kinetic energy / strikers' initial energy")
    for ax in axes:
        ax.set_xlabel("grain from the far end (1 = last grain)")
        ax.set_xticks(ranks)
    axes[0].legend(fontsize=7)
    fig.suptitle("Grains leaving the free far end after one and two touching strikers, v0 = 1", fontsize=10)
    fig.tight_layout()
    return save_figure(fig, stem_path)
