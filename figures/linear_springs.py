"""Supplementary: linear springs (n = 1) -- the front's speed does not depend on v0 (Eq. 5's
exponent (n-1)/(n+1) = 0), and the front disperses (no soliton).

Runs ``linear_springs.yaml``: group ``velocity`` (one striker, v0 over 4 decades, 60 grains, peaks
at contacts 10..45).  The measure is the exponent study's: the speed of the leading compression
maximum (the strongest track), fitted to its arrival times at contacts ``FIRST..LAST``.  Derived
per v0 (speeds in grain diameters per time unit, amplitudes in grain diameters): ``speed`` and
``speed_se``; ``amplitude_first`` / ``amplitude_last``, the leading maximum's peak compression at
contacts FIRST and LAST over v0; scalars ``exponent`` (slope of ln c against ln v0) and
``exponent_se``, ``sound_speed`` (P/m)^(1/2) (the long-wave speed of the linear chain).
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from pipeline.analysis import solitons as so
from pipeline.analysis.fits import fit_line, fit_speed
from pipeline.publish.claims import SIGMAS, Claim, Measurement, below_upper, within_tolerance
from pipeline.publish.plotting import save_figure
from pipeline.store.variables import Variable

FIRST, LAST = 15, 40
"""Contacts of the speed fit (after the ~10-contact boundary transient, as in the exponent study)."""
ROUNDING = 1e-12
"""Floor of the exponent's tolerance: every run is the same dimensionless run (the step is the same
fraction of A/v0 = (m/P)^(1/2)), so the speeds differ by rounding only (~1e-14 relative over a log
range of 9.2)."""

_C = "grain diameters per time unit"
VARIABLES = {
    "speed": Variable(("v0",), _C, "speed of the leading compression maximum, contacts 15..40"),
    "speed_se": Variable(("v0",), _C, "standard error of speed"),
    "amplitude_first": Variable(
        ("v0",), "grain diameters / v0", "leading maximum's compression at contact 15 / v0"
    ),
    "amplitude_last": Variable(
        ("v0",), "grain diameters / v0", "leading maximum's compression at contact 40 / v0"
    ),
    "exponent": Variable((), "1", "slope of ln(speed) against ln(v0)"),
    "exponent_se": Variable((), "1", "standard error of exponent"),
    "sound_speed": Variable((), _C, "long-wave sound speed (P/m)^(1/2) of the linear chain"),
    "v0": Variable(("v0",), _C, "impact velocity"),
}


# ------------------------------------------------------------------------------ analysis


def analyse(raws: dict[str, xr.Dataset]) -> xr.Dataset:
    """Front speed and amplitudes per v0 and the fitted exponent (module docstring)."""
    (ds,) = raws.values()
    members = so.members_of(ds)
    v0, c, se, a0, a1 = [], [], [], [], []
    for m in members:
        phys = so.physics_of(ds, m)
        (tr,) = so.primaries(ds, m, 1)[1]
        keep = (tr.contact >= FIRST) & (tr.contact <= LAST)
        speed, err = fit_speed(tr.contact[keep], tr.time[keep])
        v0.append(phys.v0)
        c.append(speed)
        se.append(err)
        a0.append(tr.amplitude[tr.contact == FIRST][0] / phys.v0)
        a1.append(tr.amplitude[tr.contact == LAST][0] / phys.v0)
    order = np.argsort(v0)
    v0, c, se = np.array(v0)[order], np.array(c)[order], np.array(se)[order]
    line = fit_line(np.log(v0), np.log(c))
    phys = so.physics_of(ds, members[0])
    out = xr.Dataset(
        {
            "speed": (("v0",), c),
            "speed_se": (("v0",), se),
            "amplitude_first": (("v0",), np.array(a0)[order]),
            "amplitude_last": (("v0",), np.array(a1)[order]),
            "exponent": ((), line.slope),
            "exponent_se": ((), line.slope_se),
            "sound_speed": ((), math.sqrt(phys.law.P / phys.grain_mass)),
        },
        coords={"v0": ("v0", v0)},
    )
    out.attrs.update({**so.run_attrs(ds), "fit_first_contact": FIRST, "fit_last_contact": LAST})
    return out


# ------------------------------------------------------------------------------ claims


def exponent_measure(ds: xr.Dataset, *, sigmas: float) -> Measurement:
    """The fitted exponent of c ~ v0^p against Eq. (5)'s (n-1)/(n+1) = 0."""
    p, se = float(ds["exponent"]), float(ds["exponent_se"])
    v = ds["v0"].values
    c = ds["speed"].values
    return Measurement(
        p,
        se,
        "1",
        expected=0.0,
        tolerance=sigmas * se + ROUNDING,
        note=f"speeds {c.min():.10g}..{c.max():.10g} over v0 = {v.min():g}..{v.max():g}; sound speed "
        f"(P/m)^(1/2) = {float(ds['sound_speed']):.6g}",
    )


