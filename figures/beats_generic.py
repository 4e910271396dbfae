"""The kinetic-energy lines and beats of three strikers (n = 3/2) and of two
strikers with another force law (n = 2), beside the paper's two strikers at n = 3/2 (Fig. 7).

Runs ``beats_generic.yaml``: groups ``three_strikers`` (case ``three``, solitons 31, 32, 33) and
``other_n`` (case ``n2``, solitons 21, 22 at n = 2), each with the energy series and the
compression peaks.  Per case ``<case>_...`` variables on its own dims ``time_<case>``,
``line_<case>`` (KE lines, 1 = highest frequency, paired with soliton 1 = first generated) and
``pair_<case>`` (the pairwise differences f_i - f_j, i < j, in decreasing order): the KE, its
lines f_i and the soliton speeds c_i in the steady window, lambda_i = c_i / f_i (the paper: 1
grain diameter), the differences of the lines, and the lines of the power envelope |z|^2 of
the band-passed KE (z its analytic signal).  For a sum of tones a_i cos(2 pi f_i t + p_i), |z|^2 =
sum a_i^2 + 2 sum_{i<j} a_i a_j cos(2 pi (f_i - f_j) t + ...) exactly: its lines are the
difference frequencies and nothing else (the envelope |z| itself has their harmonics too).

Units: m = 1, P = 10, grain diameter 2R = 1; frequencies in cycles per time unit, speeds in
grain diameters per time unit.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from pipeline.analysis import energy_lines as el
from pipeline.analysis import solitons as so
from pipeline.analysis import spectra as sp
from pipeline.publish.claims import SIGMAS, Claim, Measure, Measurement, within_tolerance, worst_agreement
from pipeline.publish.plotting import TIME_LABEL, save_figure
from pipeline.publish.text import PAREN_NOTE, paren, table, value
from pipeline.store import members
from pipeline.store.variables import Variable

CASES = {"three": ("three_strikers", 3), "n2": ("other_n", 2)}
"""Case -> (scene group, number of strikers = of solitons)."""
WAVELENGTH = 1.0
"""The paper's lambda (grain diameters), which pairs a line f_i with a speed c_i = f_i lambda."""

_F = sp.FREQUENCY_UNITS
_C = sp.SPEED_UNITS
_E = sp.ENERGY_UNITS


def _case_variables(case: str) -> dict[str, Variable]:
    t, line, pair = f"time_{case}", f"line_{case}", f"pair_{case}"
    return {
        f"{case}_kinetic_energy": Variable((t,), _E, "kinetic energy (chain and strikers)"),
        f"{case}_envelope": Variable(
            (t,), _E, "Hilbert envelope |z| of the band-passed KE (NaN outside the window)"
        ),
        f"{case}_line_frequency": Variable((line,), _F, "KE lines (least squares), line 1 the highest"),
        f"{case}_line_frequency_uncertainty": Variable((line,), _F, "uncertainty: sqrt(fit se^2 + split^2)"),
        f"{case}_soliton_speed": Variable((line,), _C, "speed of soliton i in the steady window (1 = first)"),
        f"{case}_soliton_speed_uncertainty": Variable((line,), _C, "standard error of the speeds"),
        f"{case}_wavelength": Variable((line,), "grain diameters", "lambda_i = c_i / f_i"),
        f"{case}_wavelength_uncertainty": Variable((line,), "grain diameters", "uncertainty of lambda_i"),
        f"{case}_difference": Variable((pair,), _F, "f_i - f_j (i < j) of the KE lines, decreasing"),
        f"{case}_difference_uncertainty": Variable((pair,), _F, "uncertainty of the differences"),
        f"{case}_envelope_frequency": Variable((pair,), _F, "lines of the power envelope |z|^2, decreasing"),
        f"{case}_envelope_frequency_uncertainty": Variable((pair,), _F, "uncertainty of the envelope lines"),
        f"{case}_envelope_spectrum": Variable((f"frequency_{case}",), f"({_E})^2", "spectrum of |z|^2"),
        f"{case}_window_start": Variable((), "time units", "start of the steady window"),
        f"{case}_window_end": Variable((), "time units", "end of the steady window"),
        t: Variable((t,), "time units", "time"),
        line: Variable((line,), "1", "KE line / soliton (1: highest frequency, first generated)"),
        pair: Variable((pair,), None, "pair i-j of lines"),
        f"frequency_{case}": Variable((f"frequency_{case}",), _F, "frequency"),
    }


