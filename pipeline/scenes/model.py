"""Scene: the validated, frozen description of one run.

A scene says three separate things (see docs/architecture.md):

* the physics  -- ``chain``, ``strikers``, ``law``;
* the method   -- ``method`` (integrator and step) and ``stop``;
* what is kept -- ``record`` (peaks, sampled fields, energy series, velocity profiles).

Conventions (used everywhere in the project)
-------------------------------------------
Units are the paper's: mass m = 1, grain diameter 2R = 1, force constant P, time in the unit
implied by them.  Lengths (displacements, overlaps, gaps) are in grain diameters.

Grains of the chain are numbered 0 .. N-1 from the struck end.  Strikers are numbered as
grains -1, -2, ..., -k: striker 1 of the paper (the one that hits the chain first) is grain -1,
striker 2 is grain -2, and so on.  Contact j lies between grain j-1 and grain j, so contact 0 is
the impact point (striker 1 against grain 0), contacts 1 .. N-1 are inside the chain and contacts
-1 .. -(k-1) are between strikers.  "The 8th contact from the impact point" is contact 8.

The gap ``strikers.gaps[i]`` is the paper's Delta x_{i+1,i+2}(t=0): the initial free distance
between striker i+1 and striker i+2 (so ``gaps[0]`` is Delta x_12).  Striker 1 just touches the
chain at t = 0, all chain grains are at rest and just touching.

Natural scales: the overlap scale A solves 1/2 m v0^2 = P A^(n+1)/(n+1) (Eq. 4 of the paper)
and the time scale is A / v0.  A step given as ``dt_natural`` is a fraction of that time scale,
which makes a run invariant under the scaling symmetry of the chain (any v0, any P).
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Annotated, Literal, get_args

from pydantic import Field, model_validator

from pipeline.scenes.frozen import Frozen, NonNegFloat, PositiveFloat
from pipeline.scenes.recording import (
    Energy,
    Field_,
    IndexSel,
    Peaks,
    Profiles,
    Record,
    Span,
    explicit,
    resolve_indices,
)

__all__ = [  # the scene's types, one door (those of what it records live in scenes.recording)
    "Chain",
    "Energy",
    "Field_",
    "IndexSel",
    "Law",
    "Limits",
    "Method",
    "Peaks",
    "Profiles",
    "Record",
    "Scene",
    "Span",
    "Stop",
    "Strikers",
    "Tolerance",
    "FIXED_STEP",
    "INTEGRATORS",
    "PEERS",
    "REFERENCE",
    "NaturalScales",
    "natural_scales",
    "fastest_angular_frequency",
    "resolve_dt",
    "resolve_indices",
    "rules_touching",
    "scale_problem",
]

EngineIntegrator = Literal["gear4", "verlet", "rkn4", "bm4", "dop853"]
PeerIntegrator = Literal["lammps"]
IntegratorName = Literal[EngineIntegrator, PeerIntegrator]
INTEGRATORS: tuple[str, ...] = get_args(EngineIntegrator)
"""The engine's integrators: the paper's 4th-order Gear predictor-corrector, velocity Verlet, the
classical 3-stage 4th-order Runge-Kutta-Nystrom method, Blanes & Moan's optimised 6-stage
4th-order symplectic RKN method (SRKN6b), and scipy's adaptive DOP853 (a reference)."""
PEERS: tuple[str, ...] = get_args(PeerIntegrator)
"""Integrators of other codes (``pipeline.peers``): ``lammps`` is LAMMPS's velocity Verlet
(GRANULAR package), at the scene's fixed step."""
REFERENCE = "dop853"
"""The adaptive reference integrator; every other one takes a fixed step."""
FIXED_STEP: tuple[str, ...] = tuple(i for i in INTEGRATORS if i != REFERENCE)


