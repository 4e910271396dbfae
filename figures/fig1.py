"""Compression-wave propagation in (time, contact) for two colliding spheres.

Runs ``fig1.yaml``: group ``two_strikers`` (two touching strikers on 50 grains, the paper's gear4
at dt = 1e-4).  Derived: ``compression`` (compression_time, contact) in grain diameters, the
arrival time, amplitude and speed of the two primary tracks on (soliton, contact), solitons "21"
and "22" (first and second generated), and their speed table on (soliton), fitted over the last
``FIG1_WINDOW`` contacts before the last ``END_MARGIN`` contacts of the chain.  The drawing is a
waterfall of the compression at contacts 0..48 against time, one trace per contact offset by its
index, with the two soliton ridges labelled 21 and 22.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from pipeline.analysis import soliton_tables as st
from pipeline.analysis import solitons as so
from pipeline.publish.claims import (
    Choice,
    Claim,
    Measurement,
    NotEvaluated,
    exceeds_lower,
)
from pipeline.publish.plotting import save_figure
from pipeline.publish.text import attr, fixed, index, num, pm, table, value
from pipeline.store import members
from pipeline.store.variables import Variable, shared

FIG1_WINDOW = 10
"""Contacts in the late fit window (50 grains: a shorter window than the other figures')."""

VARIABLES = {
    "compression": Variable(
        ("compression_time", "contact"), "grain diameters", "compression (overlap) at contact"
    ),
    **st.track_variables(("soliton", "contact")),
    **st.speed_variables(("soliton",)),
    **shared("compression_time", "contact"),
    "soliton": Variable(("soliton",), None, "soliton label kq (k strikers, q-th generated)"),
}


# ------------------------------------------------------------------------------ analysis


def analyse(raws: dict[str, xr.Dataset]) -> xr.Dataset:
    """The compression field and the two primary tracks of the run (see the module docstring)."""
    (ds,) = raws.values()
    run = members.run(ds)
    phys = so.physics_of(ds)
    _, prim = so.primaries(ds, 0, phys.strikers)
    contacts = run["contact"].values
    arrays = st.track_arrays(prim, contacts)
    speeds = st.SpeedTable()
    for tr in prim:
        speeds.add(
            so.truncated(tr, phys.grains - 1 - so.END_MARGIN), phys, FIG1_WINDOW, 0, so.SETTLE_TOLERANCE
        )
    labels = [so.soliton_label(phys.strikers, q + 1) for q in range(len(prim))]
    out = xr.Dataset(
        {
            "compression": run["compression"],
            **{k: (("soliton", "contact"), v) for k, v in arrays.items()},
            **{k: (("soliton",), v) for k, v in speeds.arrays().items()},
        },
        coords={"soliton": ("soliton", labels), "contact": run["contact"]},
    )
    out.attrs.update(
        {
            **so.common_attrs(FIG1_WINDOW),
            **so.run_attrs(ds),
            "grains": phys.grains,
            "strikers": phys.strikers,
            "gap": members.scene(ds)["strikers"]["gaps"],
        }
    )
    return out


# ------------------------------------------------------------------------------ page


def numbers(ds: xr.Dataset) -> list[str]:
    """Speed, C0', fit window and end of the transient of both solitons; the run's energy drift."""
    rows = [
        [
            str(s),
            fixed(value(ds, "asymptotic_speed", soliton=s), 5),
            pm(value(ds, "c0_prime", soliton=s), value(ds, "c0_prime_uncertainty", soliton=s)),
            f"{index(value(ds, 'fit_first_contact', soliton=s))}–{index(value(ds, 'fit_last_contact', soliton=s))}",
            index(value(ds, "settled_contact", soliton=s)),
        ]
        for s in ds["soliton"].values
    ]
    return [
        *table(
            [
                "soliton",
                "speed c (diam./time)",
                "C0'(3/2)",
                "fit window (contacts)",
                "transient ends at contact",
            ],
            rows,
        ),
        "",
        f"Largest relative energy drift of the run: {num(attr(ds, 'max_energy_rel_drift'), 2)}.",
    ]


# ------------------------------------------------------------------------------ claims

SHARED_WINDOWS = Choice(
    value=2,
    values=(1, 2, 3),
    reason="enough for each soliton's speed fit and its settle term (the late window and the adjacent "
    "earlier one), so both tracks carry a C0'",
)
"""Late fit windows (``fit_window`` attr, 10 contacts) the two primary tracks must share."""


def two_solitons_measure(ds: xr.Dataset, *, shared_windows: int) -> Measurement:
    """Two distinct primary tracks (21, 22) whose delay grows from contact to contact.

    Value: the smallest increase of the delay t22 - t21 from one shared contact to the next (time
    units; positive at every step means 22 is slower than 21 all along: the two have different
    speeds).  Lower bound: 4 x the peak-time resolution (a delay step involves four peak times).
    The peak-time resolution is bounded by the run's step ``dt``: a maximum is recorded in the step
    where the compression rate changes sign, so its time is off by less than dt (the Hermite
    refinement makes it far smaller, ~1e-4 dt, tests/test_engine.py).  The value is NaN -- the claim
    fails -- when the tracks share fewer than ``shared_windows`` x ``fit_window`` contacts or
    when the delay is ever within dt of zero (the tracks would not be distinct)."""
    t21 = np.asarray(ds.sel(soliton="21")["arrival_time"].values, dtype=float)
    t22 = np.asarray(ds.sel(soliton="22")["arrival_time"].values, dtype=float)
    if "dt" not in ds.attrs or "fit_window" not in ds.attrs:
        raise KeyError("fig1 derived attrs dt / fit_window are missing")
    dt, window = float(ds.attrs["dt"]), int(ds.attrs["fit_window"])
    need = shared_windows * window
    both = np.isfinite(t21) & np.isfinite(t22)
    contacts = np.asarray(ds["contact"].values)[both]
    if contacts.size < 2:
        raise NotEvaluated("the two primary tracks share fewer than 2 contacts")
    if np.any(np.diff(contacts) != 1):
        raise NotEvaluated("the shared contacts of the two tracks are not consecutive")
    delay = t22[both] - t21[both]
    steps = np.diff(delay)
    i = int(np.argmin(steps))
    shared_ok, distinct = contacts.size >= need, bool(np.all(delay > dt))
    why = [] if shared_ok else [f"only {contacts.size} shared contacts (< {need})"]
    if not distinct:
        why.append(f"delay within dt = {dt:g} of zero at contact {int(contacts[np.argmin(delay)])}")
    c0p = np.asarray(ds["c0_prime"].values, dtype=float)
    return Measurement(
        float(steps[i]) if shared_ok and distinct else math.nan,
        4.0 * dt,
        "time units",
        lower=4.0 * dt,
        note=(
            f"{contacts.size} shared contacts ({int(contacts[0])}-{int(contacts[-1])}, at least {need} "
            f"required); delay t22 - t21 from {float(delay[0]):.4f} (contact {int(contacts[0])}) to "
            f"{float(delay[-1]):.4f} (contact {int(contacts[-1])}), smallest {float(delay.min()):.4f} "
            f"(> dt = {dt:g}: distinct tracks); smallest delay step {float(steps[i]):.4f} between contacts "
            f"{int(contacts[i])} and {int(contacts[i + 1])}, {float(steps[i]) / (4.0 * dt):.3g} x the bound "
            f"4 dt; C0' = {', '.join(f'{c:.4f}' for c in c0p)}"
            + ("" if not why else "; FAILS: " + "; ".join(why))
        ),
    )


CLAIMS = [
    Claim(
        id="fig1-two-solitons",
        kind="physics",
        bite="paper_checks/test_figure_bites.py::test_fig1_fig2_strikers_that_never_interact",
        paper_words="When two spheres collide, two solitons are generated with some time delay between them.",
        measure=two_solitons_measure,
        check=exceeds_lower,
        tolerance_text="two distinct primary tracks sharing ≥ 2 fit windows (20 contacts), the delay t22 − t21 > dt at "
        "every shared contact (never the same pulse), and growing at every step from one contact to the "
        "next by more than 4 dt (the two have different speeds; the labels order the tracks by arrival at "
        "one contact, the growth is not by construction). dt bounds the peak-time resolution: a maximum "
        "is found in the step where the compression rate changes sign (Hermite refinement: ~1e-4 dt); a "
        "delay step involves four peak times",
        where="Sec. III A; Fig. 1",
        expected_text="delay > 0, growing",
        choices={"shared_windows": SHARED_WINDOWS},
    ),
]


# ------------------------------------------------------------------------------ drawing

HEIGHT = 4.0
"""Height (in contact-index units) of a trace at the largest compression."""


def plot(derived: xr.Dataset, stem_path: Path) -> list[Path]:
    """Write ``<stem_path>.png`` and ``.pdf``."""
    comp = derived["compression"]
    t = derived["compression_time"].values
    contacts = derived["contact"].values
    vmax = float(np.nanmax(comp.values))
    scale = HEIGHT / vmax
    fig, ax = plt.subplots(figsize=(6.4, 5.6))
    for j in contacts[::-1]:  # back to front, each trace hides the ones behind it
        y = np.clip(comp.sel(contact=j).values, 0.0, None) * scale + j
        ax.fill_between(t, j, y, color="white", lw=0, zorder=2 * (contacts.size - j))
        ax.plot(t, y, color="k", lw=0.6, zorder=2 * (contacts.size - j) + 1)
    for s in derived["soliton"].values:
        at = derived["arrival_time"].sel(soliton=s).values
        ok = np.isfinite(at) & (derived["contact"].values <= contacts.max())
        j_lab = int(contacts.max() * 0.75)
        if ok[j_lab]:
            ax.annotate(
                str(s),
                xy=(at[j_lab], j_lab + HEIGHT * 0.8),
                xytext=(at[j_lab] - 3.5, j_lab + 7),
                arrowprops={"arrowstyle": "->", "lw": 0.8},
                fontsize=11,
                zorder=500,
            )
    bar = HEIGHT * 0.1 / vmax  # 0.1 grain diameter of compression
    x0, y0 = t[0] + 0.06 * (t[-1] - t[0]), contacts.max() - 4
    ax.plot([x0, x0], [y0, y0 + bar], color="C3", lw=3, solid_capstyle="butt", zorder=600)
    ax.text(
        x0 + 0.4,
        y0 + bar / 2,
        "compression 0.1\n(grain diameters)",
        color="C3",
        va="center",
        fontsize=9,
        zorder=600,
        bbox={"fc": "white", "ec": "none", "pad": 1},
    )
    ax.set_xlim(t[0], t[-1])
    ax.set_ylim(-1, contacts.max() + HEIGHT + 1)
    ax.set_xlabel("time t (units: m = 1, P = 10, 2R = 1)")
    ax.set_ylabel("contact j (0 = impact point); trace height = compression")
    ax.set_title(
        f"Two colliding spheres, $v_{{01}} = v_{{02}} = 1$, $\\Delta x_{{12}} = 0$, "
        f"{derived.attrs.get('grains', '')} spheres",
        fontsize=10,
    )
    fig.tight_layout()
    return save_figure(fig, stem_path)
