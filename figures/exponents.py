"""The power laws of the solitary-wave speed (paper Eq. 5 and 7).

    c = C0'(n) (P/m)^(1/(n+1)) v0^((n-1)/(n+1))          (Hertz n = 3/2: Eq. 7)

Runs ``exponents.yaml``: v0 sweeps for n = 3/2 (``velocity``) and n = 2, 5/2, 3
(``velocity_other_n``), a force-constant sweep (``stiffness``) and a mass sweep (``mass``) at
n = 3/2, v0 = 1, and the n = 3/2 v0 sweep with the paper's method (``paper_setting``: gear4 at
dt = 1e-4); the ``*_halved`` groups rerun some members at half the step, for the speed error of
the step.  Derived: the leading-soliton speed of every run, on dims ``n`` x ``v0``, ``P``,
``mass`` and ``v0_paper``, and one row per fitted law on dim ``fit`` (labels
``<swept variable>_n<exponent>[_method]``): the fitted exponent, its standard error, the law's
exponent and the tolerance of the check (see :mod:`pipeline.analysis.exponents` for why the fit
matches to rounding and how the tolerance is derived).

(a) speed of the leading soliton c vs impact velocity v0, log-log, one series per force exponent
    n, with the fitted power law and its slope in the legend; the paper's method (gear4,
    dt = 1e-4) overlaid for n = 3/2.
(b) c vs P/m from the force-constant sweep (m = 1) and the mass sweep (P = 10), v0 = 1.
(c) |fitted exponent - law| of every fit against its fit standard error and the tolerance of
    the check; the exponent change a wrong n would make is marked for scale.

Units: speeds and v0 in grain diameters per time unit, P/m in the paper's units (m = 1, P = 10,
2R = 1); exponents are dimensionless.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from pipeline.analysis import exponents as ex
from pipeline.analysis import sweeps as sw
from pipeline.publish.claims import Claim, Measure, Measurement, within_tolerance
from pipeline.publish.plotting import save_figure
from pipeline.publish.text import fixed, num, table, value
from pipeline.store.variables import Variable

VELOCITY_GROUPS = ("velocity", "velocity_other_n")
"""Groups of the scenario file holding v0 sweeps (dims ``n`` and ``v0``), analysed together."""

PAPER_P = 10.0
"""Force constant of the v0 sweeps when the raw data does not say (the paper's, from
figures/paper.yaml; m = 1), used to turn their speed at v0 = 1 into C0'(n)."""

_SPEED = "grain diameters per time unit"


def _per_fit(long_name: str, units: str | None = "1") -> Variable:
    return Variable(("fit",), units, long_name)