class Chain(Frozen):
    """The chain at rest: ``grains`` identical grains of ``mass``, just touching.

    ``diameter`` is the grain diameter in the scene's length unit (the one P is given in: 1 in
    the paper's units, metres in an SI scene).  The dynamics do not depend on it, since
    displacements, overlaps and gaps are lengths in that unit; it converts speeds, measured in
    contacts per time unit, into lengths per time unit."""

    grains: Annotated[int, Field(ge=1, le=10_000_000)]
    """Number of grains N in the chain (numbered 0..N-1 from the struck end)."""
    mass: PositiveFloat = 1.0
    """Mass of each grain [mass units; the paper's m = 1]."""
    diameter: PositiveFloat = 1.0
    """Grain diameter in the length unit of P; converts speeds in contacts per time unit to
    lengths per time unit, changes no dynamics [length units]."""


class Strikers(Frozen):
    """``count`` strikers moving toward the chain at t = 0: one ``velocity`` and one ``mass`` for
    all, or a list of ``count`` of each (striker 1, the one that hits first, first: the paper's
    v01, v02, ...).

    ``gaps`` has ``count - 1`` entries (Delta x_12, Delta x_23, ...), in grain diameters; an
    empty list means all strikers just touch (gaps of 0).
    """

    count: Annotated[int, Field(ge=1, le=1000)] = 1
    """Number of strikers k (grains -1..-k; striker 1, grain -1, hits first)."""
    mass: PositiveFloat | tuple[PositiveFloat, ...] = 1.0
    """Striker mass: one number for all, or a list of ``count``, striker 1 first [mass units]."""
    velocity: PositiveFloat | tuple[PositiveFloat, ...] = 1.0
    """Initial velocity toward the chain: one number for all, or a list of ``count``, striker 1
    first (the paper's v01, v02, ...); striker 1's sets the natural scales [length units per
    time unit]."""
    gaps: tuple[NonNegFloat, ...] = ()
    """Initial free distances between consecutive strikers, ``count - 1`` of them (Delta x_12,
    Delta x_23, ...); empty: all touching [grain diameters]."""

    @model_validator(mode="after")
    def _gaps_match_count(self) -> Strikers:
        if self.gaps and len(self.gaps) != self.count - 1:
            raise ValueError(
                f"gaps has {len(self.gaps)} entries but {self.count} strikers need {self.count - 1} "
                "(one per pair of consecutive strikers) or none (all touching)"
            )
        for name in ("velocity", "mass"):
            given = getattr(self, name)
            if isinstance(given, tuple) and len(given) != self.count:
                raise ValueError(
                    f"{name} has {len(given)} entries but there are {self.count} strikers: give one "
                    f"number for all or one per striker (striker 1 first)"
                )
        return self

    def gap_list(self) -> tuple[float, ...]:
        """The ``count - 1`` initial gaps, zeros when none were given."""
        return self.gaps if self.gaps else (0.0,) * (self.count - 1)

    def velocities(self) -> tuple[float, ...]:
        """The ``count`` initial velocities, striker 1 (the first to hit) first."""
        v = self.velocity
        return tuple(v) if isinstance(v, tuple) else (float(v),) * self.count

    def masses(self) -> tuple[float, ...]:
        """The ``count`` masses, striker 1 first."""
        m = self.mass
        return tuple(m) if isinstance(m, tuple) else (float(m),) * self.count

    @property
    def v0(self) -> float:
        """The impact velocity that sets the natural scales and C0' (Eq. 5): striker 1's."""
        v = self.velocity
        return v[0] if isinstance(v, tuple) else float(v)

    @property
    def m0(self) -> float:
        """Striker 1's mass (with ``v0``, the natural scales)."""
        m = self.mass
        return m[0] if isinstance(m, tuple) else float(m)


class Law(Frozen):
    """Contact law F = P [overlap]_+^n between neighbours (n = 3/2: Hertz)."""

    P: PositiveFloat = 10.0
    """Force constant of F = P [overlap]^n [force per length^n]."""
    n: Annotated[float, Field(ge=1.0, le=10.0, allow_inf_nan=False)] = 1.5
    """Exponent of the contact law (3/2: Hertz; 1: linear springs) [1]."""


