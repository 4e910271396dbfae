"""single_soliton: ``CLAIMS`` and their measures (see the package's docstring)."""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from pipeline.analysis import pulse_shape as ps
from pipeline.publish.claims import (
    SIGMAS,
    Choice,
    Claim,
    Finding,
    Measurement,
    in_bounds,
    within_tolerance,
)


def eq4_measure(ds: xr.Dataset) -> Measurement:
    """The measured amplitude (mean peak compression over the late window) against Eq. (4)'s A."""
    A, a4 = float(ds["amplitude"]), float(ds["amplitude_eq4"])
    c, c6 = float(ds["c0_prime"]), float(ds["c0_prime_eq6"])
    return Measurement(
        A,
        0.0,
        "grain diameters",
        expected=a4,
        tolerance=0.01 * a4,
        note=f"A = {A:.6g} against Eq. (4)'s {a4:.6g} ({A / a4 - 1:+.1%}); so Eq. (6)'s C0' = {c6:.6g} "
        f"against the measured {c:.6g} ({c6 / c - 1:+.1%})",
    )


def energy_fraction_measure(ds: xr.Dataset) -> Measurement:
    """Energy of the lattice's solitary wave of the measured amplitude over the striker's energy."""
    f = float(ds["energy_fraction"])
    c, ce = float(ds["c0_prime"]), float(ds["c0_prime_all_energy"])
    return Measurement(
        f,
        0.0,
        "1",
        lower=0.98,
        upper=1.0,
        note=f"the soliton carries {f:.4%} of the striker's energy; the all-energy wave's C0' = {ce:.6g} "
        f"against the measured {c:.6g} ({ce / c - 1:+.2e})",
    )


def width_measure(ds: xr.Dataset, *, sigmas: float) -> Measurement:
    """Half-maximum width of the soliton's compression profile along the contacts against the
    same estimator on the solitary wave of its amplitude, each profile compared with the wave
    sampled where its maximum lies between two contacts (``width_offset``; the width depends on
    it by +-0.25 grains): the mean of the differences, with the uncertainty of the mean (their
    scatter over the square root of the contacts crossed in the sampled window, the independent
    passes), and the mean width."""
    w = np.asarray(ds["width"].values, dtype=float)
    off = np.asarray(ds["width_offset"].values, dtype=float)
    wt = np.asarray(ds["width_travelling_wave"].values, dtype=float)
    ot = np.asarray(ds["offset_travelling_wave"].values, dtype=float)
    order = np.argsort(ot)
    expected = np.interp(off, ot[order], wt[order], period=1.0)
    ok = np.isfinite(w) & np.isfinite(expected)
    diff = w[ok] - expected[ok]
    crossed = max(float(ds["speed"]) * float(np.ptp(ds["compression_time"].values)), 1.0)
    u = float(np.std(diff)) / math.sqrt(crossed)
    return Measurement(
        float(np.mean(w[ok])),
        u,
        "grain diameters",
        expected=float(np.mean(expected[ok])),
        tolerance=sigmas * u + 1e-3,
        note=f"half-maximum width {np.mean(w[ok]):.4f} ({w[ok].min():.3f}..{w[ok].max():.3f} with the position "
        f"between contacts) against {np.mean(expected[ok]):.4f} for the solitary wave at the same positions "
        f"(differences {diff.min():+.1e}..{diff.max():+.1e}); compression above 1e-3 of the maximum on "
        f"{float(ds['extent']):.2f} contacts on average; {int(ok.sum())} profiles, {crossed:.0f} contacts crossed",
    )


def ke_transient_measure(ds: xr.Dataset, *, tolerance: float) -> Measurement:
    """End of the kinetic-energy oscillation's boundary transient: the soliton's contact at the
    first cycle from which on every swing stays within ``tolerance`` (relative) of the steady
    swing (``pulse_shape.settled_cycle``)."""
    s = np.asarray(ds["ke_swing"].values, dtype=float)
    i = ps.settled_cycle(s, float(ds["ke_swing_steady"]), tolerance)
    if i < 0:
        return Measurement(math.nan, 0.0, "contact", lower=0.0, upper=10.0, note="never settles")
    j = float(ds["ke_swing_contact"].values[i])
    return Measurement(
        j,
        1.0,
        "contact",
        lower=0.0,
        upper=10.0,
        note=f"cycle {i} (at t = {float(ds['ke_swing_time'].values[i]):.3f}); the first swing is "
        f"{s[0] / float(ds['ke_swing_steady']):.2f} x the steady one",
    )


