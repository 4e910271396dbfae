"""The paper's claims, defined once as data, and their evaluation on the derived datasets.

A :class:`Claim` holds the paper's own words, the figure (scenario stem) it belongs to, a
``measure`` that reads the derived datasets and returns a :class:`Measurement` (value,
uncertainty, unit, and -- where the tolerance is derived from the data -- the expected value and
the tolerance), a ``check`` that turns the measurement into pass or fail, and the text that says
what the tolerance is and why.  The replication report (:mod:`pipeline.publish.report`) prints every
claim; ``paper_checks/`` asserts the same list, so the two cannot disagree.

A claim is *not evaluated* when the data it needs is missing: a scenario file not written yet, an
analysis not registered, a derived variable absent, or a measure still to be written (a claim
whose measure is ``pending(...)`` keeps the paper's words in the list until someone writes it;
none is pending at present).  "Not evaluated" counts as a failure of the report.

A claim whose words, read literally, our data does not bear out says so instead of bending the
reading: ``Claim.differs`` documents the disagreement and ``Claim.finding`` states, measures and
checks what we find instead.  Its status is then "differs" (the report prints "DIFFERS FROM PAPER
(documented)" with the explanation; not a failure of the report) as long as the finding holds,
"fail" when it does not, and "pass" -- with a note that the documentation is stale -- should the
paper's words come to hold.  At present: ``fig4-second-slows``.

Besides the paper's figures, ``single-c0-travelling-wave`` compares the one-striker C0' with an
independent reference the project computes by another method (the exact solitary wave of the
lattice, :mod:`pipeline.analysis.travelling_wave`, at the measured amplitude), within the run's measured
numerical errors.

The claims of Figs. 1-7 read the variables of ``pipeline.analysis.solitons`` and ``pipeline.analysis.spectra`` (their
names are in each measure); several of the paper's statements are qualitative ("about the eighth
contact", "much longer"), and each claim's ``tolerance_text`` says how it was read.  paper_checks/
can assert them with ``evaluate_claims(paths)`` or, one claim at a time, with ``evaluate_claim``.

Units: the project's (m = 1, P = 10, grain diameter 2R = 1; lengths in grain diameters, speeds
in grain diameters per time unit); contact j between grain j-1 and grain j, contact 0 = impact
point.

Adding a claim: append a ``Claim`` to :data:`CLAIMS` whose ``measure`` reads variables of the
derived dataset of its figure (``evidence["fig4"]["generation_contact"]``...) and
raises ``KeyError`` (or :class:`NotEvaluated`) when they are missing.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np
import xarray as xr

PAPER_FIGURES = tuple(f"fig{i}" for i in range(1, 8))
"""Scenario stems of the paper's seven figures."""

RUN_FIGURES = (*PAPER_FIGURES, "exponents")
"""The figures whose every run the conservation claims cover: the paper's seven and the exponent
study.  Method studies (work_precision, stiff_cases) run coarse steps on purpose and are left
out."""

Status = Literal["pass", "differs", "fail", "not evaluated"]
"""``differs``: the paper's words, read literally, fail on our data, and the claim documents the
disagreement (``Claim.differs``) together with what we find instead (``Claim.finding``), which
passes.  A documented disagreement is not a failure of the report; a failing claim without one
is, and so is a documented one whose own finding no longer holds."""


class NotEvaluated(Exception):
    """The data a claim needs is not there (or its measure is not written yet)."""


@dataclass(frozen=True)
class Measurement:
    """A measured value with its uncertainty (same unit).

    The numbers the check compares with travel with the measurement, since several of them come
    from the data (a tolerance derived from a measured step error, a margin of 3 sigma):
    ``expected`` +- ``tolerance`` for :func:`within_tolerance`, the inclusive interval
    [``lower``, ``upper``] (either may be None) for :func:`in_bounds`.  ``note`` says anything
    else worth reading (which run, which window, the other candidate reading)."""

    value: float
    uncertainty: float
    unit: str = "1"
    expected: float | None = None
    tolerance: float | None = None
    lower: float | None = None
    upper: float | None = None
    note: str = ""


class Evidence(Mapping[str, xr.Dataset]):
    """The derived datasets a claim may read, by scenario stem, and -- for claims about every
    run, such as conservation -- the raw datasets of a stem (``raws(stem)``: group -> combined
    raw dataset), loaded on first use."""

    def __init__(
        self,
        derived: Mapping[str, xr.Dataset],
        raw_loader: Callable[[str], dict[str, xr.Dataset]] | None = None,
    ) -> None:
        self._derived = dict(derived)
        self._raw_loader = raw_loader
        self._raws: dict[str, dict[str, xr.Dataset]] = {}

    def __getitem__(self, stem: str) -> xr.Dataset:
        return self._derived[stem]

    def __iter__(self) -> Iterator[str]:
        return iter(self._derived)

    def __len__(self) -> int:
        return len(self._derived)

    def raws(self, stem: str) -> dict[str, xr.Dataset]:
        if stem not in self._raws:
            if self._raw_loader is None:
                raise NotEvaluated(f"no raw datasets available for {stem}")
            self._raws[stem] = self._raw_loader(stem)
        return self._raws[stem]


Measure = Callable[[Evidence], Measurement]
Check = Callable[[Measurement], bool]


@dataclass(frozen=True)
class Finding:
    """What the project finds where it documents a disagreement with the paper: a statement in
    our words with its own measure and check, so that a claim that differs still asserts
    physics (and stops counting as a documented difference when the finding no longer holds)."""

    text: str
    measure: Measure
    check: Check
    tolerance_text: str


@dataclass(frozen=True)
class Claim:
    """One claim of the paper.  ``figure``: the scenario stem it belongs to (``"all"`` for
    claims about every run); ``needs``: the stems whose derived data ``measure`` reads
    (default: ``figure``); ``where``: section / equation.

    ``differs``: a known, documented disagreement with the paper -- why our data does not
    show what the paper's words say (the numbers of the run are in the measurement's note).
    When it is set and the check fails, the status is "differs" provided ``finding`` (what we
    find instead) passes; without ``differs`` a failed check is "fail"."""

    id: str
    figure: str
    paper_words: str
    measure: Measure
    check: Check
    tolerance_text: str
    where: str = ""
    expected_text: str = ""
    needs: tuple[str, ...] = ()
    differs: str = ""
    finding: Finding | None = None

    def stems(self) -> tuple[str, ...]:
        """The scenario stems whose derived data this claim reads."""
        return self.needs or (self.figure,)


@dataclass(frozen=True)
class ClaimResult:
    """``finding`` / ``finding_passed``: the measurement and outcome of ``claim.finding``
    (None when the claim has none or it was not evaluated)."""

    claim: Claim
    status: Status
    measurement: Measurement | None = None
    reason: str = ""
    finding: Measurement | None = None
    finding_passed: bool | None = None

    @property
    def passed(self) -> bool:
        """The paper's words hold on our data."""
        return self.status == "pass"

    @property
    def ok(self) -> bool:
        """Not a failure of the report: passed, or a documented disagreement whose finding holds."""
        return self.status in ("pass", "differs")


# ------------------------------------------------------------------------------ helpers


def within_tolerance(m: Measurement) -> bool:
    """Pass when ``|value - expected| <= tolerance`` (all three finite)."""
    if m.expected is None or m.tolerance is None:
        return False
    values = (m.value, m.expected, m.tolerance)
    return all(math.isfinite(v) for v in values) and abs(m.value - m.expected) <= m.tolerance


def in_bounds(m: Measurement) -> bool:
    """Pass when the finite value lies in [lower, upper] (a None bound is open; at least one
    bound must be given)."""
    if m.lower is None and m.upper is None:
        return False
    if not math.isfinite(m.value):
        return False
    return (m.lower is None or m.value >= m.lower) and (m.upper is None or m.value <= m.upper)


def pending(what: str) -> Measure:
    """The measure of a claim whose derived variables are not defined yet: always not
    evaluated, saying what it will read."""

    def measure(evidence: Evidence) -> Measurement:
        raise NotEvaluated(f"measure not written yet: {what}")

    measure.pending = what  # type: ignore[attr-defined]  # evaluate_claims loads no data for it
    return measure


def _scalar(ds: xr.Dataset, name: str) -> float:
    """A scalar derived variable (KeyError when absent, NotEvaluated when not a scalar)."""
    if name not in ds:
        raise KeyError(f"derived variable {name!r} is missing")
    if ds[name].size != 1:
        raise NotEvaluated(f"derived variable {name!r} has shape {ds[name].shape}, expected a scalar")
    return float(np.asarray(ds[name].values).reshape(-1)[0])