class Method(Frozen):
    """Integrator and step.  Give exactly one of ``dt`` (absolute, time units) and
    ``dt_natural`` (fraction of the natural time scale A / v0).  ``rtol``/``atol`` are used by
    the adaptive ``dop853`` reference only (``atol`` relative to the natural scales)."""

    integrator: IntegratorName = "bm4"
    """gear4 (the paper's), verlet, rkn4, bm4 (fixed step), dop853 (adaptive reference) or
    lammps (another code, LAMMPS's velocity Verlet)."""
    dt: PositiveFloat | None = None
    """Absolute step; give it or ``dt_natural`` [time units]."""
    dt_natural: PositiveFloat | None = None
    """Step as a fraction of the natural time scale A/v0; give it or ``dt`` [1]."""
    rtol: Annotated[float, Field(gt=0, lt=1)] = 1e-12
    """Relative tolerance of dop853 (ignored by the others) [1]."""
    atol: Annotated[float, Field(gt=0, lt=1)] = 1e-14
    """Absolute tolerance of dop853, relative to the natural scales (ignored by the others) [1]."""

    @model_validator(mode="after")
    def _one_step(self) -> Method:
        if self.integrator != "dop853" and (self.dt is None) == (self.dt_natural is None):
            raise ValueError("give exactly one of dt (absolute) or dt_natural (fraction of A/v0)")
        return self


class Stop(Frozen):
    """When to stop: at ``time``, or ``after`` time units once the leading compression peak has
    reached contact ``front_contact``; ``time`` is then an upper bound (a run that reaches it
    before the front arrives is an error)."""

    time: PositiveFloat | None = None
    """Stop at this time; with ``front_contact``, an upper bound (reached first: an error) [time
    units]."""
    front_contact: Annotated[int, Field(ge=0)] | None = None
    """Stop once the leading compression peak has reached this contact (needs record.peaks
    there) [contact index]."""
    after: NonNegFloat = 0.0
    """With ``front_contact``: run this long after the front arrives [time units]."""

    @model_validator(mode="after")
    def _some_stop(self) -> Stop:
        if self.time is None and self.front_contact is None:
            raise ValueError("give time, front_contact, or both")
        return self


class Tolerance(Frozen):
    """Largest allowed relative drift of the total energy; the run fails above it."""

    energy: Annotated[float, Field(gt=0, le=1)] = 1e-6
    """Largest relative drift of the total energy; a run above it fails [1]."""


@dataclass(frozen=True)
class NaturalScales:
    """Overlap scale A from 1/2 m_s v0^2 = P A^(n+1)/(n+1) (Eq. 4, m_s the striker mass) and
    time scale A / v0.  Both in the scene's units (grain diameters, time units)."""

    overlap: float
    time: float


def natural_scales(law: Law, striker_mass: float, v0: float) -> NaturalScales:
    """The natural scales of a law and the strikers' mass and speed (may raise OverflowError)."""
    A = ((law.n + 1.0) * striker_mass * v0**2 / (2.0 * law.P)) ** (1.0 / (law.n + 1.0))
    return NaturalScales(A, A / v0)


def fastest_angular_frequency(scene: Scene) -> float:
    """An upper bound on the fastest vibration of the run, 2 sqrt(n P A_max^(n-1) / m_min),
    with A_max the overlap one contact would take if it stored all the strikers' kinetic
    energy.  The step must resolve it: see ``pipeline.engine.simulate.check_step``."""
    law = scene.law
    st = scene.strikers
    masses = st.masses()
    e_total = 0.5 * sum([m * v**2 for m, v in zip(masses, st.velocities())])
    a_max = ((law.n + 1.0) * e_total / law.P) ** (1.0 / (law.n + 1.0))
    m_min = min(*masses, scene.chain.mass)
    return 2.0 * math.sqrt(law.n * law.P * a_max ** (law.n - 1.0) / m_min)


def resolve_dt(scene: Scene, scales: NaturalScales | None = None) -> float:
    """The absolute step: ``method.dt`` or ``method.dt_natural`` times A / v0 (dop853: the
    sampling grid, 1e-3 A / v0); ``scales``: the scene's natural scales when the caller has them."""
    m = scene.method
    if m.dt is not None:
        return m.dt
    if scales is None:
        scales = natural_scales(scene.law, scene.strikers.m0, scene.strikers.v0)
    if m.dt_natural is not None:
        return m.dt_natural * scales.time
    return 1e-3 * scales.time