VARIABLES = {k: v for case in CASES for k, v in _case_variables(case).items()}


# ------------------------------------------------------------------------------ analysis


def case_numbers(raw: xr.Dataset, k: int, case: str) -> tuple[dict[str, tuple], dict[str, tuple]]:
    """(data variables, coordinates) of one case: k solitons, their k KE lines, the k(k-1)/2
    differences and the k(k-1)/2 strongest lines of the power envelope (see the module
    docstring)."""
    run = members.run(raw)
    t_all = run["energy_time"].values
    s = el.steady_lines(
        run, so.primary_tracks(*so.member_peaks(run), k), sp.chain_grains(raw), wavelength=WAVELENGTH
    )
    t, ke, w, m, band = s.time, s.energy, s.window, s.steady, s.band
    f, df, c, dc = s.frequency, s.frequency_uncertainty, s.speed, s.speed_uncertainty
    pairs = [(i, j) for i in range(k) for j in range(i + 1, k)]
    diff = np.array([f[i] - f[j] for i, j in pairs])
    ddiff = np.array([math.hypot(df[i], df[j]) for i, j in pairs])
    order = np.argsort(-diff)
    te, env = sp.envelope(t[m], ke[m], band)
    span = te[-1] - te[0]
    env_lines = sp.measure_lines(te, env**2, len(pairs), (1.5 / span, band[1] - band[0]), degree=1)
    freq, spec = sp.spectrum(te, env**2, degree=1)
    keep = freq <= 1.5 * float(np.max(diff))
    envelope_full = np.full(t_all.size, np.nan)
    envelope_full[np.searchsorted(t_all, te)] = env
    t_dim, line, pair = f"time_{case}", f"line_{case}", f"pair_{case}"
    data = {
        f"{case}_kinetic_energy": ((t_dim,), run["kinetic_energy"].values),
        f"{case}_envelope": ((t_dim,), envelope_full),
        f"{case}_line_frequency": ((line,), f),
        f"{case}_line_frequency_uncertainty": ((line,), df),
        f"{case}_soliton_speed": ((line,), c),
        f"{case}_soliton_speed_uncertainty": ((line,), dc),
        f"{case}_wavelength": ((line,), s.wavelength),
        f"{case}_wavelength_uncertainty": ((line,), s.wavelength_uncertainty),
        f"{case}_difference": ((pair,), diff[order]),
        f"{case}_difference_uncertainty": ((pair,), ddiff[order]),
        f"{case}_envelope_frequency": ((pair,), np.array([ln.frequency for ln in env_lines])),
        f"{case}_envelope_frequency_uncertainty": ((pair,), np.array([ln.uncertainty for ln in env_lines])),
        f"{case}_envelope_spectrum": ((f"frequency_{case}",), spec[keep]),
        f"{case}_window_start": ((), w.start),
        f"{case}_window_end": ((), w.end),
    }
    coords = {
        t_dim: (t_dim, t_all),
        line: (line, np.arange(1, k + 1, dtype=np.int32)),
        pair: (pair, [f"{pairs[i][0] + 1}-{pairs[i][1] + 1}" for i in order]),
        f"frequency_{case}": (f"frequency_{case}", freq[keep]),
    }
    return data, coords


def analyse(raws: dict[str, xr.Dataset]) -> xr.Dataset:
    """Every case of ``CASES`` (see the module docstring)."""
    data: dict[str, tuple] = {}
    coords: dict[str, tuple] = {}
    for case, (group, k) in CASES.items():
        d, c = case_numbers(raws[group], k, case)
        data.update(d)
        coords.update(c)
    ds = xr.Dataset(data, coords=coords)
    ds.attrs.update({"analysis": "figures/beats_generic.py: analyse", **so.run_attrs(raws["three_strikers"])})
    return ds


# ------------------------------------------------------------------------------ page


def _cell(ds: xr.Dataset, case: str, name: str, dim: str, at: object) -> str:
    """``<case>_<name>`` with its uncertainty at entry ``at`` of dim ``<dim>_<case>``."""
    where = {f"{dim}_{case}": at}
    return paren(value(ds, f"{case}_{name}", **where), value(ds, f"{case}_{name}_uncertainty", **where), 7)