# ------------------------------------------------------------------------------ exponents


def exponent_measure(fit: str) -> Measure:
    """Measured exponent of fit row ``fit`` of the exponents dataset, with its fit standard
    error, the law's value and the tolerance derived in :mod:`pipeline.analysis.exponents`."""

    def measure(evidence: Evidence) -> Measurement:
        ds = evidence["exponents"]
        if "fit" not in ds.coords or fit not in [str(f) for f in ds["fit"].values]:
            raise KeyError(f"fit row {fit!r} missing from the exponents dataset")
        row = ds.sel(fit=fit)
        return Measurement(
            value=float(row["exponent"]),
            uncertainty=float(row["exponent_se"]),
            unit="1",
            expected=float(row["exponent_expected"]),
            tolerance=float(row["exponent_tolerance"]),
            note=(
                f"{int(row['fit_points'])} runs over ln-range {float(row['fit_log_range']):.2f} "
                f"({row['fit_method'].values!s}); speed error of the step eps = "
                f"{float(row['fit_step_error']):.2e}"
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

_EQ7 = (
    "we found that the generated solitary wave has the same power exponents with respect to the "
    "impact velocity and the material constant as the continuum theory predicted"
)
_EQ7_FORMULA = "c = C0(3/2)(P/m)^{1/2} A^{1/4} = C'0(3/2)(P/m)^{2/5} v0^{1/5}"
_EQ5_FORMULA = "c = C'0(n)(P/m)^{1/(n+1)} v0^{(n-1)/(n+1)}"


def _exponent_claims() -> list[Claim]:
    claims = [
        Claim(
            "exponent-v0-hertz",
            "exponents",
            f"{_EQ7} … {_EQ7_FORMULA} (7)",
            exponent_measure("v0_n1.5"),
            within_tolerance,
            EXPONENT_TOLERANCE,
            "Sec. III A; Eq. (7)",
            "1/5",
        ),
        Claim(
            "exponent-P-hertz",
            "exponents",
            f"{_EQ7} … {_EQ7_FORMULA} (7)",
            exponent_measure("P_n1.5"),
            within_tolerance,
            EXPONENT_TOLERANCE,
            "Sec. III A; Eq. (7), P swept at m = 1",
            "2/5",
        ),
        Claim(
            "exponent-m-hertz",
            "exponents",
            f"{_EQ7} … {_EQ7_FORMULA} (7)",
            exponent_measure("mass_n1.5"),
            within_tolerance,
            EXPONENT_TOLERANCE,
            "Sec. III A; Eq. (7), m swept at P = 10",
            "-2/5",
        ),
    ]
    for n, frac in (("2", "1/3"), ("2.5", "3/7"), ("3", "1/2")):
        claims.append(
            Claim(
                f"exponent-v0-n{n}",
                "exponents",
                f"If we express the amplitude A in terms of the impact velocity v0 … we get the impact velocity "
                f"dependence as {_EQ5_FORMULA} (5)",
                exponent_measure(f"v0_n{n}"),
                within_tolerance,
                EXPONENT_TOLERANCE,
                f"Sec. II; Eq. (5) at n = {n}",
                frac,
            )
        )
    claims.append(
        Claim(
            "exponent-v0-hertz-paper-method",
            "exponents",
            f"{_EQ7} … We applied the fourth-order Gear predictor-corrector algorithm … The infinitesimal "
            "integration time is set to 10^{-4}.",
            exponent_measure("v0_n1.5_gear4"),
            within_tolerance,
            EXPONENT_TOLERANCE.replace(
                "With the step a fixed fraction",
                "(Here the step is absolute, so the "
                "method breaks the scaling and the fit carries the genuine numerical "
                "error; eps is measured at the fastest impact.) With the step a fixed "
                "fraction",
            ),
            "Sec. II and III A; Eq. (7), gear4 at dt = 1e-4",
            "1/5",
        )
    )
    return claims


# ------------------------------------------------------------------------------ conservation


def _run_values(raw: xr.Dataset, name: str) -> np.ndarray:
    """Per-run values of a run attribute: the ``run_<name>`` variable of a combined sweep, or
    the attribute of a single run."""
    if f"run_{name}" in raw:
        return np.asarray(raw[f"run_{name}"].values, dtype=float).reshape(-1)
    if name in raw.attrs:
        return np.array([float(raw.attrs[name])])
    raise KeyError(f"raw dataset has neither run_{name} nor attribute {name}")


def conservation_measure(name: str, limit: float) -> Measure:
    """Largest relative drift ``name`` (energy_rel_drift, momentum_rel_drift) over every run of
    every figure the claim needs; passes at or below ``limit``."""

    def measure(evidence: Evidence) -> Measurement:
        worst, where, runs = 0.0, "", 0
        for stem in evidence:
            for group, raw in evidence.raws(stem).items():
                values = _run_values(raw, name)
                runs += values.size
                if not np.all(np.isfinite(values)):
                    return Measurement(
                        math.nan, math.nan, "1", upper=limit, note=f"non-finite drift in {stem}/{group}"
                    )
                if values.size and float(np.max(values)) >= worst:
                    worst, where = float(np.max(values)), f"{stem}/{group}"
        return Measurement(
            worst,
            0.0,
            "1",
            upper=limit,
            note=f"largest of {runs} runs in {len(evidence)} figures, in {where}",
        )

    return measure


ENERGY_DRIFT_LIMIT = 1e-6
MOMENTUM_DRIFT_LIMIT = 1e-9
_CONSERVATION = (
    "We checked the energy and momentum conservation in our numerical study. The total "
    "energy and momentum are conserved as expected."
)


def _conservation_claims() -> list[Claim]:
    return [
        Claim(
            "conservation-energy",
            "all",
            _CONSERVATION,
            conservation_measure("energy_rel_drift", ENERGY_DRIFT_LIMIT),
            in_bounds,
            f"largest relative total-energy drift of any run of Figs. 1-7 and the exponent study ≤ {ENERGY_DRIFT_LIMIT:g}: the "
            "project's energy tolerance (figures/paper.yaml), far below every effect the paper reports "
            "(the KE oscillation of Fig. 6 is ~1e-2 of the energy)",
            "Sec. III C",
            "conserved",
            RUN_FIGURES,
        ),
        Claim(
            "conservation-momentum",
            "all",
            _CONSERVATION,
            conservation_measure("momentum_rel_drift", MOMENTUM_DRIFT_LIMIT),
            in_bounds,
            f"largest relative momentum drift of any run ≤ {MOMENTUM_DRIFT_LIMIT:g}: pairwise forces "
            "conserve momentum exactly in every integrator used, so only rounding remains (~1e-16 per "
            "step over up to ~1e7 steps)",
            "Sec. III C",
            "conserved",
            RUN_FIGURES,
        ),
    ]


# ------------------------------------------------------------------------------ figures 1-7
# Variables of pipeline.analysis.solitons (Figs. 1-5) and pipeline.analysis.spectra (Figs. 6, 7).


def _var(ds: xr.Dataset, name: str) -> xr.DataArray:
    if name not in ds:
        raise KeyError(f"derived variable {name!r} is missing")
    return ds[name]


def _soliton(ds: xr.Dataset, label: str) -> xr.Dataset:
    labels = [str(x) for x in _var(ds, "soliton").values]
    if label not in labels:
        raise KeyError(f"soliton {label!r} missing (have {labels})")
    return ds.isel(soliton=labels.index(label))


def _at_gap(ds: xr.Dataset, gap: float) -> xr.Dataset:
    gaps = np.asarray(_var(ds, "gap").values, dtype=float)
    hit = np.flatnonzero(np.isclose(gaps, gap, atol=1e-9))
    if not hit.size:
        raise KeyError(f"no run with gap {gap} (have {gaps.tolist()})")
    return ds.isel(gap=int(hit[0]))


def exceeds_lower(m: Measurement) -> bool:
    """Pass when the finite value is strictly above ``lower`` (a margin that must be exceeded)."""
    return m.lower is not None and math.isfinite(m.value) and m.value > m.lower


def below_upper(m: Measurement) -> bool:
    """Pass when the finite value is strictly below ``upper`` (a limit that must not be reached)."""
    return m.upper is not None and math.isfinite(m.value) and m.value < m.upper


FIG1_SHARED_WINDOWS = 2
"""Fig. 1: the two primary tracks must share at least this many late fit windows (``fit_window``
attr, 10 contacts): enough for each soliton's speed fit and its settle term (late window and the
adjacent earlier one), so both tracks carry a C0'."""


def two_solitons_measure(evidence: Evidence) -> Measurement:
    """Fig. 1: two distinct primary tracks (21, 22) whose delay grows from contact to contact.

    Value: the smallest increase of the delay t22 - t21 from one shared contact to the next (time
    units; positive at every step means 22 is slower than 21 all along: the two have different
    speeds).  Lower bound: 4 x the peak-time resolution (a delay step involves four peak times).
    The peak-time resolution is bounded by the run's step ``dt``: a maximum is recorded in the step
    where the compression rate changes sign, so its time is off by less than dt (the Hermite
    refinement makes it far smaller, ~1e-4 dt, tests/test_engine.py).  The value is NaN -- the claim
    fails -- when the tracks share fewer than ``FIG1_SHARED_WINDOWS`` x ``fit_window`` contacts or
    when the delay is ever within dt of zero (the tracks would not be distinct)."""
    ds = evidence["fig1"]
    t21 = np.asarray(_soliton(ds, "21")["arrival_time"].values, dtype=float)
    t22 = np.asarray(_soliton(ds, "22")["arrival_time"].values, dtype=float)
    if "dt" not in ds.attrs or "fit_window" not in ds.attrs:
        raise KeyError("fig1 derived attrs dt / fit_window are missing")
    dt, window = float(ds.attrs["dt"]), int(ds.attrs["fit_window"])
    need = FIG1_SHARED_WINDOWS * window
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
    c0p = np.asarray(_var(ds, "c0_prime").values, dtype=float)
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


def _fig2_table(ds: xr.Dataset) -> tuple[np.ndarray, np.ndarray, list[int]]:
    """(C0'(k, q), its uncertainty, the k of each row), rows sorted by k; the k must be 1, 2, ...
    consecutively (the paper's Fig. 2 has k = 1..10)."""
    c = np.asarray(_var(ds, "c0_prime").values, dtype=float)
    u = np.asarray(_var(ds, "c0_prime_uncertainty").values, dtype=float)
    ks = [int(k) for k in np.asarray(ds["strikers"].values)]
    order = np.argsort(ks)
    ks = [ks[i] for i in order]
    if ks != list(range(1, len(ks) + 1)) or len(ks) < 10:
        raise NotEvaluated(f"Fig. 2 needs k = 1..10 strikers (have {ks})")
    return c[order], u[order], ks


def _least_significant(d: np.ndarray, s: np.ndarray, labels: list[str], what: str) -> Measurement:
    """Measurement of the smallest margin d / s (in sigma) over pairs; lower bound 3 sigma.  A NaN
    difference (a soliton not found) makes the value NaN: the claim fails, never skips it."""
    z = d / s
    if not np.all(np.isfinite(z)):
        bad = [lab for lab, zz in zip(labels, z) if not np.isfinite(zz)]
        return Measurement(math.nan, math.nan, "σ", lower=3.0, note=f"{what}: undefined for {', '.join(bad)}")
    i = int(np.argmin(z))
    return Measurement(
        float(z[i]),
        0.0,
        "σ",
        lower=3.0,
        note=f"{d.size} {what}; least significant {labels[i]}: difference {float(d[i]):.4g} = "
        f"{float(z[i]):.3g} σ (σ = {float(s[i]):.2g}); smallest difference {float(np.min(d)):.4g}",
    )


def _hierarchy_pairs(ds: xr.Dataset) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """C0'(k, q) - C0'(k, q+1) and its uncertainty for every k >= 2 and q = 1..k-1 (with labels)."""
    c, u, ks = _fig2_table(ds)
    diffs, sig, labels = [], [], []
    for i, k in enumerate(ks):
        for q in range(k - 1):
            diffs.append(c[i, q] - c[i, q + 1])
            sig.append(math.hypot(u[i, q], u[i, q + 1]))
            labels.append(f"{k}{q + 1}-{k}{q + 2}")
    return np.array(diffs), np.array(sig), labels


def hierarchy_measure(evidence: Evidence) -> Measurement:
    """Fig. 2: for every k = 2..10, C0'(k, q) strictly decreases with q = 1..k: the smallest
    margin, in sigma of the pair's difference, of C0'(k, q) - C0'(k, q+1) over all 45 pairs
    (lower bound 3 sigma)."""
    d, s, labels = _hierarchy_pairs(evidence["fig2"])
    return _least_significant(d, s, labels, "consecutive pairs (k, q), (k, q+1), k = 2..10")


def leading_grows_measure(evidence: Evidence) -> Measurement:
    """Fig. 2: the leading coefficient C0'(k, 1) strictly increases with k = 1..10: the smallest
    margin, in sigma of the step's difference, of C0'(k+1, 1) - C0'(k, 1) over k = 1..9 (lower
    bound 3 sigma)."""
    c, u, ks = _fig2_table(evidence["fig2"])
    d = np.diff(c[:, 0])
    s = np.hypot(u[1:, 0], u[:-1, 0])
    m = _least_significant(d, s, [f"{k}1-{k + 1}1" for k in ks[:-1]], "steps k -> k+1")
    return dataclasses.replace(m, note=m.note + "; C0'(k,1), k = 1..10: " + ", ".join(f"{x:.5f}" for x in c[:, 0]))


def settled_measure(evidence: Evidence) -> Measurement:
    """Fig. 2: the speeds have settled: the largest |settle| / (C0' gap to the neighbouring level)
    over every soliton (derived attr ``max_settle_to_gap``), below ``settle_to_gap_limit``."""
    ds = evidence["fig2"]
    for name in ("max_settle_to_gap", "settle_to_gap_limit", "max_abs_settle"):
        if name not in ds.attrs:
            raise KeyError(f"fig2 derived attr {name!r} is missing")
    ratio = _var(ds, "settle_to_gap")
    worst = np.unravel_index(int(np.nanargmax(ratio.values)), ratio.shape)
    k, q = int(ds["strikers"].values[worst[0]]), int(ds["generation"].values[worst[1]])
    return Measurement(
        float(ds.attrs["max_settle_to_gap"]),
        0.0,
        "1",
        upper=float(ds.attrs["settle_to_gap_limit"]),
        note=f"worst soliton ({k},{q}); largest |settle| {float(ds.attrs['max_abs_settle']):.2g} in C0'; "
        f"windows of {ds.attrs.get('fit_window', '?')} contacts on {int(np.max(ds['grains'].values))} grains",
    )


def k_dependence_measure(evidence: Evidence) -> Measurement:
    """Fig. 2: the smallest |C0'(k, 1) - C0'(1, 1)| over k >= 2 (lower bound: 3 sigma)."""
    ds = evidence["fig2"]
    c = np.asarray(_var(ds, "c0_prime").values, dtype=float)
    u = np.asarray(_var(ds, "c0_prime_uncertainty").values, dtype=float)
    ks = list(np.asarray(ds["strikers"].values))
    if 1 not in ks or len(ks) < 2:
        raise NotEvaluated("needs the one-striker run and at least one more")
    i1 = ks.index(1)
    d = np.array([abs(c[i, 0] - c[i1, 0]) for i in range(len(ks)) if i != i1])
    s = np.array([math.hypot(u[i, 0], u[i1, 0]) for i in range(len(ks)) if i != i1])
    if not np.all(np.isfinite(d / s)):
        return Measurement(math.nan, math.nan, "1", lower=0.0, note="a leading C0' or its uncertainty is undefined")
    j = int(np.argmin(d / s))
    return Measurement(
        float(d[j]),
        float(s[j]),
        "1",
        lower=3.0 * float(s[j]),
        note=f"C0'(1,1) = {c[i1, 0]:.5f}; C0'(k,1) for k = 2..: "
        + ", ".join(f"{c[i, 0]:.4f}" for i in range(len(ks)) if i != i1),
    )


def single_transient_measure(evidence: Evidence) -> Measurement:
    """Fig. 3: the contact from which the speed of soliton 11 stays within the analysis's
    settle tolerance of its asymptotic value."""
    ds = evidence["fig3"]
    j = int(_soliton(ds, "11")["settled_contact"])
    tol = ds.attrs.get("settle_tolerance", "?")
    return Measurement(
        float(j),
        0.5,
        "contacts",
        expected=5.5,
        tolerance=1.5,
        note=f"settle tolerance {tol} (relative speed); integer contact, ±0.5",
    )


def multi_transient_measure(evidence: Evidence) -> Measurement:
    """Fig. 3: transient length of the two-striker solitons (the shorter of 21, 22) over that of
    soliton 11."""
    ds = evidence["fig3"]
    j11 = int(_soliton(ds, "11")["settled_contact"])
    j21 = int(_soliton(ds, "21")["settled_contact"])
    j22 = int(_soliton(ds, "22")["settled_contact"])
    if min(j11, j21, j22) <= 0:
        raise NotEvaluated(f"a settled contact is undefined (11: {j11}, 21: {j21}, 22: {j22})")
    ratio = min(j21, j22) / j11
    return Measurement(
        ratio,
        0.5 * ratio * math.hypot(1 / j11, 1 / min(j21, j22)),
        "1",
        lower=2.0,
        note=f"settled contacts: 11 at {j11}, 21 at {j21}, 22 at {j22}",
    )


def _local_speed_noise(ds: xr.Dataset) -> float:
    """Scatter of the local speed of the settled single soliton 11 (grain diameters / time)."""
    s11 = _soliton(ds, "11")
    v = np.asarray(s11["speed"].values, dtype=float)
    j = int(s11["settled_contact"])
    late = v[j + 10 :]
    late = late[np.isfinite(late)]
    return float(np.std(np.diff(late)) / math.sqrt(2)) if late.size > 4 else math.nan


def multi_trend_measure(evidence: Evidence) -> Measurement:
    """Fig. 3: after the single-soliton transient (contact j0 where 11 has settled), soliton 21
    speeds up to its asymptotic speed and soliton 22 slows down to it: the smaller of the two
    relative changes (21: (c_inf - min c)/c_inf, 22: (max c - c_inf)/c_inf over contacts >= j0)."""
    ds = evidence["fig3"]
    j0 = int(_soliton(ds, "11")["settled_contact"])
    out = {}
    for label, sign in (("21", +1), ("22", -1)):
        s = _soliton(ds, label)
        v = np.asarray(s["speed"].values, dtype=float)[j0:]
        c_inf = float(s["asymptotic_speed"])
        ext = np.nanmin(v) if sign > 0 else np.nanmax(v)
        out[label] = sign * (c_inf - ext) / c_inf
    noise = _local_speed_noise(ds) / float(_soliton(ds, "11")["asymptotic_speed"])
    value = min(out.values())
    return Measurement(
        value,
        noise,
        "1",
        lower=10.0 * noise,
        note=f"from contact {j0}: 21 speeds up by {out['21']:.3g}, 22 slows down by {out['22']:.3g} "
        "(relative); uncertainty: scatter of the local speed of the settled soliton 11",
    )


def secondary_generation_measure(evidence: Evidence) -> Measurement:
    ds = _at_gap(evidence["fig4"], 0.0)
    g = float(_var(ds, "generation_contact"))
    return Measurement(
        g,
        0.5,
        "contacts",
        expected=8.0,
        tolerance=1.5,
        note=f"first resolved as a separate maximum at contact {int(ds['first_resolved_contact'])}",
    )


def secondary_detachment_measure(evidence: Evidence) -> Measurement:
    ds = _at_gap(evidence["fig4"], 0.0)
    d = float(_var(ds, "detachment_contact"))
    frac = evidence["fig4"].attrs.get("detach_fraction", "?")
    return Measurement(
        d,
        0.5,
        "contacts",
        expected=22.0,
        tolerance=1.5,
        note=f"trough/secondary-peak ratio below {frac}; first whole contact "
        f"{int(ds['detachment_first_contact'])}",
    )


SPEED_MAX_RESOLUTION = 1.0
"""Resolution (contacts) of ``speed_max_contact``: an integer contact, the argmax of the
central-difference speed 2 / (t_{j+1} - t_{j-1}), which spans contacts j-1..j+1.  Measured on Fig.
4(b) (touching strikers): 10 with bm4 at 0.02 and 0.01 A/v0, with gear4 at dt = 1e-4 and with a peak
threshold 1e-3 instead of 1e-4 (no change at all); 9.5 from forward differences 1 / (t_{j+1} - t_j),
10 from a 5-contact line fit, 9.78 from a parabola through the three central speeds at the top (the
top is flat: speeds at 9, 10, 11 within 4e-4 relative).  Every estimate lies within ±1 contact."""

GENERATION_FIT_SPREAD = 0.1
"""How far (contacts) ``generation_contact`` of Fig. 4(b) moves with the length of its line fits:
8.476, 8.441, 8.407 (the analysis's 5 peaks), 8.373, 8.340, 8.310 for 3..8 peaks; the largest move
from 8.407 is 0.10.  It does not move with the integrator or the step (same four settings as
``SPEED_MAX_RESOLUTION``: 8.4067 with all)."""


def _second_slows_numbers(evidence: Evidence) -> dict[str, float]:
    """Fig. 4(b), touching strikers: contact of the speed maximum of soliton 22 (``jmax``), the
    secondary's generation contact (``gen``), first resolved contact (``first``), detachment contact
    (``det``) and its range over the reported trough fractions (``det_lo``, ``det_hi``), and the
    contact where 22 has settled (``settled``)."""
    ds = _at_gap(evidence["fig4"], 0.0)
    prim = [str(x) for x in _var(ds, "primary").values]
    i22 = prim.index("22")
    jmax = float(np.asarray(_var(ds, "speed_max_contact").values)[i22])
    if jmax < 0:
        raise NotEvaluated("soliton 22 has no speed maximum (no overshoot)")
    by_frac = np.asarray(_var(ds, "detachment_contact_by_fraction").values, dtype=float)
    return {
        "jmax": jmax,
        "gen": float(_var(ds, "generation_contact")),
        "first": float(_var(ds, "first_resolved_contact")),
        "det": float(_var(ds, "detachment_contact")),
        "det_lo": float(np.nanmin(by_frac)),
        "det_hi": float(np.nanmax(by_frac)),
        "settled": float(np.asarray(_var(ds, "settled_contact").values)[i22]),
    }


def _gapped_note(evidence: Evidence) -> str:
    """What the gapped run (Delta x12 = 0.3) shows, where present: the speed maximum of 22 against
    the secondary's generation contact."""
    try:
        g = _at_gap(evidence["fig4"], 0.3)
        prim = [str(x) for x in _var(g, "primary").values]
        jm = int(np.asarray(_var(g, "speed_max_contact").values)[prim.index("22")])
        gen = float(_var(g, "generation_contact"))
    except KeyError:
        return ""
    return (f"; at Δx12 = 0.3 soliton 22 is fastest at contact {jm} while the secondary branches off at "
            f"{gen:.2f}: there the speed maximum does not follow the generation point, so we assert the "
            "link for the touching case only")


def _second_slows_note(n: dict[str, float]) -> str:
    return (
        f"soliton 22 is fastest at contact {n['jmax']:.0f}, {n['jmax'] - n['gen']:+.1f} contacts from the "
        f"secondary's generation ({n['gen']:.2f}; first resolved as a separate maximum at contact "
        f"{n['first']:.0f}); it slows from there and has settled (speed within the settle tolerance of its "
        f"asymptotic value) from contact {n['settled']:.0f}, where the secondary detaches ({n['det']:.2f}; "
        f"{n['det_lo']:.2f}-{n['det_hi']:.2f} over the trough fractions); the speed maximum is "
        f"{abs(n['jmax'] - n['det']):.1f} contacts from the detachment"
    )


def second_slows_measure(evidence: Evidence) -> Measurement:
    """Fig. 4(b), the paper read literally: "this" is the point named just before, the
    detachment of the secondary (~22nd contact).  Value: the contact of the speed maximum of
    soliton 22 (where it starts to slow down); expected: the detachment contact; tolerance: the
    resolution of the speed maximum plus the largest move of the detachment contact over the
    reported trough fractions (0.5 .. 0.05) -- read as generously to the paper as the data allows."""
    n = _second_slows_numbers(evidence)
    spread = max(abs(n["det_lo"] - n["det"]), abs(n["det_hi"] - n["det"]))
    return Measurement(n["jmax"], SPEED_MAX_RESOLUTION, "contacts", expected=n["det"],
                       tolerance=SPEED_MAX_RESOLUTION + spread, note=_second_slows_note(n))


def second_slows_finding_measure(evidence: Evidence) -> Measurement:
    """What we find instead (post hoc): the speed maximum of soliton 22 lies where the secondary
    soliton is born, between the branch point of its track (``generation_contact``) and the first
    contact where it is a separate maximum (``first_resolved_contact``), each end widened by the
    resolution of the speed maximum and the lower end by the fit-length spread of the generation
    contact."""
    n = _second_slows_numbers(evidence)
    return Measurement(
        n["jmax"],
        SPEED_MAX_RESOLUTION,
        "contacts",
        lower=n["gen"] - GENERATION_FIT_SPREAD - SPEED_MAX_RESOLUTION,
        upper=n["first"] + SPEED_MAX_RESOLUTION,
        note=_second_slows_note(n) + _gapped_note(evidence),
    )


SECOND_SLOWS_DIFFERS = (
    "Read literally, 'this' is the detachment point (~22nd contact) just named, and the paper says "
    "soliton 22 starts to slow down there. Ours does not: it is fastest next to the secondary's "
    "generation point, slows from there, and has settled by the contact where the secondary detaches "
    "(the detachment marks where the slowing ends, not where it starts); the contacts of this run are "
    "in the note. The generation point is not a reading we substitute for the paper's: it is our own "
    "finding, stated post hoc and asserted separately."
)


def weaker_secondary_measure(evidence: Evidence) -> Measurement:
    """Fig. 4(d): secondary amplitude (relative to the 2nd primary) at gap 0.3 over that at gap 0;
    "much smaller" = at most 1/2, "still noticeable" = resolved as a separate maximum."""
    ds = evidence["fig4"]
    a0 = float(_var(_at_gap(ds, 0.0), "secondary_amplitude_ratio"))
    g3 = _at_gap(ds, 0.3)
    a3 = float(_var(g3, "secondary_amplitude_ratio"))
    resolved = int(g3["first_resolved_contact"]) >= 0 and math.isfinite(a3) and a3 > 0
    value = a3 / a0 if resolved else math.nan
    return Measurement(
        value,
        0.0,
        "1",
        lower=0.0,
        upper=0.5,
        note=f"secondary / 2nd primary amplitude: {a0:.4f} at gap 0, {a3:.4f} at gap 0.3"
        + ("" if resolved else "; not resolved at gap 0.3"),
    )


def gap_single_speed_measure(evidence: Evidence) -> Measurement:
    """Fig. 5: max over both solitons of |C0'/C0'_11 - 1| at the largest gap of the sweep."""
    ds = evidence["fig5"]
    dev = np.asarray(_var(ds, "deviation").values, dtype=float)
    gaps = np.asarray(ds["gap"].values, dtype=float)
    tol = float(ds.attrs.get("reach_tolerance", 1e-3))
    return Measurement(
        float(dev[-1]),
        0.0,
        "1",
        upper=tol,
        note=f"at gap {gaps[-1]:g}; {dev[0]:.3g} at gap {gaps[0]:g}; reached from gap "
        f"{float(_var(ds, 'reach_gap')):.3g} on",
    )


def gap_monotone_measure(evidence: Evidence) -> Measurement:
    """Fig. 5: the largest increase of the deviation from one gap to the next (should be <= 0
    within the uncertainty of C0')."""
    ds = evidence["fig5"]
    dev = np.asarray(_var(ds, "deviation").values, dtype=float)
    unc = np.asarray(_var(ds, "c0_prime_uncertainty").values, dtype=float)
    c11 = float(_var(ds, "c0_prime_single"))
    sig = np.nanmax(unc, axis=-1) / c11
    steps = np.diff(dev)
    i = int(np.nanargmax(steps))
    allowance = 3.0 * float(math.hypot(sig[i], sig[i + 1]))
    return Measurement(
        float(steps[i]),
        float(math.hypot(sig[i], sig[i + 1])),
        "1",
        upper=allowance,
        note=f"{steps.size} steps; largest between gaps {float(ds['gap'][i]):g} and "
        f"{float(ds['gap'][i + 1]):g}",
    )


def wavelength_measure(evidence: Evidence) -> Measurement:
    """Fig. 6: lambda = c / f with its uncertainty (variables of ``pipeline.analysis.spectra``)."""
    ds = evidence["fig6"]
    lam, dlam = _scalar(ds, "wavelength"), _scalar(ds, "wavelength_uncertainty")
    return Measurement(
        lam,
        dlam,
        "grain diameters",
        expected=1.0,
        tolerance=3.0 * dlam,
        note=f"c = {_scalar(ds, 'soliton_speed'):.6g}, f = {_scalar(ds, 'ke_frequency'):.6g}",
    )


def two_grains_measure(evidence: Evidence) -> Measurement:
    """Fig. 6(b): the smallest share, over the profiles a, b, c, of the positive velocity carried
    by the two fastest grains (which must be neighbours)."""
    ds = evidence["fig6"]
    frac = np.asarray(_var(ds, "profile_top2_fraction").values, dtype=float)
    grains = np.asarray(_var(ds, "profile_top2_grains").values)
    adjacent = bool(np.all(np.abs(np.diff(np.sort(grains, axis=-1), axis=-1)) == 1))
    value = float(np.min(frac)) if adjacent else math.nan
    return Measurement(
        value,
        0.0,
        "1",
        lower=0.5,
        note="fastest pairs (grain 0 = struck end): "
        + ", ".join(f"{a}-{b}" for a, b in np.sort(grains, axis=-1))
        + ("" if adjacent else " (not neighbours)"),
    )


def beat_measure(evidence: Evidence) -> Measurement:
    """Fig. 7: beat frequency vs f1 - f2 of the two KE lines, the run furthest from agreement
    (in units of its combined uncertainty)."""
    ds = evidence["fig7"]
    b = np.atleast_1d(_var(ds, "beat_frequency").values).astype(float)
    db = np.atleast_1d(_var(ds, "beat_frequency_uncertainty").values).astype(float)
    d = np.atleast_1d(_var(ds, "line_difference").values).astype(float)
    dd = np.atleast_1d(_var(ds, "line_difference_uncertainty").values).astype(float)
    sigma = np.hypot(db, dd)
    z = np.abs(b - d) / sigma
    k = int(np.nanargmax(z)) if np.any(np.isfinite(z)) else 0
    gap = f"gap {float(ds['gap'].values[k]):g}" if "gap" in ds.coords else f"run {k}"
    return Measurement(
        float(b[k]),
        float(db[k]),
        "1 / time unit",
        expected=float(d[k]),
        tolerance=3.0 * float(sigma[k]),
        note=f"worst of {b.size} runs ({gap}, z = {z[k]:.2f})",
    )


# ------------------------------------------------------------------------------ independent reference

TW_ERROR_BUDGET = 1e-6
"""Largest relative error budget (the tolerance of the travelling-wave comparison) at which the
comparison still says something about C0': the level of the smallest C0' differences the figure
claims resolve (Fig. 5 reaches the one-ball value to 1e-3, Fig. 2's hierarchy steps are >= 5e-3,
their uncertainties ~1e-9 to 1e-5).  A run whose own measured errors exceed it fails."""


def _run_scenes(raw: xr.Dataset) -> list[dict]:
    """The resolved scene (JSON) of every run of a raw dataset, combined sweep or single run."""
    if "run_scene_json" in raw:
        return [json.loads(str(t)) for t in np.atleast_1d(raw["run_scene_json"].values)]
    return [json.loads(raw.attrs["scene_json"])]


def _step_of(scene: dict, dt: float) -> tuple[str, float]:
    """(integrator, step in natural time units A/v0) of a run of ``scene`` at absolute step ``dt``."""
    from pipeline.engine.chain import natural_scales
    from pipeline.scenes.model import Law

    law = Law(**scene["law"])
    scales = natural_scales(law, float(scene["strikers"]["mass"]), float(scene["strikers"]["velocity"]))
    return str(scene["method"]["integrator"]), dt / scales.time


def _single_striker_run(evidence: Evidence) -> tuple[dict, float]:
    """The scene and absolute step of the one-striker run of Fig. 3 (soliton 11)."""
    for raw in evidence.raws("fig3").values():
        scenes = _run_scenes(raw)
        dts = _run_values(raw, "dt")
        for scene, dt in zip(scenes, dts):
            if int(scene["strikers"]["count"]) == 1:
                return scene, float(dt)
    raise NotEvaluated("fig3 has no one-striker run")


def _step_error_at(evidence: Evidence, scene: dict, dt: float) -> tuple[float, str]:
    """Relative speed error of the step of ``scene`` (integrator and dt / (A/v0)), measured in the
    exponent study on the dimensionlessly identical run (same n, same fraction of A/v0): the
    larger of the halving estimate ``step_error_v0`` and, where the study has the paper-method
    run at the same v0, |c(this method) / c(gear4, dt = 1e-4) - 1| over the same contacts."""
    ex = evidence["exponents"]
    n = float(scene["law"]["n"])
    method, frac = _step_of(scene, dt)
    raws = evidence.raws("exponents")
    if "velocity" not in raws:
        raise KeyError("exponents has no `velocity` group")
    vel = raws["velocity"]
    same = [
        _step_of(sc, float(d))
        for sc, d in zip(_run_scenes(vel), _run_values(vel, "dt"))
        if math.isclose(float(sc["law"]["n"]), n, rel_tol=1e-12)
    ]
    if not same:
        raise NotEvaluated(f"the exponent study has no v0 sweep at n = {n:g}")
    if not all(m == method and math.isclose(f, frac, rel_tol=1e-9) for m, f in same):
        raise NotEvaluated(
            f"fig3 runs {method} at dt = {frac:.4g} A/v0 but the exponent study measures the step error of "
            f"{same[0][0]} at {same[0][1]:.4g} A/v0: no measured step error applies"
        )
    ns = np.asarray(ex["n"].values, dtype=float)
    i = int(np.argmin(np.abs(ns - n)))
    eps_half = float(np.asarray(_var(ex, "step_error_v0").values)[i])
    v0 = float(scene["strikers"]["velocity"])
    eps, how = eps_half, f"halving: {eps_half:.2g}"
    if "v0_paper" in ex.coords and "speed_paper" in ex and math.isclose(n, 1.5):
        vp = np.asarray(ex["v0_paper"].values, dtype=float)
        vv = np.asarray(ex["v0"].values, dtype=float)
        hp, hv = np.flatnonzero(np.isclose(vp, v0, rtol=1e-12)), np.flatnonzero(np.isclose(vv, v0, rtol=1e-12))
        if hp.size and hv.size:
            c_ours = float(np.asarray(ex["speed_v0"].values)[i, hv[0]])
            c_paper = float(np.asarray(ex["speed_paper"].values)[hp[0]])
            cross = abs(c_ours / c_paper - 1.0)
            eps = max(eps, cross)
            how += f", vs the paper's gear4 at dt = 1e-4: {cross:.2g}"
    if not math.isfinite(eps):
        raise NotEvaluated("the step error of the exponent study is not finite")
    return eps, f"{method} at dt = {frac:.3g} A/v0 ({how})"


def travelling_wave_measure(evidence: Evidence) -> Measurement:
    """The one-striker C0' (soliton 11 of Fig. 3, late window) against the C0' of the exact
    solitary wave of the lattice (``pipeline.analysis.travelling_wave``) that has the same amplitude:
    ``c_TW = C0(n) (P/m)^(1/2) A^((n-1)/2)`` (Eq. 3) with A the mean peak compression of 11 over the
    contacts of its speed fit, turned into C0' with the run's (P/m)^(1/(n+1)) v0^((n-1)/(n+1)).

    Tolerance (relative, times the expected C0'): 3 x the quadrature of the fit's measured
    errors -- standard error of c, its settle term (late minus earlier window), and the scatter
    of A over the window carried through c ~ A^((n-1)/2) -- plus the step's speed error measured
    in the exponent study (:func:`_step_error_at`); the travelling wave's C0 is converged to
    ~1e-16 (same value at 16, 32 and 64 grid points per grain)."""
    from pipeline.analysis.travelling_wave import speed_at_amplitude

    ds = evidence["fig3"]
    s = _soliton(ds, "11")
    j0, j1 = int(s["fit_first_contact"]), int(s["fit_last_contact"])
    if j0 < 0 or j1 < j0:
        raise NotEvaluated("soliton 11 has no late fit window")
    contacts = np.asarray(ds["contact"].values)
    win = (contacts >= j0) & (contacts <= j1)
    amp = np.asarray(_var(ds, "peak_amplitude").values, dtype=float)[list(ds["soliton"].values).index("11")][win]
    amp = amp[np.isfinite(amp)]
    if amp.size < 3:
        raise NotEvaluated("soliton 11 has fewer than 3 amplitudes in its fit window")
    A, sA = float(np.mean(amp)), float(np.std(amp, ddof=1))
    c, c0p = float(s["asymptotic_speed"]), float(s["c0_prime"])
    scene, dt = _single_striker_run(evidence)
    n, P, m = float(scene["law"]["n"]), float(scene["law"]["P"]), float(scene["chain"]["mass"])
    c_tw = speed_at_amplitude(n, P, m, A)
    expected = c_tw * c0p / c  # the same (P/m)^(1/(n+1)) v0^((n-1)/(n+1)) as the run's C0'
    rel_fit = float(s["c0_prime_stderr"]) / c0p
    rel_settle = abs(float(s["c0_prime_settle"])) / c0p
    rel_amp = 0.5 * (n - 1.0) * sA / A
    eps, step_how = _step_error_at(evidence, scene, dt)
    rel_tol = 3.0 * math.sqrt(rel_fit**2 + rel_settle**2 + rel_amp**2) + eps
    return Measurement(
        c0p,
        math.hypot(float(s["c0_prime_stderr"]), float(s["c0_prime_settle"])),
        "1",
        expected=expected,
        tolerance=rel_tol * expected,
        note=(
            f"c = {c:.10g}, c_TW(A) = {c_tw:.10g}, c / c_TW - 1 = {c / c_tw - 1.0:.2e}; A = {A:.10g} ± "
            f"{sA:.1e} (std over contacts {j0}-{j1}); relative budget: fit SE {rel_fit:.1e}, settle "
            f"{rel_settle:.1e}, amplitude scatter {rel_amp:.1e}, step {eps:.1e} ({step_how}); "
            f"tolerance {rel_tol:.2e} relative (at most {TW_ERROR_BUDGET:g} allowed)"
        ),
    )


def travelling_wave_check(m: Measurement) -> bool:
    """Agreement within the error budget, and the budget itself at most ``TW_ERROR_BUDGET``
    (relative): a run too inaccurate for the comparison to mean anything fails."""
    if not within_tolerance(m) or m.expected is None or m.tolerance is None:
        return False
    return m.tolerance <= TW_ERROR_BUDGET * abs(m.expected)


_TW_TOLERANCE = (
    "3 × the quadrature of the measured errors of the run (least-squares SE of c over the late window, "
    "the change of c from the adjacent earlier window, the scatter of A over the window carried through "
    "c ∝ A^{(n−1)/2}) plus the measured speed error of the step (exponent study, same dimensionless run: "
    "halving the step, and bm4 against the paper's gear4 at dt = 1e-4); the travelling wave's C0 is "
    "converged to ~1e-16 (the same at 16, 32 and 64 grid points per grain). The budget itself must be ≤ {TW_ERROR_BUDGET:g} relative, or the comparison is "
    "uninformative and fails (e.g. a too-large step)."
)


_ABOUT = (
    "'about' read as ±1 contact, +0.5 for the contact resolution of the paper's grey-scale picture; the "
    "measured point depends on the analysis's definition (see the note and pipeline/solitons.py)"
)


def _figure_claims() -> list[Claim]:
    """Claims of Figs. 1-7, read from the derived variables of pipeline.analysis.solitons and
    pipeline.analysis.spectra."""
    return [
        Claim(
            "fig1-two-solitons",
            "fig1",
            "When two spheres collide, two solitons are generated with some time delay between them.",
            two_solitons_measure,
            exceeds_lower,
            "two distinct primary tracks sharing ≥ 2 fit windows (20 contacts), the delay t22 − t21 > dt at "
            "every shared contact (never the same pulse), and growing at every step from one contact to the "
            "next by more than 4 dt (the two have different speeds; the labels order the tracks by arrival at "
            "one contact, the growth is not by construction). dt bounds the peak-time resolution: a maximum "
            "is found in the step where the compression rate changes sign (Hermite refinement: ~1e-4 dt); a "
            "delay step involves four peak times",
            "Sec. III A; Fig. 1",
            "delay > 0, growing",
        ),
        Claim(
            "fig2-depends-on-k",
            "fig2",
            "the coefficient C'0(3/2) in Eq. (7) depends on the number of colliding spheres and the "
            "sequential occurrence of the collisions.",
            k_dependence_measure,
            in_bounds,
            "the first soliton's C0' of every k ≥ 2 differs from the one-ball value by at least 3σ (σ: the "
            "analysis's C0' uncertainty, fit error and late-window settling combined)",
            "Sec. III A; Fig. 2",
            "≠ C0'(1 ball)",
        ),
        Claim(
            "fig2-leading-grows",
            "fig2",
            "Figure 2 shows the hierarchical form of the coefficients. … FIG. 2. Plot of the coefficient "
            "C'0(3/2) in Eq. (7) as a function of the number of colliding spheres.",
            leading_grows_measure,
            exceeds_lower,
            "read from the paper's Fig. 2 (the top point rises with the number of spheres): C0'(k+1,1) − "
            "C0'(k,1) > 3σ of that difference for every k = 1..9 (σ: the analysis's C0' uncertainty, fit "
            "error and late-window settling combined, in quadrature for the two); value: the smallest "
            "margin in σ",
            "Sec. III A; Fig. 2",
            "C0'(k,1) < C0'(k+1,1)",
        ),
        Claim(
            "fig2-hierarchy",
            "fig2",
            "At one particular colliding sphere number, the early generated solitons have larger "
            "coefficient values.",
            hierarchy_measure,
            exceeds_lower,
            "for every k = 2..10 and q = 1..k−1: C0'(k,q) − C0'(k,q+1) > 3σ of that difference (σ as for "
            "fig2-leading-grows); a soliton not found fails the claim; value: the smallest margin in σ over "
            "the 45 pairs",
            "Sec. III A; Fig. 2",
            "C0'(k,q) > C0'(k,q+1)",
        ),
        Claim(
            "fig2-settled",
            "fig2",
            "When we needed more spheres for the velocity to settle down, we increased the grain number to "
            "200.",
            settled_measure,
            below_upper,
            "largest |C0'(late window) − C0'(adjacent earlier window)| / (C0' gap to the neighbouring level) "
            "over every soliton < settle_to_gap_limit (0.05), the analysis's own settled criterion "
            "(pipeline/solitons.py): from one 30-contact window to the next no speed moves by more than 5 % "
            "of its distance to the neighbouring level, small against the separations fig2-hierarchy and "
            "fig2-leading-grows resolve. The measured value (≈ 0.02, soliton (10,10)) is in the report; the "
            "limit, not the measured value, is what is asserted",
            "Sec. II; Fig. 2 (our chains: 300 grains)",
            "settled",
        ),
        Claim(
            "fig3-single-transient",
            "fig3",
            "It is known that the boundary effect makes the compressional wave achieve its asymptotic "
            "velocity after it passes five or six grains from the boundary [9]. We can see this transient "
            "period from the trace which is labeled as 11 in Fig. 3.",
            single_transient_measure,
            within_tolerance,
            "5.5 ± 1.5 contacts: 'five or six' ± 1 contact, because the contact where the speed counts as "
            "settled moves by ~1 when the settle tolerance (1e-3 of the speed) changes by a factor ~3",
            "Sec. III A; Fig. 3",
            "5 or 6 contacts",
        ),
        Claim(
            "single-c0-travelling-wave",
            "fig3",
            "The velocity of the compression wave generated by a collision is given by [7] … "
            "c = C_0(n)(P/m)^{1/2}A^{(n-1)/2}, (3) … where A is the amplitude of the compression wave "
            "and C_0 is a constant which is a function of n",
            travelling_wave_measure,
            travelling_wave_check,
            _TW_TOLERANCE,
            "Sec. II, Eq. (3); independent reference: the discrete solitary wave as a travelling-wave "
            "solution of the lattice (pipeline/travelling_wave.py), compared at the same amplitude",
            "C0' of the travelling wave of amplitude A",
            ("fig3", "exponents"),
        ),
        Claim(
            "fig3-multi-transient",
            "fig3",
            "On the contrary, multisolitons have a much longer transient period.",
            multi_transient_measure,
            in_bounds,
            "'much longer' read as at least twice as long: shorter settling contact of 21, 22 ≥ 2 × that "
            "of 11",
            "Sec. III A; Fig. 3",
            "≥ 2 × (11)",
        ),
        Claim(
            "fig3-multi-trend",
            "fig3",
            "While the soliton generated earlier becomes faster, the latter one becomes slower.",
            multi_trend_measure,
            in_bounds,
            "after contact j0 (where 11 has settled) 21 speeds up and 22 slows down to their asymptotic "
            "speeds, each by at least 10× the scatter of the local speed",
            "Sec. III A; Fig. 3",
            "21 faster, 22 slower",
        ),
        Claim(
            "fig4-secondary-generation",
            "fig4",
            "Figure 4(a) shows the solitons generated by the collision of two slightly touching balls hitting "
            "the chain. Its magnified picture, Fig. 4(b), shows that the secondary soliton is generated at "
            "about the eighth contact from the impact point",
            secondary_generation_measure,
            within_tolerance,
            f"8 ± 1.5 contacts: {_ABOUT}; here the branch point of the secondary's track off the 2nd "
            "primary's",
            "Sec. III B; Fig. 4(b)",
            "contact 8",
        ),
        Claim(
            "fig4-secondary-detachment",
            "fig4",
            "and it is detached from the two primary solitons at around the 22nd contact.",
            secondary_detachment_measure,
            within_tolerance,
            f"22 ± 1.5 contacts: {_ABOUT}; here where the trough between the 2nd primary and the secondary "
            "falls below a fraction of the secondary's peak",
            "Sec. III B; Fig. 4(b)",
            "contact 22",
        ),
        Claim(
            "fig4-second-slows",
            "fig4",
            "and it is detached from the two primary solitons at around the 22nd contact. We observed that "
            "this is the same point where the velocity of the second soliton starts to decrease.",
            second_slows_measure,
            within_tolerance,
            "|speed maximum of 22 − detachment contact| ≤ 1 + the largest move of the detachment contact over "
            "the reported trough fractions (0.5 … 0.05; ≈ 5.5 contacts): 1 contact is the resolution of the "
            "speed maximum (argmax of central-difference speeds, measured: every estimator and integrator "
            "setting within ±1, see SPEED_MAX_RESOLUTION); the detachment's definition dependence is granted "
            "to the paper. The literal reading, 'this' = the detachment point named in the sentence before",
            "Sec. III B; Fig. 4(b) and Fig. 3",
            "the detachment contact",
            differs=SECOND_SLOWS_DIFFERS,
            finding=Finding(
                "Our own finding, stated post hoc (after seeing this run; not a prediction): with touching "
                "strikers soliton 22 is fastest where the secondary soliton is born -- its speed maximum lies "
                "between the branch point of the secondary's track (generation contact) and the first contact "
                "where the secondary is a separate maximum -- and not where it detaches. The gapped run "
                "(Δx12 = 0.3) does not show this link (see the note).",
                second_slows_finding_measure,
                in_bounds,
                "speed maximum in [generation contact − 0.1 − 1, first resolved contact + 1]: 1 contact is the "
                "measured resolution of the speed maximum (integer argmax of central-difference speeds; bm4 at "
                "two steps, gear4 at dt = 1e-4, another peak threshold: no move; forward differences, a "
                "5-contact line fit, a parabola through the top: 9.5-10), 0.1 the measured move of the "
                "generation contact with its fit length (3-8 peaks: 8.31-8.48). Post hoc: the bracket was "
                "chosen after seeing the data; an earlier version asserted ±2 contacts of the generation "
                "contact, which the measured resolutions (1 + 0.1) do not support for a 1.6-contact offset",
            ),
        ),
        Claim(
            "fig4-gap-weaker-secondary",
            "fig4",
            "Figure 4(c) has the same simulation conditions as (a) except for the initial gap … Δx12(t=0)=0.3. "
            "… Its magnified picture (d) with resolution the same as (b) shows that there are much smaller "
            "but still noticeable secondary waves.",
            weaker_secondary_measure,
            in_bounds,
            "'much smaller' read as at most half the touching case's relative amplitude, 'still noticeable' "
            "as resolved as a separate compression maximum",
            "Sec. III B; Fig. 4(d)",
            "in (0, 1/2], resolved",
        ),
        Claim(
            "fig5-gap-single-speed",
            "fig5",
            "In Fig. 5, the velocities of the two solitons approach that of a single soliton as Δx12(t=0) "
            "increases.",
            gap_single_speed_measure,
            in_bounds,
            "at the largest gap both C0' within the analysis's reach tolerance (1e-3 relative) of the "
            "one-ball C0'",
            "Sec. III B; Fig. 5",
            "→ C0'(1 ball)",
        ),
        Claim(
            "fig5-gap-monotone",
            "fig5",
            "In Fig. 5, the velocities of the two solitons approach that of a single soliton as Δx12(t=0) "
            "increases.",
            gap_monotone_measure,
            in_bounds,
            "the deviation max|C0'/C0'_11 − 1| never grows from one gap to the next by more than 3σ of the "
            "C0' uncertainties",
            "Sec. III B; Fig. 5",
            "non-increasing",
        ),
        Claim(
            "fig6-wavelength",
            "fig6",
            "the frequency of the kinetic energy oscillation is related to the velocity of the soliton as "
            "c = fλ, where f is the frequency of the energy oscillation and λ is the effective wavelength of "
            "the soliton in the energy transfer process. From Fig. 6, we find λ to be one grain diameter "
            "length",
            wavelength_measure,
            within_tolerance,
            "3 × the measurement uncertainty of λ = c/f (line-fit standard error and half-window split of f, "
            "standard error of c): a steady wave repeats after one grain and a time 1/c, so λ = 1 exactly and "
            "only the measurement limits the check",
            "Sec. III C; Fig. 6",
            "1 grain diameter",
        ),
        Claim(
            "fig6-two-grains",
            "fig6",
            "Two consecutive spheres indexed as 21 and 22 have most of the positive velocity throughout the "
            "chain.",
            two_grains_measure,
            in_bounds,
            "'most' read as more than half: the two fastest grains are neighbours and carry ≥ 0.5 of the "
            "positive velocity at each of a, b, c (the paper's grain labels are 1-based)",
            "Sec. III C; Fig. 6(b)",
            "> 1/2",
        ),
        Claim(
            "fig7-beats",
            "fig7",
            "These different velocities will give rise to the oscillations of kinetic energy with different "
            "frequencies. Two neighboring frequency oscillations make beats as a function of the difference "
            "in frequencies.",
            beat_measure,
            within_tolerance,
            "3 × the combined uncertainty of the beat frequency (Hilbert envelope) and of f1 − f2 (two-line "
            "fit) in the run that agrees worst: the two are measured independently from the same series",
            "Sec. III C; Fig. 7",
            "f1 − f2",
        ),
    ]


CLAIMS: list[Claim] = [*_exponent_claims(), *_figure_claims(), *_conservation_claims()]
"""Every claim the report checks, in report order."""


# ------------------------------------------------------------------------------ evaluation


@dataclass
class DataSource:
    """Derived (and raw) datasets of scenario stems, loaded through the pipeline (cached or
    computed) and kept for the session; a stem that cannot be loaded keeps its reason."""

    paths: object  # stages.Paths (not imported at module level: stages imports the analyses)
    compute: bool = True
    figures: Path | None = None
    """Folder of the scenario files (default ``stages.FIGURES``); a stem's analysis is the one
    registered for the file's stem, so a folder of small variants reuses the figures' analyses."""
    derived: dict[str, xr.Dataset] = field(default_factory=dict)
    missing: dict[str, str] = field(default_factory=dict)

    def load(self, stem: str) -> xr.Dataset | None:
        if stem in self.derived:
            return self.derived[stem]
        if stem in self.missing:
            return None
        try:
            ds = self._derived(stem)
        except Exception as exc:  # noqa: BLE001 -- any failure makes the claim "not evaluated"
            self.missing[stem] = f"{type(exc).__name__}: {exc}"
            return None
        self.derived[stem] = ds
        return ds

    def _scenario(self, stem: str):
        from pipeline.scenes.loading import load_scenario
        from pipeline.workflow import stages

        folder = Path(self.figures) if self.figures is not None else stages.FIGURES
        path = folder / f"{stem}.yaml"
        if not path.exists():
            raise NotEvaluated(f"{path.parent.name}/{stem}.yaml is not written yet")
        return load_scenario(path)

    def _derived(self, stem: str) -> xr.Dataset:
        from pipeline.store import netcdf as store
        from pipeline.workflow import stages

        scenario = self._scenario(stem)
        if self.compute:
            return stages.analyse_scenario(scenario, self.paths)[0]
        ds = store.read_dataset(stages.derived_path(scenario, self.paths))
        if ds is None:
            raise NotEvaluated(f"no cached derived dataset for {stem} (run `figure {stem}`)")
        return ds

    raw: dict[str, dict[str, xr.Dataset]] = field(default_factory=dict)

    def raws(self, stem: str) -> dict[str, xr.Dataset]:
        """Raw datasets (group -> combined) of a stem, through the cache; kept for the session."""
        from pipeline.workflow import stages

        if stem not in self.raw:
            self.raw[stem] = stages.simulate_scenario(self._scenario(stem), self.paths)
        return self.raw[stem]


def evaluate_claim(claim: Claim, evidence: Evidence, missing: Mapping[str, str] | None = None) -> ClaimResult:
    """Measure and check one claim on ``evidence``; ``missing``: stems that could not be
    loaded, with the reason."""
    missing = missing or {}
    lacking = [s for s in claim.stems() if s in missing or s not in evidence]
    if lacking:
        why = "; ".join(f"{s}: {missing.get(s, 'no derived dataset')}" for s in lacking)
        return ClaimResult(claim, "not evaluated", None, why)
    try:
        m = claim.measure(evidence)
    except (NotEvaluated, KeyError) as exc:
        return ClaimResult(claim, "not evaluated", None, str(exc).strip("'\""))
    except Exception as exc:  # noqa: BLE001 -- a broken measure must not hide the other claims
        return ClaimResult(claim, "not evaluated", None, f"measure failed: {type(exc).__name__}: {exc}")
    try:
        ok = bool(claim.check(m))
    except Exception as exc:  # noqa: BLE001
        return ClaimResult(claim, "not evaluated", m, f"check failed: {type(exc).__name__}: {exc}")
    if not claim.differs:
        return ClaimResult(claim, "pass" if ok else "fail", m, "")
    return _documented(claim, m, ok, evidence)


def _documented(claim: Claim, m: Measurement, ok: bool, evidence: Evidence) -> ClaimResult:
    """Status of a claim with a documented disagreement: "pass" when the paper's words hold
    after all (the documentation is then stale, said in the reason), "differs" when they fail
    and our own finding holds, "fail" when the finding fails too."""
    fm, fok, why = None, None, ""
    if claim.finding is not None:
        try:
            fm = claim.finding.measure(evidence)
            fok = bool(claim.finding.check(fm))
        except Exception as exc:  # noqa: BLE001 -- reported, never hides the claim
            why = f"our finding could not be measured: {type(exc).__name__}: {exc}"
    if ok:
        stale = "the paper's words hold on our data: the documented disagreement no longer applies"
        return ClaimResult(claim, "pass", m, stale, fm, fok)
    if claim.finding is None or fok:
        return ClaimResult(claim, "differs", m, "", fm, fok)
    if fok is None:
        return ClaimResult(claim, "not evaluated", m, why, fm, fok)
    return ClaimResult(claim, "fail", m, f"documented disagreement, but our own finding fails too: "
                       f"{claim.finding.text}", fm, fok)


def evaluate_claims(paths, claims: Sequence[Claim] | None = None, compute: bool = True,
                    figures: Path | None = None) -> list[ClaimResult]:
    """Evaluate ``claims`` (default :data:`CLAIMS`) on the derived datasets under ``paths``
    (a ``stages.Paths``), computing what is not cached unless ``compute`` is False; the
    scenario files are read from ``figures`` (default ``stages.FIGURES``)."""
    claims = CLAIMS if claims is None else claims
    source = DataSource(paths, compute=compute, figures=figures)
    results = []
    for claim in claims:
        if getattr(claim.measure, "pending", None):
            results.append(
                ClaimResult(claim, "not evaluated", None, f"measure not written yet: {claim.measure.pending}")
            )
            continue
        stems = claim.stems()
        loaded = {s: ds for s in stems if (ds := source.load(s)) is not None}
        evidence = Evidence(loaded, source.raws)
        results.append(evaluate_claim(claim, evidence, source.missing))
    return results


def figure_png(paths, stem: str) -> Path | None:
    """The figure file of a stem under ``paths.out``, if drawn."""
    p = Path(paths.out) / f"{stem}.png"
    return p if p.exists() else None