def dispersion_measure(ds: xr.Dataset) -> Measurement:
    """How much the leading maximum's amplitude falls from contact FIRST to LAST (worst v0: the
    largest ratio amplitude_last / amplitude_first)."""
    r = ds["amplitude_last"].values / ds["amplitude_first"].values
    return Measurement(
        float(np.max(r)),
        0.0,
        "1",
        upper=0.95,
        note=f"peak compression / v0 at contact {FIRST}: {float(ds['amplitude_first'].values[0]):.5g}, at "
        f"contact {LAST}: {float(ds['amplitude_last'].values[0]):.5g} (the same for every v0)",
    )


CLAIMS = [
    # kind: by construction -- F = P [overlap]_+ is homogeneous of degree 1, so the motion at
    # v0 is the motion at 1 scaled by v0 and no speed can depend on v0 (like the exponents of
    # Eq. 5 for n > 1, a scaling symmetry of the chain).
    Claim(
        id="linear-speed-independent",
        paper_words="When the force exponent n is equal to 1, which is the normal linear wave case governed by "
        "Hook's law, the propagation velocity c does not depend on the wave amplitude.",
        measure=exponent_measure,
        check=within_tolerance,
        tolerance_text="the exponent of c ~ v0^p over 4 decades of v0 (c: the leading compression maximum's "
        "speed over contacts 15-40, as the exponent study measures it) is 0 within 3 standard errors of "
        "the fit plus 1e-12 (rounding: every run is the same dimensionless run)",
        where="Sec. II, after Eq. (3); Eq. (5) with n = 1",
        expected_text="exponent (n−1)/(n+1) = 0",
        choices={"sigmas": SIGMAS},
    ),
    # kind: physics -- a soliton (n > 1) keeps its amplitude; a linear chain disperses the pulse.
    # A model with the Hertz law here keeps the amplitude (ratio 1) and fails.
    Claim(
        id="linear-disperses",
        paper_words="The wave in this case can be approximated to a normal sound wave. … Nesterenko showed "
        "that the nonlinear compression wave is a soliton",
        measure=dispersion_measure,
        check=below_upper,
        tolerance_text="no soliton with linear springs: the leading maximum loses more than 5 % of its peak "
        "compression between contacts 15 and 40 (a soliton keeps it: the Hertz soliton's is constant to "
        "1e-7 over its late window)",
        where="Sec. I; Sec. II",
        expected_text="the pulse disperses",
    ),
]


# ------------------------------------------------------------------------------ drawing


def plot(derived: xr.Dataset, stem_path: Path) -> list[Path]:
    """Write ``<stem_path>.png`` and ``.pdf``."""
    fig, (ax_a, ax_b) = plt.subplots(1, 2, figsize=(10, 4))
    v0 = derived["v0"].values
    ax_a.semilogx(v0, derived["speed"].values, "o-", label="leading maximum, contacts 15-40")
    ax_a.axhline(float(derived["sound_speed"]), color="gray", ls="--", label="(P/m)^(1/2)")
    ax_a.set_xlabel("impact velocity v0")
    ax_a.set_ylabel("speed (grain diameters per time unit)")
    ax_a.legend(fontsize=8)
    ax_b.plot(
        [FIRST, LAST], [derived["amplitude_first"].values[0], derived["amplitude_last"].values[0]], "o-"
    )
    ax_b.set_xlabel("contact")
    ax_b.set_ylabel("peak compression / v0")
    fig.tight_layout()
    return save_figure(fig, stem_path)