VARIABLES = {
    "speed_v0": Variable(("n", "v0"), _SPEED, "leading-soliton speed, v0 sweeps (bm4)"),
    "speed_v0_se": Variable(("n", "v0"), _SPEED, "fit standard error of speed_v0"),
    "residual_v0": Variable(("n", "v0"), "1", "relative departure of speed_v0 from its fitted power law"),
    "speed_P": Variable(("P",), _SPEED, "leading-soliton speed, P sweep (n = 3/2, v0 = 1)"),
    "speed_P_se": Variable(("P",), _SPEED, "fit standard error of speed_P"),
    "residual_P": Variable(("P",), "1", "relative departure of speed_P from its fitted power law"),
    "speed_mass": Variable(("mass",), _SPEED, "leading-soliton speed, mass sweep (n = 3/2, v0 = 1)"),
    "speed_mass_se": Variable(("mass",), _SPEED, "fit standard error of speed_mass"),
    "residual_mass": Variable(("mass",), "1", "relative departure of speed_mass from its fitted power law"),
    "speed_paper": Variable(("v0_paper",), _SPEED, "leading-soliton speed, gear4 dt = 1e-4"),
    "speed_paper_se": Variable(("v0_paper",), _SPEED, "fit standard error of speed_paper"),
    "residual_paper": Variable(
        ("v0_paper",), "1", "relative departure of speed_paper from its fitted power law"
    ),
    "step_error_v0": Variable(
        ("n",), "1", "relative speed error of the v0 sweeps' method (attr method): 2 |c(dt)/c(dt/2) - 1|"
    ),
    "C0_prime": Variable(
        ("n",), "1", "C0'(n) = c / ((P/m)^(1/(n+1)) v0^((n-1)/(n+1))), c at v0 = 1 from the fitted law"
    ),
    "exponent": _per_fit("fitted exponent p of c ~ x^p"),
    "exponent_se": _per_fit("standard error of the fitted exponent (OLS in ln x, ln c)"),
    "exponent_expected": _per_fit(
        "exponent of the paper's law: (n-1)/(n+1) for v0, 1/(n+1) for P, -1/(n+1) for m"
    ),
    "exponent_tolerance": _per_fit(
        "allowed |exponent - expected|: 3 max(step_error, 1e-13) / log_range + 3 exponent_se"
    ),
    "fit_step_error": _per_fit("relative speed error of the sweep's step, 2 |c(dt)/c(dt/2) - 1|"),
    "fit_log_range": _per_fit("ln(x_max / x_min)"),
    "fit_prefactor": _per_fit("fitted speed at x = 1 (other parameters at their paper values)", _SPEED),
    "fit_points": _per_fit("runs in the fit"),
    "fit_n": _per_fit("force exponent n"),
    "fit_variable": _per_fit("swept variable", None),
    "fit_method": _per_fit("integrator and step", None),
    "energy_drift_max": Variable((), "1", "largest relative total-energy drift over every run of the figure"),
    "momentum_drift_max": Variable((), "1", "largest relative momentum drift over every run of the figure"),
    "speed_two_v0": Variable(
        ("two_soliton", "v0_two"),
        _SPEED,
        "speeds of solitons 21 and 22, two touching strikers, v0 sweep (bm4)",
    ),
    "speed_two_P": Variable(("two_soliton", "P_two"), _SPEED, "speeds of 21 and 22, P sweep (v0 = 1)"),
    "speed_two_paper": Variable(
        ("two_soliton", "v0_two_paper"), _SPEED, "speeds of 21 and 22, v0 sweep, gear4 dt = 1e-4"
    ),
    "exponent_two": Variable(("fit_two",), "1", "fitted exponent p of c ~ x^p, one soliton of two strikers"),
    "exponent_two_se": Variable(("fit_two",), "1", "standard error of exponent_two"),
    "exponent_two_expected": Variable(
        ("fit_two",), "1", "the one-striker law's exponent: 1/5 for v0, 2/5 for P"
    ),
    "exponent_two_tolerance": Variable(
        ("fit_two",),
        "1",
        "allowed |exponent - expected|: 3 max(step_error, 1e-13) / log_range + 3 exponent_se",
    ),
    "fit_two_step_error": Variable(
        ("fit_two",), "1", "relative speed error of the sweep's step, per soliton"
    ),
    "fit_two_log_range": Variable(("fit_two",), "1", "ln(x_max / x_min)"),
    "fit_two_points": Variable(("fit_two",), "1", "runs in the fit"),
    "fit_two_method": Variable(("fit_two",), None, "integrator and step"),
    "two_soliton": Variable(("two_soliton",), None, "soliton of two strikers: 21 first generated, 22 second"),
    "v0_two": Variable(("v0_two",), _SPEED, "impact velocity (two-striker sweep)"),
    "P_two": Variable(("P_two",), "force per grain diameter^n", "force constant P (two-striker sweep)"),
    "v0_two_paper": Variable(
        ("v0_two_paper",), _SPEED, "impact velocity (two-striker sweep, gear4 dt = 1e-4)"
    ),
    "fit_two": Variable(("fit_two",), None, "fitted law: <swept variable>_n1.5[_gear4]_<soliton>"),
    "n": Variable(("n",), "1", "force exponent n of F = P overlap^n"),
    "v0": Variable(("v0",), _SPEED, "impact velocity"),
    "P": Variable(("P",), "force per grain diameter^n", "force constant P"),
    "mass": Variable(("mass",), "mass units", "grain and striker mass m"),
    "v0_paper": Variable(("v0_paper",), _SPEED, "impact velocity (paper-setting sweep)"),
    "fit": _per_fit("fitted law: <swept variable>_n<exponent>[_method]", None),
}


# ------------------------------------------------------------------------------ analysis


