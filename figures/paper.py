"""The paper as a whole: its citation, the page's introduction, and the claims about every run.

The collection module of ``figures/`` (its scenario file, ``paper.yaml``, holds the paper's
parameters and defines no scenes).  The claims here read the runs of every figure whose
``EVERY_RUN`` is true (method studies that run coarse steps on purpose set it to False).
"""

from __future__ import annotations

from pipeline.publish.claims import EVERY_RUN, Claim, conservation_measure, in_bounds

CITATION = "Multisoliton propagation in a linear granular chain, Phys. Rev. E 67, 066607 (2003)"

INTRO = (
    "Units: m = 1, P = 10, grain diameter 2R = 1; lengths in grain diameters, time in the paper's "
    "unit, speeds in diameters per time unit, frequencies in cycles per time unit. Grains are "
    "counted from 0 at the struck end (the paper counts from 1); contact j lies between grain j−1 "
    "and grain j, contact 0 is the impact point; soliton kq is the q-th generated of k strikers."
)

INVENTORY = "../paper_checks/inventory.yaml"
"""Every assertion of the paper, sentence by sentence, with the claims that check it or why none
can (relative to this folder; the report shows it, paper_checks/test_inventory.py asserts it)."""

ENERGY_DRIFT_LIMIT = 1e-6
MOMENTUM_DRIFT_LIMIT = 1e-9
_CONSERVATION = (
    "We checked the energy and momentum conservation in our numerical study. The total "
    "energy and momentum are conserved as expected."
)

CLAIMS = [
    Claim(
        id="conservation-energy",
        paper_words=_CONSERVATION,
        measure=conservation_measure("energy_rel_drift", ENERGY_DRIFT_LIMIT),
        check=in_bounds,
        tolerance_text=f"largest relative total-energy drift of any run of Figs. 1-7 and the exponent study ≤ {ENERGY_DRIFT_LIMIT:g}: "
        "the project's energy tolerance (figures/paper.yaml), far below every effect the paper reports "
        "(the KE oscillation of Fig. 6 is ~1e-2 of the energy)",
        where="Sec. III C",
        expected_text="conserved",
        needs=(EVERY_RUN,),
    ),
    Claim(
        id="conservation-momentum",
        paper_words=_CONSERVATION,
        measure=conservation_measure("momentum_rel_drift", MOMENTUM_DRIFT_LIMIT),
        check=in_bounds,
        tolerance_text=f"largest relative momentum drift of any run ≤ {MOMENTUM_DRIFT_LIMIT:g}: pairwise forces "
        "conserve momentum exactly in every integrator used, so only rounding remains (~1e-16 per "
        "step over up to ~1e7 steps)",
        where="Sec. III C",
        expected_text="conserved",
        needs=(EVERY_RUN,),
    ),
]
