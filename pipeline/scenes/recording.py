"""What a scene records (``Scene.record``): compression peaks, sampled fields, the energy series,
velocity profiles, the final state; and the index selections they are taken at (contacts and
grains numbered as in :mod:`pipeline.scenes.model`)."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import AfterValidator, Field, model_validator

from pipeline.scenes.frozen import Frozen, NonNegFloat, PositiveFloat


class Span(Frozen):
    """An inclusive index range ``[first, last]`` of contacts or grains."""

    first: int
    """First index of the range (inclusive)."""
    last: int
    """Last index of the range (inclusive, at least ``first``)."""

    @model_validator(mode="after")
    def _ordered(self) -> Span:
        if self.last < self.first:
            raise ValueError(f"last ({self.last}) is below first ({self.first})")
        return self


def _ordered(window: tuple[float, float]) -> tuple[float, float]:
    if window[1] <= window[0]:
        raise ValueError(f"window end {window[1]} must be after its start {window[0]}")
    return window


Window = Annotated[tuple[NonNegFloat, NonNegFloat], AfterValidator(_ordered)]
"""[start, end] of a sampling, the end after the start [time units]."""


IndexSel = Literal["all", "chain"] | list[int] | Span
"""``all``: every contact (or grain) including those of the strikers; ``chain``: only those of
the chain (contacts 0..N-1, grains 0..N-1); a list of indices; or a ``{first, last}`` span."""


class Peaks(Frozen):
    """Every local maximum of compression above ``threshold`` (relative to the overlap scale A)
    at the selected contacts, with time and value refined by Hermite interpolation."""

    contacts: IndexSel = "chain"
    """Contacts watched: ``chain`` (0..N-1), ``all`` (strikers' too), a list, or {first, last}."""
    threshold: Annotated[float, Field(gt=0, lt=1)] = 1e-4
    """Smallest compression kept as a peak, as a fraction of the overlap scale A [A]."""


class Field_(Frozen):
    """A field sampled every ``every`` time units (rounded to a whole number of steps) inside
    ``window`` (default: the whole run)."""

    quantity: Literal["compression", "velocity", "displacement"]
    """What is sampled: compression at contacts, velocity or displacement of grains."""
    at: IndexSel = "chain"
    """Where: ``chain``, ``all``, a list of indices, or {first, last} (contacts or grains)."""
    every: PositiveFloat
    """Sampling interval, rounded to a whole number of steps [time units]."""
    window: Window | None = None
    """[start, end] of the sampling; default: the whole run [time units]."""


class Energy(Frozen):
    """Kinetic, potential and total energy and momentum, sampled every ``every`` time units."""

    every: PositiveFloat
    """Sampling interval of the energy series [time units]."""
    window: Window | None = None
    """[start, end] of the sampling; default: the whole run [time units]."""


class Profiles(Frozen):
    """Grain velocities (all grains, strikers included) at the given times."""

    times: tuple[NonNegFloat, ...] = Field(min_length=1)
    """Times at which every grain's velocity is kept [time units]."""


class Record(Frozen):
    """What the run keeps.  Anything not asked for is neither computed nor stored."""

    peaks: Peaks | None = None
    """Compression peaks (time, value) at chosen contacts; needed by a front stop."""
    fields: tuple[Field_, ...] = ()
    """Sampled fields, each quantity at most once."""
    energy: Energy | None = None
    """Kinetic, potential and total energy and momentum against time."""
    profiles: Profiles | None = None
    """Velocity profiles of all grains at given times."""
    final_state: bool = False
    """Keep every body's displacement and velocity at the end of the run."""


def explicit(sel: IndexSel) -> list[int]:
    """The indices a selection names itself (a list's, a span's two ends; none for ``all``, ``chain``)."""
    if isinstance(sel, Span):
        return [sel.first, sel.last]
    if isinstance(sel, list):
        return list(sel)
    return []


def resolve_indices(sel: IndexSel, lo_all: int, hi: int) -> list[int]:
    """Expand a selection into sorted indices; ``lo_all`` is the lowest index of ``all``
    (the striker side), 0 is the lowest of ``chain``."""
    if sel == "all":
        return list(range(lo_all, hi + 1))
    if sel == "chain":
        return list(range(0, hi + 1))
    if isinstance(sel, Span):
        return list(range(sel.first, sel.last + 1))
    return sorted(set(sel))