@dataclass(frozen=True)
class Row:
    """One fitted law: ``c ~ variable^expected`` at exponent n with one method."""

    label: str
    variable: str
    n: float
    method: str
    expected: float
    fit: ex.PowerLawFit
    step_error: float

    @property
    def tolerance(self) -> float:
        return ex.exponent_tolerance(self.step_error, self.fit.log_range, self.fit.exponent_se)


def _force_constant_and_mass(ds: xr.Dataset) -> tuple[float, float]:
    """(P, m) of the runs of a sweep, from the per-member scene JSON the stages store
    (``run_scene_json``), else the paper's values (PAPER_P, 1); all members must agree."""
    if "run_scene_json" not in ds:
        return PAPER_P, 1.0
    scenes = [json.loads(str(s)) for s in np.atleast_1d(ds["run_scene_json"].values)]
    values = {(float(s["law"]["P"]), float(s["chain"]["mass"])) for s in scenes}
    if len(values) != 1:
        raise ValueError(f"the v0 sweeps must share P and m, found {sorted(values)}")
    return values.pop()


TWO_LABELS = ("21", "22")
"""The solitons of two strikers whose exponents are fitted (first and second generated)."""
_VELOCITY_STEP = ("two_velocity", "two_velocity_halved")
TWO_SWEEPS = (
    ("two_velocity", "v0", "v0_two", "speed_two_v0", 0.2, "", _VELOCITY_STEP),
    ("two_stiffness", "P", "P_two", "speed_two_P", 0.4, "", _VELOCITY_STEP),
    (
        "two_paper_setting",
        "v0",
        "v0_two_paper",
        "speed_two_paper",
        0.2,
        "_gear4",
        ("two_paper_setting", "two_paper_setting_halved"),
    ),
)
"""Two-striker sweeps: (group, swept variable, its dim, speed variable, the one-striker law's
exponent, label suffix, (main, half-step) groups of its step error); the P sweep takes the step
error of the v0 = 1 run, as the one-striker P sweep does."""


def _two_step_errors(raws: dict[str, xr.Dataset], main: str, halved: str) -> np.ndarray:
    """Per soliton (21, 22): the largest step error 2 |c(dt)/c(dt/2) - 1| over the members of
    ``main`` rerun at half the step in ``halved`` (matched on v0)."""
    c, _ = ex.primary_member_speeds(raws[main], 2)
    c_h, _ = ex.primary_member_speeds(raws[halved], 2)
    pairs = sw.match_members(raws[main], raws[halved], ("v0",))
    return np.array([max(ex.step_error(c[m, q], c_h[h, q]) for m, h in pairs) for q in range(2)])


def two_striker_fits(raws: dict[str, xr.Dataset]) -> tuple[dict[str, tuple], dict[str, tuple], list[Row]]:
    """The exponents of both solitons of two touching strikers (``TWO_SWEEPS``): (coordinates,
    speed variables (two_soliton, swept dim), one :class:`Row` per sweep and soliton labelled
    ``<variable>_n1.5[_gear4]_<soliton>``).  A sweep absent from the scenario file gives an
    empty dim and no rows."""
    coords: dict[str, tuple] = {"two_soliton": ("two_soliton", list(TWO_LABELS))}
    data: dict[str, tuple] = {}
    rows: list[Row] = []
    for group, var, dim, name, law, suffix, step in TWO_SWEEPS:
        if group not in raws:
            coords[dim], data[name] = (dim, np.zeros(0)), (("two_soliton", dim), np.zeros((2, 0)))
            continue
        c, _ = ex.primary_member_speeds(raws[group], 2)
        x = sw.coordinate(raws[group], var)
        eps = _two_step_errors(raws, *step)
        method = sw.method_label(raws[group])
        rows += [
            Row(
                f"{var}_n1.5{suffix}_{label}",
                var,
                1.5,
                method,
                law,
                ex.fit_power_law(x, c[:, q]),
                float(eps[q]),
            )
            for q, label in enumerate(TWO_LABELS)
        ]
        coords[dim], data[name] = (dim, x), (("two_soliton", dim), c.T)
    return coords, data, rows