def _normal(x: float) -> bool:
    """A finite float far enough from 0 to compute with (not subnormal)."""
    return math.isfinite(x) and abs(x) >= sys.float_info.min


_PAPER_VALUES = (
    ("strikers.velocity", "strikers", "v0", 1.0),
    ("law.P", "law", "P", 10.0),
    ("strikers.mass", "strikers", "m0", 1.0),
    ("chain.mass", "chain", "mass", 1.0),
)
"""The inputs of the natural scales (key path, part, attribute; striker 1's velocity and mass
set the scales) and the paper's value of each."""


def scale_problem(scene: Scene) -> str | None:
    """None when the scene's natural scales (A, A/v0, omega_max) and step are finite, normal
    floats; otherwise what is wrong, starting with the key path of the input farthest from the
    paper's value (the likely culprit)."""
    try:
        scales = natural_scales(scene.law, scene.strikers.m0, scene.strikers.v0)
        values = (scales.overlap, scales.time, fastest_angular_frequency(scene), resolve_dt(scene, scales))
        if all(_normal(v) for v in values):
            return None
        names = ("overlap scale A", "time scale A/v0", "omega_max", "step")
        bad = [f"{k} = {v:.3g}" for k, v in zip(names, values, strict=True) if not _normal(v)]
    except (OverflowError, ZeroDivisionError):
        bad = ["they overflow"]
    inputs = {key: getattr(getattr(scene, part), name) for key, part, name, _ in _PAPER_VALUES}
    culprit = max(_PAPER_VALUES, key=lambda p: abs(math.log10(inputs[p[0]] / p[3])))[0]
    given = ", ".join(f"{k} = {v:g}" for k, v in inputs.items() if k != culprit)
    return (
        f"{culprit}: with {given} the natural scales are out of floating-point range "
        f"({', '.join(bad)}); choose values nearer the paper's (v0 = 1, P = 10, m = 1)"
    )


class Limits(Frozen):
    """Budgets a run must fit before it is started (``pipeline.engine.budget``); None: the
    default (half the memory available, 30 minutes of estimated wall time); ``.inf``: no limit.
    They change nothing a run computes, so they are not part of its cache key."""

    memory_gb: Annotated[float, Field(gt=0)] | None = None
    """Memory a run may take; default: half the memory available, .inf: no limit [GB]."""
    wall_time_s: Annotated[float, Field(gt=0)] | None = None
    """Estimated wall time a run may take; default: 1800, .inf: no limit [s]."""


class Scene(Frozen):
    """One run.  See the module docstring for units and indexing."""

    name: str
    """The scene's name (in a scenario file: its key under ``scenes``)."""
    description: str = ""
    """Free text, shown on the figure page."""
    chain: Chain
    """The chain at rest."""
    strikers: Strikers = Strikers()
    """The strikers that hit grain 0 at t = 0."""
    law: Law = Law()
    """The contact law."""
    method: Method
    """Integrator and step."""
    stop: Stop
    """When the run ends."""
    record: Record = Record()
    """What the run keeps (nothing else is computed or stored)."""
    tolerance: Tolerance = Tolerance()
    """Checks a run must pass."""
    limits: Limits = Limits()
    """Budgets checked before the run starts (not part of its cache key)."""

    @model_validator(mode="after")
    def _consistent(self) -> Scene:
        return self.check_consistent()

    def check_consistent(self) -> Scene:
        """The checks across parts of a scene (:data:`RULES`, in order; ValueError naming the
        first problem); the loader runs those a sweep's values enter on a member whose parts it
        validated one by one."""
        for rule in RULES:
            problem = rule.check(self)
            if problem is not None:
                raise ValueError(problem)
        return self


def _front_problem(scene: Scene) -> str | None:
    front, grains = scene.stop.front_contact, scene.chain.grains
    if front is None:
        return None
    if front >= grains:
        return (
            f"stop.front_contact {front} does not exist: the chain of "
            f"{grains} grains has contacts 0..{grains - 1}"
        )
    if scene.record.peaks is None:
        return "stop.front_contact needs record.peaks (the front is found from peaks)"
    if front not in resolve_indices(scene.record.peaks.contacts, -(scene.strikers.count - 1), grains - 1):
        return (
            f"stop.front_contact {front} is not among record.peaks.contacts "
            "(the front is found from the peaks recorded there)"
        )
    return None