CLAIMS = [
    # kind: physics -- a model whose pulse spreads the striker's energy differently (another
    # contact law, a heavier striker, lost energy) gives another amplitude; the finding fails
    # when the soliton does not carry (nearly) all of the striker's energy.
    Claim(
        id="single-eq4-amplitude",
        kind="physics",
        bite="paper_checks/test_supplementary_bite.py::test_heavy_striker",
        paper_words="If we express the amplitude A in terms of the impact velocity v_0 of the sphere using the "
        "energy conservation equation, … (4)",
        measure=eq4_measure,
        check=within_tolerance,
        tolerance_text="A read as the soliton's peak compression (Eq. 3's amplitude), within 1 % of Eq. (4)'s "
        "(the measured amplitude is constant to 1e-7 over the late window)",
        where="Sec. II, Eqs. (4) and (6)",
        expected_text="A = ((n+1) m v0² / 2P)^{1/(n+1)} = 0.435",
        differs="Eq. (4) puts the striker's whole energy into the elastic energy of one contact. The soliton "
        "shares it among ~5 contacts and the grains' motion, so its peak compression is 32 % below Eq. (4)'s "
        "A, and Eq. (6)'s C0' is 10 % above the measured one.",
        finding=Finding(
            text="The measured peak compression is the amplitude of the lattice's solitary wave that carries "
            "the striker's energy: that wave's energy e_n P A^{n+1} is 98-100 % of 1/2 m v0².",
            measure=energy_fraction_measure,
            check=in_bounds,
            tolerance_text="at most 1 (energy conservation: the soliton cannot carry more than the striker "
            "brought) and at least 0.98 (2 % of the energy is 0.8 % of the amplitude, A ∝ E^{1/(n+1)}: "
            "40 times closer than Eq. (4)'s)",
        ),
    ),
    # kind: physics -- the width is the lattice's own solitary-wave width; a pulse of another law
    # (or a numerically smeared one) has another width.
    Claim(
        id="single-width",
        kind="physics",
        bite="paper_checks/test_supplementary_bite.py::test_wrong_force_exponent",
        paper_words="We also found the oscillation and beats in the kinetic energy of the chain, which come "
        "from the discreteness of the medium in comparison with the spatial spreading of the soliton.",
        measure=width_measure,
        check=within_tolerance,
        tolerance_text="the soliton's half-maximum width along the contacts equals the lattice solitary wave's "
        "(same amplitude, sampled once per grain where the soliton's maximum lies between two contacts) within "
        "3 standard uncertainties of the mean difference (scatter / √(contacts crossed)) plus 1e-3 grains (the "
        "parabola's estimate of that position); the width is reported in grains beside the pulse's extent",
        where="Abstract; Sec. III C",
        expected_text="a spreading of a few grains: the solitary wave's width",
        choices={"sigmas": SIGMAS},
    ),
    # kind: physics -- a model whose boundary transient lasts (a heavier striker, another law)
    # would fail it; the read of "quickly" is the speed transient's five or six contacts.
    Claim(
        id="single-ke-transient",
        kind="physics",
        bite="paper_checks/test_supplementary_bite.py::test_heavy_striker",
        paper_words="As previously mentioned, the boundary effect which appears as a transient part in the "
        "oscillation quickly fades out.",
        measure=ke_transient_measure,
        check=in_bounds,
        tolerance_text="'quickly' and 'as previously mentioned' read as the speed's boundary transient of five "
        "or six grains: the swing of the kinetic energy settles (within 5 % of its steady value) before the "
        "soliton reaches contact 10 (about twice that, ±1 for the contact index)",
        where="Sec. III C; Fig. 6 (a)",
        expected_text="≤ 10 contacts",
        choices={
            "tolerance": Choice(
                value=0.05,
                values=(0.01, 0.02, 0.05, 0.1, 0.2),
                reason="5 %: a swing this close to the steady one is not told apart by eye in Fig. 6 (a), "
                "the picture the sentence describes",
            )
        },
    ),
]