def fit_columns(rows: list[Row]) -> dict[str, list]:
    """The per-fit variables of fitted laws ``rows``, one list per variable name of dim ``fit``."""
    return {
        "exponent": [r.fit.exponent for r in rows],
        "exponent_se": [r.fit.exponent_se for r in rows],
        "exponent_expected": [r.expected for r in rows],
        "exponent_tolerance": [r.tolerance for r in rows],
        "fit_step_error": [r.step_error for r in rows],
        "fit_log_range": [r.fit.log_range for r in rows],
        "fit_prefactor": [r.fit.prefactor for r in rows],
        "fit_points": [r.fit.points for r in rows],
        "fit_n": [r.n for r in rows],
        "fit_variable": [r.variable for r in rows],
        "fit_method": [r.method for r in rows],
    }


def analyse(raws: dict[str, xr.Dataset]) -> xr.Dataset:
    """Speeds of every run and the fitted laws (see the module docstring).

    Dims: ``n`` (force exponent of the v0 sweeps), ``v0``, ``P``, ``mass``, ``v0_paper`` and
    ``fit`` (one row per fitted law).  Speeds in grain diameters per time unit; exponents and
    their standard errors, expected values, tolerances and step errors are per ``fit`` row.
    """
    vel = sw.stack([raws[g] for g in VELOCITY_GROUPS if g in raws])
    vel_h = raws["velocity_halved"]
    c_vel, se_vel = ex.member_speeds(vel)
    n_vals = np.unique(sw.coordinate(vel, "n"))
    v_vals = np.unique(sw.coordinate(vel, "v0"))
    speed = np.full((n_vals.size, v_vals.size), np.nan)
    speed_se = np.full_like(speed, np.nan)
    for m in range(vel.sizes["member"]):
        i = int(np.searchsorted(n_vals, float(vel["n"].values[m])))
        k = int(np.searchsorted(v_vals, float(vel["v0"].values[m])))
        speed[i, k], speed_se[i, k] = c_vel[m], se_vel[m]
    c_half, _ = ex.member_speeds(vel_h)
    eps_n = np.full(n_vals.size, np.nan)
    for m, h in sw.match_members(vel, vel_h, ("n", "v0")):
        eps_n[int(np.searchsorted(n_vals, float(vel["n"].values[m])))] = ex.step_error(c_vel[m], c_half[h])
    eps_hertz = float(eps_n[int(np.argmin(abs(n_vals - 1.5)))])

    rows: list[Row] = []
    for i, n in enumerate(n_vals):
        rows.append(
            Row(
                f"v0_n{n:g}",
                "v0",
                float(n),
                sw.method_label(vel),
                (n - 1) / (n + 1),
                ex.fit_power_law(v_vals, speed[i]),
                float(eps_n[i]),
            )
        )

    extra: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
    for group, dim, expected in (("stiffness", "P", 0.4), ("mass", "mass", -0.4)):
        ds = raws[group]
        c, se = ex.member_speeds(ds)
        x = sw.coordinate(ds, dim)
        extra[dim] = (x, c, se)
        rows.append(
            Row(f"{dim}_n1.5", dim, 1.5, sw.method_label(ds), expected, ex.fit_power_law(x, c), eps_hertz)
        )

    pap, pap_h = raws["paper_setting"], raws["paper_setting_halved"]
    c_pap, se_pap = ex.member_speeds(pap)
    c_pap_h, _ = ex.member_speeds(pap_h)
    eps_pap = max(ex.step_error(c_pap[m], c_pap_h[h]) for m, h in sw.match_members(pap, pap_h, ("v0",)))
    x_pap = sw.coordinate(pap, "v0")
    rows.append(
        Row("v0_n1.5_gear4", "v0", 1.5, "gear4 dt=1e-4 (paper)", 0.2, ex.fit_power_law(x_pap, c_pap), eps_pap)
    )

    fits = {r.label: r for r in rows}
    out = xr.Dataset(
        coords={
            "n": ("n", n_vals),
            "v0": ("v0", v_vals),
            "P": ("P", extra["P"][0]),
            "mass": ("mass", extra["mass"][0]),
            "v0_paper": ("v0_paper", x_pap),
            "fit": ("fit", [r.label for r in rows]),
        }
    )
    out["speed_v0"] = (("n", "v0"), speed)
    out["speed_v0_se"] = (("n", "v0"), speed_se)
    out["residual_v0"] = (
        ("n", "v0"),
        np.array([ex.power_law_residuals(v_vals, speed[i], rows[i].fit) for i in range(n_vals.size)]),
    )
    for dim, label in (("P", "P_n1.5"), ("mass", "mass_n1.5")):
        x, c, se = extra[dim]
        out[f"speed_{dim}"] = ((dim,), c)
        out[f"speed_{dim}_se"] = ((dim,), se)
        out[f"residual_{dim}"] = ((dim,), ex.power_law_residuals(x, c, fits[label].fit))
    out["speed_paper"] = (("v0_paper",), c_pap)
    out["speed_paper_se"] = (("v0_paper",), se_pap)
    out["residual_paper"] = (("v0_paper",), ex.power_law_residuals(x_pap, c_pap, fits["v0_n1.5_gear4"].fit))
    out["step_error_v0"] = (("n",), eps_n, {"method": sw.method_label(vel)})
    P, m = _force_constant_and_mass(vel)
    out["C0_prime"] = (
        ("n",),
        np.array([r.fit.prefactor for r in rows[: n_vals.size]]) / (P / m) ** (1.0 / (n_vals + 1.0)),
    )
    per_fit = fit_columns(rows)
    for name, values in per_fit.items():
        out[name] = (("fit",), np.asarray(values))

    two_coords, two_data, two_rows = two_striker_fits(raws)
    out = out.assign_coords(two_coords)
    for name, v in two_data.items():
        out[name] = v
    out = out.assign_coords(fit_two=("fit_two", [r.label for r in two_rows]))
    two_per_fit = {
        name.replace("exponent", "exponent_two").replace("fit_", "fit_two_"): values
        for name, values in fit_columns(two_rows).items()
        if name not in ("fit_prefactor", "fit_n", "fit_variable", "fit_method")
    }
    for name, values in two_per_fit.items():
        out[name] = (("fit_two",), np.asarray(values, dtype=float))
    out["fit_two_method"] = (("fit_two",), np.asarray([r.method for r in two_rows], dtype=str))

    drifts = [ds[v].values for ds in raws.values() for v in ("run_energy_rel_drift",) if v in ds]
    moms = [ds[v].values for ds in raws.values() for v in ("run_momentum_rel_drift",) if v in ds]
    out["energy_drift_max"] = ((), float(np.max(np.concatenate(drifts))) if drifts else np.nan)
    out["momentum_drift_max"] = ((), float(np.max(np.concatenate(moms))) if moms else np.nan)
    first, last = sw.peak_window(vel)
    out.attrs.update(
        {
            "fit_first_contact": first,
            "fit_last_contact": last,
            "speed_method": "OLS of first-peak arrival times t_j = t0 + j/c over the recorded contacts",
            "exponent_method": "OLS of ln c on ln x",
        }
    )
    return out