def _late_samples_problem(scene: Scene) -> str | None:
    """Samples asked for after the run's end (a time stop): nothing would be recorded there."""
    end, r = scene.stop.time, scene.record
    if end is None:
        return None
    if r.profiles is not None:
        late = [t for t in r.profiles.times if t > end]
        if late:
            return f"record.profiles.times {late} are after stop.time {end}"
    windows = [("record.energy", r.energy)] if r.energy is not None else []
    windows += [(f"record.fields ({f.quantity})", f) for f in r.fields]
    for where, sampled in windows:
        if sampled.window is not None and sampled.window[0] > end:
            return f"{where}.window starts at {sampled.window[0]}, after stop.time {end}"
    return None


def _fields_problem(scene: Scene) -> str | None:
    quantities = [f.quantity for f in scene.record.fields]
    for q in set(quantities):
        if quantities.count(q) > 1:
            return f"record.fields: {q} is recorded twice; give each quantity once"
    grain_sels = [f.at for f in scene.record.fields if f.quantity != "compression"]
    if len(grain_sels) == 2 and grain_sels[0] != grain_sels[1]:
        return "record.fields: velocity and displacement share the grain axis; give them the same `at`"
    return None


def _selections_problem(scene: Scene) -> str | None:
    k, n = scene.strikers.count, scene.chain.grains
    lo_c, hi_c = -(k - 1), n - 1
    lo_g, hi_g = -k, n - 1
    sels: list[tuple[str, IndexSel, int, int, str]] = []
    if scene.record.peaks is not None:
        sels.append(("record.peaks.contacts", scene.record.peaks.contacts, lo_c, hi_c, "contacts"))
    for i, f in enumerate(scene.record.fields):
        if f.quantity == "compression":
            sels.append((f"record.fields.{i}.at", f.at, lo_c, hi_c, "contacts"))
        else:
            sels.append((f"record.fields.{i}.at", f.at, lo_g, hi_g, "grains"))
    for where, sel, lo, hi, what in sels:
        for idx in explicit(sel):
            if not lo <= idx <= hi:
                return (
                    f"{where}: {what[:-1]} {idx} does not exist; with {k} "
                    f"striker(s) and {n} grains the {what} are {lo}..{hi}"
                )
    return None


@dataclass(frozen=True)
class Rule:
    """A check across parts of a scene: ``check`` returns what is wrong or None; ``inputs``:
    the key paths of every value it reads (a path stands for everything under it)."""

    check: Callable[[Scene], str | None]
    inputs: tuple[tuple[str, ...], ...]


RULES: tuple[Rule, ...] = (
    Rule(
        scale_problem,
        (
            ("strikers", "velocity"),
            ("strikers", "mass"),
            ("strikers", "count"),
            ("law",),
            ("chain", "mass"),
            ("method",),
        ),
    ),
    Rule(
        _front_problem,
        (("stop", "front_contact"), ("chain", "grains"), ("record", "peaks"), ("strikers", "count")),
    ),
    Rule(
        _late_samples_problem,
        (("record", "profiles"), ("record", "energy"), ("record", "fields"), ("stop", "time")),
    ),
    Rule(_fields_problem, (("record", "fields"),)),
    Rule(_selections_problem, (("record",), ("strikers", "count"), ("chain", "grains"))),
)
"""Every check across parts of a scene, in the order their problems are reported."""


def rules_touching(paths: Iterable[tuple[str | int, ...]]) -> tuple[Rule, ...]:
    """The :data:`RULES` (in order) that read a value at, under or above one of the key paths
    ``paths`` (a sweep's axes): the only ones a change of those values can break."""
    paths = list(paths)
    return tuple(
        r for r in RULES if any(p[: len(i)] == i or i[: len(p)] == p for p in paths for i in r.inputs)
    )
