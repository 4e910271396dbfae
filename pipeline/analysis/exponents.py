"""The power laws of the solitary-wave speed (paper Eq. 5 and 7): raw sweeps -> fitted exponents.

    c = C0'(n) (P/m)^(1/(n+1)) v0^((n-1)/(n+1))          (Eq. 5; Hertz n = 3/2: Eq. 7)

Units and conventions are the project's (:mod:`pipeline.scenes.model`): m = 1, grain diameter 2R = 1,
speeds in grain diameters per time unit; contact j lies between grain j-1 and grain j, contact 0
is the impact point.

Speed of the leading soliton
----------------------------
For every run, the arrival time of the leading soliton at contact j is the time of the FIRST
recorded compression maximum at that contact (every peak above the scene's threshold is
recorded, Hermite-refined; the leading soliton is the first to arrive, its tail and any later
waves come after it).  The speed is the inverse slope of a least-squares line
``t_j = t0 + j / c`` over every contact the scene recorded peaks at: the scenario file chooses
that window (after the boundary transient), this module fits whatever it is given.
(:mod:`pipeline.analysis.solitons`, written concurrently, tracks every soliton; one striker needs only
the first arrival, so this small helper keeps this study independent of it.)

Exponents
---------
``ln c = a + p ln x`` by ordinary least squares over a sweep of x (v0, P or m); the standard
error of p is the usual ``sqrt(RSS / (N - 2) / Sxx)``.  It measures scatter about a straight
line, nothing else.

Why the fit agrees with the law to rounding, and what the tolerance is
-----------------------------------------------------------------------
The equations of motion have a scaling symmetry (u -> alpha u, t -> beta t with beta^(n+1) =
m alpha^(1-n) / P ...), and a step given as a fixed fraction of the natural time A/v0 (the
project's ``dt_natural``) respects it: every member of such a sweep is the SAME dimensionless
run, so ``c / x^p`` is the same number in every member up to floating-point rounding, the
fitted exponent matches ``(n-1)/(n+1)`` (or ``1/(n+1)``, ``-1/(n+1)``) to ~1e-15 and its fit
standard error is ~1e-16.  Neither number says how accurate a speed is: the numerical speed
error ``eps`` of the step (measured by halving it: ``eps = 2 |c(dt)/c(dt/2) - 1|``, a bound for
any convergence order >= 1) is the same in every member and cancels in the slope.

The check is made able to fail by allowing only what a step error could do if it did NOT cancel:
a relative error ``e(x)`` with ``0 <= |e| <= eps`` can tilt the least-squares line in
``ln x`` by at most ``3 eps / L``, ``L = ln(x_max / x_min)`` (the slope of a +-eps step
function about the mean of uniformly spaced points).  So

    tolerance = 3 max(eps, EPS_FLOOR) / L  +  3 SE

(``EPS_FLOOR`` is the rounding level of a speed measured from a few thousand steps).  What it
catches: a wrong exponent n in the force or in the law (off by ~0.1), a force that is not
homogeneous in the overlap (breaks the symmetry: the error is no longer the same in every
member), a step that is not a fraction of A/v0 whose error changes across the sweep by more
than eps, a peak threshold that is not relative to A (runs at small v0 lose their peaks -> NaN
speed -> fail).  The paper-setting sweep (gear4 at an absolute dt = 1e-4) breaks the symmetry
on purpose; its exponent carries the genuine numerical error and its eps is measured where
dt/(A/v0) is largest (the fastest impact).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np
import xarray as xr

from pipeline.analysis.solitons import fit_speed

EPS_FLOOR = 1e-13
"""Smallest relative speed error assumed: the rounding level of a speed fitted to arrival times
integrated over a few thousand steps (sqrt(steps) * 2.2e-16 ~ 1e-14, with margin)."""

SLOPE_BIAS_FACTOR = 3.0
"""Largest OLS slope (in ln x) of a relative error bounded by eps, in units of eps / L."""

SE_FACTOR = 3.0
"""Standard errors allowed on top of the step-error bound."""

PAPER_P = 10.0
"""Force constant of the v0 sweeps when the raw data does not say (the paper's, from
figures/paper.yaml; m = 1), used to turn their speed at v0 = 1 into C0'(n)."""