# ------------------------------------------------------------------------------ page


def numbers(ds: xr.Dataset) -> list[str]:
    """Every fitted law against the paper's, C0'(n) and the largest energy drift."""
    rows = []
    for f in ds["fit"].values:
        rows.append(
            [
                str(ds["fit_variable"].sel(fit=f).values),
                f"{value(ds, 'fit_n', fit=f):g}",
                str(ds["fit_method"].sel(fit=f).values),
                f"{fixed(value(ds, 'exponent', fit=f), 10)} ± {num(value(ds, 'exponent_se', fit=f), 1)}",
                fixed(value(ds, "exponent_expected", fit=f), 10),
                num(value(ds, "exponent_tolerance", fit=f), 2),
                str(int(value(ds, "fit_points", fit=f))),
            ]
        )
    c0 = ", ".join(f"n = {float(n):g}: {fixed(value(ds, 'C0_prime', n=n), 6)}" for n in ds["n"].values)
    return [
        *table(
            ["swept", "n", "method", "fitted exponent p of c ~ x^p", "the law's p", "tolerance", "runs"],
            rows,
            align="lrlrrrr",
        ),
        "",
        f"C0'(n) at v0 = 1 from the fitted laws: {c0}. Largest energy drift of all runs: "
        f"{num(value(ds, 'energy_drift_max'), 2)}.",
        *_two_striker_lines(ds),
    ]