def numbers(ds: xr.Dataset) -> list[str]:
    """Per case: the KE lines with lambda = c/f; the line differences against the power
    envelope's lines."""
    out: list[str] = []
    for case, title in (("three", "Three strikers, n = 3/2"), ("n2", "Two strikers, n = 2")):
        lines = [
            [
                str(int(i)),
                _cell(ds, case, "line_frequency", "line", i),
                _cell(ds, case, "wavelength", "line", i),
            ]
            for i in ds[f"line_{case}"].values
        ]
        pairs = [
            [
                str(p),
                _cell(ds, case, "difference", "pair", p),
                _cell(ds, case, "envelope_frequency", "pair", p),
            ]
            for p in ds[f"pair_{case}"].values
        ]
        out += [
            f"**{title}.**",
            "",
            *table(["line", "f (cycles per time unit)", "λ = c / f (diameters)"], lines),
            "",
            *table(["pair", "f_i − f_j of the KE lines", "line of the power envelope"], pairs),
            "",
        ]
    return [*out, PAREN_NOTE]


# ------------------------------------------------------------------------------ claims


def lines_measure(case: str) -> Measure:
    """lambda_i = c_i / f_i of the case's lines, the one furthest from 1 grain diameter in units
    of its uncertainty; tolerance 3 x that uncertainty."""

    def measure(ds: xr.Dataset, *, sigmas: float) -> Measurement:
        lam = np.asarray(ds[f"{case}_wavelength"].values, dtype=float)
        dlam = np.asarray(ds[f"{case}_wavelength_uncertainty"].values, dtype=float)
        k, _ = worst_agreement(lam, np.full(lam.size, WAVELENGTH), dlam)
        return Measurement(
            float(lam[k]),
            float(dlam[k]),
            "grain diameters",
            expected=WAVELENGTH,
            tolerance=sigmas * float(dlam[k]),
            note=f"{lam.size} lines; λ_i = " + ", ".join(f"{x:.8f}" for x in lam) + f"; worst: line {k + 1}",
        )

    return measure


def differences_measure(case: str) -> Measure:
    """The power envelope's lines against the differences f_i - f_j of the KE lines (both in
    decreasing order), the pair furthest from agreement in units of the combined uncertainty;
    tolerance 3 x that combined uncertainty."""

    def measure(ds: xr.Dataset, *, sigmas: float) -> Measurement:
        env = np.asarray(ds[f"{case}_envelope_frequency"].values, dtype=float)
        denv = np.asarray(ds[f"{case}_envelope_frequency_uncertainty"].values, dtype=float)
        d = np.asarray(ds[f"{case}_difference"].values, dtype=float)
        dd = np.asarray(ds[f"{case}_difference_uncertainty"].values, dtype=float)
        sigma = np.hypot(denv, dd)
        k, _ = worst_agreement(env, d, sigma)
        pairs = [str(p) for p in ds[f"pair_{case}"].values]
        return Measurement(
            float(env[k]),
            float(denv[k]),
            "1 / time unit",
            expected=float(d[k]),
            tolerance=sigmas * float(sigma[k]),
            note=f"{env.size} envelope lines vs f_i − f_j: "
            + ", ".join(f"{p}: {e:.7f} vs {x:.7f}" for p, e, x in zip(pairs, env, d))
            + f"; worst: pair {pairs[k]}",
        )

    return measure


_GENERIC = "These oscillations and beats are generic to a granular chain."
_THREE_SIGMA = (
    "3 × the combined uncertainty (least-squares standard error and half-window split of each line; "
    "standard error of the speeds) in the worst {what}: the quantities compared are measured independently "
    "from the same run"
)

