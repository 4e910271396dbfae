"""What the observers carry between calls of the stepping loop, for every code that drives it.

The engine's fixed-step loop (:mod:`pipeline.engine.simulate`) and another code observed step by
step (:mod:`pipeline.peers`) both hand a state to ``kernels.advance.advance`` and, between its
calls, keep the same things: the peak buffers (grown before a step's peaks could overflow them),
the peak finder's memory, the probe groups and their samples, the energy watch and the drift at
chunk ends, and the front stop.  :class:`Observation` holds them once; each loop keeps only what
is its own (the steps, the chunks, the progress bar, the state's source).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pipeline.engine import chain as ch
from pipeline.engine.kernels.forces import law_code
from pipeline.engine.kernels.observe import energies, peak_memory, sample_groups
from pipeline.engine.outcome import Recording, front_not_reached
from pipeline.engine.record import KernelGroups, RecordPlan
from pipeline.scenes.model import Scene


@dataclass
class Observation:
    """The observers' state of one run: ``y`` the state (5, M) the loop advances or another
    code fills, ``e0``/``p0`` its initial energy and momentum, ``pk_*`` the peak buffers (the
    first ``pk_n[0]`` entries filled: observed-contact index, time, value), ``e_watch`` (E0, the
    largest |E - E0| the loop has seen), ``drift`` the largest relative energy deviation so far.
    ``front_q``: the observed-contact index of the front stop's contact (-1 without one)."""

    scene: Scene
    bodies: ch.Bodies
    plan: RecordPlan
    y: np.ndarray
    groups: KernelGroups
    law: int
    e0: float
    p0: float
    e_watch: np.ndarray
    prev_u: np.ndarray
    prev_v: np.ndarray
    pk_c: np.ndarray
    pk_t: np.ndarray
    pk_v: np.ndarray
    pk_n: np.ndarray
    front_q: int
    arrived: bool
    stop_reason: str = "time"
    drift: float = 0.0
    seen: int = 0

    @classmethod
    def start(cls, scene: Scene, bodies: ch.Bodies, plan: RecordPlan) -> Observation:
        """The observers at t = 0 of ``scene``: the initial state, empty peak buffers (room for
        16 steps' peaks at every observed contact, at least 1024), the samples of step 0 taken."""
        y = ch.initial_state(bodies)
        law = law_code(bodies.n)
        groups = plan.kernel_groups()
        sample_groups(0, y, bodies.size, bodies.gap, bodies.P, bodies.mass, bodies.n, law, *groups)
        cap = max(1024, 16 * plan.peak_internal.shape[0])
        e0 = ch.total_energy(y, bodies)
        prev_u, prev_v = peak_memory(y)
        front = scene.stop.front_contact
        return cls(
            scene=scene,
            bodies=bodies,
            plan=plan,
            y=y,
            groups=groups,
            law=law,
            e0=e0,
            p0=ch.momentum(y[1], bodies),
            e_watch=np.array([e0, 0.0]),
            prev_u=prev_u,
            prev_v=prev_v,
            pk_c=np.zeros(cap, np.int64),
            pk_t=np.zeros(cap),
            pk_v=np.zeros(cap),
            pk_n=np.zeros(1, np.int64),
            front_q=int(np.searchsorted(plan.peak_contacts, front)) if front is not None else -1,
            arrived=front is None,
        )

    def peak_arguments(self) -> tuple:
        """The peak finder's arguments of ``advance``, in its order (its ``peaks`` tuple)."""
        p = self.plan
        return (
            p.peak_internal,
            p.peak_threshold,
            self.prev_u,
            self.prev_v,
            self.pk_c,
            self.pk_t,
            self.pk_v,
            self.pk_n,
        )

    def make_room(self) -> None:
        """Double the peak buffers when one more step's peaks (one per observed contact at most)
        might not fit."""
        if self.pk_n[0] + self.plan.peak_internal.shape[0] > self.pk_t.shape[0]:
            self.pk_c, self.pk_t, self.pk_v = (
                np.concatenate([a, np.zeros_like(a)]) for a in (self.pk_c, self.pk_t, self.pk_v)
            )

    def check_energy(self, moved: int) -> None:
        """At a chunk end: fold the energy of bodies 0..``moved``-1 (those beyond are at rest:
        exact zeros) and the loop's energy watch into :attr:`drift`."""
        b = self.bodies
        ke, pe, _ = energies(self.y, moved, b.gap, b.P, b.mass, b.n, self.law)
        self.drift = max(self.drift, abs(ke + pe - self.e0) / self.e0, self.e_watch[1] / self.e0)

    def front_stop(self, target: int, dt: float) -> int:
        """After a chunk: the step the run ends at.  ``target`` as it was, or, the first time a
        peak at the front stop's contact is among those found since the last call, the step
        ``stop.after`` time units after the earliest of them (at most ``plan.max_steps``)."""
        if self.arrived:
            return target
        k = int(self.pk_n[0])
        hit = self.pk_t[self.seen : k][self.pk_c[self.seen : k] == self.front_q]
        self.seen = k
        if not hit.size:
            return target
        stop = self.scene.stop
        self.arrived = True
        self.stop_reason = f"front reached contact {stop.front_contact}"
        return min(self.plan.max_steps, int(math.ceil((hit.min() + stop.after) / dt - 1e-9)))

    def recording(self, steps: int, dt: float, force_evals: int) -> Recording:
        """What the run recorded after ``steps`` steps of ``dt``; a front stop never reached is a
        :class:`~pipeline.engine.outcome.SimulationError`."""
        if not self.arrived:
            raise front_not_reached(self.scene.name, self.scene.stop.front_contact, self.plan.max_steps * dt)
        k = int(self.pk_n[0])
        peaks = (self.pk_c[:k], self.pk_t[:k], self.pk_v[:k]) if self.plan.peak_internal.shape[0] else None
        mom = abs(ch.momentum(self.y[1], self.bodies) - self.p0) / abs(self.p0)
        return Recording(
            self.groups.out,
            self.groups.base,
            peaks,
            steps,
            dt,
            self.drift,
            mom,
            self.stop_reason,
            self.y[:2].copy(),
            force_evals,
        )