def _two_striker_lines(ds: xr.Dataset) -> list[str]:
    """The exponents of both solitons of two touching strikers, one table row per fit."""
    if "fit_two" not in ds.coords or not ds.sizes.get("fit_two"):
        return []
    rows = [
        [
            str(f),
            str(ds["fit_two_method"].sel(fit_two=f).values),
            f"{fixed(value(ds, 'exponent_two', fit_two=f), 10)} ± {num(value(ds, 'exponent_two_se', fit_two=f), 1)}",
            fixed(value(ds, "exponent_two_expected", fit_two=f), 10),
            num(value(ds, "exponent_two_tolerance", fit_two=f), 2),
        ]
        for f in ds["fit_two"].values
    ]
    return [
        "",
        "Two touching strikers, both solitons (21 first generated, 22 second):",
        "",
        *table(["fit", "method", "fitted exponent", "the one-striker law", "tolerance"], rows, align="llrrr"),
    ]


# ------------------------------------------------------------------------------ claims


def exponent_measure(fit: str, table: str = "") -> Measure:
    """Measured exponent of fit row ``fit`` of the exponents dataset, with its fit standard
    error, the law's value and the tolerance derived in :mod:`pipeline.analysis.exponents`;
    ``table``: "" for the one-striker fits (dim ``fit``), "_two" for those of two strikers (dim
    ``fit_two``, variables ``exponent_two``, ``fit_two_points``, ...)."""

    def measure(ds: xr.Dataset) -> Measurement:
        dim, e = f"fit{table}", f"exponent{table}"
        if dim not in ds.coords or fit not in [str(f) for f in ds[dim].values]:
            raise KeyError(f"fit row {fit!r} missing from the exponents dataset")
        row = ds.sel({dim: fit})
        return Measurement(
            value=float(row[e]),
            uncertainty=float(row[f"{e}_se"]),
            unit="1",
            expected=float(row[f"{e}_expected"]),
            tolerance=float(row[f"{e}_tolerance"]),
            note=(
                f"{int(row[f'{dim}_points'])} runs over ln-range {float(row[f'{dim}_log_range']):.2f} "
                f"({row[f'{dim}_method'].values!s}); speed error of the step eps = "
                f"{float(row[f'{dim}_step_error']):.2e}"
            ),
        )

    return measure


EXPONENT_TOLERANCE = (
    "3·max(eps, 1e-13)/L + 3·SE, eps = 2|c(dt)/c(dt/2) − 1| the measured speed error of the "
    "sweep's step, L = ln(x_max/x_min). With the step a fixed fraction of A/v0 every member of the "
    "sweep is the same dimensionless run: the exponent matches to rounding and SE ~ 1e-16 says "
    "nothing about accuracy. The tolerance is the most a speed error of size eps could tilt the "
    "log-log line if it did not cancel, so the check fails for a wrong n (Δp ~ 0.1), a force not "
    "homogeneous in the overlap, or a step whose error varies across the sweep by more than eps."
)

_PAPER_METHOD_TOLERANCE = EXPONENT_TOLERANCE.replace(
    "With the step a fixed fraction",
    "(Here the step is absolute, so the method breaks the scaling and the fit carries the genuine "
    "numerical error; eps is measured at the fastest impact.) With the step a fixed fraction",
)

_EQ7 = (
    "we found that the generated solitary wave has the same power exponents with respect to the "
    "impact velocity and the material constant as the continuum theory predicted"
)
_EQ7_FORMULA = "c = C0(3/2)(P/m)^{1/2} A^{1/4} = C'0(3/2)(P/m)^{2/5} v0^{1/5}"
_EQ5_FORMULA = "c = C'0(n)(P/m)^{1/(n+1)} v0^{(n-1)/(n+1)}"