# ------------------------------------------------------------------------------- fits


@dataclass(frozen=True)
class LineFit:
    """``y = intercept + slope x`` by ordinary least squares, with standard errors and the RMS
    residual."""

    slope: float
    slope_se: float
    intercept: float
    intercept_se: float
    rms_residual: float
    points: int


def fit_line(x: np.ndarray, y: np.ndarray) -> LineFit:
    """OLS line through finite (x, y) pairs; standard errors from the residuals with N - 2
    degrees of freedom (NaN with fewer than 3 points)."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    n = x.size
    if n < 2:
        return LineFit(math.nan, math.nan, math.nan, math.nan, math.nan, n)
    xm, ym = x.mean(), y.mean()
    dx = x - xm
    sxx = float(dx @ dx)
    if sxx == 0.0:
        return LineFit(math.nan, math.nan, math.nan, math.nan, math.nan, n)
    slope = float(dx @ (y - ym)) / sxx
    intercept = float(ym - slope * xm)
    resid = y - (intercept + slope * x)
    rss = float(resid @ resid)
    if n > 2:
        s2 = rss / (n - 2)
        slope_se = math.sqrt(s2 / sxx)
        intercept_se = math.sqrt(s2 * (1.0 / n + xm * xm / sxx))
    else:
        slope_se = intercept_se = math.nan
    return LineFit(slope, slope_se, intercept, intercept_se, math.sqrt(rss / n), n)


@dataclass(frozen=True)
class PowerLawFit:
    """``y = prefactor * x**exponent`` fitted as a line in (ln x, ln y)."""

    exponent: float
    exponent_se: float
    prefactor: float  # y at x = 1
    log_range: float  # ln(x_max / x_min) of the points used
    points: int


def fit_power_law(x: np.ndarray, y: np.ndarray) -> PowerLawFit:
    """Power law through the positive, finite (x, y) pairs (OLS on logarithms)."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    ok = np.isfinite(x) & np.isfinite(y) & (x > 0) & (y > 0)
    lx, ly = np.log(x[ok]), np.log(y[ok])
    line = fit_line(lx, ly)
    span = float(lx.max() - lx.min()) if lx.size else math.nan
    return PowerLawFit(line.slope, line.slope_se, math.exp(line.intercept), span, line.points)


def exponent_tolerance(step_error: float, log_range: float, exponent_se: float) -> float:
    """Allowed |measured - expected| exponent (see the module docstring):
    ``3 max(eps, EPS_FLOOR) / L + 3 SE``."""
    eps = max(float(step_error), EPS_FLOOR) if math.isfinite(step_error) else math.inf
    return SLOPE_BIAS_FACTOR * eps / log_range + SE_FACTOR * exponent_se


def step_error(speed: float, speed_half_step: float) -> float:
    """Bound on the relative speed error at a step, from the same run at half the step:
    ``2 |c(dt) / c(dt/2) - 1|`` (exact bound for monotone convergence of any order >= 1)."""
    return 2.0 * abs(speed / speed_half_step - 1.0)


# ------------------------------------------------------------------------------- speeds


