"""The claims framework: a claim, its measurement and check, and their evaluation.

A :class:`Claim` holds the words it checks (for a paper figure, the paper's own), a ``measure``
that reads derived datasets and returns a :class:`Measurement` (value, uncertainty, unit, and --
where the tolerance comes from the data -- the expected value and the tolerance), a ``check``
that turns the measurement into pass or fail, and the text that says what the tolerance is and
why.  Claims live in the figure modules (``CLAIMS``); the replication report
(:mod:`pipeline.publish.report`) prints every claim the pipeline finds and ``paper_checks/``
asserts the same list, so the two cannot disagree.

A claim's ``figure`` is the figure module it is written in (filled in when found); ``needs``
names the figures whose derived data the measure reads (default: its own), and ``("*",)`` (in
the collection module) every figure whose runs the claims about every run cover.

A claim is *not evaluated* when the data it needs is missing: a figure not written, a derived
variable absent, a measure that raises :class:`NotEvaluated`.  "Not evaluated" counts as a
failure of the report.

A claim whose words, read literally, our data does not bear out says so instead of bending the
reading: ``Claim.differs`` documents the disagreement and ``Claim.finding`` states, measures and
checks what we find instead.  Its status is then "differs" as long as the finding holds, "fail"
when it does not, and "pass" -- with a note that the documentation is stale -- should the words
come to hold.

**How a claim is written.**  ``Claim(id=..., paper_words=..., measure=..., check=..., tolerance_text=...,
choices={...})``, keywords only, in a figure module's ``CLAIMS``; its ``figure`` is the module it
is written in.  The measure receives that figure's derived dataset, ``measure(ds, **choices)``,
and reads it with ``ds[name]`` and ``ds.sel(...)``.  A claim that reads more names the other
figures in ``needs`` and its measure takes them as ``evidence`` (an :class:`Evidence`: derived
datasets by figure name, raw datasets through ``evidence.raws(name)``):
``measure(ds, evidence=evidence, **choices)``.

**Analysis choices.**  Every threshold, fraction, window or tolerance a measure uses is a
keyword parameter of the measure and declared on the claim as a :class:`Choice`: the value
used, a few reasonable values (``values``) and the reason for the value.  The evaluation calls
the measure with the declared values; ``evaluate_claim(claim, evidence, choices={name: v})``
(or ``claim.at(name=v)``) measures it at another value.  A measure computes what depends on its
choices from the derived dataset, never from a new run: either the quantity is stored along a
choice axis (Fig. 4's detachment contact along ``trough_fraction``) and the measure selects it,
or the measure recomputes it from the stored series (Fig. 3's settled contacts from the stored
speeds and asymptotic speeds, with :func:`pipeline.analysis.solitons.settled_contact_of`).  At
the declared values the measure reproduces the stored result exactly.  Choices made inside
``analyse`` (the fit window, the end margin) are not claim choices: varying them needs a new
analysis of the cached raw data.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np
import xarray as xr

from pipeline.workflow import stages
from pipeline.workflow.figures import Collection

EVERY_RUN = "*"
"""``needs = (EVERY_RUN,)``: every figure whose runs the claims about every run cover."""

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
    """The derived datasets a claim may read, by figure name, and -- for claims about every
    run, such as conservation -- the raw datasets of a figure (``raws(name)``: group -> combined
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


Measure = Callable[..., Measurement]
"""``measure(ds, **choices)`` (or ``measure(ds, evidence=..., **choices)`` for a claim with
``needs``): a :class:`Measurement` from the claim's figure's derived dataset ``ds``."""
Check = Callable[[Measurement], bool]


@dataclass(frozen=True, kw_only=True)
class Choice:
    """One analysis choice of a claim's measure (a keyword parameter of the measure): ``value``
    the one the verdict uses, ``values`` a few other reasonable ones (the value among them), and
    ``reason`` why ``value`` -- written before looking at the verdict."""

    value: float
    values: tuple[float, ...]
    reason: str

    def __post_init__(self) -> None:
        if self.value not in self.values:
            raise ValueError(f"choice value {self.value!r} is not among its values {self.values!r}")


SIGMAS = Choice(
    value=3.0,
    values=(2.0, 3.0, 4.0, 5.0),
    reason="3 standard uncertainties: a Gaussian error exceeds it by chance with probability 0.3 %, "
    "the usual bar for calling a difference real (or an agreement close)",
)
"""The margin, in combined standard uncertainties, of a claim that compares a measured
difference or agreement with its uncertainty (a measure parameter ``sigmas``)."""


def _at(choices: Mapping[str, Choice], values: Mapping[str, float]) -> dict[str, Choice]:
    """``choices`` with the values of ``values``; a value outside a choice's declared ones joins
    them (the measure says when it cannot evaluate it)."""
    out = dict(choices)
    for name, v in values.items():
        if name in out:
            c = out[name]
            out[name] = dataclasses.replace(c, value=v, values=c.values if v in c.values else (*c.values, v))
    return out


@dataclass(frozen=True, kw_only=True)
class Finding:
    """What the project finds where it documents a disagreement with the paper: a statement in
    our words with its own measure and check, so that a claim that differs still asserts
    physics (and stops counting as a documented difference when the finding no longer holds)."""

    text: str
    measure: Measure
    check: Check
    tolerance_text: str
    choices: Mapping[str, Choice] = field(default_factory=dict)


@dataclass(frozen=True, kw_only=True)
class Claim:
    """One claim, built with keywords.  ``figure``: the figure it belongs to (filled in from the
    module it is written in; ``"all"`` for the collection's claims about every run); ``needs``:
    other figures whose data ``measure`` reads (passed as ``evidence``); ``where``: section /
    equation; ``choices``: the measure's analysis choices (:class:`Choice`, by parameter name).

    ``differs``: a known, documented disagreement with the paper -- why our data does not
    show what the paper's words say (the numbers of the run are in the measurement's note).
    When it is set and the check fails, the status is "differs" provided ``finding`` (what we
    find instead) passes; without ``differs`` a failed check is "fail"."""

    id: str
    paper_words: str
    measure: Measure
    check: Check
    tolerance_text: str
    where: str = ""
    expected_text: str = ""
    needs: tuple[str, ...] = ()
    differs: str = ""
    finding: Finding | None = None
    choices: Mapping[str, Choice] = field(default_factory=dict)
    figure: str = ""

    def stems(self) -> tuple[str, ...]:
        """The figures whose derived data this claim reads: its own, then ``needs``."""
        own = () if self.figure in ("", "all") else (self.figure,)
        return own + tuple(n for n in self.needs if n not in own)

    def at(self, **values: float) -> Claim:
        """This claim with other values of its analysis choices (KeyError naming an unknown one)."""
        names = set(self.choices) | set(self.finding.choices if self.finding else ())
        unknown = sorted(set(values) - names)
        if unknown:
            raise KeyError(
                f"claim {self.id} has no analysis choice {', '.join(unknown)} (has {sorted(names)})"
            )
        finding = self.finding and dataclasses.replace(
            self.finding, choices=_at(self.finding.choices, values)
        )
        return dataclasses.replace(self, choices=_at(self.choices, values), finding=finding)


def _measure(
    measure: Measure, claim: Claim, choices: Mapping[str, Choice], evidence: Evidence
) -> Measurement:
    """Call a claim's (or its finding's) measure on its figure's derived dataset at its choices."""
    kwargs: dict[str, object] = {name: c.value for name, c in choices.items()}
    ds = evidence.get(claim.figure)
    if claim.needs:
        kwargs["evidence"] = evidence
    return measure(ds, **kwargs)


@dataclass(frozen=True)
class PeerCheck:
    """Another code's measurement of what claim ``claim`` (an id) rests on: ``measure`` reads
    the derived data of ``figure`` (a figure whose runs both codes made) and returns the other
    code's value, ``expected`` = the project's value on the same scenes and the ``tolerance``
    of their agreement (``within_tolerance``), called as ``measure(ds)``; ``code`` names the other code (the report's
    column).  Evaluated only from cached data: a peer that did not run is "not run", which is no
    failure; a disagreement is."""

    claim: str
    code: str
    figure: str
    measure: Measure
    tolerance_text: str


PeerStatus = Literal["agrees", "disagrees", "not run", "not evaluated"]


@dataclass(frozen=True)
class PeerResult:
    """The outcome of a :class:`PeerCheck`."""

    check: PeerCheck
    status: PeerStatus
    measurement: Measurement | None = None
    reason: str = ""

    @property
    def ok(self) -> bool:
        """Not a failure of the report: agreement, or a peer that did not run here."""
        return self.status in ("agrees", "not run")


@dataclass(frozen=True)
class ClaimResult:
    """``finding`` / ``finding_passed``: the measurement and outcome of ``claim.finding``
    (None when the claim has none or it was not evaluated); ``peers``: other codes' checks of
    what it rests on (:class:`PeerCheck`)."""

    claim: Claim
    status: Status
    measurement: Measurement | None = None
    reason: str = ""
    finding: Measurement | None = None
    finding_passed: bool | None = None
    peers: tuple[PeerResult, ...] = ()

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

    def measure(ds: xr.Dataset | None, **_: object) -> Measurement:
        raise NotEvaluated(f"measure not written yet: {what}")

    measure.pending = what  # type: ignore[attr-defined]  # evaluate_claims loads no data for it
    return measure


def exceeds_lower(m: Measurement) -> bool:
    """Pass when the finite value is strictly above ``lower`` (a margin that must be exceeded)."""
    return m.lower is not None and math.isfinite(m.value) and m.value > m.lower


def below_upper(m: Measurement) -> bool:
    """Pass when the finite value is strictly below ``upper`` (a limit that must not be reached)."""
    return m.upper is not None and math.isfinite(m.value) and m.value < m.upper


# ------------------------------------------------------------------------------ reading derived data


def scalar(ds: xr.Dataset, name: str) -> float:
    """A scalar derived variable (KeyError when absent, NotEvaluated when not a scalar)."""
    if name not in ds:
        raise KeyError(f"derived variable {name!r} is missing")
    if ds[name].size != 1:
        raise NotEvaluated(f"derived variable {name!r} has shape {ds[name].shape}, expected a scalar")
    return float(np.asarray(ds[name].values).reshape(-1)[0])


# ------------------------------------------------------------------------------ claims about every run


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

    def measure(ds: xr.Dataset | None, *, evidence: Evidence) -> Measurement:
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


# ------------------------------------------------------------------------------ evaluation


@dataclass
class DataSource:
    """Derived (and raw) datasets of the figures, loaded through the pipeline (cached or
    computed) and kept for the session; a figure that cannot be loaded keeps its reason."""

    paths: stages.Paths
    figures: Collection
    compute: bool = True
    derived: dict[str, xr.Dataset] = field(default_factory=dict)
    missing: dict[str, str] = field(default_factory=dict)
    raw: dict[str, dict[str, xr.Dataset]] = field(default_factory=dict)

    def load(self, name: str) -> xr.Dataset | None:
        if name in self.derived:
            return self.derived[name]
        if name in self.missing:
            return None
        try:
            ds = self._derived(name)
        except Exception as exc:  # noqa: BLE001 -- any failure makes the claim "not evaluated"
            self.missing[name] = f"{type(exc).__name__}: {exc}"
            return None
        self.derived[name] = ds
        return ds

    def _figure(self, name: str):
        try:
            return self.figures.get(name)
        except KeyError as exc:
            raise NotEvaluated(f"no figure {name!r} in {self.figures.folder}") from exc

    def _derived(self, name: str) -> xr.Dataset:
        try:
            return stages.load_derived(self._figure(name), self.paths, self.compute)
        except stages.NotCached as exc:
            raise NotEvaluated(str(exc)) from exc

    def raws(self, name: str) -> dict[str, xr.Dataset]:
        """Raw datasets (group -> combined) of a figure, through the cache; kept for the session."""
        if name not in self.raw:
            self.raw[name] = stages.simulate_scenario(self._figure(name).scenario, self.paths)
        return self.raw[name]


def found_claims(figures: Collection) -> list[Claim]:
    """Every claim of the figures (in page order), then the collection's; each claim's
    ``figure`` filled in with the module it is written in, and ``needs = ("*",)`` expanded to
    the figures whose runs the claims about every run cover."""
    out = []
    for f in figures.figures:
        out += [c if c.figure else dataclasses.replace(c, figure=f.name) for c in f.claims]
    for c in figures.claims:
        c = c if c.figure else dataclasses.replace(c, figure="all")
        if c.needs == (EVERY_RUN,):
            c = dataclasses.replace(c, needs=figures.every_run())
        out.append(c)
    ids = [c.id for c in out]
    dup = sorted({i for i in ids if ids.count(i) > 1})
    if dup:
        raise ValueError(f"claim ids defined twice in {figures.folder}: {', '.join(dup)}")
    return out


def evaluate_claim(
    claim: Claim,
    evidence: Evidence,
    missing: Mapping[str, str] | None = None,
    choices: Mapping[str, float] | None = None,
) -> ClaimResult:
    """Measure and check one claim on ``evidence``; ``missing``: figures that could not be
    loaded, with the reason; ``choices``: other values of its analysis choices (default: the
    declared ones)."""
    claim = claim.at(**choices) if choices else claim
    missing = missing or {}
    lacking = [s for s in claim.stems() if s in missing or s not in evidence]
    if lacking:
        why = "; ".join(f"{s}: {missing.get(s, 'no derived dataset')}" for s in lacking)
        return ClaimResult(claim, "not evaluated", None, why)
    try:
        m = _measure(claim.measure, claim, claim.choices, evidence)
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
            fm = _measure(claim.finding.measure, claim, claim.finding.choices, evidence)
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
    return ClaimResult(
        claim,
        "fail",
        m,
        f"documented disagreement, but our own finding fails too: {claim.finding.text}",
        fm,
        fok,
    )


def found_peer_checks(figures: Collection, claims: Sequence[Claim]) -> dict[str, list[PeerCheck]]:
    """Every figure's ``PEER_CHECKS`` by claim id (ValueError naming an id no claim has)."""
    ids = {c.id for c in claims}
    out: dict[str, list[PeerCheck]] = {}
    for f in figures.figures:
        for p in f.peer_checks:
            if p.claim not in ids:
                raise ValueError(f"{f.source}: PEER_CHECKS names claim {p.claim!r}, which no figure defines")
            out.setdefault(p.claim, []).append(p)
    return out


def evaluate_peer(check: PeerCheck, source: DataSource) -> PeerResult:
    """One peer check on cached data only (never computes)."""
    try:
        ds = stages.cached_derived(source._figure(check.figure), source.paths)
    except Exception as exc:  # noqa: BLE001 -- reported as not evaluated
        return PeerResult(check, "not evaluated", None, f"{type(exc).__name__}: {exc}")
    if ds is None:
        return PeerResult(check, "not run", None, f"no cached {check.figure} data (nox -s peers computes it)")
    try:
        m = check.measure(ds)
    except Exception as exc:  # noqa: BLE001 -- a broken measure must not hide the claims
        return PeerResult(check, "not evaluated", None, f"{type(exc).__name__}: {exc}")
    return PeerResult(check, "agrees" if within_tolerance(m) else "disagrees", m, "")


def evaluate_claims(
    paths: stages.Paths, claims: Sequence[Claim] | None = None, compute: bool = True
) -> list[ClaimResult]:
    """Evaluate ``claims`` (default: every claim found in ``paths.figures``) on the derived
    datasets under ``paths``, computing what is not cached unless ``compute`` is False; each
    result carries the other codes' checks of it (``PEER_CHECKS``, cached data only)."""
    figures = stages.collection(paths)
    claims = found_claims(figures) if claims is None else claims
    source = DataSource(paths, figures, compute=compute)
    peers = found_peer_checks(figures, found_claims(figures))
    return [
        dataclasses.replace(r, peers=tuple(evaluate_peer(p, source) for p in peers.get(r.claim.id, ())))
        for r in _evaluate(claims, source)
    ]


def _evaluate(claims: Sequence[Claim], source: DataSource) -> list[ClaimResult]:
    results = []
    for claim in claims:
        if getattr(claim.measure, "pending", None):
            results.append(
                ClaimResult(claim, "not evaluated", None, f"measure not written yet: {claim.measure.pending}")
            )
            continue
        loaded = {s: ds for s in claim.stems() if (ds := source.load(s)) is not None}
        evidence = Evidence(loaded, source.raws)
        results.append(evaluate_claim(claim, evidence, source.missing))
    return results


def figure_png(paths: stages.Paths, name: str) -> Path | None:
    """The figure file of a figure under ``paths.out``, if drawn."""
    p = Path(paths.out) / f"{name}.png"
    return p if p.exists() else None
