"""The claim model: a claim, its analysis choices and finding, a measurement, the evidence a
measure reads, another code's check, and the results of evaluating them (statuses, kinds,
robustness verdicts).  How a claim is written: :mod:`pipeline.publish.claims`."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import Literal

import xarray as xr

EVERY_RUN = "*"
"""``needs = (EVERY_RUN,)``: every figure whose runs the claims about every run cover."""

Status = Literal["pass", "differs", "fail", "not evaluated"]
"""``differs``: the paper's words, read literally, fail on our data, and the claim documents the
disagreement (``Claim.differs``) together with what we find instead (``Claim.finding``), which
passes.  A documented disagreement is not a failure of the report; a failing claim without one
is, and so is a documented one whose own finding no longer holds."""


Kind = Literal["physics", "numerics", "by construction"]
KINDS: tuple[str, ...] = ("physics", "numerics", "by construction")
"""What a claim can detect, in the order the report and the page group them."""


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

    value: float | str
    values: tuple[float | str, ...]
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
    kind: Kind | Literal[""] = ""
    construction: str = ""
    bite: str = ""

    def __post_init__(self) -> None:
        if self.kind not in ("", *KINDS):
            raise ValueError(f"claim {self.id}: kind {self.kind!r} is none of {', '.join(KINDS)}")
        if self.bite and self.kind != "physics":
            raise ValueError(f"claim {self.id}: only a physics claim names a bite test")
        if (self.kind == "by construction") != bool(self.construction):
            raise ValueError(
                f"claim {self.id}: a claim true by construction says why in construction=, and only it"
            )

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
    robustness: Robustness | None = None

    @property
    def passed(self) -> bool:
        """The paper's words hold on our data."""
        return self.status == "pass"

    @property
    def ok(self) -> bool:
        """Not a failure of the report: passed, or a documented disagreement whose finding holds."""
        return self.status in ("pass", "differs")


RobustnessVerdict = Literal["robust", "fragile", "ambiguous"]


@dataclass(frozen=True)
class Trial:
    """A claim's status with one analysis choice at one of its declared values."""

    choice: str
    value: float | str
    status: Status
    measured: float | None = None


@dataclass(frozen=True)
class Robustness:
    """A claim's verdict across its declared choices: ``trials`` every (choice, value) tried,
    ``flips`` those whose status differs from the declared one (``fragile``), or, for a
    documented difference, those where the paper's words hold (``ambiguous``)."""

    verdict: RobustnessVerdict
    status: Status
    trials: tuple[Trial, ...] = ()

    @property
    def flips(self) -> tuple[Trial, ...]:
        return tuple(t for t in self.trials if t.status != self.status and t.status != "not evaluated")