CLAIMS = [
    *(
        Claim(
            id=f"exponent-{name}-hertz",
            paper_words=f"{_EQ7} … {_EQ7_FORMULA} (7)",
            measure=exponent_measure(f"{row}_n1.5"),
            check=within_tolerance,
            tolerance_text=EXPONENT_TOLERANCE,
            where=f"Sec. III A; Eq. (7){where}",
            expected_text=law,
        )
        for name, row, where, law in (
            ("v0", "v0", "", "1/5"),
            ("P", "P", ", P swept at m = 1", "2/5"),
            ("m", "mass", ", m swept at P = 10", "-2/5"),
        )
    ),
    *(
        Claim(
            id=f"exponent-v0-n{n}",
            paper_words=f"If we express the amplitude A in terms of the impact velocity v0 … we get the impact velocity "
            f"dependence as {_EQ5_FORMULA} (5)",
            measure=exponent_measure(f"v0_n{n}"),
            check=within_tolerance,
            tolerance_text=EXPONENT_TOLERANCE,
            where=f"Sec. II; Eq. (5) at n = {n}",
            expected_text=frac,
        )
        for n, frac in (("2", "1/3"), ("2.5", "3/7"), ("3", "1/2"))
    ),
    Claim(
        id="exponent-v0-hertz-paper-method",
        paper_words=f"{_EQ7} … We applied the fourth-order Gear predictor-corrector algorithm … The infinitesimal "
        "integration time is set to 10^{-4}.",
        measure=exponent_measure("v0_n1.5_gear4"),
        check=within_tolerance,
        tolerance_text=_PAPER_METHOD_TOLERANCE,
        where="Sec. II and III A; Eq. (7), gear4 at dt = 1e-4",
        expected_text="1/5",
    ),
    *(
        Claim(
            id=f"exponent-{name}-{label}",
            paper_words="When two spheres collide, two solitons are generated … These two solitons have the same power "
            "dependence on the impact velocity and the material constants as in the case of one colliding "
            f"sphere. … {_EQ7_FORMULA} (7)",
            measure=exponent_measure(f"{row}_{label}", "_two"),
            check=within_tolerance,
            tolerance_text=EXPONENT_TOLERANCE if "gear4" not in row else _PAPER_METHOD_TOLERANCE,
            where=f"Sec. III A; Eq. (7), soliton {label} of two touching strikers{where}",
            expected_text=law,
        )
        for name, row, law, where in (
            ("v0-hertz", "v0_n1.5", "1/5", ""),
            ("P-hertz", "P_n1.5", "2/5", ", P swept at m = 1, v0 = 1"),
            ("v0-hertz-paper-method", "v0_n1.5_gear4", "1/5", ", gear4 at dt = 1e-4"),
        )
        for label in TWO_LABELS
    ),
]


# ------------------------------------------------------------------------------ drawing


FLOOR = 1e-17
"""Values below this are drawn at it (|exponent error| exactly 0 in double precision)."""

COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown", "tab:gray")


def _frac(x: float) -> str:
    """A short fraction for a law exponent (1/5, 2/5, -2/5, 3/7...)."""
    return str(Fraction(float(x)).limit_denominator(20))


def _row(derived: xr.Dataset, label: str) -> xr.Dataset:
    return derived.sel(fit=label)


def _slope_text(row: xr.Dataset) -> str:
    p, se, law = float(row.exponent), float(row.exponent_se), float(row.exponent_expected)
    return f"p = {p:.6f} (law {_frac(law)}), p - law = {p - law:.1e} ± {se:.0e}"


def _panel_v0(ax: plt.Axes, d: xr.Dataset) -> None:
    v0 = d.v0.values
    for i, n in enumerate(d.n.values):
        row = _row(d, f"v0_n{n:g}")
        run = v0[np.isfinite(d.speed_v0.sel(n=n).values)]
        fine = np.geomspace(run.min(), run.max(), 50)
        ax.plot(fine, float(row.fit_prefactor) * fine ** float(row.exponent), "-", color=COLOURS[i], lw=1)
        ax.plot(
            v0, d.speed_v0.sel(n=n), "o", color=COLOURS[i], ms=5, label=f"n = {_frac(n)}: {_slope_text(row)}"
        )
    paper = _row(d, "v0_n1.5_gear4")
    ax.plot(
        d.v0_paper,
        d.speed_paper,
        "s",
        mfc="none",
        mec="k",
        ms=9,
        label=f"n = 3/2, gear4 dt = 1e-4 (paper): {_slope_text(paper)}",
    )
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("impact velocity $v_0$ (grain diameters / time unit)")
    ax.set_ylabel("leading-soliton speed $c$ (grain diameters / time unit)")
    ax.set_title("(a)  $c \\propto v_0^{(n-1)/(n+1)}$   (P = 10, m = 1)", loc="left")
    ax.legend(fontsize=6.5, loc="lower right", title="fitted slope p of ln c vs ln $v_0$", title_fontsize=7)
    ax.grid(True, which="major", alpha=0.3)


