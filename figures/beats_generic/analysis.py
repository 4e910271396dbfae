"""beats_generic: ``VARIABLES`` and ``analyse`` (see the package's docstring)."""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from pipeline.analysis import energy_lines as el
from pipeline.analysis import solitons as so
from pipeline.analysis import spectra as sp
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
    ds.attrs.update(
        {"analysis": "figures/beats_generic/analysis.py: analyse", **so.run_attrs(raws["three_strikers"])}
    )
    return ds
