"""The exponents figure's derived dataset: the speeds of every run and the fitted laws.

The leading-soliton speed of every run, on dims ``n`` x ``v0``, ``P``,
``mass`` and ``v0_paper``, and one row per fitted law on dim ``fit`` (labels
``<swept variable>_n<exponent>[_method]``): the fitted exponent, its standard error, the law's
exponent and the tolerance of the check (see :mod:`pipeline.analysis.exponents` for why the fit
matches to rounding and how the tolerance is derived).

Units: speeds and v0 in grain diameters per time unit, P/m in the paper's units (m = 1, P = 10,
2R = 1); exponents are dimensionless.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from pipeline.analysis import exponents as ex
from pipeline.analysis import sweeps as sw
from pipeline.store.variables import Variable

VELOCITY_GROUPS = ("velocity", "velocity_other_n")
"""Groups of the scenario file holding v0 sweeps (dims ``n`` and ``v0``), analysed together."""

PAPER_P = 10.0
"""Force constant of the v0 sweeps when the raw data does not say (the paper's, from
figures/paper.yaml; m = 1), used to turn their speed at v0 = 1 into C0'(n)."""

_SPEED = "grain diameters per time unit"


def _per_fit(long_name: str, units: str | None = "1") -> Variable:
    return Variable(("fit",), units, long_name)


def _speeds(suffix: str, dims: tuple[str, ...], long_name: str) -> dict[str, Variable]:
    """A sweep's speeds, their fit standard errors and their departures from the fitted law."""
    name = f"speed_{suffix}"
    return {
        name: Variable(dims, _SPEED, long_name),
        f"{name}_se": Variable(dims, _SPEED, f"fit standard error of {name}"),
        f"residual_{suffix}": Variable(dims, "1", f"relative departure of {name} from its fitted power law"),
    }