def _panel_stiffness(ax: plt.Axes, d: xr.Dataset) -> None:
    p_row, m_row = _row(d, "P_n1.5"), _row(d, "mass_n1.5")
    x_p = d.P.values  # m = 1
    x_m = 10.0 / d.mass.values  # P = 10 (paper value of the mass sweep)
    allx = np.concatenate([x_p, x_m])
    fine = np.geomspace(allx.min(), allx.max(), 50)
    ax.plot(
        fine,
        float(p_row.fit_prefactor) * fine ** float(p_row.exponent),
        "-",
        color="k",
        lw=1,
        label="fit to the P sweep",
    )
    ax.plot(x_p, d.speed_P, "o", color=COLOURS[0], ms=6, label=f"P sweep (m = 1): {_slope_text(p_row)}")
    ax.plot(
        x_m,
        d.speed_mass,
        "D",
        mfc="none",
        mec=COLOURS[3],
        ms=8,
        label=f"m sweep (P = 10), c ~ m^p: {_slope_text(m_row)}",
    )
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("$P/m$ (paper units: m = 1, 2R = 1)")
    ax.set_ylabel("leading-soliton speed $c$ (grain diameters / time unit)")
    ax.set_title("(b)  $c \\propto (P/m)^{2/5}$   (n = 3/2, $v_0$ = 1)", loc="left")
    ax.legend(fontsize=6.5, loc="upper left")
    ax.grid(True, which="major", alpha=0.3)


def _panel_check(ax: plt.Axes, d: xr.Dataset) -> None:
    labels = [str(f) for f in d.fit.values]
    x = np.arange(len(labels))
    err = np.abs(d.exponent.values - d.exponent_expected.values)
    ax.semilogy(x, np.maximum(err, FLOOR), "o", color="k", ms=7, label="|p - law|")
    ax.semilogy(
        x,
        np.maximum(d.exponent_se.values, FLOOR),
        "x",
        color="tab:blue",
        ms=7,
        label="fit standard error of p",
    )
    ax.scatter(
        x,
        d.exponent_tolerance.values,
        marker="_",
        s=600,
        color="tab:red",
        lw=2,
        zorder=3,
        label="tolerance: 3 eps / ln(range) + 3 SE",
    )
    ax.axhline(
        float(d.exponent_expected.sel(fit="v0_n2") - d.exponent_expected.sel(fit="v0_n1.5")),
        color="tab:gray",
        ls="--",
        lw=1,
        label="exponent change of a wrong n (2 instead of 3/2)",
    )
    ax.axhline(2.2e-16, color="tab:gray", ls=":", lw=1, label="double-precision rounding (2.2e-16)")
    names = [
        f"{d.fit_variable.values[i]}, n={float(d.fit_n.values[i]):g}"
        + (" gear4" if "gear4" in labels[i] else "")
        for i in range(len(labels))
    ]
    ax.set_xticks(x, names, rotation=35, ha="right", fontsize=7)
    ax.set_ylim(FLOOR / 3, 3.0)
    ax.set_ylabel("exponent error (dimensionless)")
    ax.set_title("(c)  fitted exponent vs law", loc="left")
    ax.legend(fontsize=6.5, loc="upper center", bbox_to_anchor=(0.5, 0.9))
    ax.grid(True, which="major", axis="y", alpha=0.3)


def plot(derived: xr.Dataset, stem_path: Path) -> list[Path]:
    """Write ``<stem_path>.png`` and ``<stem_path>.pdf``; return their paths."""
    fig, axes = plt.subplots(1, 3, figsize=(17, 5.6), gridspec_kw={"width_ratios": [1.25, 1.05, 0.8]})
    _panel_v0(axes[0], derived)
    _panel_stiffness(axes[1], derived)
    _panel_check(axes[2], derived)
    fig.suptitle(
        "Speed exponents of the solitary wave, one striker (paper Eq. 5, 7): "
        "runs at a fixed fraction of A/$v_0$ are scale-invariant, so the slopes match to rounding",
        fontsize=10,
    )
    # fixed margins instead of tight_layout: a layout pass costs a full draw of the log axes
    fig.subplots_adjust(left=0.045, right=0.995, bottom=0.15, top=0.88, wspace=0.2)
    return save_figure(fig, stem_path, dpi=130)
