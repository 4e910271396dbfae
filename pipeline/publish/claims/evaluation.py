"""Every claim of a collection of figures evaluated on their data: the data source (derived
and raw datasets loaded through the pipeline's cache), the claims and other codes' checks found
in the figure modules, and their results with robustness verdicts."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import xarray as xr

from pipeline.publish.claims.checks import within_tolerance
from pipeline.publish.claims.model import (
    EVERY_RUN,
    Claim,
    ClaimResult,
    Evidence,
    NotEvaluated,
    PeerCheck,
    PeerResult,
)
from pipeline.publish.claims.robustness import robustness
from pipeline.publish.claims.verdict import evaluate_claim
from pipeline.workflow import inventory, stages, targets
from pipeline.workflow.figures import Collection
from pipeline.workflow.paths import Paths


@dataclass
class DataSource:
    """Derived (and raw) datasets of the figures, loaded through the pipeline (cached or
    computed) and kept for the session; a figure that cannot be loaded keeps its reason."""

    paths: Paths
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
        ds = inventory.cached_derived(source._figure(check.figure), source.paths)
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
    paths: Paths, claims: Sequence[Claim] | None = None, compute: bool = True
) -> list[ClaimResult]:
    """Evaluate ``claims`` (default: every claim found in ``paths.figures``) on the derived
    datasets under ``paths``, computing what is not cached unless ``compute`` is False; each
    result carries the other codes' checks of it (``PEER_CHECKS``, cached data only)."""
    figures = targets.collection(paths)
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
        r = evaluate_claim(claim, evidence, source.missing)
        rob = robustness(claim, evidence, source.missing, r.status) if r.status != "not evaluated" else None
        results.append(dataclasses.replace(r, robustness=rob))
    return results


def figure_png(paths: Paths, name: str) -> Path | None:
    """The figure file of a figure under ``paths.out``, if drawn."""
    p = Path(paths.out) / f"{name}.png"
    return p if p.exists() else None