VARIABLES = {
    **_speeds("v0", ("n", "v0"), "leading-soliton speed, v0 sweeps (bm4)"),
    **_speeds("P", ("P",), "leading-soliton speed, P sweep (n = 3/2, v0 = 1)"),
    **_speeds("mass", ("mass",), "leading-soliton speed, mass sweep (n = 3/2, v0 = 1)"),
    **_speeds("paper", ("v0_paper",), "leading-soliton speed, gear4 dt = 1e-4"),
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


def two_striker_fits(
    raws: dict[str, xr.Dataset],
) -> tuple[dict[str, tuple], dict[str, tuple], list[ex.FittedLaw]]:
    """The exponents of both solitons of two touching strikers (``TWO_SWEEPS``): (coordinates,
    speed variables (two_soliton, swept dim), one fitted law per sweep and soliton labelled
    ``<variable>_n1.5[_gear4]_<soliton>``).  A sweep absent from the scenario file gives an
    empty dim and no rows."""
    coords: dict[str, tuple] = {"two_soliton": ("two_soliton", list(TWO_LABELS))}
    data: dict[str, tuple] = {}
    rows: list[ex.FittedLaw] = []
    for group, var, dim, name, law, suffix, (main, halved) in TWO_SWEEPS:
        if group not in raws:
            coords[dim], data[name] = (dim, np.zeros(0)), (("two_soliton", dim), np.zeros((2, 0)))
            continue
        c, _ = ex.primary_member_speeds(raws[group], 2)
        x = sw.coordinate(raws[group], var)
        c_main, _ = ex.primary_member_speeds(raws[main], 2)
        c_half, _ = ex.primary_member_speeds(raws[halved], 2)
        pairs = sw.match_members(raws[main], raws[halved], ("v0",))
        method = sw.method_label(raws[group])
        rows += [
            ex.FittedLaw(
                f"{var}_n1.5{suffix}_{label}",
                var,
                1.5,
                method,
                law,
                ex.fit_power_law(x, c[:, q]),
                float(ex.largest_step_error(c_main[:, q], c_half[:, q], pairs)),
            )
            for q, label in enumerate(TWO_LABELS)
        ]
        coords[dim], data[name] = (dim, x), (("two_soliton", dim), c.T)
    return coords, data, rows


def analyse(raws: dict[str, xr.Dataset]) -> xr.Dataset:
    """Speeds of every run and the fitted laws (see the module docstring).

    Dims: ``n`` (force exponent of the v0 sweeps), ``v0``, ``P``, ``mass``, ``v0_paper`` and
    ``fit`` (one row per fitted law).  Speeds in grain diameters per time unit; exponents and
    their standard errors, expected values, tolerances and step errors are per ``fit`` row.
    """
    vel = sw.stack([raws[g] for g in VELOCITY_GROUPS if g in raws])
    vel_h = raws["velocity_halved"]
    c_vel, se_vel = ex.member_speeds(vel)
    (n_vals, v_vals), (speed, speed_se) = sw.on_grid(vel, ("n", "v0"), c_vel, se_vel)
    c_half, _ = ex.member_speeds(vel_h)
    eps_n = np.full(n_vals.size, np.nan)
    for m, h in sw.match_members(vel, vel_h, ("n", "v0")):
        eps_n[int(np.searchsorted(n_vals, float(vel["n"].values[m])))] = ex.step_error(c_vel[m], c_half[h])
    eps_hertz = float(eps_n[int(np.argmin(abs(n_vals - 1.5)))])
    method = sw.method_label(vel)
    rows = [
        ex.FittedLaw(
            f"v0_n{n:g}",
            "v0",
            float(n),
            method,
            (n - 1) / (n + 1),
            ex.fit_power_law(v_vals, speed[i]),
            float(eps_n[i]),
        )
        for i, n in enumerate(n_vals)
    ]
    one_d = {}  # suffix -> (dim, x, speeds, standard errors, fitted law)
    for group, dim, expected in (("stiffness", "P", 0.4), ("mass", "mass", -0.4)):
        c, se = ex.member_speeds(raws[group])
        x = sw.coordinate(raws[group], dim)
        law = ex.FittedLaw(
            f"{dim}_n1.5", dim, 1.5, sw.method_label(raws[group]), expected, ex.fit_power_law(x, c), eps_hertz
        )
        one_d[dim] = (dim, x, c, se, law)
    pap, pap_h = raws["paper_setting"], raws["paper_setting_halved"]
    c_pap, se_pap = ex.member_speeds(pap)
    c_pap_h, _ = ex.member_speeds(pap_h)
    eps_pap = ex.largest_step_error(c_pap, c_pap_h, sw.match_members(pap, pap_h, ("v0",)))
    x_pap = sw.coordinate(pap, "v0")
    fit_pap = ex.fit_power_law(x_pap, c_pap)
    one_d["paper"] = (
        "v0_paper",
        x_pap,
        c_pap,
        se_pap,
        ex.FittedLaw("v0_n1.5_gear4", "v0", 1.5, "gear4 dt=1e-4 (paper)", 0.2, fit_pap, eps_pap),
    )
    rows += [law for *_, law in one_d.values()]

    out = xr.Dataset(
        coords={
            "n": ("n", n_vals),
            "v0": ("v0", v_vals),
            "P": ("P", one_d["P"][1]),
            "mass": ("mass", one_d["mass"][1]),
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
    for suffix, (dim, x, c, se, law) in one_d.items():
        out[f"speed_{suffix}"] = ((dim,), c)
        out[f"speed_{suffix}_se"] = ((dim,), se)
        out[f"residual_{suffix}"] = ((dim,), ex.power_law_residuals(x, c, law.fit))
    out["step_error_v0"] = (("n",), eps_n, {"method": method})
    P, m = sw.force_constant_and_mass(vel) or (PAPER_P, 1.0)
    out["C0_prime"] = (
        ("n",),
        np.array([r.fit.prefactor for r in rows[: n_vals.size]]) / (P / m) ** (1.0 / (n_vals + 1.0)),
    )
    for name, values in ex.fit_columns(rows).items():
        out[name] = (("fit",), np.asarray(values))

    two_coords, two_data, two_rows = two_striker_fits(raws)
    out = out.assign_coords(two_coords).assign(two_data)
    out = out.assign_coords(fit_two=("fit_two", [r.label for r in two_rows]))
    for name, values in ex.fit_columns(two_rows).items():
        if name not in ("fit_prefactor", "fit_n", "fit_variable", "fit_method"):
            out[name.replace("exponent", "exponent_two").replace("fit_", "fit_two_")] = (
                ("fit_two",),
                np.asarray(values, dtype=float),
            )
    out["fit_two_method"] = (("fit_two",), np.asarray([r.method for r in two_rows], dtype=str))

    for name in ("energy", "momentum"):
        drifts = [ds[f"run_{name}_rel_drift"].values for ds in raws.values() if f"run_{name}_rel_drift" in ds]
        out[f"{name}_drift_max"] = ((), float(np.max(np.concatenate(drifts))) if drifts else np.nan)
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
