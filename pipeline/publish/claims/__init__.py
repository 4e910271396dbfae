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

**Kinds.**  Every claim says what it can detect (``kind``): ``"physics"`` -- it could fail on a
wrong model (``bite`` names the test, ``paper_checks/…py::test_…``, that shows it failing on one);
``"numerics"`` -- accuracy, conservation, convergence; ``"by construction"`` -- true for any
model of this form, with the reason in ``construction`` (it tests the analysis, not the physics).

**Robustness.**  :func:`robustness` varies each declared choice over its declared values, one at
a time, from the cached derived data alone, and gives the verdict at each: ``robust`` (the same
status everywhere), ``fragile`` (the status flips at some value), ``ambiguous`` (a documented
difference -- "differs" -- that turns into "pass" at some value or reading: the paper's words
hold on some reasonable readings and fail on others, each measured).

**Modules.**  :mod:`.model` (the claim, its choices and finding, measurements, evidence,
results), :mod:`.checks` (pass/fail checks and the measures any figure may use),
:mod:`.verdict` (one claim measured and checked), :mod:`.robustness` (its choices varied) and
:mod:`.evaluation` (every claim of a collection of figures on their data); this package
re-exports the names figures and the report use.
"""

from pipeline.publish.claims.checks import (
    below_upper,
    conservation_measure,
    exceeds_lower,
    in_bounds,
    least_significant,
    pending,
    scalar,
    within_tolerance,
    worst_agreement,
)
from pipeline.publish.claims.evaluation import (
    DataSource,
    evaluate_claims,
    evaluate_peer,
    figure_png,
    found_claims,
    found_peer_checks,
)
from pipeline.publish.claims.model import (
    EVERY_RUN,
    KINDS,
    SIGMAS,
    Check,
    Choice,
    Claim,
    ClaimResult,
    Evidence,
    Finding,
    Kind,
    Measure,
    Measurement,
    NotEvaluated,
    PeerCheck,
    PeerResult,
    PeerStatus,
    Robustness,
    RobustnessVerdict,
    Status,
    Trial,
)
from pipeline.publish.claims.robustness import robustness
from pipeline.publish.claims.verdict import evaluate_claim

__all__ = [
    "EVERY_RUN",
    "KINDS",
    "SIGMAS",
    "Check",
    "Choice",
    "Claim",
    "ClaimResult",
    "DataSource",
    "Evidence",
    "Finding",
    "Kind",
    "Measure",
    "Measurement",
    "NotEvaluated",
    "PeerCheck",
    "PeerResult",
    "PeerStatus",
    "Robustness",
    "RobustnessVerdict",
    "Status",
    "Trial",
    "below_upper",
    "conservation_measure",
    "evaluate_claim",
    "evaluate_claims",
    "evaluate_peer",
    "exceeds_lower",
    "figure_png",
    "found_claims",
    "found_peer_checks",
    "in_bounds",
    "least_significant",
    "pending",
    "robustness",
    "scalar",
    "within_tolerance",
    "worst_agreement",
]