def leading_arrivals(peak_contact: np.ndarray, peak_time: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(contacts, times): every contact that has a recorded peak and the time of its FIRST peak
    (the leading soliton's arrival), contacts ascending.  NaN padding (ragged sweeps) is
    ignored."""
    pc = np.asarray(peak_contact, dtype=float)
    pt = np.asarray(peak_time, dtype=float)
    ok = np.isfinite(pc) & np.isfinite(pt)
    pc, pt = pc[ok].astype(np.int64), pt[ok]
    order = np.lexsort((pt, pc))  # by contact, then time
    pc, pt = pc[order], pt[order]
    first = np.r_[True, pc[1:] != pc[:-1]] if pc.size else np.zeros(0, bool)
    return pc[first], pt[first]


def member_speeds(ds: xr.Dataset) -> tuple[np.ndarray, np.ndarray]:
    """Leading-soliton speed and its fit standard error for every member of a combined sweep
    dataset (dims ``member`` x ``peak``); NaN where a member has fewer than 3 arrivals."""
    pc = np.atleast_2d(ds["peak_contact"].values)
    pt = np.atleast_2d(ds["peak_time"].values)
    c = np.full(pc.shape[0], np.nan)
    se = np.full(pc.shape[0], np.nan)
    for i in range(pc.shape[0]):
        j, t = leading_arrivals(pc[i], pt[i])
        if j.size >= 3:
            c[i], se[i] = fit_speed(j, t)
    return c, se


def _coord(ds: xr.Dataset, dim: str) -> np.ndarray:
    return np.asarray(ds[dim].values, dtype=float)


def _match(main: xr.Dataset, halved: xr.Dataset, dims: tuple[str, ...]) -> list[tuple[int, int]]:
    """(main member, halved member) pairs with equal sweep coordinates ``dims``."""
    pairs = []
    for h in range(halved.sizes["member"]):
        want = [float(halved[d].values[h]) for d in dims]
        hit = [
            m
            for m in range(main.sizes["member"])
            if all(np.isclose(float(main[d].values[m]), w, rtol=1e-12, atol=0) for d, w in zip(dims, want))
        ]
        if not hit:
            raise ValueError(
                f"no member of the main sweep has {dict(zip(dims, want))} (needed for the step check)"
            )
        pairs.append((hit[0], h))
    return pairs


# ------------------------------------------------------------------------------- analysis


@dataclass(frozen=True)
class Row:
    """One fitted law: ``c ~ variable^expected`` at exponent n with one method."""

    label: str
    variable: str
    n: float
    method: str
    expected: float
    fit: PowerLawFit
    step_error: float

    @property
    def tolerance(self) -> float:
        return exponent_tolerance(self.step_error, self.fit.log_range, self.fit.exponent_se)


def _label(n: float) -> str:
    return f"{n:g}"


def _residuals(x: np.ndarray, c: np.ndarray, fit: PowerLawFit) -> np.ndarray:
    """Relative departure of each speed from the fitted power law, c / (prefactor x^p) - 1."""
    return c / (fit.prefactor * x**fit.exponent) - 1.0


def analyse_exponents(raws: dict[str, xr.Dataset]) -> xr.Dataset:
    """Derived dataset of ``figures/exponents.yaml`` (see the module docstring).

    Dims: ``n`` (force exponent of the v0 sweeps), ``v0``, ``P``, ``mass``, ``v0_paper`` and
    ``fit`` (one row per fitted law).  Speeds in grain diameters per time unit; exponents and
    their standard errors, expected values, tolerances and step errors are per ``fit`` row.
    """
    vel = _stack([raws[g] for g in VELOCITY_GROUPS if g in raws])
    vel_h = raws["velocity_halved"]
    c_vel, se_vel = member_speeds(vel)
    n_vals = np.unique(_coord(vel, "n"))
    v_vals = np.unique(_coord(vel, "v0"))
    speed = np.full((n_vals.size, v_vals.size), np.nan)
    speed_se = np.full_like(speed, np.nan)
    for m in range(vel.sizes["member"]):
        i = int(np.searchsorted(n_vals, float(vel["n"].values[m])))
        k = int(np.searchsorted(v_vals, float(vel["v0"].values[m])))
        speed[i, k], speed_se[i, k] = c_vel[m], se_vel[m]
    c_half, _ = member_speeds(vel_h)
    eps_n = np.full(n_vals.size, np.nan)
    for m, h in _match(vel, vel_h, ("n", "v0")):
        eps_n[int(np.searchsorted(n_vals, float(vel["n"].values[m])))] = step_error(c_vel[m], c_half[h])
    eps_hertz = float(eps_n[int(np.argmin(abs(n_vals - 1.5)))])

    rows: list[Row] = []
    for i, n in enumerate(n_vals):
        rows.append(
            Row(
                f"v0_n{_label(n)}",
                "v0",
                float(n),
                method_label(vel),
                (n - 1) / (n + 1),
                fit_power_law(v_vals, speed[i]),
                float(eps_n[i]),
            )
        )

    extra: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
    for group, dim, expected in (("stiffness", "P", 0.4), ("mass", "mass", -0.4)):
        ds = raws[group]
        c, se = member_speeds(ds)
        x = _coord(ds, dim)
        extra[dim] = (x, c, se)
        rows.append(
            Row(f"{dim}_n1.5", dim, 1.5, method_label(ds), expected, fit_power_law(x, c), eps_hertz)
        )

    pap, pap_h = raws["paper_setting"], raws["paper_setting_halved"]
    c_pap, se_pap = member_speeds(pap)
    c_pap_h, _ = member_speeds(pap_h)
    eps_pap = max(step_error(c_pap[m], c_pap_h[h]) for m, h in _match(pap, pap_h, ("v0",)))
    x_pap = _coord(pap, "v0")
    rows.append(
        Row("v0_n1.5_gear4", "v0", 1.5, "gear4 dt=1e-4 (paper)", 0.2, fit_power_law(x_pap, c_pap), eps_pap)
    )

    fits = {r.label: r for r in rows}
    out = xr.Dataset(
        coords={
            "n": ("n", n_vals, {"units": "1", "long_name": "force exponent n of F = P overlap^n"}),
            "v0": ("v0", v_vals, {"units": "grain diameters per time unit", "long_name": "impact velocity"}),
            "P": (
                "P",
                extra["P"][0],
                {"units": "force per grain diameter^n", "long_name": "force constant P"},
            ),
            "mass": (
                "mass",
                extra["mass"][0],
                {"units": "mass units", "long_name": "grain and striker mass m"},
            ),
            "v0_paper": (
                "v0_paper",
                x_pap,
                {
                    "units": "grain diameters per time unit",
                    "long_name": "impact velocity (paper-setting sweep)",
                },
            ),
            "fit": (
                "fit",
                [r.label for r in rows],
                {"long_name": "fitted law: <swept variable>_n<exponent>[_method]"},
            ),
        }
    )
    spd = {"units": "grain diameters per time unit"}
    out["speed_v0"] = (("n", "v0"), speed, {**spd, "long_name": "leading-soliton speed, v0 sweeps (bm4)"})
    out["speed_v0_se"] = (("n", "v0"), speed_se, {**spd, "long_name": "fit standard error of speed_v0"})
    out["residual_v0"] = (
        ("n", "v0"),
        np.array([_residuals(v_vals, speed[i], rows[i].fit) for i in range(n_vals.size)]),
        {"units": "1", "long_name": "relative departure of speed_v0 from its fitted power law"},
    )
    for dim, label in (("P", "P_n1.5"), ("mass", "mass_n1.5")):
        x, c, se = extra[dim]
        out[f"speed_{dim}"] = (
            (dim,),
            c,
            {**spd, "long_name": f"leading-soliton speed, {dim} sweep (n = 3/2, v0 = 1)"},
        )
        out[f"speed_{dim}_se"] = ((dim,), se, {**spd, "long_name": f"fit standard error of speed_{dim}"})
        out[f"residual_{dim}"] = (
            (dim,),
            _residuals(x, c, fits[label].fit),
            {"units": "1", "long_name": f"relative departure of speed_{dim} from its fitted power law"},
        )
    out["speed_paper"] = (
        ("v0_paper",),
        c_pap,
        {**spd, "long_name": "leading-soliton speed, gear4 dt = 1e-4"},
    )
    out["speed_paper_se"] = (("v0_paper",), se_pap, {**spd, "long_name": "fit standard error of speed_paper"})
    out["residual_paper"] = (
        ("v0_paper",),
        _residuals(x_pap, c_pap, fits["v0_n1.5_gear4"].fit),
        {"units": "1", "long_name": "relative departure of speed_paper from its fitted power law"},
    )
    out["step_error_v0"] = (
        ("n",),
        eps_n,
        {"units": "1", "long_name": f"relative speed error of {method_label(vel)}: 2 |c(dt)/c(dt/2) - 1|"},
    )
    P, m = _force_constant_and_mass(vel)
    out["C0_prime"] = (
        ("n",),
        np.array([r.fit.prefactor for r in rows[: n_vals.size]]) / (P / m) ** (1.0 / (n_vals + 1.0)),
        {
            "units": "1",
            "long_name": "C0'(n) = c / ((P/m)^(1/(n+1)) v0^((n-1)/(n+1))), c at v0 = 1 from the fitted law",
        },
    )

    def per_fit(name: str, values: list, attrs: dict) -> None:
        out[name] = (("fit",), np.asarray(values), attrs)

    per_fit(
        "exponent",
        [r.fit.exponent for r in rows],
        {"units": "1", "long_name": "fitted exponent p of c ~ x^p"},
    )
    per_fit(
        "exponent_se",
        [r.fit.exponent_se for r in rows],
        {"units": "1", "long_name": "standard error of the fitted exponent (OLS in ln x, ln c)"},
    )
    per_fit(
        "exponent_expected",
        [r.expected for r in rows],
        {
            "units": "1",
            "long_name": "exponent of the paper's law: (n-1)/(n+1) for v0, 1/(n+1) for P, -1/(n+1) for m",
        },
    )
    per_fit(
        "exponent_tolerance",
        [r.tolerance for r in rows],
        {
            "units": "1",
            "long_name": "allowed |exponent - expected|: 3 max(step_error, 1e-13) / log_range + 3 exponent_se",
        },
    )
    per_fit(
        "fit_step_error",
        [r.step_error for r in rows],
        {"units": "1", "long_name": "relative speed error of the sweep's step, 2 |c(dt)/c(dt/2) - 1|"},
    )
    per_fit(
        "fit_log_range", [r.fit.log_range for r in rows], {"units": "1", "long_name": "ln(x_max / x_min)"}
    )
    per_fit(
        "fit_prefactor",
        [r.fit.prefactor for r in rows],
        {**spd, "long_name": "fitted speed at x = 1 (other parameters at their paper values)"},
    )
    per_fit("fit_points", [r.fit.points for r in rows], {"units": "1", "long_name": "runs in the fit"})
    per_fit("fit_n", [r.n for r in rows], {"units": "1", "long_name": "force exponent n"})
    per_fit("fit_variable", [r.variable for r in rows], {"long_name": "swept variable"})
    per_fit("fit_method", [r.method for r in rows], {"long_name": "integrator and step"})

    drifts = [ds[v].values for ds in raws.values() for v in ("run_energy_rel_drift",) if v in ds]
    moms = [ds[v].values for ds in raws.values() for v in ("run_momentum_rel_drift",) if v in ds]
    out["energy_drift_max"] = (
        (),
        float(np.max(np.concatenate(drifts))) if drifts else np.nan,
        {"units": "1", "long_name": "largest relative total-energy drift over every run of the figure"},
    )
    out["momentum_drift_max"] = (
        (),
        float(np.max(np.concatenate(moms))) if moms else np.nan,
        {"units": "1", "long_name": "largest relative momentum drift over every run of the figure"},
    )
    first, last = _window(vel)
    out.attrs.update(
        {
            "fit_first_contact": first,
            "fit_last_contact": last,
            "speed_method": "OLS of first-peak arrival times t_j = t0 + j/c over the recorded contacts",
            "exponent_method": "OLS of ln c on ln x",
        }
    )
    return out


VELOCITY_GROUPS = ("velocity", "velocity_other_n")
"""Groups of the scenario file holding v0 sweeps (dims ``n`` and ``v0``), analysed together."""


def _stack(parts: list[xr.Dataset]) -> xr.Dataset:
    """Sweep datasets of the same kind as one, members renumbered (ragged peaks NaN-padded)."""
    if len(parts) == 1:
        return parts[0]
    ds = xr.concat(parts, dim="member", join="outer", data_vars="all", coords="different", compat="equals")
    return ds.assign_coords(member=("member", np.arange(ds.sizes["member"])))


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


def _window(ds: xr.Dataset) -> tuple[int, int]:
    """First and last contact with a recorded peak (the fit window of the speeds)."""
    pc = np.asarray(ds["peak_contact"].values, dtype=float)
    pc = pc[np.isfinite(pc)]
    return int(pc.min()), int(pc.max())


ANALYSES = {"exponents": analyse_exponents}


def method_label(ds: xr.Dataset) -> str:
    """``"<integrator> dt=<dt_natural> A/v0"`` (or ``dt=<dt>``) of a combined sweep's runs."""
    scene = json.loads(str(np.atleast_1d(ds["run_scene_json"].values)[0]))
    method = scene["method"]
    if method.get("dt_natural") is not None:
        return f"{method['integrator']} dt={method['dt_natural']:g} A/v0"
    return f"{method['integrator']} dt={method['dt']:g}"