CLAIMS = [
    Claim(
        id="beats-three-strikers-lines",
        kind="by construction",
        construction="a steady pulse on a lattice of unit spacing repeats every grain, so every lattice sum it makes is periodic at c / 1 grain: λ = 1 for any steady pulse",
        paper_words=f"{_GENERIC} … When m grains hit a linear Hertzian chain of identical grains, m solitons are generated. "
        "… the frequency of the kinetic energy oscillation is related to the velocity of the soliton as c = fλ",
        measure=lines_measure("three"),
        check=within_tolerance,
        tolerance_text=_THREE_SIGMA.format(what="line")
        + "; three lines, each at c_i / λ with λ = 1 grain diameter",
        where="Sec. III C and IV; three touching strikers, n = 3/2",
        expected_text="λ = 1 for each of 3 lines",
        choices={"sigmas": SIGMAS},
    ),
    Claim(
        id="beats-three-strikers-differences",
        kind="by construction",
        construction="two (or three) steady pulses make spectral lines at their speeds (λ = 1), and two lines beat at their difference for any model of this form; what could fail -- the distinct speeds -- other claims check",
        paper_words=f"{_GENERIC} … Two neighboring frequency oscillations make beats as a function of the difference in "
        "frequencies.",
        measure=differences_measure("three"),
        check=within_tolerance,
        tolerance_text=_THREE_SIGMA.format(what="pair")
        + "; the three lines of the power envelope at the three differences f_i − f_j of the KE lines",
        where="Sec. III C and IV; three touching strikers, n = 3/2",
        expected_text="f1 − f2, f1 − f3, f2 − f3",
        choices={"sigmas": SIGMAS},
    ),
    Claim(
        id="beats-other-n",
        kind="by construction",
        construction="two (or three) steady pulses make spectral lines at their speeds (λ = 1), and two lines beat at their difference for any model of this form; what could fail -- the distinct speeds -- other claims check",
        paper_words=f"{_GENERIC} … Two neighboring frequency oscillations make beats as a function of the difference in "
        "frequencies.",
        measure=differences_measure("n2"),
        check=within_tolerance,
        tolerance_text=_THREE_SIGMA.format(what="pair")
        + "; two touching strikers with F = P δ^2: the beat at f1 − f2",
        where="Sec. III C and IV; two touching strikers, n = 2",
        expected_text="f1 − f2",
        choices={"sigmas": SIGMAS},
    ),
]


# ------------------------------------------------------------------------------ drawing


def _trace(ax: plt.Axes, d: xr.Dataset, case: str, title: str) -> None:
    t = d[f"time_{case}"].values
    ke = d[f"{case}_kinetic_energy"].values
    env = d[f"{case}_envelope"].values
    ax.plot(t, ke, color="k", lw=0.4)
    ok = np.isfinite(env)
    base = float(np.nanmean(ke[ok]))
    ax.plot(t[ok], base + env[ok], color="C3", lw=0.8, label="mean ± envelope |z|")
    ax.plot(t[ok], base - env[ok], color="C3", lw=0.8)
    ax.axvspan(float(d[f"{case}_window_start"]), float(d[f"{case}_window_end"]), color="0.92", zorder=0)
    ax.set_xlabel(TIME_LABEL)
    ax.set_ylabel("kinetic energy (m = 1, 2R = 1)")
    ax.set_title(title, fontsize=9, loc="left")
    ax.legend(fontsize=7, loc="upper right", frameon=False)


def _spectrum(ax: plt.Axes, d: xr.Dataset, case: str) -> None:
    f = d[f"frequency_{case}"].values
    ax.semilogy(f, d[f"{case}_envelope_spectrum"].values, color="k", lw=0.8)
    for p, x in zip(d[f"pair_{case}"].values, d[f"{case}_difference"].values):
        ax.axvline(float(x), color="C0", ls="--", lw=0.8)
        ax.text(
            float(x),
            1.0,
            f" f{p.replace('-', ' − f')}",
            transform=ax.get_xaxis_transform(),
            fontsize=7,
            va="top",
            color="C0",
        )
    ax.set_xlabel("frequency (cycles per time unit)")
    ax.set_ylabel("spectrum of |z|²")


def plot(derived: xr.Dataset, stem_path: Path) -> list[Path]:
    """Write ``<stem_path>.png`` and ``.pdf``."""
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), gridspec_kw={"width_ratios": [1.4, 1]})
    for row, (case, title) in enumerate(
        (("three", "three strikers, n = 3/2 (solitons 31, 32, 33)"), ("n2", "two strikers, n = 2 (21, 22)"))
    ):
        _trace(axes[row, 0], derived, case, title)
        _spectrum(axes[row, 1], derived, case)
    fig.suptitle(
        "KE beats beyond Fig. 7: power-envelope lines at the differences of the KE lines", fontsize=10
    )
    fig.tight_layout()
    return save_figure(fig, stem_path)
